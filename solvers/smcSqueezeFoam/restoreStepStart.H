// Take a failed step back to its start (saveStepStart.H). The time index is restored too, so
// the retry runs under the same index: the mesh keeps its old points and old volumes and the
// fields their old-time values of the start of the step (OpenFOAM stores them once per index),
// and the platen points are recomputed from the start (platenMotion.H).
runTime.setTime(stepStartTime, stepStartIndex);
gap = gapAtStepStart;
gapLength.value() = gap;
U == UStart;
p == pStart;
phi = phiStart;
phiAbs = phiAbsStart;
pPrev == pPrevStart;
UPrev == UPrevStart;
deltaTPrev = deltaTPrevStart;
if (freeSurface)
{
    alpha1 == alphaStartPtr();
    alpha2 == 1.0 - alpha1;
    mixture.correct();
    rho == alpha1*rho1 + alpha2*rho2;
}
