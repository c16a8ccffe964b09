"""Statistical laws of contact forces (thesis App. 3.B, Eqs. (3.27), (3.149), (3.150)).

The maximum-entropy distribution of one contact force of mean f# is exponential,
p(f) = e^{−f/f#}/f#, Eqs. (3.27)/(3.149); the sum F of M independent forces follows the Gamma
law p(F|M) = (β*F)^{M−1} e^{−β*F} β*/Γ(M), β* = M/⟨F⟩, Eq. (3.150). Forces in N.
"""
from __future__ import annotations

import numpy as np
from scipy import special

from smcflow.errors import InputError

__all__ = ["exponential_pdf", "exponential_cdf", "gamma_sum_pdf", "gamma_sum_cdf"]


def _mean(mean):
    if not (np.all(np.isfinite(mean)) and np.all(np.asarray(mean) > 0)):
        raise InputError(f"mean: expected a strictly positive mean force in N, got {mean!r}")
    return np.asarray(mean, float)


def exponential_pdf(f, mean):
    """p(f) = exp(−f/f#)/f# for f ≥ 0, Eq. (3.27)/(3.149), 1/N."""
    m = _mean(mean)
    f = np.asarray(f, float)
    return np.where(f >= 0, np.exp(-np.maximum(f, 0) / m) / m, 0.0)


def exponential_cdf(f, mean):
    """P(force ≤ f) = 1 − exp(−f/f#), Eq. (3.149)."""
    m = _mean(mean)
    f = np.asarray(f, float)
    return np.where(f >= 0, -np.expm1(-np.maximum(f, 0) / m), 0.0)


def gamma_sum_pdf(F, M, mean_sum):
    """Density of the sum of M independent exponential forces of mean ⟨F⟩/M, Eq. (3.150), 1/N."""
    if not np.all(np.asarray(M) > 0):
        raise InputError(f"M: expected a positive number of forces, got {M!r}")
    m = _mean(mean_sum)
    beta = np.asarray(M, float) / m
    F = np.asarray(F, float)
    x = beta * np.maximum(F, 0)
    with np.errstate(divide="ignore"):
        logp = (M - 1) * np.log(x) - x - special.gammaln(M) + np.log(beta)
    return np.where(F > 0, np.exp(logp), 0.0)


def gamma_sum_cdf(F, M, mean_sum):
    """P(sum ≤ F) for the Gamma law of Eq. (3.150)."""
    m = _mean(mean_sum)
    F = np.asarray(F, float)
    return special.gammainc(M, np.asarray(M, float) / m * np.maximum(F, 0))
