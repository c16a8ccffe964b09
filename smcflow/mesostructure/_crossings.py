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
import types

import numpy as np
from numba import njit, prange

# |sin(θ_j − θ_i)| below which two bundles are treated as parallel: Cramer's rule would then
# place the crossing (if any) further than ~1e-2·size from the bundles, far outside them.
_PARALLEL = 1e-14
# below this many segments the kernel runs on one thread
_PARALLEL_MIN = 20000
# the arguments of _visit as typed values, not literal constants: numba compiles a function called
# with a literal (True, 0) once per value, and a prange index is unsigned: one _visit, not four
_WRITE, _COUNT, _ZERO = np.bool_(True), np.bool_(False), np.int64(0)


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
def _visit(i, xs, ys, uxs, uys, ls, ids, cxi, cyi, xi, yi, uxi, uyi, li, size, m, reach, start,
           write, offset, cap, pairs, points, absc, tol):
    """Count (write=False) or store (write=True, at most ``cap`` rows from ``offset``) the
    crossings of bundle i with bundles j > i; returns their number.

    Scans the (2 reach + 1)² cells around bundle i's cell *unwrapped*: a cell beyond the edge is
    the periodic image of a wrapped cell, shifted by a multiple of ``size``. When 2 reach + 1 > m
    a wrapped cell is visited under several shifts: those are distinct images, hence distinct
    crossings (possible only for bundles longer than about size/2). ``xs, ys, ...`` are the
    bundles sorted by cell (contiguous reads), ``ids`` their original indices.
    """
    n_found = 0
    pxi = xi - 0.5 * li * uxi
    pyi = yi - 0.5 * li * uyi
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
                j = ids[q]
                if j <= i:
                    continue
                lj = ls[q]
                ddx = xs[q] + sx - xi
                ddy = ys[q] + sy - yi
                rr = 0.5 * (li + lj)
                if ddx * ddx + ddy * ddy > rr * rr:
                    continue
                qx = xi + ddx - 0.5 * lj * uxs[q]
                qy = yi + ddy - 0.5 * lj * uys[q]
                found, t, s = _segment_crossing(pxi, pyi, uxi, uyi, li, qx, qy, uxs[q], uys[q], lj, tol)
                if found:
                    if write:
                        if n_found >= cap:
                            return n_found + 1  # overflow: the caller recounts
                        k = offset + n_found
                        pairs[k, 0] = i
                        pairs[k, 1] = j
                        points[k, 0] = (pxi + t * uxi) % size
                        points[k, 1] = (pyi + t * uyi) % size
                        absc[k, 0] = t
                        absc[k, 1] = s
                    n_found += 1
    return n_found


@njit(cache=True)
def _sort_rows(pairs, points, absc, o, c, size):
    """Order the c crossings of one bundle (rows o … o+c) by partner j, then abscissa on i."""
    if c > 1:
        key = np.empty(c)
        for r in range(c):
            key[r] = np.float64(pairs[o + r, 1]) * 4.0 * size + absc[o + r, 0]
        idx = np.argsort(key, kind="mergesort")
        # the rows permuted by loops: an array assigned to a slice costs numba a shape check whose
        # error message alone is ~2 s of compile on an empty cache
        p, q, a = pairs[o:o + c].copy(), points[o:o + c].copy(), absc[o:o + c].copy()
        for r in range(c):
            for k in range(2):
                pairs[o + r, k] = p[idx[r], k]
                points[o + r, k] = q[idx[r], k]
                absc[o + r, k] = a[idx[r], k]


@njit(cache=True, parallel=True)
def _crossings_kernel(x, y, theta, length, size, m, reach, tol, chunk_cap, chunk):
    """Crossings of all bundles; one pass into per-chunk slots of capacity ``chunk_cap``.

    Bundles ``[k*chunk, (k+1)*chunk)`` write into slot k. If a slot overflows (clustered input
    far above the expected count), the exact two-pass path (count, then fill) is used.
    """
    n = x.shape[0]
    ux = np.cos(theta)
    uy = np.sin(theta)
    cx = np.empty(n, np.int64)
    cy = np.empty(n, np.int64)
    count = np.zeros(m * m + 1, np.int64)
    for k in range(n):
        cx[k] = min(int(math.floor(x[k] / size * m)), m - 1)  # x in [0, size): clamp rounding
        cy[k] = min(int(math.floor(y[k] / size * m)), m - 1)
        count[cx[k] * m + cy[k] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    ids = np.empty(n, np.int64)
    for k in range(n):
        c = cx[k] * m + cy[k]
        ids[fill[c]] = k
        fill[c] += 1
    xs, ys, uxs, uys, ls = x[ids], y[ids], ux[ids], uy[ids], length[ids]
    nchunk = (n + chunk - 1) // chunk
    slot = np.zeros(nchunk + 1, np.int64)
    for kc in range(nchunk):
        slot[kc + 1] = slot[kc] + chunk_cap[kc]
    pairs = np.empty((slot[nchunk], 2), np.int64)
    points = np.empty((slot[nchunk], 2), np.float64)
    absc = np.empty((slot[nchunk], 2), np.float64)
    per = np.zeros(n, np.int64)
    over = np.zeros(nchunk, np.bool_)
    for kc in prange(nchunk):
        o = slot[kc]
        end = slot[kc + 1]
        for i in range(kc * chunk, min(n, (kc + 1) * chunk)):
            if over[kc]:
                break
            c = _visit(i, xs, ys, uxs, uys, ls, ids, cx[i], cy[i], x[i], y[i], ux[i], uy[i], length[i],
                       size, m, reach, start, _WRITE, o, end - o, pairs, points, absc, tol)
            if o + c > end:
                over[kc] = True
                break
            per[i] = c
            _sort_rows(pairs, points, absc, o, c, size)
            o += c
    if over.any():  # exact two passes
        for i in prange(n):
            per[i] = _visit(np.int64(i), xs, ys, uxs, uys, ls, ids, cx[i], cy[i], x[i], y[i], ux[i], uy[i],
                            length[i], size, m, reach, start, _COUNT, _ZERO, _ZERO, pairs[:0], points[:0],
                            absc[:0], tol)
        off = np.zeros(n + 1, np.int64)
        for i in range(n):
            off[i + 1] = off[i] + per[i]
        pairs = np.empty((off[n], 2), np.int64)
        points = np.empty((off[n], 2), np.float64)
        absc = np.empty((off[n], 2), np.float64)
        for i in prange(n):
            _visit(np.int64(i), xs, ys, uxs, uys, ls, ids, cx[i], cy[i], x[i], y[i], ux[i], uy[i], length[i],
                   size, m, reach, start, _WRITE, off[i], per[i], pairs, points, absc, tol)
            _sort_rows(pairs, points, absc, off[i], per[i], size)
        return pairs, points, absc
    # compact the slots in place, left to right (data only ever moves towards the front)
    w = 0
    for kc in range(nchunk):
        o = slot[kc]
        c = 0
        for i in range(kc * chunk, min(n, (kc + 1) * chunk)):
            c += per[i]
        if o != w:
            for r in range(c):
                pairs[w + r, 0] = pairs[o + r, 0]
                pairs[w + r, 1] = pairs[o + r, 1]
                points[w + r, 0] = points[o + r, 0]
                points[w + r, 1] = points[o + r, 1]
                absc[w + r, 0] = absc[o + r, 0]
                absc[w + r, 1] = absc[o + r, 1]
        w += c
    return pairs[:w], points[:w], absc[:w]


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
    # one slot per chunk of bundles, sized from the expected number of crossings of a random
    # isotropic stack, 2 l_i l_j / (π L²) per pair and periodic image (Buffon–Laplace), with margin
    n = x.size
    chunk = 256
    suffix = np.cumsum(length[::-1])[::-1] - length  # Σ_{j>i} l_j
    expect = 2.0 * length * suffix / (np.pi * size * size)
    nchunk = (n + chunk - 1) // chunk
    est = np.add.reduceat(expect, np.arange(0, n, chunk)) if n else np.zeros(0)
    chunk_cap = np.ceil(1.15 * est + 6.0 * np.sqrt(est) + 32).astype(np.int64)[:nchunk]
    args = (x, y, theta, length, size, m, reach, tol, chunk_cap, chunk)
    if x.size >= _PARALLEL_MIN:
        return _crossings_kernel(*args)
    return _crossings_kernel_serial(*args)   # small stacks: the same kernel without threads


def _renamed(fn, name):
    """``fn`` under another name (numba caches a function by its name: two compiles, two files)."""
    out = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    out.__qualname__ = name
    return out


#: small stacks: the threads' start-up and barriers cost more than they save (and stall on a loaded
#: machine), so the same kernel runs compiled without threads (prange is range), the same results;
#: numba's parallel compile (parfors) costs ~10 s of CPU on an empty cache, this one a few
_crossings_kernel_serial = njit(cache=True)(_renamed(getattr(_crossings_kernel, "py_func", _crossings_kernel),
                                                     "_crossings_kernel_serial"))   # (NUMBA_DISABLE_JIT: plain)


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
