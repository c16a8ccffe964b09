"""Flow and segregation regimes of the statistical SMC model (thesis §5.2, Eqs. (5.1)–(5.2))."""
from __future__ import annotations

import numpy as np

__all__ = ["M", "p_seg"]


def M(mu: float | np.ndarray, eps_dot: float | np.ndarray, eta: float | np.ndarray,
      sigma_hash: float | np.ndarray) -> float | np.ndarray:
    """Ratio of viscous to friction forces, Eq. (5.1): M = μ ε̇ / (η σ#).

    M > 1: the matrix drags the bundles along (flow); M < 1: the matrix flows through a
    held mesostructure (segregation). ``inf`` where σ# = 0 (a suspension).

    Parameters
    ----------
    mu : float or ndarray
        Viscosity, Pa·s.
    eps_dot : float or ndarray
        Strain rate (or local shear rate), 1/s.
    eta : float or ndarray
        Friction coefficient (Eq. (4.4)).
    sigma_hash : float or ndarray
        Contact stress (Eq. (4.2)), Pa.

    Returns
    -------
    float or ndarray
        M ≥ 0.
    """
    num = np.asarray(mu, float) * np.asarray(eps_dot, float)
    den = np.asarray(eta, float) * np.asarray(sigma_hash, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.inf)
    return out[()]


def p_seg(M: float | np.ndarray) -> float | np.ndarray:
    """Fraction of local states that cannot flow, Eq. (5.2): p = (M + 1) e^(−M).

    Follows from the exponential distribution of the friction stress (3.149). p(0) = 1,
    p → 0 as M → ∞.

    Parameters
    ----------
    M : float or ndarray
        Viscous-to-friction ratio (Eq. (5.1)), ≥ 0.

    Returns
    -------
    float or ndarray
        p_seg in [0, 1].
    """
    m = np.asarray(M, float)
    with np.errstate(invalid="ignore"):
        out = np.where(np.isinf(m), 0.0, (m + 1.0) * np.exp(-np.where(np.isinf(m), 0.0, m)))
    return out[()]
