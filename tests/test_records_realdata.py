"""The real exports in ``../shared/realdata`` read through ``smcflow records`` (issue 14).

Extra corpus, not the project's fixtures: skipped with a reason where the folder is absent,
except in CI (where it must be there). Values are checked against each file's own results block
where it has one.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).parents[1]
REAL = Path(__file__).parents[2] / "shared" / "realdata"

if not REAL.is_dir() and not os.environ.get("CI"):
    pytest.skip(f"{REAL} is absent: the real-export corpus is not on this machine (it is in CI)",
                allow_module_level=True)

# file -> (format, encoding, (time, displacement, force) name and unit, kind, n, name)
EXPECT = {
    "bh2_AS627_Specimen_RawData_1.csv": ("bluehill-2/3", "utf-8", (("Time", "sec"), ("Extension", "mm"),
                                                                    ("Load", "N")), 201),
    "bh_flex_DVLevine_Specimen_RawData_1.csv": ("bluehill-2/3", "utf-8", (("Time", "s"), ("Extension", "mm"),
                                                                           ("Load", "N")), 2257),
    "bhu_results_javierlinero_firstsample_1.csv": ("bluehill-universal", "utf-8",
                                                   (("Time", "s"), ("Displacement", "mm"), ("Force", "kN")), 340),
    "pl_cp1250_bluehill_lukaszrychlowski_tensile.csv": ("bluehill-2/3", "cp1250",
                                                        (("Godzina", "s"), ("Przemieszczenie", "mm"),
                                                         ("Obciążenie", "N")), 460),
    "instron_longnames_gmclapp_Specimen_RawData_1.csv": ("bluehill-universal", "utf-8",
                                                         (("Time measurement (s)", "s"), ("Extension (mm)", "mm"),
                                                          ("Primary load measurement (N)", "N")), 1205),
    "mts793_german_BAM_LebeDigital_specimen.dat": ("mts-793", "cp1252", (("Laufzeit", "s"), ("Ch 1 Weg", "mm"),
                                                                         ("Ch 1 Kraft", "kN")), 572),
    "mts_testsuite_quoted_BMA_head.csv": ("mts-testsuite", "utf-8-sig", (("Time", "sec"), ("Crosshead", "mm"),
                                                                        ("Load", "N")), 20),
    "trapezium_japanese_sjis_sand_head.csv": ("shimadzu-trapezium", "cp932", (("時間", "sec"), ("ｽﾄﾛｰｸ", "mm"),
                                                                              ("試験力", "N")), 26),
    "zwick_testxpert3_braunschweig_4PB_head.CSV": ("zwick-testxpert", "cp1252",
                                                   (("Zeit", "s"), ("Traversenweg", "mm"),
                                                    ("Standardkraft", "N")), 30),
}


def _records(*args):
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "records", *args, "--json", "-"],
                       capture_output=True, text=True, env=env, timeout=300)
    return p.returncode, json.loads(p.stdout) if p.stdout.strip() else None, p.stderr


@pytest.fixture(scope="module")
def doc():
    files = sorted(str(REAL / f) for f in EXPECT if not f.startswith("zwick"))
    files.append(str(REAL / "xls_bluehill_results_StephenQiu628_Results1.xls"))
    rc, d, err = _records(*files)
    assert rc == 0, err
    return {Path(r["file"]).name: r for r in d["records"]}, {Path(f["file"]).name: f for f in d["failed"]}


@pytest.mark.parametrize("fname", sorted(f for f in EXPECT if not f.startswith("zwick")))
def test_real_columns(doc, fname):
    recs, _ = doc
    fmt, enc, cols, n = EXPECT[fname]
    r = recs[fname]
    assert (r["format"], r["encoding"], r["n"]) == (fmt, enc, n)
    got = tuple((r["columns"][q]["name"], r["columns"][q]["unit"]) for q in ("time", "displacement", "force"))
    assert got == cols


def test_real_si_values_against_results_blocks(doc):
    recs, failed = doc
    # Bluehill 2 lab sheet: "Maximum Load,22840,N"; first time 0.00 twice, 100.00 s last
    r = recs["bh2_AS627_Specimen_RawData_1.csv"]
    assert r["force_N"][1] == pytest.approx(22840.0, rel=1e-12)
    assert r["time_s"] == [0.0, 100.0] and r["displacement_m"][1] == pytest.approx(6.67e-3, rel=1e-12)
    assert "line 28 was dropped" in r["notes"][0]
    # Bluehill Universal: Results Table 1 "Maximum Force (N) 285.30", curve in kN
    r = recs["bhu_results_javierlinero_firstsample_1.csv"]
    assert r["force_N"][1] == pytest.approx(285.30, rel=1e-12)
    assert r["time_s"][1] == pytest.approx(6.766, rel=1e-12)
    # Polish Bluehill: quoted decimal commas, last time 44,694 s, label from "Etykietka próbki"
    r = recs["pl_cp1250_bluehill_lukaszrychlowski_tensile.csv"]
    assert r["name"] == "13.01_seg9_#1" and r["time_s"][1] == pytest.approx(44.694, rel=1e-12)
    assert r["force_N"][1] == pytest.approx(7746.60889, rel=1e-12)
    # Bluehill flexure: label "1A" from "Specimen properties : Specimen label"
    assert recs["bh_flex_DVLevine_Specimen_RawData_1.csv"]["name"] == "1A"
    # Instron long names: compression to -500 N, extension negative
    r = recs["instron_longnames_gmclapp_Specimen_RawData_1.csv"]
    assert r["force_N"][0] == pytest.approx(-500.39984, rel=1e-12)
    assert r["columns"]["displacement"]["kind"] == "extension"
    # MTS 793: kN and decimal commas, first block only (the second is reported)
    r = recs["mts793_german_BAM_LebeDigital_specimen.dat"]
    assert r["time_s"] == [pytest.approx(34.306641, rel=1e-12), pytest.approx(319.80664, rel=1e-12)]
    assert r["force_N"][0] == pytest.approx(-147160.52, rel=1e-9)
    assert "line 589" in r["notes"][0]
    # MTS TestSuite (time last) and Shimadzu Japanese
    r = recs["mts_testsuite_quoted_BMA_head.csv"]
    assert r["time_s"][0] == pytest.approx(0.0439999997615814, rel=1e-12)
    assert r["displacement_m"][0] == pytest.approx(0.00113161343051615e-3, rel=1e-12)
    r = recs["trapezium_japanese_sjis_sand_head.csv"]
    assert r["force_N"] == [pytest.approx(-9.375), pytest.approx(15.625)] and r["time_s"][1] == 0.25
    # the .xls holds a results table only
    assert "results table only, no curve" in failed["xls_bluehill_results_StephenQiu628_Results1.xls"]["reason"]


def test_real_zwick_units_asked_then_read():
    f = str(REAL / "zwick_testxpert3_braunschweig_4PB_head.CSV")
    rc, d, _ = _records(f)
    assert rc != 0 and "no unit found" in d["failed"][0]["reason"] and "--columns" in d["failed"][0]["reason"]
    rc, d, err = _records(f, "--columns", "time=:s,displacement=:mm,force=:N")
    assert rc == 0, err
    (r,) = d["records"]
    fmt, enc, cols, n = EXPECT["zwick_testxpert3_braunschweig_4PB_head.CSV"]
    assert (r["format"], r["encoding"], r["n"], r["name"]) == (fmt, enc, n, "Hanf80°Ctrocken_Ref_32")
    assert tuple((r["columns"][q]["name"], r["columns"][q]["unit"])
                 for q in ("time", "displacement", "force")) == cols
    assert r["alternatives"] == [{"quantity": "time", "name": "Prüfzeit"},
                                 {"quantity": "displacement", "name": "Verformung"}]
    np.testing.assert_allclose(r["time_s"], [33.971975, 35.541975], rtol=1e-12)
    np.testing.assert_allclose(r["force_N"][1], 0.8392000794411, rtol=1e-12)
