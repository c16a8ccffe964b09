#include "frozen.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace frictionModels
{
    defineTypeNameAndDebug(frozen, 0);
    addToRunTimeSelectionTable(frictionModel, frozen, dictionary);
}
}

Foam::frictionModels::frozen::frozen(const dictionary& dict)
:
    frictionModel(dict)
{}
