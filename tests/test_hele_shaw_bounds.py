"""Issue 15: the gap-averaged solver's written fields are bounded and conservative.

The fill fraction of a cell is a volume ratio: 0 ≤ α ≤ 1 (to 1e-12), whatever the flux a front
cell receives in a step (its excess spills into its neighbours within the step, alphaEqn.H); the
states are ratios of contents carried on the same flux as the material, so the bundle fraction
stays in [0, φ0] ⊂ [0, φmax] (1e-9), a single charge's label stays exactly 1 and the touching
fraction in [0, 1], whatever the flux's divergence (sub-cycled to a through-flow Courant number
≤ 1 in every cell, full cells included); the material volume Σ α h A is the initial one to 1e-10
at every write. Checked on the thesis's plate mould and on a constricted mould whose flow passes
a 3-cell gate at high speed. Before issue 15, α reached 1.23 (the excess was expelled over 8 steps).
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.foam.hele_shaw import Charge, MouldScene, Press, plate_mould_scene, read_field, run, time_names
from smcflow.rheology import default_card
from smcflow.plane import polygon, rectangle

pytestmark = pytest.mark.openfoam(solvers=["smcHeleShawFoam"])

FILL, PHI = "alpha.charge", "phiFibre"   # the names both solvers write (docs/fields.md)


def _check_bounds(scene, res):
    case, n = res.case_dir, res.summary["n_cells"]
    area = scene.cell_size ** 2
    v0 = res.summary["charge_volume_discrete_m3"]
    phi0 = scene.material.phi
    times = time_names(case)
    assert len(times) >= 3
    worst = {"alpha_over": 0.0, "alpha_under": 0.0, "volume": 0.0, "phi_over": 0.0, "phi_under": 0.0}
    for tn in times:
        a = read_field(case, tn, FILL, n)
        phi = read_field(case, tn, PHI, n)
        tag = read_field(case, tn, "tag", n)
        c = read_field(case, tn, "contact", n)
        worst["alpha_over"] = max(worst["alpha_over"], a.max() - 1)
        worst["alpha_under"] = max(worst["alpha_under"], -a.min())
        h = float(scene.press.gap(float(tn)))
        worst["volume"] = max(worst["volume"], abs(a.sum() * area * h / v0 - 1))
        held = a > 1e-9
        # φ is the bundle volume per cell volume: α times the material's own, which stays φ0
        # (no segregation at this level)
        worst["phi_over"] = max(worst["phi_over"], (phi[held] / a[held]).max() - phi0,
                                (phi - a * phi0).max())
        worst["phi_under"] = max(worst["phi_under"], -phi.min())
        assert np.all(np.abs(tag[held] - 1) < 1e-9), (tn, tag[held].min(), tag[held].max())
        assert c.min() >= 0 and c.max() <= 1
    print(f"\n{scene.mould.name}: max α − 1 = {worst['alpha_over']:.3g}, min α = {-worst['alpha_under']:.3g}, "
          f"max |V/V0 − 1| = {worst['volume']:.3g}, φ/α − φ0 ≤ {worst['phi_over']:.3g}, "
          f"min φ = {-worst['phi_under']:.3g}")
    assert worst["alpha_over"] <= 1e-12 and worst["alpha_under"] <= 1e-12, worst
    assert worst["volume"] <= 1e-10, worst
    assert worst["phi_over"] <= 1e-9 and worst["phi_under"] <= 1e-9, worst
    return worst


def test_plate_mould_fields_are_bounded_and_conservative(tmp_path):
    """The plate mould (the `plate` template's geometry, 5 mm cells), 6 → 3 mm at 2 mm/s."""
    sc = plate_mould_scene(final_gap=3e-3, speed=2e-3, cell_size=5e-3, n_writes=4)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=False)
    _check_bounds(sc, res)
    # the front did advance (a non-trivial fill): V/(W h) = 400 mm
    assert res.summary["flow_length_m"] == pytest.approx(0.4, rel=0.02)


def test_constricted_mould_with_a_gate_is_bounded_and_conservative(tmp_path):
    """Two 60 × 60 mm chambers joined by a 20 mm long, 6 mm wide gate (3 cells of 2 mm): the
    charge fills the first chamber and is pressed through the gate into the second, where the
    front spreads from a jet. The gate's cells carry the whole flow (through-flow Courant number
    ≫ the fill's), the front cells beyond it receive more than their room in a step."""
    L, g, w = 0.06, 0.02, 0.006
    y0, y1 = L / 2 - w / 2, L / 2 + w / 2
    mould = polygon([(0, 0), (L, 0), (L, y0), (L + g, y0), (L + g, 0), (2 * L + g, 0), (2 * L + g, L),
                     (L + g, L), (L + g, y1), (L, y1), (L, L), (0, L)], "constricted mould")
    card = default_card()
    sc = MouldScene(mould, (Charge(rectangle(0, 0, L, L, "charge"), plies=3, ply_thickness=2e-3),),
                    Press.constant_speed(6e-3, 3.5e-3, 2e-3), card, cell_size=2e-3, friction="evolving",
                    n_writes=4)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=False)
    _check_bounds(sc, res)
    # material did pass the gate: the second chamber holds V − V(first chamber and gate)
    n = res.summary["n_cells"]
    last = time_names(res.case_dir)[-1]
    from smcflow.plane import plane_mesh
    xy = plane_mesh(sc.mould, sc.cell_size).centres
    a = read_field(res.case_dir, last, FILL, n)
    beyond = a[xy[:, 0] > L + g].sum() * sc.cell_size ** 2 * 3.5e-3
    assert beyond > 0.2 * res.summary["charge_volume_discrete_m3"]
