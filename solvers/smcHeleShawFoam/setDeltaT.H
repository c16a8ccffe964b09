// Time step: the gap may change by at most maxGapStep h per step, a cell off the full region
// may receive at most maxFillCo of its capacity per step (fill Courant number), no cell may send
// out more than maxFlowCo of the material it holds (through-flow Courant number, full cells
// included: it bounds the transported states), deltaT may grow by at most 20 % per step, and
// the step ends on the end time. Steps also land on the gaps where something happens at once:
// the thickness of a resting charge (the platen touches it: it joins the full region at the
// end of that step instead of overfilling all its cells in one step) and the gap at which the
// material fills the whole mould.
{
    const scalar t = runTime.value();
    scalar dt = min(1.2*runTime.deltaTValue(), maxDeltaT);

    // closing rate over the coming step (the press profile is known in advance)
    const scalar probe = max(dt, SMALL);
    const scalar hNow = gapFunction->value(t);
    const scalar rate = mag(gapFunction->value(t + probe) - hNow)/probe;
    if (rate > VSMALL)
    {
        dt = min(dt, maxGapStep*hNow/rate);
    }
    const scalar rateScale = mag(hDot) > VSMALL ? max(rate/mag(hDot), scalar(1)) : 1;

    // fill Courant number with the last fluxes, scaled to the coming closing rate
    const scalarField divPhi(fvc::div(phi)().primitiveField());
    scalar inflow = 0;
    forAll(divPhi, celli)
    {
        if (full[celli] < 0.5)
        {
            inflow = max(inflow, -divPhi[celli]);
        }
    }
    inflow = returnReduce(inflow, maxOp<scalar>())*rateScale;
    if (inflow > VSMALL)
    {
        dt = min(dt, maxFillCo*hNow/inflow);
    }

    // through-flow Courant number with the last fluxes: outflow per unit area / thickness
    {
        const scalarField& Vc = mesh.V().field();
        const labelUList& own = mesh.owner();
        const labelUList& nei = mesh.neighbour();
        const scalarField& F = phi.primitiveField();
        scalarField outRate(mesh.nCells(), Zero);
        forAll(F, facei)
        {
            if (F[facei] > 0)
            {
                outRate[own[facei]] += F[facei]/Vc[own[facei]];
            }
            else
            {
                outRate[nei[facei]] -= F[facei]/Vc[nei[facei]];
            }
        }
        scalar co = 0;   // per second
        forAll(outRate, celli)
        {
            const scalar held = alpha[celli]*hNow;
            if (outRate[celli] > 0 && held > fillRoundOff*hNow)
            {
                co = max(co, outRate[celli]/held);
            }
        }
        co *= rateScale;
        if (co > VSMALL)
        {
            dt = min(dt, maxFlowCo/co);
        }
    }

    const scalar remaining = runTime.endTime().value() - t;
    if (remaining > 0)
    {
        dt = min(dt, remaining);
    }

    // landing gaps (the press closes: the gap falls monotonically over a step)
    scalar hLand = 0;
    forAll(alpha, celli)
    {
        if (full[celli] < 0.5 && contact[celli] < 0.5 && alpha[celli] < 1 - fullTolerance)
        {
            hLand = max(hLand, alpha[celli]*hNow);
        }
    }
    hLand = max(hLand, gSum(alpha.primitiveField()*cellArea)*hNow/mouldArea);
    if (hLand < hNow && gapFunction->value(t + dt) < hLand)
    {
        // largest dt' <= dt with h(t + dt') >= hLand
        scalar lo = 0, hi = dt;
        for (int i = 0; i < 60; ++i)
        {
            const scalar mid = 0.5*(lo + hi);
            if (gapFunction->value(t + mid) >= hLand) lo = mid; else hi = mid;
        }
        if (lo > 0)
        {
            dt = lo;
        }
    }
    runTime.setDeltaT(max(dt, SMALL));
}
