"""Polydisperse populations: the Lagrangian of the stack and its equilibria (thesis §2.3.3.2).

The Lagrangian L = ½ φ·S·φ − s·φ (Eq. (2.8)) is stationary where S φ = s (Eq. (2.9)), with
the measuring operator S_ij = α_ij l_i l_j / c_ij (Eqs. (2.15), (2.17)) and s_i = l_i w_i the
projected area of a fibre of population i. For straight fibres S is of rank one, so the
stationarity fixes only Σ_i l_i φ_i; an extra condition picks the stack: the number fractions
(Eq. (2.11)), the phase equilibrium φ_i = φ_j (Eqs. (2.12)–(2.13)) or the population
equilibrium (Eq. (2.14)). Lengths in m; volume fractions dimensionless.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import positive

__all__ = [
    "measuring_operator",
    "solve_lagrangian",
    "bidisperse_fractions",
    "phase_equilibrium",
    "population_equilibrium",
]


def measuring_operator(length, alpha=1.0, c=1.0) -> np.ndarray:
    """S_ij = α_ij l_i l_j / c_ij, Eqs. (2.15), (2.17).

    Parameters
    ----------
    length : array_like (k,)
        Fibre length of each population, m.
    alpha, c : float or array_like (k, k)
        Angular factor and shape parameter between populations.
    """
    l = np.atleast_1d(positive("length", length)).astype(float)
    a = np.broadcast_to(np.asarray(alpha, dtype=float), (l.size, l.size))
    cc = np.broadcast_to(np.asarray(c, dtype=float), (l.size, l.size))
    if np.any(a <= 0) or np.any(a > 1) or np.any(cc <= 0):
        raise InputError("alpha/c: expected 0 < alpha <= 1 and c > 0 between every pair of populations")
    return a * np.outer(l, l) / cc


def solve_lagrangian(S, s, constraints=None) -> np.ndarray:
    """Bulky fractions of each population: stationary point of Eq. (2.8) under constraints.

    Solves the KKT system [[S, Aᵀ], [A, 0]] [φ, λ] = [s, b], Eq. (2.9) with the Lagrange
    multipliers of Eq. (2.12). Without constraints and a singular S (straight fibres) the
    minimum-norm solution of S φ = s is returned.

    Parameters
    ----------
    S : array_like (k, k)
        Measuring operator, m².
    s : array_like (k,)
        Projected area of one fibre of each population, m².
    constraints : tuple (A, b), optional
        Linear conditions A φ = b, A of shape (q, k).

    Returns
    -------
    ndarray (k,)
        φ*_i; their sum is the bulky fraction φ*.
    """
    S = np.atleast_2d(np.asarray(S, dtype=float))
    s = np.atleast_1d(np.asarray(s, dtype=float))
    k = s.size
    if S.shape != (k, k):
        raise InputError(f"S: expected a ({k}, {k}) matrix matching s, got {S.shape}")
    if constraints is None:
        return np.linalg.lstsq(S, s, rcond=None)[0]
    A, b = constraints
    A = np.atleast_2d(np.asarray(A, dtype=float))
    b = np.atleast_1d(np.asarray(b, dtype=float))
    if A.shape[1] != k or A.shape[0] != b.size:
        raise InputError(f"constraints: expected A of shape (q, {k}) and b of shape (q,), got {A.shape}, {b.shape}")
    q = A.shape[0]
    K = np.block([[S, A.T], [A, np.zeros((q, q))]])
    rhs = np.concatenate([s, b])
    sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
    if not np.allclose(K @ sol, rhs, rtol=1e-9, atol=1e-12 * np.abs(rhs).max()):
        raise InputError("constraints: the conditions are incompatible with the Lagrangian's stationarity S phi = s")
    return sol[:k]


def bidisperse_fractions(r_i, r_j, p_i):
    """φ* = (p_i / r_i, p_j / r_j) for two groups of fibres of the same width, Eq. (2.11).

    Parameters
    ----------
    r_i, r_j : float
        Aspect ratios of the two groups.
    p_i : float
        Fraction (in [0, 1]) of group i; p_j = 1 − p_i.
    """
    p = float(p_i)
    if not 0.0 <= p <= 1.0:
        raise InputError(f"p_i: expected a fraction in [0, 1], got {p_i!r}")
    return np.array([p / positive("r_i", r_i), (1 - p) / positive("r_j", r_j)])


def phase_equilibrium(length, width, alpha=1.0) -> np.ndarray:
    """Phase equilibrium φ_i = φ_j (parallel assembly): φ*_i = 1/Σ_k r_k, Eq. (2.13).

    Solved from Eq. (2.9) with the constraints φ_1 = φ_k of Eq. (2.12).
    """
    l = np.atleast_1d(positive("length", length)).astype(float)
    w = float(positive("width", width))
    S = measuring_operator(l, alpha)
    s = l * w
    k = l.size
    A = np.zeros((k - 1, k))
    A[:, 0] = 1.0
    A[np.arange(k - 1), np.arange(1, k)] = -1.0
    if k == 1:
        return solve_lagrangian(S, s)
    return solve_lagrangian(S, s, (A, np.zeros(k - 1)))


def population_equilibrium(length, width, alpha=1.0) -> np.ndarray:
    """Population equilibrium (serial assembly): φ*_i = 1 / (k r_i), Eq. (2.14) for k = 2.

    Each population fills its share 1/k of the fibre–fibre measure: l_i φ_i = w/(k α).
    """
    l = np.atleast_1d(positive("length", length)).astype(float)
    w = float(positive("width", width))
    k = l.size
    S = measuring_operator(l, alpha)
    s = l * w
    if k == 1:
        return solve_lagrangian(S, s)
    # rows: l_0 φ_0 − l_{m+1} φ_{m+1} = 0
    A = np.zeros((k - 1, k))
    A[:, 0] = l[0]
    A[np.arange(k - 1), np.arange(1, k)] = -l[1:]
    return solve_lagrangian(S, s, (A, np.zeros(k - 1)))
