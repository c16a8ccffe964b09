// Material state carried with the flow (upwind, conservative in alpha h s):
//     d(alpha h s)/dt + div(q s) = alpha h S,
// for the bundle fraction phi (S = 0, Eq. (4.32)), the charge label (S = 0) and the
// logarithmic compression strain eps (S = eps_dot = -h_dot/h where the material touches both
// platens, Eq. (4.13); integrated exactly over the step as ln(h^o/h)).
{
    const scalar dt = runTime.deltaTValue();
    const scalarField volNew(alpha.primitiveField()*h);
    const scalarField volOld(alphaOld*hOld);

    UPtrList<volScalarField> carried(3);
    carried.set(0, &eps);
    carried.set(1, &phiB);
    carried.set(2, &tag);

    forAll(carried, k)
    {
        volScalarField& s = carried[k];
        const scalarField conv(fvc::div(phi, s, "div(phi,state)")().primitiveField());
        scalarField content(volOld*s.primitiveField() - dt*conv);
        if (&s == &eps)
        {
            content += volNew*contact.primitiveField()*Foam::log(hOld/h);
        }
        scalarField& sf = s.primitiveFieldRef();
        forAll(sf, celli)
        {
            // a cell with a round-off volume keeps its state: its content is meaningless
            if (volNew[celli] > 1e-9*h)
            {
                sf[celli] = content[celli]/volNew[celli];
            }
        }
        s.correctBoundaryConditions();
    }
}
