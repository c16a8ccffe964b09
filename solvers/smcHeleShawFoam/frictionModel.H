// Friction of the fibrous mesostructure, reduced over the gap (docs/model_hele_shaw.md):
//   evolving:   eps# = (phi alpha r - 1 - alpha r C eps)+   (Eqs. (4.1), (5.4)),
//               tau# = H K eps# eps_dot                      (Eqs. (4.10)-(4.11));
//   linearised: tau# = mu0# eps_dot0 - k0 eps, mu0# = H K (phi alpha r - 1)+   (Eq. (4.13));
//   none:       tau# = 0 (Newtonian compound).
// Regime number M = p/tau#, the gap-averaged form of Eq. (5.1) (its platen average is the ratio
// of the viscous to the friction term of Eq. (4.12)), and the fraction of local states that
// cannot flow p_seg = (M + 1) exp(-M) (Eq. (5.2)). Outside the material all are zero.
{
    const scalar Mcap = 1e6;
    forAll(tauHash, celli)
    {
        const bool touching = contact[celli] > SMALL;
        const scalar e0 = max(phiB[celli]*alphaR - 1, scalar(0));
        scalar eh = max(e0 - alphaR*Cevol*eps[celli], scalar(0));
        scalar tau = 0;
        if (frictionModel == "evolving")
        {
            tau = HK*eh*epsDot;
        }
        else if (frictionModel == "linearised")
        {
            tau = HK*e0*epsDot0 - k0*eps[celli];
            eh = (HK*epsDot > VSMALL) ? tau/(HK*epsDot) : eh;
        }
        if (!touching || alpha[celli] <= 0)
        {
            epsHash[celli] = (alpha[celli] > 0) ? e0 : 0;
            tauHash[celli] = 0;
            M[celli] = 0;
            pSeg[celli] = 0;
            continue;
        }
        epsHash[celli] = eh;
        tauHash[celli] = tau;
        const scalar Mi = (tau > VSMALL) ? min(max(p[celli], scalar(0))/tau, Mcap) : Mcap;
        M[celli] = Mi;
        pSeg[celli] = (Mi + 1)*Foam::exp(-Mi);
    }
    epsHash.correctBoundaryConditions();
    tauHash.correctBoundaryConditions();
    M.correctBoundaryConditions();
    pSeg.correctBoundaryConditions();
}
