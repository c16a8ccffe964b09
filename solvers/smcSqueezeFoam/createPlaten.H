// Platens: the gap h is the distance between the fixed and the moving patch
// along gapDirection; its rate gives the compression strain rate
// epsDot = -dh/dt / h of the mean (gap-averaged) kinematics, Eq. (4.12).
const word movingPlatenName(squeezeProperties.get<word>("movingPlaten"));
const word fixedPlatenName(squeezeProperties.get<word>("fixedPlaten"));
const vector gapDir
(
    squeezeProperties.lookupOrDefault<vector>("gapDirection", vector(0, 0, 1))
   /mag(squeezeProperties.lookupOrDefault<vector>("gapDirection", vector(0, 0, 1)))
);

const label movingPlatenID = mesh.boundaryMesh().findPatchID(movingPlatenName);
const label fixedPlatenID = mesh.boundaryMesh().findPatchID(fixedPlatenName);

if (movingPlatenID < 0 || fixedPlatenID < 0)
{
    FatalIOErrorInFunction(squeezeProperties)
        << "movingPlaten '" << movingPlatenName << "' or fixedPlaten '"
        << fixedPlatenName << "' is not a patch of the mesh; patches are "
        << mesh.boundaryMesh().names() << exit(FatalIOError);
}

// Area-weighted mean position of a patch along gapDir
auto patchLevel = [&](const label patchi) -> scalar
{
    const scalarField& magSf = mesh.magSf().boundaryField()[patchi];
    const vectorField& Cf = mesh.Cf().boundaryField()[patchi];
    const scalar area = gSum(magSf);
    return gSum(magSf*(Cf & gapDir))/max(area, VSMALL);
};

scalar gap = patchLevel(movingPlatenID) - patchLevel(fixedPlatenID);
scalar gapDot = 0;
scalar epsDot = 0;
scalar dEps = 0;      // increment of ln(h0/h) over the time step
dimensionedScalar gapLength("gap", dimLength, gap);

if (gap <= 0)
{
    FatalErrorInFunction
        << "The moving platen must lie above the fixed one along gapDirection "
        << gapDir << ": gap = " << gap << " m" << exit(FatalError);
}
