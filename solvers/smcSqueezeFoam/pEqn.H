// Pressure of the creeping mixture flow.
//
// A plain PISO/SIMPLE correction diverges or crawls for creeping flow: its velocity
// correction rAU grad(p) sees only the cell's own viscous stencil, (h/dz)^2/6 times less
// mobile than the Poiseuille column the pressure actually drives.  The pressure is
// therefore updated with the lubrication mobility of the gap, Kf = h^2/(12 mu_f)
// (Eq. (4.26)), as the approximate Schur complement of an Uzawa iteration:
//     laplacian(Kf, dp) = div(phi*),   p <- p + dp,
// where phi* is the Rhie-Chow flux of the momentum solution with the current pressure.
// The fixed point (dp = 0) is the standard discretisation div(phi*) = 0: the
// mobility only sets how fast the outer loop converges.
{
    volScalarField rAU("rAU", 1.0/UEqn.A());
    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAU));
    volVectorField HbyA(constrainHbyA(rAU*UEqn.H(), U, p));

    surfaceScalarField phiStar
    (
        "phiStar",
        fvc::flux(HbyA) - rAUf*fvc::snGrad(p)*mesh.magSf()
    );

    // Across the gap (z faces) the pressure modes are shorter, hence less mobile
    const surfaceScalarField nGap2(sqr((mesh.Sf()/mesh.magSf()) & gapDir));
    const surfaceScalarField Kf
    (
        "Kf",
        mobilityFactor*sqr(gapLength)/(12.0*muf)*(1.0 - (1.0 - gapMobility)*nGap2)
    );

    dp = dimensionedScalar("zero", dp.dimensions(), Zero);

    fvScalarMatrix dpEqn
    (
        fvm::laplacian(Kf, dp) == fvc::div(phiStar)
    );
    dpEqn.setReference(pRefCell, 0.0);
    dpEqn.solve(mesh.solver(p.name()));

    p += dp;
    p.correctBoundaryConditions();

    // Divergence-free absolute flux of this iterate, for the transport equations
    phi = phiStar - dpEqn.flux();

    U = HbyA - rAU*fvc::reconstruct(fvc::snGrad(p)*mesh.magSf());
    U.correctBoundaryConditions();

    dpRel = gMax(mag(dp.primitiveField()))/max(gMax(mag(p.primitiveField())), VSMALL);

    #include "continuityErrs.H"

    phiAbs = phi;

    // Fluxes relative to the mesh motion, for the transport equations
    fvc::makeRelative(phi, U);
}
