"""Stability at the extremes of the parameter space (issue 8 §5).

Each scene of the matrix either runs — finite positive forces, finite fields with 0 ≤ p_seg ≤ 1
and 0 < φ < 1, 0 ≤ α ≤ 1, a front that only advances, charge volume conserved (closed form: 1e-12;
gap-averaged solver: 1e-10, issue 15) — or is refused before any solver starts with an ``InputError`` naming the parameter.
Most cases run the closed form and the gap-averaged solver on a 5–6 mm mesh; the edges
(μ 10 → 1e5 Pa·s, H·K 0 → 1e8 Pa·s, C 0 → 1, 0.01 → 10 mm/s, h_end/h0 0.9 → 0.1, R/h = 200,
ε# = 0 at and below the bulky fraction, α = 0.05) are those of the issue.
"""
from __future__ import annotations

import csv
import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.rheology import default_card
from smcflow.scenes import run_scene

CARD = default_card()
AR = CARD.alpha * CARD.r
BULKY_FF = 2.0 / (math.pi * AR)          # φ_f at which φ α r = 1, ε# = 0 (4.1), (4.32)


def scene_text(R0=0.05, h0=6e-3, ratio=0.3, speed=1e-3, material="", level="auto", cell=5e-3) -> str:
    Rm = 1.15 * R0 * math.sqrt(1.0 / ratio)      # platens beyond the final front, Eq. (4.7)
    return textwrap.dedent(f"""
    [mould]
    shape = "disc"
    radius = {Rm!r}

    [[charge]]
    shape = "disc"
    radius = {R0!r}
    plies = 1
    ply_thickness = {h0!r}

    [press]
    speed = {speed!r}
    final_gap = {h0 * ratio!r}

    [material]
    card = "smcflow:LF-SMC-30"
    segregation = false
    {material}

    [fidelity]
    level = "{level}"

    [numerics]
    cell_size = {cell!r}

    [outputs]
    plots = false
    """)


CASES = {
    "mu=10": dict(material="mu = 10.0"),
    "mu=1e5": dict(material="mu = 1e5"),
    "HK=0": dict(material="HK = 0.0"),
    "HK=1e8": dict(material="HK = 1e8"),
    "C=0": dict(material="C = 0.0"),
    "C=1": dict(material="C = 1.0"),
    "v=0.01mm/s": dict(speed=1e-5),
    "v=10mm/s": dict(speed=1e-2),
    "h_end/h0=0.9": dict(ratio=0.9),
    "h_end/h0=0.1": dict(ratio=0.1),
    "R/h=200": dict(R0=0.2, h0=1e-3, ratio=0.5, cell=6e-3),
    "eps#=0 at bulky": dict(material=f"fiber_fraction = {BULKY_FF!r}"),
    "eps#=0 below bulky": dict(material=f"fiber_fraction = {0.5 * BULKY_FF!r}"),
    "alpha=0.05": dict(material="alpha = 0.05\nfiber_fraction = 0.5"),
    "M->0 (mu=10, HK=1e8)": dict(material="mu = 10.0\nHK = 1e8"),
}


def _force(out: Path) -> dict:
    with open(out / "force.csv") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _check_run(out: Path, summary: dict, volume_tol: float) -> None:
    d = _force(out)
    for k, v in d.items():
        assert np.all(np.isfinite(v)), k
    assert np.all(d["force_N"] > 0) and summary["max_force_N"] < 1e12
    assert np.all(np.diff(d["gap_m"]) < 0)
    if "front_m" in d:
        assert np.all(np.diff(d["front_m"]) >= -1e-9 * d["front_m"].max())   # the front only advances
    r = summary["results"]
    assert abs(r["charge_volume_error"]) < volume_tol
    import meshio

    for vtu in summary["files"]["vtk"]:
        m = meshio.read(vtu)
        data = {k: np.concatenate([np.asarray(b, float) for b in v]) for k, v in m.cell_data.items()} \
            if m.cell_data else {k: np.asarray(v, float) for k, v in m.point_data.items()}
        for k, v in data.items():
            if k == "M":        # M = ∞ is the friction-free limit (5.1); clipped, never NaN
                assert not np.any(np.isnan(v))
                continue
            assert np.all(np.isfinite(v)), (vtu, k)
        for k in ("pSeg",):
            if k in data:
                assert data[k].min() >= -1e-9 and data[k].max() <= 1 + 1e-9, (vtu, k)
        for k in ("phiFibre",):
            if k in data:
                assert data[k].min() >= -1e-9 and data[k].max() < 1, (vtu, k)
        # issue 15: the fill fraction is bounded (VTK holds float32: its rounding, 6e-8)
        if "alpha.charge" in data:
            assert data["alpha.charge"].min() >= 0 and data["alpha.charge"].max() <= 1 + 6e-8, vtu


@pytest.mark.parametrize("name", list(CASES))
def test_extreme_closed_form(tmp_path, name):
    p = tmp_path / "s.toml"
    p.write_text(scene_text(**CASES[name]))
    s = run_scene(p, tmp_path / "out", progress=False)
    assert s["fidelity_used"] == "analytic"
    _check_run(tmp_path / "out", s, 1e-12)
    r = s["results"]
    assert 0 <= r["p_seg_mean_final"] <= 1 and 0 <= r["p_seg_max_final"] <= 1
    if "eps#=0" in name:
        assert s["descriptors"]["eps_hash"] == 0.0 and r["p_seg_max_final"] == 0.0   # no contacts: no friction


@pytest.mark.openfoam(solvers=["smcHeleShawFoam"])
@pytest.mark.parametrize("name", ["mu=10", "mu=1e5", "HK=0", "HK=1e8", "C=1", "v=0.01mm/s", "v=10mm/s",
                                  "h_end/h0=0.9", "h_end/h0=0.1", "R/h=200", "eps#=0 below bulky",
                                  "alpha=0.05", "M->0 (mu=10, HK=1e8)"])
def test_extreme_gap_averaged(tmp_path, name):
    p = tmp_path / "s.toml"
    p.write_text(scene_text(**CASES[name], level="hele-shaw"))
    s = run_scene(p, tmp_path / "out", progress=False)
    assert s["fidelity_used"] == "hele-shaw"
    _check_run(tmp_path / "out", s, 1e-10)       # issue 15: the volume balance holds to round-off
    ref = run_scene(p, tmp_path / "ref", progress=False, level="analytic")
    # the gap-averaged force follows the closed form at the extremes too: on 5-6 mm cells within 5 %
    # of the peak force over the stroke (the release of the contacts, ε# → 0, is a kink in F(h))
    d, a = _force(tmp_path / "out"), _force(tmp_path / "ref")
    Fa = np.interp(d["gap_m"][::-1], a["gap_m"][::-1], a["force_N"][::-1])[::-1]
    assert np.max(np.abs(d["force_N"] - Fa)) / Fa.max() < 0.05, name
    assert ref["max_force_N"] > 0


@pytest.mark.parametrize("material, speed, ratio, words", [
    ("C = nan", 1e-3, 0.3, ["[material] C", "finite"]),
    ("fiber_fraction = 0.7", 1e-3, 0.3, ["fiber_fraction", "0.7"]),
    ("mu = -5.0", 1e-3, 0.3, ["[material] mu", "-5"]),
    ("HK = -1.0", 1e-3, 0.3, ["[material] HK", "-1"]),
    ("alpha = 0.0", 1e-3, 0.3, ["[material] alpha", "0"]),
    ("", 20.0, 0.3, ["[press] speed", "20"]),
    ("", 1e-3, 1.0, ["[press] final_gap", "not smaller"]),
])
def test_out_of_range_stops_before_any_solver_naming_the_parameter(tmp_path, material, speed, ratio, words):
    p = tmp_path / "s.toml"
    p.write_text(scene_text(material=material, speed=speed, ratio=ratio if ratio < 1 else 0.999).replace(
        f"final_gap = {6e-3 * 0.999!r}", "final_gap = 0.006") if ratio >= 1 else scene_text(
        material=material, speed=speed, ratio=ratio))
    with pytest.raises(InputError) as e:
        run_scene(p, tmp_path / "out", progress=False)
    for w in words:
        assert w in str(e.value), (w, str(e.value))
    assert not (tmp_path / "out").exists()
