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

    // the advancing front touches both platens: it is in contact from its first inflow
    // (more than round-off: 1e-9 of the gap in one step)
    forAll(contact, celli)
    {
        if (full[celli] > 0.5 || -runTime.deltaTValue()*divPhi[celli] > 1e-9*h)
        {
            contact[celli] = 1;
        }
    }
    contact.correctBoundaryConditions();
}
