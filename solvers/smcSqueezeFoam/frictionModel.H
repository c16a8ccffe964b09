// Friction of the fibre network after the flow solve of this time step.
// dEps = ln(h_old/h_new) is the exact increment of the logarithmic strain.
{
    volScalarField& epsHash = epsHashPtr.ref();

    if (segregation)
    {
        // pSeg of the converged flow with the mesostructure of the last step
        updateFriction();

        #include "fibreEqn.H"

        updateEpsHashFromFibres();
    }
    else
    {
        // Homogeneous mesostructure: integral of (5.4), eps# = (eps#0 - alpha r C eps)+
        if (evolution)
        {
            epsHashUniform = max(epsHashUniform - alphaR*Cevol*dEps, 0.0);
        }
        epsHash == epsHashUniform*pos(alpha1 - smallAlpha);
    }

    updateFriction();

    Info<< "Friction: max(tau#) = " << max(tauHashPtr()).value()
        << " Pa, max(eps#) = " << max(epsHash).value()
        << ", mean pSeg = " << pSegPtr().weightedAverage(alpha1*mesh.V()).value()
        << endl;
}
