"""Fits of simulated contact forces to the statistical laws (thesis §3.4.3, App. 3.B).

:func:`fit_forces` gives the mean (the exponential's only parameter, Eq. (3.149)), the
Kolmogorov–Smirnov distance of the forces to the exponential of that mean, and the tail: the
fraction of forces above 3 f# (e⁻³ ≈ 0.050 for the exponential law) and the slope of the log
survival function beyond f#, −1/f# for the exponential. :func:`contact_stiffness` identifies the
stiffness K of σ# = K ε#/(α r), Eq. (4.2), from simulated contact stresses.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError

__all__ = ["ForceFit", "fit_forces", "ks_exponential", "contact_stiffness"]


@dataclass(frozen=True)
class ForceFit:
    """Summary of a sample of contact forces.

    Attributes
    ----------
    n : int
    mean : float
        f#, N.
    ks : float
        sup |F_n(f) − (1 − e^{−f/f#})| (mean estimated from the sample).
    tail_fraction : float
        Fraction of forces above 3 f# (exponential: e⁻³ ≈ 0.0498).
    tail_rate : float
        −d ln S/df fitted beyond f#, times f# (exponential: 1).
    cv : float
        Coefficient of variation (exponential: 1).
    """

    n: int
    mean: float
    ks: float
    tail_fraction: float
    tail_rate: float
    cv: float


def _forces(forces):
    f = np.asarray(forces, float).ravel()
    if f.size < 2:
        raise InputError(f"forces: expected at least 2 contact forces, got {f.size}")
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise InputError("forces: expected finite compressive forces >= 0 in N")
    return np.sort(f)


def ks_exponential(forces, mean: float | None = None) -> float:
    """Kolmogorov–Smirnov distance of the sample to the exponential law of mean f#, Eq. (3.149)."""
    f = _forces(forces)
    m = f.mean() if mean is None else float(mean)
    cdf = -np.expm1(-f / m)
    n = f.size
    i = np.arange(1, n + 1)
    return float(max(np.max(i / n - cdf), np.max(cdf - (i - 1) / n)))


def fit_forces(forces) -> ForceFit:
    """Mean, KS distance to the exponential and tail descriptors of contact forces."""
    f = _forces(forces)
    m = float(f.mean())
    n = f.size
    surv = 1.0 - np.arange(n) / n
    tail = f > m
    if tail.sum() > 5:
        slope = np.polyfit(f[tail], np.log(surv[tail]), 1)[0]
        rate = float(-slope * m)
    else:
        rate = float("nan")
    return ForceFit(n=int(n), mean=m, ks=ks_exponential(f, m), tail_fraction=float(np.mean(f > 3 * m)),
                    tail_rate=rate, cv=float(f.std() / m))


def contact_stiffness(contact_stress, phi, phi_bulky, alpha, aspect_ratio):
    """Least-squares K of σ# = K ε#/(α r), ε# = φ α r − 1 (= φ/φ* − 1), Eqs. (4.1)–(4.2), Pa.

    Parameters
    ----------
    contact_stress : array_like
        Simulated contact stresses σ#, Pa, at the volume fractions ``phi``.
    phi, phi_bulky : array_like / float
        Volume fractions and the bulky one φ* = 1/(α r) of the simulated stack.
    alpha, aspect_ratio : float
        α and r.
    """
    s = np.asarray(contact_stress, float)
    phi = np.asarray(phi, float)
    if s.shape != phi.shape or s.size == 0:
        raise InputError("contact_stress, phi: expected arrays of the same non-zero length")
    eps = np.maximum(phi / phi_bulky - 1.0, 0.0)
    x = eps / (alpha * aspect_ratio)
    if not np.any(x > 0):
        raise InputError("phi: expected volume fractions above phi_bulky (ε# > 0)")
    return float(np.dot(x, s) / np.dot(x, x))
