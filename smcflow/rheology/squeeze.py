"""Radial squeeze flow of a cylindrical SMC charge between parallel platens (thesis §4.3.5, App. 4.B).

Charge radius from volume conservation (4.6)–(4.7), compression stress of the visco-friction
model (4.12), its first-order form (4.13)/(4.47), the same stress along any gap history with the
evolution law of :mod:`smcflow.rheology.evolution` (which equals (4.13) at constant speed), and
the closed-form platen force. SI units; compression is positive (strain, strain rate, stress,
force).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import integer, positive, positive_number, within
from smcflow.rheology.evolution import friction_stress, kappa_from_C
from smcflow.rheology.friction import mu_hash as _mu_hash

if TYPE_CHECKING:  # pragma: no cover
    from smcflow.rheology.material_card import MaterialCard

__all__ = ["R0", "radius", "squeeze_stress", "squeeze_stress_first_order", "squeeze_stress_evolved",
           "squeeze_force_analytic", "squeeze_force_history", "squeeze_force_at_gaps"]


def R0(mass: float, density: float, h0: float) -> float:
    """Initial charge radius from its mass, Eq. (4.6): R0 = √(m / (π ρ h0)).

    Parameters
    ----------
    mass : float
        Charge mass m, kg.
    density : float
        Compound density ρ, kg/m³.
    h0 : float
        Thickness at the start of the flow (point P2), m.

    Returns
    -------
    float
        R0, m.
    """
    mass, density, h0 = positive_number("mass", mass), positive_number("density", density), positive_number("h0", h0)
    return float(np.sqrt(mass / (np.pi * density * h0)))


def radius(h: float | np.ndarray, h0: float, R0: float) -> float | np.ndarray:
    """Charge radius at gap h by volume conservation, Eq. (4.7): R = R0 √(h0 / h).

    Parameters
    ----------
    h : float or ndarray
        Current gap, m (> 0).
    h0, R0 : float
        Gap and radius at the start of the flow, m.

    Returns
    -------
    float or ndarray
        R, m.
    """
    h = positive("radius: h (the gap)", h, array=True)
    return (R0 * np.sqrt(h0 / h))[()]


def squeeze_stress(mu: float, mu_hash: float | np.ndarray, R: float | np.ndarray,
                   h: float | np.ndarray, eps_dot: float | np.ndarray) -> float | np.ndarray:
    """Compression stress of the visco-friction model, Eq. (4.12).

    Σ = (3/2) (R/h)² μ ε̇ + μ# ε̇ — the no-slip Newtonian radial squeeze (Engmann et al. 2005)
    in parallel with the friction of the fibrous mesostructure (4.11).

    Parameters
    ----------
    mu : float
        Viscosity μ, Pa·s.
    mu_hash : float or ndarray
        Friction viscosity μ# = H K ε# (Eq. (4.11)), Pa·s.
    R, h : float or ndarray
        Charge radius and gap, m.
    eps_dot : float or ndarray
        Compression strain rate ε̇ = −ḣ/h, 1/s.

    Returns
    -------
    float or ndarray
        Σ = F / (π R²), Pa.
    """
    R = np.asarray(R, float)
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    return (1.5 * (R / h) ** 2 * mu * e + np.asarray(mu_hash, float) * e)[()]


def squeeze_stress_first_order(mu: float, mu0_hash: float, k0: float, R: float | np.ndarray,
                               h: float | np.ndarray, eps_dot: float | np.ndarray,
                               eps: float | np.ndarray, eps_dot0: float) -> float | np.ndarray:
    """First-order visco-friction compression stress, Eqs. (4.13)/(4.47).

    Σ = (3/2) (R/h)² μ ε̇ + μ0# ε̇0 − k0 ε, with ε = −ln(h/h0) the logarithmic strain.

    Parameters
    ----------
    mu : float
        Viscosity μ, Pa·s.
    mu0_hash : float
        Initial friction viscosity μ0#, Pa·s.
    k0 : float
        Relaxation stiffness k0 = −∂τ#/∂ε at ε = 0, Pa.
    R, h : float or ndarray
        Charge radius and gap, m.
    eps_dot : float or ndarray
        ε̇ = −ḣ/h, 1/s.
    eps : float or ndarray
        ε = ln(h0/h).
    eps_dot0 : float
        Strain rate at the start of the flow ε̇0 = −ḣ0/h0, 1/s.

    Returns
    -------
    float or ndarray
        Σ, Pa.
    """
    R = np.asarray(R, float)
    h = np.asarray(h, float)
    return (1.5 * (R / h) ** 2 * mu * np.asarray(eps_dot, float) + mu0_hash * eps_dot0
            - k0 * np.asarray(eps, float))[()]


def squeeze_stress_evolved(mu: float, mu0_hash: float, k0: float, R: float | np.ndarray,
                           h: float | np.ndarray, eps_dot: float | np.ndarray, eps: float | np.ndarray,
                           eps_dot0: float) -> float | np.ndarray:
    """Compression stress (4.12) along any gap history, with the evolution law, from (μ, μ0#, k0).

    Σ = (3/2)(R/h)² μ ε̇ + τ#, τ# = H K ε# ε̇ with ε# = (ε0# − κ ε)⁺ e^(−ε) (docs/model.md,
    "Evolution law"). With μ0# = H K ε0# (4.11) and κ = k0/(H K ε̇0), H K scales out:

        τ# = (μ0# − k0 ε / ε̇0)⁺ e^(−ε) ε̇,

    so Σ is linear in (μ, μ0#, k0) wherever the network holds (μ0# ε̇0 > k0 ε), and equals (4.13),
    μ0# ε̇0 − k0 ε, at constant speed (ε̇ = ε̇0 e^ε). This is the model the calibration fits.

    Parameters
    ----------
    mu, mu0_hash : float
        Viscosity μ and initial friction viscosity μ0#, Pa·s.
    k0 : float
        Relaxation stiffness, Pa (any sign; k0 < 0: the friction grows).
    R, h : float or ndarray
        Charge radius and gap, m.
    eps_dot : float or ndarray
        ε̇ = −ḣ/h, 1/s (the record's own, not necessarily ε̇0 e^ε).
    eps : float or ndarray
        ε = ln(h0/h), the strain since the start of the flow.
    eps_dot0 : float
        Strain rate at the start of the flow, 1/s (> 0): it converts k0 into κ.

    Returns
    -------
    float or ndarray
        Σ, Pa.
    """
    R = np.asarray(R, float)
    h = np.asarray(h, float)
    e = np.asarray(eps_dot, float)
    # friction_stress with H K = 1: ε0# → μ0#, κ → k0/ε̇0 (the law is homogeneous in H K)
    tau = friction_stress(eps, e, 1.0, mu0_hash, k0 / positive_number("eps_dot0", eps_dot0))
    return (1.5 * (R / h) ** 2 * mu * e + tau)[()]


def squeeze_force_analytic(card: "MaterialCard", h0: float, R0: float, h_end: float, speed: float,
                           evolution: bool = True, n: int = 2001
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platen force of a homogeneous radial squeeze at constant closing speed, in closed form.

    The gap closes as h(t) = h0 − v t, so ε̇ = v/h, ε = ln(h0/h) and R = R0 √(h0/h) (4.7).
    The stress is Eq. (4.12) with μ# = H K ε# (4.11):

    - ``evolution=False``: the mesostructure is frozen, μ# = H K ε0#;
    - ``evolution=True``: ε# follows the evolution law, ε# = (ε0# − κ ε)⁺ e^(−ε) with
      κ = α r C − ε0# (:func:`smcflow.rheology.network_strain`), which makes the friction stress
      exactly Eq. (4.13), τ# = μ0# ε̇0 − k0 ε with k0 = H K ε̇0 κ = η0 K C − τ0# (Eq. (4.16)), at
      every ε (down to zero where the network lets go, ε = ε0#/κ for κ > 0).

    The force is F = Σ π R² (Eq. (4.8)). In the Newtonian limit (H K = 0) this is Stefan's law
    F = 3 π μ R⁴ v / (2 h³).

    Parameters
    ----------
    card : MaterialCard
        Material (μ, H·K, C, α, bundle geometry, fibre fraction).
    h0, R0 : float
        Gap and charge radius at the start of the flow, m.
    h_end : float
        Final gap, m (0 < h_end < h0).
    speed : float
        Closing speed v = −ḣ > 0, m/s.
    evolution : bool, default True
        Evolve the mesostructure with the card's C, or keep μ# constant.
    n : int, default 2001
        Number of time samples (≥ 2).

    Returns
    -------
    t : ndarray (n,)
        Time from the start of the flow, s.
    gap : ndarray (n,)
        Gap h(t), m.
    force : ndarray (n,)
        Compression force on the platen, N (positive).
    """
    h0 = positive_number("h0", h0)
    R0 = positive_number("R0", R0)
    h_end = positive_number("h_end", h_end)
    speed = positive_number("speed", speed)
    within("h_end", h_end, 0.0, h0, open_low=True, open_high=True, unit="m", why="below h0: the press closes")
    n = integer("n", n, 2)
    t = np.linspace(0.0, (h0 - h_end) / speed, int(n))
    gap = h0 - speed * t
    gap[-1] = h_end
    eps_dot = speed / gap
    return t, gap, squeeze_force_history(card, gap, eps_dot, h0, R0, evolution=evolution)


def squeeze_force_history(card: "MaterialCard", h: np.ndarray, eps_dot: np.ndarray, h0: float,
                          R0: float, evolution: bool = True) -> np.ndarray:
    """Platen force of a homogeneous radial squeeze along a given gap history, closed form.

    F = π R² Σ (4.8) with Σ of Eq. (4.12), R = R0 √(h0/h) (4.7), ε = ln(h0/h) and the card's
    evolution law τ# = H K ε# ε̇, ε# = (ε0# − κ ε)⁺ e^(−ε) (or ε# = ε0# if ``evolution`` is off).
    The gap need not close at constant speed: this is what a card predicts for a measured
    record's own h(t) (the round trip of ``smcflow calibrate --check``).

    Parameters
    ----------
    card : MaterialCard
    h : ndarray
        Gap (sample thickness), m (> 0).
    eps_dot : ndarray
        Compression strain rate −ḣ/h at those gaps, 1/s.
    h0, R0 : float
        Gap and charge radius at the start of the flow, m.
    evolution : bool, default True
        Evolve the mesostructure, or freeze it at ε0#.

    Returns
    -------
    ndarray
        Force, N.
    """
    h = positive("squeeze_force_history: h (the gap)", h, array=True)
    e = np.asarray(eps_dot, float)
    R = R0 * np.sqrt(h0 / h)
    eps = np.log(h0 / h)
    if evolution:
        kappa = kappa_from_C(card.C, card.alpha * card.r, card.eps_hash)
        tau = friction_stress(eps, e, card.HK, card.eps_hash, kappa)
    else:
        tau = _mu_hash(card.HK, card.eps_hash) * e
    sigma = squeeze_stress(card.mu, 0.0, R, h, e) + tau
    return sigma * np.pi * R ** 2


def squeeze_force_at_gaps(gap: np.ndarray, *, mu: float, h0: float, R0: float, speed: float,
                          fill: bool, card: "MaterialCard | None" = None, evolution: bool = True) -> np.ndarray:
    """Closed-form platen force at the gaps ``gap`` of a squeeze at constant closing speed, N.

    The reference curve of every squeeze verification (``smcflow squeeze``, the tutorials, the
    solver tests):

    - Newtonian (``card`` None): Stefan's law F = 3πμR⁴v/(2h³), Eq. (4.30), i.e. Eq. (4.12) with
      μ# = 0 and F = π R² Σ (4.8), with R = R0 when the charge fills the platens (``fill``) and
      R = R0 √(h0/h) (Eq. (4.7)) when it spreads;
    - with a material card: F = π R² Σ of Eq. (4.12) for the spreading charge, μ# constant
      (``evolution=False``) or evolving by (5.3)–(5.4) (:func:`squeeze_force_history` at
      ε̇ = v/h).

    Parameters
    ----------
    gap : ndarray
        Gaps h, m (0 < h ≤ h0).
    mu : float
        Viscosity μ, Pa·s (the Newtonian case; a card brings its own).
    h0, R0 : float
        Gap and charge radius at the start of the flow, m.
    speed : float
        Closing speed v = −ḣ > 0, m/s.
    fill : bool
        The charge fills the platens (R constant) instead of spreading.
    card : MaterialCard, optional
        Visco-friction material; needs a spreading charge.
    evolution : bool, default True
        With a card: evolve the mesostructure, or keep μ# = H K ε0#.

    Returns
    -------
    ndarray
        Force on the platen, N (positive).
    """
    h0 = positive_number("h0", h0)
    R0 = positive_number("R0", R0)
    speed = positive_number("speed", speed)
    gap = positive("squeeze_force_at_gaps: gap", gap, array=True)
    if card is None:
        R = np.full_like(gap, R0) if fill else radius(gap, h0, R0)
        return np.pi * R ** 2 * squeeze_stress(mu, 0.0, R, gap, speed / gap)
    if fill:
        raise InputError("squeeze_force_at_gaps: the visco-friction closed form (4.12) is for a spreading "
                         "charge (R = R0 √(h0/h)); use fill=False with a material card")
    return squeeze_force_history(card, gap, speed / gap, h0, R0, evolution=evolution)
