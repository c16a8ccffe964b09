// Platen motion: "affine" moves the mesh points here, exactly: the gap closes at
// the platen speed and every point keeps its relative height (uniform
// compression); with "spreading" the mesh also expands in the plane like the
// mean (gap-averaged) flow of an incompressible charge, r ~ sqrt(h0/h)
// (Eq. (4.7)), so that its rim is the charge's free front.  "dynamicMesh"
// delegates to constant/dynamicMeshDict (any mould shape).
const dictionary& motionDict = squeezeProperties.subDict("platenMotion");
const word motionType(motionDict.get<word>("type"));
const bool affineMotion = (motionType == "affine");

if (!affineMotion && motionType != "dynamicMesh")
{
    FatalIOErrorInFunction(motionDict)
        << "platenMotion type " << motionType << ": expected affine or dynamicMesh"
        << exit(FatalIOError);
}

const scalar platenSpeed(affineMotion ? motionDict.get<scalar>("speed") : 0);
const Switch spreading
(
    affineMotion && motionDict.lookupOrDefault<Switch>("spreading", false)
);

if (affineMotion && platenSpeed <= 0)
{
    FatalIOErrorInFunction(motionDict)
        << "platenMotion speed must be a positive closing speed [m/s], got "
        << platenSpeed << exit(FatalIOError);
}

const scalar fixedLevel = patchLevel(fixedPlatenID);
const scalar gapStart = gap;
const scalar timeStart = runTime.value();

if (spreading && freeSurface)
{
    FatalIOErrorInFunction(motionDict)
        << "spreading mesh and freeSurface (VoF) are exclusive: the spreading mesh"
        << " follows the front itself" << exit(FatalIOError);
}
