// Platen force of the final state (the gap h at the end time, the fill and the material state
// advanced to it). The time loop is explicit: each step logs the force of the state at its start
// (platenForce.H), so without this last evaluation the history would end one step above the
// final gap. The pressure and the friction are evaluated with the closing speed of the last step
// (h_dot, eps_dot = -h_dot/h); nothing is advanced and nothing more is written to the time
// folders (their fields stay those of the last step).
{
    hOld = h;
    epsDot = -hDot/h;
    alphaOld = alpha.primitiveField();
    forceTime = runTime.value();
    #include "pEqn.H"
    #include "frictionUpdate.H"
    #include "platenForce.H"
}
