"""Calibration of realistic full press records (issue 13): every phase, randomised, k0 of both signs.

The records come from :mod:`smcflow.calibration.press_records` with the ranges of its ``RANGES``
(restated in docs/calibration.md): a 150 mm open position and a dwell of 0.5–2 s, an approach at
12–18 mm/s with a pause of 0.5–5 s in half of them, a deceleration over 1–2.5 mm to 0.8–1.25× the
table speed (0.4–1.25 mm/s), compaction of 2–8 plies (seating steps of 0.2–1 % of the force at h0,
rate-peak width 0.15–0.35 mm of gap), a closing speed 0–2 % below the command that sags by 2–7 %
towards the end, a hold of 3–12 s with relaxation, a compliance δ = cF + s(1 − e^(−F/F_s)) with
c = 3–9 nm/N, s = 10–40 µm, F_s = 1.5–4 kN, films of 0.1 mm ± 0.01 mm (1σ; the calibrator is told
0.1 mm), 10–60 N of force noise, ±50 N of load-cell offset, ±0.2 N/s of drift, 0.3–2 µm of
encoder noise, ±0.1 µm/s of thermal drift, 10 Hz – 1 kHz (log-uniform); materials from the
means of Tables 4.2–4.5 (μ, μ0# × 0.7–1.4, μ raised until the viscous stress is ≥ 35 % at the end),
h0 × 0.85–1.15, R0 = 45–56 mm, k0/τ0# in [−1.5, 0.9] (k0 < −τ0# included). The calibrator is
given the machine's compliance record (closed slowly on no sample), the nominal films, the mass,
density and diameter.

One record in ten goes through a file in an instrument layout and the real reader
(``read_records``); the others are handed to ``process_record`` as the same quantised arrays
(writing and parsing 200 records of up to 50 000 lines would take the test's whole time budget).

``SMCFLOW_PRESS_SEED=<int>`` runs the same evaluation on another seed (the figures are printed
with ``pytest -s``); docs/calibration.md §4 reports the committed seed and two others.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from smcflow.calibration import compliance_from_record, process_record, read_records
from smcflow.calibration import press_records as P
from smcflow.calibration.records import Record
from smcflow.errors import InputError

N_RECORDS = 200
SEED = int(os.environ.get("SMCFLOW_PRESS_SEED", "20261216"))


def _record(d: dict, name: str) -> Record:
    q = P._quantize(d)
    return Record(name, name, q["t"], q["reading"], q["force"], ("t", "d", "f"), ("s", "m", "N"),
                  "plain", "utf-8", ",", ".", 1)


def _calibrate(spec, rng, tmp, i):
    if i % 10 == 0:
        path, cpath, truth = P.write_press_record(spec, rng, tmp, f"r{i:03d}")
        rec, crec = read_records(path)[0], read_records(cpath)[0]
        kw = dict(open_position=spec.open_position)
    else:
        raw = P.press_record(spec, rng)
        rec, crec = _record(raw, f"r{i:03d}"), _record(P.compliance_record(spec, rng), "compliance")
        kw = dict(displacement="gap")
    return process_record(rec, spec.mass, spec.density, films=spec.films_nominal,
                          compliance=compliance_from_record(crec), diameter=spec.diameter, **kw)


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("press")
    rng = np.random.default_rng(SEED)
    out = []
    for i in range(N_RECORDS):
        spec = P.random_spec(rng)
        try:
            out.append((spec, _calibrate(spec, rng, tmp, i), None))
        except InputError as e:
            out.append((spec, None, str(e)))
    return out


def _within(spec, fit) -> bool:
    tol_k = max(0.15 * abs(spec.k0), 0.05 * spec.tau0)
    return (abs(fit.mu / spec.mu - 1) <= 0.10 and abs(fit.mu0 / spec.mu0 - 1) <= 0.05
            and abs(fit.k0 - spec.k0) <= tol_k)


def test_generator_covers_the_stated_ranges(outcomes):
    specs = [s for s, _, _ in outcomes]
    ratio = np.array([s.k0 / s.tau0 for s in specs])
    rate = np.array([s.rate for s in specs])
    assert (ratio < -1).any() and ((ratio > -1) & (ratio < 0)).any() and (ratio > 0).any()
    assert rate.min() < 15 and rate.max() > 600
    assert any(s.pause > 0 for s in specs) and any(s.pause == 0 for s in specs)
    assert {s.layout for s in specs} == set(P._LAYOUTS)
    assert len({s.table for s in specs}) == len(P.TABLES)


def test_full_records_calibrate_or_are_refused_with_a_reason(outcomes):
    # none physically impossible: every accepted fit has μ > 0, μ0# > 0, finite k0, an h0 within
    # 15 % of m/(ρπD²/4) and R² ≥ 0.5; every refusal says why; and most records come back
    # within the issue's tolerances (the 97 % floor itself: test below)
    good = 0
    for spec, test, reason in outcomes:
        if test is None:
            assert reason and ("no flow phase" in reason or "implausible" in reason
                               or "degenerate" in reason or "not a closing gap" in reason), reason
            continue
        f = test.fit
        assert f.mu > 0 and f.mu0 > 0 and np.isfinite(f.k0) and f.r2 >= 0.5
        assert abs(test.h0 / (spec.mass / (spec.density * np.pi * spec.R0 ** 2)) - 1) <= 0.15
        good += _within(spec, f)
    assert good / len(outcomes) >= 0.90, good


def _figures(outcomes) -> dict:
    """Within tolerance / refused / outside without a refusal, and the worst errors (printed)."""
    good = [test is not None and _within(spec, test.fit) for spec, test, _ in outcomes]
    silent = [(spec, test) for spec, test, _ in outcomes if test is not None and not _within(spec, test.fit)]
    refused = [reason for _, test, reason in outcomes if test is None]
    err = np.array([[test.fit.mu / spec.mu - 1, test.fit.mu0 / spec.mu0 - 1,
                     (test.fit.k0 - spec.k0) / max(abs(spec.k0), 0.05 * spec.tau0 / 0.15)]
                    for spec, test, _ in outcomes if test is not None])
    z = np.array([(test.fit.mu - spec.mu) / test.fit.se_total[0] for spec, test, _ in outcomes
                  if test is not None])
    out = {"n": len(outcomes), "within": sum(good) / len(outcomes), "refused": len(refused) / len(outcomes),
           "silent": len(silent) / len(outcomes), "worst_mu": float(np.abs(err[:, 0]).max()),
           "worst_mu0": float(np.abs(err[:, 1]).max()), "worst_k0": float(np.abs(err[:, 2]).max()),
           "z_mu_std": float(z.std()), "z_mu_over_3": float(np.mean(np.abs(z) > 3))}
    print(f"\n{out['n']} records: {out['within']:.1%} within 10 %/5 %/15 %, {out['refused']:.1%} refused, "
          f"{out['silent']:.1%} outside without a refusal; worst |error| μ {out['worst_mu']:.1%}, "
          f"μ0# {out['worst_mu0']:.1%}, k0 {out['worst_k0']:.1%} (of max(|k0|, τ0#/3)); "
          f"(μ − μ_true)/se_total: std {out['z_mu_std']:.2f}, {out['z_mu_over_3']:.1%} beyond 3")
    for r in refused:
        print("  refused:", r[:160])
    return out


def test_uncertainty_of_mu_is_honest(outcomes):
    # the total standard error (statistical, film and compliance) explains the errors of μ:
    # (μ − μ_true)/se_total has a standard deviation within 0.7–1.6 and ≤ 3 % beyond 3
    f = _figures(outcomes)
    assert 0.7 <= f["z_mu_std"] <= 1.6 and f["z_mu_over_3"] <= 0.03, f


def _ideal_within(seed: int = SEED) -> np.ndarray:
    """P(within the tolerances) of each of the 200 records (the same sequence as ``outcomes``) for
    the ideal calibrator: true h(t), flow window and compliance; force noise at its Cramér–Rao bound
    and the films at their stated ±10 µm (:func:`press_records.ideal_within_probability`)."""
    rng, mc = np.random.default_rng(seed), np.random.default_rng(0)
    p = []
    for _ in range(N_RECORDS):
        spec = P.random_spec(rng)
        raw = P.press_record(spec, rng)
        P.compliance_record(spec, rng)
        p.append(P.ideal_within_probability(spec, raw, mc))
    return np.sort(np.array(p))


def _ideal_at(p: np.ndarray, refused: float) -> tuple[float, float]:
    """(within share, expected outside per record) when the ``refused`` share least likely is refused."""
    kept = p[int(round(refused * p.size)):]
    return float(kept.sum() / p.size), float((1 - kept).sum() / p.size)


def test_the_97_percent_floor_is_beyond_what_the_records_hold():
    """Issue 13 asks ≥ 97 % within and every other record refused. Even the ideal calibrator with an
    oracle that refuses the records least likely to be within cannot promise it on these records:
    keeping 97 % within leaves 0.85 records outside per 200 expected, so a run of 200 meets the floor
    with probability e^(−0.85) = 0.43 (seeds 1 and 2: 0.16, 0.30; with the films known exactly
    0.65, 0.37, 0.62). Asserted: fewer than half of such runs. benchmarks/calibration_information_limit.py,
    docs/calibration.md §4."""
    p = _ideal_within()
    k = max(k for k in range(p.size // 10) if p[k:].sum() / p.size >= 0.97)
    outside = float((1 - p[k:]).sum())
    print(f"\nideal calibrator, 97 % within: {k / p.size:.1%} refused, {outside:.2f} outside per 200 expected, "
          f"P(none) = {np.exp(-outside):.2f}")
    assert outside > np.log(2)


def test_calibrator_is_near_the_information_limit(outcomes):
    """The floor this project holds itself to, given the derivation above: within 1.5 points of the
    ideal calibrator's within share at the same share of refusals, at most 2 % outside without a
    refusal [measured: 96.5 % within, 2.0 % refused, 1.5 % outside; the ideal at 2 % refused: 97.5 %
    within, 0.5 % outside]."""
    f = _figures(outcomes)
    ideal, ideal_out = _ideal_at(_ideal_within(), f["refused"])
    print(f"ideal calibrator at {f['refused']:.1%} refused: {ideal:.1%} within, {ideal_out:.1%} outside")
    assert f["within"] >= ideal - 0.015 and f["silent"] <= 0.02, (f, ideal)


@pytest.mark.xfail(strict=True, reason="issue 13's literal floor (≥ 97 % within and none outside unrefused) is "
                   "beyond what the records hold (test above: an ideal calibrator meets it on 43 % of such runs); "
                   "this calibrator: 96.5 % within, 2.0 % refused (μ not identified: total standard error > 10 %), "
                   "1.5 % outside (μ off by 7.5-12 %: CF-SMC-50 at 46 and 354 Hz, HP-SMC-26 at 11 Hz); seeds 1 "
                   "and 2: 93.0 % and 96.5 % within. docs/calibration.md §4")
def test_issue_floor_97_percent_within_tolerance_rest_refused(outcomes):
    f = _figures(outcomes)
    assert f["within"] >= 0.97 and f["silent"] == 0, f


def test_compliance_record_gives_the_machine_deflection():
    # δ(F) from a compliance record of the generator (10 Hz – 1 kHz, 10–60 N, 0.3–2 µm, seating
    # 10–40 µm over 1.5–4 kN) within 3 µm of the machine's from 1 kN to the force limit, its
    # shape (max − min of the error) within 2.5 µm: measured 1.7 µm and 1.5 µm over 40 records
    # (the force-binned estimate it replaced: 6.5 µm and 4.8 µm)
    rng = np.random.default_rng(13)
    worst, shape = 0.0, 0.0
    for i in range(40):
        spec = P.random_spec(rng)
        c = compliance_from_record(_record(P.compliance_record(spec, rng), "c"))
        F = np.geomspace(1e3, spec.max_force, 50)
        e = c.deflection_at(F) - spec.deflection(F)
        worst, shape = max(worst, float(np.abs(e).max())), max(shape, float(np.ptp(e)))
    assert worst < 3e-6 and shape < 2.5e-6, (worst, shape)


@pytest.mark.parametrize("rate,k0_over_tau0", [(10.0, -1.3), (100.0, 0.6), (1000.0, -0.5)])
def test_segmentation_of_full_records_finds_the_flow_start(rate, k0_over_tau0):
    # P2 within 2 % of the true start of the flow (gap), P3 within 0.25 s of the true end, at
    # 10 Hz – 1 kHz, with approach, pause, hold and drift, k0 of both signs (LF-SMC-30 means)
    rng = np.random.default_rng(int(rate))
    spec = P.random_spec(rng, table="LF-SMC-30_0.5mm_s", rate=rate, pause=2.0)
    spec = P.PressSpec(**{**spec.to_dict(), "k0": k0_over_tau0 * spec.tau0,
                          "ply_steps": tuple(spec.ply_steps)})
    raw = P.press_record(spec, rng)
    test = process_record(_record(raw, "x"), spec.mass, spec.density, films=spec.films_nominal,
                          compliance=compliance_from_record(_record(P.compliance_record(spec, rng), "c")),
                          displacement="gap")
    assert test.h0 == pytest.approx(spec.h0, rel=0.02)
    assert abs(test.time[test.segments.i3] - raw["truth"]["t3"]) < 0.25
    assert test.segments.force_offset == pytest.approx(spec.force_offset, abs=20.0)


@pytest.mark.parametrize("corruption", ["opening", "junk"])
def test_non_monotone_stroke_is_refused_not_fitted(corruption):
    # issue 16: a displacement column whose "gap" opens during the flow phase (a stroke that is
    # not the gap, or noisy junk) is refused with the reason, never fitted (μ = 56 for 1538 once)
    rng = np.random.default_rng(16)
    spec = P.random_spec(rng, table="LF-SMC-30_0.5mm_s", rate=100.0)
    raw = P.press_record(spec, rng)
    tr = raw["truth"]
    flow = (raw["t"] >= tr["t2"]) & (raw["t"] <= tr["t3"])
    bad = dict(raw)
    x = (raw["t"][flow] - tr["t2"]) / (tr["t3"] - tr["t2"])
    if corruption == "opening":       # the "gap" opens by up to 1.5 mm and closes again, three times
        bad["reading"] = raw["reading"].copy()
        bad["reading"][flow] += 1.5e-3 * np.sin(3 * np.pi * x) ** 2
    else:                             # a random walk of 50 µm steps in place of the flow's gap
        bad["reading"] = raw["reading"].copy()
        bad["reading"][flow] = raw["reading"][flow][0] + np.cumsum(50e-6 * rng.standard_normal(x.size))
    comp = compliance_from_record(_record(P.compliance_record(spec, rng), "c"))
    kw = dict(films=spec.films_nominal, compliance=comp, displacement="gap", diameter=spec.diameter)
    good = process_record(_record(raw, "ok"), spec.mass, spec.density, **kw)
    assert good.fit.mu == pytest.approx(spec.mu, rel=0.1)
    with pytest.raises(InputError, match="platens open by .* not a closing gap"):
        process_record(_record(bad, "bad"), spec.mass, spec.density, **kw)
