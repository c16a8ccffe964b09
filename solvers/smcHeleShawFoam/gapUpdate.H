// Gap of the press at the new time and the compression strain rate eps_dot = -h_dot/h
// (Eq. (4.12)) at the start of the step; h_dot is the secant over the step so that the volume
// balance is exact. The scheme is explicit in the front: the pressure, the friction and the
// force are those of the state at the start of the step (gap hOld, fill alphaOld), the fill
// and the material state are then advanced to the end of the step.
{
    hOld = h;
    h = gapFunction->value(runTime.value());
    if (h <= 0)
    {
        FatalErrorInFunction
            << "gap h = " << h << " m at t = " << runTime.value()
            << " s: the press profile must keep h > 0" << exit(FatalError);
    }
    hDot = (h - hOld)/runTime.deltaTValue();
    epsDot = -hDot/hOld;
}
