"""Macroscopic packing stress Σ(λ; Ψ) of a compacted random stack (thesis Eqs. (3.38)–(3.40)).

dΣ = df#/(α (lλ)²), Eq. (3.38), integrated from λ = 1:

    Σ = (GSe/(α l³)) ((λ⁻³ − 1)/3 − (λ⁻¹ − 1)/Ψ² + (1/Ψ³)(arctan(1/Ψ) − arctan(λ/Ψ))),   Eq. (3.39)

(shear-dominated, cubic in φ, for Ψ → ∞) and for Ψ → 0 the bending series, Eq. (3.40):

    Σ = (12EIe/(α l⁵)) Σ_{n≥0} (−Ψ²)ⁿ (λ^{−(5+2n)} − 1)/(5 + 2n)

(quintic in φ; alternating signs, as for (3.33)). The closed form is evaluated with
arctan(1/Ψ) − arctan(λ/Ψ) = arctan(Ψ(1 − λ)/(Ψ² + λ)); the series is used where Ψ ≤ λ/2, where
the closed form would cancel to ~ε/Ψ⁵. Σ = 0 for λ ≥ 1. SI units: Pa.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.geometry.section import section_properties
from smcflow.statmech.mean_force import _atan_minus_x, _branches, _series, stretch_ratio

__all__ = ["normalized_packing_stress", "packing_stress"]


def normalized_packing_stress(lam, psi):
    """Σ / (GSe/(α l³)) as a function of λ and Ψ, Eq. (3.39) (series (3.40) for small Ψ)."""
    lam_b, psi_b, out, clo, ser = _branches(lam, psi)
    if np.any(clo):
        l, p = lam_b[clo], psi_b[clo]
        shear = np.expm1(-3.0 * np.log(l)) / 3.0
        d = 1.0 - l
        # −(λ⁻¹ − 1)/Ψ² + arctan(y)/Ψ³, y = Ψδ/(Ψ² + λ), regrouped: −δ/(λ(Ψ² + λ)) + (arctan y − y)/Ψ³
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            rest = np.where(np.isinf(p), 0.0, -d / (l * (p * p + l)) + _atan_minus_x(p * d / (p * p + l)) / p ** 3)
        out[clo] = shear + rest
    if np.any(ser):
        l, p = lam_b[ser], psi_b[ser]
        out[ser] = p * p * _series(l, p, first=5)
    return out[()] if out.ndim == 0 else out


def packing_stress(phi, phi_bulky, alpha, length, width, thickness, shear_modulus, young_modulus=np.inf,
                   section: str = "rectangle"):
    """Packing stress Σ on the platens at volume fraction φ, Pa, Eq. (3.39).

    Parameters are those of :func:`smcflow.statmech.mean_contact_force` plus the angular
    factor α (Eq. (2.16)).
    """
    if not (shear_modulus > 0 and young_modulus > 0):
        raise InputError("shear_modulus, young_modulus: expected strictly positive moduli in Pa")
    if not alpha > 0:
        raise InputError(f"alpha: expected an angular factor in (0, 1], got {alpha!r}")
    s_area, inertia = section_properties(width, thickness, section)
    lam = stretch_ratio(phi, phi_bulky)
    if np.isinf(shear_modulus):
        ei = young_modulus * inertia
        return 12.0 * ei * thickness / (alpha * length ** 5) * np.where(lam < 1, (lam ** -5 - 1.0) / 5.0, 0.0)
    gs = shear_modulus * s_area
    psi = np.sqrt(12.0 * young_modulus * inertia / (gs * length ** 2)) if np.isfinite(young_modulus) else np.inf
    return gs * thickness / (alpha * length ** 3) * normalized_packing_stress(lam, psi)
