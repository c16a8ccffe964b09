#include "frictionless.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace frictionModels
{
    defineTypeNameAndDebug(frictionless, 0);
    addToRunTimeSelectionTable(frictionModel, frictionless, dictionary);
}
}

Foam::frictionModels::frictionless::frictionless(const dictionary& dict)
:
    frictionModel(dict, false)
{}

void Foam::frictionModels::frictionless::describe(Ostream& os) const
{
    os  << "friction model frictionless (Newtonian compound)";
}
