/*---------------------------------------------------------------------------*\
  smcflow -- libsmcFrictionModels

Class
    Foam::frictionModel

Description
    Friction of the fibre network of an SMC charge, the statistical-mechanics
    visco-friction model of the smcflow thesis, as one run-time selectable
    model class linked by both smcflow solvers (smcSqueezeFoam,
    smcHeleShawFoam), in the manner of OpenFOAM's viscosityModels.

    A model gives the network strain eps# of the material from its own
    logarithmic strain since contact eps and its bundle fraction phi; the
    friction stress is then (Eqs. (4.10)-(4.11))
        tau# = H K eps# epsDot,
    the regime number is the local viscous over friction stress (Eq. (5.1))
        M = p+/tau#,
    and the fraction of local states that cannot flow is (Eq. (5.2))
        pSeg = (M + 1) exp(-M).

    Rules, the same in both solvers (docs/model.md, "The friction model class"):
      - eps#0 = (phi alphaR - 1)+ (Eq. (4.1)) from the local bundle fraction;
      - tau# uses epsDot+ = max(epsDot, 0): the network is loaded only while
        the platens close (an opening press unloads it);
      - p < 0 (matrix under suction) does not drag the network: M = 0;
      - no friction (tau# = 0), or no contact with both platens: the material
        is a suspension, M = Mmax and pSeg = (Mmax + 1) exp(-Mmax) (= 0 to
        round-off for the default Mmax = 1e3), consistent with Eq. (5.2);
      - M is capped at Mmax (pSeg is 0 to round-off above it).

    Dictionary (constant/frictionProperties of either solver):
    \verbatim
        frictionModel   evolving;    // frictionless | frozen | evolving
        HK              2.6e6;       // H K [Pa s], Eq. (4.11)
        alphaR          31.8;        // alpha r, Eqs. (2.16), (4.33)
        C               0.8;         // evolving: Eq. (4.16), any sign
        Mmax            1e3;         // optional
    \endverbatim

SourceFiles
    frictionModel.C
    frictionModelNew.C

\*---------------------------------------------------------------------------*/

#ifndef frictionModel_H
#define frictionModel_H

#include "dictionary.H"
#include "dimensionedScalar.H"
#include "scalarField.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "typeInfo.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class frictionModel Declaration
\*---------------------------------------------------------------------------*/

class frictionModel
{
protected:

    // Protected data

        //- The model's dictionary (constant/frictionProperties)
        const dictionary dict_;

        //- H K [Pa s], Eq. (4.11)
        dimensionedScalar HK_;

        //- alpha r, Eqs. (2.16), (4.33)
        dimensionedScalar alphaR_;

        //- Cap of the regime number M
        dimensionedScalar Mmax_;


public:

    //- Runtime type information
    TypeName("frictionModel");


    // Declare run-time constructor selection table

        declareRunTimeSelectionTable
        (
            autoPtr,
            frictionModel,
            dictionary,
            (const dictionary& dict),
            (dict)
        );


    // Constructors

        //- Construct from the dictionary; needsParameters: HK and alphaR
        //- must be given (and are checked)
        frictionModel(const dictionary& dict, const bool needsParameters = true);


    // Selectors

        //- Select the model named by the entry frictionModel of dict
        static autoPtr<frictionModel> New(const dictionary& dict);


    //- Destructor
    virtual ~frictionModel() = default;


    // Member Functions

        //- False for the frictionless model (no friction fields needed)
        virtual bool active() const
        {
            return true;
        }

        //- H K [Pa s]
        scalar HK() const
        {
            return HK_.value();
        }

        //- alpha r
        scalar alphaR() const
        {
            return alphaR_.value();
        }

        //- Cap of the regime number
        scalar Mmax() const
        {
            return Mmax_.value();
        }

        //- Network strain at contact, eps#0 = (phi alphaR - 1)+, Eq. (4.1)
        scalar epsHash0(const scalar phi) const;

        //- Network strain eps# of material strained by eps since contact,
        //- with bundle fraction phi
        virtual scalar epsHash(const scalar eps, const scalar phi) const = 0;

        //- Friction stress tau# = H K eps# epsDot+ [Pa], Eqs. (4.10)-(4.11)
        scalar tauHash(const scalar eps, const scalar epsDot, const scalar phi) const;

        //- Regime number M = p+/tau#, Eq. (5.1), with the rules above
        scalar regimeNumber(const scalar p, const scalar tau) const;

        //- Fraction of states that cannot flow, pSeg = (M + 1) exp(-M), Eq. (5.2)
        static scalar segregatedFraction(const scalar M);

        //- Local state of every cell.  contact[i] > 0: the material of
        //- cell i touches both platens (eps is its strain since contact,
        //- phi its bundle fraction, p the viscous pressure).  Elsewhere
        //- tau# = 0, M = Mmax, pSeg = pSeg(Mmax) and eps# = eps#0(phi).
        void correct
        (
            const scalarField& eps,
            const scalarField& phi,
            const scalar epsDot,
            const scalarField& p,
            const scalarField& contact,
            scalarField& epsHash,
            scalarField& tauHash,
            scalarField& M,
            scalarField& pSeg
        ) const;

        //- One-line description for the log
        virtual void describe(Ostream& os) const;
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
