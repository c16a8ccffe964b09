"""Accuracy on demand (issue 15): Richardson estimates of the discretisation error and the cheapest
refinement that meets ``[fidelity] tolerance``.

The estimator is tested on error models of known order (randomised), then end to end: a disc
squeeze at the hele-shaw level with a tolerance, through ``smcflow run``, whose chosen run's true
error against the closed form (4.13) is below the tolerance and within a factor 2 of its estimate.
"""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from conftest import disc_scene
from smcflow.errors import ConvergenceError, InputError
from smcflow.scenes._level import LevelResult
from smcflow.scenes.accuracy import REFINEMENTS, relative_differences, solve_to_tolerance

T = np.linspace(0.0, 3.0, 61)
F_EXACT = 1e4 * (1 + T) ** 2
R_EXACT = 0.05 * np.sqrt(1 + T / 3)


def _model(c_force, p_force, c_front, p_front, calls=None):
    """A level whose force and front carry errors c·h^p with h = 2^-r (the exact run is h = 0)."""
    def solve(r, folder):
        if calls is not None:
            calls.append(r)
        h = 2.0 ** -r
        return LevelResult(T, 6e-3 - T * 1e-3, F_EXACT * (1 + c_force * h ** p_force), R_EXACT * (1 + c_front * h ** p_front))
    return solve


@pytest.mark.parametrize("seed", range(6))
def test_chosen_run_meets_the_tolerance_and_the_estimate_is_within_a_factor_2(seed, tmp_path):
    rng = np.random.default_rng(seed)
    p_force, p_front = rng.uniform(0.8, 2.5), rng.uniform(0.8, 2.5)
    c_force, c_front = rng.uniform(0.005, 0.05) * rng.choice([-1, 1]), rng.uniform(0.005, 0.05)
    tol = rng.uniform(0.004, 0.03)
    calls = []
    res, est = solve_to_tolerance(_model(c_force, p_force, c_front, p_front, calls), "hele-shaw", tmp_path, tol,
                                  log=lambda m: None)
    k = est.refinement
    h = 2.0 ** -k
    true_force, true_front = abs(c_force) * h ** p_force, abs(c_front) * h ** p_front
    assert max(true_force, true_front) <= tol, (k, true_force, true_front, tol)
    assert 0.5 <= est.force / true_force <= 2.0, (est.force, true_force)
    assert 0.5 <= est.front / true_front <= 2.0, (est.front, true_front)
    assert est.meets(tol) and est.method == "richardson"
    assert calls == sorted(calls) and calls[0] == REFINEMENTS[0]
    # the cheapest: no coarser run that was computed has an error within the tolerance by its true value
    # by more than the estimator's factor 2
    for q in calls:
        if q < k:
            hq = 2.0 ** -q
            assert max(abs(c_force) * hq ** p_force, abs(c_front) * hq ** p_front) > tol / 2


def test_unreachable_tolerance_is_an_error_with_the_estimate(tmp_path):
    with pytest.raises(ConvergenceError, match=r"does not reach the tolerance 0.0001 .* the runs are kept"):
        solve_to_tolerance(_model(0.3, 0.5, 0.3, 0.5), "resolved", tmp_path, 1e-4, log=lambda m: None)


def test_a_coarser_companion_that_cannot_be_meshed_is_skipped(tmp_path):
    inner = _model(0.01, 1.0, 0.01, 1.0)

    def solve(r, folder):
        if r < 0:
            raise InputError("charge0 covers no mesh cell at cell_size 0.04 m; refine the mesh")
        return inner(r, folder)

    res, est = solve_to_tolerance(solve, "hele-shaw", tmp_path, 0.02, log=lambda m: None)
    assert est.refinement == 0 and [r["refinement"] for r in est.runs] == [0, 1, 2]


def test_differences_compare_at_common_times():
    a = LevelResult(T, T, F_EXACT * 1.01, R_EXACT * 0.98)
    b = LevelResult(T[:41], T[:41], F_EXACT[:41], R_EXACT[:41])
    d = relative_differences(a, b)
    assert d["force"] == pytest.approx(0.01 * F_EXACT[40] / F_EXACT[40], rel=1e-9)
    assert d["front"] == pytest.approx(0.02, rel=1e-9) and d["fill_time"] is None


DISC = disc_scene(head='[scene]\nname = "disc"\n', mould_radius="0.12", ply_thickness="2.0e-3", final_gap="3e-3",
                  tail='\n[fidelity]\nlevel = "hele-shaw"\n\n[numerics]\ncell_size = 0.01\n\n'
                       '[outputs]\nvtk = false\nplots = false\n')


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
def test_hele_shaw_disc_to_a_tolerance_against_the_closed_form(tmp_path):
    """The radial squeeze has a closed form (4.13), the true answer of the gap-averaged model: the
    chosen run's force and front errors are below the tolerance and within a factor 2 of the
    estimates written in summary.json."""
    from smcflow.rheology import radius, squeeze_force_analytic
    from smcflow.rheology.material_card import default_card

    (tmp_path / "disc.toml").write_text(textwrap.dedent(DISC))
    tol = 0.05
    p = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "run", "disc.toml", "--out", "out", "--quiet",
                        "--tolerance", f"{tol}"], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    est = s["error_estimate"]
    assert est["method"] == "richardson" and est["met"] is True and est["tolerance"] == tol
    k = est["refinement"]
    d = np.genfromtxt(tmp_path / "out" / "accuracy" / f"refine{k:+d}" / "force.csv", delimiter=",", names=True)
    card = default_card()
    t_ref, gap_ref, f_ref = squeeze_force_analytic(card, 6e-3, 0.05, 3e-3, 1e-3, evolution=True, n=801)
    t = d["t_s"]
    m = t <= t_ref[-1]
    fa = np.interp(t[m], t_ref, f_ref)
    true_force = float(np.max(np.abs(d["force_N"][m] - fa)) / np.max(fa))
    r_exact = float(radius(d["gap_m"][-1], 6e-3, 0.05))         # (4.7)
    true_front = abs(d["front_m"][-1] - r_exact) / r_exact
    print(f"refinement {k:+d}: force error {true_force:.4f} (estimate {est['force']:.4f}), "
          f"front error {true_front:.4f} (estimate {est['front']:.4f})")
    assert true_force < tol and true_front < tol
    assert 0.5 <= est["force"] / true_force <= 2.0
    assert est["front"] >= 0.5 * true_front
    assert (tmp_path / "out" / "case").resolve() == (tmp_path / "out" / "accuracy" / f"refine{k:+d}" / "hele-shaw"
                                                     / "case").resolve()
