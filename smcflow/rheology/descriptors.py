"""Mesostructure descriptors of an SMC charge from its bundle geometry (thesis §4.3, App. 4.B).

Bundle volume fraction φ (4.32), bundle aspect ratio r (4.33), mesostructure compaction strain
ε# (4.1) and the mechanical parameter K (4.14). SI units.
"""
from __future__ import annotations

import numpy as np

from smcflow.quantities import positive_number

__all__ = ["bundle_fraction", "aspect_ratio", "eps_hash", "stiffness_K", "shear_modulus_from_K"]


def bundle_fraction(fiber_fraction: float | np.ndarray) -> float | np.ndarray:
    """Fibre-bundle volume fraction from the fibre volume fraction, Eq. (4.32).

    φ = (π/2) φ_f: fibres packed inside a bundle fill 2/π of its section.

    Parameters
    ----------
    fiber_fraction : float or ndarray
        Fibre volume fraction φ_f of the compound, in (0, 2/π).

    Returns
    -------
    float or ndarray
        Bundle volume fraction φ, dimensionless.
    """
    return 0.5 * np.pi * np.asarray(fiber_fraction, dtype=float)[()]


def aspect_ratio(fiber_length: float, bundle_width: float) -> float:
    """Aspect ratio of bundles of elliptical cross-section, Eq. (4.33): r = (π/4) l_f / w_b.

    Parameters
    ----------
    fiber_length : float
        Fibre (bundle) length l_f, m.
    bundle_width : float
        Bundle width w_b, m.

    Returns
    -------
    float
        r, dimensionless.
    """
    return 0.25 * np.pi * positive_number("fiber_length", fiber_length) / positive_number("bundle_width", bundle_width)


def eps_hash(phi: float | np.ndarray, r: float | np.ndarray,
             alpha: float | np.ndarray = 1.0) -> float | np.ndarray:
    """Mesostructure compaction strain, Eq. (4.1): ε# = (φ α r − 1)⁺.

    Parameters
    ----------
    phi : float or ndarray
        Bundle volume fraction φ (Eq. (4.32)).
    r : float or ndarray
        Bundle aspect ratio (Eq. (4.33)).
    alpha : float or ndarray, default 1
        Angular factor α (1 for a planar isotropic orientation, thesis §2).

    Returns
    -------
    float or ndarray
        ε# ≥ 0, dimensionless.
    """
    return np.maximum(np.asarray(phi, float) * alpha * r - 1.0, 0.0)[()]


def stiffness_K(shear_modulus: float, bundle_thickness: float, bundle_width: float) -> float:
    """Mechanical parameter of the mesostructure, Eq. (4.14): K = G_f (e_b / w_b)³.

    Parameters
    ----------
    shear_modulus : float
        Transverse shear modulus of the fibres G_f, Pa.
    bundle_thickness, bundle_width : float
        Bundle thickness e_b and width w_b, m.

    Returns
    -------
    float
        K, Pa.
    """
    ratio = positive_number("bundle_thickness", bundle_thickness) / positive_number("bundle_width", bundle_width)
    return positive_number("shear_modulus", shear_modulus) * ratio ** 3


def shear_modulus_from_K(K: float, bundle_thickness: float, bundle_width: float) -> float:
    """Invert Eq. (4.14): G_f = K (w_b / e_b)³, Pa.

    Parameters
    ----------
    K : float
        Mechanical parameter of the mesostructure, Pa.
    bundle_thickness, bundle_width : float
        Bundle thickness e_b and width w_b, m.

    Returns
    -------
    float
        G_f, Pa.
    """
    ratio = positive_number("bundle_thickness", bundle_thickness) / positive_number("bundle_width", bundle_width)
    return positive_number("K", K) / ratio ** 3
