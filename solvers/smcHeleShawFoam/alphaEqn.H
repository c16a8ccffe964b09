// Volume balance of each cell of the gap (gap-averaged continuity, docs/model_hele_shaw.md):
//     d(alpha h)/dt + div(q) = 0   ->   alpha = (alpha^o h^o - dt div(phi))/h,
// exact in the discrete sense: the total volume changes only by the solver residual.
{
    const scalarField divPhi(fvc::div(phi)().primitiveField());
    scalarField& a = alpha.primitiveFieldRef();
    a = (alphaOld*hOld - runTime.deltaTValue()*divPhi)/h;
    // round-off below zero in cells without material
    a = max(a, scalar(0));
    alpha.correctBoundaryConditions();

}
