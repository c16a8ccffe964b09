// Visco-friction model of the fibre network (thesis Eqs. (4.1), (4.10)-(4.11),
// (5.1)-(5.4)); constant/squeezeProperties, sub-dictionary "friction".
//   tau#  = H K eps# epsDot             friction stress, Eq. (4.10)-(4.11)
//   eps#  = (phi alpha r - 1)+          mesostructure strain, Eq. (4.1)
//   deps#/deps = -alpha r C             evolution while flowing, Eq. (5.4) with
//                                       C of Eq. (4.16) (smcflow.rheology.evolution)
//   M     = p+ / tau#                   local viscous / friction stress, Eq. (5.1)
//   pSeg  = (M + 1) exp(-M)             fraction of states that cannot flow, Eq. (5.2)
const dictionary& frictionDict = squeezeProperties.subOrEmptyDict("friction");

const Switch friction(frictionDict.lookupOrDefault<Switch>("active", false));
const Switch evolution
(
    friction && frictionDict.lookupOrDefault<Switch>("evolution", false)
);
const Switch segregation
(
    friction && frictionDict.lookupOrDefault<Switch>("segregation", false)
);

// H K [Pa s], initial bundle fraction phi0 (Eq. (4.32)), alpha r (Eq. (4.33)), C (Eq. (4.16))
const scalar HK(friction ? frictionDict.get<scalar>("HK") : 0);
const scalar phi0(friction ? frictionDict.get<scalar>("phi0") : 0);
const scalar alphaR(friction ? frictionDict.get<scalar>("alphaR") : 0);
const scalar Cevol(evolution ? frictionDict.get<scalar>("C") : 0);
const scalar Mmax(frictionDict.lookupOrDefault<scalar>("Mmax", 1e3));
// packing limit of the bundle fraction (segregation transport), Eq. (4.32): phi <= 1
const scalar phiMax(frictionDict.lookupOrDefault<scalar>("phiMax", 1.0));

if
(
    friction
 && (HK < 0 || phi0 <= 0 || alphaR <= 0 || Cevol < 0 || phiMax <= phi0 || phiMax > 1)
)
{
    FatalIOErrorInFunction(frictionDict)
        << "friction: expected HK >= 0 [Pa s], phi0 > 0, alphaR > 0, C >= 0,"
        << " phi0 < phiMax <= 1; got HK = "
        << HK << ", phi0 = " << phi0 << ", alphaR = " << alphaR << ", C = " << Cevol
        << ", phiMax = " << phiMax
        << exit(FatalIOError);
}

// Homogeneous mesostructure state (used when segregation transport is off)
scalar epsHashUniform = max(phi0*alphaR - 1, 0.0);

if (friction)
{
    Info<< "Fibre network friction: HK = " << HK << " Pa s, eps#0 = "
        << epsHashUniform << ", evolution " << evolution << " (C = " << Cevol
        << "), segregation " << segregation << endl;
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

autoPtr<volScalarField> epsHashPtr, tauHashPtr, MPtr, pSegPtr, pPlatenPtr;
autoPtr<volScalarField> phiFibrePtr, phiArPtr;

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
}

if (segregation)
{
    // Fibre bundle fraction phi per cell volume and the product phi alpha r,
    // carried by the flowing fibres; they start homogeneous in the charge.
    // Zero-gradient boundaries: no fibre crosses them (fibreEqn.H).
    auto fibreField = [&](const word& name, const scalar value)
    {
        IOobject io(name, runTime.timeName(), mesh, IOobject::MUST_READ, IOobject::AUTO_WRITE);
        if (io.typeHeaderOk<volScalarField>(true))
        {
            return autoPtr<volScalarField>::New(io, mesh);
        }
        io.readOpt() = IOobject::NO_READ;
        auto f = autoPtr<volScalarField>::New
        (
            io, mesh, dimensionedScalar("zero", dimless, Zero), diagTypes
        );
        f.ref() == value*alpha1;
        f.ref().correctBoundaryConditions();
        return f;
    };

    phiFibrePtr = fibreField("phiFibre", phi0);
    phiArPtr = fibreField("phiAr", phi0*alphaR);
}

const dimensionedScalar smallAlpha("smallAlpha", dimless, 1e-3);

// Local state from eps#: tau#, M, pSeg and the mixture stress on the platens
auto updateFriction = [&]()
{
    volScalarField& epsHash = epsHashPtr.ref();
    volScalarField& tauHash = tauHashPtr.ref();
    volScalarField& M = MPtr.ref();
    volScalarField& pSeg = pSegPtr.ref();

    // intrinsic friction stress of the charge, Eqs. (4.10)-(4.11)
    const volScalarField tauCharge(HK*epsHash*max(epsDot, 0.0)*dimensionedScalar("one", dimPressure, 1.0));

    tauHash == alpha1*tauCharge;

    // Eq. (5.1): local viscous (matrix pressure) over friction stress
    const dimensionedScalar tauTiny("tauTiny", dimPressure, VSMALL);
    // no friction (eps# = 0, or no compression): suspension, M = Mmax
    M == min
    (
        max(p, dimensionedScalar("zero", dimPressure, Zero))/max(tauCharge, tauTiny)
      + Mmax*neg0(tauCharge - tauTiny),
        dimensionedScalar("Mmax", dimless, Mmax)
    );

    // Eq. (5.2)
    pSeg == (M + 1)*exp(-M);

    pPlatenPtr.ref() == p + tauHash;
};

auto updateEpsHashFromFibres = [&]()
{
    volScalarField& epsHash = epsHashPtr.ref();
    epsHash ==
        pos(alpha1 - smallAlpha)
       *max(phiArPtr()/max(alpha1, smallAlpha) - 1, dimensionedScalar("zero", dimless, Zero));
};

if (friction)
{
    if (segregation)
    {
        updateEpsHashFromFibres();
    }
    else
    {
        epsHashPtr.ref() == epsHashUniform*pos(alpha1 - smallAlpha);
    }
    updateFriction();
}
