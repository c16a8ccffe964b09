"""Fit of (4.13): recovery on synthetic flow phases, honest standard errors, full records,
segmentation, derived parameters, and the errors a user can make."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from smcflow.calibration import fit_flow_phase, process_record, segment
from smcflow.calibration import synthetic as S
from smcflow.calibration.batch import (BundleGeometry, calibrate_files, derived_parameters, format_table,
                                       summarize)
from smcflow.calibration.initial_stress import initial_stress_regression
from smcflow.calibration.records import Record
from smcflow.calibration.squeeze_test import fit_flow
from smcflow.errors import InputError

RECORDS = Path(str(resources.files("smcflow") / "data" / "records"))
ALL = [(key, p) for key, s in S.SERIES.items() for p in s.samples]
IDS = [f"{k.split('_')[0]}-{k.split('_')[1]}-{p.label}" for k, p in ALL]


def _flow(key, p, rate=50.0):
    """Flow phase P2–P3 of Tables 4.2–4.6's specimen, sampled at ``rate`` Hz."""
    s = S.SERIES[key]
    d = S.flow_phase(p, s.speed, n=4000)
    t = np.arange(0.0, d["t"][-1], 1.0 / rate)
    h = np.interp(t, d["t"], d["h"])
    v = np.interp(t, d["t"], d["v"])
    R = p.R0 * np.sqrt(p.h0 / h)
    e = v / h
    # the evolution law along the sagging speed: H K ε# ε̇ = (μ0# − k0 ε/ε̇0) e^(−ε) ε̇ (docs/model.md);
    # it was μ0# ε̇0 − k0 ε (4.13) before the law was chosen, which holds at constant speed only
    eps = np.log(p.h0 / h)
    F = (1.5 * (R / h) ** 2 * p.mu * e + np.maximum(p.mu0 - p.k0 * eps / e[0], 0.0) * np.exp(-eps) * e
         ) * np.pi * R ** 2
    return t, h, v, F


@pytest.mark.parametrize("key,p", ALL, ids=IDS)
def test_noise_free_recovery(key, p):
    t, h, v, F = _flow(key, p)
    true = np.array([p.mu, p.mu0, p.k0])
    R = p.R0 * np.sqrt(p.h0 / h)
    # exact strain rate: the linear least squares is exact (1e-9)
    f = fit_flow_phase(h, v / h, F / (np.pi * R ** 2), p.h0, p.R0, v[0] / p.h0)
    np.testing.assert_allclose(f.values, true, rtol=1e-9)
    # strain rate recomputed from the gap, as from a record: within 1 %. (0.5 % before the
    # evolution law: the friction term now carries the measured ε̇, so the 3e-4 edge bias of the
    # smoothed velocity reaches μ where friction is 30× the viscous stress, HP-SMC-26 at 1 mm/s.)
    fp = fit_flow(t, h, F, p.h0, p.R0)
    np.testing.assert_allclose(fp.fit.values, true, rtol=1e-2)


def test_noisy_recovery_within_three_standard_errors():
    # 5 N + 0.2 % load-cell noise and 1 µm encoder noise on every one of the 23 specimens:
    # every true value lies within 3 standard errors of its fit
    rng = np.random.default_rng(2026)
    worst = 0.0
    for key, p in ALL:
        t, h, v, F = _flow(key, p)
        hn = h + 1e-6 * rng.standard_normal(h.size)
        Fn = F + (5.0 + 0.002 * F) * rng.standard_normal(h.size)
        f = fit_flow(t, hn, Fn, p.h0, p.R0, rng=rng).fit
        z = (f.values - [p.mu, p.mu0, p.k0]) / f.se
        worst = max(worst, float(np.abs(z).max()))
    assert worst < 3.0


def test_standard_errors_are_calibrated():
    # over 40 noise draws the scatter of the estimates matches their mean standard error
    # (ratio within 0.7–1.4 for each parameter; gap noise is propagated through ε̇)
    key, p = ALL[1]
    t, h, v, F = _flow(key, p)
    rng = np.random.default_rng(7)
    est, se = [], []
    for _ in range(40):
        f = fit_flow(t, h + 1e-6 * rng.standard_normal(h.size),
                     F + (5.0 + 0.002 * F) * rng.standard_normal(h.size), p.h0, p.R0, rng=rng,
                     replicates=24).fit
        est.append(f.values)
        se.append(f.se)
    ratio = np.mean(se, axis=0) / np.std(est, axis=0, ddof=1)
    assert np.all((ratio > 0.7) & (ratio < 1.4)), ratio


def _sagging_gap(rng, n, lead):
    """A gap closing at 0.5–2 mm/s from 3–6 mm whose speed sags 2–8 % by the end (an
    exponential approach), sampled at 50 Hz: ``lead`` samples before the phase, ``n`` in all."""
    dt, v0, h0 = 0.02, rng.uniform(0.5e-3, 2e-3), rng.uniform(3e-3, 6e-3)
    sag, tau = rng.uniform(0.02, 0.08), rng.uniform(0.3, 1.5)
    t = (np.arange(n) - lead) * dt
    s, T = t - t[0], tau * (t[-1] - t[0])       # speed v0 (1 − a (1 − e^(−s/T))), v0 (1 − sag) at the end
    a = sag / (1.0 - np.exp(-1.0 / tau))
    h = h0 + v0 * t[0] - v0 * (s - a * (s - T * (1.0 - np.exp(-s / T))))
    return t, h


def test_flow_velocity_standard_error_at_an_interior_sample_matches_its_scatter():
    # the standard error returned for ``at`` is that of v[at] (the speed at P2 of a fit from P1):
    # over 400 draws of 0.5–2 µm encoder noise on random sagging gaps, the mean v0_se at ``at``
    # (10–30 % into the range) is within 15 % of the scatter of v[at] (its own sampling error
    # is ~4 %), and the end point's standard error, 2–5× larger here, is not
    from smcflow.calibration.velocity import flow_velocity
    for seed in range(4):
        rng = np.random.default_rng(100 + seed)
        n = int(rng.integers(120, 500))
        at = int(rng.integers(n // 10, 3 * n // 10))
        t, h = _sagging_gap(rng, n, at)
        sigma = rng.uniform(0.5e-6, 2e-6)
        H = h[:, None] + sigma * rng.standard_normal((n, 400))
        _, _, _, deg = flow_velocity(t, H[:, 0])
        V, V0, _, _ = flow_velocity(t, H, degree=deg, at=at)
        np.testing.assert_array_equal(V0, V[at])
        se = np.array([flow_velocity(t, H[:, j], degree=deg, at=at)[2] for j in range(H.shape[1])])
        se_end = np.mean([flow_velocity(t, H[:, j], degree=deg)[2] for j in range(40)])
        sd, sd_end = np.std(V[at], ddof=1), np.std(V[0], ddof=1)
        assert np.mean(se) / sd == pytest.approx(1.0, abs=0.15), (seed, n, at, deg, np.mean(se), sd)
        assert se_end / sd_end == pytest.approx(1.0, abs=0.15), (seed, n, deg, se_end, sd_end)
        assert abs(se_end / sd - 1.0) > 0.3, (seed, n, at, deg, se_end, sd)    # the test can tell


def test_flow_velocity_at_zero_is_the_start_point_as_before():
    # at = 0 (the default) evaluates the derivative's gradient at x = −1 as the code always did:
    # the same floats, bit for bit, as that formula written out here; and a bad ``at`` is refused
    from numpy.polynomial import chebyshev as C

    from smcflow.calibration.velocity import flow_velocity
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = int(rng.integers(30, 400))
        t, h = _sagging_gap(rng, n, 0)
        h = h + rng.uniform(0.2e-6, 3e-6) * rng.standard_normal(n)
        v, v0, se, deg = flow_velocity(t, h)
        assert flow_velocity(t, h, at=0)[1:] == flow_velocity(t, h, at=np.int64(0))[1:] == (v0, se, deg)
        span = t[-1] - t[0]
        x = 2.0 * (t - t[0]) / span - 1.0
        A = C.chebvander(x, deg)
        c = C.chebfit(x, h, deg)
        r = h - A @ c
        gd = np.array([C.chebval(-1.0, C.chebder(np.eye(deg + 1)[k])) for k in range(deg + 1)]) * (2.0 / span)
        ref = float(np.sqrt(max(gd @ (float(r @ r) / max(n - deg - 1, 1) * np.linalg.pinv(A.T @ A)) @ gd, 0.0)))
        assert se == ref and v0 == float(v[0])
        H = np.column_stack([h, h + 1e-6 * rng.standard_normal(n)])
        V, V0, se2, _ = flow_velocity(t, H, degree=deg)      # 2-D: one lstsq, rounding apart
        assert se2 == pytest.approx(se, rel=1e-9) and np.array_equal(V0, V[0])
    for bad in (-1, n, 2.0, True, "3"):
        with pytest.raises(InputError, match="at = "):
            flow_velocity(t, h, at=bad)


@pytest.fixture(scope="module")
def batches():
    out = {}
    for key in S.SERIES:
        d = RECORDS / key
        files = [f for f in sorted(d.glob("*.csv")) if f.name != "compliance.csv"]
        out[key] = calibrate_files(files, samples=RECORDS / "samples.csv", films=1e-4,
                                   compliance=d / "compliance.csv", open_position=0.150)
    return out


def test_full_records_recover_table_values(batches):
    # whole raw records (approach, compaction, flow, hold, opening; compliance, films, noise):
    # the P0–P3 construction puts h0 within 3 % of the flow start used to synthesize them, and
    # μ0#, k0 come back within 6 % of Tables 4.2–4.6, μ within 6 % where the viscous stress is at
    # least a fifth of the total at the end of the flow. Where it is less (HP-SMC-26 at 1 mm/s:
    # 5 %), μ is within 30 %: the shipped compliance records close at the test speed at 50 Hz,
    # 20 µm a sample, which leaves ~8 µm of the seating curve unresolved; with the evolution law
    # that gap offset reaches the friction term (∝ ε̇ = v/h) and, through it, the small μ.
    # (Before the law, μ0# ε̇0 − k0 ε did not depend on the measured gap, and μ was within 6 %.)
    for key, res in batches.items():
        assert not res.failed, res.failed
        params = {p.label: p for p in S.SERIES[key].samples}
        assert sorted(t.name for t in res.tests) == sorted(params)
        for t in res.tests:
            p = params[t.name]
            assert t.h0 == pytest.approx(p.h0, rel=0.03)
            np.testing.assert_allclose(t.fit.values[1:], [p.mu0, p.k0], rtol=0.06)
            h, e = t.h[-1], t.eps_dot[-1]
            visc = 1.5 * (t.R[-1] / h) ** 2 * p.mu * e
            share = visc / t.stress[-1]
            assert t.fit.mu == pytest.approx(p.mu, rel=0.06 if share > 0.2 else 0.30), (t.name, share)
            assert t.time[t.segments.i3] > t.time[t.segments.i2] > t.time[t.segments.i1] > t.time[t.segments.i0]


def test_batch_tables_and_derived(batches):
    res = batches["LF-SMC-30_0.5mm_s"]
    s = summarize(res.tests)
    assert s["n"] == 5
    table = format_table(res.tests)
    assert "Mean" in table and "Rel. error" in table and "±" in table
    geo = BundleGeometry(0.05, 1e-3, 1e-4, 0.30)
    d = derived_parameters(s["mu0"]["mean"], s["k0"]["mean"], s["h0"]["mean"], s["speed0"]["mean"], geo, 0.05)
    # Tables 4.8/4.9 for LF-SMC-30: 0.80 and 0.35, within the spread of Table 4.2 (0.04)
    assert d["C0"] == pytest.approx(0.80, abs=0.04)
    assert d["k0_over_eta0K"] == pytest.approx(0.35, abs=0.04)
    assert d["HK"] == pytest.approx(s["mu0"]["mean"] / geo.eps_hash, rel=1e-12)
    assert d["G_f"] == pytest.approx(d["HK"] / (0.7 * 0.05) / 0.1 ** 3, rel=1e-12)      # Eq. (4.14)
    # §4.2.5 regression of the initial stress: slope = H·K (viscous share at P2 ≈ 1 %: within 3 %)
    reg = initial_stress_regression([t.stress[0] for t in res.tests], geo.eps_hash,
                                    [t.eps_dot0 for t in res.tests], 0.7)
    assert reg.slope == pytest.approx(d["HK"], rel=0.03)


def test_initial_stress_regression_closed_form():
    eh, ed, pm, HK = np.array([3.0, 7.0, 17.5]), np.array([0.05, 0.1, 0.2]), 0.7, 1.8e5
    reg = initial_stress_regression(pm * HK / pm * eh * ed * pm / pm, eh, ed, pm)
    assert reg.slope == pytest.approx(HK, rel=1e-12) and reg.r2 == pytest.approx(1.0)


def test_segmentation_finds_flow_start():
    # P2 within 0.2 s of the synthetic flow start, P3 within 0.15 s of the end of the compression
    key = "HP-SMC-26_0.5mm_s"                      # force falls during the flow: P3 ≠ global max
    s = S.SERIES[key]
    r = S.raw_record(s, s.samples[1], np.random.default_rng(3))
    seg = segment(r["t"], r["force"], gap=r["reading"])
    assert abs(r["t"][seg.i2] - r["truth"]["t2"]) < 0.2
    assert abs(r["t"][seg.i3] - r["truth"]["t3"]) < 0.15


def _record(r, name="x"):
    return Record(name, name, r["t"], r["reading"], r["force"], ("t", "d", "f"), ("s", "m", "N"),
                  "plain", "utf-8", ",", ".", 1)


def test_bad_inputs(tmp_path):
    s = S.SERIES["LF-SMC-30_0.5mm_s"]
    rng = np.random.default_rng(1)
    comp = S.compliance_record(rng)
    with pytest.raises(InputError, match="no flow phase"):
        process_record(_record(comp, "compliance.csv"), 0.1, 1860, open_position=0.150)
    rec = _record(S.raw_record(s, s.samples[0], rng))
    with pytest.raises(InputError, match="the sample mass: expected a positive value"):
        process_record(rec, 0.0, 1860)
    with pytest.raises(InputError, match="the density: expected a positive value"):
        process_record(rec, 0.1, -1)
    with pytest.raises(InputError, match="compliance file not found"):
        calibrate_files([RECORDS / "formats" / "35_bluehill3.csv"], mass=0.1, density=1860,
                        compliance=tmp_path / "nope.csv")
    with pytest.raises(InputError, match="calibration: mass: expected a positive value"):
        calibrate_files([RECORDS / "formats" / "35_bluehill3.csv"], mass=-1.0, density=1860)
    # in a batch one bad file is listed, the others go through
    bad = tmp_path / "empty.csv"
    bad.write_text("")
    res = calibrate_files([bad, RECORDS / "formats" / "35_bluehill3.csv"], mass=0.0987, density=1860,
                          open_position=0.150, films=1e-4)
    assert len(res.tests) == 1 and len(res.failed) == 1 and "empty" in res.failed[0][2]
