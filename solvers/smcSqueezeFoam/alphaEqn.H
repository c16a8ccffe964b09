// Charge volume fraction: VoF with MULES and interface compression, as in
// v1912 interFoam (explicit, Euler), on the relative flux of the moving mesh.
{
    const dictionary& alphaControls = mesh.solverDict(alpha1.name());
    const scalar cAlpha = alphaControls.lookupOrDefault<scalar>("cAlpha", 1.0);

    // Interface normal for the compression flux
    const volVectorField gradAlpha(fvc::grad(alpha1));
    const surfaceVectorField gradAlphaf(fvc::interpolate(gradAlpha));
    const dimensionedScalar deltaN
    (
        "deltaN", dimless/dimLength, 1e-8/Foam::cbrt(average(mesh.V()).value())
    );
    const surfaceScalarField nHatf
    (
        (gradAlphaf/(mag(gradAlphaf) + deltaN)) & mesh.Sf()
    );

    surfaceScalarField phic(mag(phi/mesh.magSf()));
    phic = min(cAlpha*phic, max(phic));

    // No compression through non-coupled boundaries (platens, outlet)
    forAll(phic.boundaryField(), patchi)
    {
        if (!phic.boundaryField()[patchi].coupled())
        {
            phic.boundaryFieldRef()[patchi] = Zero;
        }
    }

    const surfaceScalarField phir(phic*nHatf);

    surfaceScalarField alphaPhi1
    (
        fvc::flux(phi, alpha1, word("div(phi,alpha)"))
      + fvc::flux
        (
            -fvc::flux(-phir, alpha2, word("div(phirb,alpha)")),
            alpha1,
            word("div(phirb,alpha)")
        )
    );

    MULES::explicitSolve
    (
        geometricOneField(),
        alpha1,
        phi,
        alphaPhi1,
        oneField(),
        zeroField()
    );

    alpha2 = 1.0 - alpha1;

    Info<< "Phase-1 volume fraction = "
        << alpha1.weightedAverage(mesh.Vsc()).value()
        << "  Min(" << alpha1.name() << ") = " << min(alpha1).value()
        << "  Max(" << alpha1.name() << ") = " << max(alpha1).value()
        << endl;

    mixture.correct();
    rho == alpha1*rho1 + alpha2*rho2;
}
