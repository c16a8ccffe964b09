#include "evolving.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace frictionModels
{
    defineTypeNameAndDebug(evolving, 0);
    addToRunTimeSelectionTable(frictionModel, evolving, dictionary);
}
}

Foam::frictionModels::evolving::evolving(const dictionary& dict)
:
    frictionModel(dict),
    C_("C", dimless, dict)
{
    if (!std::isfinite(C_.value()))
    {
        FatalIOErrorInFunction(dict)
            << "evolving friction: C must be a finite number (any sign), got "
            << C_.value() << exit(FatalIOError);
    }
}

void Foam::frictionModels::evolving::describe(Ostream& os) const
{
    frictionModel::describe(os);
    os  << ", C = " << C_.value();
}
