"""Planar orientation laws of the bundles: isotropic, uniform on [−γ, γ], or a user density ψ(θ).

Orientations are returned in [0, π) (a straight bundle is the same object at θ and θ + π).
The angular factor of each law is in :mod:`smcflow.geometry.angular_factor`; for the uniform
law on [−γ, γ] it is α = π(2γ − sin 2γ)/(4γ²) over all pairs (Eq. (2.16)); the thesis's
Eq. (2.35), α = sin γ, is 2.7 % low at γ = π/4 (docs/mesostructure.md).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from smcflow.errors import InputError

__all__ = ["sample_isotropic", "sample_uniform", "sample_density"]


def sample_isotropic(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` orientations uniform on [0, π), rad (the transverse isotropic stack, α = 1)."""
    return rng.random(n) * np.pi


def sample_uniform(rng: np.random.Generator, n: int, gamma: float) -> np.ndarray:
    """``n`` orientations uniform on [−γ, γ] about the x axis, wrapped into [0, π), rad.

    The angular factor of this law is α = π(2γ − sin 2γ)/(4γ²) (Eq. (2.16) over all pairs;
    Eq. (2.35)'s sin γ approximates it, docs/mesostructure.md).

    Raises
    ------
    InputError
        If ``gamma`` is not in [0, π/2].
    """
    gamma = float(gamma)
    if not (0.0 <= gamma <= np.pi / 2) or not np.isfinite(gamma):
        raise InputError(f"gamma: expected an angle in [0, pi/2] rad, got {gamma!r}")
    return np.mod(rng.uniform(-gamma, gamma, n), np.pi)


def sample_density(rng: np.random.Generator, n: int, density: Callable[[np.ndarray], np.ndarray],
                   *, grid: int = 4096) -> np.ndarray:
    """``n`` orientations drawn from a user density ψ(θ) on [0, π), rad.

    ψ need not be normalised; it is tabulated on ``grid`` points and sampled by inverting its
    cumulative distribution (piecewise-linear CDF, i.e. piecewise-constant density).

    Raises
    ------
    InputError
        If ψ is negative, not finite, or integrates to zero on [0, π).
    """
    edges = np.linspace(0.0, np.pi, grid + 1)
    mid = 0.5 * (edges[1:] + edges[:-1])
    try:
        psi = np.asarray(density(mid), dtype=float) * np.ones_like(mid)
    except Exception as e:  # a user callable: report what it did
        raise InputError(f"orientation: the density psi(theta) failed on an array of angles: {e}") from e
    if not np.all(np.isfinite(psi)) or np.any(psi < 0):
        raise InputError("orientation: expected a finite, non-negative density psi(theta) on [0, pi)")
    cdf = np.concatenate([[0.0], np.cumsum(psi)])
    if cdf[-1] <= 0:
        raise InputError("orientation: the density psi(theta) integrates to zero on [0, pi)")
    cdf /= cdf[-1]
    u = rng.random(n)
    return np.mod(np.interp(u, cdf, edges), np.pi)
