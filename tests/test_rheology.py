"""Rheology (thesis Ch. 4–5): closed forms, identities, the thesis's Tables 4.8–4.9, the card."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from smcflow.errors import InputError
from smcflow.rheology import (C0, M, MaterialCard, R0, aspect_ratio, bundle_fraction, card_from_fit,
                              default_card, eps_hash, eta0_K, friction_coefficient, friction_stress,
                              kappa_from_C, mu_hash, network_strain, p_seg, radius, relaxation_ratio,
                              shear_modulus_from_K, sigma_hash, squeeze_force_analytic,
                              squeeze_force_at_gaps, squeeze_force_history, squeeze_stress, squeeze_stress_evolved,
                              squeeze_stress_first_order, stiffness_K, tau_hash)
from smcflow.calibration.synthetic import SERIES

LF = dict(fiber_length=0.05, bundle_width=1e-3, bundle_thickness=1e-4, fiber_fraction=0.30)

# Tables 4.8 (C0) and 4.9 (k0/(η0K)) of the thesis
TABLE_4_8 = {"LF-SMC-30_0.5mm_s": 0.80, "CF-SMC-50_0.5mm_s": 1.0, "CF-SMC-50_1mm_s": 0.4,
             "HP-SMC-26_0.5mm_s": 0.7, "HP-SMC-26_1mm_s": 0.5}
TABLE_4_9 = {"LF-SMC-30_0.5mm_s": 0.35, "CF-SMC-50_0.5mm_s": 0.38, "CF-SMC-50_1mm_s": -0.30,
             "HP-SMC-26_0.5mm_s": 0.32, "HP-SMC-26_1mm_s": 0.14}


def lf_card(**kw):
    d = dict(name="LF", mu=1310.0, HK=1.2396e6, C=0.788, density=1860.0, **LF)
    d.update(kw)
    return MaterialCard(**d)


def test_descriptors_closed_form():
    # Eq. (4.32), (4.33), (4.1) for LF-SMC-30 (30 %vol, 50 mm x 1 mm bundles): exact to 1e-12
    phi = bundle_fraction(0.30)
    r = aspect_ratio(0.05, 1e-3)
    assert phi == pytest.approx(math.pi / 2 * 0.30, rel=1e-12)
    assert r == pytest.approx(math.pi / 4 * 50, rel=1e-12)
    assert eps_hash(phi, r) == pytest.approx(phi * r - 1, rel=1e-12)
    assert eps_hash(0.01, 10.0) == 0.0                       # positive part
    np.testing.assert_array_equal(eps_hash(np.array([0.01, 0.5]), 10.0), [0.0, 4.0])
    # (4.14) and its inverse
    K = stiffness_K(20e9, 1e-4, 1e-3)
    assert K == pytest.approx(20e9 * 1e-3, rel=1e-12)
    assert shear_modulus_from_K(K, 1e-4, 1e-3) == pytest.approx(20e9, rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(K=st.floats(1e5, 1e9), eh=st.floats(0, 30), alpha=st.floats(0.1, 1), r=st.floats(1, 100),
       H=st.floats(1e-3, 1), ed=st.floats(1e-3, 10))
def test_friction_identities(K, eh, alpha, r, H, ed):
    # τ# = η σ# (4.10) = H K ε# ε̇ (4.5) = μ# ε̇ (4.11): α r cancels, to 1e-12
    tau = friction_coefficient(H, ed, alpha, r) * sigma_hash(K, eh, alpha, r)
    assert tau == pytest.approx(tau_hash(H * K, eh, ed), rel=1e-12, abs=1e-300)
    assert tau == pytest.approx(mu_hash(H * K, eh) * ed, rel=1e-12, abs=1e-300)
    # M (5.1) with these σ#, η: μ ε̇ / τ#
    if eh > 0:
        assert M(2.0, ed, friction_coefficient(H, ed, alpha, r), sigma_hash(K, eh, alpha, r)) == \
            pytest.approx(2.0 * ed / tau, rel=1e-12)


def test_regimes():
    # p_seg = (M+1) e^-M (5.2): 1 at M = 0, 2/e at the flow limit M = 1, -> 0 for a suspension
    assert p_seg(0.0) == 1.0
    assert p_seg(1.0) == pytest.approx(2 / math.e, rel=1e-15)
    assert p_seg(np.inf) == 0.0
    m = np.linspace(0, 20, 201)
    assert np.all(np.diff(p_seg(m)) < 0)
    assert M(1.0, 1.0, 0.0, 0.0) == np.inf                  # no contact stress: suspension


def test_radius_and_R0():
    # (4.6)/(4.7): volume conservation, π R² h = m / ρ, exact
    m, rho, h0 = 0.0957, 1860.0, 6.19e-3
    r0 = R0(m, rho, h0)
    assert math.pi * r0 ** 2 * h0 * rho == pytest.approx(m, rel=1e-14)
    h = np.linspace(h0, 1.8e-3, 7)
    assert np.allclose(math.pi * radius(h, h0, r0) ** 2 * h * rho, m, rtol=1e-14)
    # Table 4.2, sample 30: R0 = 51.42 mm for h0 = 6.19 mm and LF-SMC-30's 1860 kg/m3 -> m = 95.7 g
    assert R0(1860 * math.pi * 0.05142 ** 2 * 6.19e-3, 1860, 6.19e-3) == pytest.approx(0.05142, rel=1e-12)
    with pytest.raises(InputError, match="mass"):
        R0(-1.0, rho, h0)


def test_newtonian_limit_is_stefan():
    # H K = 0: F = 3 π μ R⁴ v / (2 h³) (Stefan's law, constant volume), to 1e-12
    card = lf_card(HK=0.0)
    h0, r0, v = 6.4e-3, 51.3e-3, 0.5e-3
    for evo in (False, True):
        t, h, F = squeeze_force_analytic(card, h0, r0, 1.8e-3, v, evolution=evo, n=101)
        R = r0 * np.sqrt(h0 / h)
        np.testing.assert_allclose(F, 3 * np.pi * card.mu * R ** 4 * v / (2 * h ** 3), rtol=1e-12)
        np.testing.assert_allclose(h, h0 - v * t, rtol=1e-12)


def test_frozen_mesostructure_is_eq_4_12():
    card = lf_card()
    h0, r0, v = 6.4e-3, 51.3e-3, 0.5e-3
    t, h, F = squeeze_force_analytic(card, h0, r0, 1.8e-3, v, evolution=False, n=51)
    R = r0 * np.sqrt(h0 / h)
    sig = squeeze_stress(card.mu, card.mu_hash, R, h, v / h)
    np.testing.assert_allclose(F, sig * np.pi * R ** 2, rtol=1e-12)
    assert F[0] == pytest.approx((1.5 * (r0 / h0) ** 2 * card.mu + card.mu_hash) * v / h0 * np.pi * r0 ** 2,
                                 rel=1e-12)



def test_force_at_gaps_is_stefan_for_a_newtonian_charge():
    # Eq. (4.30): F = 3πμR⁴v/(2h³), R = R0 filling the platens, R = R0 √(h0/h) (4.7) spreading
    h0, r0, v, mu = 6e-3, 0.05, 1e-3, 1000.0
    h = np.array([6e-3, 4e-3, 3e-3, 2e-3])
    filled = squeeze_force_at_gaps(h, mu=mu, h0=h0, R0=r0, speed=v, fill=True)
    np.testing.assert_allclose(filled, 3 * math.pi * mu * r0 ** 4 * v / (2 * h ** 3), rtol=1e-12)
    spread = squeeze_force_at_gaps(h, mu=mu, h0=h0, R0=r0, speed=v, fill=False)
    np.testing.assert_allclose(spread, 3 * math.pi * mu * (r0 ** 2 * h0 / h) ** 2 * v / (2 * h ** 3), rtol=1e-12)


@pytest.mark.parametrize("evolution", [False, True])
def test_force_at_gaps_of_a_card_is_the_constant_speed_closed_form(evolution):
    card = lf_card()
    h0, r0, v = 6.4e-3, 51.3e-3, 0.5e-3
    t, h, F = squeeze_force_analytic(card, h0, r0, 1.8e-3, v, evolution=evolution, n=51)
    np.testing.assert_allclose(squeeze_force_at_gaps(h, mu=card.mu, h0=h0, R0=r0, speed=v, fill=False,
                                                     card=card, evolution=evolution), F, rtol=1e-12)
    with pytest.raises(InputError, match="spreading"):
        squeeze_force_at_gaps(h, mu=card.mu, h0=h0, R0=r0, speed=v, fill=True, card=card)
    with pytest.raises(InputError, match="gap"):
        squeeze_force_at_gaps(np.array([2e-3, 0.0]), mu=card.mu, h0=h0, R0=r0, speed=v, fill=False)

# k0 > 0 (Table 4.2), −τ0# < k0 < 0 (Table 4.4), k0 < −τ0# (C < 0), k0 large enough that the
# network lets go during the stroke
K0_CASES = {"relaxing": 1300e3, "growing": -400e3, "growing_C_negative": -2.5e6, "released": 2.2e6}


@pytest.mark.parametrize("case", sorted(K0_CASES))
def test_evolution_law_is_eq_4_13_exactly(case):
    # the card from (μ, μ0#, k0) reproduces (4.13) over the whole constant-speed stroke at every ε,
    # not only to first order (rtol 1e-12), with τ# = max(μ0# ε̇0 − k0 ε, 0) once the network lets go
    k0 = K0_CASES[case]
    h0, r0, v = 6.4e-3, 51.3e-3, 0.5e-3
    card = card_from_fit("LF", 1310, 21.7e6, k0, h0, v, density=1860, **LF)
    ed0 = v / h0
    assert card.kappa == pytest.approx(k0 / (card.HK * ed0), rel=1e-12)
    assert (card.C < 0) == (k0 < -21.7e6 * ed0)
    t, h, F = squeeze_force_analytic(card, h0, r0, 1.8e-3, v, evolution=True, n=401)
    R = r0 * np.sqrt(h0 / h)
    eps = np.log(h0 / h)
    tau = np.maximum(21.7e6 * ed0 - k0 * eps, 0.0)
    s1 = 1.5 * (R / h) ** 2 * card.mu * v / h + tau
    np.testing.assert_allclose(F, np.pi * R ** 2 * s1, rtol=1e-12)
    if k0 > 0:
        np.testing.assert_allclose(F, np.pi * R ** 2 * np.maximum(
            squeeze_stress_first_order(card.mu, 21.7e6, k0, R, h, v / h, eps, ed0),
            1.5 * (R / h) ** 2 * card.mu * v / h), rtol=1e-12)
    assert (tau[-1] == 0.0) == (case == "released")
    # the same stress from (μ, μ0#, k0) directly: the model the calibration fits
    np.testing.assert_allclose(squeeze_stress_evolved(card.mu, 21.7e6, k0, R, h, v / h, eps, ed0), s1, rtol=1e-12)


def test_evolution_law_along_a_sagging_speed():
    # along any gap history: τ# = H K ε# ε̇ with the measured ε̇ (not ε̇0 e^ε), and
    # H K ε# ε̇ = (μ0# − k0 ε/ε̇0)⁺ e^(−ε) ε̇ from (μ0#, k0)
    card = lf_card()
    h0, r0 = 6.4e-3, 51.3e-3
    h = np.linspace(h0, 1.8e-3, 300)
    x = (h0 - h) / (h0 - 1.8e-3)
    v = 0.5e-3 * (1 - 0.06 * x ** 2)
    e = v / h
    eps = np.log(h0 / h)
    F = squeeze_force_history(card, h, e, h0, r0)
    R = r0 * np.sqrt(h0 / h)
    k0 = card.HK * e[0] * card.kappa
    tau = np.maximum(card.mu_hash - k0 * eps / e[0], 0) * np.exp(-eps) * e
    np.testing.assert_allclose(F, np.pi * R ** 2 * (1.5 * (R / h) ** 2 * card.mu * e + tau), rtol=1e-12)
    np.testing.assert_allclose(friction_stress(eps, e, card.HK, card.eps_hash, card.kappa), tau, rtol=1e-12)
    # frozen mesostructure: μ# = H K ε0#
    F0 = squeeze_force_history(card, h, e, h0, r0, evolution=False)
    np.testing.assert_allclose(F0, np.pi * R ** 2 * squeeze_stress(card.mu, card.mu_hash, R, h, e), rtol=1e-12)


def test_law_slope_and_state_ode():
    # dε#/dε at contact is −α r C (the relation (5.4) writes), and ε# obeys dε#/dε = −κ e^(−ε) − ε#
    # (integrated numerically, rtol 1e-10, equals the closed form); κ = α r C − ε0#
    card = lf_card()
    ar, e0 = card.alpha * card.r, card.eps_hash
    kappa = kappa_from_C(card.C, ar, e0)
    assert kappa == pytest.approx(card.kappa, rel=1e-14)
    d = 1e-7
    slope = (network_strain(d, e0, kappa) - network_strain(0.0, e0, kappa)) / d
    assert slope == pytest.approx(-ar * card.C, rel=1e-5)
    e_end = 0.9 * e0 / kappa
    sol = solve_ivp(lambda e, y: [-kappa * np.exp(-e) - y[0]], (0, e_end), [e0], rtol=1e-11, atol=1e-12,
                    dense_output=True)
    e = np.linspace(0, e_end, 11)
    np.testing.assert_allclose(sol.sol(e)[0], network_strain(e, e0, kappa), rtol=1e-8)
    assert network_strain(1.01 * e0 / kappa, e0, kappa) == 0.0
    # κ < 0 (C < ε0#/(α r)): ε# e^ε grows, ε# stays positive
    assert np.all(network_strain(np.linspace(0, 3, 7), e0, -2.0) > 0)


@settings(max_examples=30, deadline=None)
@given(phif=st.floats(0.05, 0.6), lf=st.floats(5e-3, 0.1), wb=st.floats(5e-4, 5e-3),
       mu0=st.floats(1e5, 5e7), k0=st.floats(-2e6, 2e6), ed0=st.floats(0.01, 1.0))
def test_C0_minus_ratio_is_geometric(phif, lf, wb, mu0, k0, ed0):
    # (4.16): C0 − k0/(η0K) = τ0#/(η0K) = ε0#/(αr) = φ − 1/(αr), whatever the fitted values
    phi, r = bundle_fraction(phif), aspect_ratio(lf, wb)
    if phi * r - 1 <= 1e-3:
        return
    diff = C0(mu0, k0, ed0, phi, r) - relaxation_ratio(mu0, k0, ed0, phi, r)
    assert diff == pytest.approx(phi - 1 / r, rel=1e-9)


@pytest.mark.parametrize("key", sorted(TABLE_4_8))
def test_tables_4_8_and_4_9_from_table_means(key):
    # From the means of Tables 4.2–4.6, C0 and k0/(η0K) match Tables 4.8 and 4.9 within the
    # spread the tables imply: |k0/(η0K)| · sqrt(rel(k0)² + rel(μ0#)² + rel(h0)²)
    s = SERIES[key]
    mu, mu0, k0, h0, _ = s.means
    phi, r = bundle_fraction(s.fiber_fraction), aspect_ratio(s.fiber_length, s.bundle_width)
    ratio = relaxation_ratio(mu0, k0, s.speed / h0, phi, r)
    c0 = C0(mu0, k0, s.speed / h0, phi, r)
    spread = abs(ratio) * math.sqrt(s.rel_spread[2] ** 2 + s.rel_spread[1] ** 2 + s.rel_spread[3] ** 2)
    assert abs(ratio - TABLE_4_9[key]) <= spread
    assert abs(c0 - TABLE_4_8[key]) <= spread


def test_lf_smc_30_check_values():
    # docs/design.md §3: Table 4.2 means give C0 ≈ 0.79 and k0/(η0K) ≈ 0.34 (Tables 4.8/4.9: 0.80, 0.35)
    card = card_from_fit("LF-SMC-30", 1310, 21.7e6, 1300e3, 6.4e-3, 0.5e-3, density=1860, **LF)
    assert card.C == pytest.approx(0.79, abs=0.005)
    assert relaxation_ratio(21.7e6, 1300e3, 0.5 / 6.4, card.phi, card.r) == pytest.approx(0.34, abs=0.005)
    assert card.HK == pytest.approx(21.7e6 / card.eps_hash, rel=1e-12)
    assert card.mu_hash == pytest.approx(21.7e6, rel=1e-12)


def test_card_round_trip_and_default(tmp_path):
    card = lf_card(description="unit test", alpha=0.9)
    p = card.write(tmp_path / "c.toml")
    assert MaterialCard.read(p) == card
    d = default_card()
    assert d.name == "LF-SMC-30" and d.C == pytest.approx(0.788, abs=1e-3)
    assert d.mu_hash == pytest.approx(21.7e6, rel=1e-4)


@pytest.mark.parametrize("text,match", [
    ("[material]\nname='x'\n", "missing key 'density'"),
    ("[material]\nname='x'\ndensity=1.0\n[rheology]\nmu=1\nHK=1\nC=0\nfoo=2\n", "unknown key 'foo'"),
    ("[materials]\n", r"unknown table \[materials\]"),
    ("[material\n", "not valid TOML"),
])
def test_card_bad_files(tmp_path, text, match):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError, match=match) as e:
        MaterialCard.read(p)
    assert str(p) in str(e.value)


def test_card_bad_values():
    with pytest.raises(InputError, match="fiber_fraction"):
        lf_card(fiber_fraction=0.7)
    with pytest.raises(InputError, match="density"):
        lf_card(density=-1.0)
    with pytest.raises(InputError, match="mu"):
        lf_card(mu=float("nan"))
    with pytest.raises(InputError, match="file not found"):
        MaterialCard.read("/nonexistent/card.toml")
    with pytest.raises(InputError, match="not in contact"):
        card_from_fit("x", 1, 1e6, 1e5, 5e-3, 5e-4, 0.01, 1e-2, 1e-3, 0.1, 1800)


@pytest.mark.parametrize("k0", [1300e3, -400e3, -2.5e6])
def test_squeeze_cli_analytic_reproduces_eq_4_13_from_a_fitted_card(tmp_path, k0):
    # `smcflow material from-fit` then `smcflow squeeze --fidelity analytic --material card.toml`:
    # (4.13) over the whole constant-speed stroke, for k0 > 0, −τ0# < k0 < 0 and k0 < −τ0# (C < 0)
    import json

    from click.testing import CliRunner

    from smcflow.cli.material import command as material
    from smcflow.cli.squeeze import command as squeeze
    card = tmp_path / "card.toml"
    geo = ["--fiber-length", "0.05", "--bundle-width", "0.001", "--bundle-thickness", "0.0001",
           "--fiber-fraction", "0.30", "--density", "1860"]
    r = CliRunner().invoke(material, ["from-fit", "--mu", "1310", "--mu0", "21.7e6", "--k0", str(k0), "--h0",
                                      "6.4e-3", "--speed", "0.5e-3", *geo, "--card", str(card)])
    assert r.exit_code == 0, r.output
    out = tmp_path / "s.json"
    r = CliRunner().invoke(squeeze, ["--fidelity", "analytic", "--material", str(card), "--h0", "6.4e-3",
                                     "--h-end", "1.8e-3", "--R0", "0.0513", "--speed", "0.5e-3", "--json", str(out)])
    assert r.exit_code == 0, r.output
    d = json.loads(out.read_text())
    h, F = np.array(d["gap_m"]), np.array(d["force_N"])
    R = 0.0513 * np.sqrt(6.4e-3 / h)
    ref = np.pi * R ** 2 * (1.5 * (R / h) ** 2 * 1310 * 0.5e-3 / h
                            + np.maximum(21.7e6 * 0.5e-3 / 6.4e-3 - k0 * np.log(6.4e-3 / h), 0.0))
    np.testing.assert_allclose(F, ref, rtol=1e-9)


def test_bundle_geometry_has_one_definition_shared_by_card_and_calibration():
    # issue 16: BundleGeometry duplicated MaterialCard; now the card derives φ, r, ε0# from it
    from smcflow.calibration.batch import BundleGeometry as CalibrationGeometry
    from smcflow.rheology import BundleGeometry
    assert CalibrationGeometry is BundleGeometry
    card = lf_card(alpha=0.9)
    geo = BundleGeometry(0.05, 1e-3, 1e-4, 0.30, 0.9)
    assert card.bundles == geo
    assert (card.phi, card.r, card.eps_hash) == (geo.phi, geo.r, geo.eps_hash)
    assert geo.eps_hash == pytest.approx(math.pi / 2 * 0.30 * 0.9 * math.pi / 4 * 50 - 1, rel=1e-12)


@pytest.mark.parametrize("kw,message", [
    (dict(fiber_length=50), r"fiber_length: .*50 looks like millimetres: write 0\.05 or 50mm"),
    (dict(fiber_fraction=0.7), r"fiber_fraction: expected a value in \(0, 0\.63662\) \(so that"),
    (dict(alpha=0.0), r"alpha: expected a value in \(0, 1\]"),
])
def test_bundle_geometry_and_card_give_the_same_message(kw, message):
    from smcflow.rheology import BundleGeometry
    args = dict(LF, alpha=1.0)
    args.update(kw)
    with pytest.raises(InputError, match=message):
        BundleGeometry(**args)
    with pytest.raises(InputError, match="material card 'LF': " + message):
        lf_card(**kw)


def test_bundle_geometry_takes_a_percentage_as_the_command_line_does():
    from smcflow.rheology import BundleGeometry
    assert BundleGeometry("50mm", "1mm", "0.1mm", "30%").fiber_fraction == pytest.approx(0.30)  # was refused
    assert BundleGeometry(0.05, 1e-3, 1e-4, 0.3, "90%").alpha == pytest.approx(0.9)
    with pytest.raises(InputError, match=r"^fiber_fraction: expected a number with an optional unit \(%\), got 'lots'"):
        BundleGeometry(0.05, 1e-3, 1e-4, "lots")
    with pytest.raises(InputError, match=r"^fiber_fraction: expected a value in \(0, 0.63662\)"):
        BundleGeometry(0.05, 1e-3, 1e-4, "70%")


def test_a_bad_value_in_a_card_file_names_the_file_once(tmp_path):
    """A card file's bad value: "material card FILE: alpha: expected …", not the file and the
    card's name one after the other."""
    from smcflow.rheology import MaterialCard, default_card

    path = default_card().write(tmp_path / "c.toml")
    path.write_text(path.read_text().replace("alpha = 1.0", "alpha = 1.5"))
    with pytest.raises(InputError) as e:
        MaterialCard.read(path)
    assert str(e.value).startswith(f"material card {path}: alpha: expected a value in (0, 1]")
    assert str(e.value).count("material card") == 1
