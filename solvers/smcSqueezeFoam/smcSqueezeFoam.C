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

    while (runTime.run())
    {
        #include "readTimeControls.H"

        if (freeSurface)
        {
            #include "CourantNo.H"
            #include "setDeltaT.H"
        }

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
        // A step that does not reach pressureTolerance is never accepted: the
        // run stops with a fatal error that quotes the step (the moving mesh
        // cannot be taken back to cut the step; rerun with more steps or a
        // looser pressureTolerance, see docs/openfoam.md).
        bool converged = false;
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
        if (!converged)
        {
            FatalErrorInFunction
                << "creeping flow not converged at step " << runTime.timeIndex()
                << " (t = " << runTime.value() << " s, gap = " << gap
                << " m): |dp|/|p| = " << dpRel << " after " << nOuterCorrectors
                << " iterations, tolerance " << pressureTolerance << nl
                << "    Raise creepingFlow.nOuterCorrectors or pressureTolerance in"
                << " system/fvSolution, or take more time steps."
                << exit(FatalError);
        }
        worstResidual = max(worstResidual, dpRel);

        if (friction)
        {
            #include "frictionUpdate.H"
        }

        #include "writeDiagnostics.H"

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
