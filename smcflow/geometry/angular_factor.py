"""Angular factor α (and its companion β) of a planar orientation distribution.

α = (π/2) ⟨|sin(θ − θ')|⟩ over all pairs, Eq. (2.16) / (2.21); β = (π/2) ⟨|cos(θ − θ')|⟩,
Eq. (2.21). α = 1 for the isotropic law and α → 0 for aligned objects. For the uniform law on
[−γ, γ] Eq. (2.16) has the closed form π(2γ − sin 2γ)/(4γ²) (:func:`angular_factor_uniform`);
the thesis's α = sin γ, Eq. (2.35), approximates it from below, by up to 1 − 3/π = 4.5 % as
γ → 0 (docs/mesostructure.md). Angles in rad; both factors are dimensionless.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from smcflow.errors import InputError

__all__ = ["angular_factor", "angular_factor_cos", "angular_factor_density", "angular_factor_uniform",
           "angular_factor_uniform_std", "angular_factor_sin_gamma"]


def _sorted_angles(theta: np.ndarray, name: str) -> np.ndarray:
    t = np.asarray(theta, dtype=float).ravel()
    if t.size < 2:
        raise InputError(f"{name}: expected at least 2 orientations to form a pair, got {t.size}")
    if not np.all(np.isfinite(t)):
        raise InputError(f"{name}: expected finite angles in rad")
    return np.sort(np.mod(t, np.pi))


def angular_factor(theta: np.ndarray) -> float:
    """Angular factor α = (π/2) ⟨|sin(θ_i − θ_j)|⟩ over all pairs i ≠ j, Eq. (2.16).

    Exact, in O(N log N): with the angles sorted in [0, π), every difference θ_j − θ_i (j > i)
    lies in [0, π) where sin ≥ 0, so the sum of |sin| splits into prefix sums of cos θ and sin θ.
    Averaging over *all* pairs, not over crossing pairs only (which biases α upward: aligned pairs
    rarely cross).

    Parameters
    ----------
    theta : array_like (N,)
        Orientations, rad (any range; folded modulo π).

    Returns
    -------
    float
        α in [0, 1].
    """
    t = _sorted_angles(theta, "theta")
    n = t.size
    c, s = np.cos(t), np.sin(t)
    cc = np.concatenate([[0.0], np.cumsum(c)[:-1]])  # sum over i < j
    cs = np.concatenate([[0.0], np.cumsum(s)[:-1]])
    total = float(np.sum(s * cc - c * cs))  # Σ_{i<j} sin(θ_j − θ_i)
    return float(np.pi / 2 * total / (n * (n - 1) / 2))


def angular_factor_cos(theta: np.ndarray) -> float:
    """Companion factor β = (π/2) ⟨|cos(θ_i − θ_j)|⟩ over all pairs i ≠ j, Eq. (2.21).

    Exact in O(N log N): cos(θ_j − θ_i) ≥ 0 when θ_j − θ_i ≤ π/2, found by a binary search.
    β = 1 for the isotropic law and π/2 for aligned objects.
    """
    t = _sorted_angles(theta, "theta")
    n = t.size
    c, s = np.cos(t), np.sin(t)
    pc = np.concatenate([[0.0], np.cumsum(c)])
    ps = np.concatenate([[0.0], np.cumsum(s)])
    j = np.arange(n)
    k = np.minimum(np.searchsorted(t, t - np.pi / 2, side="left"), j)
    # Σ_{i<j} |cos(θ_j − θ_i)| = Σ_{k<=i<j} cos − Σ_{i<k} cos
    near = c * (pc[j] - pc[k]) + s * (ps[j] - ps[k])
    far = c * pc[k] + s * ps[k]
    total = float(np.sum(near - far))
    return float(np.pi / 2 * total / (n * (n - 1) / 2))


def angular_factor_density(density: Callable[[np.ndarray], np.ndarray], *, grid: int = 2048) -> tuple[float, float]:
    """Angular factors (α, β) of an orientation density ψ(θ) on [0, π), Eq. (2.16), (2.21).

    α = (π/2) ∬ |sin(θ − θ')| ψ(θ) ψ(θ') dθ dθ' for independent orientations; ψ need not be
    normalised. Midpoint rule on ``grid`` points (error O(grid⁻²) for smooth ψ).

    Returns
    -------
    (float, float)
        α and β.
    """
    h = np.pi / grid
    t = (np.arange(grid) + 0.5) * h
    try:
        psi = np.asarray(density(t), dtype=float) * np.ones_like(t)
    except Exception as e:
        raise InputError(f"density: psi(theta) failed on an array of angles: {e}") from e
    if not np.all(np.isfinite(psi)) or np.any(psi < 0) or psi.sum() <= 0:
        raise InputError("density: expected a finite, non-negative, non-zero psi(theta) on [0, pi)")
    w = psi / psi.sum()
    # circular correlation over the period π: kernel |sin| and |cos| of the lag
    lag = np.arange(grid) * h
    fw = np.fft.rfft(w)
    corr = np.fft.irfft(fw * np.conj(fw), n=grid)  # corr[k] = Σ_i w_i w_{i+k}
    alpha = float(np.pi / 2 * np.sum(corr * np.abs(np.sin(lag))))
    beta = float(np.pi / 2 * np.sum(corr * np.abs(np.cos(lag))))
    return alpha, beta


def _check_gamma(gamma: float) -> float:
    gamma = float(gamma)
    if not np.isfinite(gamma) or not (0.0 <= gamma <= np.pi / 2):
        raise InputError(f"gamma: expected an angle in [0, pi/2] rad, got {gamma!r}")
    return gamma


def angular_factor_uniform(gamma: float) -> float:
    """Exact angular factor of orientations uniform on [−γ, γ]: Eq. (2.16) in closed form.

    The difference d = θ − θ' of two independent angles is triangular on [−2γ, 2γ], with
    density (2γ − |d|)/(4γ²). For γ ≤ π/2, |d| ≤ π so that |sin d| = sin |d|, and
    ∫₀^{2γ} sin(d) (2γ − d) dd = 2γ − sin 2γ (one integration by parts), hence

        α(γ) = (π/2) ⟨|sin d|⟩ = (π/2) · 2 (2γ − sin 2γ)/(4γ²) = π (2γ − sin 2γ) / (4γ²),

    with α(π/2) = 1 and α(γ) = (π/3) γ (1 − γ²/5 + …) as γ → 0.

    The thesis approximates this by α = sin γ, Eq. (2.35) (:func:`angular_factor_sin_gamma`):
    equal at γ = π/2, sin γ is below the exact value by 1.6 % at π/3, 2.7 % at π/4, 4.0 % at π/8
    and 1 − 3/π = 4.5 % as γ → 0 (docs/mesostructure.md).

    Raises
    ------
    InputError
        If ``gamma`` is not in [0, π/2].
    """
    gamma = _check_gamma(gamma)
    if gamma < 1e-4:  # series: (2γ − sin 2γ) ≈ (2γ)³/6 − (2γ)⁵/120, avoids cancellation
        return float(np.pi * (gamma / 3 - gamma ** 3 / 15))
    return float(np.pi * (2 * gamma - np.sin(2 * gamma)) / (4 * gamma ** 2))


def angular_factor_uniform_std(gamma: float, n: int) -> float:
    """Standard deviation of the all-pairs estimator :func:`angular_factor` for ``n`` orientations
    drawn uniformly on [−γ, γ]: the sampling error of a measured α, Eq. (2.16).

    The all-pairs mean of h(θ, θ') = (π/2)|sin(θ − θ')| is a U-statistic of degree 2 (unbiased
    for α), whose variance is exactly

        Var = 2 [2 (n − 2) ζ₁ + ζ₂] / (n (n − 1)),

    with ζ₂ = Var h and ζ₁ = Var g, g(θ) = E[h | θ]. For γ ≤ π/2 the conditional mean has the
    closed form g(θ) = (π/(2γ)) (1 − cos θ cos γ) (∫|sin| over [θ − γ, θ + γ] ∋ 0), so

        ζ₁ = (π cos γ/(2γ))² [1/2 + sin 2γ/(4γ) − (sin γ/γ)²],
        ζ₂ = (π²/8) [1 − (sin 2γ/(2γ))²] − α².

    For the isotropic law (γ = π/2) ζ₁ = 0: the error falls as 1/n instead of 1/√n.

    Parameters
    ----------
    gamma : float
        Half-width of the law, rad, in [0, π/2].
    n : int
        Number of orientations (≥ 2).

    Returns
    -------
    float
        Standard deviation of the measured α (dimensionless).

    Raises
    ------
    InputError
        If ``gamma`` is not in [0, π/2] or ``n`` < 2.
    """
    gamma = _check_gamma(gamma)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise InputError(f"n: expected an integer number of orientations >= 2 (one pair), got {n!r}")
    if gamma == 0.0:  # every pair is aligned: α = 0 without error
        return 0.0
    alpha = angular_factor_uniform(gamma)
    sinc = np.sin(gamma) / gamma
    var_cos = max(0.5 + np.sin(2 * gamma) / (4 * gamma) - sinc ** 2, 0.0)
    zeta1 = (np.pi * np.cos(gamma) / (2 * gamma)) ** 2 * var_cos
    zeta2 = max(np.pi ** 2 / 8 * (1 - (np.sin(2 * gamma) / (2 * gamma)) ** 2) - alpha ** 2, 0.0)
    n = int(n)
    return float(np.sqrt(2 * (2 * (n - 2) * zeta1 + zeta2) / (n * (n - 1))))


def angular_factor_sin_gamma(gamma: float) -> float:
    """The thesis's angular factor for a uniform law on [−γ, γ]: α = sin γ, Eq. (2.35).

    An approximation of the exact :func:`angular_factor_uniform`, equal to it at γ = 0 and π/2
    and below it in between (relative error −4.5 % as γ → 0, docs/mesostructure.md).

    Raises
    ------
    InputError
        If ``gamma`` is not in [0, π/2].
    """
    return float(np.sin(_check_gamma(gamma)))
