// Gap and compression strain rate after the mesh motion of this time step
{
    const scalar gapNew = patchLevel(movingPlatenID) - patchLevel(fixedPlatenID);

    if (gapNew <= 0)
    {
        FatalErrorInFunction
            << "The platens touch or cross at t = " << runTime.value()
            << " s (gap = " << gapNew << " m): end the stroke earlier."
            << exit(FatalError);
    }

    dEps = Foam::log(gap/gapNew);
    gapDot = (gapNew - gap)/runTime.deltaTValue();
    gap = gapNew;
    epsDot = -gapDot/gap;
    gapLength.value() = gap;

    Info<< "Platen gap = " << gap << " m, compression rate = " << epsDot
        << " 1/s" << endl;
}
