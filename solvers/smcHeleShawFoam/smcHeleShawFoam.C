/*---------------------------------------------------------------------------*\
  smcflow: smcHeleShawFoam

Application
    smcHeleShawFoam

Description
    Gap-averaged (Hele-Shaw) compression moulding of Sheet Molding Compound
    with the statistical-mechanics visco-friction model of the thesis
    (Eqs. (4.10)-(4.13), (5.1)-(5.4)).

    The mesh is the mould plane, one cell thick (front and back patches are
    'empty'); the platens close uniformly with the gap h(t) of
    constant/pressProperties. Each step:
      1. gap h and strain rate eps_dot = -h_dot/h                 (gapUpdate.H)
      2. Reynolds equation for the viscous pressure p on the full
         cells, p = 0 on the free front                            (pEqn.H)
      3. volume balance of the fill fraction alpha                (alphaEqn.H)
      4. transport of the material state (eps, phi, charge label)  (stateEqn.H)
      5. friction stress tau#, regime M and p_seg                  (frictionUpdate.H)
      6. platen force and history                                  (platenForce.H)
    The run ends at endTime or when the mould is full; the force of the final state is then
    logged once more (finalForce.H), so the history ends at the final gap.

    Output: the fields alpha.charge p pPlaten tauHash epsHash M pSeg phiFibre
    tag eps contact full U (docs/fields.md) at the
    write times, and postProcessing/heleShaw/history.dat (one line a step, at the
    state at its start, and a last line at the final state).

    Equations: docs/model_hele_shaw.md. SI units.
\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "Function1.H"
#include "OFstream.H"
#include "UPtrList.H"
#include "frictionModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Gap-averaged (Hele-Shaw) visco-friction solver for SMC compression"
        " moulding on a one-cell-thick mesh of the mould plane."
    );

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createMesh.H"
    #include "createFields.H"

    autoPtr<OFstream> historyPtr;
    if (Pstream::master())
    {
        const fileName dir(runTime.globalPath()/"postProcessing"/"heleShaw");
        mkDir(dir);
        historyPtr.reset(new OFstream(dir/"history.dat"));
        historyPtr()
            << "# time[s]\tgap[m]\tgapRate[m/s]\tepsDot[1/s]\tforce[N]\tforceViscous[N]"
            << "\tforceFriction[N]\tcontactArea[m2]\tvolume[m3]\tfullCells\tfreeCells"
            << "\tpSegMean[-]\ttauHashMean[Pa]" << endl;
    }
    auto historyFile = [&historyPtr]() -> OFstream& { return historyPtr(); };

    Info<< "\nStarting time loop\n" << endl;

    bool filled = false;
    while (runTime.run())
    {
        #include "setDeltaT.H"
        runTime++;
        Info<< "deltaT = " << runTime.deltaTValue() << nl
            << "Time = " << runTime.timeName() << nl << endl;

        alphaOld = alpha.primitiveField();

        #include "gapUpdate.H"
        forceTime = runTime.value() - runTime.deltaTValue();
        #include "pEqn.H"
        #include "frictionUpdate.H"
        #include "platenForce.H"
        #include "alphaEqn.H"
        #include "stateEqn.H"

        U = fvc::reconstruct(phi)/dimensionedScalar("h", dimLength, h);
        U.correctBoundaryConditions();

        if (nFreeCells == 0 || gMin(alpha.primitiveField()) >= 1 - fullTolerance)
        {
            filled = true;
            Info<< "The mould is full at t = " << runTime.value() << " s, gap h = "
                << h << " m: stopping." << endl;
            runTime.writeNow();
            break;
        }

        runTime.write();
        runTime.printExecutionTime(Info);
    }

    if (!filled)
    {
        runTime.writeNow();
    }

    #include "finalForce.H"

    if (Pstream::master())
    {
        OFstream status(runTime.globalPath()/"postProcessing"/"heleShaw"/"status.dat");
        status.precision(15);   // the final gap enters the volume balance of the summary
        status
            << "filled " << (filled ? 1 : 0) << nl
            << "endTime " << runTime.value() << nl
            << "gap " << h << nl;
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
