// Segregation transport: the fibres move with the flowing fraction (1 - pSeg)
// of the local states (Eq. (5.2)); segregated fibres follow only the through-
// thickness compaction, i.e. the mesh motion (relative flux = 0).  Implicit
// upwind keeps phi >= 0 and conserves the fibre volume exactly.
{
    volScalarField& phiFibre = phiFibrePtr.ref();
    volScalarField& phiAr = phiArPtr.ref();
    const volScalarField& pSeg = pSegPtr();

    const surfaceScalarField phiFib
    (
        "phiFib",
        fvc::interpolate(1 - pSeg)*phi
    );

    fvScalarMatrix phiFibreEqn
    (
        fvm::ddt(phiFibre) + fvm::div(phiFib, phiFibre, "div(phiFib,phiFibre)")
    );
    phiFibreEqn.solve();

    // phi alpha r relaxes with the flowing states while in contact, Eq. (5.4):
    // d(phi alpha r)/d eps = -alpha r C (1 - pSeg)
    const volScalarField::Internal relax
    (
        "relax",
        (1 - pSeg())*alpha1()*pos(epsHash())
       *(alphaR*Cevol*dEps/runTime.deltaTValue())
       *dimensionedScalar("perSecond", dimless/dimTime, 1.0)
    );

    fvScalarMatrix phiArEqn
    (
        fvm::ddt(phiAr) + fvm::div(phiFib, phiAr, "div(phiFib,phiAr)")
     ==
       -relax
    );
    phiArEqn.solve();
    phiAr.max(0.0);

    Info<< "Fibres: total volume = "
        << gSum(phiFibre.primitiveField()*mesh.V().field())
        << " m3, max(phi) = " << max(phiFibre).value() << endl;
}
