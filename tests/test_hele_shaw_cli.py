"""``smcflow mould``: a TOML scene run end to end through the real command, and clear refusals."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

SCENE = """
[mould]
vertices = [[0, 0], [0.2, 0], [0.2, 0.1], [0.1, 0.15], [0, 0.1]]

[[charge]]
centre = [0.06, 0.05]
radius = 0.03
plies = 2

[[charge]]
x0 = 0.12
y0 = 0.0
length = 0.04
width = 0.1
plies = 3

[press]
final_gap = 3e-3
speed_profile = [[0, 1e-3], [1, 3e-3]]

[run]
cell_size = 5e-3
writes = 3
"""


def _smcflow(*args, cwd):
    return subprocess.run([sys.executable, "-m", "smcflow.cli.main", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_mould_command_runs_a_toml_scene(tmp_path):
    (tmp_path / "scene.toml").write_text(textwrap.dedent(SCENE))
    p = _smcflow("mould", "--scene", "scene.toml", "--out", "out", "--no-progress", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    for key in ("flow_length_m", "charge_volume_m3", "final_gap_m", "mould_width_m", "charge_volume_error",
                "seconds"):
        assert key in s
    # a disc of 2 x 2 mm plies and a 0.04 x 0.1 m strip of 3 plies: V = π 0.03² 4e-3 + 0.004 · 6e-3
    assert s["charge_volume_m3"] == pytest.approx(3.14159265 * 0.03**2 * 4e-3 + 0.004 * 6e-3, rel=1e-4)
    assert abs(s["charge_volume_error"]) < 1e-6
    assert s["final_gap_m"] == pytest.approx(3e-3)
    for f in ("force.csv", "fill_pattern.png", "maps.png", "force.png"):
        assert (tmp_path / "out" / f).is_file()
    assert (tmp_path / "out" / "case" / "case.foam").is_file()


def test_mould_command_refuses_bad_scenes(tmp_path):
    (tmp_path / "typo.toml").write_text(textwrap.dedent(SCENE).replace("plies = 3", "plys = 3"))
    p = _smcflow("mould", "--scene", "typo.toml", "--out", "o1", cwd=tmp_path)
    assert p.returncode == 2 and "unknown key 'plys'" in p.stderr and "Traceback" not in p.stderr
    (tmp_path / "outside.toml").write_text(textwrap.dedent(SCENE).replace("centre = [0.06, 0.05]",
                                                                          "centre = [0.6, 0.05]"))
    p = _smcflow("mould", "--scene", "outside.toml", "--out", "o2", cwd=tmp_path)
    assert p.returncode == 2 and "outside the mould" in p.stderr
    p = _smcflow("mould", "--final-gap", "7mm", "--out", "o3", cwd=tmp_path)
    assert p.returncode == 2 and "never squeezes" in p.stderr
    p = _smcflow("mould", "--final-gap", "7", "--out", "o3", cwd=tmp_path)     # the unit rule: 7 m
    assert p.returncode == 2 and "7 looks like millimetres: write 0.007 or 7mm" in p.stderr
