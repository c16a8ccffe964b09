// State at the start of a time step, to take the step back when its creeping flow does not
// converge (cut-and-retry, smcSqueezeFoam.C): time, platen points and gap, U, p, the fluxes,
// the extrapolation history and the charge fraction (VoF). Everything else is updated only
// after a converged step.
const scalar stepStartTime = runTime.value();
const label stepStartIndex = runTime.timeIndex();
const pointField pointsStart(mesh.points());
const scalar gapAtStepStart = gap;
const volVectorField UStart("UStart", U);
const volScalarField pStart("pStart", p);
const surfaceScalarField phiStart("phiStart", phi);
const surfaceScalarField phiAbsStart("phiAbsStart", phiAbs);
const volScalarField pPrevStart("pPrevStart", pPrev);
const volVectorField UPrevStart("UPrevStart", UPrev);
const scalar deltaTPrevStart = deltaTPrev;
autoPtr<volScalarField> alphaStartPtr;
if (freeSurface)
{
    alphaStartPtr.reset(new volScalarField("alphaStart", alpha1));
}
