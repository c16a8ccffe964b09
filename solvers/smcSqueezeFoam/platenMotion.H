// Move the platen (and the mesh) to the gap of this time step
if (affineMotion)
{
    const scalar gapNew = gapStart - platenSpeed*(runTime.value() - timeStart);

    if (gapNew <= 0)
    {
        FatalErrorInFunction
            << "The platens would touch at t = " << runTime.value()
            << " s (gap " << gapNew << " m): end the stroke earlier."
            << exit(FatalError);
    }

    const scalar sz = gapNew/gap;
    const scalar sr = spreading ? Foam::sqrt(gap/gapNew) : 1.0;

    // from the points at the start of the step (a retried step starts there again)
    pointField newPoints(pointsStart);
    forAll(newPoints, pointi)
    {
        const vector& x = newPoints[pointi];
        const scalar z = (x & gapDir) - fixedLevel;
        newPoints[pointi] = sr*(x - (x & gapDir)*gapDir) + (fixedLevel + sz*z)*gapDir;
    }
    mesh.movePoints(newPoints);

    // No slip on the platen: it moves along gapDir only, whatever the in-plane
    // motion of its mesh points (a movingWallVelocity would follow those)
    U.boundaryFieldRef()[movingPlatenID] == -platenSpeed*gapDir;
}
else
{
    mesh.update();
}
