// Material state carried with the flow (upwind, conservative in alpha h s):
//     d(alpha h s)/dt + div(q s) = alpha h S,
// for the touching fraction c of the material (the part that touches both platens: 1 in a
// full cell, 0 in a charge the platen has not reached yet, the inflowing share in a cell of such
// a charge that the flow reaches), the bundle fraction phi (S = 0, Eq. (4.32)), the charge label
// (S = 0) and the logarithmic compression strain eps (S = c eps_dot, eps_dot = -h_dot/h,
// Eq. (4.13); integrated exactly over the step as ln(h^o/h), plus the strain a resting charge
// took between its touch and the step where its cell joins the full region).
{
    const scalar dt = runTime.deltaTValue();
    const scalarField volNew(alpha.primitiveField()*h);
    const scalarField volOld(alphaOld*hOld);

    // touching fraction before the step: a cell that became full at this step holds resting
    // material touched at the gap alpha^o h^o (its thickness) > h^o, strained by ln(alpha^o) since
    const scalarField cOld(contact.primitiveField());

    // contact first: the strain source uses its new value
    UPtrList<volScalarField> carried(4);
    carried.set(0, &contact);
    carried.set(1, &eps);
    carried.set(2, &phiB);
    carried.set(3, &tag);

    forAll(carried, k)
    {
        volScalarField& s = carried[k];
        const scalarField conv(fvc::div(phi, s, "div(phi,state)")().primitiveField());
        scalarField content(volOld*s.primitiveField() - dt*conv);
        if (&s == &eps)
        {
            content += volNew*contact.primitiveField()*Foam::log(hOld/h);
            forAll(content, celli)
            {
                if (full[celli] > 0.5 && cOld[celli] < 1 && alphaOld[celli] > 1)
                {
                    content[celli] +=
                        volOld[celli]*(1 - cOld[celli])*Foam::log(alphaOld[celli]);
                }
            }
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
        if (&s == &contact)
        {
            // all the material of a full cell touches both platens
            forAll(sf, celli)
            {
                if (full[celli] > 0.5)
                {
                    sf[celli] = 1;
                }
            }
            sf = min(max(sf, scalar(0)), scalar(1));
        }
        s.correctBoundaryConditions();
    }
}
