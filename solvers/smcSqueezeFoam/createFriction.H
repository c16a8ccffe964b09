// Friction of the fibre network: the run-time selected model of
// libsmcFrictionModels (constant/frictionProperties, the same dictionary as
// smcHeleShawFoam's), applied to the local state of every cell:
//   tau#  = H K eps# epsDot             friction stress, Eqs. (4.10)-(4.11)
//   eps#  = model(eps, phi)             network strain from the strain since
//                                       contact eps and the bundle fraction phi
//   M     = p+ / tau#                   local viscous / friction stress, Eq. (5.1)
//   pSeg  = (M + 1) exp(-M)             fraction of states that cannot flow, Eq. (5.2)
// The fibres (squeezeProperties, sub-dictionary "fibres"): bundle fraction
// phi0 at contact, segregation transport (fibreEqn.H) and its packing limit.
// Segregation moves the fibres; it never changes the law they obey.
#include "createFrictionModel.H"

const dictionary& fibreDict = squeezeProperties.subOrEmptyDict("fibres");

const bool friction(frictionLaw.active());
const Switch segregation
(
    friction && fibreDict.lookupOrDefault<Switch>("segregation", false)
);
// slip of the segregated states (off: the fibres ride with the flowing states only,
// a verification switch: segregation then equals no segregation)
const Switch segregationSlip(fibreDict.lookupOrDefault<Switch>("slip", true));

// initial bundle fraction phi0 (Eq. (4.32)) and its packing limit phi <= phiMax <= 1
const scalar phi0(friction ? fibreDict.get<scalar>("phi0") : 0);
const scalar phiMax(fibreDict.lookupOrDefault<scalar>("phiMax", 1.0));

if (friction && (phi0 <= 0 || phiMax <= phi0 || phiMax > 1))
{
    FatalIOErrorInFunction(fibreDict)
        << "fibres: expected 0 < phi0 < phiMax <= 1; got phi0 = " << phi0
        << ", phiMax = " << phiMax << exit(FatalIOError);
}

if (friction)
{
    frictionLaw.describe(Info);
    Info<< nl << "Fibres: phi0 = " << phi0 << ", eps#0 = "
        << frictionLaw.epsHash0(phi0) << ", segregation " << segregation
        << " (slip " << segregationSlip << ")" << endl;
}
else
{
    Info<< "No fibre-network friction (Newtonian charge)" << endl;
}

// Patch types of the diagnostic fields: zero gradient, constraint types kept
wordList diagTypes(mesh.boundary().size(), "zeroGradient");
wordList sumTypes(mesh.boundary().size(), "calculated");
forAll(mesh.boundary(), patchi)
{
    const word& t = mesh.boundary()[patchi].type();
    if (polyPatch::constraintType(t))
    {
        diagTypes[patchi] = t;
        sumTypes[patchi] = t;
    }
}

auto diagField = [&](const word& name, const dimensionSet& dims)
{
    return autoPtr<volScalarField>::New
    (
        IOobject(name, runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh,
        dimensionedScalar("zero", dims, Zero),
        diagTypes
    );
};

// Logarithmic strain of the material since contact, eps = ln(h_contact/h): the charge
// fills the gap, so it touches both platens from the start and eps = ln(h0/h) everywhere
volScalarField eps
(
    IOobject("eps", runTime.timeName(), mesh, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE),
    mesh,
    dimensionedScalar("zero", dimless, Zero),
    diagTypes
);
scalar epsPlaten(gMax(eps.primitiveField()));

autoPtr<volScalarField> epsHashPtr, tauHashPtr, MPtr, pSegPtr, pPlatenPtr, phiFibrePtr;

if (friction)
{
    epsHashPtr = diagField("epsHash", dimless);
    tauHashPtr = diagField("tauHash", dimPressure);
    MPtr = diagField("M", dimless);
    pSegPtr = diagField("pSeg", dimless);
    pPlatenPtr = autoPtr<volScalarField>::New
    (
        IOobject("pPlaten", runTime.timeName(), mesh, IOobject::NO_READ, IOobject::AUTO_WRITE),
        mesh,
        dimensionedScalar("zero", dimPressure, Zero),
        sumTypes
    );

    // Fibre bundle fraction phi per cell volume (phiFibre, the name smcHeleShawFoam uses):
    // homogeneous phi0 in the charge at the start, transported by fibreEqn.H with
    // segregation.  Zero-gradient boundaries: no fibre crosses them (fibreEqn.H).
    IOobject io("phiFibre", runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE);
    if (io.typeHeaderOk<volScalarField>(true))
    {
        phiFibrePtr = autoPtr<volScalarField>::New(io, mesh);
    }
    else
    {
        io.readOpt() = IOobject::NO_READ;
        phiFibrePtr = autoPtr<volScalarField>::New
        (
            io, mesh, dimensionedScalar("zero", dimless, Zero), diagTypes
        );
        phiFibrePtr.ref() == phi0*alpha1;
        phiFibrePtr.ref().correctBoundaryConditions();
    }
}

const dimensionedScalar smallAlpha("smallAlpha", dimless, 1e-3);

// Local state from the model: eps#, tau#, M, pSeg and the mixture stress on the platens.
// The model sees the charge's own bundle fraction phi/alpha (phi0 without segregation);
// a cell holds charge (touching both platens) when alpha > smallAlpha.
auto updateFriction = [&]()
{
    volScalarField& epsHash = epsHashPtr.ref();
    volScalarField& tauHash = tauHashPtr.ref();
    volScalarField& M = MPtr.ref();
    volScalarField& pSeg = pSegPtr.ref();

    const scalarField& a = alpha1.primitiveField();
    const scalarField contact(pos(a - smallAlpha.value()));
    const scalarField phiCharge
    (
        segregation
      ? scalarField(phiFibrePtr().primitiveField()/max(a, smallAlpha.value()))
      : scalarField(a.size(), phi0)
    );
    scalarField tauCharge(a.size(), Zero);

    frictionLaw.correct
    (
        eps.primitiveField(), phiCharge, epsDot, p.primitiveField(), contact,
        epsHash.primitiveFieldRef(), tauCharge,
        M.primitiveFieldRef(), pSeg.primitiveFieldRef()
    );
    // outside the charge no network: eps# = 0
    epsHash.primitiveFieldRef() *= contact;
    // the mixture stress carries the charge's friction by its volume fraction
    tauHash.primitiveFieldRef() = a*tauCharge;

    epsHash.correctBoundaryConditions();
    tauHash.correctBoundaryConditions();
    M.correctBoundaryConditions();
    pSeg.correctBoundaryConditions();

    pPlatenPtr.ref() == p + tauHash;
};

if (friction)
{
    updateFriction();
}
