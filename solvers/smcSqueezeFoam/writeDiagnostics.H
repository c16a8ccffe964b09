// Charge volume (VoF conservation), wetted platen area, friction state
{
    const scalarField& V = mesh.V().field();
    const scalarField& a = alpha1.primitiveField();

    const scalar chargeVolume = gSum(a*V);

    const scalarField& magSfTop = mesh.magSf().boundaryField()[movingPlatenID];
    const scalarField aTop(alpha1.boundaryField()[movingPlatenID].patchInternalField());
    const scalar wetted = gSum(aTop*magSfTop);

    scalar fibreVolume = 0, meanPSeg = 0, maxPSeg = 0, segFraction = 0;
    scalar platenM = 0, maxTau = 0, minPhi = 0, maxPhi = 0;

    if (friction)
    {
        const scalarField& ps = pSegPtr().primitiveField();
        const scalarField& Mi = MPtr().primitiveField();
        const scalarField inCharge(pos(a - 0.5));

        meanPSeg = gSum(a*V*ps)/max(chargeVolume, VSMALL);
        maxPSeg = gMax(inCharge*ps);
        segFraction = gSum(a*V*neg(Mi - 1.0))/max(chargeVolume, VSMALL);
        maxTau = gMax(tauHashPtr().primitiveField());

        const scalarField MTop(MPtr().boundaryField()[movingPlatenID].patchInternalField());
        platenM = gSum(aTop*magSfTop*MTop)/max(wetted, VSMALL);

        if (segregation)
        {
            const scalarField& ph = phiFibrePtr().primitiveField();
            fibreVolume = gSum(ph*V);
            minPhi = gMin(ph);
            maxPhi = gMax(ph);
        }
        else
        {
            fibreVolume = phi0*chargeVolume;
            minPhi = phi0;
            maxPhi = phi0;
        }
    }

    if (Pstream::master())
    {
        diagFilePtr()
            << runTime.value() << ' ' << gap << ' ' << epsDot << ' '
            << chargeVolume << ' ' << wetted << ' ' << fibreVolume << ' '
            << meanPSeg << ' ' << maxPSeg << ' ' << segFraction << ' '
            << platenM << ' ' << maxTau << ' ' << minPhi << ' ' << maxPhi
            << ' ' << dpRel << ' ' << lastStepCuts << endl;
    }
}
