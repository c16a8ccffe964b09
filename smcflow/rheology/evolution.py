"""Evolution of the fibrous mesostructure during the flow (thesis Eqs. (4.13)–(4.16), (5.3)).

The one evolution law of smcflow (docs/model.md, "Evolution law"):

    ε# = (ε0# − κ ε)⁺ e^(−ε),    τ# = H K ε# ε̇ (4.10),    κ = α r C − ε0# = k0 / (H K ε̇0),

with ε the material's own logarithmic strain since the start of the flow and C the evolution
coefficient of Eq. (4.16), C0 = (τ0# + k0)/(η0 K), η0 = H ε̇0 α r (Table 4.8). At constant closing
speed (5.3) gives ε̇ = ε̇0 e^ε and the law reproduces the calibrated model (4.13),
τ# = μ0# ε̇0 − k0 ε, *exactly* at every ε (not only to first order). Its slope at contact is
dε#/dε = −(κ + ε0#) = −α r C, the relation (5.4) writes with the symbol C; afterwards
dε#/dε = −κ e^(−ε) − ε#, so the thesis's "constant C in [0, 1]" of §5.2 does not hold and is
not used. SI units.
"""
from __future__ import annotations

import numpy as np

from smcflow.rheology.descriptors import eps_hash as _eps_hash

__all__ = ["C0", "eta0_K", "relaxation_ratio", "kappa_from_C", "network_strain", "friction_stress"]


def eta0_K(mu0_hash: float, eps_dot0: float, phi: float, r: float, alpha: float = 1.0) -> float:
    """Scale η0 K = H K ε̇0 α r of Eq. (4.16) and Table 4.9, from μ0# = H K ε0# (Eq. (4.14)).

    Parameters
    ----------
    mu0_hash : float
        Initial friction viscosity μ0#, Pa·s.
    eps_dot0 : float
        Initial strain rate ε̇0 = v/h0, 1/s.
    phi, r, alpha : float
        Bundle fraction (4.32), aspect ratio (4.33), angular factor.

    Returns
    -------
    float
        η0 K, Pa.
    """
    e0 = float(_eps_hash(phi, r, alpha))
    if e0 <= 0:
        from smcflow.errors import InputError
        raise InputError(f"phi*alpha*r - 1: expected a positive value for H*K = mu0#/eps0# to exist "
                         f"(the bundles in contact), got {phi * alpha * r - 1:.3g} (phi={phi}, alpha={alpha}, r={r})")
    return mu0_hash / e0 * eps_dot0 * alpha * r


def C0(mu0_hash: float, k0: float, eps_dot0: float, phi: float, r: float, alpha: float = 1.0) -> float:
    """Initial evolution coefficient, Eq. (4.16): C0 = (τ0# + k0) / (η0 K).

    With τ0# = μ0# ε̇0 (4.11) and η0 K = H K ε̇0 α r, H K = μ0#/ε0# (4.14).

    Parameters
    ----------
    mu0_hash : float
        Initial friction viscosity μ0#, Pa·s.
    k0 : float
        Relaxation stiffness, Pa.
    eps_dot0 : float
        Initial strain rate ε̇0 = v/h0, 1/s.
    phi, r, alpha : float
        Bundle fraction (4.32), aspect ratio (4.33), angular factor.

    Returns
    -------
    float
        C0, dimensionless (Table 4.8: 0.80 for LF-SMC-30 at 0.5 mm/s).
    """
    return (mu0_hash * eps_dot0 + k0) / eta0_K(mu0_hash, eps_dot0, phi, r, alpha)


def relaxation_ratio(mu0_hash: float, k0: float, eps_dot0: float, phi: float, r: float,
                     alpha: float = 1.0) -> float:
    """Scaled relaxation stiffness k0 / (η0 K) of Table 4.9 (Eq. (4.16)).

    Parameters
    ----------
    mu0_hash, k0, eps_dot0, phi, r, alpha : float
        As in :func:`C0`.

    Returns
    -------
    float
        k0/(η0 K), dimensionless (Table 4.9: 0.35 for LF-SMC-30 at 0.5 mm/s).
    """
    return k0 / eta0_K(mu0_hash, eps_dot0, phi, r, alpha)


# --- The evolution law carried through the whole chain (docs/model.md, "Evolution law") -------
#
# At constant closing speed (5.3) gives ε̇ = ε̇0 e^ε, so the calibrated first-order model (4.13),
# τ# = μ0# ε̇0 − k0 ε, is reproduced *exactly* at every ε by
#
#     ε# = (ε0# − κ ε)⁺ e^(−ε),      τ# = H K ε# ε̇,      κ = k0 / (H K ε̇0) = α r C0 − ε0#,
#
# with ε the material's own logarithmic strain since contact and C0 the coefficient of (4.16)
# (Table 4.8). It is a local law (it needs only the local ε, ε̇ and the initial ε0#), τ# ∝ ε̇
# (nothing evolves at rest), and it has one behaviour for either sign of k0 (κ < 0: the network
# compacts and ε# e^ε grows). It drops §5.2's "constant C in [0, 1]".


def kappa_from_C(C: float | np.ndarray, alpha_r: float | np.ndarray,
                 eps_hash0: float | np.ndarray) -> float | np.ndarray:
    """Evolution rate κ = α r C − ε0# of the law ε# = (ε0# − κ ε)⁺ e^(−ε) (docs/model.md).

    From (4.16), C0 = (τ0# + k0)/(η0 K) with η0 = H ε̇0 α r and τ0# = H K ε0# ε̇0, so
    α r C0 = ε0# + k0/(H K ε̇0) and κ = k0/(H K ε̇0).

    Parameters
    ----------
    C : float or ndarray
        Evolution coefficient of the card (Eq. (4.16), Table 4.8); any sign.
    alpha_r : float or ndarray
        Product α r.
    eps_hash0 : float or ndarray
        ε# at contact, Eq. (4.1).

    Returns
    -------
    float or ndarray
        κ, dimensionless (κ > 0: the friction relaxes, k0 > 0; κ < 0: it grows, k0 < 0).
    """
    return (np.asarray(alpha_r, float) * np.asarray(C, float) - np.asarray(eps_hash0, float))[()]


def network_strain(eps: float | np.ndarray, eps_hash0: float | np.ndarray,
                   kappa: float | np.ndarray) -> float | np.ndarray:
    """Mesostructure strain along the flow: ε# = (ε0# − κ ε)⁺ e^(−ε) (docs/model.md).

    The local material law of smcflow: with τ# = H K ε# ε̇ (4.10) and ε̇ = ε̇0 e^ε at constant
    speed (5.3) it gives τ# = μ0# ε̇0 − k0 ε, the calibrated model (4.13), at every ε.

    Parameters
    ----------
    eps : float or ndarray
        Logarithmic compression strain of the material since contact, ε = ln(h0/h) ≥ 0.
    eps_hash0 : float or ndarray
        ε# at contact, Eq. (4.1).
    kappa : float or ndarray
        Evolution rate κ = k0/(H K ε̇0) (:func:`kappa_from_C`).

    Returns
    -------
    float or ndarray
        ε# ≥ 0.
    """
    e = np.asarray(eps, float)
    return (np.maximum(np.asarray(eps_hash0, float) - np.asarray(kappa, float) * e, 0.0)
            * np.exp(-e))[()]


def friction_stress(eps: float | np.ndarray, eps_dot: float | np.ndarray, HK: float,
                    eps_hash0: float | np.ndarray, kappa: float | np.ndarray) -> float | np.ndarray:
    """Friction stress of the network, τ# = H K ε# ε̇ (4.10) with ε# of :func:`network_strain`.

    Parameters
    ----------
    eps : float or ndarray
        Logarithmic strain since contact.
    eps_dot : float or ndarray
        Compression strain rate ε̇ ≥ 0, 1/s.
    HK : float
        H·K, Pa·s.
    eps_hash0, kappa : float or ndarray
        As in :func:`network_strain`.

    Returns
    -------
    float or ndarray
        τ#, Pa.
    """
    return (HK * network_strain(eps, eps_hash0, kappa) * np.asarray(eps_dot, float))[()]
