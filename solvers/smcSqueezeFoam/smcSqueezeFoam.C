/*---------------------------------------------------------------------------*\
  smcflow -- smcSqueezeFoam

Application
    smcSqueezeFoam

Description
    Gap-resolved squeeze flow of a Sheet Molding Compound charge between a
    fixed and a moving platen, with the statistical-mechanics visco-friction
    model of the smcflow thesis (Eqs. (4.10)-(4.13), (5.1)-(5.4)).

    Structure follows v1912 interFoam: an incompressible two-phase mixture
    (charge / air) whose interface is captured with VoF + MULES, on a
    dynamic mesh squeezed by the moving platen.  Differences, all on purpose:

    - creeping flow (Re << 1): the convective inertia is dropped, the unsteady
      term rho dU/dt is kept (negligible, it conditions the momentum matrix);
    - no gravity, no surface tension;
    - the fibre network friction tau# = H K eps# epsDot acts as a scalar
      stress field (thesis Eq. (4.39)); it is carried by the mixture stress
      p = pMatrix + tau#, which is what the platens feel;
    - optional mesostructure evolution (5.3)-(5.4) and segregation transport of
      the fibre fraction with the flowing fraction (1 - pSeg) of local states
      (5.1)-(5.2).

    Every mechanism is switched in constant/squeezeProperties; a switched-off
    mechanism costs nothing.  The field equations are derived in
    docs/model.md of smcflow.

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "dynamicFvMesh.H"
#include "CMULES.H"
#include "incompressibleTwoPhaseMixture.H"
#include "OFstream.H"
#include "upwind.H"
#include "frictionModel.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Squeeze flow of an SMC charge between platens (smcflow):"
        " creeping VoF flow with the visco-friction model of the fibre network."
    );

    #include "postProcess.H"

    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createDynamicFvMesh.H"
    #include "initContinuityErrs.H"
    #include "createTimeControls.H"
    #include "createFields.H"
    #include "createPlaten.H"
    #include "createPlatenMotion.H"
    #include "createFriction.H"
    #include "createDiagnostics.H"

    Info<< "\nStarting time loop\n" << endl;

    // Cut-and-retry: a step whose creeping flow does not converge in
    // nOuterCorrectors is taken back (time, platen, U, p, fluxes, VoF) and
    // retried with half the time step, up to maxTimeStepCuts times; the rest of
    // the original step is then covered with the cut step, and the step after
    // it returns to the scheduled one. Only the affine platen motion can be
    // taken back (its points are recomputed from the start of the step).
    scalar cutTarget = -1;      // end time of the step being covered by cut steps
    scalar dtScheduled = runTime.deltaTValue();
    bool pendingWrite = false;  // a write time fell on a step that was cut

    while (runTime.run())
    {
        #include "readTimeControls.H"

        if (freeSurface)
        {
            #include "CourantNo.H"
            #include "setDeltaT.H"
        }

        if (cutTarget > 0)
        {
            runTime.setDeltaT
            (
                min(runTime.deltaTValue(), cutTarget - runTime.value()),
                false
            );
        }
        else
        {
            dtScheduled = runTime.deltaTValue();
        }

        #include "saveStepStart.H"

        label stepCuts = 0;
        bool converged = false;
        while (true)
        {
            ++runTime;

            Info<< "Time = " << runTime.timeName() << nl << endl;

            // The moving platen squeezes the mesh
            #include "platenMotion.H"

            if (mesh.moving())
            {
                phi = phiAbs;
                fvc::makeRelative(phi, U);
            }

            #include "platenKinematics.H"

            #include "extrapolateStart.H"

            // --- Creeping-flow outer loop: momentum, then pressure (pEqn.H).
            // A step that does not reach pressureTolerance is never accepted.
            converged = false;
            for (label outer = 0; outer < nOuterCorrectors; ++outer)
            {
                if (freeSurface && outer == 0)
                {
                    #include "alphaEqn.H"
                }

                #include "UEqn.H"
                #include "pEqn.H"

                if (dpRel < pressureTolerance)
                {
                    Info<< "Creeping flow converged in " << outer + 1
                        << " iterations, |dp|/|p| = " << dpRel << endl;
                    converged = true;
                    break;
                }
            }
            if (converged)
            {
                break;
            }
            if (stepCuts >= maxTimeStepCuts || !affineMotion)
            {
                FatalErrorInFunction
                    << "creeping flow not converged at step " << runTime.timeIndex()
                    << " (t = " << runTime.value() << " s, gap = " << gap
                    << " m): |dp|/|p| = " << dpRel << " after " << nOuterCorrectors
                    << " iterations, tolerance " << pressureTolerance << ", with the"
                    << " time step cut " << stepCuts << " times to "
                    << runTime.deltaTValue() << " s"
                    << (affineMotion ? "" : " (a dynamicMesh motion is not retried)")
                    << nl
                    << "    Raise creepingFlow.nOuterCorrectors or pressureTolerance in"
                    << " system/fvSolution, or take more time steps."
                    << exit(FatalError);
            }

            // Take the step back and retry it with half the time step
            pendingWrite = pendingWrite || runTime.writeTime();
            const scalar dtFailed = runTime.deltaTValue();
            const scalar dpFailed = dpRel;
            #include "restoreStepStart.H"
            if (cutTarget < 0)
            {
                cutTarget = stepStartTime + dtFailed;
            }
            runTime.setDeltaT(0.5*dtFailed, false);
            ++stepCuts;
            ++nTimeStepCuts;
            Info<< "Retry: creeping flow not converged at t = "
                << stepStartTime + dtFailed << " s (|dp|/|p| = " << dpFailed
                << " after " << nOuterCorrectors << " iterations): time step cut to "
                << runTime.deltaTValue() << " s (cut " << stepCuts << " of at most "
                << maxTimeStepCuts << ")" << endl;
        }
        worstResidual = max(worstResidual, dpRel);
        lastStepCuts = stepCuts;

        if (friction)
        {
            #include "frictionUpdate.H"
        }

        #include "writeDiagnostics.H"

        // the step that was cut is covered: back to the scheduled time step
        bool forceWrite = false;
        if (cutTarget > 0 && runTime.value() >= cutTarget - 1e-9*dtScheduled)
        {
            cutTarget = -1;
            runTime.setDeltaT(dtScheduled, false);
            forceWrite = pendingWrite;
            pendingWrite = false;
        }

        if (forceWrite)
        {
            runTime.writeNow();
        }
        else
        {
            runTime.write();
        }

        runTime.printExecutionTime(Info);
    }

    Info<< "Time-step cuts: " << nTimeStepCuts << nl << "End\n" << endl;

    return 0;
}


// ************************************************************************* //
