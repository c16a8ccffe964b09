"""One CLI convention and no traceback for ordinary mistakes (issue 16).

A matrix of bad inputs and faults runs through the real entry point (a subprocess each) and every
case must end with a non-zero exit, exactly one ``error:`` line, no ``Traceback``, nothing changed
outside ``--out``, and no child process left behind.
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import disc_scene

ROOT = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
RECORD = ROOT / "smcflow" / "data" / "records" / "formats" / "35_bluehill3.csv"
SQ = ("squeeze", "--mu", "1000", "--h0", "6e-3", "--h-end", "2e-3", "--R0", "0.05", "--speed", "1e-3")


def _smcflow(*args, cwd, timeout=300):
    return subprocess.run([sys.executable, "-m", "smcflow.cli.main", *map(str, args)], cwd=cwd, env=ENV,
                          capture_output=True, text=True, timeout=timeout)


def _snapshot(folder: Path, skip: Path | None) -> dict:
    out = {}
    for p in sorted(folder.rglob("*")):
        if skip is not None and (p == skip or skip in p.parents):
            continue
        out[str(p.relative_to(folder))] = (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() and
                                            not p.is_symlink() else "dir")
    return out


def _processes_under(folder: Path) -> list[str]:
    """Processes whose command line or working folder lies under ``folder``."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit() or int(d.name) == os.getpid():
            continue
        try:
            cmd = (d / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            cwd = os.readlink(d / "cwd")
        except OSError:
            continue
        if str(folder) in cmd or cwd.startswith(str(folder)):
            found.append(f"{d.name}: {cmd[:120]}")
    return found


def _setup(tmp: Path) -> None:
    (tmp / "afile").write_text("a file, not a folder\n")
    (tmp / "notes.txt").write_text("the user's own notes\n")
    (tmp / "mine").mkdir()
    (tmp / "mine" / "keep.txt").write_text("keep me\n")
    (tmp / "mydata").mkdir()
    (tmp / "mydata" / "summary.json").write_text('{"mine": "the user summary"}\n')
    (tmp / "mydata" / "force.png").write_bytes(b"the user's plot")
    marked = tmp / "o1" / "case"                      # a case of an earlier squeeze, with a user's file added
    for d in ("0", "0.5", "constant", "system", "processor0"):
        (marked / d).mkdir(parents=True)
    (marked / ".smcflow-squeeze-case").write_text("written by smcflow squeeze\n")
    (marked / "log.smcSqueezeFoam").write_text("solver log\n")
    (marked / "my_notes.txt").write_text("the user's notes, put in the case\n")
    (tmp / "old.csv").write_text("t,x,f\n0,0,0\n")
    (tmp / "latin1.toml").write_bytes(disc_scene().encode() + "# caf\xe9\n".encode("latin-1"))
    (tmp / "string_profile.toml").write_text(disc_scene(press='speed_profile = [[6e-3, "fast"], [2e-3, 1e-3]]'))
    (tmp / "huge_ensemble.toml").write_text(disc_scene(tail="\n[ensemble]\nrealizations = 100000000\n"))
    (tmp / "huge_ensemble_float.toml").write_text(disc_scene(tail="\n[ensemble]\nrealizations = 1e8\n"))
    (tmp / "mm_scene.toml").write_text(disc_scene(charge_radius="50"))
    (tmp / "fine_mesh.toml").write_text(disc_scene(
        tail='\n[fidelity]\nlevel = "hele-shaw"\n\n[numerics]\ncell_size = 2e-6\n'))
    from smcflow.scenes.scene import shipped_data
    (tmp / "hand_card.toml").write_text("# my own card, with my comments\n" + shipped_data("smcflow:LF-SMC-30")
                                        .read_text())
    (tmp / "user.json").write_text('{"mine": "the user\'s own JSON"}\n')
    (tmp / "mine.vtu").write_text("<?xml version='1.0'?>\n<!-- the user's own mesh -->\n<VTKFile/>\n")
    (tmp / "card50.toml").write_text(shipped_data("smcflow:LF-SMC-30").read_text()
                                     .replace("fiber_length = 0.05", "fiber_length = 50"))


FIT = ("material", "from-fit", "--mu", "1310", "--mu0", "21.7e6", "--k0", "1300e3", "--h0", "6.4e-3",
       "--speed", "0.5e-3", "--bundle-width", "1e-3", "--bundle-thickness", "1e-4", "--fiber-fraction", "0.3",
       "--density", "1860", "--card", "out/card.toml")

# (arguments, text the error line must hold); "out" is the only folder a case may write to
CASES = [
    (("calibrate", RECORD, "--mass", "95", "--density", "1860", "--json", "out/o.json"), "95 looks like grams"),
    (("calibrate", RECORD, "--mass", "0.095", "--density", "1.86", "--json", "out/o.json"), "looks like g/cm³"),
    (("calibrate", RECORD, "--mass", "95g", "--json", "--quiet"), "give the file name right after the flag"),
    (("calibrate", RECORD, "--mass", "95g", "--films", "nan", "--json", "out/o.json"), "--films"),
    (("calibrate", RECORD, "--mass", "95g", "--json", "old.csv"), "smcflow does not overwrite it"),
    ((*SQ[:-4], "--R0", "50", "--speed", "1e-3", "--fidelity", "analytic"), "50 looks like millimetres"),
    ((*SQ, "--fidelity", "analytic", "--json", "."), "is a folder"),
    ((*SQ, "--fidelity", "analytic", "--plot", "out/f.txt"), "unknown file type '.txt'"),
    ((*SQ, "--fidelity", "analytic", "--json", "afile/o.json"), "afile is a file"),
    ((*SQ, "--out", "afile/sub"), "afile is a file"),
    ((*SQ, "--out", "/proc/smcflow-test"), "/proc"),
    ((*SQ, "--cells-gap", "100000", "--out", "out"), "cells"),
    ((*SQ, "--case", "mine"), "holds files smcflow did not write"),
    ((*SQ, "--out", "o1"), "o1/case: the folder holds files smcflow did not write (my_notes.txt)"),
    ((*SQ,), "give --out DIR"),
    (("stack", "--seed", "-1"), "--seed"),
    (("stack", "--seed", "1.5"), "--seed': expected a whole number from 0 to"),
    # sizes: refused before work with a memory and a time estimate (its cost model stated) and the override
    (("stack", "--n", "100000000"), "--allow-large"),
    (("stack", "--n", "1e8"), "on one core (~20 µs per bundle and ~2.5 µs per crossing"),
    (("stack", "--n", "1.5"), "expected a whole number ≥ 1, got '1.5'"),
    (("compact", "--n", "1e6"), "on one core (measured: "),
    (("stack", "--plot", "out/p.bmpx"), "unknown file type"),
    (("compact", "--n", "1000000"), "--allow-large"),
    (("run", "latin1.toml", "--out", "out"), "not a UTF-8 text file"),
    (("run", "string_profile.toml", "--out", "out"), "speed_profile"),
    (("run", "huge_ensemble.toml", "--out", "out", "--ensemble"), "realizations = 100000000 needs about"),
    (("run", "huge_ensemble_float.toml", "--out", "out", "--ensemble"), "realizations = 100000000 needs about"),
    (("run", "mm_scene.toml", "--out", "out"), "50 looks like millimetres"),
    (("run", "missing.toml", "--out", "out"), "scene file not found"),
    (("scene", "check", "mm_scene.toml"), "looks like millimetres"),
    ((*FIT, "--fiber-length", "50"), "50 looks like millimetres"),
    (("material", "show", "card50.toml"), "fiber_length"),
    # an existing card or JSON is replaced only if smcflow wrote it (its mark), never a scene or the user's
    ((*FIT, "--fiber-length", "25mm", "--card", "mm_scene.toml"), "mm_scene.toml exists and was not written by smcflow"),
    ((*FIT, "--fiber-length", "25mm", "--card", "hand_card.toml"), "hand_card.toml exists and was not written by"),
    ((*FIT, "--fiber-length", "25mm", "--json", "user.json"), "user.json exists and was not written by smcflow"),
    (("calibrate", RECORD, "--mass", "95g", "--density", "1860", "--json", "user.json"), "was not written by smcflow"),
    (("calibrate", RECORD, "--mass", "95g", "--density", "1860", "--json", "out/o.json", "--fiber-length", "25mm",
      "--bundle-width", "1mm", "--bundle-thickness", "0.1mm", "--fiber-fraction", "0.3", "--card", "hand_card.toml"),
     "was not written by smcflow"),
    ((*FIT[:-2], "--fiber-length", "25mm", "--out", "out/card.toml"), "--out is a results folder: use --card FILE"),
    (("mould", "--final-gap", "3", "--out", "out"), "3 looks like millimetres"),
    (("mould", "--speed", "fast", "--out", "out"), "--speed"),
    (("mould", "--cell-size", "10um", "--out", "out"), "cells"),
    (("mould", "--out", "mydata"), "summary.json: exists and was not written by smcflow"),
    (("run", "fine_mesh.toml", "--out", "out"), "cells"),
    # compact: a VTK file is replaced only if smcflow wrote it; the library's checks name the option;
    # an option the run would ignore is refused
    (("compact", "--n", "40", "--vtk", "mine.vtu"), "mine.vtu exists and was not written by smcflow"),
    (("stack", "--n", "40", "--vtk", "mine.vtu"), "mine.vtu exists and was not written by smcflow"),
    (("compact", "--n", "40", "--phi-target", "0.01"), "--phi-target: expected a volume fraction above the bulky"),
    (("compact", "--n", "40", "--thickness", "0.1"), "--thickness: expected at most the width"),
    (("compact", "--n", "40", "--length", "0.5mm"), "error: width: expected at most the length"),  # not --width
    (("compact", "--n", "40", "--width", "30mm"), "--width: expected at most the length"),
    (("stack", "--n", "40", "--shape", "tape:30mm"), "error: width: expected width <= length for a tape"),
    (("stack", "--n", "40", "--shape", "curved:1", "--thickness", "2mm"), "--thickness: expected at most the width"),
    (("compact", "--n", "40", "--young", "10GPa"), "--young: the shear model has no Young's modulus"),
    (("compact", "--n", "40", "--model", "bending", "--young", "10GPa", "--shear-modulus", "2GPa"),
     "--shear-modulus: the bending model has no shear modulus"),
    (("compact", "--n", "40", "--samples", "20"), "--samples: only --mode sampled"),
    # two outputs onto one file (the JSON replaced the VTK, rc 0); an empty file name; a --gamma the
    # generator refuses (the range said [0, pi])
    (("compact", "--n", "40", "--json", "same.vtu", "--vtk", "same.vtu"), "--json: same.vtu is also the file of --vtk"),
    (("stack", "--n", "40", "--vtk", "s.vtu", "--json", "./s.vtu"), "--json: s.vtu is also the file of --vtk"),
    ((*SQ, "--json", "p.png", "--plot", "p.png"), "--plot: p.png is also the file of --json"),   # every command
    (("compact", "--n", "40", "--json", ""), "expected a file name, got an empty one"),
    (("stack", "--n", "40", "--gamma", "2"), "outside the plausible range [0, 1.5708] rad"),
]


def test_bad_inputs_give_one_error_line_and_change_nothing(tmp_path):
    _setup(tmp_path)
    failures = []
    for args, expected in CASES:
        before = _snapshot(tmp_path, tmp_path / "out")
        p = _smcflow(*args, cwd=tmp_path)
        errors = [ln for ln in p.stderr.splitlines() if ln.startswith("error:")]
        problems = []
        if p.returncode == 0:
            problems.append("exit code 0")
        if len(errors) != 1:
            problems.append(f"{len(errors)} error: lines")
        if "Traceback" in p.stderr + p.stdout:
            problems.append("a traceback")
        if errors and expected not in errors[0]:
            problems.append(f"no {expected!r} in the error line")
        if _snapshot(tmp_path, tmp_path / "out") != before:
            problems.append("files outside --out changed")
        left = _processes_under(tmp_path)
        if left:
            problems.append(f"processes left: {left}")
        if problems:
            failures.append(f"{' '.join(map(str, args))}: {', '.join(problems)}\n{p.stderr}")
    assert not failures, "\n\n".join(failures)


def test_json_convention(tmp_path):
    p = _smcflow("stack", "--n", "50", "--json", "-", cwd=tmp_path)
    assert p.returncode == 0 and json.loads(p.stdout)["n"] == 50           # '-': the document alone
    p = _smcflow("stack", "--n", "50", "--json", "s.json", "--quiet", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout == "" and json.loads((tmp_path / "s.json").read_text())["n"] == 50
    p = _smcflow("squeeze", "--fidelity", "analytic", "--mu", "1000", "--h0", "6mm", "--h-end", "2mm",
                 "--R0", "50mm", "--speed", "1mm/s", "--json", "-", cwd=tmp_path)
    d = json.loads(p.stdout)
    assert d["parameters"]["R0_m"] == pytest.approx(0.05) and d["parameters"]["speed_m_s"] == pytest.approx(1e-3)
    assert "analytic squeeze: force" in p.stderr                           # it says its result


def test_smcflow_replaces_only_the_card_and_json_it_wrote(tmp_path):
    """A second --card / --json onto smcflow's own file replaces it (its mark says whose it is)."""
    args = (*FIT[:-2], "--fiber-length", "25mm", "--card", "c.toml", "--json", "c.json", "--quiet")
    for mu in ("1310", "1500"):
        p = _smcflow(*[mu if i == 3 else a for i, a in enumerate(args)], cwd=tmp_path)
        assert p.returncode == 0 and p.stdout == "", p.stderr
    assert (tmp_path / "c.toml").read_text().startswith("# smcflow material card")
    doc = json.loads((tmp_path / "c.json").read_text())
    assert doc["written_by"].startswith("smcflow ") and doc["rheology"]["mu"] == 1500


def test_json_written_under_another_name_is_replaced_on_the_next_run(tmp_path):
    """--json out.txt is written on the first run; the next run replaces it (its content is smcflow's
    JSON), while a user's out.txt, or a JSON without the mark, is refused and left as it was."""
    import click

    from smcflow.cli._options import OutputFile, write_json
    json_file = OutputFile(dash=True, replace=(".json",))
    out = tmp_path / "out.txt"
    assert json_file.convert(str(out), None, None) == out            # new
    write_json({"a": 1}, out)
    assert json_file.convert(str(out), None, None) == out            # smcflow's own summary
    for text in ("the user's notes\n", '{"a": 1}\n'):
        out.write_text(text)
        with pytest.raises(click.BadParameter, match="out.txt exists and is not a .json file"):
            json_file.convert(str(out), None, None)
        assert out.read_text() == text


def _leaf_commands():
    import click

    from smcflow.cli.main import cli

    ctx = click.Context(cli)
    todo = [(name, cli.get_command(ctx, name)) for name in cli.list_commands(ctx)]
    while todo:
        name, cmd = todo.pop()
        if isinstance(cmd, click.Group):
            sub = click.Context(cmd)
            todo += [(f"{name} {n}", cmd.get_command(sub, n)) for n in cmd.list_commands(sub)]
        else:
            yield name, cmd


def test_compact_writes_its_vtk_with_the_mark_into_new_folders_and_replaces_only_that(tmp_path):
    """--vtk into folders that do not exist yet (the JSON beside it), a second run replacing smcflow's
    own file, and ``python -m smcflow`` as the entry point."""
    import meshio

    args = ("-m", "smcflow", "compact", "--n", "60", "--length", "10mm", "--size", "15mm", "--phi-target", "0.2",
            "--vtk", "new/dir/c.vtu", "--json", "new/dir/c.json", "--quiet")
    for _ in range(2):
        p = subprocess.run([sys.executable, *args], cwd=tmp_path, env=ENV, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0 and p.stdout == "", p.stderr
    vtu = tmp_path / "new" / "dir" / "c.vtu"
    assert vtu.read_bytes().split(b"\n")[1].startswith(b"<!--written by smcflow ")
    doc = json.loads((tmp_path / "new" / "dir" / "c.json").read_text())
    assert doc["vtk"] == "new/dir/c.vtu" and doc["inputs"]["length_m"] == pytest.approx(0.01)
    assert doc["platen_gap_m"] > 0 and doc["curve"]["phi"][-1] == doc["phi_final"]
    assert doc["curve"]["platen_force_N"][-1] == doc["platen_force_N"] and len(doc["curve"]["phi"]) <= 203
    phi = doc["curve"]["phi"]                     # from the bulky state, one point per platen position
    assert phi[0] == doc["phi_initial"] and doc["curve"]["platen_force_N"][0] == 0.0
    assert all(b >= a for a, b in zip(phi, phi[1:])) and phi.count(doc["phi_initial"]) == 1
    grid = meshio.read(vtu)
    assert grid.points.shape[1] == 3 and "contact_force" in grid.cell_data and "deflection" in grid.point_data
    assert sorted(x.name for x in vtu.parent.iterdir()) == ["c.json", "c.vtu"]      # no temporary file left


def test_compact_warns_when_the_crossings_it_left_out_interpenetrate(tmp_path):
    p = _smcflow("compact", "--n", "100", "--size", "30mm", "--max-layer-gap", "3", "--json", "w.json", "--quiet",
                 cwd=tmp_path)
    doc = json.loads((tmp_path / "w.json").read_text())
    assert p.returncode == 0 and doc["dropped_crossings_interpenetrating"] > 0
    assert (f"warning: {doc['dropped_crossings_interpenetrating']} of the {doc['dropped_crossings']} crossings "
            "that --max-layer-gap 3 left out interpenetrate") in p.stderr


def test_every_command_has_json_and_quiet():
    """--json FILE (- for stdout) and --quiet on every command and sub-command."""
    from smcflow.cli._options import OutputFile

    missing = []
    leaves = dict(_leaf_commands())
    assert {"squeeze", "mould", "material from-fit", "scene list", "doctor", "bootstrap"} <= set(leaves)
    for name, cmd in sorted(leaves.items()):
        opts = {o: p for p in cmd.params for o in p.opts}
        if "--json" not in opts or not isinstance(opts["--json"].type, OutputFile) or not opts["--json"].type.dash:
            missing.append(f"{name}: --json FILE")
        if "--quiet" not in opts or not opts["--quiet"].is_flag:
            missing.append(f"{name}: --quiet")
    assert not missing, missing


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_mould_says_it_post_processes_and_reruns_in_its_own_folder(tmp_path):
    """After the solver's bar, one line says what the silence is; a second mould into its own
    results folder (its state.json) replaces its files."""
    args = ("mould", "--cell-size", "20mm", "--stop-time", "2", "--out", "m", "--json", "m.json")
    for _ in range(2):
        p = _smcflow(*args, cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        lines = p.stderr.replace("\r", "\n").splitlines()
        ended = next(i for i, ln in enumerate(lines) if "smcHeleShawFoam" in ln and "ended" in ln)
        assert lines[ended + 1] == "post-processing (history, foamToVTK, plots) …", lines[ended:]
    assert json.loads((tmp_path / "m.json").read_text())["final_gap_m"] == pytest.approx(3e-3)
    assert json.loads((tmp_path / "m" / "state.json").read_text())["status"] == "done"


def test_field_panels_are_titled_by_time_and_gap(tmp_path):
    import numpy as np

    from smcflow.scenes._level import LevelResult
    from smcflow.scenes.postprocess import _panel_title

    vtu = tmp_path / "case" / "VTK" / "case_117" / "internal.vtu"
    vtu.parent.mkdir(parents=True)
    vtu.write_text("<?xml version='1.0'?>\n<!-- case='case' time='0.5' index='117' -->\n<VTKFile/>\n")
    res = LevelResult(t=np.array([0.0, 1.0]), gap=np.array([6e-3, 2e-3]), force=np.array([1.0, 2.0]))
    assert _panel_title(res, vtu) == "t = 0.5 s, h = 4 mm"


def test_cli_reference_is_generated_from_the_code():
    from smcflow.cli._reference import cli_reference

    assert (ROOT / "docs" / "cli.md").read_text(encoding="utf-8") == cli_reference(), \
        "docs/cli.md is stale: python -m smcflow.cli._reference > docs/cli.md"


@pytest.mark.openfoam(solvers=["smcSqueezeFoam"])
@pytest.mark.parametrize("sig, ranks", [(signal.SIGKILL, 1), (signal.SIGTERM, 1), (signal.SIGKILL, 2)])
def test_killed_smcflow_leaves_no_solver_running(tmp_path, sig, ranks):
    """SIGKILL or SIGTERM of smcflow while its solver runs (serial, or mpirun with 2 ranks): no solver
    process is left writing into the case."""
    proc = subprocess.Popen([sys.executable, "-m", "smcflow.cli.main", *SQ, "--steps", "4000", "--out", "o",
                             "--parallel", str(ranks), "--quiet"], cwd=tmp_path, env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    log = tmp_path / "o" / "case" / "log.smcSqueezeFoam"
    t0 = time.time()
    while not (log.is_file() and log.stat().st_size > 0) and time.time() - t0 < 120:
        if proc.poll() is not None:
            pytest.fail("smcflow ended before the solver started")
        time.sleep(0.05)
    time.sleep(1.0)                                   # the ranks of mpirun start after the log
    assert any("smcSqueezeFoam" in p for p in _processes_under(tmp_path))
    proc.send_signal(sig)
    proc.wait(30)
    t0 = time.time()
    while _processes_under(tmp_path) and time.time() - t0 < 10:
        time.sleep(0.1)
    assert not _processes_under(tmp_path)


def test_shipped_data_runs_from_any_folder(tmp_path, monkeypatch):
    """``smcflow:REL`` names data shipped with smcflow in records/calibrate inputs (glob patterns
    too), so the README's examples run from any folder; a pattern that matches nothing is one error."""
    from click.testing import CliRunner

    from smcflow.cli.main import cli

    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(cli, ["records", "smcflow:records/LF-SMC-30_0.5mm_s/3*.csv", "--json", "-"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    names = sorted(Path(d["file"]).name for d in doc["records"])
    assert names and all(n.startswith("3") and n.endswith(".csv") for n in names)
    r = CliRunner().invoke(cli, ["records", "smcflow:records/none/*.csv"])
    assert r.exit_code == 2 and "no file shipped with smcflow matches it" in r.output
    r = CliRunner().invoke(cli, ["calibrate", "smcflow:records/LF-SMC-30_0.5mm_s/30.csv",
                                 "--samples", "smcflow:records/nope.csv"])
    assert r.exit_code == 2 and "no such file ships with smcflow" in r.output


def test_no_progress_bar_carriage_returns_off_a_terminal(tmp_path):
    """Off a terminal a tqdm bar would fill a log with carriage returns: calibrate's bar (like every
    bar, smcflow.terminal) is drawn only on a terminal."""
    p = _smcflow("calibrate", "smcflow:records/LF-SMC-30_0.5mm_s/3*.csv", "--samples", "smcflow:records/samples.csv",
                 "--films", "0.1mm", "--open-position", "150mm",
                 "--compliance", "smcflow:records/LF-SMC-30_0.5mm_s/compliance.csv", "--json", "fit.json",
                 cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "\r" not in p.stderr and "fitted" in p.stdout + p.stderr


def test_ctrl_c_offers_resume_only_for_run(monkeypatch, capsys):
    # compact has no scene and no --resume; the hint was printed after every command
    from smcflow.cli import main as cli_main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli_main.cli, "main", interrupted)
    for argv, hint in ((["compact", "--n", "40"], False), (["run", "scene.toml", "--out", "o"], True)):
        with pytest.raises(SystemExit) as stop:
            cli_main.main(argv)
        err = capsys.readouterr().err
        assert stop.value.code == 130 and err.startswith("error: interrupted (Ctrl-C)")
        assert ("--resume" in err) == hint, err
