// Gap-averaged pressure, Reynolds lubrication equation with a free front:
//     div( h^3/(12 mu) grad p ) = h_dot + (1 - alpha^o) h^o/dt   in full cells,
// (h_dot the secant of the step, gapUpdate.H)
//     p = 0                                               elsewhere,
// whose source is h_dot in a full cell; a cell declared full slightly below 1 (alpha^o >=
// 1 - fullTolerance) fills in one step, so a full cell ends every step with alpha = 1 exactly
// (alphaEqn.H never leaves alpha above 1 beyond round-off: no excess to expel).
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
            const scalar dt = runTime.deltaTValue();
            source[celli] = hDot + (1 - alphaOld[celli])*hOld/dt;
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
