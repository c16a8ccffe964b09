// Time step: the gap may change by at most maxGapStep h per step, a cell off the full region
// may receive at most maxFillCo of its capacity per step (fill Courant number), deltaT may grow
// by at most 20 % per step, and the step ends on the end time.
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
    inflow = returnReduce(inflow, maxOp<scalar>());
    if (mag(hDot) > VSMALL)
    {
        inflow *= max(rate/mag(hDot), scalar(1));
    }
    if (inflow > VSMALL)
    {
        dt = min(dt, maxFillCo*hNow/inflow);
    }

    const scalar remaining = runTime.endTime().value() - t;
    if (remaining > 0)
    {
        dt = min(dt, remaining);
    }
    runTime.setDeltaT(max(dt, SMALL));
}
