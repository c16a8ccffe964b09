"""One case object for OpenFOAM folders (issue 16): smcflow.foam.case.Case owns the time folders,
processor folders, logs, start/end times, restart point and the clearing rules, and the runner,
squeeze, hele_shaw, results and the scene levels go through it."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

from smcflow.errors import InputError
from smcflow.foam.case import Case, time_folders
from smcflow.foam.dictionary import write_foam_dict

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = ("system", "constant", "0", "1e-05", "0.0001", "2", "10", "0.orig", "processor0/0", "processor1/0")


def _case(tmp_path, extra=()):
    case = tmp_path / "case"
    for d in LAYOUT + tuple(extra):
        (case / d).mkdir(parents=True, exist_ok=True)
    write_foam_dict(case / "system" / "controlDict", {"startTime": 0, "endTime": 10})
    (case / "log.smcSqueezeFoam").write_text("Time = 1\n")
    for t in ("0.0001", "10"):
        (case / t / "U").write_text("")
    (case / "3").write_text("a file named like a time")         # not a time folder
    (case / "nan").mkdir()                                        # not a finite time
    return case


def test_time_folders_are_numeric_sorted_and_only_folders(tmp_path):
    c = Case(_case(tmp_path))
    assert c.time_names() == ["0", "1e-05", "0.0001", "2", "10"]
    assert [t for t, _ in c.times()] == [0.0, 1e-05, 1e-4, 2.0, 10.0]
    assert c.write_times("U") == [1e-4, 10.0]
    assert c.time_dir(1e-4).name == "0.0001" and c.time_dir(5.0) is None
    assert [p.name for p in c.processor_dirs()] == ["processor0", "processor1"]
    assert c.log("smcSqueezeFoam") == c.path / "log.smcSqueezeFoam" and c.logs() == [c.log("smcSqueezeFoam")]
    assert c.time_range() == (0.0, 10.0)
    assert time_folders(tmp_path / "absent") == [] and Case(tmp_path / "absent").processor_dirs() == []


def test_a_fresh_scan_sees_a_time_written_in_the_same_second(tmp_path):
    c = Case(_case(tmp_path))
    assert c.time_names()[-1] == "10"
    (c.path / "20").mkdir()                       # PyFoam's own cache (ctime, whole seconds) would miss it
    assert c.time_names()[-1] == "20"


def test_clear_deletes_only_what_a_case_holds(tmp_path):
    c = Case(_case(tmp_path), mark=".mark")
    assert c.unknown_entries() == ["0.orig", "3", "nan"]
    with pytest.raises(InputError, match="holds files smcflow did not write .*0.orig"):
        c.clear()
    assert (c.path / "10" / "U").is_file()                          # nothing deleted
    assert c.foreign_entries() == sorted(p.name for p in c.path.iterdir())   # no mark: all the user's
    for n in ("0.orig", "3", "nan"):
        p = c.path / n
        p.rmdir() if p.is_dir() else p.unlink()
    c.write_mark("written by a test\n")
    assert c.is_marked() and c.foreign_entries() == []
    c.clear()
    assert list(c.path.iterdir()) == []


def test_a_users_file_named_like_a_processor_or_a_log_folder_is_never_cleared(tmp_path):
    """``processor*`` and ``log.*`` were entries by their prefix alone: a user's
    ``processor_notes.txt`` or ``processors_backup/`` was deleted by clear()."""
    case = tmp_path / "case"
    for d in ("system", "0", "processor0", "processors4_0-1", "processors_backup", "log.dir"):
        (case / d).mkdir(parents=True)
    for f in ("processor_notes.txt", "log.smcHeleShawFoam", "processor1"):
        (case / f).write_text("x")
    c = Case(case)
    assert c.unknown_entries() == ["log.dir", "processor1", "processor_notes.txt", "processors_backup"]
    with pytest.raises(InputError, match="holds files smcflow did not write"):
        c.clear()
    assert (case / "processor_notes.txt").is_file() and (case / "processors_backup").is_dir()
    for n in c.unknown_entries():
        p = case / n
        p.rmdir() if p.is_dir() else p.unlink()
    c.clear()
    assert list(case.iterdir()) == []


def test_checked_names_the_missing_control_dict(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        Case(tmp_path / "nope").checked()
    (tmp_path / "c").mkdir()
    with pytest.raises(InputError, match="expected the file system/controlDict"):
        Case(tmp_path / "c").checked()


def test_restart_point_renames_an_incomplete_last_time(tmp_path):
    case = tmp_path / "case"
    done = "FoamFile {}\n// ************************************************************************* //\n"
    for t in ("0", "1", "2"):
        (case / t).mkdir(parents=True)
        (case / t / "p").write_text(done)
    (case / "2" / "p").write_text("FoamFile {}\n(1 2")                      # cut while writing
    seen = []
    assert Case(case).last_complete_time(log=seen.append) == 1.0
    assert (case / "2.incomplete" / "p").is_file() and seen and Case(case).time_names() == ["0", "1"]


def test_copy_case_template_never_deletes_the_users_files(tmp_path):
    from smcflow.foam.dictionary import copy_case_template
    tpl = tmp_path / "tpl"
    (tpl / "system").mkdir(parents=True)
    write_foam_dict(tpl / "system" / "controlDict", {"startTime": 0, "endTime": 1})
    case = tmp_path / "case"
    (case / "1").mkdir(parents=True)
    (case / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="notes.txt"):
        copy_case_template(tpl, case, overwrite=True)
    assert (case / "notes.txt").read_text() == "mine"
    (case / "notes.txt").unlink()
    copy_case_template(tpl, case, overwrite=True)
    assert not (case / "1").exists() and (case / "system" / "controlDict").is_file()


def test_the_foam_modules_list_time_folders_only_through_case():
    # no other module of smcflow/foam or smcflow/scenes walks a case folder parsing names as times
    offenders = []
    for path in sorted((ROOT / "smcflow").glob("*/*.py")):
        if path.parent.name not in ("foam", "scenes") or path.name == "case.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and getattr(node.func, "id", "") == "float" and node.args
                    and isinstance(node.args[0], ast.Attribute) and node.args[0].attr == "name"):
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not offenders, offenders
