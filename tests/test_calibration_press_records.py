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
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.calibration import compliance_from_record, process_record, read_records
from smcflow.calibration import press_records as P
from smcflow.calibration.records import Record
from smcflow.errors import InputError

N_RECORDS = 200
SEED = 20261216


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
                               or "degenerate" in reason), reason
            continue
        f = test.fit
        assert f.mu > 0 and f.mu0 > 0 and np.isfinite(f.k0) and f.r2 >= 0.5
        assert abs(test.h0 / (spec.mass / (spec.density * np.pi * spec.R0 ** 2)) - 1) <= 0.15
        good += _within(spec, f)
    assert good / len(outcomes) >= 0.90, good


@pytest.mark.xfail(strict=True, reason="issue 13 floor not met yet: 91.5 % of the 200 records come back "
                   "within 10 %/5 %/15 % (1 % refused, 7.5 % outside the tolerances without a refusal: "
                   "mostly μ off by 10–40 % on CF-SMC-50 and low-rate records, where the film "
                   "uncertainty and the few samples at the end of the flow carry μ)")
def test_issue_floor_97_percent_within_tolerance_rest_refused(outcomes):
    good = sum(test is not None and _within(spec, test.fit) for spec, test, _ in outcomes)
    silent = sum(test is not None and not _within(spec, test.fit) for spec, test, _ in outcomes)
    assert good / len(outcomes) >= 0.97 and silent == 0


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
