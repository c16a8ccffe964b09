/*---------------------------------------------------------------------------*\
  smcflow -- libsmcFrictionModels

Class
    Foam::frictionModels::frozen

Description
    Frozen mesostructure: eps# = eps#0 = (phi alphaR - 1)+ (Eq. (4.1)) at
    every strain, so mu# = H K eps#0 is constant and tau# = mu#0 epsDot (the
    no-evolution limit of Eq. (4.12)).  Needs HK, alphaR.

\*---------------------------------------------------------------------------*/

#ifndef frozen_H
#define frozen_H

#include "frictionModel.H"

namespace Foam
{
namespace frictionModels
{

class frozen
:
    public frictionModel
{
public:

    TypeName("frozen");

    explicit frozen(const dictionary& dict);

    virtual ~frozen() = default;

    virtual scalar epsHash(const scalar, const scalar phi) const
    {
        return epsHash0(phi);
    }
};

} // End namespace frictionModels
} // End namespace Foam

#endif
