// Friction of the fibre network after the flow solve of this time step.
// dEps = ln(h_old/h_new) is the exact increment of the logarithmic strain of the
// material since contact (the charge fills the gap: it touches both platens).
{
    epsPlaten += dEps;
    eps == dimensionedScalar("eps", dimless, epsPlaten);

    if (segregation)
    {
        // pSeg of the converged flow with the state of the last step
        updateFriction();

        #include "fibreEqn.H"
    }

    updateFriction();

    Info<< "Friction: max(tau#) = " << max(tauHashPtr()).value()
        << " Pa, max(eps#) = " << max(epsHashPtr()).value()
        << ", eps = " << epsPlaten
        << ", mean pSeg = " << pSegPtr().weightedAverage(alpha1*mesh.V()).value()
        << endl;
}
