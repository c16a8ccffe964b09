// The friction law of the fibre network, read once by both solvers from
// constant/frictionProperties and selected at run time (frictionModel::New):
// one dictionary and one law for smcSqueezeFoam and smcHeleShawFoam.
IOdictionary frictionProperties
(
    IOobject
    (
        "frictionProperties",
        runTime.constant(),
        mesh,
        IOobject::MUST_READ,
        IOobject::NO_WRITE
    )
);
autoPtr<frictionModel> frictionLawPtr(frictionModel::New(frictionProperties));
const frictionModel& frictionLaw = frictionLawPtr();
