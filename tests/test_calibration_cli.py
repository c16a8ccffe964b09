"""``smcflow calibrate`` and ``smcflow material``: the commands a user runs, end to end."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from smcflow.cli.calibrate import command as calibrate
from smcflow.cli.material import command as material
from smcflow.rheology import MaterialCard

RECORDS = Path(str(resources.files("smcflow") / "data" / "records"))
FORMATS = RECORDS / "formats"
PLAIN = "time=t_s:s,displacement=gap_mm:mm,force=F_kN:kN"
LF_GEOMETRY = ["--fiber-length", "0.05", "--bundle-width", "0.001", "--bundle-thickness", "0.0001",
               "--fiber-fraction", "0.30"]


def run(args):
    res = CliRunner().invoke(calibrate, [str(a) for a in args], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return res


def test_same_parameters_whatever_the_format(tmp_path):
    # specimen 35 as exported by six instruments/locales, with its compliance record, films,
    # approach, compaction and hold: one command line, identical parameters (rel. 1e-6)
    files = sorted(FORMATS.glob("35_*.csv"))
    assert len(files) == 6
    out = tmp_path / "out.json"
    run([*files, "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
         "--compliance", FORMATS / "compliance_de_cp1252.csv", "--columns", PLAIN, "--json", out, "--quiet"])
    doc = json.loads(out.read_text())
    assert doc["failed"] == [] and len(doc["samples"]) == 6
    ref = doc["samples"][0]
    for s in doc["samples"]:
        for k in ("mu", "mu0", "k0", "h0", "R0", "mu_se", "mu0_se", "k0_se"):
            assert s[k] == pytest.approx(ref[k], rel=1e-6), (s["file"], k)
    # and with each layout's own compliance record
    for f in files:
        lay = f.stem[3:]
        o = tmp_path / f"{lay}.json"
        run([f, "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
             "--compliance", FORMATS / f"compliance_{lay}.csv", "--columns", PLAIN, "--json", o, "--quiet"])
        s = json.loads(o.read_text())["samples"][0]
        for k in ("mu", "mu0", "k0", "h0", "R0"):
            assert s[k] == pytest.approx(ref[k], rel=1e-6), (lay, k)


def test_batch_json_card_and_plots(tmp_path):
    d = RECORDS / "LF-SMC-30_0.5mm_s"
    files = [f for f in sorted(d.glob("*.csv")) if f.name != "compliance.csv"]
    bad = tmp_path / "bad.csv"
    bad.write_text('"Time","Extension","Load"\n"(sec)","(mm)","(kN)"\n' + "\n".join(f"{i},{-i},x" for i in range(20)))
    out, card = tmp_path / "lf.json", tmp_path / "lf.toml"
    res = run([*files, bad, "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
               "--compliance", d / "compliance.csv", *LF_GEOMETRY, "--eta-fm", "0.05", "--json", out,
               "--card", card, "--name", "LF-SMC-30", "--plots", tmp_path / "plots", "--quiet"])
    doc = json.loads(out.read_text())
    assert [s["name"] for s in doc["samples"]] == ["30", "35", "36", "37", "38"]
    assert len(doc["failed"]) == 1 and "bad.csv" in doc["failed"][0]["reason"] \
        and "line 3, column 'Load'" in doc["failed"][0]["reason"]
    s = doc["samples"][0]
    for k in ("mu", "mu0", "k0", "h0", "R0"):
        assert s[k] > 0 and s[k + "_se"] > 0
    assert 1e3 < s["mu"] < 2e3 and 1e7 < s["mu0"] < 3e7 and 0.005 < s["h0"] < 0.008   # SI
    summ = doc["summary"]
    assert summ["n"] == 5 and summ["mu0"]["std"] > 0
    assert summ["derived"]["C0"] == pytest.approx(0.80, abs=0.04)
    assert summ["derived"]["k0_over_eta0K"] == pytest.approx(0.35, abs=0.04)
    c = MaterialCard.read(card)
    assert c.name == "LF-SMC-30" and c.C == pytest.approx(summ["derived"]["C0"], rel=1e-12)
    assert c.HK == pytest.approx(summ["derived"]["HK"], rel=1e-12)
    assert len(list((tmp_path / "plots").glob("*.png"))) == 6
    assert "failed:" in res.output


def test_nothing_processed_exits_non_zero(tmp_path):
    # through the real entry point: smcflow's errors are one clear message, exit code 2
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", str(empty), "--mass", "95g",
                        "--density", "1860", "--json", str(tmp_path / "o.json"), "--quiet"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2
    assert "empty.csv: the file is empty" in p.stderr and "no record could be processed" in p.stderr
    assert not (tmp_path / "o.json").exists()
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", str(FORMATS / "35_bluehill3.csv"),
                        "--mass", "0", "--density", "1860", "--json", str(tmp_path / "o.json")],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2 and "--mass" in p.stderr and "expected a positive value" in p.stderr
    # the unit rule: a bare number is SI, so the old habit of grams is caught with the fix
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", str(FORMATS / "35_bluehill3.csv"),
                        "--mass", "95", "--density", "1.86", "--json", str(tmp_path / "o.json")],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2 and "95 looks like grams: write 0.095 or 95g" in p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "o.json").exists()
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "calibrate", str(FORMATS / "35_bluehill3.csv"),
                        "--mass", "95g", "--density", "1.86", "--json", str(tmp_path / "o.json")],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 2 and "1.86 looks like g/cm³: write 1860" in p.stderr


def test_material_from_fit(tmp_path):
    out = tmp_path / "card.toml"
    res = CliRunner().invoke(material, ["from-fit", "--mu", "1310", "--mu0", "21.7e6", "--k0", "1300e3",
                                        "--h0", "6.4e-3", "--speed", "0.5e-3", "--fiber-length", "0.05",
                                        "--bundle-width", "0.001", "--bundle-thickness", "0.0001",
                                        "--fiber-fraction", "0.30", "--density", "1860", "--name", "LF",
                                        "--card", str(out)], catch_exceptions=False)
    assert res.exit_code == 0, res.output
    c = MaterialCard.read(out)
    assert c.C == pytest.approx(0.7876, abs=1e-4)                       # Eq. (4.16), Table 4.8: 0.80
    assert c.HK * c.eps_hash == pytest.approx(21.7e6, rel=1e-12)       # μ0# = H K ε0# (4.14)
    res = CliRunner().invoke(material, ["show", str(out)])
    assert res.exit_code == 0 and "eps_hash = 17.51" in res.output


SERIES_GEOMETRY = {"LF-SMC-30_0.5mm_s": LF_GEOMETRY,
                   "CF-SMC-50_1mm_s": ["--fiber-length", "0.05", "--bundle-width", "0.005",
                                       "--bundle-thickness", "0.0005", "--fiber-fraction", "0.50"],
                   "HP-SMC-26_1mm_s": ["--fiber-length", "0.025", "--bundle-width", "0.001",
                                       "--bundle-thickness", "0.0001", "--fiber-fraction", "0.26"]}


@pytest.mark.parametrize("series", sorted(SERIES_GEOMETRY))
def test_check_round_trip_reproduces_the_shipped_records(tmp_path, series):
    # record → fit → card → closed form along the record's own h(t): within 5 % over the flow
    # phase (issue 13; measured ≤ 0.9 % on every shipped record), and the card carries the fit
    # exactly (1e-9); one plot per record
    d = RECORDS / series
    files = [f for f in sorted(d.glob("*.csv")) if f.name != "compliance.csv"]
    out = tmp_path / "o.json"
    res = run([*files, "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
               "--compliance", d / "compliance.csv", *SERIES_GEOMETRY[series], "--json", out, "--check",
               "--quiet"])
    doc = json.loads(out.read_text())
    assert len(doc["check"]) == len(files) and doc["failed"] == []
    for c in doc["check"]:
        assert c["max_error"] < 0.05 and c["model_error"] < 1e-9, c
    assert len(list((tmp_path / "o_check").glob("*_check.png"))) == len(files)
    assert res.output.count("check ") == len(files)


def test_implausible_fits_are_failed_not_averaged(tmp_path):
    # a diameter that disagrees with the mass and density: every test under `failed` with the
    # reason, no mean, no card; μ ≤ 0 from a fit is refused the same way
    import dataclasses

    from smcflow.calibration.batch import calibrate_files
    from smcflow.calibration.plausibility import check_plausible, implausibilities
    from smcflow.errors import InputError
    d = RECORDS / "LF-SMC-30_0.5mm_s"
    files = [f for f in sorted(d.glob("*.csv")) if f.name != "compliance.csv"]
    r = calibrate_files(files, samples=RECORDS / "samples.csv", films=1e-4, compliance=d / "compliance.csv",
                        open_position=0.150, diameter=0.080)
    assert not r.tests and len(r.failed) == len(files)
    assert all("implausible" in why and "disagrees with mass" in why for _, _, why in r.failed)
    ok = calibrate_files(files[:1], samples=RECORDS / "samples.csv", films=1e-4,
                         compliance=d / "compliance.csv", open_position=0.150, diameter=0.1026)
    assert len(ok.tests) == 1
    t = ok.tests[0]
    bad = dataclasses.replace(t, fit=dataclasses.replace(t.fit, mu=-9e12))
    assert any("μ = -9e+12" in s for s in implausibilities(bad))
    with pytest.raises(InputError, match="implausible calibration"):
        check_plausible(bad)
    p = CliRunner().invoke(calibrate, [str(a) for a in (*files, "--samples", RECORDS / "samples.csv", "--films",
                                                         "0.1mm", "--open-position", "150mm", "--compliance",
                                                         d / "compliance.csv", "--diameter", "80mm", "--json",
                                                         tmp_path / "x.json", "--quiet")])
    assert p.exit_code != 0 and "no record could be processed" in str(p.exception or p.output)


def test_check_never_overwrites_a_users_check_file_and_replaces_its_own(tmp_path):
    """``--check`` writes NAME_check.csv into --out: a file of that name that smcflow did not write
    (no header of its columns) is refused before anything is written; its own is replaced on a rerun."""
    d = RECORDS / "LF-SMC-30_0.5mm_s"
    args = [d / "30.csv", "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
            "--compliance", d / "compliance.csv", *LF_GEOMETRY, "--check", "--quiet"]
    out = tmp_path / "plots"
    out.mkdir()
    (out / "30_check.csv").write_text("my own measurements\n1,2,3\n")
    res = CliRunner().invoke(calibrate, [str(a) for a in (*args, "--out", out, "--json", tmp_path / "f.json")])
    assert res.exit_code != 0
    assert "30_check.csv: exists and was not written by smcflow" in str(res.exception)
    assert (out / "30_check.csv").read_text() == "my own measurements\n1,2,3\n"
    assert sorted(p.name for p in out.iterdir()) == ["30_check.csv"] and not (tmp_path / "f.json").exists()

    (out / "30_check.csv").unlink()
    for _ in range(2):                                   # the second run replaces smcflow's own file
        run([*args, "--out", out, "--json", tmp_path / "f.json"])
    assert (out / "30_check.csv").read_text().startswith("time_s,gap_m,closing_speed_m_s,")


@pytest.mark.parametrize("own", ["30_scene.toml", "30_card.toml"])
def test_check_writes_the_records_scene_and_card_and_never_overwrites_a_users(tmp_path, own):
    """``--check`` also writes NAME_card.toml (the record's own fit) and NAME_scene.toml (its
    re-simulation along its own gap history); a user's file of either name is refused before anything
    is written, smcflow's own is replaced on a rerun. The scene reads back as a valid scene."""
    from smcflow.scenes import load_scene

    d = RECORDS / "LF-SMC-30_0.5mm_s"
    args = [d / "30.csv", "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
            "--compliance", d / "compliance.csv", *LF_GEOMETRY, "--check", "--quiet"]
    out = tmp_path / "plots"
    out.mkdir()
    (out / own).write_text('[scene]\nname = "mine"\n')
    res = CliRunner().invoke(calibrate, [str(a) for a in (*args, "--out", out, "--json", tmp_path / "f.json")])
    assert res.exit_code != 0
    assert f"{own}: exists and was not written by smcflow" in str(res.exception)
    assert sorted(p.name for p in out.iterdir()) == [own] and not (tmp_path / "f.json").exists()

    (out / own).unlink()
    for _ in range(2):                                   # the second run replaces smcflow's own files
        run([*args, "--out", out, "--json", tmp_path / "f.json"])
    scene = load_scene(out / "30_scene.toml")
    card = MaterialCard.read(out / "30_card.toml")
    fit = json.loads((tmp_path / "f.json").read_text())["samples"][0]
    assert card.mu == pytest.approx(fit["mu"], rel=1e-12)
    assert scene.charges[0].thickness == pytest.approx(fit["h0"], rel=1e-8)
    profile = scene.press.speed_profile
    assert len(profile) > 20 and all(b[0] < a[0] for a, b in zip(profile, profile[1:]))
    assert 0.4e-3 < profile[0][1] < 0.6e-3                     # the record's 0.5 mm/s


@pytest.mark.parametrize("own", ["30.png", "batch.png", "30_check.png"])
def test_out_never_overwrites_a_users_figure_and_replaces_its_own(tmp_path, own):
    """``--out`` figures carry smcflow's mark (the PNG's Software text): a user's figure of the same
    name is refused before anything is written; smcflow's own figures are replaced on a rerun."""
    from smcflow.ownership import written_by_smcflow

    d = RECORDS / "LF-SMC-30_0.5mm_s"
    args = [d / "30.csv", "--samples", RECORDS / "samples.csv", "--films", "0.1mm", "--open-position", "150mm",
            "--compliance", d / "compliance.csv", *LF_GEOMETRY, "--check", "--quiet"]
    out = tmp_path / "plots"
    out.mkdir()
    mine = b"\x89PNG\r\n\x1a\n my own figure"
    (out / own).write_bytes(mine)
    res = CliRunner().invoke(calibrate, [str(a) for a in (*args, "--out", out, "--json", tmp_path / "f.json")])
    assert res.exit_code != 0 and f"{own}: exists and was not written by smcflow" in str(res.exception)
    assert (out / own).read_bytes() == mine and sorted(p.name for p in out.iterdir()) == [own]
    assert not (tmp_path / "f.json").exists()

    (out / own).unlink()
    for _ in range(2):
        run([*args, "--out", out, "--json", tmp_path / "f.json"])
    assert all(written_by_smcflow(out / n) for n in ("30.png", "batch.png", "30_check.png"))


def test_fiber_fraction_above_two_over_pi_is_refused_at_the_flag(tmp_path):
    res = CliRunner().invoke(calibrate, [str(a) for a in (
        RECORDS / "LF-SMC-30_0.5mm_s" / "30.csv", "--samples", RECORDS / "samples.csv", "--fiber-length", "50mm",
        "--bundle-width", "1mm", "--bundle-thickness", "0.1mm", "--fiber-fraction", "0.7",
        "--json", tmp_path / "f.json")])
    assert res.exit_code == 2
    assert ("Invalid value for '--fiber-fraction': expected a value in (0, 0.63662) (so that the bundle "
            "fraction (pi/2) phi_f stays below 1), got 0.7") in res.output
