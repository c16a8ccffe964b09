"""Sizes are checked before work starts for a scene run from Python as from the CLI (issue 16):
run_scene and run_ensemble call smcflow.scenes.scene_size.check_scene_size themselves."""
from __future__ import annotations

import pytest

from conftest import disc_scene
from smcflow.errors import InputError
from smcflow.scenes import load_scene, run_scene
from smcflow.scenes.ensemble import run_ensemble

FINE = '\n[fidelity]\nlevel = "hele-shaw"\n\n[numerics]\ncell_size = 2e-5\n'


def _scene(tmp_path, tail):
    p = tmp_path / "s.toml"
    p.write_text(disc_scene(tail=tail))
    return load_scene(p)


def test_run_scene_refuses_a_mesh_beyond_the_machine_before_writing_anything(tmp_path):
    scene = _scene(tmp_path, FINE)
    out = tmp_path / "out"
    with pytest.raises(InputError, match=r"a plane mesh of .* cells .* needs about .* --allow-large "
                                         r"\(allow_large=True from Python\)"):
        run_scene(scene, out, progress=False)
    assert not out.exists()


def test_run_ensemble_refuses_too_many_realizations_before_starting_workers(tmp_path):
    scene = _scene(tmp_path, "\n[ensemble]\nrealizations = 100000000\n")
    out = tmp_path / "ens"
    with pytest.raises(InputError, match=r"\[ensemble\] realizations = 100000000 needs about"):
        run_ensemble(scene, out, progress=False, scheduler="tcp://127.0.0.1:9")   # never reached
    assert not out.exists()


def test_the_cli_refusal_is_the_python_one(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from smcflow.cli.run import command

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(disc_scene(tail=FINE))
    r = CliRunner().invoke(command, ["s.toml", "--out", "out", "--quiet"])
    # the command's InputError (the main group prints it as one error: line), before any folder is made
    assert isinstance(r.exception, InputError) and "needs about" in str(r.exception)
    assert not (tmp_path / "out").exists()
    with pytest.raises(InputError) as e:
        run_scene(load_scene(tmp_path / "s.toml"), tmp_path / "out", progress=False)
    assert str(e.value) == str(r.exception)


def test_the_refusal_says_how_to_make_the_job_smaller_once():
    from smcflow.job_size import check_plane_cells

    with pytest.raises(InputError) as e:
        check_plane_cells(0.02, 5e-3, False, runs=10 ** 6)        # 800 cells, a million runs: 23 days
    msg = str(e.value)
    assert "; use a larger cell size or fewer realizations, or pass --allow-large" in msg
    assert "make it smaller" not in msg
    with pytest.raises(InputError) as e:
        check_plane_cells(0.02, 2e-5, False)                      # 5e7 cells: 150 GB
    assert "; use a larger cell size, or pass --allow-large" in str(e.value)
