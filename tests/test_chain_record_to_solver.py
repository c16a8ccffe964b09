"""The whole chain as a user runs it: press record → ``smcflow calibrate`` → material card →
``smcflow run`` (smcHeleShawFoam, OpenFOAM) along the record's own gap history → the same record.

The record is a full realistic one from :mod:`smcflow.calibration.press_records` (a fast approach
from 150 mm, deceleration, compaction of the plies, a closing speed that sags towards the end, a
hold, a nonlinear machine compliance with a seating term, films, force noise and drift), written
in an instrument layout and read back by the real reader; its machine's compliance record goes
with it, as a user would measure it. The drawn cases (seeded) cover both signs of k0. The shipped
record of the issue's own example (LF-SMC-30 specimen 30, the README's calibrate command) too.

1. ``smcflow calibrate REC --compliance C --films … --mass … --density … --diameter …
   --open-position … <bundle geometry> --json fit.json --check`` fits the record and writes, in
   ``fit_check/``, the round trip ``NAME_check.csv`` (flow phase: time, measured gap, closing speed,
   force recorded, smoothed, fitted and re-simulated in closed form), the card of the record's own
   fit ``NAME_card.toml`` and ``NAME_scene.toml``: the charge of the fitted h0 and R0 centred on
   disc platens larger than its final radius, closing along the record's own (gap, speed) history
   to the last gap of its flow phase, ``level = "hele-shaw"``, no segregation (the calibration
   assumes none, (4.9)), default numerics (:mod:`smcflow.scenes.record_scene`).
2. ``smcflow run fit_check/NAME_scene.toml`` → ``force.csv``; the solver's force, interpolated to
   the record's gaps, is compared with the record (smoothed over 0.5 s: the white force noise is
   not a model error).

Floor (issue 13: "every record, calibrated and re-simulated, is reproduced within 5 % over its flow
phase"), here at the field level: max |F_solver / F_record − 1| ≤ 5 % over the flow phase; and the
solver agrees with the card's closed form along the same history within 1 %.
"""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smcflow.calibration import press_records as P
from smcflow.calibration.synthetic import SERIES


CLI = [sys.executable, "-m", "smcflow.cli.main"]
#: (seed, table, k0/τ0#): a record with k0 > 0 (friction falls as the network relaxes) and one with
#: k0 < −τ0# (the network compacts and the friction grows)
CASES = [(11, "LF-SMC-30_0.5mm_s", 0.5), (12, "CF-SMC-50_1mm_s", -1.2)]


def _run(args, cwd):
    r = subprocess.run(CLI + args, cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, f"smcflow {' '.join(args)}\n{r.stdout}\n{r.stderr}"
    return r


def _csv(path: Path) -> dict[str, np.ndarray]:
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(x[k]) for x in rows]) for k in rows[0]}


def _chain(folder: Path, calibrate_args: list[str], label: str) -> tuple[float, float]:
    """calibrate --check → the record's card, check file and scene → smcflow run that scene;
    returns max |F_solver/F_record − 1| and max |F_solver/F_closed form − 1| over the flow phase."""
    _run(["calibrate", *calibrate_args, "--json", "fit.json", "--check", "--quiet"], folder)
    fit = json.loads((folder / "fit.json").read_text())
    (t,) = fit["samples"]
    checks = sorted((folder / "fit_check").glob("*_check.csv"))
    scenes = sorted((folder / "fit_check").glob("*_scene.toml"))
    assert len(checks) == 1 and len(scenes) == 1
    rt = _csv(checks[0])
    gap = rt["gap_m"]
    assert gap[0] == pytest.approx(t["h0"], rel=1e-2)      # the fitted h0 vs the first gap of P2-P3

    # the field-level simulation of the scene --check wrote, compared with the record
    _run(["run", str(scenes[0].relative_to(folder)), "--out", "res", "--quiet"], folder)
    sim = _csv(folder / "res" / "force.csv")
    hs, Fs = sim["gap_m"][::-1], sim["force_N"][::-1]
    assert hs[0] == pytest.approx(gap[-1], rel=1e-6)
    inside = (gap <= hs[-1]) & (gap >= hs[0])
    assert inside.mean() > 0.98
    F_solver = np.interp(gap[inside], hs, Fs)
    err_record = float(np.abs(F_solver / rt["force_record_smooth_N"][inside] - 1).max())
    err_closed = float(np.abs(F_solver / rt["force_simulation_N"][inside] - 1).max())
    print(f"\n{label}, h {t['h0'] * 1e3:.3f} -> {hs[0] * 1e3:.3f} mm: hele-shaw solver vs record max "
          f"{100 * err_record:.2f} %, vs the card's closed form {100 * err_closed:.2f} %; calibration "
          f"check (closed form vs record) {100 * fit['check'][0]['max_error']:.2f} %")
    return err_record, err_closed


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
@pytest.mark.parametrize("seed, table, ratio", CASES)
def test_full_press_record_card_solver_reproduces_the_record(tmp_path, seed, table, ratio):
    rng = np.random.default_rng(seed)
    spec = P.random_spec(rng, table=table, layout="bluehill3")
    spec = P.random_spec(np.random.default_rng(seed), table=table, layout="bluehill3",
                         k0=ratio * spec.tau0)
    rec, comp, _ = P.write_press_record(spec, rng, tmp_path, "press")
    s = SERIES[table]
    # as a user would: the files, the machine's compliance record, the nominal films, the charge
    args = [str(rec), "--compliance", str(comp), "--films", f"{spec.films_nominal * 1e3!r}mm",
            "--mass", f"{spec.mass * 1e3!r}g", "--density", repr(spec.density),
            "--diameter", f"{spec.diameter * 1e3!r}mm", "--open-position", f"{spec.open_position * 1e3!r}mm",
            "--fiber-length", repr(s.fiber_length), "--bundle-width", repr(s.bundle_width),
            "--bundle-thickness", repr(s.bundle_thickness), "--fiber-fraction", repr(s.fiber_fraction)]
    label = f"{table} k0/tau0# = {spec.k0 / spec.tau0:+.2f}, {spec.rate:.0f} Hz"
    err_record, err_closed = _chain(tmp_path, args, label)
    assert err_record <= 0.05
    assert err_closed <= 0.01


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_shipped_record_card_solver_reproduces_the_record(tmp_path):
    """The issue's own example: LF-SMC-30 specimen 30, with the README's calibrate command."""
    args = ["smcflow:records/LF-SMC-30_0.5mm_s/30.csv", "--samples", "smcflow:records/samples.csv",
            "--films", "0.1mm", "--open-position", "150mm",
            "--compliance", "smcflow:records/LF-SMC-30_0.5mm_s/compliance.csv",
            "--fiber-length", "50mm", "--bundle-width", "1mm", "--bundle-thickness", "0.1mm",
            "--fiber-fraction", "0.3"]
    err_record, err_closed = _chain(tmp_path, args, "shipped LF-SMC-30 specimen 30")
    assert err_record <= 0.05
    assert err_closed <= 0.01
