"""Bulky and packed volume fractions of random stacks, bulky thickness and bundles per layer.

The central result is φ* = c / (α r), Eq. (2.18), with the special cases: identical random
fibres φ* = 1/r (Eq. (2.10)); disks 1/(2π) (Eq. (2.20)); tapes (Eq. (2.23)); planar convex
objects (Eq. (2.25)); spheres 1/(4π) bulky, 2/π packed (Eqs. (2.32)–(2.33)); planar objects
packed = 2 × bulky (§2.3.3.5). The bulky thickness is h* = N v / (L² φ*) (Eq. (2.34)) and the
number of bundles per layer N(z) = N e_b / h* (§2.4.3). Volume fractions are dimensionless,
lengths in m, volumes in m³.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import positive, unit_interval

__all__ = [
    "bulky_fraction",
    "bulky_fraction_fibres",
    "bulky_fraction_disks",
    "bulky_fraction_tapes",
    "bulky_fraction_convex",
    "bulky_fraction_spheres",
    "packed_fraction_spheres",
    "packed_fraction_planar",
    "bulky_thickness",
    "bundles_per_layer",
]


def bulky_fraction(c, alpha, r):
    """Bulky volume fraction φ* = c / (α r), Eq. (2.18).

    Parameters
    ----------
    c : float
        Shape parameter (mean contacts per crossing pair, > 0).
    alpha : float
        Angular factor in (0, 1].
    r : float
        Aspect ratio (> 0).
    """
    return positive("c", c) / (unit_interval("alpha", alpha) * positive("r", r))


def bulky_fraction_fibres(length, width, alpha=1.0):
    """φ* = 1 / (α r), r = l / w: identical straight fibres (c = 1), Eqs. (2.10), (2.18)."""
    return bulky_fraction(1.0, alpha, positive("length", length) / positive("width", width))


def bulky_fraction_disks():
    """φ* = 1 / (2π) ≈ 16 % for stacked disks (c = 2, α = 1, r = 4π), Eq. (2.20).

    By the isoperimetric inequality this is the largest bulky fraction of a planar stack.
    """
    return 1.0 / (2.0 * np.pi)


def bulky_fraction_tapes(length, width, alpha_b=1.0, beta_b=1.0):
    """φ* = 1 / (α_b r_b + 2 β_b + π + α_b / r_b) for rectangular tapes, Eq. (2.23).

    Parameters
    ----------
    length, width : float
        Tape length l_f and width w_b, m (r_b = l_f / w_b, any value > 0).
    alpha_b, beta_b : float
        (π/2)⟨|sin Δθ|⟩ in [0, 1] and (π/2)⟨|cos Δθ|⟩ in [1, π/2] of the tape axes, Eq. (2.21);
        isotropic tapes have α_b = β_b = 1, aligned tapes α_b = 0, β_b = π/2 (φ* = 1/(2π)).
    """
    rb = positive("length", length) / positive("width", width)
    ab = unit_interval("alpha_b", alpha_b, open_low=False)
    bb = np.asarray(beta_b, dtype=float)
    if np.any(bb < 1 - 1e-12) or np.any(bb > np.pi / 2 + 1e-12):
        raise InputError(f"beta_b: expected a value in [1, pi/2], got {beta_b!r}")
    return 1.0 / (ab * rb + 2 * bb + np.pi + ab / rb)


def bulky_fraction_convex(perimeter, area, alpha=1.0):
    """φ* = 1 / (α r + π) for identical planar convex objects, Eq. (2.25).

    Here r = p² / (4 s) (p perimeter, s area): the convention of the tapes, Eq. (2.22), in
    which Eq. (2.25) is printed, and which follows from Santaló's Eq. (2.24) with Eq. (2.18).
    Disks (p²/(4s) = π) give 1/(2π), Eq. (2.20); tapes give Eq. (2.23) with β_b = α_b.
    """
    r = positive("perimeter", perimeter) ** 2 / (4 * positive("area", area))
    return 1.0 / (unit_interval("alpha", alpha) * r + np.pi)


def bulky_fraction_spheres():
    """φ* = 1 / (4π) ≈ 8 % for a bulky stack of identical spheres, Eq. (2.32)."""
    return 1.0 / (4.0 * np.pi)


def packed_fraction_spheres():
    """φ* = 2 / π ≈ 64 % for packed spheres (8 symmetries removed), Eq. (2.33)."""
    return 2.0 / np.pi


def packed_fraction_planar(phi_bulky):
    """Packed fraction of planar objects: twice the bulky fraction (§2.3.3.5).

    Removing the vertical symmetry halves the contact configurations, Eq. (2.26).
    """
    phi = positive("phi_bulky", phi_bulky)
    if np.any(phi > 0.5):
        raise InputError(f"phi_bulky: expected a bulky fraction <= 1/2 so that the packed one is <= 1, got {phi_bulky!r}")
    return 2.0 * phi


def bulky_thickness(n, volume, size, phi_bulky):
    """Bulky thickness h* = N v / (L² φ*), Eq. (2.34).

    Parameters
    ----------
    n : int
        Number of objects N.
    volume : float
        Volume of one object v, m³.
    size : float
        Side L of the square deposition domain, m.
    phi_bulky : float
        Bulky volume fraction φ*.

    Returns
    -------
    float
        h*, m.
    """
    if np.any(np.asarray(n) <= 0):
        raise InputError(f"n: expected a positive number of objects, got {n!r}")
    return n * positive("volume", volume) / (positive("size", size) ** 2 * positive("phi_bulky", phi_bulky))


def bundles_per_layer(n, thickness, h_bulky):
    """Expected number of bundles per layer N(z) = N e_b / h* (§2.4.3).

    With h* from :func:`bulky_thickness` this is L² φ* e_b / v, independent of N.
    """
    if np.any(np.asarray(n) <= 0):
        raise InputError(f"n: expected a positive number of bundles, got {n!r}")
    return n * positive("thickness", thickness) / positive("h_bulky", h_bulky)
