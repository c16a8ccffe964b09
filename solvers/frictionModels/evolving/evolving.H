/*---------------------------------------------------------------------------*\
  smcflow -- libsmcFrictionModels

Class
    Foam::frictionModels::evolving

Description
    The evolution law of smcflow (docs/model.md, "Evolution law"; the Python
    twin is smcflow.rheology.evolution.network_strain):
        eps#  = (eps#0 - kappa eps)+ exp(-eps),
        kappa = alphaR C - eps#0,
    with eps the material's own logarithmic strain since contact and
    eps#0 = (phi alphaR - 1)+ (Eq. (4.1)).  At constant closing speed
    (epsDot = epsDot0 e^eps, Eq. (5.3)) it gives tau# = mu0# epsDot0 - k0 eps,
    the calibrated Eq. (4.13), exactly, with k0 = H K epsDot0 kappa.  One
    behaviour for either sign of C: kappa > 0 relaxes the network (k0 > 0),
    kappa < 0 compacts it (k0 < 0; C < 0 is k0 < -tau0#).  Needs HK, alphaR, C.

\*---------------------------------------------------------------------------*/

#ifndef evolving_H
#define evolving_H

#include "frictionModel.H"

namespace Foam
{
namespace frictionModels
{

class evolving
:
    public frictionModel
{
    // Private data

        //- Evolution coefficient C, Eq. (4.16) (Table 4.8), any sign
        dimensionedScalar C_;

public:

    TypeName("evolving");

    explicit evolving(const dictionary& dict);

    virtual ~evolving() = default;

    scalar C() const
    {
        return C_.value();
    }

    //- kappa = alphaR C - eps#0
    scalar kappa(const scalar phi) const
    {
        return alphaR()*C_.value() - epsHash0(phi);
    }

    virtual scalar epsHash(const scalar eps, const scalar phi) const
    {
        const scalar e0 = epsHash0(phi);
        return max(e0 - kappa(phi)*eps, scalar(0))*Foam::exp(-eps);
    }

    virtual void describe(Ostream& os) const;
};

} // End namespace frictionModels
} // End namespace Foam

#endif
