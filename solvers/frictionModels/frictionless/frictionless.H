/*---------------------------------------------------------------------------*\
  smcflow -- libsmcFrictionModels

Class
    Foam::frictionModels::frictionless

Description
    No fibre-network friction: tau# = 0, a Newtonian compound (the mu#
    = 0 limit of Eq. (4.12)).  Needs no parameters.

\*---------------------------------------------------------------------------*/

#ifndef frictionless_H
#define frictionless_H

#include "frictionModel.H"

namespace Foam
{
namespace frictionModels
{

class frictionless
:
    public frictionModel
{
public:

    TypeName("frictionless");

    explicit frictionless(const dictionary& dict);

    virtual ~frictionless() = default;

    virtual bool active() const
    {
        return false;
    }

    virtual scalar epsHash(const scalar, const scalar) const
    {
        return 0;
    }

    virtual void describe(Ostream& os) const;
};

} // End namespace frictionModels
} // End namespace Foam

#endif
