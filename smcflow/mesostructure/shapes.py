"""Stacks of other planar objects: curved and folded bundles (polylines), tapes (rectangles), disks.

Thesis §2.4.2, Figs 2.18–2.20: "the code has been modified to concatenate the straight fibers
and make polygonal geometries as large tapes ... folded fiber bundles with a specific angle ...
disks". Polylines reuse the segment kernel of :mod:`smcflow.mesostructure._crossings` on their
pieces; tapes are detected by the crossings of their contours (identical rectangles cannot
contain one another); disks by a periodic KD-tree. The layer rule is the same for all shapes.

The returned :class:`~smcflow.mesostructure.Stack` keeps its fields' meaning with:

- curved/folded: ``x, y`` the middle point of the polyline, ``theta`` its chord direction;
  one row of ``pairs`` per crossing (two polylines may cross several times: c > 1); abscissae
  along the polyline from its start. ``extra``: ``vertices`` (n, k+1, 2), unwrapped, m;
  ``local_theta`` (orientations of all pieces, for α), ``angle``, ``kind``.
- tape: ``x, y, theta`` centre and axis; one row per overlapping pair, at the mean of the
  contour crossings, abscissae along the tape axes; ``extra["perimeter_crossings"]`` per pair.
- disk: ``length = width =`` the diameter; one row per overlapping pair at the middle of the
  centres; abscissae along the perimeters (arc length from the +x direction).
"""
from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from smcflow.errors import InputError
from smcflow.geometry.angular_factor import angular_factor, angular_factor_cos
from smcflow.geometry.volume_fraction import bulky_fraction_disks, bulky_fraction_tapes
from smcflow.mesostructure import _crossings
from smcflow.mesostructure.descriptors import measure_descriptors
from smcflow.mesostructure.generator import check_flat, random_source
from smcflow.mesostructure.orientation import sample_isotropic, sample_uniform
from smcflow.mesostructure.stack import Stack

__all__ = ["polyline_vertices", "generate_polyline_stack", "generate_tape_stack", "generate_disk_stack"]


def _check_common(n, size, **dims):
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0:
        raise InputError(f"n: expected a positive integer number of objects (an empty domain has no stack), got {n!r}")
    size = float(size)
    if not np.isfinite(size) or size <= 0:
        raise InputError(f"size: expected a strictly positive domain side in m, got {size!r}")
    for k, v in dims.items():
        v = float(v)
        if not np.isfinite(v) or v <= 0:
            raise InputError(f"{k}: expected a strictly positive size in m, got {v!r}")
    wide = "width" if "width" in dims else "diameter"
    if "thickness" in dims and wide in dims:
        check_flat(dims[wide], dims["thickness"], wide)
    return size


def polyline_vertices(x, y, theta, length, angle, kind="arc", pieces=16):
    """Vertices of curved (circular arc) or folded (V-shaped) bundles, m.

    Parameters
    ----------
    x, y, theta : ndarray (n,)
        Middle point and chord direction of each bundle (m, rad).
    length : float
        Curvilinear length, m.
    angle : float
        Total turning angle in [0, π] rad: 0 is straight; for ``"arc"`` the arc subtends
        ``angle``; for ``"folded"`` the two straight halves meet at a kink turning by ``angle``
        (π: folded back onto itself).
    kind : {"arc", "folded"}
    pieces : int
        Straight pieces per bundle, even (so that a vertex sits at the middle point / the kink).

    Returns
    -------
    ndarray (n, pieces + 1, 2)
    """
    if kind not in ("arc", "folded"):
        raise InputError(f"kind: expected 'arc' or 'folded', got {kind!r}")
    angle = float(angle)
    if not np.isfinite(angle) or not 0.0 <= angle <= np.pi:
        raise InputError(f"angle: expected a curvature angle in [0, pi] rad, got {angle!r}")
    if pieces < 2 or pieces % 2:
        raise InputError(f"pieces: expected an even number >= 2 of straight pieces, got {pieces!r}")
    s = np.linspace(-0.5, 0.5, pieces + 1) * length  # arc length from the middle point
    if kind == "arc":
        phi = angle * s / length  # local direction relative to the chord: turns by `angle`
    else:
        phi = np.where(s < 0, -angle / 2, angle / 2)
    # local frame: direction at abscissa s is (cos phi, sin phi); integrate piecewise exactly
    ds = np.diff(s)
    if kind == "arc" and angle > 0:
        R = length / angle
        px = R * np.sin(phi)
        py = -R * np.cos(phi)
        px -= px[pieces // 2]
        py -= py[pieces // 2]
    else:
        mid = 0.5 * (phi[1:] + phi[:-1]) if kind == "arc" else np.where(s[1:] <= 0, -angle / 2, angle / 2)
        px = np.concatenate([[0.0], np.cumsum(ds * np.cos(mid))])
        py = np.concatenate([[0.0], np.cumsum(ds * np.sin(mid))])
        px -= px[pieces // 2]
        py -= py[pieces // 2]
    # the curve's middle point sits at (x, y); rotate the local frame by theta
    c, sn = np.cos(theta)[:, None], np.sin(theta)[:, None]
    vx = x[:, None] + c * px[None, :] - sn * py[None, :]
    vy = y[:, None] + sn * px[None, :] + c * py[None, :]
    return np.stack([vx, vy], axis=-1)


def _polyline_crossings(vertices, size):
    """Crossings between pieces of different objects; returns parent pairs and abscissae."""
    n, kp1, _ = vertices.shape
    a = vertices[:, :-1, :].reshape(-1, 2)
    b = vertices[:, 1:, :].reshape(-1, 2)
    d = b - a
    plen = np.hypot(d[:, 0], d[:, 1])
    pth = np.arctan2(d[:, 1], d[:, 0])
    centre = np.mod(0.5 * (a + b), size)
    pairs, points, absc = _crossings.periodic_crossings(centre[:, 0], centre[:, 1], pth, plen, size)
    k = kp1 - 1
    parent = np.arange(n * k) // k
    s0 = np.concatenate([np.zeros((n, 1)), np.cumsum(plen.reshape(n, k), axis=1)[:, :-1]], axis=1).ravel()
    pi, pj = parent[pairs[:, 0]], parent[pairs[:, 1]]
    keep = pi != pj
    pairs, points, absc = pairs[keep], points[keep], absc[keep]
    pi, pj = pi[keep], pj[keep]
    si = s0[pairs[:, 0]] + absc[:, 0]
    sj = s0[pairs[:, 1]] + absc[:, 1]
    order = np.lexsort((si, pj, pi))
    pi, pj, si, sj, points = pi[order], pj[order], si[order], sj[order], points[order]
    if pi.size:  # a crossing through a shared vertex is found on both adjacent pieces: keep one
        tol = 1e-9 * plen.max()
        dup = np.zeros(pi.size, bool)
        dup[1:] = (pi[1:] == pi[:-1]) & (pj[1:] == pj[:-1]) & (np.abs(si[1:] - si[:-1]) < tol) \
            & (np.abs(sj[1:] - sj[:-1]) < tol)
        pi, pj, si, sj, points = pi[~dup], pj[~dup], si[~dup], sj[~dup], points[~dup]
    return np.column_stack([pi, pj]).astype(np.int64), points, np.column_stack([si, sj]), pth


def generate_polyline_stack(n: int, length: float = 25e-3, width: float = 1e-3, thickness: float = 0.1e-3,
                            size: float = 50e-3, *, angle: float = np.pi / 4, kind: str = "arc",
                            pieces: int = 16, rng: np.random.Generator | None = None,
                            seed: int | None = None, gamma: float | None = None) -> Stack:
    """Random stack of curved (arc) or folded (V) bundles, Figs 2.19, 2.26.

    Parameters
    ----------
    n : int
        Number of bundles.
    length, width, thickness : float
        Curvilinear length, width, thickness, m.
    size : float
        Side of the periodic square, m (at least ``length``).
    angle : float
        Curvature angle in [0, π] rad (see :func:`polyline_vertices`).
    kind : {"arc", "folded"}
    pieces : int
        Straight pieces per bundle (even).
    rng, seed, gamma
        As in :func:`smcflow.mesostructure.generate_stack` (γ for the chord directions).

    Returns
    -------
    Stack
        ``descriptors["contacts_per_pair"]`` is the measured shape parameter c, and
        ``phi_bulky_theory`` = c/(α r) with the measured c and α, Eq. (2.18).
    """
    t0 = time.perf_counter()
    size = _check_common(n, size, length=length, width=width, thickness=thickness)
    if width > length:
        raise InputError(f"width: expected at most the length (a fibre bundle is at least as long as it is "
                         f"wide), got width {width} m > length {length} m")
    if length > size:
        raise InputError(f"length: {length} m is longer than the periodic domain (size = {size} m)")
    rng = random_source(rng, seed)
    x = rng.random(n) * size
    y = rng.random(n) * size
    theta = sample_isotropic(rng, n) if gamma is None else sample_uniform(rng, n, gamma)
    verts = polyline_vertices(x, y, theta, length, angle, kind, pieces)
    pairs, points, absc, pth = _polyline_crossings(verts, size)
    layer = _crossings.stack_layers(n, pairs)
    chord = verts[:, -1] - verts[:, 0]
    theta_chord = np.mod(np.arctan2(chord[:, 1], chord[:, 0]), np.pi) if angle < np.pi else np.mod(theta, np.pi)
    st = Stack(x=np.mod(x, size), y=np.mod(y, size), theta=theta_chord, length=np.full(n, float(length)),
               width=np.full(n, float(width)), thickness=np.full(n, float(thickness)), size=size,
               pairs=pairs, points=points, abscissae=absc, layer=layer, shape="curved",
               extra=dict(vertices=verts, local_theta=np.mod(pth, np.pi), angle=float(angle), kind=kind))
    desc = measure_descriptors(st)
    desc["phi_bulky_theory"] = float(desc["contacts_per_pair"] / (desc["alpha"] * desc["aspect_ratio"]))
    desc["alpha_theory"] = desc["alpha"]
    desc["seconds"] = time.perf_counter() - t0
    return Stack(**{**st.__dict__, "descriptors": desc})


def generate_tape_stack(n: int, length: float = 25e-3, width: float = 6e-3, thickness: float = 0.1e-3,
                        size: float = 100e-3, *, rng: np.random.Generator | None = None, seed: int | None = None,
                        gamma: float | None = None) -> Stack:
    """Random stack of identical rectangular tapes, Figs 2.18, 2.27, 2.29.

    Two tapes overlap when their contours cross (identical rectangles cannot contain one another
    unless they coincide). Any aspect ratio l/w ≥ 1 is allowed (width ≤ length).

    Returns
    -------
    Stack
        ``descriptors["phi_bulky_theory"]`` is Eq. (2.23) with the measured α_b, β_b of the
        tape axes; ``perimeter_crossings_per_pair`` is c in the perimeter convention of Eq. (2.24).
    """
    t0 = time.perf_counter()
    size = _check_common(n, size, length=length, width=width, thickness=thickness)
    if width > length:
        raise InputError(f"width: expected width <= length for a tape (swap them), got {width} m > {length} m")
    if np.hypot(length, width) > size:
        raise InputError(f"size: expected a periodic domain larger than the tape diagonal "
                         f"({np.hypot(length, width):.4g} m), got {size} m")
    rng = random_source(rng, seed)
    x = rng.random(n) * size
    y = rng.random(n) * size
    theta = sample_isotropic(rng, n) if gamma is None else sample_uniform(rng, n, gamma)
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    v = np.column_stack([-np.sin(theta), np.cos(theta)])
    c = np.column_stack([x, y])
    hl, hw = 0.5 * length, 0.5 * width
    corners = [c - hl * u - hw * v, c + hl * u - hw * v, c + hl * u + hw * v, c - hl * u + hw * v]
    verts = np.stack(corners + [corners[0]], axis=1)  # closed contour, 4 pieces
    cp, cpts, cabs, _ = _polyline_crossings(verts, size)
    if cp.size:
        key = cp[:, 0] * n + cp[:, 1]
        uniq, first, counts = np.unique(key, return_index=True, return_counts=True)
        pairs = cp[first]
        # representative contact point: mean of the contour crossings, unwrapped about the first
        ref = cpts[first]
        grp = np.repeat(np.arange(uniq.size), counts)
        order = np.argsort(key, kind="stable")
        d = cpts[order] - ref[grp]
        d -= size * np.round(d / size)
        mean = ref + np.add.reduceat(d, np.r_[0, np.cumsum(counts)[:-1]], axis=0) / counts[:, None]
        points = np.mod(mean, size)
        # abscissae along each tape axis from its start (projection of the contact point)
        absc = np.empty((pairs.shape[0], 2))
        for col in (0, 1):
            k = pairs[:, col]
            r = mean - (c[k] - hl * u[k])
            r -= size * np.round(r / size)
            absc[:, col] = np.clip((r * u[k]).sum(1), 0.0, length)
        ncross = counts
    else:
        pairs = np.empty((0, 2), np.int64)
        points = np.empty((0, 2))
        absc = np.empty((0, 2))
        ncross = np.empty(0, np.int64)
    layer = _crossings.stack_layers(n, pairs)
    st = Stack(x=x, y=y, theta=np.mod(theta, np.pi), length=np.full(n, float(length)),
               width=np.full(n, float(width)), thickness=np.full(n, float(thickness)), size=size,
               pairs=pairs, points=points, abscissae=absc, layer=layer, shape="tape",
               extra=dict(perimeter_crossings=ncross, vertices=verts))
    desc = measure_descriptors(st)
    ab, bb = angular_factor(theta), angular_factor_cos(theta)
    desc["alpha_b"], desc["beta_b"] = ab, bb
    desc["phi_bulky_theory"] = float(bulky_fraction_tapes(length, width, min(ab, 1.0), min(max(bb, 1.0), np.pi / 2)))
    desc["perimeter_crossings_per_pair"] = float(ncross.mean()) if ncross.size else 0.0
    desc["seconds"] = time.perf_counter() - t0
    return Stack(**{**st.__dict__, "descriptors": desc})


def generate_disk_stack(n: int, diameter: float = 10e-3, thickness: float = 0.1e-3, size: float = 100e-3, *,
                        rng: np.random.Generator | None = None, seed: int | None = None) -> Stack:
    """Random stack of identical disks, Figs 2.20, 2.30; φ* → 1/(2π), Eq. (2.20).

    Returns
    -------
    Stack
        ``length = width = diameter``; ``descriptors["phi_bulky_theory"]`` = 1/(2π).
    """
    t0 = time.perf_counter()
    size = _check_common(n, size, diameter=diameter, thickness=thickness)
    if diameter > size / 2:
        raise InputError(f"diameter: expected at most half the domain side ({size / 2} m), got {diameter} m")
    rng = random_source(rng, seed)
    xy = rng.random((n, 2)) * size
    tree = cKDTree(xy, boxsize=size)
    pairs = tree.query_pairs(float(diameter), output_type="ndarray").astype(np.int64)
    if pairs.size:
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    else:
        pairs = np.empty((0, 2), np.int64)
    d = xy[pairs[:, 1]] - xy[pairs[:, 0]]
    d -= size * np.round(d / size)
    points = np.mod(xy[pairs[:, 0]] + 0.5 * d, size)
    ang = np.arctan2(d[:, 1], d[:, 0])
    R = 0.5 * diameter
    absc = np.column_stack([R * np.mod(ang, 2 * np.pi), R * np.mod(ang + np.pi, 2 * np.pi)])
    layer = _crossings.stack_layers(n, pairs)
    st = Stack(x=xy[:, 0], y=xy[:, 1], theta=np.zeros(n), length=np.full(n, float(diameter)),
               width=np.full(n, float(diameter)), thickness=np.full(n, float(thickness)), size=size,
               pairs=pairs, points=points, abscissae=absc, layer=layer, shape="disk", extra={})
    desc = measure_descriptors(st)
    desc["aspect_ratio"] = 4 * np.pi  # l²/s, Eq. (2.19)
    desc["contacts_per_pair"] = 2.0  # two perimeter crossings per overlapping pair
    desc["alpha_theory"] = 1.0
    desc["phi_bulky_theory"] = bulky_fraction_disks()
    desc["seconds"] = time.perf_counter() - t0
    return Stack(**{**st.__dict__, "descriptors": desc})
