"""`auto` picks the closed form for the homogeneous radial squeeze, and its answer equals the
gap-resolved solver's within 3 % (issue 8). One resolved case, on a coarse wedge mesh.

Scene: LF-SMC-30 card (Table 4.2 means), disc R0 = 50 mm, h0 = 6.4 mm → 3.2 mm at 0.5 mm/s,
platens 90 mm (beyond the final front R0√2 = 70.7 mm), friction and evolution on (Eq. (4.12) with
ε# evolving by (5.3)-(5.4)), segregation off; resolved on the spreading wedge mesh, 20 cells across
the gap and 1 mm radially. (With 6 cells across the gap the resolved evolution is off by several %:
benchmarks/results/fidelity_table_evolution.md.)
"""
from __future__ import annotations

import csv

import numpy as np
import pytest

from smcflow.scenes import choose_fidelity, load_scene, run_scene

from conftest import disc_scene

SCENE = disc_scene(mould_radius="0.09", ply_thickness="2.1333333e-3", press="speed = 0.5e-3",
                   final_gap="3.2e-3", tail="\n[numerics]\ncells_gap = 20\ncell_size = 1e-3\n\n[outputs]\nplots = false\n")


def _force(out):
    with open(out / "force.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.openfoam(solvers=["smcSqueezeFoam"])
def test_auto_closed_form_equals_resolved_within_3_percent(tmp_path):
    p = tmp_path / "squeeze.toml"
    p.write_text(SCENE)
    scene = load_scene(p)
    assert choose_fidelity(scene).level == "analytic"
    auto = run_scene(scene, tmp_path / "auto", progress=False)
    assert auto["fidelity_used"] == "analytic"
    res = run_scene(scene, tmp_path / "resolved", progress=False, level="resolved")
    assert res["fidelity_used"] == "resolved" and res["files"]["case_foam"]
    a, r = _force(tmp_path / "auto"), _force(tmp_path / "resolved")
    sel = r["t_s"] > 0
    Fa = np.interp(r["gap_m"][sel][::-1], a["gap_m"][::-1], a["force_N"][::-1])[::-1]
    dev = r["force_N"][sel] / Fa - 1
    print(f"max |F_resolved / F_closed_form - 1| = {np.max(np.abs(dev)):.4f}")
    assert np.max(np.abs(dev)) < 0.03, dev
    assert res["max_force_N"] == pytest.approx(auto["max_force_N"], rel=0.03)


@pytest.mark.openfoam(solvers=["smcSqueezeFoam"])
def test_parallel_ranks_scale_out_a_single_case(tmp_path):
    """[numerics] parallel = 2 runs the resolved case through OpenFOAM's own MPI decomposition and
    gives the serial force within 0.5 % (coarse mesh: 6 cells across the gap, 3 mm radially, 20 steps)."""
    text = SCENE.replace("cells_gap = 20", "cells_gap = 6").replace("cell_size = 1e-3",
                                                                                      "cell_size = 3e-3")
    runs = {}
    for n in (1, 2):
        p = tmp_path / f"p{n}.toml"
        p.write_text(text.replace("[numerics]", f"[numerics]\nparallel = {n}\nsteps = 20"))
        s = run_scene(p, tmp_path / f"out{n}", progress=False, level="resolved")
        assert s["results"]["parallel"] == n
        runs[n] = _force(tmp_path / f"out{n}")
    assert len(runs[1]["force_N"]) == len(runs[2]["force_N"])
    assert np.max(np.abs(runs[2]["force_N"] / runs[1]["force_N"] - 1)) < 0.005
    assert (tmp_path / "out2" / "case" / "processor0").is_dir()     # it really ran decomposed
