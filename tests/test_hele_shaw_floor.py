"""Issue 13 floor at the hele-shaw level: a card from the fit reproduces the calibrated (4.13).

The five materials of ``tests/test_solver_floor.py`` (Table 4.2, 4.3, 4.5 means at 0.5 mm/s,
Table 4.4 CF-SMC-50 at 1 mm/s with k0 < 0, LF-SMC-30 with k0 = −1.5 τ0#, i.e. C < 0), each as the
user runs it: ``smcflow material from-fit`` writes the card from the table's μ, μ0#, k0, h0 and
speed, and ``smcflow run`` runs a disc scene at ``[fidelity] level = "hele-shaw"`` (the gap-averaged
smcHeleShawFoam) — a disc charge of the table's R0 and h0 (one ply) centred on disc platens of
radius 120 mm (larger than the final charge radius R0 √(h0/1.8 mm) ≤ 97 mm), closing at the table's
speed to 1.8 mm, no segregation, the scene's **default numerics**: cells of mould width/80 = 3 mm,
the case's default time-step limits (gap change ≤ 0.5 % and fill Courant number ≤ 0.25 per step,
Δt ≤ T/50). The force history is compared with the closed form (4.13) of the table's own
parameters, F = πR²[(3/2)(R/h)² μ ε̇ + μ0# ε̇0 − k0 ε], R = R0 √(h0/h) (4.7), over the whole stroke.

The same cards at ``smcflow squeeze --fidelity analytic`` give (4.13) to 1e-9 (last test, no OpenFOAM).

Floor: max |F/F_(4.13) − 1| ≤ 5 % at every step [measured 0.155, 0.230, 0.253, 0.221, 0.177 % in the
order of MATERIALS].

Self-error of those defaults: the same scene twice finer in space (1.5 mm cells) and in time (the
initial Δt, Δt max, gap-step and fill-Courant limits halved) differs from the default run by < 1 % of
the force at every gap of the default run [measured for all five with this procedure,
which ``SELF_ERROR_MATERIALS = list(MATERIALS)`` repeats: 0.140, 0.203, 0.190, 0.180, 0.100 % in
the order of MATERIALS]. The finer run costs ~10× the default one
(4× the cells, 2× the steps: 61 s of solver CPU time against 5–6 s for Table 4.2; 160–310 s wall
at a load of 10 on 2 cores), so the test runs it for one material only: Table 4.3 CF-SMC-50, the
largest measured self-error and one of the two shortest strokes (193 default steps).

Run time of this file: 5.7 min at a load of ~10 on 2 cores, about 2 min idle (solver CPU time
5 × 6 s + ~45 s, plus the CLI's start-up and post-processing).

smcHeleShawFoam logs each step's force at the state at the start of the step and, after the
last step, the force of the final state, so the history ends at 1.8 mm: checked to 1e-9.
"""
from __future__ import annotations

import csv
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from smcflow.calibration.synthetic import SERIES

from conftest import disc_scene
from test_solver_floor import MATERIALS

HELE_SHAW = pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
H_END = 1.8e-3
MOULD_RADIUS = 0.12
CLI = [sys.executable, "-m", "smcflow.cli.main"]
#: materials whose default run is checked against a twice finer one (``list(MATERIALS)`` measures all
#: five, as for the figures in the module docstring; one keeps the file's run time down)
SELF_ERROR_MATERIALS = ["Table 4.3 CF-SMC-50"]



def _means(name):
    key, k0_over_tau0 = MATERIALS[name]
    s = SERIES[key]
    mu, mu0, k0, h0, R0 = s.means
    if k0_over_tau0 is not None:
        k0 = k0_over_tau0 * mu0 * s.speed / h0
    return s, mu, mu0, k0, h0, R0


def _eq_4_13(gap, mu, mu0, k0, h0, R0, speed):
    R = R0 * np.sqrt(h0 / gap)
    return np.pi * R**2 * (1.5 * (R / gap) ** 2 * mu * speed / gap + mu0 * speed / h0 - k0 * np.log(h0 / gap))


def _card_and_scene(folder: Path, name: str) -> Path:
    """``smcflow material from-fit`` → card.toml, and the hele-shaw disc scene that uses it."""
    s, mu, mu0, k0, h0, R0 = _means(name)
    folder.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(CLI + ["material", "from-fit", "--mu", repr(mu), "--mu0", repr(mu0), "--k0", repr(k0),
                              "--h0", repr(h0), "--speed", repr(s.speed), "--fiber-length", repr(s.fiber_length),
                              "--bundle-width", repr(s.bundle_width), "--bundle-thickness", repr(s.bundle_thickness),
                              "--fiber-fraction", repr(s.fiber_fraction), "--density", repr(s.density),
                              "--name", name, "--card", str(folder / "card.toml")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    scene = folder / "scene.toml"
    scene.write_text(disc_scene(head='[scene]\nname = "floor"\n', mould_radius=repr(MOULD_RADIUS), charge_radius=repr(R0),
                                plies="1", ply_thickness=repr(h0), press=f"speed = {s.speed!r}",
                                final_gap=repr(H_END), card="card.toml",
                                tail='\n[fidelity]\nlevel = "hele-shaw"\n\n[outputs]\nvtk = false\nplots = false\n'))
    return scene


def _smcflow_run(scene: Path) -> dict[str, np.ndarray]:
    r = subprocess.run(CLI + ["run", scene.name, "--out", "res", "--quiet"], cwd=scene.parent,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(scene.parent / "res" / "force.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(x[k]) for x in rows]) for k in rows[0]}


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    """The default ``smcflow run`` of a material, run once per module: (scene file, force.csv, s)."""
    done = {}

    def get(name):
        if name not in done:
            t0 = time.perf_counter()
            scene = _card_and_scene(tmp_path_factory.mktemp("hs"), name)
            done[name] = (scene, _smcflow_run(scene), time.perf_counter() - t0)
        return done[name]
    return get


@HELE_SHAW
@pytest.mark.parametrize("name", list(MATERIALS))
def test_hele_shaw_default_reproduces_4_13_over_the_stroke(default_run, name):
    s, mu, mu0, k0, h0, R0 = _means(name)
    _, d, wall = default_run(name)
    h, F = d["gap_m"], d["force_N"]
    err = F / _eq_4_13(h, mu, mu0, k0, h0, R0, s.speed) - 1.0
    print(f"\n{name}: hele-shaw (smcflow run, defaults) vs (4.13): max |F/F_ref - 1| = {100 * np.abs(err).max():.3f} % "
          f"over h = {h[0] * 1e3:.3f} -> {h[-1] * 1e3:.3f} mm ({len(h)} steps), {wall:.0f} s")
    assert h[0] == pytest.approx(h0, rel=1e-9)
    assert h[-1] == pytest.approx(H_END, rel=1e-9)
    assert np.all(np.diff(h) < 0)
    assert np.abs(err).max() <= 0.05


@HELE_SHAW
@pytest.mark.parametrize("name", SELF_ERROR_MATERIALS)
def test_hele_shaw_defaults_are_within_1_percent_of_a_twice_finer_run(tmp_path, default_run, name):
    """Default (smcflow run) vs a run with half the cell size and every time-step limit halved."""
    from smcflow.foam import hele_shaw as hs
    from smcflow.foam.dictionary import update_foam_dict
    from smcflow.foam.runner import run_solver
    from smcflow.rheology import MaterialCard
    from smcflow.scenes import load_scene
    from smcflow.scenes._hele_shaw import mould_scene

    s, mu, mu0, k0, h0, R0 = _means(name)
    scene_file, d, wall = default_run(name)
    t1 = time.perf_counter()
    scene, card = load_scene(scene_file), MaterialCard.read(scene_file.parent / "card.toml")
    default = mould_scene(scene, card)
    fine = mould_scene(scene, card, cell_size=default.cell_size / 2)
    case = tmp_path / "fine" / "case"
    hs.write_case(fine, case)
    cd = case / "system" / "controlDict"
    text = cd.read_text()
    limits = {k: float(re.search(rf"^{k}\s+([^;]+);", text, re.M).group(1))
              for k in ("deltaT", "maxDeltaT", "maxGapStep", "maxFillCo")}
    update_foam_dict(cd, {k: v / 2 for k, v in limits.items()})
    run_solver(case, hs.SOLVER, parallel=1, progress=False, end_time=fine.end_time)
    t2 = time.perf_counter()
    ref = hs.read_history(case)
    h, F = d["gap_m"], d["force_N"]
    assert len(ref["gap"]) > 1.8 * len(h)                       # twice finer in time, really
    keep = h >= ref["gap"].min()
    F_fine = np.interp(h[keep][::-1], ref["gap"][::-1], ref["force"][::-1])[::-1]
    self_err = np.abs(F[keep] / F_fine - 1.0).max()
    err_fine = np.abs(ref["force"] / _eq_4_13(ref["gap"], mu, mu0, k0, h0, R0, s.speed) - 1.0).max()
    print(f"\n{name}: default ({default.cell_size * 1e3:g} mm, {len(h)} steps, {wall:.0f} s) vs twice finer "
          f"({fine.cell_size * 1e3:g} mm, {len(ref['gap'])} steps, {t2 - t1:.0f} s): max |F/F_fine - 1| = "
          f"{100 * self_err:.3f} %; finer run vs (4.13): {100 * err_fine:.3f} %")
    assert keep.sum() >= len(h) - 1
    assert self_err < 0.01


@pytest.mark.parametrize("name", list(MATERIALS))
def test_analytic_level_of_the_same_cards_is_4_13(tmp_path, name):
    """The same cards at ``smcflow squeeze --fidelity analytic`` (the closed form of the one law): (4.13)
    of the table's parameters over the whole stroke to 1e-9 (no OpenFOAM)."""
    import json

    s, mu, mu0, k0, h0, R0 = _means(name)
    _card_and_scene(tmp_path, name)
    out = tmp_path / "a.json"
    r = subprocess.run(CLI + ["squeeze", "--fidelity", "analytic", "--material", str(tmp_path / "card.toml"),
                              "--h0", repr(h0), "--h-end", repr(H_END), "--R0", repr(R0), "--speed", repr(s.speed),
                              "--json", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(out.read_text())
    h, F = np.array(d["gap_m"]), np.array(d["force_N"])
    assert h[0] == pytest.approx(h0) and h[-1] == pytest.approx(H_END)
    np.testing.assert_allclose(F, _eq_4_13(h, mu, mu0, k0, h0, R0, s.speed), rtol=1e-9)
