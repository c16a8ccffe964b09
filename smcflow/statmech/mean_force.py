"""Mean contact force f#(λ; Ψ) in a compacted random stack of beams (thesis §3.4.2.1).

Integrating the serial shear + bending stiffness, Eq. (3.30), from the bulky state λ = 1:

    f# = (GSe/l) ((λ⁻¹ − 1) + (1/Ψ)(arctan(λ/Ψ) − arctan(1/Ψ))),   λ ≤ 1,      Eq. (3.31)

with λ = φ*/φ (3.32) and Ψ = Ψ(l) = (e/l)√(E/G) (3.29), i.e. Ψ² = 12EI/(GSl²). For Ψ → 0 the
bending series, Eq. (3.33):

    f# = (12EIe/l³) Σ_{n≥0} (−Ψ²)ⁿ (λ^{−(3+2n)} − 1)/(3 + 2n)

(the thesis prints all the signs as "+"; integrating (3.30) gives alternating signs, checked here
against the closed form). The series converges for Ψ < λ. Numerically, (3.31) is evaluated as
δΨ²/(λ(λ + Ψ²)) + (arctan x − x)/Ψ, δ = 1 − λ, x = Ψ(λ − 1)/(λ + Ψ²) (the same expression
regrouped: no cancellation for large Ψ nor for λ → 1); for Ψ ≤ λ/2 the series is used instead (the closed form loses ~ε/Ψ² there). Both agree
to 1e-12 where both are valid (tests). f# = 0 for λ ≥ 1 (no contact force below φ*).
Ψ = Ψ(l) with l the bundle length; the element length lλ is carried by λ inside (3.30). (3.28) and
(3.30) as printed lack the 12 of 12EI that (3.31)/(3.33) need (the thesis' typo). For the beam
models the measured force starts at the rigid-motion bound φ_c ≈ 2.2 φ* (bundles tilt rigidly
before they bend), not at λ = 1: see tests/test_compaction_statistics.py.
SI units: forces in N.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.geometry.section import section_properties

__all__ = ["mean_contact_force", "mean_contact_force_series", "normalized_mean_force",
           "stretch_ratio", "SERIES_SWITCH"]

#: the series (3.33) is used where Ψ ≤ SERIES_SWITCH · λ
SERIES_SWITCH = 0.5


def stretch_ratio(phi, phi_bulky):
    """Vertical stretch ratio λ = φ*/φ = h/h*, Eq. (3.32)."""
    phi = np.asarray(phi, float)
    phi_bulky = np.asarray(phi_bulky, float)
    if np.any(phi <= 0) or np.any(phi_bulky <= 0):
        raise InputError("phi, phi_bulky: expected strictly positive volume fractions")
    return phi_bulky / phi


def _check(lam, psi):
    lam = np.asarray(lam, float)
    psi = np.asarray(psi, float)
    if np.any(~np.isfinite(lam)) or np.any(lam <= 0):
        raise InputError("lam: expected a stretch ratio λ = φ*/φ > 0")
    if np.any(np.isnan(psi)) or np.any(psi <= 0):
        raise InputError("psi: expected Ψ > 0 (use numpy.inf for the pure shear model)")
    return lam, psi


def _branches(lam, psi):
    """Checked, broadcast λ and Ψ, a zero result, and where it takes the closed form or the series.

    λ ≥ 1 (no compaction) leaves 0; elsewhere the closed form, except for Ψ ≤ SERIES_SWITCH · λ,
    where it cancels and its series is used. Shared by Eqs. (3.31)/(3.33) and (3.39)/(3.40).
    """
    lam, psi = _check(lam, psi)
    lam_b, psi_b = np.broadcast_arrays(lam, psi)
    comp = lam_b < 1.0
    ser = comp & (psi_b <= SERIES_SWITCH * lam_b)
    return lam_b, psi_b, np.zeros(lam_b.shape), comp & ~ser, ser


def _atan_minus_x(x):
    """arctan(x) − x without cancellation for small |x|."""
    x = np.asarray(x, float)
    small = np.abs(x) < 1e-2
    x2 = x * x
    ser = x * x2 * (-1 / 3 + x2 * (1 / 5 + x2 * (-1 / 7 + x2 / 9)))
    return np.where(small, ser, np.arctan(x) - x)


def _series(lam, psi, terms=200, first=3):
    """Σ (−Ψ²)ⁿ (λ^{−(k+2n)} − 1)/(k+2n), k = ``first``, summed until the terms vanish (Ψ < λ).

    k = 3 is the bending-limit series of the mean force (3.33), k = 5 that of the packing
    stress (3.40).
    """
    q = -(psi * psi)
    out = np.zeros(np.broadcast(lam, psi).shape)
    qn = np.ones_like(out)
    # λ^{-(k+2n)} − 1 computed as expm1(−p log1p(λ − 1)) for accuracy near λ = 1
    ln_inv = -np.log1p(np.broadcast_to(lam, out.shape) - 1.0)
    for n in range(terms):
        p = first + 2 * n
        term = qn * np.expm1(p * ln_inv) / p
        out = out + term
        if np.all(np.abs(term) <= 1e-17 * np.abs(out)):
            break
        qn = qn * q
    return out


def normalized_mean_force(lam, psi):
    """f# / (GSe/l) as a function of λ and Ψ, Eq. (3.31) (series (3.33) for small Ψ).

    Parameters
    ----------
    lam : array_like
        Stretch ratio λ = φ*/φ (> 0); λ ≥ 1 gives 0.
    psi : array_like
        Ψ(l) > 0; ``inf`` for the shear model.
    """
    lam_b, psi_b, out, clo, ser = _branches(lam, psi)
    if np.any(clo):
        l, p = lam_b[clo], psi_b[clo]
        d = 1.0 - l
        # (λ⁻¹ − 1) + arctan(x)/Ψ with x = −Ψ δ/(λ + Ψ²), δ = 1 − λ, regrouped without cancellation:
        # δΨ²/(λ(λ + Ψ²)) + (arctan x − x)/Ψ
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            frac = np.where(np.isinf(p), d / l, d / (l * (l / (p * p) + 1.0)))
            rest = np.where(np.isinf(p), 0.0, _atan_minus_x(-p * d / (l + p * p)) / p)
        out[clo] = frac + rest
    if np.any(ser):
        l, p = lam_b[ser], psi_b[ser]
        out[ser] = p * p * _series(l, p)
    return out[()] if out.ndim == 0 else out


def mean_contact_force(phi, phi_bulky, length, width, thickness, shear_modulus, young_modulus=np.inf,
                       section: str = "rectangle"):
    """Mean contact force f# between bundles at volume fraction φ, N, Eq. (3.31).

    Parameters
    ----------
    phi, phi_bulky : array_like
        Volume fraction and bulky volume fraction φ* (λ = φ*/φ).
    length, width, thickness : float
        Bundle l, w, e, m.
    shear_modulus : float
        G, Pa; ``inf`` for the pure bending model.
    young_modulus : float
        E, Pa; ``inf`` (default) for the pure shear model.
    section : {"rectangle", "ellipse"}

    Returns
    -------
    float or ndarray
        f#, N.
    """
    if not (shear_modulus > 0 and young_modulus > 0):
        raise InputError("shear_modulus, young_modulus: expected strictly positive moduli in Pa")
    s_area, inertia = section_properties(width, thickness, section)
    lam = stretch_ratio(phi, phi_bulky)
    if np.isinf(shear_modulus):
        # pure bending: (12EIe/l³) ε^(-3) = (EIe/l³)·4(λ⁻³ − 1)
        ei = young_modulus * inertia
        return 12.0 * ei * thickness / length ** 3 * np.where(lam < 1, (lam ** -3 - 1.0) / 3.0, 0.0)
    gs = shear_modulus * s_area
    psi = np.sqrt(12.0 * young_modulus * inertia / (gs * length ** 2)) if np.isfinite(young_modulus) else np.inf
    return gs * thickness / length * normalized_mean_force(lam, psi)


def mean_contact_force_series(lam, psi, terms: int = 200):
    """f# / (GSe/l) from the bending series, Eq. (3.33); valid for Ψ < λ < 1."""
    lam, psi = _check(lam, psi)
    if np.any(psi >= lam):
        raise InputError("psi: the bending series (3.33) converges only for Ψ < λ")
    return np.where(lam < 1, psi * psi * _series(lam, psi, terms), 0.0)
