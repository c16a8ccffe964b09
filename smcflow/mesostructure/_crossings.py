"""Numba kernels: periodic cell list, robust segment–segment crossings, stacking in deposition order.

The kernels take and return plain arrays (SI units). They are wrapped and checked by
:mod:`smcflow.mesostructure.generator`; nothing here validates its input.

Why not the thesis listing (Appendix I.4)? It finds candidate pairs with an all-pairs ``pdist``
(O(N²) time and memory) and intersects the *lines* ``y = tan(θ) x + b``, which is singular for
bundles at θ = π/2 and loses all accuracy near it. Here candidates come from a periodic cell list
(O(N) for a fixed density) and the crossing solves ``p + t u = q + s v`` with unit direction
vectors, i.e. Cramer's rule on ``sin(θ_j − θ_i)``, which is exact for vertical bundles and
degrades gracefully only when the two bundles are parallel to ~1e-14 rad.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

# |sin(θ_j − θ_i)| below which two bundles are treated as parallel: Cramer's rule would then
# place the crossing (if any) further than ~1e-2·size from the bundles, far outside them.
_PARALLEL = 1e-14
# below this many segments the kernel runs on one thread
_PARALLEL_MIN = 20000


@njit(cache=True, inline="always")
def _segment_crossing(px, py, ux, uy, li, qx, qy, vx, vy, lj, tol):
    """Crossing of segments ``p + t u`` (0 ≤ t ≤ li) and ``q + s v`` (0 ≤ s ≤ lj).

    Returns ``(found, t, s)``. Collinear overlapping segments (the upper bundle lies along the
    lower one) give a single crossing at the middle of their common interval.
    """
    rx = qx - px
    ry = qy - py
    den = ux * vy - uy * vx
    if abs(den) > _PARALLEL:
        t = (rx * vy - ry * vx) / den
        s = (rx * uy - ry * ux) / den
        if t >= 0.0 and t <= li and s >= 0.0 and s <= lj:
            return True, t, s
        return False, 0.0, 0.0
    # parallel: do they share a line?
    off = rx * uy - ry * ux
    if abs(off) > tol:
        return False, 0.0, 0.0
    dot = ux * vx + uy * vy  # ±1
    a0 = rx * ux + ry * uy  # abscissa of q's start along p
    a1 = a0 + lj * dot
    lo = max(0.0, min(a0, a1))
    hi = min(li, max(a0, a1))
    if hi < lo:
        return False, 0.0, 0.0
    t = 0.5 * (lo + hi)
    s = (t - a0) * dot
    s = min(max(s, 0.0), lj)
    return True, t, s


@njit(cache=True)
def _cell_index(x, y, size, m):
    n = x.shape[0]
    cell = np.empty(n, np.int64)
    for k in range(n):
        cx = min(int(math.floor(x[k] / size * m)), m - 1)  # x in [0, size): clamp rounding
        cy = min(int(math.floor(y[k] / size * m)), m - 1)
        cell[k] = cx * m + cy
    return cell


@njit(cache=True)
def _visit(i, x, y, ux, uy, length, size, m, reach, start, order, write, offset,
           pairs, points, absc, tol):
    """Count (write=False) or store (write=True) the crossings of bundle i with bundles j > i.

    Scans the (2 reach + 1)² cells around bundle i's cell *unwrapped*: a cell beyond the edge is
    the periodic image of a wrapped cell, shifted by a multiple of ``size``. When 2 reach + 1 > m
    a wrapped cell is visited under several shifts: those are distinct images, hence distinct
    crossings (possible only for bundles longer than about size/2).
    """
    n_found = 0
    xi = x[i]
    yi = y[i]
    li = length[i]
    pxi = xi - 0.5 * li * ux[i]
    pyi = yi - 0.5 * li * uy[i]
    cxi = min(int(math.floor(xi / size * m)), m - 1)
    cyi = min(int(math.floor(yi / size * m)), m - 1)
    for dcx in range(-reach, reach + 1):
        gx = cxi + dcx
        wx = gx % m
        sx = ((gx - wx) // m) * size
        for dcy in range(-reach, reach + 1):
            gy = cyi + dcy
            wy = gy % m
            sy = ((gy - wy) // m) * size
            c = wx * m + wy
            for q in range(start[c], start[c + 1]):
                j = order[q]
                if j <= i:
                    continue
                lj = length[j]
                ddx = x[j] + sx - xi
                ddy = y[j] + sy - yi
                rr = 0.5 * (li + lj)
                if ddx * ddx + ddy * ddy > rr * rr:
                    continue
                qx = xi + ddx - 0.5 * lj * ux[j]
                qy = yi + ddy - 0.5 * lj * uy[j]
                found, t, s = _segment_crossing(pxi, pyi, ux[i], uy[i], li,
                                                qx, qy, ux[j], uy[j], lj, tol)
                if found:
                    if write:
                        k = offset + n_found
                        pairs[k, 0] = i
                        pairs[k, 1] = j
                        points[k, 0] = (pxi + t * ux[i]) % size
                        points[k, 1] = (pyi + t * uy[i]) % size
                        absc[k, 0] = t
                        absc[k, 1] = s
                    n_found += 1
    return n_found


@njit(cache=True, parallel=True)
def _crossings_kernel(x, y, theta, length, size, m, reach, tol):
    n = x.shape[0]
    ux = np.cos(theta)
    uy = np.sin(theta)
    mm = m
    cell = _cell_index(x, y, size, mm)  # x, y in [0, size)
    # counting sort of bundles by cell
    count = np.zeros(mm * mm + 1, np.int64)
    for k in range(n):
        count[cell[k] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for k in range(n):
        order[fill[cell[k]]] = k
        fill[cell[k]] += 1
    dummy_i = np.empty((0, 2), np.int64)
    dummy_f = np.empty((0, 2), np.float64)
    per = np.zeros(n, np.int64)
    for i in prange(n):
        per[i] = _visit(i, x, y, ux, uy, length, size, mm, reach, start, order, False, 0,
                        dummy_i, dummy_f, dummy_f, tol)
    offsets = np.zeros(n + 1, np.int64)
    offsets[1:] = np.cumsum(per)
    total = offsets[n]
    pairs = np.empty((total, 2), np.int64)
    points = np.empty((total, 2), np.float64)
    absc = np.empty((total, 2), np.float64)
    for i in prange(n):
        o = offsets[i]
        c = per[i]
        if c == 0:
            continue
        _visit(i, x, y, ux, uy, length, size, mm, reach, start, order, True, o,
               pairs, points, absc, tol)
        if c > 1:  # order the crossings of bundle i by partner j, then by abscissa on i
            key = pairs[o:o + c, 1].astype(np.float64) * 4.0 * size + absc[o:o + c, 0]
            idx = np.argsort(key, kind="mergesort")
            pairs[o:o + c] = pairs[o:o + c][idx]
            points[o:o + c] = points[o:o + c][idx]
            absc[o:o + c] = absc[o:o + c][idx]
    return pairs, points, absc


def periodic_crossings(x, y, theta, length, size):
    """All crossings of straight bundles on the periodic square ``[0, size)²``.

    Parameters
    ----------
    x, y, theta, length : ndarray (n,)
        Centres (m), orientations (rad) and lengths (m) of the bundles.
    size : float
        Side of the periodic domain, m.

    Returns
    -------
    pairs : ndarray (m, 2) int64
        ``(i, j)`` with ``i < j``, sorted by ``i`` then ``j``; a pair crossing several times
        (possible only when bundles are longer than ``size / 2``) appears once per crossing.
    points : ndarray (m, 2)
        Crossing points wrapped into ``[0, size)²``, m.
    abscissae : ndarray (m, 2)
        Curvilinear abscissae from the start of bundle ``i`` and of bundle ``j``, m.
    """
    x = np.ascontiguousarray(x, np.float64)
    y = np.ascontiguousarray(y, np.float64)
    theta = np.ascontiguousarray(theta, np.float64)
    length = np.ascontiguousarray(length, np.float64)
    lmax = float(length.max()) if length.size else 0.0
    size = float(size)
    # the domain is wrapped once more so that a coordinate rounded up to `size` sits in cell 0
    x = np.where(x >= size, x - size, x)
    y = np.where(y >= size, y - size, y)
    # cells of side h ~ lmax/2 (at most ~one bundle per cell on average), scanned `reach` cells
    # around: two crossing bundles have centres closer than (li + lj)/2 <= lmax <= reach h.
    m = int(size // (0.5 * lmax)) if lmax > 0 else 1
    m = max(1, min(m, int(math.sqrt(max(x.size, 1)))))
    h = size / m
    reach = int(math.ceil(lmax / h)) if lmax > 0 else 0
    while reach > 1 and (reach - 1) * h >= lmax:  # ceil of a ratio rounded up by one ulp
        reach -= 1
    tol = 1e-12 * size
    if x.size >= _PARALLEL_MIN:
        return _crossings_kernel(x, y, theta, length, size, m, reach, tol)
    # small stacks: the threads' start-up and barriers cost more than they save (and stall on a
    # loaded machine), so run the same kernel on the calling thread only
    saved = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        return _crossings_kernel(x, y, theta, length, size, m, reach, tol)
    finally:
        numba.set_num_threads(saved)


@njit(cache=True)
def stack_layers(n, pairs):
    """Layer of each bundle: one above the highest earlier bundle it crosses (§2.4.2).

    ``pairs`` must be sorted by their first (lower) index, so that ``layer[i]`` is final when
    the pair ``(i, j)`` is read — the numba loop of the thesis, Appendix I.4.
    """
    layer = np.zeros(n, np.int64)
    for k in range(pairs.shape[0]):
        i = pairs[k, 0]
        j = pairs[k, 1]
        if layer[i] + 1 > layer[j]:
            layer[j] = layer[i] + 1
    return layer
