// Gap-averaged pressure, Reynolds lubrication equation with a free front:
//     div( h^3/(12 mu) grad p ) = h_dot - (alpha^o - 1) h^o/(n dt)   in full cells,
//     p = 0                                                  elsewhere,
// whose source is h_dot in a full cell and also expels, over n = fillRelaxation steps, the volume
// a cell received above its capacity when it filled up; the fill fraction keeps the exact volume
// balance (docs/model_hele_shaw.md). A cell declared full slightly below 1 fills in one step.
// The front is placed inside the partially filled neighbour (ghost-fluid distance
// (1/2 + alpha_N) of the centre spacing) so that p = 0 sits on the front, not on a cell centre.
{
    // Cells that reached the gap become full; a full cell stays full while the press closes.
    forAll(full, celli)
    {
        if (alpha[celli] >= 1 - fullTolerance)
        {
            full[celli] = 1;
        }
    }
    full.correctBoundaryConditions();

    const scalar gapConductance = pow3(hOld)/(12*mu);

    surfaceScalarField gammaf
    (
        IOobject("gammaf", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar("gapConductance", dimVolume/(dimPressure*dimTime), gapConductance)
    );

    const labelUList& own = mesh.owner();
    const labelUList& nei = mesh.neighbour();
    forAll(own, facei)
    {
        const label P = own[facei];
        const label N = nei[facei];
        const bool fullP = full[P] > 0.5;
        const bool fullN = full[N] > 0.5;
        if (fullP != fullN)
        {
            const scalar aFront = min(max(fullP ? alpha[N] : alpha[P], scalar(0)), scalar(1));
            gammaf[facei] = gapConductance/(0.5 + aFront);
        }
    }

    volScalarField source
    (
        IOobject("source", runTime.timeName(), mesh),
        mesh,
        dimensionedScalar(dimVelocity, Zero)
    );
    DynamicList<label> freeCells(mesh.nCells());
    label nFull = 0;
    forAll(full, celli)
    {
        if (full[celli] > 0.5)
        {
            // -h_dot, and the volume a cell received above its capacity when it filled up,
            // expelled over fillRelaxation steps (at once it would kick the pressure)
            const scalar dt = runTime.deltaTValue();
            const scalar excess = max(alphaOld[celli] - 1, scalar(0))*hOld;
            source[celli] =
                (h - hOld)/dt + (1 - alphaOld[celli])*hOld/dt*pos0(1 - alphaOld[celli])
              - excess/(fillRelaxation*dt);
            ++nFull;
        }
        else
        {
            freeCells.append(celli);
        }
    }
    nFullCells = returnReduce(nFull, sumOp<label>());
    nFreeCells = returnReduce(freeCells.size(), sumOp<label>());

    if (nFullCells == 0)
    {
        p = dimensionedScalar(dimPressure, Zero);
        phi = dimensionedScalar(phi.dimensions(), Zero);
    }
    else
    {
        fvScalarMatrix pEqn
        (
            fvm::laplacian(gammaf, p) == source
        );
        pEqn.setValues(freeCells, scalarList(freeCells.size(), Zero));
        pEqn.solve();
        // the iterative solver leaves round-off in the eliminated cells: make them exactly 0,
        // so that no flux appears between free cells
        forAll(freeCells, i)
        {
            p[freeCells[i]] = 0;
        }
        p.correctBoundaryConditions();
        // not pEqn.flux(): setValues removed the coefficients of the faces to the free cells,
        // which are exactly the faces the material flows through into the front
        phi = -gammaf*fvc::snGrad(p)*mesh.magSf();
    }
}
