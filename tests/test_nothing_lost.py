"""Nothing lost (issue 16): smcflow never deletes or overwrites what it did not write, a resumed run is
the same scene, every interruption point resumes, one run per results folder, no orphaned child."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from smcflow.errors import InputError
from smcflow.scenes import run_scene

from conftest import disc_scene, hele_shaw_scene, process_alive

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
ANALYTIC_NO_FILES = '\n[fidelity]\nlevel = "analytic"\n\n[outputs]\nvtk = false\nplots = false\n'


def _scene(folder: Path, speed="1e-3", card="smcflow:LF-SMC-30", name="scene.toml") -> Path:
    p = folder / name
    p.write_text(disc_scene(press=f"speed = {speed}", card=card, tail=ANALYTIC_NO_FILES))
    return p


def _smcflow(*args, cwd):
    return subprocess.run([sys.executable, "-m", "smcflow.cli.main", *map(str, args)], cwd=cwd, env=ENV,
                          capture_output=True, text=True, timeout=300)


def test_resume_refuses_another_scene(tmp_path):
    out = tmp_path / "run"
    run_scene(_scene(tmp_path), out, progress=False)
    state = json.loads((out / "state.json").read_text())
    state["status"] = "interrupted"                       # as if stopped before the end
    (out / "state.json").write_text(json.dumps(state))
    edited = _scene(tmp_path, speed="2e-3", name="edited.toml")
    with pytest.raises(InputError, match="holds a run of another scene"):
        run_scene(edited, out, progress=False, resume=True)
    with pytest.raises(InputError, match="another scene"):
        run_scene(edited, out, progress=False, post_only=True)
    # a comment does not make another scene
    same = tmp_path / "commented.toml"
    same.write_text("# a comment\n" + _scene(tmp_path).read_text())
    assert run_scene(same, out, progress=False, resume=True)["max_force_N"] > 0


def test_out_dot_keeps_the_users_own_files(tmp_path):
    from smcflow.scenes.scene import shipped_data

    card_text = "# my own card, with my comments\n" + shipped_data("smcflow:LF-SMC-30").read_text()
    (tmp_path / "material.toml").write_text(card_text)
    _scene(tmp_path, card="material.toml")
    p = _smcflow("run", "scene.toml", "--out", ".", "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "material.toml").read_text() == card_text        # read, never rewritten
    assert (tmp_path / "summary.json").is_file()
    # a file of the user's with a name smcflow writes, in a folder of no earlier run: refused, untouched
    other = tmp_path / "other"
    other.mkdir()
    (other / "force.csv").write_text("my measurements\n")
    p = _smcflow("run", tmp_path / "scene.toml", "--out", other, cwd=tmp_path)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert [ln for ln in p.stderr.splitlines() if ln.startswith("error:")] == [p.stderr.splitlines()[0]]
    assert "force.csv: exists and was not written by smcflow" in p.stderr
    assert (other / "force.csv").read_text() == "my measurements\n" and sorted(os.listdir(other)) == ["force.csv"]


def test_one_run_per_results_folder(tmp_path):
    from smcflow.foam.runner import folder_lock

    out = tmp_path / "run"
    with folder_lock(out):
        p = _smcflow("run", _scene(tmp_path), "--out", out, cwd=tmp_path)
        assert p.returncode == 2 and "in use by another smcflow run (pid" in p.stderr
        with pytest.raises(InputError, match="in use by another smcflow run"):
            with folder_lock(out):
                pass
    with folder_lock(out):                                 # released with its holder
        pass


def test_squeeze_never_deletes_a_folder_it_did_not_write(tmp_path):
    case = tmp_path / "mine"
    case.mkdir()
    (case / "notes.txt").write_text("keep me")
    args = ("squeeze", "--mu", "1000", "--h0", "6mm", "--h-end", "2mm", "--R0", "50mm", "--speed", "1mm/s")
    p = _smcflow(*args, "--case", case, cwd=tmp_path)
    assert p.returncode == 2 and "holds files smcflow did not write (notes.txt" in p.stderr
    assert sorted(os.listdir(case)) == ["notes.txt"]
    p = _smcflow(*args, cwd=tmp_path)                      # no default ./squeeze_case any more
    assert p.returncode == 2 and "give --out DIR" in p.stderr and os.listdir(tmp_path) == ["mine"]


def test_squeeze_clears_only_what_it_wrote(tmp_path):
    """A second squeeze into a marked case deletes the time folders, constant, system, logs, ...
    and nothing else; a user's file in the case stops it before anything is deleted."""
    from smcflow.foam.squeeze import CASE_MARK, clear_case

    case = tmp_path / "case"
    for d in ("0", "0.25", "1e-05", "constant/polyMesh", "system", "processor1/0", "postProcessing/forces", "VTK"):
        (case / d).mkdir(parents=True)
    for f in (CASE_MARK, "log.blockMesh", "log.smcSqueezeFoam", "case.foam", "constant/polyMesh/points"):
        (case / f).write_text("smcflow's\n")
    (case / "my_notes.txt").write_text("keep me")
    (case / "mine").mkdir()
    before = sorted(str(p.relative_to(case)) for p in case.rglob("*"))
    with pytest.raises(InputError, match=r"holds files smcflow did not write \(mine, my_notes.txt\)"):
        clear_case(case)
    assert sorted(str(p.relative_to(case)) for p in case.rglob("*")) == before      # nothing deleted
    (case / "my_notes.txt").unlink()
    (case / "mine").rmdir()
    clear_case(case)
    assert case.is_dir() and not any(case.iterdir())


CHILD = """
import subprocess, sys, time
from smcflow.children import die_with_parent
p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], preexec_fn=die_with_parent(),
                     start_new_session=True)
print(p.pid, flush=True)
time.sleep(120)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux only")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_children_die_with_their_parent(sig):
    parent = subprocess.Popen([sys.executable, "-c", CHILD], env=ENV, stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    assert process_alive(child)
    parent.send_signal(sig)
    parent.wait(10)
    t0 = time.time()
    while process_alive(child) and time.time() - t0 < 10:
        time.sleep(0.05)
    assert not process_alive(child), "the child outlived its parent"


HS_SCENE = hele_shaw_scene(cell_size="5e-3", write_interval="0.1")
# (many write times, so that foamToVTK lasts long enough to be interrupted)


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_ctrl_c_in_foam_to_vtk_resumes_and_keeps_the_history(tmp_path):
    """Interrupted after the solver, while foamToVTK converts: --resume (twice) post-processes again,
    never reruns the solver and never replaces the force history with an empty one."""
    p = tmp_path / "hs.toml"
    p.write_text(HS_SCENE)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "smcflow.cli.main", "run", str(p), "--out", str(out), "--quiet"],
                            env=ENV, stderr=subprocess.PIPE, text=True)
    log = out / "hele-shaw" / "case" / "log.foamToVTK"
    t0 = time.time()
    while not log.is_file() and proc.poll() is None and time.time() - t0 < 300:
        time.sleep(0.005)
    if proc.poll() is not None:
        pytest.fail("the run ended before foamToVTK started")
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130 and "Traceback" not in err and "--resume" in err
    assert json.loads((out / "state.json").read_text())["status"] == "interrupted"
    hist = out / "hele-shaw" / "case" / "postProcessing" / "heleShaw" / "history.dat"
    rows = len(hist.read_text().splitlines())
    for _ in range(2):
        s = run_scene(p, out, progress=False, resume=True)
        assert len(hist.read_text().splitlines()) == rows
    assert "the solver had reached the end time" in (out / "run.log").read_text()
    ref = run_scene(p, tmp_path / "ref", progress=False)
    assert s["max_force_N"] == pytest.approx(ref["max_force_N"], rel=1e-9)


def test_vtk_writers_mark_their_files_and_never_replace_a_users(tmp_path):
    """Both VTK writers (the stack's reconstruction, pyvista; the compacted stack, meshio) put
    smcflow's mark in the file, create its folders, replace their own file and refuse the user's,
    which stays as it was; the marked files open in VTK's own readers (pyvista)."""
    import pyvista as pv

    from smcflow.compaction import BeamModel, compact
    from smcflow.compaction.vtk import write_vtk as write_compacted
    from smcflow.mesostructure import generate_stack
    from smcflow.mesostructure import write_vtk as write_stack
    from smcflow.ownership import written_by_smcflow

    s = generate_stack(60, 10e-3, 1e-3, 0.1e-3, 15e-3, seed=0)
    final = compact(s, BeamModel("shear", 1e9), 0.2).final
    writers = {"a/s.vtu": lambda p: write_stack(s, p), "a/s.vtp": lambda p: write_stack(s, p),
               "b/c.vtu": lambda p: write_compacted(p, s, final), "b/c.vtk": lambda p: write_compacted(p, s, final)}
    for name, write in writers.items():
        p = tmp_path / name
        for _ in range(2):                                   # the second call replaces smcflow's own file
            assert write(p) == p and written_by_smcflow(p)
        grid = pv.read(p)
        assert grid.n_points > 0 and grid.n_cells > 0
        user = p.with_name("user" + p.suffix)
        user.write_text("the user's own file\n")
        with pytest.raises(InputError, match=r"was not written by smcflow \((its title line|it has no) .*"
                                             r"move it, or give another file name"):
            write(user)
        assert user.read_text() == "the user's own file\n"
    assert sorted(x.name for x in (tmp_path / "b").iterdir()) == ["c.vtk", "c.vtu", "user.vtk", "user.vtu"]
    # replacing its own file keeps that file's permissions, and through a link replaces the file linked to
    own = tmp_path / "b" / "c.vtu"
    own.chmod(0o640)
    link = tmp_path / "link.vtu"
    link.symlink_to(own)
    assert write_compacted(link, s, final) == link and link.is_symlink() and written_by_smcflow(own)
    assert own.stat().st_mode & 0o777 == 0o640


def test_a_refusal_names_the_mark_the_file_lacks_and_the_way_out(tmp_path):
    from smcflow.ownership import refuse_foreign

    table = tmp_path / "30_check.csv"
    table.write_text("time_s,gap_m\n0,1\n")
    with pytest.raises(InputError, match=r"30_check.csv: exists and was not written by smcflow \(calibrate --check "
                                         r"writes this file\) \(its first line is not 'a,b'\); .*give another --out"):
        refuse_foreign(table, "calibrate --check", header="a,b")
    card = tmp_path / "card.toml"
    card.write_text("[material]\n")
    with pytest.raises(InputError, match=r"\(its first line is neither .*move it, or give another file name$"):
        refuse_foreign(card, fix="give another file name")
    with pytest.raises(InputError, match=r": is a folder; move it, or give another --out folder$"):
        refuse_foreign(tmp_path)
    for own in (tmp_path / "absent.toml", tmp_path / "own.csv"):
        if own.suffix == ".csv":
            own.write_text("a,b\n1,2\n")
        refuse_foreign(own, header="a,b" if own.suffix == ".csv" else None)     # absent, or its own: no error
    assert table.read_text() == "time_s,gap_m\n0,1\n" and card.read_text() == "[material]\n"
