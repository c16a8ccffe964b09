// Material state carried with the flow (upwind, conservative in alpha h s):
//     d(alpha h s)/dt + div(q s) = alpha h S,
// for the touching fraction c of the material (the part that touches both platens: 1 in a
// full cell, 0 in a charge the platen has not reached yet, the inflowing share in a cell of such
// a charge that the flow reaches), the bundle fraction phi (S = 0, Eq. (4.32)), the charge label
// (S = 0) and the logarithmic compression strain eps (S = c eps_dot, eps_dot = -h_dot/h,
// Eq. (4.13); integrated exactly over the step as ln(h^o/h)).
//
// Each state is the ratio of two contents carried on the same face fluxes: the content
// alpha h s and the material alpha h of alphaEqn.H. Upwind, a cell's new state is then a convex
// combination of the old states of itself and its upwind neighbours as long as no cell sends
// out more material than it holds within a (sub-)step: the transport is sub-cycled so that
// this through-flow Courant number stays <= 1 in every cell, full cells included, whatever
// the divergence of the flux. The spill of alphaEqn.H is then replayed on the contents
// (a spilled volume carries the state of its donor). So c, phi, the label stay within the
// bounds of their initial values to round-off.
{
    const scalar dt = runTime.deltaTValue();
    const label nCells = mesh.nCells();
    const scalarField volOld(alphaOld*hOld);
    const scalarField& volNew = alpha.primitiveField();   // alpha, times h below
    const scalarField& Vc = mesh.V().field();
    const labelUList& own = mesh.owner();
    const labelUList& nei = mesh.neighbour();
    const scalarField& F = phi.primitiveField();

    // outflow of each cell per unit area, m/s (the flux's internal faces; walls carry none)
    scalarField outRate(nCells, Zero);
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
    scalar courant = 0;
    forAll(outRate, celli)
    {
        if (outRate[celli] > 0)
        {
            const scalar held = min(volOld[celli], volAfterFlux[celli]);
            courant = max(courant, dt*outRate[celli]/max(held, fillRoundOff*h));
        }
    }
    flowCourant = courant;
    const label nSub = max(label(1), label(std::ceil(courant*(1 - 1e-12))));
    const scalar tau = dt/nSub;

    UPtrList<volScalarField> carried(4);
    carried.set(0, &contact);
    carried.set(1, &eps);
    carried.set(2, &phiB);
    carried.set(3, &tag);

    // contents alpha h s
    List<scalarField> content(carried.size());
    forAll(carried, k)
    {
        content[k] = volOld*carried[k].primitiveField();
    }

    scalarField s(nCells);
    for (label sub = 0; sub < nSub; ++sub)
    {
        const scalarField volK(volOld + (scalar(sub)/nSub)*(volAfterFlux - volOld));
        forAll(carried, k)
        {
            const scalarField& s0 = carried[k].primitiveField();
            forAll(s, celli)
            {
                s[celli] = volK[celli] > fillRoundOff*h ? content[k][celli]/volK[celli] : s0[celli];
            }
            scalarField& ck = content[k];
            forAll(F, facei)
            {
                const label P = own[facei];
                const label N = nei[facei];
                const scalar carriedF = tau*F[facei]*(F[facei] > 0 ? s[P] : s[N]);
                ck[P] -= carriedF/Vc[P];
                ck[N] += carriedF/Vc[N];
            }
        }
    }

    // the spill of alphaEqn.H, sweep by sweep (Jacobi: each sweep moves shares of the
    // contents at its start)
    scalarField dc(nCells);
    forAll(carried, k)
    {
        scalarField& ck = content[k];
        for (label sweep = 0; sweep < spillSweepStart.size(); ++sweep)
        {
            const label d0 = spillSweepStart[sweep];
            const label d1 =
                sweep + 1 < spillSweepStart.size() ? spillSweepStart[sweep + 1] : spillDonor.size();
            dc = 0;
            for (label d = d0; d < d1; ++d)
            {
                const label P = spillDonor[d];
                const scalar moved = spillFraction[d]*ck[P];
                dc[P] -= moved;
                for (label r = spillReceiverStart[d]; r < spillReceiverStart[d + 1]; ++r)
                {
                    dc[spillReceiver[r]] += spillShare[r]*moved;
                }
            }
            ck += dc;
        }
    }

    forAll(carried, k)
    {
        volScalarField& sk = carried[k];
        scalarField& sf = sk.primitiveFieldRef();
        forAll(sf, celli)
        {
            // a cell with a round-off volume keeps its state: its content is meaningless
            const scalar v = volNew[celli]*h;
            if (v > 1e-9*h)
            {
                sf[celli] = content[k][celli]/v;
            }
        }
        if (&sk == &contact)
        {
            // all the material of a full cell touches both platens
            forAll(sf, celli)
            {
                if (full[celli] > 0.5)
                {
                    sf[celli] = 1;
                }
            }
            // round-off of the convex combination
            sf = min(max(sf, scalar(0)), scalar(1));
        }
        if (&sk == &eps)
        {
            // the touching material is strained by ln(h^o/h) over the step
            forAll(sf, celli)
            {
                if (volNew[celli]*h > 1e-9*h)
                {
                    sf[celli] += contact[celli]*Foam::log(hOld/h);
                }
            }
        }
        sk.correctBoundaryConditions();
    }

    // the written bundle fraction per cell volume
    phiFibre.primitiveFieldRef() = alpha.primitiveField()*phiB.primitiveField();
    phiFibre.correctBoundaryConditions();

    if (nSub > 1)
    {
        Info<< "States: " << nSub << " sub-cycles (through-flow Courant " << courant << ")"
            << endl;
    }
}
