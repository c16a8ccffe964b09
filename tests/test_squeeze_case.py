"""Case writing for smcSqueezeFoam (no OpenFOAM needed) and bad input of ``smcflow squeeze``."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from smcflow.cli.main import cli
from smcflow.errors import InputError
from smcflow.foam.dictionary import read_foam_dict
from smcflow.foam.squeeze import (FrictionSetup, SqueezeSetup, _initial_alpha, _wedge_block_mesh,
                                  write_squeeze_case)

BASE = dict(mu=1000.0, h0=6e-3, h_end=2e-3, R0=0.05, speed=1e-3)


@pytest.mark.parametrize("bad, word", [
    (dict(mu=-1.0), "mu"), (dict(mu=float("nan")), "mu"), (dict(h_end=7e-3), "h_end"),
    (dict(speed=0.0), "speed"), (dict(R0=-0.05), "R0"), (dict(cells_gap=1), "cells_gap"),
    (dict(platen_radius=0.06), "platen_radius"), (dict(wedge_deg=45.0), "wedge_deg"),
    (dict(platen_radius=0.2, spread=True), "spread"), (dict(geometry="2d"), "geometry"),
])
def test_setup_rejects_bad_values_naming_the_parameter(bad, word):
    with pytest.raises(InputError, match=word):
        SqueezeSetup(**{**BASE, **bad})


def test_friction_setup_checks_and_eps_hash():
    f = FrictionSetup(HK=1e6, phi0=0.47, alpha_r=39.27, C=0.8)
    assert f.eps_hash0 == pytest.approx(0.47 * 39.27 - 1)
    with pytest.raises(InputError, match="HK"):
        FrictionSetup(HK=-1.0, phi0=0.4, alpha_r=30)
    with pytest.raises(InputError, match="alpha_r"):
        FrictionSetup(HK=1.0, phi0=0.4, alpha_r=0)


def test_wedge_mesh_geometry():
    s = SqueezeSetup(**BASE, cells_gap=10, wedge_deg=2.0)
    d = _wedge_block_mesh(s)
    assert len(d["vertices"]) == 6
    assert "(0 1 2 0 3 4 5 3)" in str(d["blocks"][0])
    assert f"({s.n_radial} 1 10)" in str(d["blocks"][0])
    names = d["boundary"][0::2]
    assert names == ["top", "bottom", "outlet", "front", "back", "axis"]


def test_initial_alpha_holds_the_charge_volume_exactly():
    s = SqueezeSetup(**BASE, platen_radius=0.1, cells_gap=6, cells_radial=37)
    a = _initial_alpha(s).reshape(6, 37)
    r = np.linspace(0, 0.1, 38)
    area = np.pi * (r[1:] ** 2 - r[:-1] ** 2)
    assert np.sum(a[0] * area) == pytest.approx(np.pi * 0.05 ** 2, rel=1e-12)
    assert a.min() == 0.0 and a.max() == 1.0
    assert np.all(np.diff(a[0]) <= 0)


def test_written_case_holds_the_setup(tmp_path):
    fr = FrictionSetup(HK=2e6, phi0=0.47, alpha_r=39.27, C=0.5, evolution=True, segregation=True)
    s = SqueezeSetup(**BASE, platen_radius=0.1, friction=fr, density=1800.0)
    case = write_squeeze_case(s, tmp_path / "c")
    tp = read_foam_dict(case / "constant" / "transportProperties")
    assert float(tp["charge"]["nu"]) * float(tp["charge"]["rho"]) == pytest.approx(1000.0)
    sp = read_foam_dict(case / "constant" / "squeezeProperties")
    assert sp["freeSurface"] in (True, "yes", "on", "true")
    fp = read_foam_dict(case / "constant" / "frictionProperties")
    assert fp["frictionModel"] == "evolving" and float(fp["C"]) == 0.5
    assert "[1 -1 -1 0 0 0 0] 2000000.0" in (case / "constant" / "frictionProperties").read_text()
    assert sp["fibres"]["segregation"] in (True, "yes", "on", "true")
    cd = read_foam_dict(case / "system" / "controlDict")
    assert float(cd["endTime"]) == pytest.approx(4.0)
    assert cd["functions"]["forces"]["p"] == "pPlaten"
    assert float(sp["platenMotion"]["speed"]) == pytest.approx(1e-3)
    assert sp["platenMotion"]["type"] == "affine"
    assert "nonuniform" in (case / "0" / "alpha.charge").read_text()
    assert (case / "case.foam").is_file()


def test_newtonian_case_integrates_plain_pressure(tmp_path):
    case = write_squeeze_case(SqueezeSetup(**BASE), tmp_path / "c")
    cd = read_foam_dict(case / "system" / "controlDict")
    assert cd["functions"]["forces"]["p"] == "p"
    assert float(cd["deltaT"]) == pytest.approx(4.0 / 100)


def test_cli_analytic_newtonian_json(tmp_path):
    out = tmp_path / "a.json"
    res = CliRunner().invoke(cli, ["squeeze", "--fidelity", "analytic", "--mu", "1000", "--h0", "6e-3",
                                   "--h-end", "2e-3", "--R0", "0.05", "--speed", "1e-3",
                                   "--json", str(out)], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    d = json.loads(out.read_text())
    g, f = np.asarray(d["gap_m"]), np.asarray(d["force_N"])
    assert f[-1] == pytest.approx(3 * math.pi * 1000 * 0.05 ** 4 * 1e-3 / (2 * 2e-3 ** 3), rel=1e-12)
    assert g[0] == 6e-3


def test_cli_negative_viscosity_is_an_input_error(tmp_path):
    from smcflow.cli.main import main
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", "from smcflow.cli.main import main; main()", "squeeze",
                        "--mu", "-5", "--h0", "6e-3", "--h-end", "2e-3", "--R0", "0.05",
                        "--speed", "1e-3", "--case", str(tmp_path / "c")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "mu" in r.stderr and "Traceback" not in r.stderr
    assert main  # the entry point used above


def test_squeeze_log_reads_the_cuts_column_and_older_logs(tmp_path):
    """squeeze.dat's last column counts the time-step cuts of a step (issue 15); a log of a solver
    built before cut-and-retry (one column fewer) reads with no cuts."""
    from smcflow.foam.squeeze import read_squeeze_log

    d = tmp_path / "postProcessing" / "squeeze" / "0"
    d.mkdir(parents=True)
    row = " ".join(["1"] * 13)
    (d / "squeeze.dat").write_text(f"# header\n0.1 {row} 2\n0.2 {row}\n")
    log = read_squeeze_log(tmp_path)
    assert log["time"].tolist() == [0.1, 0.2] and log["cuts"].tolist() == [2.0, 0.0]
    assert log["residual"].tolist() == [1.0, 1.0]
