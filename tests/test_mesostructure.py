"""The straight-bundle generator: crossings against brute force, periodicity, robust geometry,
the layer rule, the Stack contract, and invalid input (thesis §2.4.2)."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smcflow.errors import InputError
from smcflow.mesostructure import Stack, generate_stack, stack_bundles


def brute_crossings(x, y, theta, length, size):
    """All-pairs reference over every periodic image (independent of the cell list)."""
    n = len(x)
    u = np.c_[np.cos(theta), np.sin(theta)]
    start = np.c_[x, y] - 0.5 * length[:, None] * u
    reach = int(np.ceil(length.max() / size)) + 1
    i, j = np.triu_indices(n, 1)
    den = u[i, 0] * u[j, 1] - u[i, 1] * u[j, 0]
    ok = np.abs(den) > 1e-12
    i, j, den = i[ok], j[ok], den[ok]
    out = []
    for a in range(-reach, reach + 1):
        for b in range(-reach, reach + 1):
            r = start[j] + np.array([a, b]) * size - start[i]
            t = (r[:, 0] * u[j, 1] - r[:, 1] * u[j, 0]) / den
            s = (r[:, 0] * u[i, 1] - r[:, 1] * u[i, 0]) / den
            hit = (t >= 0) & (t <= length[i]) & (s >= 0) & (s <= length[j])
            out.append(np.c_[i[hit], j[hit], t[hit], s[hit]])
    out = np.concatenate(out)
    return out[np.lexsort((out[:, 2], out[:, 1], out[:, 0]))]


@pytest.mark.parametrize("size", [30e-3, 50e-3, 80e-3])  # 30 mm < 2 l: pairs cross through several images
def test_crossings_match_all_pairs_brute_force(size):
    s = generate_stack(300, 25e-3, 1e-3, 0.1e-3, size, seed=11)
    ref = brute_crossings(s.x, s.y, s.theta, s.length, s.size)
    assert s.pairs.shape[0] == ref.shape[0] > 0
    assert np.array_equal(s.pairs, ref[:, :2].astype(int))
    assert np.abs(s.abscissae - ref[:, 2:]).max() < 1e-12  # m
    # the point is the same seen from both bundles, wrapped into the domain
    for col in (0, 1):
        k = s.pairs[:, col]
        p = np.c_[s.x[k], s.y[k]] + (s.abscissae[:, col] - s.length[k] / 2)[:, None] * np.c_[np.cos(s.theta[k]), np.sin(s.theta[k])]
        d = np.mod(p, size) - s.points
        d -= size * np.round(d / size)
        assert np.abs(d).max() < 1e-12
    assert np.all((s.points >= 0) & (s.points < size))


def test_layer_rule_one_above_the_highest_crossed_earlier_bundle():
    s = generate_stack(400, 25e-3, 1e-3, 0.1e-3, 60e-3, seed=2)
    expect = np.zeros(s.n, int)
    below = [[] for _ in range(s.n)]
    for i, j in s.pairs:
        below[j].append(i)
    for j in range(s.n):  # deposition order = index order
        expect[j] = 1 + max(expect[i] for i in below[j]) if below[j] else 0
    assert np.array_equal(s.layer, expect)
    assert np.all(s.pairs[:, 0] < s.pairs[:, 1])
    assert s.height == pytest.approx((s.layer.max() + 1) * 0.1e-3, rel=1e-15)


def test_axis_parallel_vertical_and_right_angle_bundles():
    # a horizontal and a vertical bundle crossing at right angle at (20, 30) mm; tan() would be singular
    L = 100e-3
    x = np.array([20e-3, 20e-3, 50e-3, 50e-3])
    y = np.array([30e-3, 30e-3, 50e-3, 50e-3 + 1e-3])
    th = np.array([0.0, np.pi / 2, 0.0, 0.0])  # last two: parallel, 1 mm apart, never cross
    s = stack_bundles(x, y, th, np.full(4, 25e-3), 1e-3, 0.1e-3, L)
    assert s.pairs.tolist() == [[0, 1]]
    assert s.abscissae[0] == pytest.approx([12.5e-3, 12.5e-3], abs=1e-15)
    assert s.points[0] == pytest.approx([20e-3, 30e-3], abs=1e-15)
    assert s.layer.tolist() == [0, 1, 0, 0]


def test_crossing_through_the_periodic_boundary_is_found_once():
    # bundle 0 straddles x = 0; bundle 1, vertical near x = L, meets its right end through the boundary
    L = 50e-3
    x = np.array([2e-3, L - 3e-3])
    y = np.array([25e-3, 25e-3])
    th = np.array([0.0, np.pi / 2])
    s = stack_bundles(x, y, th, np.full(2, 20e-3), 1e-3, 0.1e-3, L)
    assert s.pairs.tolist() == [[0, 1]]
    assert s.points[0] == pytest.approx([L - 3e-3, 25e-3], abs=1e-15)
    assert s.abscissae[0] == pytest.approx([5e-3, 10e-3], abs=1e-15)  # from the start at x = -8 mm


def test_collinear_overlap_gives_one_crossing_in_the_middle_of_the_overlap():
    L = 100e-3
    x = np.array([40e-3, 50e-3])
    y = np.array([20e-3, 20e-3])
    s = stack_bundles(x, y, np.zeros(2), np.full(2, 20e-3), 1e-3, 0.1e-3, L)
    # overlap x in [40, 50] mm: middle 45 mm = 15 mm on bundle 0 (starts at 30), 5 mm on bundle 1
    assert s.pairs.tolist() == [[0, 1]]
    assert s.abscissae[0] == pytest.approx([15e-3, 5e-3], abs=1e-15)
    # anti-parallel collinear bundle: abscissa measured from its own start
    s = stack_bundles(x, y, np.array([0.0, np.pi - 1e-16]), np.full(2, 20e-3), 1e-3, 0.1e-3, L)
    assert s.pairs.shape[0] == 1


@pytest.mark.parametrize("delta", [1e-3, 1e-6, 1e-9, 1e-12])
def test_near_parallel_crossing_is_located_robustly(delta):
    # two bundles at delta rad through the same centre: crossing at the common centre. The
    # location is ill-conditioned: rounding of the end points (~ε L) is amplified by 1/delta.
    L = 100e-3
    s = stack_bundles(np.full(2, 50e-3), np.full(2, 50e-3), np.array([0.3, 0.3 + delta]),
                      np.full(2, 25e-3), 1e-3, 0.1e-3, L)
    assert s.pairs.shape[0] == 1
    tol = max(1e-12, 10 * np.finfo(float).eps * L / delta)
    assert s.abscissae[0] == pytest.approx([12.5e-3, 12.5e-3], abs=tol)


angles = st.one_of(st.sampled_from([0.0, np.pi / 2, np.pi / 4, 3 * np.pi / 4]),
                   st.floats(0, np.pi, exclude_max=True))
bundles = st.lists(st.tuples(st.floats(0, 1, exclude_max=True), st.floats(0, 1, exclude_max=True), angles),
                   min_size=2, max_size=40)


def _as_set(s):
    return {(int(i), int(j), round(a / 1e-9), round(b / 1e-9)) for (i, j), (a, b) in zip(s.pairs, s.abscissae)}


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bundles, st.floats(0, 1), st.floats(0, 1))
def test_property_translation_symmetry_and_uniqueness(b, tx, ty):
    L = 40e-3
    arr = np.array(b)
    x, y, th = arr[:, 0] * L, arr[:, 1] * L, arr[:, 2]
    lengths = np.full(len(x), 15e-3)
    s = stack_bundles(x, y, th, lengths, 1e-3, 0.1e-3, L)
    # no crossing reported twice (same pair at the same abscissae)
    keys = [(i, j, round(a, 12), round(c, 12)) for (i, j), (a, c) in zip(s.pairs.tolist(), s.abscissae.tolist())]
    assert len(keys) == len(set(keys))
    # invariant under a rigid translation of the whole periodic pattern
    t = stack_bundles(x + tx * L, y + ty * L, th, lengths, 1e-3, 0.1e-3, L)
    assert np.array_equal(s.pairs, t.pairs)
    assert np.allclose(s.abscissae, t.abscissae, atol=1e-11)
    d = np.mod(s.points + [tx * L, ty * L], L) - t.points
    d -= L * np.round(d / L)
    assert np.abs(d).max(initial=0) < 1e-11
    # symmetric: depositing in reverse order gives the same crossings, seen from the other side
    r = stack_bundles(x[::-1], y[::-1], th[::-1], lengths, 1e-3, 0.1e-3, L)
    n = len(x)
    mirrored = {(n - 1 - j, n - 1 - i, round(sb / 1e-9), round(sa / 1e-9))
                for (i, j), (sa, sb) in zip(r.pairs, r.abscissae)}
    a, m = _as_set(s), mirrored
    # compare with a 1e-9 m tolerance on the abscissae (rounding may straddle a bin)
    assert len(a) == len(m)
    for key in a:
        assert key in m or any(abs(key[2] - k[2]) <= 1 and abs(key[3] - k[3]) <= 1 and key[:2] == k[:2] for k in m)


def test_stack_contract_and_descriptors():
    s = generate_stack(600, 25e-3, 1e-3, 0.1e-3, 50e-3, seed=0)
    assert isinstance(s, Stack) and s.shape == "straight" and s.n == 600
    for f in ("x", "y", "theta", "length", "width", "thickness", "layer"):
        assert getattr(s, f).shape == (600,)
    assert s.pairs.dtype.kind == "i" and s.pairs.shape[1] == 2
    assert np.all((s.theta >= 0) & (s.theta < np.pi))
    assert np.all((s.abscissae >= 0) & (s.abscissae <= 25e-3))
    d = s.descriptors
    for k in ("n", "crossings", "layers", "phi_bulky", "phi_bulky_theory", "alpha", "alpha_theory",
              "contacts_per_pair", "seconds"):
        assert k in d
    assert d["crossings"] == s.pairs.shape[0] and d["layers"] == s.layer.max() + 1
    assert d["phi_bulky"] == pytest.approx(600 * 25e-3 * 1e-3 * 0.1e-3 / (50e-3 ** 2 * s.height), rel=1e-12)
    assert d["contacts_per_pair"] == 1.0 and d["alpha_theory"] == 1.0
    # mean number of crossings: 2 l² / (π L²) per pair (Buffon–Laplace), within 3 sigma
    n_pairs = 600 * 599 / 2
    p = 2 * 25e-3 ** 2 / (np.pi * 50e-3 ** 2)
    assert abs(d["crossings"] - n_pairs * p) < 3 * np.sqrt(n_pairs * p) + 0.02 * n_pairs * p


def test_seed_and_generator_reproducible_and_sampled_dimensions():
    a = generate_stack(100, seed=5)
    b = generate_stack(100, rng=np.random.default_rng(5))
    assert np.array_equal(a.pairs, b.pairs) and np.array_equal(a.x, b.x)
    c = generate_stack(200, length=lambda rng, n: rng.uniform(10e-3, 25e-3, n), seed=1)
    assert c.length.min() >= 10e-3 and c.length.max() <= 25e-3 and np.ptp(c.length) > 0
    assert np.all(c.abscissae[:, 0] <= c.length[c.pairs[:, 0]])
    d = generate_stack(300, orientation=lambda t: np.cos(t) ** 2, seed=1)  # user density
    # ψ ∝ cos²θ = (1 + cos 2θ)/2: with |sin x| = 2/π − (4/π) Σ cos(2kx)/(4k² − 1), Eq. (2.16) gives 5/6
    assert d.descriptors["alpha_theory"] == pytest.approx(5 / 6, rel=1e-5)
    assert d.descriptors["alpha"] == pytest.approx(5 / 6, abs=0.05)  # 300 samples


@pytest.mark.parametrize("kwargs, word", [
    (dict(n=0), "n"),
    (dict(n=-3), "n"),
    (dict(n=10, length=0.0), "length"),
    (dict(n=10, length=-25e-3), "length"),
    (dict(n=10, width=0.0), "width"),
    (dict(n=10, thickness=-1e-4), "thickness"),
    (dict(n=10, size=0.0), "size"),
    (dict(n=10, size=-1.0), "size"),
    (dict(n=10, width=30e-3), "width"),          # wider than long: not a fibre
    (dict(n=10, gamma=2.0), "gamma"),
    (dict(n=10, gamma=-0.1), "gamma"),
    (dict(n=10, size=20e-3), "length"),          # longer than the domain
    (dict(n=10, gamma=0.5, orientation=lambda t: t), "orientation"),
    (dict(n=10, length=np.ones(3) * 1e-3), "length"),
    # raw numpy/Python errors before
    (dict(n=10, length="25mm"), "length: expected a size in m .* 25 mm is 25e-3"),
    (dict(n=10, seed=-1), "seed: expected an integer ≥ 0"),
    (dict(n=10, seed=1.5), "seed: expected an integer ≥ 0"),
    (dict(n=10, seed="a"), "seed"),
    (dict(n=10, rng=3), "rng: expected a numpy.random.Generator"),
])
def test_invalid_input_raises_input_error_naming_the_parameter(kwargs, word):
    with pytest.raises(InputError, match=word):
        generate_stack(**kwargs)


def test_clustered_bundles_overflow_the_estimate_and_stay_exact():
    # 60 bundles through one point: every pair crosses, 30x the random-stack estimate used to
    # size the output; the kernel must fall back to its exact count-then-fill path
    rng = np.random.default_rng(0)
    th = np.sort(rng.random(60) * np.pi)
    s = stack_bundles(np.full(60, 50e-3), np.full(60, 50e-3), th, np.full(60, 20e-3), 1e-3, 0.1e-3, 200e-3)
    assert s.pairs.shape[0] == 60 * 59 // 2
    assert np.allclose(s.abscissae, 10e-3, atol=1e-12)
    assert s.layer.tolist() == list(range(60))
    ref = brute_crossings(s.x, s.y, s.theta, s.length, s.size)
    assert np.array_equal(s.pairs, ref[:, :2].astype(int))


@pytest.mark.parametrize("kwargs, word", [
    (dict(x=[0.01, 0.02], y=[0.01], theta=[0.0, 1.0], length=0.01), "theta"),
    (dict(x=[0.01, 0.02], y=[0.01, 0.02], theta=[0.0, 1.0], length=[0.01, 0.02, 0.03]), "length"),
    (dict(x=[0.01, np.nan], y=[0.01, 0.02], theta=[0.0, 1.0], length=0.01), "x"),
    (dict(x=[], y=[], theta=[], length=0.01), "n"),
])
def test_stack_bundles_invalid_input(kwargs, word):
    with pytest.raises(InputError, match=word):
        stack_bundles(width=1e-3, thickness=1e-4, size=0.05, **kwargs)


def test_a_bundle_thicker_than_wide_is_refused():
    # a thickness given in mm as a bare number (0.1 for 0.1 mm) makes a bundle 100 times thicker
    # than wide: refused, as a width above the length is
    with pytest.raises(InputError, match=r"thickness: expected at most the width .* for bundle 1"):
        stack_bundles([0.01, 0.02], [0.01, 0.02], [0.0, 1.0], 0.01, 1e-3, [1e-4, 0.1], 0.05)
    with pytest.raises(InputError, match="thickness: expected at most the width"):
        generate_stack(20, 25e-3, 1e-3, 0.1, 0.05, seed=0)
