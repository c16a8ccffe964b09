// Volume balance of each cell of the gap (gap-averaged continuity, docs/model_hele_shaw.md):
//     d(alpha h)/dt + div(q) = 0   ->   alpha h = alpha^o h^o - dt div(phi),
// exact in the discrete sense (phi is a face flux: what leaves a cell enters its neighbour).
// A front cell may receive more than its room in one step; its excess spills within the step
// into its neighbours (those with room first, in proportion to their room: downstream, the
// full region has none), cascading until every cell holds at most its capacity h. The spill is
// a face transfer too, so the volume stays conserved, and the states it carries go with it
// (stateEqn.H replays the same transfers on the contents): 0 <= alpha <= 1 to round-off.
{
    const scalar dt = runTime.deltaTValue();
    const scalarField divPhi(fvc::div(phi)().primitiveField());

    // material thickness alpha h of each cell after the gap flux, m
    scalarField vol(alphaOld*hOld - dt*divPhi);
    forAll(vol, celli)
    {
        if (vol[celli] < 0)
        {
            // a free cell never loses material (p = 0 there, p >= 0 in the closing press):
            // anything beyond round-off is a wrong flux, not a state to clip
            if (vol[celli] < -fillRoundOff*h)
            {
                FatalErrorInFunction
                    << "negative material volume in cell " << celli << " at step "
                    << runTime.timeIndex() << " (t = " << runTime.value() << " s): alpha h = "
                    << vol[celli] << " m" << exit(FatalError);
            }
            vol[celli] = 0;
        }
    }
    volAfterFlux = vol;

    // Spill of the excess above the capacity h (Jacobi sweeps: the result does not depend on
    // the cell numbering, a mirrored mesh gives the mirrored fill)
    const labelListList& cellCells = mesh.cellCells();
    const labelUList& own = mesh.owner();
    const labelUList& nei = mesh.neighbour();
    const scalarField& F = phi.primitiveField();
    spillSweepStart.clear();
    spillDonor.clear();
    spillFraction.clear();
    spillReceiverStart.clear();
    spillReceiver.clear();
    spillShare.clear();
    nSpillSweeps = 0;
    spilledVolume = 0;

    scalarField dv(vol.size(), Zero);
    for (label sweep = 0; ; ++sweep)
    {
        bool any = false;
        dv = 0;
        spillSweepStart.append(spillDonor.size());
        forAll(vol, P)
        {
            const scalar E = vol[P] - h;
            if (E <= fillRoundOff*h)
            {
                continue;
            }
            any = true;
            const labelList& nbrs = cellCells[P];
            scalar room = 0;
            for (const label N : nbrs)
            {
                room += max(h - vol[N], scalar(0));
            }
            // what the room of the neighbours cannot take passes on downstream: along the
            // cell's own outflow (towards the front through the full region, where the
            // pressure falls, so the cascade cannot cycle), else through the free neighbours,
            // else through all
            const labelList& faces = mesh.cells()[P];
            scalar outF = 0;
            for (const label f : faces)
            {
                if (mesh.isInternalFace(f))
                {
                    outF += max(own[f] == P ? F[f] : -F[f], scalar(0));
                }
            }
            label nFree = 0;
            for (const label N : nbrs)
            {
                if (full[N] < 0.5) ++nFree;
            }
            const scalar toRoom = min(E, room);
            const scalar toPass = E - toRoom;

            spillDonor.append(P);
            spillFraction.append(E/vol[P]);
            spillReceiverStart.append(spillReceiver.size());
            auto give = [&](const label N, const scalar share)
            {
                if (share > 0)
                {
                    spillReceiver.append(N);
                    spillShare.append(share/E);
                    dv[N] += share;
                }
            };
            for (const label N : nbrs)
            {
                give(N, room > 0 ? toRoom*max(h - vol[N], scalar(0))/room : 0);
            }
            if (toPass > 0)
            {
                if (outF > 0)
                {
                    for (const label f : faces)
                    {
                        if (!mesh.isInternalFace(f)) continue;
                        const scalar out = own[f] == P ? F[f] : -F[f];
                        if (out > 0)
                        {
                            give(own[f] == P ? nei[f] : own[f], toPass*out/outF);
                        }
                    }
                }
                else if (nFree > 0)
                {
                    for (const label N : nbrs)
                    {
                        if (full[N] < 0.5) give(N, toPass/nFree);
                    }
                }
                else if (nbrs.size())
                {
                    for (const label N : nbrs)
                    {
                        give(N, toPass/nbrs.size());
                    }
                }
                else
                {
                    FatalErrorInFunction
                        << "cell " << P << " has no neighbour to spill into" << exit(FatalError);
                }
            }
            dv[P] -= E;
            spilledVolume += E*cellArea[P];
        }
        if (!any)
        {
            spillSweepStart.remove();
            break;
        }
        vol += dv;
        nSpillSweeps = sweep + 1;
        if (nSpillSweeps > maxSpillSweeps)
        {
            FatalErrorInFunction
                << "the fill of step " << runTime.timeIndex() << " (t = " << runTime.value()
                << " s, gap " << h << " m) does not fit the cavity: excess "
                << gMax(vol - h) << " m after " << nSpillSweeps << " spill sweeps."
                << " The material volume exceeds the mould's capacity at this gap (the"
                << " mould is full: end the stroke earlier)." << exit(FatalError);
        }
    }
    spillReceiverStart.append(spillReceiver.size());

    scalarField& a = alpha.primitiveFieldRef();
    a = vol/h;
    alpha.correctBoundaryConditions();

    if (nSpillSweeps > 0)
    {
        Info<< "Fill: spilled " << spilledVolume << " m3 in " << nSpillSweeps
            << " sweeps; alpha in [" << gMin(a) << ", " << gMax(a) << "]" << endl;
    }
}
