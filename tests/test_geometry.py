"""Closed-form checks of the integral-geometry descriptors (thesis §2.3)."""
import numpy as np
import pytest

import smcflow.geometry as g
from smcflow.errors import InputError


def test_aspect_ratios_closed_forms():
    assert g.aspect_ratio(25e-3, 1e-3) == pytest.approx(25.0, rel=1e-15)          # Eq. (2.10)
    assert g.aspect_ratio_planar(np.pi * 0.01, np.pi * 0.01 ** 2 / 4) == pytest.approx(4 * np.pi, rel=1e-14)  # disk, (2.19)
    assert g.aspect_ratio_elliptical(25e-3, 1e-3) == pytest.approx(np.pi / 4 * 25, rel=1e-15)  # (4.33)
    assert g.aspect_ratio_tape(25e-3, 1e-3) == pytest.approx((26e-3) ** 2 / 25e-6, rel=1e-14)  # (2.22)
    # sphere of radius R: e = v/s = R/3, w = 1/κ = R, l = κ s = 4πR; r = κ² s = 4π, Eqs. (2.28)-(2.29)
    R = 2e-3
    e, w, l = g.generalised_dimensions(4 / 3 * np.pi * R ** 3, 4 * np.pi * R ** 2, 1 / R)
    assert (e, w, l) == pytest.approx((R / 3, R, 4 * np.pi * R), rel=1e-14)
    assert g.aspect_ratio_surface(1 / R, 4 * np.pi * R ** 2) == pytest.approx(4 * np.pi, rel=1e-14)
    assert l / w == pytest.approx(4 * np.pi, rel=1e-14)


def _alpha_brute(t):
    d = t[:, None] - t[None, :]
    iu = np.triu_indices(t.size, 1)
    return np.pi / 2 * np.abs(np.sin(d[iu])).mean(), np.pi / 2 * np.abs(np.cos(d[iu])).mean()


@pytest.mark.parametrize("law", ["iso", "narrow", "bimodal"])
def test_angular_factor_equals_all_pairs_average(law):
    rng = np.random.default_rng(3)
    t = {"iso": rng.random(400) * np.pi, "narrow": rng.normal(0, 0.2, 400),
         "bimodal": np.r_[rng.normal(0, 0.1, 200), rng.normal(np.pi / 2, 0.1, 200)]}[law]
    a, b = _alpha_brute(t)
    assert g.angular_factor(t) == pytest.approx(a, rel=1e-12)          # Eq. (2.16)
    assert g.angular_factor_cos(t) == pytest.approx(b, rel=1e-12)      # Eq. (2.21)


def test_angular_factor_limits():
    assert g.angular_factor(np.full(50, 0.3)) == pytest.approx(0.0, abs=1e-14)     # aligned
    assert g.angular_factor_cos(np.full(50, 0.3)) == pytest.approx(np.pi / 2, rel=1e-14)
    a, b = g.angular_factor_density(lambda t: np.ones_like(t))
    assert a == pytest.approx(1.0, abs=1e-6) and b == pytest.approx(1.0, abs=1e-6)  # isotropic


@pytest.mark.parametrize("gamma", [np.pi / 2, np.pi / 4, np.pi / 8, 0.05])
def test_uniform_law_exact_alpha(gamma):
    exact = g.angular_factor_uniform(gamma)
    a, _ = g.angular_factor_density(lambda t: (np.minimum(t, np.pi - t) <= gamma).astype(float), grid=8192)
    # Eq. (2.16) by quadrature vs the closed form; the indicator's edges cost O(h/γ), h = π/8192
    assert a == pytest.approx(exact, rel=4 * (np.pi / 8192) / gamma)
    assert g.angular_factor_sin_gamma(gamma) == pytest.approx(np.sin(gamma), rel=1e-15)  # Eq. (2.35)


def test_sin_gamma_is_an_approximation_of_the_uniform_alpha():
    # Eq. (2.35) is exact at gamma = pi/2 only: +2.8 % at pi/4 and +4.2 % at pi/8 (measured below)
    assert g.angular_factor_uniform(np.pi / 2) == pytest.approx(1.0, rel=1e-15)
    assert g.angular_factor_uniform(np.pi / 4) / np.sin(np.pi / 4) == pytest.approx(1.0278, abs=1e-4)
    assert g.angular_factor_uniform(np.pi / 8) / np.sin(np.pi / 8) == pytest.approx(1.0420, abs=1e-4)


def test_bulky_fractions_closed_forms():
    assert g.bulky_fraction(1, 1, 25) == pytest.approx(0.04, rel=1e-15)                   # (2.18)
    assert g.bulky_fraction_fibres(25e-3, 1e-3, alpha=0.5) == pytest.approx(0.08, rel=1e-15)
    assert g.bulky_fraction_disks() == pytest.approx(0.159154943, rel=1e-9)              # (2.20)
    # disk as a convex object: c = 2 (Eq. (2.24)), r = 4π, Eq. (2.18) -> 1/(2π); Eq. (2.25) too
    D = 10e-3
    c = g.shape_parameter_convex(np.pi * D, np.pi * D ** 2 / 4)
    assert c == pytest.approx(2.0, rel=1e-14)
    assert g.bulky_fraction(c, 1.0, g.aspect_ratio_planar(np.pi * D, np.pi * D ** 2 / 4)) == pytest.approx(1 / (2 * np.pi), rel=1e-14)
    assert g.bulky_fraction_convex(np.pi * D, np.pi * D ** 2 / 4) == pytest.approx(1 / (2 * np.pi), rel=1e-14)
    # aligned tapes: alpha_b = 0, beta_b = pi/2 -> 1/(2π), text after Eq. (2.23)
    assert g.bulky_fraction_tapes(25e-3, 6e-3, 0.0, np.pi / 2) == pytest.approx(1 / (2 * np.pi), rel=1e-14)
    # isotropic tapes: Eq. (2.23) equals the convex-object formula Eq. (2.25)
    assert g.bulky_fraction_tapes(25e-3, 1e-3) == pytest.approx(g.bulky_fraction_convex(52e-3, 25e-6), rel=1e-14)
    # and c/(αr) of Eq. (2.22)'s descriptors
    A = 25 + 2 + 1 / 25
    assert g.shape_parameter_tape(25e-3, 1e-3) / A == pytest.approx(g.bulky_fraction_tapes(25e-3, 1e-3), rel=1e-14)
    assert g.bulky_fraction_spheres() == pytest.approx(1 / (4 * np.pi), rel=1e-15)        # (2.32)
    assert g.packed_fraction_spheres() == pytest.approx(0.63662, rel=1e-5)                # (2.33)
    assert g.packed_fraction_planar(0.04) == pytest.approx(0.08, rel=1e-15)


def test_bulky_thickness_and_bundles_per_layer():
    # N = 4000 bundles 25 x 1 x 0.1 mm on L = 125 mm, φ* = 1/25: h* = N v / (L² φ*), Eq. (2.34)
    v = 25e-3 * 1e-3 * 0.1e-3
    h = g.bulky_thickness(4000, v, 125e-3, 0.04)
    assert h == pytest.approx(4000 * v / (125e-3 ** 2 * 0.04), rel=1e-15)
    assert h == pytest.approx(16e-3, rel=1e-12)
    assert g.bundles_per_layer(4000, 0.1e-3, h) == pytest.approx(25.0, rel=1e-12)  # = L²/l² for φ* = w/l


def test_lagrangian_populations():
    l = np.array([25e-3, 50e-3])
    w = 1e-3
    # monodisperse: Eq. (2.9) -> φ* = 1/r, Eq. (2.10)
    S = g.measuring_operator(25e-3)
    assert g.solve_lagrangian(S, [25e-3 * w]) == pytest.approx([0.04], rel=1e-12)
    # phase equilibrium, Eq. (2.13): φ_i = φ_j = 1/(r_i + r_j)
    assert g.phase_equilibrium(l, w) == pytest.approx([1 / 75, 1 / 75], rel=1e-12)
    # population equilibrium, Eq. (2.14): φ_i = 1/(2 r_i)
    assert g.population_equilibrium(l, w) == pytest.approx([1 / 50, 1 / 100], rel=1e-12)
    # both satisfy the stationarity S φ = s, Eq. (2.9)
    S2 = g.measuring_operator(l)
    for phi in (g.phase_equilibrium(l, w), g.population_equilibrium(l, w)):
        assert S2 @ phi == pytest.approx(l * w, rel=1e-12)
    # bidisperse, Eq. (2.11), equal lengths: reduces to the monodisperse value
    assert g.bidisperse_fractions(25, 25, 0.3).sum() == pytest.approx(0.04, rel=1e-15)
    with pytest.raises(InputError, match="constraints"):
        g.solve_lagrangian(S2, l * w, (np.array([[1.0, 0.0], [1.0, 0.0]]), np.array([0.0, 1.0])))


@pytest.mark.parametrize("call, word", [
    (lambda: g.aspect_ratio(-1.0, 1e-3), "length"),
    (lambda: g.aspect_ratio(1.0, 0.0), "width"),
    (lambda: g.angular_factor_uniform(2.0), "gamma"),
    (lambda: g.angular_factor_uniform(-0.1), "gamma"),
    (lambda: g.angular_factor([0.1]), "theta"),
    (lambda: g.bulky_fraction(1, 1.5, 25), "alpha"),
    (lambda: g.bulky_fraction_tapes(25e-3, 1e-3, 1.0, 0.5), "beta_b"),
    (lambda: g.bulky_thickness(0, 1e-9, 0.1, 0.04), "n"),
    (lambda: g.angular_factor_density(lambda t: -np.ones_like(t)), "density"),
])
def test_invalid_input_names_the_parameter(call, word):
    with pytest.raises(InputError, match=word):
        call()


def test_uniform_alpha_small_gamma_series_is_continuous():
    assert g.angular_factor_uniform(0.0) == 0.0  # aligned
    below, above = g.angular_factor_uniform(0.9999e-4), g.angular_factor_uniform(1.0001e-4)
    assert below == pytest.approx(np.pi / 3 * 0.9999e-4, rel=1e-8)
    assert above / below == pytest.approx(1.0001 / 0.9999, rel=1e-8)


def test_expected_crossings_is_buffon_laplace_for_an_isotropic_stack():
    # n(n − 1) l²/(π L²): the mean count of crossings of random isotropic bundles on the periodic square
    from smcflow.mesostructure._crossings import periodic_crossings

    n, length, size = 300, 0.1, 1.0
    expected = g.expected_crossings(n, length, size)
    assert expected == pytest.approx(n * (n - 1) * length ** 2 / (np.pi * size ** 2), rel=1e-12)
    counts = []
    for seed in range(8):
        rng = np.random.default_rng(seed)
        x, y = rng.uniform(0, size, (2, n))
        theta = rng.uniform(0, np.pi, n)
        counts.append(len(periodic_crossings(x, y, theta, np.full(n, length), size)[0]))
    # the count is nearly Poisson: its mean over 8 stacks is within 4 standard errors
    assert np.mean(counts) == pytest.approx(expected, abs=4 * np.sqrt(expected / 8))
    assert g.expected_crossings(1, length, size) == 0.0
    with pytest.raises(InputError):
        g.expected_crossings(-1, length, size)
