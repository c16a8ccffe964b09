"""Initial-stress regression of §4.2.5 (Fig. 4.4): the friction threshold at the start of flow.

τ# = φ_m η_fm ε̇ K ε# (4.5), so with y = Σ0/φ_m and x = ε# ε̇/φ_m the points lie on a line through
the origin of slope y/x = φ_m η_fm K = H·K (for one matrix fraction). Fig. 4.4 reports
0.18 MPa·s (R² = 0.98).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError

__all__ = ["InitialStressFit", "initial_stress_regression"]


@dataclass(frozen=True)
class InitialStressFit:
    """Slope through the origin (Pa·s), its standard error, uncentred R², and the regressed points."""

    slope: float
    se: float
    r2: float
    x: np.ndarray
    y: np.ndarray


def initial_stress_regression(sigma0, eps_hash, eps_dot, phi_m) -> InitialStressFit:
    """Regress Σ0/φ_m on ε# ε̇/φ_m through the origin (Eq. (4.5), Fig. 4.4).

    Parameters
    ----------
    sigma0 : array_like
        Compression stress at the start of the flow, Pa.
    eps_hash : array_like
        Mesostructure strain ε# (Eq. (4.1)) of each test.
    eps_dot : array_like
        Strain rate at the start of the flow, 1/s.
    phi_m : array_like
        Matrix volume fraction 1 − φ_f.

    Returns
    -------
    InitialStressFit
        ``slope`` = H·K, Pa·s.
    """
    s, e, r, pm = (np.atleast_1d(np.asarray(a, float)) for a in (sigma0, eps_hash, eps_dot, phi_m))
    s, e, r, pm = np.broadcast_arrays(s, e, r, pm)
    if s.size < 2:
        raise InputError("initial-stress regression needs at least two tests")
    if np.any(pm <= 0) or np.any(pm >= 1):
        raise InputError(f"phi_m: expected values in (0, 1) (the matrix fraction 1 - phi_f), got {phi_m!r}")
    x = e * r / pm
    y = s / pm
    sxx = float(x @ x)
    if sxx == 0:
        raise InputError("initial-stress regression: all ε# ε̇ are zero")
    slope = float(x @ y) / sxx
    res = y - slope * x
    dof = max(x.size - 1, 1)
    se = float(np.sqrt(res @ res / dof / sxx))
    # uncentred R², the one that belongs to a line through the origin
    syy = float(y @ y)
    r2 = 1.0 - float(res @ res) / syy if syy > 0 else 1.0
    return InitialStressFit(slope=slope, se=se, r2=r2, x=x, y=y)
