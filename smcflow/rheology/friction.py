"""Lubricated friction between fibre bundles (thesis §4.2.5, Eqs. (4.2)–(4.5), (4.10)–(4.11)).

Contact stress σ# = K ε#/(α r) (4.2), friction coefficient η = H ε̇ α r (4.4) with H = φ_m η_fm,
friction threshold τ# = η σ# = H K ε# ε̇ (4.10), friction viscosity μ# = H K ε# (4.11). SI units.
"""
from __future__ import annotations

import numpy as np

__all__ = ["sigma_hash", "friction_coefficient", "tau_hash", "mu_hash", "friction_parameter_H"]


def sigma_hash(K: float, eps_hash: float | np.ndarray, alpha: float = 1.0,
               r: float = 1.0) -> float | np.ndarray:
    """Mean contact stress between bundles, Eq. (4.2): σ# = K ε# / (α r).

    Parameters
    ----------
    K : float
        Mechanical parameter of the mesostructure (Eq. (4.14)), Pa.
    eps_hash : float or ndarray
        Mesostructure compaction strain ε# (Eq. (4.1)).
    alpha, r : float
        Angular factor and bundle aspect ratio.

    Returns
    -------
    float or ndarray
        σ#, Pa.
    """
    return (K * np.asarray(eps_hash, float) / (alpha * r))[()]


def friction_parameter_H(eta_fm: float, fiber_fraction: float) -> float:
    """Friction parameter H = φ_m η_fm (Eq. (4.10)), with φ_m = 1 − φ_f the matrix fraction, s."""
    return (1.0 - fiber_fraction) * eta_fm


def friction_coefficient(H: float, eps_dot: float | np.ndarray, alpha: float = 1.0,
                         r: float = 1.0) -> float | np.ndarray:
    """Lubricated friction coefficient, Eq. (4.4): η = H ε̇ α r.

    Parameters
    ----------
    H : float
        Friction parameter φ_m η_fm, s.
    eps_dot : float or ndarray
        Compression strain rate ε̇ = −ḣ/h, 1/s.
    alpha, r : float
        Angular factor and bundle aspect ratio.

    Returns
    -------
    float or ndarray
        η, dimensionless.
    """
    return (H * np.asarray(eps_dot, float) * alpha * r)[()]


def tau_hash(HK: float, eps_hash: float | np.ndarray, eps_dot: float | np.ndarray) -> float | np.ndarray:
    """Friction stress threshold, Eqs. (4.5)/(4.10): τ# = η σ# = H K ε# ε̇.

    Parameters
    ----------
    HK : float
        Product H·K, Pa·s.
    eps_hash : float or ndarray
        ε# (Eq. (4.1)).
    eps_dot : float or ndarray
        ε̇, 1/s.

    Returns
    -------
    float or ndarray
        τ#, Pa.
    """
    return (HK * np.asarray(eps_hash, float) * np.asarray(eps_dot, float))[()]


def mu_hash(HK: float, eps_hash: float | np.ndarray) -> float | np.ndarray:
    """Friction viscosity, Eq. (4.11): μ# = H K ε#, Pa·s.

    Parameters
    ----------
    HK : float
        Product H·K, Pa·s.
    eps_hash : float or ndarray
        ε# (Eq. (4.1)).

    Returns
    -------
    float or ndarray
        μ#, Pa·s.
    """
    return (HK * np.asarray(eps_hash, float))[()]
