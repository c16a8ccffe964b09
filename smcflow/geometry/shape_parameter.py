"""Shape parameter c: mean number of contacts between two crossing objects (thesis §2.3.3.3).

c = 1 for straight fibres and convex 3D objects (Eq. (2.31)), c = 2 for disks (§2.3.3.4),
Santaló's formula for planar convex objects (Eq. (2.24)) and the tape value implied by
Eqs. (2.22)–(2.23). Dimensionless.
"""
from __future__ import annotations

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import positive, unit_interval

__all__ = ["shape_parameter_convex", "shape_parameter_tape", "shape_parameter_from_crossings",
           "expected_crossings"]


def shape_parameter_convex(perimeter_1, area_1, perimeter_2=None, area_2=None, alpha=1.0):
    """Mean number of perimeter crossings of two overlapping planar convex objects, Eq. (2.24).

    c = 4 α l₁ l₂ / (2π (s₁ + s₂) + α l₁ l₂)  (Santaló, 1952). Disks give c = 2; two segments
    (s = 0, perimeter 2l) give c = 4, i.e. one crossing of the segments counted on both sides
    of each.

    Parameters
    ----------
    perimeter_1, area_1 : float
        Perimeter (m) and area (m²) of the first object (area 0 allowed for a segment).
    perimeter_2, area_2 : float, optional
        Of the second object; default: identical objects.
    alpha : float
        Angular factor of the objects' perimeter elements, in (0, 1].
    """
    l1 = positive("perimeter_1", perimeter_1)
    s1 = np.asarray(area_1, dtype=float)
    if np.any(s1 < 0) or not np.all(np.isfinite(s1)):
        raise InputError(f"area_1: expected a non-negative area in m^2, got {area_1!r}")
    l2 = l1 if perimeter_2 is None else positive("perimeter_2", perimeter_2)
    s2 = s1 if area_2 is None else np.asarray(area_2, dtype=float)
    if np.any(s2 < 0) or not np.all(np.isfinite(s2)):
        raise InputError(f"area_2: expected a non-negative area in m^2, got {area_2!r}")
    a = unit_interval("alpha", alpha)
    return 4 * a * l1 * l2 / (2 * np.pi * (s1 + s2) + a * l1 * l2)


def shape_parameter_tape(length, width, alpha_b=1.0, beta_b=1.0):
    """Shape parameter of rectangular tapes in the convention of Eq. (2.22).

    With A = α_b r_b + 2β_b + α_b/r_b (= α r of Eq. (2.22)), Eq. (2.23) φ* = 1/(A + π) and
    Eq. (2.18) φ* = c/(α r) give c = A / (A + π). (The OCR'd Eq. (2.22) lost this fraction.)
    In the perimeter convention of Eq. (2.24) (r = p²/s, four times larger) the same tapes
    have c = 4A/(A + π) perimeter crossings per overlapping pair.
    """
    from smcflow.geometry.aspect_ratio import aspect_ratio
    rb = aspect_ratio(length, width)
    ab = unit_interval("alpha_b", alpha_b, open_low=False)
    bb = np.asarray(beta_b, dtype=float)
    if np.any(bb < 1 - 1e-12) or np.any(bb > np.pi / 2 + 1e-12):
        raise InputError(f"beta_b: expected a value in [1, pi/2], got {beta_b!r}")
    A = ab * rb + 2 * bb + ab / rb
    return A / (A + np.pi)


def shape_parameter_from_crossings(pairs) -> float:
    """Measured c: number of crossings divided by the number of distinct crossing pairs.

    Parameters
    ----------
    pairs : array_like (m, 2) of int
        One row per crossing (a pair crossing k times appears k times).
    """
    p = np.asarray(pairs)
    if p.ndim != 2 or p.shape[1] != 2:
        raise InputError(f"pairs: expected an (m, 2) integer array, got shape {p.shape}")
    if p.shape[0] == 0:
        return 0.0
    a, b = p[:, 0], p[:, 1]
    d0 = np.diff(a)
    d1 = np.diff(b)
    if not np.all((d0 > 0) | ((d0 == 0) & (d1 >= 0))):  # not lexicographically sorted
        order = np.lexsort((b, a))
        a, b = a[order], b[order]
        d0, d1 = np.diff(a), np.diff(b)
    distinct = 1 + int(np.count_nonzero((d0 != 0) | (d1 != 0)))
    return float(p.shape[0] / distinct)


def expected_crossings(n: int, length: float, size: float) -> float:
    """Expected number of crossings among ``n`` isotropic straight bundles in a periodic square.

    Each of the n(n − 1)/2 pairs of segments of length l, placed uniformly in a square of side L
    with isotropic orientations, crosses with probability (2/π) l²/L² (Buffon–Laplace: 2/π is the
    mean |sin| of the angle between two isotropic orientations, the angular factor of Eq. (2.16)),
    so the stack holds n(n − 1) l²/(π L²) crossings. Used to size the work before it starts.

    Parameters
    ----------
    n : int
        Number of bundles (≥ 0).
    length, size : float
        Bundle length l and side L of the periodic square, m.
    """
    if isinstance(n, bool) or not float(n).is_integer() or n < 0:
        raise InputError(f"n: expected a whole number of bundles >= 0, got {n!r}")
    length = positive("length", length)
    size = positive("size", size)
    return float(n) * max(float(n) - 1.0, 0.0) * length * length / (np.pi * size * size)
