"""Newtonian radial squeeze (issue 2): smcSqueezeFoam against Stefan's law.

The charge fills platens of radius R = 50 mm (R constant, no interface); μ = 1000 Pa·s, the
top platen closes at 1 mm/s from 6 mm to 2 mm. Reference: Stefan's law
F = 3πμR⁴(−ḣ)/(2h³) (thesis Eq. (4.30)), from ``smcflow.rheology.squeeze_stress``.

Tolerances (stated, measured values in brackets on the development machine):
* the issue's command, default mesh (20 cells across the gap): |F/F_Stefan − 1| ≤ 2 % over
  the whole stroke where R/h ≥ 10 [0.95 %];
* mesh refinement 8 → 16 → 32 cells across the gap: the error falls at every gap, and the
  observed order of the force p = log2(|F8 − F16| / |F16 − F32|) is ≥ 1.8 [≈ 2.7];
* 2 MPI ranks reproduce the serial force within 0.5 % [2e-7].
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from smcflow.cli.main import cli
from smcflow.foam.squeeze import SqueezeSetup, run_squeeze
from smcflow.rheology import squeeze_force_at_gaps

STEFAN = dict(mu=1000.0, h0=6e-3, h_end=2e-3, R0=0.05, speed=1e-3)

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])


def _stefan(gap):
    return squeeze_force_at_gaps(gap, mu=STEFAN["mu"], h0=STEFAN["h0"], R0=STEFAN["R0"],
                                 speed=STEFAN["speed"], fill=True)


def test_stefan_law_closed_form_is_eq_4_30():
    """The reference itself: F = 3πμR⁴v/(2h³) at one gap, to round-off."""
    h = 3e-3
    expected = 3 * math.pi * 1000.0 * 0.05 ** 4 * 1e-3 / (2 * h ** 3)
    assert _stefan(np.array([h]))[0] == pytest.approx(expected, rel=1e-12)


def test_issue_command_within_2_percent_of_stefan(tmp_path):
    out = tmp_path / "out.json"
    res = CliRunner().invoke(cli, [
        "squeeze", "--fidelity", "resolved", "--mu", "1000", "--h0", "6e-3", "--h-end", "2e-3",
        "--R0", "0.05", "--speed", "1e-3", "--json", str(out), "--plot", str(tmp_path / "f.png"),
        "--case", str(tmp_path / "case"), "--quiet"], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    d = json.loads(out.read_text())
    gap, force = np.asarray(d["gap_m"]), np.asarray(d["force_N"])
    assert len(gap) == len(force) >= 20
    assert gap[0] < 6e-3 and gap[-1] == pytest.approx(2e-3, rel=1e-9)
    sel = STEFAN["R0"] / gap >= 10
    assert sel.sum() >= 10
    dev = force[sel] / _stefan(gap[sel]) - 1.0
    assert np.max(np.abs(dev)) <= 0.02, dev
    assert (tmp_path / "f.png").stat().st_size > 0
    assert (tmp_path / "case" / "case.foam").is_file()


def test_mesh_convergence_is_second_order_towards_stefan_within_lubrication_error(tmp_path):
    # Second order in space (8, 16, 32 cells across the gap, the same time steps), and the
    # mesh-converged (Richardson) force differs from Stefan's law only by the lubrication
    # approximation's own error, O((h/R)²): measured 1.29 % at R/h = 10 and 0.17 % at R/h = 25,
    # i.e. ≈ 1.3 (h/R)². (Before every step was converged to its tolerance, an under-converged
    # 32-cell run sat closer to Stefan's law by cancellation; the error against the lubrication
    # law does not vanish under refinement and is not expected to.)
    forces = {}
    for n in (8, 16, 32):
        s = SqueezeSetup(**STEFAN, cells_gap=n, steps=8)
        r = run_squeeze(s, tmp_path / f"n{n}", progress=False)
        forces[n] = r.force
        gap = r.gap
    sel = STEFAN["R0"] / gap >= 10
    order = np.log2(np.abs(forces[8] - forces[16]) / np.abs(forces[16] - forces[32]))
    assert np.all(order[sel] >= 1.8), order
    converged = forces[32] + (forces[32] - forces[16]) / 3.0
    dev = np.abs(converged[sel] / _stefan(gap[sel]) - 1.0)
    bound = 1.5 * (gap[sel] / STEFAN["R0"]) ** 2
    assert np.all(dev <= bound), (dev, bound)
    assert dev[-1] < 0.3 * dev[0]          # the deviation falls as the charge gets thinner


def test_two_mpi_ranks_match_serial(tmp_path):
    s = SqueezeSetup(**STEFAN, cells_gap=8, steps=6)
    serial = run_squeeze(s, tmp_path / "serial", progress=False)
    par = run_squeeze(s, tmp_path / "par", parallel=2, progress=False)
    assert len(par.force) == len(serial.force) == 6
    np.testing.assert_allclose(par.time, serial.time, rtol=1e-9)
    assert np.max(np.abs(par.force / serial.force - 1.0)) <= 0.005
    assert (tmp_path / "par" / "processor1").is_dir()
