"""The thesis's stacking procedure (Appendix I.4), transcribed as a baseline for tests and benchmarks.

This is the project's own transcription of what the thesis's listing does to stack straight bundles,
kept independent of :mod:`smcflow` (numpy and scipy only), so that smcflow's generator can be
compared with the thesis's generator on a clone that has nothing else:

1. Draws, in the listing's order from ``numpy.random.default_rng(seed)``: a tiny angle offset
   ``small`` = U·10⁻¹², the centres as one (n, 2) array of U·L, the orientations U·π.
2. Periodic images: the copies shifted by (+L, 0), (0, +L) and (+L, +L), each kept only where its
   shifted coordinate is below L + l (l the longest bundle).
3. Candidate pairs: centres closer than (lᵢ + lⱼ)/2, each pair of originals, or of two different
   copies. (The listing takes all pairs with ``pdist``; a KD-tree gives the same set in O(N).)
4. Crossing test of the listing: intersect the *lines* y = tan(θ − small) x + b and keep the point
   if it lies within lᵢ/2 of centre i and lⱼ/2 of centre j.
5. Labels back to the originals, one row per crossing pair (i < j), sorted by (i, j).
6. The layer rule in that order: ``layer[j] = max(layer[j], layer[i] + 1)``.

Tapes are stacked as the thesis describes them (§2.4.2, Fig. 2.18a: "the tape contours as
concatenated lines"): each tape is its four edges, the edges go through steps 2–4 labelled with
their tape, and two tapes are in contact when any of their edges cross.

The listing's line intersection is ill-conditioned for bundles within ~10⁻⁶ rad of π/2
(tan); random orientations almost never fall there, which is all a statistical baseline needs.
Usage as a script: ``python thesis_stacking.py --n 4000 --size 0.125 --seed 0`` prints the layers
and φ* from the stack height.
"""
from __future__ import annotations

import argparse
import json

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["draw", "crossing_pairs", "stack_layers", "tape_pairs", "stack"]


def draw(n: int, size: float, seed: int):
    """The listing's random bundles: ``(small, x, y, theta)``, in its draw order (step 1)."""
    rng = np.random.default_rng(seed)
    small = rng.random() * 1e-12
    coord = rng.random((n, 2)) * size
    angle = rng.random(n) * np.pi
    return small, coord[:, 0], coord[:, 1], angle


def crossing_pairs(x, y, theta, length, size, small=0.0, label=None):
    """Pairs of labels (i < j) of segments that cross on the periodic square (steps 2–5).

    ``x, y`` are segment centres in [0, size), ``theta`` orientations (rad), ``length`` lengths (m).
    Segments with the same ``label`` (default: their index) never count as crossing.
    Returns an (m, 2) int array, unique rows sorted by (i, j).
    """
    x, y, theta = (np.asarray(a, float).ravel() for a in (x, y, theta))
    length = np.broadcast_to(np.asarray(length, float), x.shape).copy()
    label = np.arange(x.size) if label is None else np.asarray(label).ravel()
    L, l = float(size), float(length.max())
    # step 2: images (ref 0 original, 1: +L in x, 2: +L in y, 3: both)
    cx = np.concatenate([x, x + L, x, x + L])
    cy = np.concatenate([y, y, y + L, y + L])
    ref = np.repeat(np.arange(4), x.size)
    keep = (ref == 0) | ((ref == 1) & (cx < L + l)) | ((ref == 2) & (cy < L + l)) \
        | ((ref == 3) & (cx < L + l) & (cy < L + l))
    cx, cy, ref = cx[keep], cy[keep], ref[keep]
    ang, ln, lab = np.tile(theta, 4)[keep], np.tile(length, 4)[keep], np.tile(label, 4)[keep]
    # step 3: candidates closer than the half-sum of the lengths
    ids = cKDTree(np.column_stack([cx, cy])).query_pairs(l, output_type="ndarray")
    if ids.size == 0:
        return np.empty((0, 2), np.int64)
    i, j = ids[:, 0], ids[:, 1]
    d2 = (cx[i] - cx[j]) ** 2 + (cy[i] - cy[j]) ** 2
    ok = (d2 < (ln[i] + ln[j]) ** 2 / 4) & (((ref[i] == 0) & (ref[j] == 0)) | (ref[i] != ref[j])) \
        & (lab[i] != lab[j])
    i, j = i[ok], j[ok]
    # step 4: the listing's line intersection and half-length test
    a = np.tan(ang - small)
    b = cy - a * cx
    xint = (b[j] - b[i]) / (small - (a[j] - a[i]))
    yint = 0.5 * ((a[i] * xint + b[i]) + (a[j] * xint + b[j]))
    hit = ((cx[i] - xint) ** 2 + (cy[i] - yint) ** 2 <= ln[i] ** 2 / 4) \
        & ((cx[j] - xint) ** 2 + (cy[j] - yint) ** 2 <= ln[j] ** 2 / 4)
    # step 5: back to the original labels, lower one first, each pair once
    li, lj = lab[i[hit]].astype(np.int64), lab[j[hit]].astype(np.int64)
    lo, hi = np.minimum(li, lj), np.maximum(li, lj)
    key = np.unique(lo * (int(label.max()) + 1) + hi)  # sorted by (i, j)
    return np.column_stack(np.divmod(key, int(label.max()) + 1)).astype(np.int64)


def stack_layers(n: int, pairs) -> np.ndarray:
    """The listing's layer rule over pairs sorted by (i, j), i deposited before j (step 6)."""
    layer = [0] * n  # a Python list: the loop runs on plain ints (the listing compiles it with numba)
    for i, j in np.asarray(pairs).tolist():
        if layer[i] + 1 > layer[j]:
            layer[j] = layer[i] + 1
    return np.array(layer, dtype=np.int64)


def tape_pairs(x, y, theta, length, width, size, small=0.0):
    """Contact pairs of identical rectangular tapes from the crossings of their contours (Fig. 2.18a)."""
    x, y, theta = (np.asarray(a, float).ravel() for a in (x, y, theta))
    n = x.size
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    v = np.column_stack([-np.sin(theta), np.cos(theta)])
    c = np.column_stack([x, y])
    hl, hw = length / 2, width / 2
    # edge centres and directions: the two long sides (along u), the two short ones (along v)
    centres = np.concatenate([c + hw * v, c - hw * v, c + hl * u, c - hl * u])
    angles = np.concatenate([theta, theta, theta + np.pi / 2, theta + np.pi / 2])
    lengths = np.concatenate([np.full(2 * n, float(length)), np.full(2 * n, float(width))])
    centres = np.mod(centres, size)
    return crossing_pairs(centres[:, 0], centres[:, 1], np.mod(angles, np.pi), lengths, size, small,
                          label=np.tile(np.arange(n), 4))


def stack(n: int, size: float, seed: int, length: float = 25e-3):
    """The listing's random fibre stack: ``(x, y, theta, layer)`` for ``n`` bundles."""
    small, x, y, theta = draw(n, size, seed)
    return x, y, theta, stack_layers(n, crossing_pairs(x, y, theta, length, size, small))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--size", type=float, default=0.125)
    ap.add_argument("--length", type=float, default=25e-3)
    ap.add_argument("--width", type=float, default=1e-3)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    *_, layer = stack(a.n, a.size, a.seed, a.length)
    h = layer.max() + 1
    print(json.dumps(dict(n=a.n, layers=int(h), phi_height=a.n * a.length * a.width / (a.size ** 2 * h))))
