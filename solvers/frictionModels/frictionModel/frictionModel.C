/*---------------------------------------------------------------------------*\
  smcflow -- libsmcFrictionModels: Foam::frictionModel
\*---------------------------------------------------------------------------*/

#include "frictionModel.H"

// * * * * * * * * * * * * * * Static Data Members * * * * * * * * * * * * * //

namespace Foam
{
    defineTypeNameAndDebug(frictionModel, 0);
    defineRunTimeSelectionTable(frictionModel, dictionary);
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::frictionModel::frictionModel
(
    const dictionary& dict,
    const bool needsParameters
)
:
    dict_(dict),
    HK_("HK", dimPressure*dimTime, Zero),
    alphaR_("alphaR", dimless, Zero),
    Mmax_
    (
        dimensionedScalar::lookupOrDefault("Mmax", dict, dimless, 1e3)
    )
{
    if (needsParameters)
    {
        // dimension checked when the entry carries its dimensions
        HK_ = dimensionedScalar("HK", dimPressure*dimTime, dict);
        alphaR_ = dimensionedScalar("alphaR", dimless, dict);

        if (!(HK_.value() >= 0) || !(alphaR_.value() > 0))
        {
            FatalIOErrorInFunction(dict)
                << "friction model " << dict.get<word>("frictionModel")
                << ": expected HK >= 0 [Pa s] and alphaR > 0; got HK = "
                << HK_.value() << ", alphaR = " << alphaR_.value()
                << nl << "Fix constant/frictionProperties (smcflow writes it"
                << " from the material card)." << exit(FatalIOError);
        }
    }

    if (!(Mmax_.value() > 1))
    {
        FatalIOErrorInFunction(dict)
            << "Mmax = " << Mmax_.value() << ": expected a cap of the regime"
            << " number above 1 (default 1e3)" << exit(FatalIOError);
    }
}


// * * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * //

Foam::scalar Foam::frictionModel::epsHash0(const scalar phi) const
{
    return max(phi*alphaR_.value() - 1, scalar(0));
}


Foam::scalar Foam::frictionModel::tauHash
(
    const scalar eps,
    const scalar epsDot,
    const scalar phi
) const
{
    return HK_.value()*epsHash(eps, phi)*max(epsDot, scalar(0));
}


Foam::scalar Foam::frictionModel::regimeNumber
(
    const scalar p,
    const scalar tau
) const
{
    const scalar Mcap = Mmax_.value();
    if (!(tau > VSMALL))
    {
        return Mcap;
    }
    return min(max(p, scalar(0))/tau, Mcap);
}


Foam::scalar Foam::frictionModel::segregatedFraction(const scalar M)
{
    return (M + 1)*Foam::exp(-M);
}


void Foam::frictionModel::correct
(
    const scalarField& eps,
    const scalarField& phi,
    const scalar epsDot,
    const scalarField& p,
    const scalarField& contact,
    scalarField& epsHashF,
    scalarField& tauHashF,
    scalarField& MF,
    scalarField& pSegF
) const
{
    const scalar Mcap = Mmax_.value();
    const scalar pSegCap = segregatedFraction(Mcap);

    forAll(epsHashF, i)
    {
        if (contact[i] > 0)
        {
            const scalar eh = epsHash(eps[i], phi[i]);
            const scalar tau = HK_.value()*eh*max(epsDot, scalar(0));
            epsHashF[i] = eh;
            tauHashF[i] = tau;
            MF[i] = regimeNumber(p[i], tau);
            pSegF[i] = segregatedFraction(MF[i]);
        }
        else
        {
            epsHashF[i] = epsHash0(phi[i]);
            tauHashF[i] = 0;
            MF[i] = Mcap;
            pSegF[i] = pSegCap;
        }
    }
}


void Foam::frictionModel::describe(Ostream& os) const
{
    os  << "friction model " << dict_.get<word>("frictionModel")
        << ": HK = " << HK_.value() << " Pa s, alphaR = " << alphaR_.value()
        << ", Mmax = " << Mmax_.value();
}


// ************************************************************************* //
