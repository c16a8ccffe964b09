"""Curved/folded bundles, tapes and disks: contacts against independent brute force (§2.4.2)."""
import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.mesostructure import (generate_disk_stack, generate_polyline_stack, generate_tape_stack,
                                   polyline_vertices)


def _segments_cross(p, q, r, s):
    """Proper or touching crossing of segments pq and rs (orientation predicates)."""
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    return orient(p, q, r) * orient(p, q, s) <= 0 and orient(r, s, p) * orient(r, s, q) <= 0


def _brute_polyline_counts(verts, L):
    """Number of piece crossings of every pair of polylines, over the 9 periodic images."""
    n = verts.shape[0]
    out = {}
    for i in range(n):
        for j in range(i + 1, n):
            k = 0
            for a in (-1, 0, 1):
                for b in (-1, 0, 1):
                    vj = verts[j] + np.array([a, b]) * L
                    for u in range(verts.shape[1] - 1):
                        for w in range(verts.shape[1] - 1):
                            if _segments_cross(verts[i, u], verts[i, u + 1], vj[w], vj[w + 1]):
                                k += 1
            if k:
                out[(i, j)] = k
    return out


def test_arc_geometry_length_and_turning_angle():
    v = polyline_vertices(np.array([0.0]), np.array([0.0]), np.array([0.0]), 25e-3, np.pi / 2, "arc", 64)[0]
    seg = np.diff(v, axis=0)
    R = 25e-3 / (np.pi / 2)
    assert np.hypot(*seg.T).sum() == pytest.approx(64 * 2 * R * np.sin(np.pi / 4 / 64), rel=1e-12)  # chords
    ang = np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))
    assert ang[-1] - ang[0] == pytest.approx(np.pi / 2 * 63 / 64, rel=1e-12)
    assert v[32] == pytest.approx([0.0, 0.0], abs=1e-15)  # middle point at (x, y)
    f = polyline_vertices(np.array([0.0]), np.array([0.0]), np.array([0.0]), 20e-3, np.pi / 3, "folded", 2)[0]
    assert np.hypot(*np.diff(f, axis=0).T) == pytest.approx([10e-3, 10e-3], rel=1e-14)


@pytest.mark.parametrize("kind, angle", [("arc", 2.0), ("folded", 2.5)])
def test_polyline_crossings_match_brute_force(kind, angle):
    L = 40e-3
    s = generate_polyline_stack(40, 20e-3, 1e-3, 0.1e-3, L, angle=angle, kind=kind, pieces=4, seed=3)
    ref = _brute_polyline_counts(s.extra["vertices"], L)
    keys, counts = np.unique(s.pairs, axis=0, return_counts=True)
    mine = {tuple(k): int(c) for k, c in zip(keys.tolist(), counts)}
    assert mine == ref
    assert s.descriptors["contacts_per_pair"] == pytest.approx(sum(ref.values()) / len(ref), rel=1e-14)
    assert np.all(s.abscissae >= 0) and np.all(s.abscissae <= 20e-3 + 1e-15)


def test_tape_overlaps_match_separating_axis_test():
    L, l, w = 100e-3, 25e-3, 6e-3
    s = generate_tape_stack(150, l, w, 0.1e-3, L, seed=4)
    c = np.c_[s.x, s.y]
    u = np.c_[np.cos(s.theta), np.sin(s.theta)]
    v = np.c_[-u[:, 1], u[:, 0]]
    ref = set()
    for i in range(s.n):
        for j in range(i + 1, s.n):
            d = c[j] - c[i]
            d -= L * np.round(d / L)
            if all(abs(d @ ax) <= l / 2 * (abs(u[i] @ ax) + abs(u[j] @ ax)) + w / 2 * (abs(v[i] @ ax) + abs(v[j] @ ax))
                   for ax in (u[i], v[i], u[j], v[j])):
                ref.add((i, j))
    assert set(map(tuple, s.pairs.tolist())) == ref
    assert np.all(s.extra["perimeter_crossings"] >= 2) and np.all(s.extra["perimeter_crossings"] % 2 == 0)


def test_disk_overlaps_and_layers():
    L, D = 100e-3, 10e-3
    s = generate_disk_stack(300, D, 0.1e-3, L, seed=5)
    c = np.c_[s.x, s.y]
    i, j = np.triu_indices(s.n, 1)
    d = c[j] - c[i]
    d -= L * np.round(d / L)
    ref = np.c_[i, j][np.hypot(*d.T) < D]
    assert np.array_equal(s.pairs, ref)
    below = [[] for _ in range(s.n)]
    for a, b in s.pairs:
        below[b].append(a)
    expect = np.zeros(s.n, int)
    for k in range(s.n):
        expect[k] = 1 + max(expect[a] for a in below[k]) if below[k] else 0
    assert np.array_equal(s.layer, expect)
    assert s.descriptors["phi_bulky_theory"] == pytest.approx(1 / (2 * np.pi), rel=1e-15)


@pytest.mark.parametrize("call, word", [
    (lambda: generate_polyline_stack(10, angle=4.0), "angle"),
    (lambda: generate_polyline_stack(10, kind="zigzag"), "kind"),
    (lambda: generate_polyline_stack(10, pieces=3), "pieces"),
    (lambda: generate_polyline_stack(0), "n"),
    (lambda: generate_tape_stack(10, 25e-3, 30e-3), "width"),
    (lambda: generate_tape_stack(10, 25e-3, 6e-3, size=20e-3), "size"),
    (lambda: generate_disk_stack(10, diameter=-1.0), "diameter"),
    (lambda: generate_disk_stack(10, diameter=60e-3, size=100e-3), "diameter"),
    (lambda: generate_disk_stack(10, thickness=0.0), "thickness"),
    (lambda: generate_tape_stack(10, seed=-2), "seed"),
    (lambda: generate_disk_stack(10, seed=0.5), "seed"),
])
def test_shapes_invalid_input(call, word):
    with pytest.raises(InputError, match=word):
        call()
