// Segregation transport: the fibres move with the flowing fraction (1 - pSeg)
// of the local states (Eq. (5.2)); segregated fibres follow only the through-
// thickness compaction u_c = -epsDot (z - z0) e_z of the platens.  Flux of the
// fibres relative to the mesh:
//     phiFib = (1 - pSeg) phi_abs + pSeg phi_c - phi_mesh
// (= (1 - pSeg) phi_rel when the mesh only compacts).  Implicit upwind keeps
// phi >= 0 and conserves the fibre volume exactly.
{
    volScalarField& phiFibre = phiFibrePtr.ref();
    volScalarField& phiAr = phiArPtr.ref();
    const volScalarField& pSeg = pSegPtr();

    // Packing limit: bundles cannot occupy more than phiMax of the charge, so a
    // compacted network is carried by the flow, pSeg_t = pSeg (1 - (phi_c/phiMax)^4)+
    const volScalarField phiCharge(phiFibre/max(alpha1, smallAlpha));
    const volScalarField pSegT
    (
        "pSegTransport",
        pSeg*max(1 - pow(phiCharge/phiMax, 4), dimensionedScalar("zero", dimless, Zero))
    );
    const surfaceScalarField pSegf(fvc::interpolate(pSegT));
    const surfaceScalarField meshPhi(fvc::meshPhi(U));
    surfaceScalarField phiC("phiC", meshPhi);
    if (spreading)
    {
        const surfaceScalarField zf((mesh.Cf() & gapDir) - fixedLevel*dimensionedScalar("one", dimLength, 1.0));
        phiC = (-epsDot*dimensionedScalar("perSecond", dimless/dimTime, 1.0))*zf
              *(mesh.Sf() & gapDir);
    }

    surfaceScalarField phiFib
    (
        "phiFib",
        (1 - pSegf)*phiAbs + pSegf*phiC - meshPhi
    );

    // Fibres do not cross the boundary of the charge: the rim of a spreading
    // mesh is its free front (the matrix's fountain flow there carries no
    // fibres out or in), the platens are walls.  Fibre volume is conserved.
    forAll(phiFib.boundaryField(), patchi)
    {
        if (!phiFib.boundaryField()[patchi].coupled())
        {
            phiFib.boundaryFieldRef()[patchi] = Zero;
        }
    }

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
