"""Statistical validation of the generator against exact values and the thesis's own generator (§2.4.3–2.4.5).

Means over independent realizations (fixed seeds, so every number is reproducible); φ* is measured
in the core layers (10 above the bottom, 20 below the top, see
:func:`smcflow.mesostructure.descriptors.core_layers`) as the projected area per layer / L².

Each descriptor is tested against what the generator owes, and each of the thesis's approximations
has its error computed here and checked against the value stated in ``docs/mesostructure.md``:

- α: the exact all-pairs value of the uniform law on [−γ, γ], π(2γ − sin 2γ)/(4γ²) (Eq. (2.16) in
  closed form), within the sampling error of the all-pairs estimator
  (:func:`smcflow.geometry.angular_factor_uniform_std`). The thesis's α = sin γ, Eq. (2.35), is an
  approximation of it; its error is a computed number.
- φ*: the thesis's own generator, i.e. its stacking procedure (Appendix I.4) as transcribed in
  ``benchmarks/baselines/thesis_stacking.py``: the same layers on the same bundles, and the same
  φ* (and φ*αr) on its own random draws within the statistical error. The mean field Eq. (2.18),
  φ* = 1/(αr), is an approximation of that process; its error is measured on the thesis's generator.
- tapes: the thesis's procedure for tapes (contours as concatenated lines, Fig. 2.18a), on the same
  tapes, and an exact rectangle-overlap test; Eq. (2.23)'s error is measured.
"""
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.stats import t as student_t

from smcflow.geometry import (angular_factor, angular_factor_density, angular_factor_uniform,
                              angular_factor_uniform_std, bulky_fraction_disks, bulky_fraction_tapes)
from smcflow.mesostructure import core_layers, generate_stack
from smcflow.mesostructure.shapes import generate_disk_stack, generate_polyline_stack, generate_tape_stack

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "mesostructure.md"
LISTING = ROOT.parent / "shared" / "baselines" / "thesis_appendix_I.py"


def _load_baseline():
    path = ROOT / "benchmarks" / "baselines" / "thesis_stacking.py"
    spec = importlib.util.spec_from_file_location("thesis_stacking", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


thesis = _load_baseline()

N, LF, WB, EB, L = 4000, 25e-3, 1e-3, 0.1e-3, 125e-3  # thesis §2.4.3
R = 20   # realizations of smcflow's generator, as in the thesis (§2.4.3)
RB = 10  # realizations of the thesis's generator (its O(N²)-style steps are slower)
TAPE_SEEDS = 8
GAMMAS = {"pi/2": np.pi / 2, "pi/4": np.pi / 4, "pi/8": np.pi / 8}
_cache = {}


def _stated(key):
    """The error (in %) stated for ``key`` in the table of docs/mesostructure.md."""
    for line in DOC.read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*`([^`]+)`\s*\|.*\|\s*([−+-]?\d+(?:\.\d+)?) %\s*\|\s*$", line)
        if m and m.group(1) == key:
            return float(m.group(2).replace("−", "-"))
    raise AssertionError(f"docs/mesostructure.md states no error for `{key}`")


def _core_phi(layer, area, size):
    """φ* of the core layers, measured as smcflow's descriptors do (projected area per layer / L²)."""
    n_layers = int(layer.max()) + 1
    return float(np.bincount(layer, weights=area, minlength=n_layers)[core_layers(n_layers)].mean() / size ** 2)


def _mean_se(values):
    v = np.asarray(values, float)
    return float(v.mean()), float(v.std(ddof=1) / np.sqrt(v.size))


def fibres(gamma):
    """R realizations of N = 4000 bundles 25 x 1 x 0.1 mm on L = 125 mm with smcflow (thesis §2.4.3)."""
    if gamma not in _cache:
        g = GAMMAS[gamma]
        stacks = [generate_stack(N, LF, WB, EB, L, seed=1000 + k, gamma=None if gamma == "pi/2" else g)
                  for k in range(R)]
        ds = [s.descriptors for s in stacks]
        _cache[gamma] = dict(phi=np.array([d["phi_bulky_core"] for d in ds]),
                             alpha=np.array([d["alpha"] for d in ds]), r=LF / WB, exact=angular_factor_uniform(g),
                             same=[(s.x, s.y, s.theta, s.pairs, s.layer) for s in stacks[:3]])
    return _cache[gamma]


def thesis_fibres():
    """RB realizations of the thesis's generator (its own draws), same bundles and domain."""
    if "thesis" not in _cache:
        phi, alpha = [], []
        for k in range(RB):
            x, y, theta, layer = thesis.stack(N, L, seed=k, length=LF)
            phi.append(_core_phi(layer, np.full(N, LF * WB), L))
            alpha.append(angular_factor(theta))
        _cache["thesis"] = dict(phi=np.array(phi), alpha=np.array(alpha), r=LF / WB)
    return _cache["thesis"]


# ~~~ α: the exact all-pairs value, and the error of sin γ ~~~

@pytest.mark.parametrize("g", [np.pi / 2, 1.2, np.pi / 4, np.pi / 8, 0.05, 1e-4, 0.99e-4])
def test_exact_alpha_is_eq_2_16_of_the_uniform_law(g):
    # Eq. (2.16) by quadrature of the triangular law of θ − θ' (no closed form used) ...
    integral = quad(lambda d: np.sin(d) * (2 * g - d), 0, 2 * g, epsabs=1e-16, epsrel=1e-12)[0]
    direct = np.pi / 2 * 2 * integral / (4 * g * g)
    assert angular_factor_uniform(g) == pytest.approx(direct, rel=1e-9)
    # ... and by the double integral of the density on [0, π) (a different code path; its grid
    # resolves the edges of the law to O(grid⁻¹) of γ, so only for γ not small)
    if g > 0.3:
        dens = angular_factor_density(lambda t: ((t <= g) | (t >= np.pi - g)).astype(float), grid=1 << 15)[0]
        assert angular_factor_uniform(g) == pytest.approx(dens, rel=2e-4)


def test_sampling_error_of_alpha_is_the_u_statistic_variance():
    # 4000 draws of 100 orientations: the standard deviation of the all-pairs α
    rng = np.random.default_rng(5)
    for g in (np.pi / 2, np.pi / 4, np.pi / 8):
        a = [angular_factor(rng.uniform(-g, g, 100)) for _ in range(4000)]
        # the sample standard deviation of 4000 values is known to ~1.1 %
        assert np.std(a, ddof=1) == pytest.approx(angular_factor_uniform_std(g, 100), rel=0.05)


@pytest.mark.parametrize("gamma", list(GAMMAS))
def test_measured_alpha_is_the_exact_alpha_of_the_law(gamma):
    f = fibres(gamma)
    sd = angular_factor_uniform_std(GAMMAS[gamma], N)
    z = (f["alpha"] - f["exact"]) / sd
    print(f"\ngamma = {gamma}: alpha = {f['alpha'].mean():.5f} vs exact {f['exact']:.5f} "
          f"(sd per stack {sd:.1e}; z per seed in [{z.min():.2f}, {z.max():.2f}], mean z {z.mean() * np.sqrt(R):.2f})")
    assert np.all(np.abs(z) < 5)                   # every seed
    assert abs(z.mean()) * np.sqrt(R) < 4          # the mean of R seeds


@pytest.mark.parametrize("gamma", ["pi/4", "pi/8"])
def test_sin_gamma_error_is_the_stated_one(gamma):
    g = GAMMAS[gamma]
    err = np.sin(g) / angular_factor_uniform(g) - 1
    print(f"\ngamma = {gamma}: sin gamma = {np.sin(g):.5f}, exact alpha = {angular_factor_uniform(g):.5f}, "
          f"error of Eq. (2.35) {100 * err:+.2f} %")
    assert _stated(f"alpha-sin-{gamma}") == pytest.approx(100 * err, abs=0.05)
    # the generator tells the two apart: sin γ is many sampling errors away from the measured mean
    f = fibres(gamma)
    se = angular_factor_uniform_std(g, N) / np.sqrt(R)
    assert abs(f["alpha"].mean() - np.sin(g)) > 20 * se


def test_sin_gamma_error_limit_is_stated():
    # γ → 0: α → (π/3) γ, sin γ → γ, so sin γ/α − 1 → 3/π − 1
    assert np.sin(1e-6) / angular_factor_uniform(1e-6) - 1 == pytest.approx(3 / np.pi - 1, abs=1e-9)
    assert _stated("alpha-sin-0") == pytest.approx(100 * (3 / np.pi - 1), abs=0.05)


# ~~~ φ*: the thesis's own generator, and the error of the mean field (2.18) ~~~

@pytest.mark.skipif(not LISTING.exists() and not os.environ.get("CI"),
                    reason=f"the reconstructed listing {LISTING} is not on this machine (it lives outside the "
                           "repository); the transcription is checked against it where it is, and in CI")
def test_transcription_gives_the_listings_layers(tmp_path):
    pytest.importorskip("pandas", reason="the listing needs pandas (a test dependency)")
    assert LISTING.exists(), f"CI: the reconstructed listing must be at {LISTING}"
    rng = np.random.default_rng(11)
    n, size = 300, 50e-3
    x, y, th = rng.random(n) * size, rng.random(n) * size, rng.random(n) * np.pi
    np.savez(tmp_path / "bundles.npz", x=x, y=y, theta=th, length=np.full(n, LF))
    code = ("import sys, numpy as np\nsrc = open(sys.argv[1]).read().split('# ~~~ I.5 Mesh ~~~')[0]\n"
            "out = sys.argv[2]; sys.argv = [sys.argv[1]] + sys.argv[3:]\ng = {'__name__': 'listing'}\n"
            "exec(compile(src, sys.argv[0], 'exec'), g)\n"
            "np.savez(out, pairs=g['intersection_ids'], layer=g['layer'], small=g['SMALL'])\n")
    r = subprocess.run([sys.executable, "-c", code, str(LISTING), str(tmp_path / "out.npz"), "--input",
                        str(tmp_path / "bundles.npz"), "--size", str(size), "--reduction", "0"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    ref = np.load(tmp_path / "out.npz")
    pairs = thesis.crossing_pairs(x, y, th, LF, size, float(ref["small"]))
    assert np.array_equal(pairs, np.unique(ref["pairs"], axis=0))
    assert np.array_equal(thesis.stack_layers(n, pairs), ref["layer"])


def test_same_bundles_same_layers_as_the_thesis_generator():
    for x, y, theta, pairs, layer in fibres("pi/2")["same"]:
        p = thesis.crossing_pairs(x, y, theta, LF, L)
        assert np.array_equal(p, pairs)
        assert np.array_equal(thesis.stack_layers(N, p), layer)


def test_core_fraction_is_the_thesis_generators():
    ours, base = fibres("pi/2"), thesis_fibres()
    par = [f["phi"] * f["alpha"] * f["r"] for f in (ours, base)]
    for name, a, b in (("phi*", ours["phi"], base["phi"]), ("phi* alpha r", *par)):
        (ma, sa), (mb, sb) = _mean_se(a), _mean_se(b)
        print(f"\n{name}: smcflow {ma:.5f} +- {sa:.5f} ({R} seeds), thesis generator {mb:.5f} +- {sb:.5f} ({RB} seeds)")
        assert abs(ma - mb) < 4 * np.hypot(sa, sb)


def test_eq_2_18_error_is_the_stated_one():
    # the two generators stack the same bundles identically (test above), so their realizations
    # are pooled: R + RB independent stacks of the same process
    ours, base = fibres("pi/2"), thesis_fibres()
    pooled = np.concatenate([ours["phi"] * ours["alpha"] * ours["r"], base["phi"] * base["alpha"] * base["r"]])
    m, se = _mean_se(pooled)
    print(f"\nN = {N}, {pooled.size} stacks: core phi* alpha r = {m:.4f} +- {se:.4f}: phi* is "
          f"{100 * (m - 1):+.2f} % of Eq. (2.18)'s 1/(alpha r)")
    assert _stated("phi-2.18-fibres") == pytest.approx(100 * (m - 1), abs=100 * 4 * se + 0.05)


@pytest.mark.parametrize("gamma", ["pi/4", "pi/8"])
def test_volume_fraction_scales_as_one_over_alpha(gamma):
    # Fig. 2.25 (orange): phi*(random) / phi*(gamma) against alpha(gamma), Eq. (2.18)
    ratio = fibres("pi/2")["phi"].mean() / fibres(gamma)["phi"].mean()
    a = fibres(gamma)["alpha"].mean()
    rel_se = [np.std(fibres(k)["phi"], ddof=1) / np.sqrt(R) / fibres(k)["phi"].mean() for k in ("pi/2", gamma)]
    se = ratio * np.hypot(*rel_se)
    print(f"\ngamma = {gamma}: phi*(pi/2)/phi*(gamma) = {ratio:.4f} +- {se:.4f}, alpha = {a:.4f}: "
          f"{100 * (ratio / a - 1):+.2f} +- {100 * se / a:.2f} %")
    assert _stated(f"phi-2.18-trend-{gamma}") == pytest.approx(100 * (ratio / a - 1), abs=100 * 4 * se / a + 0.05)


def test_disks_meet_eq_2_20_and_its_error_is_the_stated_one():
    # Eq. (2.20); D = 10 mm on L = 100 mm (Fig. 2.30), ~100 layers
    phi, se = _mean_se([generate_disk_stack(2000, 10e-3, 0.1e-3, 100e-3, seed=k).descriptors["phi_bulky_core"]
                        for k in range(R)])
    err = phi / bulky_fraction_disks() - 1
    print(f"\ndisks: core phi* = {phi:.5f} +- {se:.5f} vs 1/(2 pi) = {bulky_fraction_disks():.5f}: {100 * err:+.2f} %")
    assert phi == pytest.approx(1 / (2 * np.pi), rel=0.03)
    assert _stated("phi-2.20-disks") == pytest.approx(100 * err, abs=100 * 4 * se / bulky_fraction_disks() + 0.05)


# ~~~ tapes: the thesis's contour crossings, an exact overlap test, and the error of (2.23) ~~~

def _overlapping_rectangles(x, y, theta, l, w, size):
    """All pairs (i < j) of overlapping identical rectangles on the periodic square, by the
    separating-axis theorem on the nearest image (exact; independent of any contour test)."""
    c = np.column_stack([x, y])
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    v = np.column_stack([-np.sin(theta), np.cos(theta)])
    out = []
    for i in range(x.size - 1):
        d = c[i + 1:] - c[i]
        d -= size * np.round(d / size)
        sep = np.zeros(d.shape[0], bool)
        for axes in (u[i][None, :] + 0 * d, v[i][None, :] + 0 * d, u[i + 1:], v[i + 1:]):
            ri = l / 2 * np.abs(axes @ u[i]) + w / 2 * np.abs(axes @ v[i])
            rj = l / 2 * np.abs(np.sum(axes * u[i + 1:], 1)) + w / 2 * np.abs(np.sum(axes * v[i + 1:], 1))
            sep |= np.abs(np.sum(d * axes, 1)) > ri + rj
        out += [(i, j) for j in (i + 1 + np.flatnonzero(~sep)).tolist()]
    return np.array(out, dtype=np.int64).reshape(-1, 2)


@pytest.mark.parametrize("rb", [2, 10, 50])
def test_tapes_are_stacked_as_the_thesis_stacks_them(rb):
    l, w, size = 25e-3, 25e-3 / rb, 125e-3
    s = generate_tape_stack(400, l, w, 0.1e-3, size, seed=rb)
    contour = thesis.tape_pairs(s.x, s.y, s.theta, l, w, size)
    assert np.array_equal(contour, s.pairs)                                           # Fig. 2.18a
    assert np.array_equal(_overlapping_rectangles(s.x, s.y, s.theta, l, w, size), s.pairs)  # exact overlap
    assert np.array_equal(thesis.stack_layers(400, contour), s.layer)


def _tapes(rb):
    # l = 25 mm on L = 10 l (a periodic domain of a few tape lengths packs tapes up to 6 % denser:
    # a finite-size effect, see tutorials/01_random_stacks.py), ~80 layers, TAPE_SEEDS realizations
    l, L_t = 25e-3, 250e-3
    w = l / rb
    phi_th = float(bulky_fraction_tapes(l, w, 1.0, 1.0))  # Eq. (2.23), isotropic: α_b = β_b = 1
    n = int(80 * L_t ** 2 * phi_th / (l * w))
    return np.array([generate_tape_stack(n, l, w, 0.1e-3, L_t, seed=k).descriptors["phi_bulky_core"] / phi_th
                     for k in range(TAPE_SEEDS)])


@pytest.mark.parametrize("rb", [2, 10, 50])
def test_tapes_eq_2_23_error_is_the_stated_one(rb):
    m, se = _mean_se(_tapes(rb))
    print(f"\ntapes l/w = {rb}: core phi* / Eq. (2.23) = {m:.4f} +- {se:.4f}: {100 * (m - 1):+.2f} %")
    t99 = student_t.ppf(0.995, TAPE_SEEDS - 1)  # few seeds: Student's t, two-sided 99 %
    assert _stated(f"phi-2.23-tapes-{rb}") == pytest.approx(100 * (m - 1), abs=100 * t99 * se + 0.05)


@pytest.mark.parametrize("kind, angle", [("arc", np.pi / 2), ("arc", np.pi), ("folded", np.pi / 2)])
def test_curved_bundles_volume_fraction_scales_with_the_shape_parameter(kind, angle):
    # Fig. 2.26 (orange): phi*(curved) / phi*(straight) against the measured c, Eq. (2.18)
    def run(a):
        ds = [generate_polyline_stack(2000, 25e-3, 1e-3, 0.1e-3, 100e-3, angle=a, kind=kind, pieces=8,
                                      seed=k).descriptors for k in range(8)]
        return np.mean([d["phi_bulky_core"] for d in ds]), np.mean([d["contacts_per_pair"] for d in ds])
    phi0, c0 = run(0.0)
    phi, c = run(angle)
    assert c0 == 1.0 and c > 1.0
    print(f"\n{kind} {angle:.3f}: c = {c:.4f}, phi*/phi*_straight = {phi / phi0:.4f}")
    assert phi / phi0 == pytest.approx(c, rel=0.04)
