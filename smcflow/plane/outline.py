"""Planar outlines of moulds and charges: rectangles, polygons, discs, semicircular notches.

An outline is a simple closed polygon in the mould plane (x, y), SI units (m). Curved outlines
(discs, the semicircular notch of the thesis's plate mould, §2.2.3 and Fig. 2.1) are polygons
with enough vertices that their area is within 1e-4 relative of the curve's. Point-in-polygon is
the even–odd crossing rule, vectorised over points; :func:`cell_fractions` gives the fraction of
each cell of a Cartesian grid that an outline covers, by sub-sampling.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import check

__all__ = ["Outline", "Shape", "rectangle", "polygon", "disc", "sector", "with_semicircular_notch",
           "contains", "cell_fractions"]

_ARC_SEGMENTS = 256


@dataclass(frozen=True)
class Shape:
    """How an outline was specified: its ``kind`` (``disc``, ``rectangle``, ``polygon``) and, for a
    disc, the exact ``radius`` and ``center`` (m). The geometry itself is the :class:`Outline`
    polygon; this records what the closed forms need (a disc's polygon has the circle's area, not
    its radius)."""

    kind: str
    radius: float | None = None
    center: tuple[float, float] = (0.0, 0.0)
    notches: int = 0


@dataclass(frozen=True)
class Outline:
    """A simple closed polygon, counter-clockwise, without the closing vertex repeated.

    Attributes
    ----------
    vertices : ndarray (n, 2)
        Vertex coordinates, m.
    name : str
        Label used in messages.
    shape : Shape or None
        How it was given (:func:`disc`, :func:`rectangle`); None for a plain polygon.
    """

    vertices: np.ndarray
    name: str = "outline"
    shape: Shape | None = None

    @property
    def area(self) -> float:
        """Enclosed area (shoelace formula), m²."""
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        return float(0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Bounding box ``(xmin, ymin, xmax, ymax)``, m."""
        lo = self.vertices.min(axis=0)
        hi = self.vertices.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def translated(self, dx: float, dy: float) -> "Outline":
        """The same outline moved by (dx, dy), m."""
        shape = self.shape
        if shape is not None:
            shape = replace(shape, center=(shape.center[0] + dx, shape.center[1] + dy))
        return replace(self, vertices=self.vertices + np.array([dx, dy], float), shape=shape)


def polygon(points, name: str = "polygon") -> Outline:
    """Outline from a list of vertices.

    Parameters
    ----------
    points : array_like (n, 2)
        Vertices in order (either orientation), m; a repeated closing vertex is dropped.
    name : str
        Label used in messages.

    Returns
    -------
    Outline
        Counter-clockwise polygon.

    Raises
    ------
    InputError
        Fewer than 3 distinct vertices, non-finite values, zero area or self-intersection.
    """
    try:
        v = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: vertices: expected a list of (x, y) pairs in m, got {points!r}") from None
    if v.ndim != 2 or v.shape[1] != 2:
        raise InputError(f"{name}: vertices: expected a list of (x, y) pairs in m, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{name}: vertices: expected finite numbers (m), got {points!r}")
    if len(v) > 1 and np.allclose(v[0], v[-1]):
        v = v[:-1]
    if len(v) < 3:
        raise InputError(f"{name}: a polygon needs at least 3 distinct vertices, got {len(v)}")
    if _self_intersects(v):
        raise InputError(f"{name}: the polygon's edges cross each other; give a simple polygon")
    out = Outline(v.copy(), name)
    a = out.area
    scale = max(np.ptp(v[:, 0]), np.ptp(v[:, 1])) ** 2
    if abs(a) <= 1e-12 * max(scale, 1e-300):
        raise InputError(f"{name}: the polygon has zero area")
    if a < 0:
        out = Outline(v[::-1].copy(), name)
    return out


def rectangle(x0: float, y0: float, width: float, height: float, name: str = "rectangle") -> Outline:
    """Axis-aligned rectangle with lower-left corner (x0, y0).

    Parameters
    ----------
    x0, y0 : float
        Lower-left corner, m.
    width, height : float
        Extents along x and y, m (> 0).
    name : str
        Label used in messages.
    """
    width, height = (check(k, v, "length", where=name) for k, v in (("width", width), ("height", height)))
    out = polygon([(x0, y0), (x0 + width, y0), (x0 + width, y0 + height), (x0, y0 + height)], name)
    return Outline(out.vertices, name, Shape("rectangle", None, (x0 + width / 2, y0 + height / 2)))


def disc(cx: float, cy: float, radius: float, name: str = "disc", segments: int = _ARC_SEGMENTS) -> Outline:
    """Disc of centre (cx, cy) as a polygon of equal area (radius scaled so areas match).

    Parameters
    ----------
    cx, cy : float
        Centre, m.
    radius : float
        Radius, m (> 0).
    name : str
        Label used in messages.
    segments : int
        Number of polygon edges.
    """
    radius = check("radius", radius, "length", where=name)
    t = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    # polygon of the same area as the circle: R_poly^2 * n/2 sin(2 pi/n) = pi R^2
    rp = radius * np.sqrt(2 * np.pi / (segments * np.sin(2 * np.pi / segments)))
    out = polygon(np.column_stack([cx + rp * np.cos(t), cy + rp * np.sin(t)]), name)
    return Outline(out.vertices, name, Shape("disc", radius, (float(cx), float(cy))))


def sector(cx: float, cy: float, radius: float, theta0: float, theta1: float, name: str = "sector",
           segments: int = _ARC_SEGMENTS) -> Outline:
    """Circular sector (e.g. the quarter disc of a symmetric model), area equal to the curve's.

    Parameters
    ----------
    cx, cy : float
        Centre, m.
    radius : float
        Radius, m (> 0).
    theta0, theta1 : float
        Start and end angles, rad, 0 < theta1 − theta0 < 2π.
    name : str
        Label used in messages.
    segments : int
        Number of edges of the full circle the arc is cut from.
    """
    radius = check("radius", radius, "length", where=name)
    span = theta1 - theta0
    if not 0 < span < 2 * np.pi:
        raise InputError(f"{name}: theta1 - theta0: expected a value in (0, 2π) rad, got {span!r}")
    k = max(int(np.ceil(segments * span / (2 * np.pi))), 2)
    dth = span / k
    # chord polygon of the same area as the arc segment it replaces
    rp = radius * np.sqrt(dth / np.sin(dth))
    t = theta0 + dth * np.arange(k + 1)
    r = np.full(k + 1, rp)
    r[0] = r[-1] = radius  # the straight edges keep their length (area error ~ 1e-6)
    pts = np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)])
    return polygon(np.vstack([[cx, cy], pts]), name)


def with_semicircular_notch(outline: Outline, centre: tuple[float, float], radius: float,
                            outward: bool = True, segments: int = _ARC_SEGMENTS // 2) -> Outline:
    """Add a semicircular notch of given centre on one straight edge of an outline.

    The thesis's plate mould (§2.2.3, Fig. 2.1) has a semicircle of radius 75 mm at mid-length
    of one side. ``outward=True`` adds the half disc to the cavity (a tab), ``False`` cuts it
    out of the cavity (an insert).

    Parameters
    ----------
    outline : Outline
        Polygon; ``centre`` must lie on one of its edges, at least ``radius`` from its ends.
    centre : (float, float)
        Centre of the semicircle, on an edge, m.
    radius : float
        Radius of the semicircle, m.
    outward : bool
        Tab (True) or insert (False).
    segments : int
        Number of edges of the arc.

    Raises
    ------
    InputError
        Centre not on an edge, or the notch does not fit on the edge.
    """
    radius = check("radius", radius, "length", where="notch")
    v = outline.vertices
    c = np.asarray(centre, float)
    n = len(v)
    for i in range(n):
        a, b = v[i], v[(i + 1) % n]
        e = b - a
        L = float(np.hypot(*e))
        t = float(np.dot(c - a, e) / L**2)
        dist = abs(e[0] * (c - a)[1] - e[1] * (c - a)[0]) / L
        if dist <= 1e-9 * max(L, 1.0) and 0.0 <= t <= 1.0:
            if t * L < radius - 1e-12 or (1 - t) * L < radius - 1e-12:
                raise InputError(f"notch: radius {radius} m does not fit on edge {i} of {outline.name} "
                                 f"({t * L:.4g} m and {(1 - t) * L:.4g} m to its ends)")
            u = e / L
            nrm = np.array([u[1], -u[0]])  # outward normal of a counter-clockwise polygon
            if not outward:
                nrm = -nrm
            th = np.linspace(0.0, np.pi, segments + 1)
            # from the point c - R u round to c + R u, bulging along nrm
            arc = c[None, :] - radius * np.cos(th)[:, None] * u[None, :] + radius * np.sin(th)[:, None] * nrm[None, :]
            pts = np.vstack([v[: i + 1], arc, v[i + 1:]])
            return polygon(pts, outline.name)
    raise InputError(f"notch: centre {tuple(c)} m is not on an edge of {outline.name}")


def contains(outline: Outline, x, y) -> np.ndarray:
    """Even–odd point-in-polygon test, vectorised.

    Parameters
    ----------
    outline : Outline
        Polygon.
    x, y : array_like
        Point coordinates (same shape), m.

    Returns
    -------
    ndarray of bool
        True inside (points exactly on an edge may fall either way).
    """
    return _crossing_parity(outline, x, y, +1)


def _crossing_parity(outline: Outline, x, y, direction: int) -> np.ndarray:
    """Even–odd rule with the ray cast towards +x (direction = +1) or −x (−1)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    inside = np.zeros(np.broadcast(x, y).shape, bool)
    v = outline.vertices
    xj, yj = v[-1]
    for xi, yi in v:
        if yi != yj:
            cond = (yi > y) != (yj > y)
            xcross = (xj - xi) * (y - yi) / (yj - yi) + xi
            inside ^= cond & ((x < xcross) if direction > 0 else (x > xcross))
        xj, yj = xi, yi
    return inside


def cell_fractions(outline: Outline, x0: float, y0: float, dx: float, nx: int, ny: int,
                   sub: int = 8) -> np.ndarray:
    """Fraction of each cell of a Cartesian grid covered by an outline.

    Parameters
    ----------
    outline : Outline
        Polygon.
    x0, y0 : float
        Lower-left corner of the grid, m.
    dx : float
        Square cell size, m.
    nx, ny : int
        Number of cells along x and y.
    sub : int
        Sub-samples per cell side (error of the covered area ~ perimeter·dx/sub²).

    Returns
    -------
    ndarray (ny, nx)
        Covered fraction in [0, 1], row j = y index.
    """
    s = (np.arange(sub) + 0.5) / sub
    xs = x0 + dx * (np.arange(nx)[:, None] + s[None, :]).ravel()
    ys = y0 + dx * (np.arange(ny)[:, None] + s[None, :]).ravel()
    frac = np.zeros((ny, nx))
    # bounding-box pruning: only test the rows and columns the outline can reach
    xmin, ymin, xmax, ymax = outline.bounds
    ix = np.nonzero((xs >= xmin) & (xs <= xmax))[0]
    iy = np.nonzero((ys >= ymin) & (ys <= ymax))[0]
    if len(ix) == 0 or len(iy) == 0:
        return frac
    X, Y = np.meshgrid(xs[ix], ys[iy])
    # rays towards +x and −x: a sub-sample exactly on an edge counts 1/2 whichever way the
    # outline is oriented, so mirrored outlines get mirrored fractions
    hit = 0.5 * (_crossing_parity(outline, X, Y, +1).astype(float) + _crossing_parity(outline, X, Y, -1))
    full = np.zeros((ny * sub, nx * sub))
    full[np.ix_(iy, ix)] = hit
    return full.reshape(ny, sub, nx, sub).mean(axis=(1, 3))


def _self_intersects(v: np.ndarray) -> bool:
    """True if two non-adjacent edges of the closed polygon cross (O(n²), n small)."""
    n = len(v)
    if n < 4:
        return False
    a = v
    b = np.roll(v, -1, axis=0)
    for i in range(n):
        j = np.arange(i + 2, n)
        if i == 0:
            j = j[j != n - 1]
        if len(j) == 0:
            continue
        p, r = a[i], b[i] - a[i]
        q, s = a[j], b[j] - a[j]
        rxs = r[0] * s[:, 1] - r[1] * s[:, 0]
        qp = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[:, 0] * s[:, 1] - qp[:, 1] * s[:, 0]) / rxs
            u = (qp[:, 0] * r[1] - qp[:, 1] * r[0]) / rxs
        ok = (np.abs(rxs) > 1e-300) & (t > 1e-12) & (t < 1 - 1e-12) & (u > 1e-12) & (u < 1 - 1e-12)
        if np.any(ok):
            return True
    return False
