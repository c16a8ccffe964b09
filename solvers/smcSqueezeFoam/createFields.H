// Matrix pressure [Pa] and velocity [m/s] of the charge/air mixture
Info<< "Reading field p\n" << endl;
volScalarField p
(
    IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field U\n" << endl;
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

#include "createPhi.H"

// Charge (phase 1) and air (phase 2): constant/transportProperties, run-time
// selectable viscosity models as in interFoam.
Info<< "Reading transportProperties\n" << endl;
incompressibleTwoPhaseMixture mixture(U, phi);

volScalarField& alpha1(mixture.alpha1());
volScalarField& alpha2(mixture.alpha2());

const dimensionedScalar& rho1 = mixture.rho1();
const dimensionedScalar& rho2 = mixture.rho2();

// A non-physical viscosity or density is an input error, not a divergence later
{
    const scalar muCharge = min(mixture.nuModel1().nu()).value()*rho1.value();
    const scalar muAir = min(mixture.nuModel2().nu()).value()*rho2.value();

    if (muCharge <= 0 || muAir <= 0 || rho1.value() <= 0 || rho2.value() <= 0)
    {
        FatalIOErrorInFunction(mixture)
            << "Viscosities and densities must be positive: got mu("
            << mixture.phase1Name() << ") = " << muCharge << " Pa s, mu("
            << mixture.phase2Name() << ") = " << muAir << " Pa s, rho = "
            << rho1.value() << ", " << rho2.value() << " kg/m3."
            << nl << "Fix constant/transportProperties." << exit(FatalIOError);
    }
}

// Mixture density, registered as "rho" for the forces function object
volScalarField rho
(
    IOobject("rho", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    alpha1*rho1 + alpha2*rho2
);
rho.oldTime();

// Outer iteration of the creeping flow: system/fvSolution, dictionary creepingFlow
const dictionary& creepingDict = mesh.solutionDict().subDict("creepingFlow");
const label nOuterCorrectors
(
    creepingDict.lookupOrDefault<label>("nOuterCorrectors", 100)
);
const scalar pressureTolerance
(
    creepingDict.lookupOrDefault<scalar>("pressureTolerance", 1e-6)
);
// a step that does not converge is retried with half the time step, at most this often
const label maxTimeStepCuts
(
    creepingDict.lookupOrDefault<label>("maxTimeStepCuts", 4)
);
scalar dpRel = GREAT;
// time-step cuts of the run, and of the last accepted step (squeeze.dat, column cuts)
label nTimeStepCuts = 0;
label lastStepCuts = 0;
// worst accepted |dp|/|p| of the run (squeeze.dat, last column)
scalar worstResidual = 0;
// relative mobility of across-gap pressure modes (convergence rate only)
const scalar gapMobility
(
    creepingDict.lookupOrDefault<scalar>("gapMobility", 1.0)
);
const scalar mobilityFactor
(
    creepingDict.lookupOrDefault<scalar>("mobilityFactor", 2.0)
);

label pRefCell = 0;
scalar pRefValue = 0.0;
setRefCell(p, creepingDict, pRefCell, pRefValue);

// Pressure increment of the outer iteration: homogeneous version of p's conditions
wordList dpTypes(p.boundaryField().types());
forAll(dpTypes, patchi)
{
    if (!polyPatch::constraintType(mesh.boundary()[patchi].type()))
    {
        dpTypes[patchi] =
            p.boundaryField()[patchi].fixesValue() ? "fixedValue" : "zeroGradient";
    }
}
volScalarField dp
(
    IOobject("pIncrement", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar("zero", p.dimensions(), Zero),
    dpTypes
);
mesh.setFluxRequired(dp.name());

// Pressure and velocity of the previous time step: linear extrapolation in time
// gives the outer iteration a start an order of Delta t closer to the solution.
volScalarField pPrev("pPrev", p);
volVectorField UPrev("UPrev", U);
scalar deltaTPrev = -1;

// Absolute flux of the last iterate: after the mesh moves, the relative flux is
// rebuilt with the new mesh flux, so that VoF and fibre transport see a flux
// consistent with the swept volumes (an alpha = 1 cell stays exactly 1).
surfaceScalarField phiAbs("phiAbs", phi);

mesh.setFluxRequired(p.name());
mesh.setFluxRequired(alpha1.name());

// Scene switches and platen identification: constant/squeezeProperties
IOdictionary squeezeProperties
(
    IOobject
    (
        "squeezeProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// Free front of a charge smaller than the platens (VoF); off: the charge fills the gap
const Switch freeSurface(squeezeProperties.get<Switch>("freeSurface"));
