"""smcSqueezeFoam with the visco-friction model (issue 6): limits, identities, conservation.

Homogeneous radial squeeze of a spreading charge (mesh following the mean flow, free front at
its rim), segregation transport off, against the closed forms of ``smcflow.rheology``:
Eq. (4.12) with μ# constant (C = 0) and the model integrated with evolution (5.3)–(5.4)
(first order (4.13)). Tolerances stated per test; measured values in brackets.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from smcflow.calibration.synthetic import SERIES
from smcflow.foam.squeeze import (FrictionSetup, SqueezeSetup, read_internal_field, read_squeeze_log,
                                  run_squeeze, squeeze_diagnostics, write_times)
from smcflow.rheology import card_from_fit, default_card
from smcflow.rheology.evolution import friction_stress, kappa_from_C

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])


def _card(key):
    s = SERIES[key]
    mu, mu0, k0, h0, R0 = s.means
    return card_from_fit(s.material, mu, mu0, k0, h0, s.speed, s.fiber_length, s.bundle_width,
                         s.bundle_thickness, s.fiber_fraction, s.density), h0, R0, s.speed


#: (series, final gap): Table 4.2 LF-SMC-30 6.4 -> 1.8 mm; Table 4.3 CF-SMC-50 4.4 -> 1.8 mm
#: packing limit of the bundle fraction (solver default ``friction.phiMax``)
PHI_MAX = 1.0

CASES = [("LF-SMC-30_0.5mm_s", 1.8e-3), ("CF-SMC-50_0.5mm_s", 1.8e-3)]


def _run(tmp_path, key, h_end, evolution, segregation=False, cells_gap=12, steps=20, parallel=1,
         name="run"):
    card, h0, R0, v = _card(key)
    fr = FrictionSetup.from_card(card, evolution=evolution, segregation=segregation)
    s = SqueezeSetup(mu=card.mu, h0=h0, h_end=h_end, R0=R0, speed=v, density=card.density,
                     spread=True, friction=fr, cells_gap=cells_gap, steps=steps)
    return card, s, run_squeeze(s, tmp_path / name, progress=False, parallel=parallel)


def _law_force(card, s, gap, evolution):
    """Closed form of the homogeneous spreading squeeze with the solvers' law: Eq. (4.12),
    F = πR²[(3/2)(R/h)² μ ε̇ + τ#], R = R0 √(h0/h) (4.7), ε̇ = v/h, τ# of
    :func:`smcflow.rheology.evolution.friction_stress` (ε# = ε0# frozen without evolution)."""
    gap = np.asarray(gap, float)
    R = s.R0 * np.sqrt(s.h0 / gap)
    eps, eps_dot = np.log(s.h0 / gap), s.speed / gap
    e0 = card.eps_hash
    kappa = kappa_from_C(card.C, card.alpha * card.r, e0) if evolution else None
    tau = (friction_stress(eps, eps_dot, card.HK, e0, kappa) if evolution
           else card.HK * e0 * eps_dot)
    return np.pi * R**2 * (1.5 * (R / gap) ** 2 * card.mu * eps_dot + tau)


@pytest.mark.parametrize("key, h_end", CASES)
@pytest.mark.parametrize("evolution", [False, True], ids=["C=0", "evolution"])
def test_homogeneous_squeeze_matches_closed_form_within_3_percent(tmp_path, key, h_end, evolution):
    """|F/F_(4.12) − 1| ≤ 3 % over the stroke (16 cells across the gap; once the friction
    has relaxed, ε# = 0, what is left is the viscous mesh error at R/h up to 53)."""
    card, s, r = _run(tmp_path, key, h_end, evolution, cells_gap=16)
    ref = _law_force(card, s, r.gap, evolution)
    dev = r.force / ref - 1.0
    assert np.all(np.isfinite(r.force))
    assert np.max(np.abs(dev)) <= 0.03, dev
    d = squeeze_diagnostics(s, r.case_dir)
    assert abs(d["charge_volume_drift"]) <= 1e-3
    assert d["front_radius_m"][-1] == pytest.approx(s.R0 * math.sqrt(s.h0 / s.h_end), rel=2e-3)


def test_platen_mean_M_is_ratio_of_the_two_terms_of_4_12(tmp_path):
    """Platen average of M = (3/2)(R/h)² μ/μ# within 3 % [≈ 2 %], C = 0."""
    card, s, r = _run(tmp_path, "LF-SMC-30_0.5mm_s", 1.8e-3, evolution=False, cells_gap=16)
    log = read_squeeze_log(r.case_dir)
    h = log["gap"]
    R = s.R0 * np.sqrt(s.h0 / h)
    expected = 1.5 * (R / h) ** 2 * card.mu / card.mu_hash
    np.testing.assert_allclose(log["platen_mean_M"], expected, rtol=0.03)


def test_written_fields_obey_eq_5_2_and_bounds(tmp_path):
    """pSeg = (M+1)e^(−M) of the written M cell by cell (1e-9 abs), 0 ≤ pSeg ≤ 1, all fields."""
    card, s, r = _run(tmp_path, "LF-SMC-30_0.5mm_s", 3.0e-3, evolution=True, segregation=True,
                      cells_gap=8, steps=10)
    times = write_times(r.case_dir)
    assert len(times) >= 2
    for t in times:
        for f in ("U", "p", "alpha.charge", "phiFibre", "epsHash", "tauHash", "M", "pSeg", "pPlaten"):
            assert (r.case_dir / f"{t:g}" / f).is_file(), (t, f)
        M = read_internal_field(r.case_dir, t, "M")
        ps = read_internal_field(r.case_dir, t, "pSeg")
        assert np.all(np.isfinite(M)) and np.all(M >= 0)
        np.testing.assert_allclose(ps, (M + 1) * np.exp(-M), atol=1e-9, rtol=0)
        assert ps.min() >= 0 and ps.max() <= 1
        tau = read_internal_field(r.case_dir, t, "tauHash")
        assert np.all(tau >= 0) and np.all(np.isfinite(tau))
        phi = read_internal_field(r.case_dir, t, "phiFibre")
        assert phi.min() >= -1e-9 and phi.max() <= PHI_MAX + 1e-6


def test_segregation_conserves_fibres_and_makes_a_resin_rich_front(tmp_path):
    """Friction-dominated LF-SMC-30 (M ≪ 1): fibre and charge volume conserved to 0.1 %
    [< 1e-12]; the front turns resin-rich and the fibres stay where pSeg is high."""
    card, s, r = _run(tmp_path, "LF-SMC-30_0.5mm_s", 1.8e-3, evolution=True, segregation=True,
                      cells_gap=8, steps=20)
    d = squeeze_diagnostics(s, r.case_dir)
    assert abs(d["fibre_volume_drift"]) <= 1e-3
    assert abs(d["charge_volume_drift"]) <= 1e-3
    t = write_times(r.case_dir)[-1]
    phi = read_internal_field(r.case_dir, t, "phiFibre").reshape(s.cells_gap, -1)
    ps = read_internal_field(r.case_dir, t, "pSeg").reshape(s.cells_gap, -1)
    phi0 = card.phi
    assert phi.min() >= -1e-9 and phi.max() <= PHI_MAX + 1e-6   # bounded transport
    assert phi[:, -1].mean() < 0.5 * phi0        # resin-rich front
    assert phi.max() > phi0                       # accumulation
    assert phi[ps > 0.5].mean() > phi[ps < 0.5].mean()
    # the segregating charge needs more force than the homogeneous model (4.12)
    ref = _law_force(card, s, r.gap, True)
    assert r.force[-1] > ref[-1]


def test_two_mpi_ranks_match_serial_with_friction(tmp_path):
    """2 ranks = serial within 0.5 % [≈ 1e-6], friction + evolution + segregation."""
    _, _, ser = _run(tmp_path, "LF-SMC-30_0.5mm_s", 3.0e-3, True, True, cells_gap=6, steps=6,
                     name="ser")
    _, _, par = _run(tmp_path, "LF-SMC-30_0.5mm_s", 3.0e-3, True, True, cells_gap=6, steps=6,
                     parallel=2, name="par")
    assert np.max(np.abs(par.force / ser.force - 1.0)) <= 0.005


def test_friction_off_is_the_newtonian_solver(tmp_path):
    """--no-friction with a card = the Newtonian run of the same μ, to round-off."""
    card = default_card()
    base = dict(mu=card.mu, h0=6.4e-3, h_end=4e-3, R0=0.0513, speed=5e-4, density=card.density,
                spread=True, cells_gap=6, steps=6)
    a = run_squeeze(SqueezeSetup(**base), tmp_path / "newt", progress=False)
    fr = FrictionSetup(HK=0.0, phi0=card.phi, alpha_r=card.alpha * card.r)
    b = run_squeeze(SqueezeSetup(**base, friction=fr), tmp_path / "hk0", progress=False)
    np.testing.assert_allclose(b.force, a.force, rtol=1e-9)


@pytest.mark.parametrize("mu, h_ratio, HK", [
    (10.0, 0.2, 1.2396e6),     # friction-dominated, M -> 0, strong stroke
    (1e5, 0.5, 1.2396e6),      # viscous-dominated, M -> infinity in parts
    (1e3, 0.5, 0.0),           # friction-free
    (10.0, 0.5, 5e7),          # friction-only in practice
])
def test_extremes_stay_bounded(tmp_path, mu, h_ratio, HK):
    card = default_card()
    fr = FrictionSetup(HK=HK, phi0=card.phi, alpha_r=card.alpha * card.r, C=card.C,
                       evolution=True, segregation=True)
    s = SqueezeSetup(mu=mu, h0=6e-3, h_end=6e-3 * h_ratio, R0=0.05, speed=1e-3, spread=True,
                     friction=fr, cells_gap=6, steps=10)
    r = run_squeeze(s, tmp_path / "x", progress=False)
    assert np.all(np.isfinite(r.force)) and np.all(r.force > 0)
    t = write_times(r.case_dir)[-1]
    for f in ("p", "M", "pSeg", "phiFibre", "tauHash"):
        v = read_internal_field(r.case_dir, t, f)
        assert np.all(np.isfinite(v)), f
    ps = read_internal_field(r.case_dir, t, "pSeg")
    assert ps.min() >= 0 and ps.max() <= 1
    phi = read_internal_field(r.case_dir, t, "phiFibre")
    # packing limit φmax = 1 (docs/model.md §4): the bounded transport keeps 0 ≤ φ ≤ φmax up
    # to the continuity error of the converged flux; tolerance 1e-6 [measured max φ ≈ 0.84]
    assert phi.min() >= -1e-9 and phi.max() <= PHI_MAX + 1e-6
    d = squeeze_diagnostics(s, r.case_dir)
    assert abs(d["fibre_volume_drift"]) <= 1e-3 and abs(d["charge_volume_drift"]) <= 1e-3


def test_packing_limit_holds_the_fibres_and_conserves_them(tmp_path):
    """Friction-dominated, h_end/h0 = 0.2, φ0 = 0.25. With φmax = 1 the fibres pile up above 0.5
    [max φ ≈ 0.66]; with φmax = 0.5 the receiver-limited slip flux holds them below 0.5
    [≈ 0.43] (tolerance 1e-6: continuity error of the converged flux) while they still
    accumulate above φ0; φ ≥ 0; fibre volume conserved to 0.1 % [< 1e-10] in both runs."""
    card = default_card()
    peaks = {}
    for phi_max in (1.0, 0.5):
        fr = FrictionSetup(HK=1.2396e6, phi0=0.25, alpha_r=card.alpha * card.r, C=card.C,
                           evolution=True, segregation=True, phi_max=phi_max)
        s = SqueezeSetup(mu=10.0, h0=6e-3, h_end=1.2e-3, R0=0.05, speed=1e-3, spread=True,
                         friction=fr, cells_gap=6, steps=10)
        r = run_squeeze(s, tmp_path / f"pack{phi_max:g}", progress=False)
        d = squeeze_diagnostics(s, r.case_dir)
        lo, hi = d["phi_fibre_range"]
        assert lo >= -1e-9 and hi <= phi_max + 1e-6, (phi_max, lo, hi)
        assert abs(d["fibre_volume_drift"]) <= 1e-3
        phi = read_internal_field(r.case_dir, write_times(r.case_dir)[-1], "phiFibre")
        assert phi.min() >= -1e-9 and phi.max() <= phi_max + 1e-6
        peaks[phi_max] = phi.max()
    assert peaks[1.0] > 0.5                       # without the low limit φ would pass 0.5 ...
    assert 0.25 < peaks[0.5] <= 0.5 + 1e-6        # ... the limiter is what holds it


def test_packing_limit_below_phi0_is_an_input_error():
    card = default_card()
    from smcflow.errors import InputError
    with pytest.raises(InputError, match="phi_max"):
        FrictionSetup(HK=1e6, phi0=card.phi, alpha_r=card.alpha * card.r, phi_max=0.5 * card.phi)
