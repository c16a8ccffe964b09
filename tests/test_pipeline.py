"""The end-to-end pipeline (issue 8): model choice rules, results folder, post-only, resume, CLI."""
from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.rheology import MaterialCard, default_card
from smcflow.scenes import choose_fidelity, load_scene, run_scene, template_text
from smcflow.scenes.templates import TEMPLATES

from conftest import disc_scene, hele_shaw_scene


def squeeze_scene(tmp_path: Path, *, Rm=0.15, R0=0.05, plies=3, ply=2.0e-3, h_end=2e-3, seg="false",
                  press="speed = 1e-3", material="", extra="", name="scene.toml") -> Path:
    p = tmp_path / name
    p.write_text(disc_scene(head='[scene]\nname = "sq"\n', mould_radius=Rm, charge_radius=R0, plies=plies,
                            ply_thickness=ply, press=press, final_gap=h_end,
                            material=f"segregation = {seg}\n{material}") + textwrap.dedent(extra))
    return p


PLATE = """
[mould]
shape = "rectangle"
width = 0.8
height = 0.6

[[charge]]
shape = "rectangle"
width = {w}
height = 0.6
plies = 3
ply_thickness = 2e-3

[press]
speed = 1e-3
final_gap = 3e-3

[material]
card = "smcflow:LF-SMC-30"
"""


# --- choice rules: one test per rule --------------------------------------------------------------------

def test_auto_picks_closed_form_for_homogeneous_radial_squeeze(tmp_path):
    c = choose_fidelity(load_scene(squeeze_scene(tmp_path)))
    assert c.level == "analytic"
    assert "radial squeeze" in c.reason and all(ok for _, ok, _ in c.rules)


def test_auto_speed_profile_goes_gap_averaged(tmp_path):
    s = load_scene(squeeze_scene(tmp_path, press="speed_profile = [[6e-3, 1e-3], [2e-3, 0.2e-3]]"))
    c = choose_fidelity(s)
    assert c.level == "hele-shaw" and "speed profile" in c.reason and "diagnostic" not in c.reason


def test_auto_segregation_transport_goes_resolved(tmp_path):
    """Only the gap-resolved solver transports φ with 1 − p_seg; the gap-averaged one says so."""
    c = choose_fidelity(load_scene(squeeze_scene(tmp_path, seg="true")))
    assert c.level == "resolved" and "segregation" in c.reason
    (tmp_path / "p.toml").write_text(PLATE.format(w=0.2))      # segregation on by default, not radial
    c = choose_fidelity(load_scene(tmp_path / "p.toml"))
    assert c.level == "hele-shaw" and "diagnostic" in c.reason


def test_auto_front_reaching_the_rim_goes_gap_averaged(tmp_path):
    # R_end = 0.05 sqrt(6/2) = 0.0866 m > 0.07 m platens
    c = choose_fidelity(load_scene(squeeze_scene(tmp_path, Rm=0.07)))
    assert c.level == "hele-shaw" and "platen radius" in c.reason


def test_auto_off_centre_disc_goes_gap_averaged(tmp_path):
    p = squeeze_scene(tmp_path)
    p.write_text(p.read_text().replace("radius = 0.05", "radius = 0.05\ncenter = [0.02, 0.0]"))
    c = choose_fidelity(load_scene(p))
    assert c.level == "hele-shaw" and "not a single disc charge centred" in c.reason


def test_auto_thick_charge_goes_resolved(tmp_path):
    # R0/h0 = 0.02 / 0.006 = 3.3 < 5: the through-thickness flow matters
    c = choose_fidelity(load_scene(squeeze_scene(tmp_path, R0=0.02)))
    assert c.level == "resolved" and "through-thickness" in c.reason


def test_auto_plate_mould_is_gap_averaged_and_thick_strip_is_refused(tmp_path):
    (tmp_path / "p.toml").write_text(PLATE.format(w=0.2))
    assert choose_fidelity(load_scene(tmp_path / "p.toml")).level == "hele-shaw"
    # a 10 mm wide strip 6 mm thick: ℓ = 2A/P ≈ 0.0098 m, ℓ/h ≈ 1.6 < 5: through-thickness flow, but
    # not axisymmetric, so no resolved case exists: refused unless hele-shaw is asked for
    (tmp_path / "q.toml").write_text(PLATE.format(w=0.01))
    with pytest.raises(InputError, match=r"q\.toml.*through-thickness.*hele-shaw"):
        choose_fidelity(load_scene(tmp_path / "q.toml"))
    assert choose_fidelity(load_scene(tmp_path / "q.toml"), "hele-shaw").level == "hele-shaw"


def test_explicit_resolved_needs_an_axisymmetric_scene(tmp_path):
    (tmp_path / "p.toml").write_text(PLATE.format(w=0.2))
    with pytest.raises(InputError, match="axisymmetric"):
        choose_fidelity(load_scene(tmp_path / "p.toml"), "resolved")
    assert choose_fidelity(load_scene(squeeze_scene(tmp_path)), "resolved").level == "resolved"


def test_explicit_analytic_on_a_plate_is_refused_with_the_reason(tmp_path):
    (tmp_path / "p.toml").write_text(PLATE.format(w=0.2) + '\n[fidelity]\nlevel = "analytic"\n')
    with pytest.raises(InputError, match=r"p\.toml.*analytic.*radial"):
        choose_fidelity(load_scene(tmp_path / "p.toml"))
    with pytest.raises(InputError, match="analytic"):
        run_scene(tmp_path / "p.toml", tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()          # refused before anything ran or was written


# --- the analytic level through the whole pipeline ---------------------------------------------------

def _read_force(out: Path):
    with open(out / "force.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_pipeline_results_folder_and_stefan_limit(tmp_path):
    """Friction off: the run must give Stefan's law F = 3πμR⁴v/(2h³), R = R0√(h0/h) (4.7), to 1e-9."""
    out = tmp_path / "out"
    summary = run_scene(squeeze_scene(tmp_path, material="friction = false"), out, progress=False)
    for f in ("summary.json", "force.csv", "material.toml", "scene.toml", "run.log", "state.json",
              "plots/force_gap.png", "plots/fill_pattern.png", "plots/pseg_map.png", "plots/phi_map.png",
              "vtk/analytic_final.vtu"):
        assert (out / f).is_file(), f
    js = json.loads((out / "summary.json").read_text())
    assert js["fidelity_used"] == "analytic" and js["seconds"] > 0 and js == summary
    assert MaterialCard.read(out / "material.toml").HK == 0.0
    d = _read_force(out)
    mu, R0, h0, v = default_card().mu, 0.05, 6e-3, 1e-3
    R = R0 * np.sqrt(h0 / d["gap_m"])
    stefan = 3 * math.pi * mu * R ** 4 * v / (2 * d["gap_m"] ** 3)
    np.testing.assert_allclose(d["force_N"], stefan, rtol=1e-9)
    np.testing.assert_allclose(d["front_m"], R, rtol=1e-12)
    assert js["max_force_N"] == pytest.approx(stefan.max(), rel=1e-9)
    assert js["results"]["charge_volume_error"] < 1e-12
    assert js["results"]["p_seg_max_final"] == 0.0          # no friction: M = ∞, p_seg = 0 (5.2)


def test_pipeline_frozen_mesostructure_is_eq_4_12(tmp_path):
    """Evolution off (C = 0): Σ = (3/2)(R/h)²με̇ + μ#ε̇ with μ# = H K ε0# (4.11), (4.12), to 1e-9."""
    out = tmp_path / "out"
    run_scene(squeeze_scene(tmp_path, material="evolution = false"), out, progress=False)
    d = _read_force(out)
    card = default_card()
    h = d["gap_m"]
    R = 0.05 * np.sqrt(6e-3 / h)
    ed = 1e-3 / h
    sigma = 1.5 * (R / h) ** 2 * card.mu * ed + card.HK * card.eps_hash * ed
    np.testing.assert_allclose(d["force_N"], sigma * math.pi * R ** 2, rtol=1e-9)
    assert MaterialCard.read(out / "material.toml").C == 0.0


def test_post_only_remakes_plots_without_running(tmp_path):
    out = tmp_path / "out"
    s1 = run_scene(squeeze_scene(tmp_path), out, progress=False)
    (out / "plots" / "force_gap.png").unlink()
    (out / "summary.json").unlink()
    mtime = (out / "force.csv").stat().st_mtime_ns
    s2 = run_scene(squeeze_scene(tmp_path), out, progress=False, post_only=True)
    assert (out / "plots" / "force_gap.png").is_file() and (out / "summary.json").is_file()
    assert (out / "force.csv").stat().st_mtime_ns == mtime          # the solver did not run again
    assert s2["max_force_N"] == pytest.approx(s1["max_force_N"], rel=1e-9)
    assert "post-processing only" in (out / "run.log").read_text()


def test_post_only_without_a_run_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="finished run"):
        run_scene(squeeze_scene(tmp_path), tmp_path / "empty", progress=False, post_only=True)


def test_resume_of_a_finished_run_only_post_processes(tmp_path):
    out = tmp_path / "out"
    run_scene(squeeze_scene(tmp_path), out, progress=False)
    mtime = (out / "force.csv").stat().st_mtime_ns
    run_scene(squeeze_scene(tmp_path), out, progress=False, resume=True)
    assert (out / "force.csv").stat().st_mtime_ns == mtime
    assert "already complete" in (out / "run.log").read_text()


def test_force_limit_stops_the_press(tmp_path):
    free = run_scene(squeeze_scene(tmp_path), tmp_path / "free", progress=False)
    F = _read_force(tmp_path / "free")["force_N"]
    lim = float(1.05 * F[: len(F) // 2].max())      # the friction peak of the first half, exceeded late
    assert free["max_force_N"] > lim
    out = tmp_path / "out"
    s = run_scene(squeeze_scene(tmp_path, press=f"speed = 1e-3\nforce_limit = {lim!r}"), out, progress=False)
    d = _read_force(out)
    assert d["gap_m"][-1] > 2e-3 and "force limit" in s["results"]["stopped"]
    assert d["force_N"][-2] <= lim < d["force_N"][-1]


def test_charge_mass_must_match_outline_and_density(tmp_path):
    p = squeeze_scene(tmp_path)
    good = math.pi * 0.05 ** 2 * 6e-3 * default_card().density          # 0.0876 kg
    p.write_text(p.read_text().replace("plies = 3", f"plies = 3\nmass = {1.02 * good!r}"))
    assert run_scene(p, tmp_path / "ok", progress=False)["fidelity_used"] == "analytic"
    p.write_text(p.read_text().replace(f"mass = {1.02 * good!r}", f"mass = {1.5 * good!r}"))
    with pytest.raises(InputError, match=r"\[charge\]\[0\] mass.*density"):
        run_scene(p, tmp_path / "bad", progress=False)
    assert not (tmp_path / "bad" / "force.csv").exists()


def test_mesostructure_descriptors_are_computed(tmp_path):
    """φ* and α measured on a random stack of the scene's bundles (2.18), (2.16): within 15 % / 2 %
    of 1/(αr) and α on this small stack (boundary layers included)."""
    out = tmp_path / "out"
    s = run_scene(squeeze_scene(tmp_path, extra="\n[mesostructure]\nbundles = 1500\nsize = 0.15\nseed = 3\n"),
                  out, progress=False)
    d = s["descriptors"]
    card = default_card()
    assert d["r"] == pytest.approx(math.pi / 4 * card.fiber_length / card.bundle_width)      # (4.33)
    assert d["phi"] == pytest.approx(math.pi / 2 * card.fiber_fraction)                     # (4.32)
    assert d["eps_hash"] == pytest.approx(d["phi"] * d["alpha"] * d["r"] - 1)               # (4.1)
    assert d["phi_star"] == pytest.approx(1 / (d["alpha"] * d["r"]))                        # (2.18)
    assert abs(d["phi_star_error"]) < 0.15
    assert d["alpha_measured"] == pytest.approx(1.0, abs=0.02)


# --- the command line -----------------------------------------------------------------------------------

def _smcflow(*args, cwd):
    exe = Path(sys.executable).with_name("smcflow")
    return subprocess.run([str(exe), *args], cwd=cwd, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})


@pytest.mark.parametrize("name", sorted(TEMPLATES))
def test_scene_new_writes_valid_commented_templates(tmp_path, name):
    r = _smcflow("scene", "new", name, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout == template_text(name) and r.stdout.count("#") >= 5
    (tmp_path / "s.toml").write_text(r.stdout)
    assert load_scene(tmp_path / "s.toml").charge_volume > 0      # works from any folder


@pytest.mark.parametrize("edit, words", [
    (("final_gap", "final_gpa"), ["scene.toml", "line", "final_gpa", "did you mean 'final_gap'"]),
    (("final_gap = 0.002", "final_gap = 2"), ["scene.toml", "final_gap", "millimetres", "0.002"]),
    (("radius = 0.05", "radius = 0.2"), ["scene.toml", "[charge][0]", "outside the mould"]),
    (('card = "smcflow:LF-SMC-30"', 'records = ["press_01.csv"]\nfiber_length = 0.05\nbundle_width = 1e-3\n'
      'bundle_thickness = 1e-4\nfiber_fraction = 0.3'), ["scene.toml", "records", "press_01.csv", "not found"]),
])
def test_cli_run_refuses_bad_scenes_before_any_solver(tmp_path, edit, words):
    p = squeeze_scene(tmp_path)
    p.write_text(p.read_text().replace(*edit))
    r = _smcflow("run", str(p), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert r.returncode == 2
    for w in words:
        assert w in r.stderr, (w, r.stderr)
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()          # nothing started


def test_cli_run_and_post_only(tmp_path):
    p = squeeze_scene(tmp_path)
    r = _smcflow("run", str(p), "--out", "res", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    js = json.loads(r.stdout)
    assert js["fidelity_used"] == "analytic" and "radial squeeze" in js["fidelity_reason"]
    r2 = _smcflow("run", str(p), "--out", "res", "--post-only", "--quiet", cwd=tmp_path)
    assert r2.returncode == 0 and json.loads(r2.stdout)["max_force_N"] == pytest.approx(js["max_force_N"])
    r3 = _smcflow("scene", "check", str(p), cwd=tmp_path)
    assert r3.returncode == 0 and json.loads(r3.stdout)["level"] == "analytic"


# --- OpenFOAM levels through the pipeline -----------------------------------------------------------------


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_gap_averaged_level_results_folder_and_closed_form(tmp_path):
    """The gap-averaged level through the pipeline: ParaView outputs, and its force within 2 % of the
    closed form (4.12) with evolution (5.3)-(5.4) on 5 mm cells (the issue-7 tolerance)."""
    p = tmp_path / "hs.toml"
    p.write_text(hele_shaw_scene(cell_size=5e-3, write_interval=1.0))
    s = run_scene(p, tmp_path / "hs", progress=False)
    out = tmp_path / "hs"
    assert s["fidelity_used"] == "hele-shaw" and s["fidelity_reason"] == "requested"
    assert Path(s["files"]["case_foam"]).is_file() and len(s["files"]["vtk"]) >= 2
    import pyvista

    reader = pyvista.OpenFOAMReader(str(out / "case" / "case.foam"))      # DIR/case: ParaView's entry point
    reader.set_active_time_value(reader.time_values[-1])
    fields = reader.read()["internalMesh"].cell_data
    assert {"pSeg", "alpha.charge", "phiFibre", "pPlaten"} <= set(fields.keys())   # docs/fields.md
    assert (out / "vtk").is_dir()
    for f in ("force_gap.png", "fill_pattern.png", "pseg_map.png", "phi_map.png"):
        assert (out / "plots" / f).stat().st_size > 10_000, f      # real plots, not empty frames
    a = run_scene(p, tmp_path / "an", progress=False, level="analytic")
    d, r = _read_force(out), _read_force(tmp_path / "an")
    Fa = np.interp(d["gap_m"][::-1], r["gap_m"][::-1], r["force_N"][::-1])[::-1]
    assert np.max(np.abs(d["force_N"] / Fa - 1)) < 0.02
    Ra = np.interp(d["gap_m"][::-1], r["gap_m"][::-1], r["front_m"][::-1])[::-1]
    assert np.max(np.abs(d["front_m"] / Ra - 1)) < 0.05          # front within one 5 mm cell of R0√(h0/h)
    assert a["fidelity_used"] == "analytic"


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_interrupted_run_resumes_from_its_last_write_time(tmp_path):
    """Interrupt a gap-averaged run (Ctrl-C) after a few write times, resume it: the restart is from
    the last write, the history covers the whole stroke and matches an uninterrupted run within 0.5 %."""
    import signal
    import time

    p = tmp_path / "hs.toml"
    p.write_text(hele_shaw_scene(cell_size=4e-3, write_interval=0.25))
    out = tmp_path / "run"
    # Python's Ctrl-C handler installed explicitly: a test suite run as a background job of a
    # non-interactive shell inherits SIGINT ignored, and so would the run, which then never stops
    code = (f"import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
            f"from smcflow.scenes import run_scene; run_scene({str(p)!r}, {str(out)!r}, progress=False)")
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.DEVNULL)
    case = out / "hele-shaw" / "case"
    t0 = time.time()
    try:
        while time.time() - t0 < 120:
            times = [d for d in case.glob("[0-9]*") if d.is_dir() and float(d.name) > 0] if case.is_dir() else []
            if len(times) >= 3:
                break
            if proc.poll() is not None:
                pytest.fail("the run finished before it could be interrupted; make it longer")
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)         # what Ctrl-C does: the runner stops the solver
    finally:
        proc.wait(timeout=60)
    state = json.loads((out / "state.json").read_text())
    assert state["status"] == "interrupted"               # Ctrl-C is recorded, with how to resume
    assert "--resume" in (out / "run.log").read_text()
    last = max(float(d.name) for d in case.glob("[0-9]*") if d.is_dir())
    assert last < 9.0
    s = run_scene(p, out, progress=False, resume=True)
    assert "resuming from the last write time t = " in (out / "run.log").read_text()
    d = _read_force(out)
    assert d["t_s"][0] == 0.0 and d["gap_m"][-1] == pytest.approx(1.8e-3, rel=0.01)
    assert np.all(np.diff(d["t_s"]) > 0)
    ref = run_scene(p, tmp_path / "ref", progress=False)
    r = _read_force(tmp_path / "ref")
    F = np.interp(r["t_s"], d["t_s"], d["force_N"])
    assert np.max(np.abs(F / r["force_N"] - 1)) < 0.005
    assert s["max_force_N"] == pytest.approx(ref["max_force_N"], rel=0.005)


def test_speed_profile_becomes_the_gap_table_of_the_gap_averaged_solver(tmp_path):
    """v(h) linear in the gap between (6 mm, 1 mm/s) and (2 mm, 0.2 mm/s): the closing time to h is
    t(h) = ∫ dh / v(h) = ln(v(h0)/v(h)) / b with b = dv/dh, to 1e-5 relative (trapezoid on 400 points)."""
    from smcflow.scenes._hele_shaw import press_table

    s = load_scene(squeeze_scene(tmp_path, seg="true", press="speed_profile = [[6e-3, 1e-3], [2e-3, 0.2e-3]]"))
    tab = press_table(s)
    b = (1e-3 - 0.2e-3) / (6e-3 - 2e-3)
    v = lambda h: 0.2e-3 + b * (h - 2e-3)
    t_exact = np.log(v(6e-3) / v(tab.gaps)) / b
    np.testing.assert_allclose(tab.times[1:], t_exact[1:], rtol=1e-5)
    assert tab.gaps[0] == pytest.approx(6e-3) and tab.gaps[-1] == pytest.approx(2e-3)
    c = press_table(load_scene(squeeze_scene(tmp_path, seg="true", name="c.toml")))
    assert c.end_time == pytest.approx((6e-3 - 2e-3) / 1e-3)


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_two_charges_in_a_rectangular_mould_run_gap_averaged(tmp_path):
    """Two charges, `auto` → gap-averaged; volume conserved to 1e-3 and the flow length equals
    mass conservation V / (W h) within 2 % (the issue-7 tolerance)."""
    p = tmp_path / "two.toml"
    p.write_text(textwrap.dedent("""
        [mould]
        shape = "rectangle"
        width = 0.4
        height = 0.1
        [[charge]]
        shape = "rectangle"
        width = 0.08
        height = 0.1
        plies = 2
        ply_thickness = 2e-3
        [[charge]]
        shape = "rectangle"
        width = 0.08
        height = 0.1
        origin = [0.32, 0.0]
        plies = 2
        ply_thickness = 2e-3
        [press]
        speed = 1e-3
        final_gap = 1.8e-3
        [material]
        card = "smcflow:LF-SMC-30"
        [numerics]
        cell_size = 5e-3
        [outputs]
        plots = false
        """))
    s = run_scene(p, tmp_path / "out", progress=False)
    assert s["fidelity_used"] == "hele-shaw" and "not a single disc charge" in s["fidelity_reason"]
    r = s["results"]
    assert abs(r["charge_volume_error"]) < 1e-3
    filled_length = 2 * 0.08 * 0.1 * 4e-3 / (0.1 * s["final_gap_m"])
    assert r["fill_fraction_of_cavity"] * 0.4 == pytest.approx(filled_length, rel=0.02)


def test_cut_at_force_limit_keeps_the_first_point_above_the_limit():
    from smcflow.scenes._level import cut_at_force_limit

    t = np.arange(5.0)
    gap = 5.0 - t
    force = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    scalars = {}
    tc, gc, fc, front = cut_at_force_limit(3.0, t, gap, force, t * 2, scalars)
    assert fc.tolist() == [1.0, 2.0, 4.0] and gc[-1] == 3.0 and front.tolist() == [0.0, 2.0, 4.0]
    assert "force limit 3 N exceeded at gap 3" in scalars["stopped"]
    untouched = {}
    assert cut_at_force_limit(None, t, gap, force, None, untouched)[2] is force and not untouched
