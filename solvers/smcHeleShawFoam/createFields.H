// Fields and parameters of the gap-averaged (Hele-Shaw) visco-friction model.
// SI units. See docs/model_hele_shaw.md for the equations and their thesis sources.

// The gap-averaged pressure solve loops over faces of this processor only
if (Pstream::parRun())
{
    FatalErrorInFunction
        << "smcHeleShawFoam runs serially only (its front and face loops are not"
        << " parallel): run it without -parallel (smcflow does)." << exit(FatalError);
}

Info<< "Reading constant/smcProperties\n" << endl;

// Read once at the start: the viscosity is cached into the pressure conductance
IOdictionary smcProperties
(
    IOobject
    (
        "smcProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// Viscosity mu of the compound, Pa s (Eq. (4.12)); dimensions checked if given
const scalar mu(dimensionedScalar("mu", dimPressure*dimTime, smcProperties).value());
if (!(mu > 0))
{
    FatalIOErrorInFunction(smcProperties)
        << "mu = " << mu << " Pa s: the gap flow needs a viscosity > 0"
        << exit(FatalIOError);
}

// Friction of the fibre network: the run-time selected model of libsmcFrictionModels,
// constant/frictionProperties (the same dictionary as smcSqueezeFoam's)
#include "createFrictionModel.H"
frictionLaw.describe(Info);
Info<< endl;

Info<< "Reading constant/pressProperties\n" << endl;

IOdictionary pressProperties
(
    IOobject
    (
        "pressProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);

// Gap between the platens h(t), m
autoPtr<Function1<scalar>> gapFunction
(
    Function1<scalar>::New("gap", pressProperties)
);
// A cell becomes full (joins the pressure problem) when alpha >= 1 - fullTolerance
const scalar fullTolerance
(
    pressProperties.lookupOrDefault<scalar>("fullTolerance", 1e-6)
);

// Time-step limits: gap change per step (fraction of h) and fill Courant number
const scalar maxGapStep
(
    runTime.controlDict().lookupOrDefault<scalar>("maxGapStep", 0.005)
);
const scalar maxFillCo
(
    runTime.controlDict().lookupOrDefault<scalar>("maxFillCo", 0.25)
);
// Through-flow Courant number of the state transport (material sent out of a cell per step /
// material it holds): limits the time step from the last fluxes; stateEqn.H sub-cycles the
// transport if a step's own flux exceeds 1 anyway, so the states stay bounded
const scalar maxFlowCo
(
    runTime.controlDict().lookupOrDefault<scalar>("maxFlowCo", 1)
);
const scalar maxDeltaT
(
    runTime.controlDict().lookupOrDefault<scalar>("maxDeltaT", GREAT)
);

// Mesh depth (one cell thick, arbitrary): real in-plane area of a cell is V/depth
const scalar depth(mesh.bounds().span().z());
const scalarField cellArea(mesh.V().field()/depth);

scalar h(gapFunction->value(runTime.value()));
scalar hOld(h);
scalar hDot(0);
scalar epsDot(0);
// time of the state whose platen force platenForce.H logs (the start of the step; see finalForce.H)
scalar forceTime(runTime.value());

Info<< "Reading field alpha.charge (fill fraction of the gap)\n" << endl;
// the charge's volume fraction of the cell, as smcSqueezeFoam's alpha.charge (docs/fields.md)
volScalarField alpha
(
    IOobject("alpha.charge", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

Info<< "Reading field p (gap-averaged viscous pressure)\n" << endl;
volScalarField p
(
    IOobject("p", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);



// Bundle volume per cell volume phiFibre = alpha phi (Eq. (4.32)), as smcSqueezeFoam's
// (docs/fields.md); the state carried with the material is its own bundle fraction
// phi = phiFibre/alpha, a ratio of contents (stateEqn.H)
volScalarField phiFibre
(
    IOobject("phiFibre", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);
volScalarField phiB
(
    IOobject("phiMaterial", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    phiFibre
);
forAll(phiB, celli)
{
    phiB[celli] = alpha[celli] > 0 ? phiFibre[celli]/alpha[celli] : 0;
}
phiB.correctBoundaryConditions();

// Charge label (1, 2, ...) carried by the material: weld lines are where labels meet
volScalarField tag
(
    IOobject("tag", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE),
    mesh
);

// Logarithmic compression strain eps = ln(h_contact/h) of the material (Eq. (4.13))
volScalarField eps
(
    IOobject("eps", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);

// 1 where the gap is full of material (pressure solved), sticky: full cells stay full
volScalarField full
(
    IOobject("full", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    pos0(alpha - (1 - fullTolerance))
);

// Fraction of the material of a cell that touches both platens (1 in full cells and the
// advancing front, 0 in charges the platen has not reached yet), carried with the flow
volScalarField contact
(
    IOobject("contact", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    full
);

// Derived state, written for post-processing
volScalarField epsHash
(
    IOobject("epsHash", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);
volScalarField tauHash
(
    IOobject("tauHash", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimPressure, Zero)
);
volScalarField M
(
    IOobject("M", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);
volScalarField pSeg
(
    IOobject("pSeg", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimless, Zero)
);
// Normal stress on the platens p + tau# (Eq. (HS-4)), as smcSqueezeFoam's pPlaten
volScalarField pPlaten
(
    IOobject("pPlaten", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar(dimPressure, Zero)
);
volVectorField U
(
    IOobject("U", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
    mesh,
    dimensionedVector(dimVelocity, Zero)
);

// Gap flux: phi_f = q.n |S_f| with q the gap-integrated flow rate per unit width, so that
// fvc::div(phi) is the in-plane divergence of q (m/s) whatever the mesh depth.
surfaceScalarField phi
(
    IOobject("phi", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::NO_WRITE),
    mesh,
    dimensionedScalar(dimVolume*dimLength/dimTime, Zero)
);

// Fill fraction at the start of the step (the volume balance is written on it)
scalarField alphaOld(alpha.primitiveField());

// Fill bookkeeping of a step (alphaEqn.H -> stateEqn.H): the material thickness alpha h after
// the gap flux, and the spill of the excess above the capacity as Jacobi sweeps of transfers
// (donor, fraction of its content, receivers with their shares)
scalarField volAfterFlux(alphaOld*h);
DynamicList<label> spillSweepStart, spillDonor, spillReceiverStart, spillReceiver;
DynamicList<scalar> spillFraction, spillShare;
label nSpillSweeps = 0;
scalar spilledVolume = 0;
scalar flowCourant = 0;
// relative round-off of a thickness (alpha h) and the sweep limit of the spill
const scalar fillRoundOff = 1e-13;
const label maxSpillSweeps(max(label(1000), 10*mesh.nCells()));
// in-plane area of the mould, m^2
const scalar mouldArea(gSum(cellArea));

label nFullCells = 0;
label nFreeCells = mesh.nCells();

// Volume of material in the gap, m^3 (conserved)
scalar chargeVolume0(gSum(alpha.primitiveField()*cellArea)*h);
Info<< "Initial gap h = " << h << " m, material volume = " << chargeVolume0 << " m^3\n"
    << endl;
