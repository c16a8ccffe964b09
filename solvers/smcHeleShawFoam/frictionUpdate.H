// Friction of the fibrous mesostructure, reduced over the gap (docs/model_hele_shaw.md): the
// run-time selected model of libsmcFrictionModels (createFields.H) gives, from the material's
// own strain since contact eps and its bundle fraction phi, the network strain eps#, the
// friction stress tau# = H K eps# eps_dot (Eqs. (4.10)-(4.11)), the regime number M = p+/tau#
// (the gap-averaged form of Eq. (5.1); its platen average is the ratio of the viscous to the
// friction term of Eq. (4.12)) and p_seg = (M + 1) exp(-M) (Eq. (5.2)). Material that does
// not touch both platens carries no friction: M = Mmax, p_seg = p_seg(Mmax) (the model's rule).
// Outside the material eps# = 0.
{
    const scalarField& a = alpha.primitiveField();
    const scalarField contactNow(pos(contact.primitiveField() - SMALL)*pos(a));

    frictionLaw.correct
    (
        eps.primitiveField(), phiB.primitiveField(), epsDot, p.primitiveField(), contactNow,
        epsHash.primitiveFieldRef(), tauHash.primitiveFieldRef(),
        M.primitiveFieldRef(), pSeg.primitiveFieldRef()
    );
    epsHash.primitiveFieldRef() *= pos(a);

    epsHash.correctBoundaryConditions();
    tauHash.correctBoundaryConditions();
    M.correctBoundaryConditions();
    pSeg.correctBoundaryConditions();

    pPlaten == p + tauHash;
}
