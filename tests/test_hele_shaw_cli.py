"""``smcflow mould``: a TOML scene run end to end through the real command, and clear refusals."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

SCENE = """
[mould]
shape = "polygon"
vertices = [[0, 0], [0.2, 0], [0.2, 0.1], [0.1, 0.15], [0, 0.1]]

[[charge]]
shape = "disc"
center = [0.06, 0.05]
radius = 0.03
plies = 2
ply_thickness = 2e-3

[[charge]]
shape = "rectangle"
origin = [0.12, 0.0]
width = 0.04
height = 0.1
plies = 3
ply_thickness = "2mm"

[press]
final_gap = 3e-3
speed_profile = [[6e-3, 1e-3], [3e-3, 3e-3]]   # (gap m, speed m/s)

[material]
card = "smcflow:LF-SMC-30"

[fidelity]
level = "resolved"          # mould runs the hele-shaw level whatever the scene's level

[numerics]
cell_size = 5e-3
"""

# the layout mould files had before the one scene format
OLD_LAYOUT = """
[mould]
length = 0.2
width = 0.1

[[charge]]
x0 = 0.0
y0 = 0.0
length = 0.05
width = 0.1
plies = 3

[press]
final_gap = 3e-3
speed_profile = [[0, 1e-3], [1, 3e-3]]

[run]
cell_size = 5e-3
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
    assert p.returncode == 2 and "line 18: [charge][1] plys: unknown key (did you mean 'plies'?)" in p.stderr
    assert "Traceback" not in p.stderr
    (tmp_path / "outside.toml").write_text(textwrap.dedent(SCENE).replace("center = [0.06, 0.05]",
                                                                          "center = [0.6, 0.05]"))
    p = _smcflow("mould", "--scene", "outside.toml", "--out", "o2", cwd=tmp_path)
    assert p.returncode == 2 and "outside the mould" in p.stderr
    (tmp_path / "old.toml").write_text(textwrap.dedent(OLD_LAYOUT))
    p = _smcflow("mould", "--scene", "old.toml", "--out", "o4", cwd=tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    err = p.stderr
    assert "old layout" in err and "docs/scenes.md" in err
    for said in ("[run] is gone", "origin = [x0, y0]", "(gap m, speed m/s)"):
        assert said in err, err
    assert not (tmp_path / "o4").exists() or not any((tmp_path / "o4").iterdir())
    p = _smcflow("mould", "--final-gap", "7mm", "--out", "o3", cwd=tmp_path)
    assert p.returncode == 2 and "never squeezes" in p.stderr
    p = _smcflow("mould", "--final-gap", "7", "--out", "o3", cwd=tmp_path)     # the unit rule: 7 m
    assert p.returncode == 2 and "7 looks like millimetres: write 0.007 or 7mm" in p.stderr


def test_mould_scene_is_the_run_scene_at_the_hele_shaw_level(tmp_path):
    """``mould --scene`` reads the scene format of ``smcflow run`` and builds what its hele-shaw level
    builds: the same outlines, plies, gap-indexed speed profile and card."""
    from smcflow.cli.mould import scene_file_mould
    from smcflow.scenes._hele_shaw import mould_scene
    from smcflow.scenes.material import resolve_material
    from smcflow.scenes.scene import load_scene

    f = tmp_path / "scene.toml"
    f.write_text(textwrap.dedent(SCENE))
    ms = scene_file_mould(f, stop_time=0.5)
    scene = load_scene(f)
    ref = mould_scene(scene, resolve_material(scene.material, log=lambda m: None).card)
    assert ms.stop_time == 0.5 and ref.stop_time is None
    assert ms.mould.area == pytest.approx(ref.mould.area) == pytest.approx(0.2 * 0.1 + 0.5 * 0.2 * 0.05)
    assert [c.plies for c in ms.charges] == [2, 3]
    assert ms.press.start_gap == pytest.approx(6e-3) and ms.press.final_gap == pytest.approx(3e-3)
    # (gap, speed) pairs: 1 mm/s at the 6 mm start, 3 mm/s at the 3 mm end
    g, t = ms.press.gaps, ms.press.times
    v = -(g[1] - g[0]) / (t[1] - t[0]), -(g[-1] - g[-2]) / (t[-1] - t[-2])
    assert v[0] == pytest.approx(1e-3, rel=0.02) and v[1] == pytest.approx(3e-3, rel=0.02)
    assert ms.material.mu == ref.material.mu and ms.cell_size == 5e-3
