"""Analytic contact-force model: (3.31) vs (3.33), (3.39) vs (3.40), limits, continuity, laws, fits."""
import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.statmech import (contact_stiffness, exponential_cdf, exponential_pdf, fit_forces, gamma_sum_cdf,
                              gamma_sum_pdf, ks_exponential, mean_contact_force, mean_contact_force_series,
                              normalized_mean_force, normalized_packing_stress, packing_stress)
from smcflow.statmech.mean_force import _series

LAM = np.linspace(0.05, 0.999, 60)


def closed_f(lam, psi):
    """Eq. (3.31) exactly as printed (two arctan)."""
    return (1 / lam - 1) + (np.arctan(lam / psi) - np.arctan(1 / psi)) / psi


def closed_sigma(lam, psi):
    """Eq. (3.39) exactly as printed."""
    return (lam ** -3 - 1) / 3 - (1 / lam - 1) / psi ** 2 - (np.arctan(lam / psi) - np.arctan(1 / psi)) / psi ** 3


@pytest.mark.parametrize("ratio", [0.02, 0.1, 0.3, 0.5, 0.8])
def test_series_agree_with_closed_forms(ratio):
    """(3.31) vs (3.33) and (3.39) vs (3.40) to 1e-8 relative where both are valid (Ψ < λ)."""
    psi = ratio * LAM
    f_closed, f_series = closed_f(LAM, psi), psi ** 2 * _series(LAM, psi)
    assert np.allclose(f_series, f_closed, rtol=1e-8, atol=0)
    assert np.allclose(mean_contact_force_series(LAM, psi), f_closed, rtol=1e-8, atol=0)
    # the printed (3.39) cancels to ~ε/Ψ⁵: it is numerically valid only for Ψ ≳ 0.2
    lam2 = np.linspace(0.4, 0.999, 40)
    psi2 = np.maximum(ratio, 0.5) * lam2
    s_closed, s_series = closed_sigma(lam2, psi2), psi2 ** 2 * _series(lam2, psi2, first=5)
    assert np.allclose(s_series, s_closed, rtol=1e-8, atol=0)


def test_thesis_formula_values():
    """The implementation equals the printed closed forms away from cancellation (1e-12)."""
    for psi in (0.6, 1.0, 3.0, 30.0):
        assert np.allclose(normalized_mean_force(LAM, psi), closed_f(LAM, psi), rtol=1e-12)
        assert np.allclose(normalized_packing_stress(LAM, psi), closed_sigma(LAM, psi), rtol=1e-11)


def test_limits_shear_and_bending():
    lam = np.array([0.2, 0.5, 0.9])
    assert np.allclose(normalized_mean_force(lam, np.inf), 1 / lam - 1, rtol=1e-15)
    assert np.allclose(normalized_mean_force(lam, 1e6), 1 / lam - 1, rtol=1e-9)
    assert np.allclose(normalized_packing_stress(lam, 1e6), (lam ** -3 - 1) / 3, rtol=1e-9)
    psi = 1e-4
    # next terms of (3.33)/(3.40) are O(Ψ²/λ²) ~ 3e-7 here
    assert np.allclose(normalized_mean_force(lam, psi) / psi ** 2, (lam ** -3 - 1) / 3, rtol=1e-6)
    assert np.allclose(normalized_packing_stress(lam, psi) / psi ** 2, (lam ** -5 - 1) / 5, rtol=1e-6)
    # physical form: 600 bundles 25 × 1 × 0.1 mm, G = 1 GPa, φ* = 4 % -> 30 %: f# = 0.4 N × 6.5
    assert mean_contact_force(0.3, 0.04, 25e-3, 1e-3, 1e-4, 1e9) == pytest.approx(2.6, rel=1e-12)
    # pure bending: 12EIe/l³ (λ⁻³ − 1)/3
    ei = 1e12 * 1e-3 * 1e-12 / 12
    assert mean_contact_force(0.3, 0.04, 25e-3, 1e-3, 1e-4, np.inf, 1e12) == pytest.approx(
        12 * ei * 1e-4 / 25e-3 ** 3 * (7.5 ** 3 - 1) / 3, rel=1e-12)


def test_finite_and_continuous_over_psi_and_lambda():
    """Finite and continuous on Ψ ∈ [1e-6, 1e6] and up to λ → 1 (no jump where the series takes over)."""
    psi = np.logspace(-6, 6, 4001)
    for lam in (0.1, 0.5, 0.9, 1 - 1e-9):
        f = normalized_mean_force(lam, psi)
        s = normalized_packing_stress(lam, psi)
        assert np.all(np.isfinite(f)) and np.all(np.isfinite(s)) and np.all(f > 0) and np.all(s > 0)
        # monotone in Ψ (more shear compliance never lowers the force), hence no jump at the switch
        assert np.all(np.diff(f) >= -1e-12 * f[1:]) and np.all(np.diff(s) >= -1e-12 * s[1:])
        # no jump where the series (below) hands over to the closed form (above)
        sw = 0.5 * lam * np.array([1 - 1e-12, 1 + 1e-12])
        fs, ss = normalized_mean_force(lam, sw), normalized_packing_stress(lam, sw)
        assert abs(fs[1] / fs[0] - 1) < 1e-9 and abs(ss[1] / ss[0] - 1) < 1e-8
    lam = 1 - np.logspace(-12, -1, 50)
    for p in (1e-6, 0.3, 1e6):
        f = normalized_mean_force(lam, p)
        assert np.all(np.isfinite(f)) and np.all(np.diff(f) > 0)  # grows as λ decreases from 1
        # linear start with slope Ψ²/(1+Ψ²) (= dε#/dε at λ = 1, Eq. (3.36))
        assert f[0] / (1 - lam[0]) == pytest.approx(p * p / (1 + p * p), rel=1e-3)
    assert normalized_mean_force(1.0, 0.3) == 0.0 and normalized_mean_force(1.5, 0.3) == 0.0


def test_packing_stress_increment():
    """dΣ = df#/(α (lλ)²), Eq. (3.38), checked by finite differences."""
    lam = np.linspace(0.2, 0.9, 8)
    h = 1e-6
    for p in (0.05, 0.3, 3.0):
        dfs = (normalized_mean_force(lam + h, p) - normalized_mean_force(lam - h, p)) / (2 * h)
        dss = (normalized_packing_stress(lam + h, p) - normalized_packing_stress(lam - h, p)) / (2 * h)
        assert np.allclose(dss, dfs / lam ** 2, rtol=1e-6)
    sig = packing_stress(0.3, 0.04, 1.0, 25e-3, 1e-3, 1e-4, 1e9)
    assert sig == pytest.approx(100 * 1e-4 / 25e-3 ** 3 * (7.5 ** 3 - 1) / 3, rel=1e-12)


def test_force_laws():
    f = np.linspace(0, 60, 600001)
    p = exponential_pdf(f, 2.0)
    assert np.trapezoid(p, f) == pytest.approx(1, rel=1e-6)
    assert np.trapezoid(f * p, f) == pytest.approx(2.0, rel=1e-6)
    assert exponential_cdf(2.0, 2.0) == pytest.approx(1 - np.exp(-1))
    F = np.linspace(0, 200, 400001)
    g = gamma_sum_pdf(F, 10, 20.0)
    assert np.trapezoid(g, F) == pytest.approx(1, rel=1e-6)
    assert np.trapezoid(F * g, F) == pytest.approx(20.0, rel=1e-6)
    assert np.trapezoid((F - 20) ** 2 * g, F) == pytest.approx(20.0 ** 2 / 10, rel=1e-5)  # Var = <F>²/M (3.146)
    assert np.allclose(gamma_sum_pdf(F[1:], 1, 2.0), exponential_pdf(F[1:], 2.0))
    # the sum of M exponential forces follows (3.150): KS on 20000 sums
    rng = np.random.default_rng(0)
    sums = rng.exponential(2.0, size=(20000, 5)).sum(axis=1)
    x = np.sort(sums)
    ks = np.max(np.abs(gamma_sum_cdf(x, 5, 10.0) - np.arange(1, x.size + 1) / x.size))
    assert ks < 0.015
    with pytest.raises(InputError):
        exponential_pdf(1.0, -1.0)


def test_fits_on_known_samples():
    rng = np.random.default_rng(1)
    x = rng.exponential(3.0, 20000)
    fit = fit_forces(x)
    assert fit.mean == pytest.approx(3.0, rel=0.03)
    assert fit.ks < 0.012  # ~1.36/√n at 95 %
    assert fit.tail_fraction == pytest.approx(np.exp(-3), abs=0.006)
    assert fit.tail_rate == pytest.approx(1.0, rel=0.05) and fit.cv == pytest.approx(1.0, rel=0.03)
    u = rng.uniform(0, 6, 20000)  # not exponential
    assert ks_exponential(u) > 0.1
    with pytest.raises(InputError):
        fit_forces([1.0])
    with pytest.raises(InputError):
        fit_forces([1.0, -2.0, 3.0])


def test_contact_stiffness_recovers_K():
    """σ# = K ε#/(αr), Eq. (4.2): K recovered exactly from synthetic stresses."""
    alpha, r = 0.9, 25.0
    phi0 = 1 / (alpha * r)
    phi = np.linspace(1.2, 7, 10) * phi0
    K = 3.2e6
    sigma = K * (phi * alpha * r - 1) / (alpha * r)
    assert contact_stiffness(sigma, phi, phi0, alpha, r) == pytest.approx(K, rel=1e-12)
    with pytest.raises(InputError):
        contact_stiffness(sigma, phi * 0.1, phi0, alpha, r)


def test_bad_inputs():
    with pytest.raises(InputError, match="lam"):
        normalized_mean_force(-0.5, 0.3)
    with pytest.raises(InputError, match="psi"):
        normalized_mean_force(0.5, -1)
    with pytest.raises(InputError, match="moduli"):
        mean_contact_force(0.3, 0.04, 25e-3, 1e-3, 1e-4, -1e9)
    with pytest.raises(InputError, match="series"):
        mean_contact_force_series(0.3, 0.5)
