// Platen force F = int (p + tau#) dA over the contact area (Eqs. (4.8), (4.12)): the viscous
// pressure acts where the gap is full, the friction stress wherever the material touches the
// platens (a front cell by the fraction alpha of its area that the material covers).
// Evaluated on the state at the start of the step (time forceTime = t - dt, gap hOld); the
// volume is that of the same state. After the time loop, finalForce.H evaluates it once more
// on the final state (forceTime = t, gap h).
{
    const scalarField& a = alphaOld;
    const scalarField w
    (
        pos0(full.primitiveField() - 0.5)
      + neg(full.primitiveField() - 0.5)*contact.primitiveField()*min(a, scalar(1))
    );
    const scalar Fv = gSum(cellArea*full.primitiveField()*p.primitiveField());
    const scalar Ff = gSum(cellArea*w*tauHash.primitiveField());
    const scalar area = gSum(cellArea*w);
    const scalar volume = gSum(cellArea*alphaOld)*hOld;
    const scalar pSegMean =
        area > VSMALL ? gSum(cellArea*w*pSeg.primitiveField())/area : 0;
    const scalar tauMean =
        area > VSMALL ? gSum(cellArea*w*tauHash.primitiveField())/area : 0;

    Info<< "gap h = " << hOld << " m, eps_dot = " << epsDot
        << " 1/s, force = " << Fv + Ff << " N (viscous " << Fv << ", friction " << Ff
        << "), full cells " << nFullCells << ", volume error "
        << (chargeVolume0 > 0 ? (volume - chargeVolume0)/chargeVolume0 : 0) << endl;

    if (Pstream::master())
    {
        historyFile()
            << forceTime << tab << hOld << tab << hDot << tab << epsDot << tab
            << Fv + Ff << tab << Fv << tab << Ff << tab << area << tab << volume << tab
            << nFullCells << tab << nFreeCells << tab << pSegMean << tab << tauMean << endl;
    }
}
