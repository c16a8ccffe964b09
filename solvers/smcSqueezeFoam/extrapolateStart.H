// Start the outer iteration from the linear extrapolation of the last two steps
{
    const scalar dtNow = runTime.deltaTValue();
    const volScalarField pNow("pNow", p);
    const volVectorField UNow("UNow", U);

    if (deltaTPrev > 0)
    {
        const scalar w = dtNow/deltaTPrev;
        p == pNow + w*(pNow - pPrev);
        U == UNow + w*(UNow - UPrev);
        U.correctBoundaryConditions();
    }

    pPrev == pNow;
    UPrev == UNow;
    deltaTPrev = dtNow;
}
