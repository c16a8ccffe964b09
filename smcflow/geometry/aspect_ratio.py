"""Aspect ratio r of fibres, fibre bundles, tapes and planar convex objects (thesis §2.3).

r = l/w for thin slender fibres (Eq. (2.10)); r = l²/s from perimeter l and area s for planar
objects (Eq. (2.19)); r = l/w = l²/s = κ² s in 3D with the generalised dimensions of Eq. (2.29)
(Eq. (2.28)); r = (π/4) l_f/w_b for bundles of elliptical section (Eq. (4.33), §2.3.3.5); and
r = r_b + 2 + 1/r_b for tapes (Eq. (2.22)). Lengths in m; r is dimensionless.
"""
from __future__ import annotations

import numpy as np

from smcflow.quantities import positive

__all__ = [
    "aspect_ratio",
    "aspect_ratio_planar",
    "aspect_ratio_surface",
    "aspect_ratio_elliptical",
    "aspect_ratio_tape",
    "generalised_dimensions",
]


def aspect_ratio(length, width):
    """r = l / w of a thin slender fibre, Eq. (2.10).

    Parameters
    ----------
    length, width : float or array_like
        Fibre length and width, m.
    """
    return positive("length", length) / positive("width", width)


def aspect_ratio_planar(perimeter, area):
    """r = l² / s of a planar object of perimeter l and area s (so that s = l w), Eq. (2.19).

    A disk has r = 4π; the convex-object formula Eq. (2.25) is written with r/4 (see
    :func:`smcflow.geometry.bulky_fraction_convex`).
    """
    return positive("perimeter", perimeter) ** 2 / positive("area", area)


def aspect_ratio_surface(mean_curvature, area):
    """r = κ² s of a 3D object of surface s and mean curvature κ = (κ_I + κ_II)/2, Eq. (2.28)."""
    return positive("mean_curvature", mean_curvature) ** 2 * positive("area", area)


def generalised_dimensions(volume, area, mean_curvature):
    """Objective thickness, width and length of a 3D object, Eq. (2.29).

    e = v / s, w = 1/κ, l = s / w = κ s.

    Parameters
    ----------
    volume : float
        v, m³.
    area : float
        Outer surface s, m².
    mean_curvature : float
        Surface average of (κ_I + κ_II)/2, 1/m.

    Returns
    -------
    (e, w, l) : tuple of float
        In m.
    """
    v = positive("volume", volume)
    s = positive("area", area)
    k = positive("mean_curvature", mean_curvature)
    return v / s, 1.0 / k, k * s


def aspect_ratio_elliptical(fibre_length, bundle_width):
    """r = (π/4) l_f / w_b for bundles of elliptical cross-section, Eq. (4.33) (§2.3.3.5).

    The generalised length of a bundle of elliptical section is (π/4) l_f (text after
    Eq. (2.29)). Note that the thesis's own figure φ* = π/100 for 25 mm × 1 mm bundles,
    Eq. (2.36), corresponds instead to (π/4)·(w_b/l_f), the *elliptical volume* of bundles
    stacked with φ* = w_b/l_f; the two conventions are not interchangeable.
    """
    return np.pi / 4 * positive("fibre_length", fibre_length) / positive("bundle_width", bundle_width)


def aspect_ratio_tape(length, width):
    """r = r_b + 2 + 1/r_b of a rectangular tape, r_b = l_f / w_b, Eq. (2.22).

    Equals (l+w)²/(l w) = p²/(4 s) with p the perimeter and s the area.
    """
    rb = aspect_ratio(length, width)
    return rb + 2.0 + 1.0 / rb
