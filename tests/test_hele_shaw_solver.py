"""Verification of the gap-averaged solver smcHeleShawFoam against closed forms (docs/model_hele_shaw.md).

* quarter disc (the two mould walls through the centre are symmetry planes in the gap-averaged
  model): platen force vs Eq. (4.13), which the evolving law reproduces exactly at constant
  speed, Eq. (4.12) with the frozen mesostructure, and Stefan's law when H K = 0 — within 2 % over the stroke;
* long strip in a channel: the plane-strain squeeze law F/W = 8 μ (−ḣ) a³/h³ within 2 %;
* mesh convergence of the Newtonian disc (RMS error over the stroke falls with refinement);
* the thesis's plate mould at 5 mm cells: volume conserved to 0.1 %, flow length = V/(W h) to 2 %;
* two charges that meet (weld line), a short shot, a charge touching the walls;
* the resolved solver smcSqueezeFoam on the same squeeze: charge filling the platens (force),
  and a spreading charge (force 5 %, front radius 2 %, mean p_seg 0.025 absolute).
"""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from smcflow.foam.hele_shaw import Charge, MouldScene, Press, plate_mould_scene, run
from smcflow.rheology import default_card, squeeze_force_analytic, squeeze_stress_first_order
from smcflow.plane import disc, rectangle, sector

pytestmark = pytest.mark.openfoam(solvers=["smcHeleShawFoam"])

H0, H_END, SPEED, R0 = 6e-3, 3e-3, 1e-3, 0.05


def _quarter_disc(card, friction, dx):
    return MouldScene(rectangle(0, 0, 0.1, 0.1, "quarter mould"),
                      (Charge(sector(0, 0, R0, 0, math.pi / 2, "quarter disc"), plies=3, ply_thickness=2e-3),),
                      Press.constant_speed(H0, H_END, SPEED), card, cell_size=dx, friction=friction, n_writes=2)


def _relative_error(result, reference):
    """Relative force error after the first 5 % of the stroke (start-up of the front)."""
    h = result.history
    sel = h["time"] > 0.05 * h["time"][-1]
    return 4 * h["force"][sel] / reference(h["time"][sel], h["gap"][sel]) - 1


@pytest.mark.parametrize("friction", ["none", "frozen", "evolving"])
def test_quarter_disc_matches_4_12_and_4_13(friction, tmp_path):
    card = default_card() if friction != "none" else dataclasses.replace(default_card(), HK=0.0)
    res = run(_quarter_disc(card, friction, 2.5e-3), tmp_path, progress=False, vtk=False, plots=False)
    if friction == "evolving":
        eps_dot0 = SPEED / H0
        k0 = card.HK * eps_dot0 * (card.alpha * card.r * card.C - card.eps_hash)  # Eq. (4.16)

        def reference(t, h):
            R = R0 * np.sqrt(H0 / h)
            return np.pi * R**2 * squeeze_stress_first_order(card.mu, card.mu_hash, k0, R, h, SPEED / h,
                                                             np.log(H0 / h), eps_dot0)
    else:
        te, _, Fe = squeeze_force_analytic(card, H0, R0, H_END, SPEED, evolution=False)

        def reference(t, h):
            return np.interp(t, te, Fe)
    err = _relative_error(res, reference)
    assert np.abs(err).max() < 0.02, f"{friction}: max force error {np.abs(err).max():.4f}"
    assert abs(res.summary["charge_volume_error"]) < 1e-6
    # the front radius follows R = R0 sqrt(h0/h) (Eq. (4.7)) through the contact area
    h = res.history
    R_num = np.sqrt(4 * h["contact_area"] / np.pi)
    assert np.abs(R_num / (R0 * np.sqrt(H0 / h["gap"])) - 1).max() < 0.01


def test_disc_mesh_convergence(tmp_path):
    """RMS force error of the Newtonian disc vs Stefan's law on 5, 2.5, 1.25 mm cells.

    Measured: 1.04 %, 0.31 %, 0.17 % (order ≈ 1.7, then the time-step error floor of the
    maxGapStep = 0.5 % and fill-Courant 0.25 limits; before issue 15 0.81 / 0.14 / 0.09 %, when a
    front cell kept the volume it received above its capacity and expelled it through the
    pressure over 8 steps, α up to 1.2 — now the excess spills ahead within the step, α ≤ 1);
    the test asks for a monotone decrease and < 1.2 %, < 0.4 %, < 0.3 %.
    """
    card = dataclasses.replace(default_card(), HK=0.0)
    te, _, Fe = squeeze_force_analytic(card, H0, R0, H_END, SPEED, evolution=False)
    rms = []
    for dx in (5e-3, 2.5e-3, 1.25e-3):
        res = run(_quarter_disc(card, "none", dx), tmp_path / f"dx{dx}", progress=False, vtk=False, plots=False)
        err = _relative_error(res, lambda t, h: np.interp(t, te, Fe))
        rms.append(float(np.sqrt(np.mean(err**2))))
    assert rms[0] > rms[1] > rms[2], rms
    assert rms[0] < 0.012 and rms[1] < 0.004 and rms[2] < 0.003, rms


def test_long_strip_matches_the_plane_strain_law(tmp_path):
    """Half strip a0 = 50 mm at the channel's end wall (a symmetry plane), W = 20 mm."""
    card = dataclasses.replace(default_card(), HK=0.0)
    W, a0 = 0.02, 0.05
    sc = MouldScene(rectangle(0, 0, 0.3, W, "channel"), (Charge(rectangle(0, 0, a0, W, "strip"), plies=3),),
                    Press.constant_speed(H0, H_END, SPEED), card, cell_size=2.5e-3, friction="none", n_writes=2)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=False)
    h = res.history
    a = a0 * H0 / h["gap"]
    F_exact = 0.5 * 8 * card.mu * SPEED * a**3 / h["gap"] ** 3 * W  # half of the symmetric strip
    sel = h["time"] > 0.05 * h["time"][-1]
    err = h["force"][sel] / F_exact[sel] - 1
    assert np.abs(err).max() < 0.02, np.abs(err).max()
    assert res.summary["flow_length_m"] == pytest.approx(a0 * H0 / H_END, rel=0.01)


def test_plate_mould_at_5mm_cells(tmp_path):
    """Thesis plate mould (§2.2.3): 600 × 200 mm, 3 plies of 2 mm, closing to 3 mm."""
    sc = plate_mould_scene(final_gap=3e-3, speed=2e-3, cell_size=5e-3)
    res = run(sc, tmp_path, progress=False, vtk=True, plots=True)
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("flow_length_m", "charge_volume_m3", "final_gap_m", "mould_width_m",
                "charge_volume_error", "seconds"):
        assert key in s
    assert abs(s["charge_volume_error"]) < 1e-3
    assert s["final_gap_m"] == pytest.approx(3e-3)
    assert s["mould_width_m"] == pytest.approx(0.6)
    expected = s["charge_volume_m3"] / (s["mould_width_m"] * s["final_gap_m"])  # 0.4 m
    assert s["flow_length_m"] == pytest.approx(expected, rel=0.02)
    assert (tmp_path / "force.csv").is_file() and (tmp_path / "fill_pattern.png").is_file()
    assert (tmp_path / "case" / "case.foam").is_file() and (tmp_path / "case" / "VTK").is_dir()
    assert not s["filled"] and res.history["force"][-1] > 0


def test_weld_line_short_shot_and_wall_contact(tmp_path):
    """Two discs meet on x = 0.15 (weld line) while a strip squeezed against the walls fills;
    the run stops before the end of the stroke (short shot)."""
    mould = rectangle(0, 0, 0.3, 0.2, "box")
    charges = (Charge(disc(0.1, 0.1, 0.03, "disc A"), plies=3), Charge(disc(0.2, 0.1, 0.03, "disc B"), plies=3),
               Charge(rectangle(0.0, 0.0, 0.3, 0.02, "wall strip"), plies=2))
    press = Press.constant_speed(6e-3, 1.8e-3, 2e-3)
    # the discs meet when R0 sqrt(h0/h) = 50 mm, h = 2.16 mm, i.e. t = 1.92 s; stop at h = 2.0 mm
    sc = MouldScene(mould, charges, press, cell_size=2.5e-3, stop_time=2.0, n_writes=4)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=True)
    s = res.summary
    assert s["short_shot"] and s["final_gap_m"] == pytest.approx(2e-3, rel=1e-6)
    assert abs(s["charge_volume_error"]) < 1e-6
    # weld: two circles of R = 30 mm sqrt(6/2) = 52 mm, 100 mm apart, would overlap over a chord
    # of 2 sqrt(R² − 50²) = 28 mm; the merged front fills the cusp, so the weld line is longer,
    # but it stays well below the discs' diameter (measured: 40 mm at 2.5 mm cells)
    chord = 2 * math.sqrt(0.03**2 * 3 - 0.05**2)
    assert chord <= s["weld_line_length_m"] <= 2 * chord
    assert s["p_seg_mean"] >= 0 and s["max_force_N"] > 0


@pytest.mark.openfoam(solvers=["smcHeleShawFoam", "smcSqueezeFoam"])
def test_gap_averaged_force_matches_the_resolved_solver(tmp_path):
    """Common radial squeeze (R0 = 50 mm filling the platens, 6 → 3 mm at 1 mm/s, Newtonian):
    the gap-averaged force at the states (R0, h, ḣ) vs the resolved solver's, within 5 %
    (measured 0.7–2.2 %; the spreading-charge comparison is the next test and
    benchmarks/hele_shaw_vs_resolved.py)."""
    from smcflow.foam.squeeze import SqueezeSetup, run_squeeze

    card = dataclasses.replace(default_card(), HK=0.0)
    rs = run_squeeze(SqueezeSetup(mu=card.mu, h0=H0, h_end=H_END, R0=R0, speed=SPEED, platen_radius=None,
                                  cells_gap=10, writes=1), tmp_path / "resolved", progress=False)
    for k, g in enumerate((5.5e-3, 4e-3, 3.2e-3)):
        L = 1.3 * R0
        sc = MouldScene(rectangle(0, 0, L, L, "quarter"),
                        (Charge(sector(0, 0, R0, 0, math.pi / 2, "quarter disc"), plies=1, ply_thickness=g),),
                        Press.constant_speed(g, 0.99 * g, SPEED), card, cell_size=2.5e-3, friction="none",
                        n_writes=1)
        res = run(sc, tmp_path / f"hs{k}", progress=False, vtk=False, plots=False)
        F_hs = 4 * res.history["force"][0]
        F_res = float(np.interp((H0 - g) / SPEED, rs.time, rs.force))
        assert F_hs == pytest.approx(F_res, rel=0.05), (g, F_hs, F_res)


def test_mirror_symmetry_and_conservation_with_random_charges(tmp_path):
    """Invariants: mirroring the scene (x → L − x) leaves the force history unchanged (to the
    linear solver's tolerance), and the material volume is conserved, for random discs and a
    polygon charge of random ply counts placed by an explicit numpy Generator."""
    from smcflow.plane import polygon

    L, W = 0.24, 0.16
    outs = []
    for mirrored in (False, True):
        rng = np.random.default_rng(7)
        charges = []
        for k in range(3):
            cx, cy = rng.uniform(0.04, L - 0.04), rng.uniform(0.04, W - 0.04)
            cx = L - cx if mirrored else cx
            charges.append(Charge(disc(cx, cy, rng.uniform(0.01, 0.025), f"disc {k}"), plies=int(rng.integers(1, 4))))
        # a corner triangle with generic vertices (no sub-sample of cell_fractions on its edges:
        # mirrored floating-point coordinates would decide such ties differently)
        tri = np.array([[0.0, 0.0], [rng.uniform(0.04, 0.06), 0.0], [0.0, rng.uniform(0.04, 0.06)]])
        if mirrored:
            tri[:, 0] = L - tri[:, 0]
        charges.append(Charge(polygon(tri, "corner triangle"), plies=3))
        sc = MouldScene(rectangle(0, 0, L, W, "box"), tuple(charges), Press.constant_speed(13e-3, 2.5e-3, 4e-3),
                        cell_size=4e-3, n_writes=1)  # overlapping charges stack: start above 12 mm
        outs.append(run(sc, tmp_path / str(mirrored), progress=False, vtk=False, plots=False))
    a, b = outs
    assert len(a.history["time"]) == len(b.history["time"])
    assert np.allclose(a.history["force"], b.history["force"], rtol=1e-6)
    for r in outs:
        assert abs(r.summary["charge_volume_error"]) < 1e-6


def test_charges_of_different_ply_counts_are_touched_in_turn(tmp_path):
    """A 3-ply and a 1-ply disc: the platen reaches the thin one at h = 2 mm only, so at the end
    (1.5 mm) the material strain ε = ln(h_contact/h) (Eq. (4.13)) is ln(6/1.5) in the thick
    disc and ln(2/1.5) in the thin one. The log increments are integrated exactly; the thin
    disc's cells join the full region one step after the touch with ln(α) of strain taken since,
    and the share of the overshoot they expel in that step leaves with the pre-touch state:
    measured error 8e-5 relative, tolerance 1e-3 (thick disc, touched at the start: 1e-9)."""
    from smcflow.foam.hele_shaw import read_field, time_names

    charges = (Charge(disc(0.06, 0.06, 0.02, "thick"), plies=3), Charge(disc(0.2, 0.06, 0.03, "thin"), plies=1))
    sc = MouldScene(rectangle(0, 0, 0.28, 0.12, "box"), charges, Press.constant_speed(6e-3, 1.5e-3, 3e-3),
                    cell_size=4e-3, n_writes=1)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=False)
    case = res.case_dir
    n = res.summary["n_cells"]
    last = time_names(case)[-1]
    alpha, eps, tag = (read_field(case, last, f, n) for f in ("alpha.charge", "eps", "tag"))
    from smcflow.plane import plane_mesh
    xy = plane_mesh(sc.mould, sc.cell_size).centres
    # cores whose material lay inside the discs (not the staircase rims) when it was touched
    for label, h_contact, centre in ((1, 6e-3, (0.06, 0.06)), (2, 2e-3, (0.2, 0.06))):
        core = (np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]) < 0.02) & (alpha > 0.999)
        assert core.sum() > 10 and np.all(np.abs(tag[core] - label) < 1e-9)
        rtol = 1e-9 if label == 1 else 1e-3
        assert np.allclose(eps[core], math.log(h_contact / 1.5e-3), rtol=rtol), (label, eps[core].min(), eps[core].max())
    assert abs(res.summary["charge_volume_error"]) < 1e-6


@pytest.mark.openfoam(solvers=["smcHeleShawFoam", "smcSqueezeFoam"])
def test_spreading_squeeze_matches_the_resolved_solver(tmp_path):
    """Issue 7, item 3, on a short spreading stroke: disc R0 = 50 mm in larger platens, 6.4 → 5.4 mm
    at 0.5 mm/s, LF-SMC-30 with H K lowered to 7000 Pa·s and C = 0 so that the regime number is
    M0 = p_m(0)/τ# ≈ 2–3 and p_seg is informative (with the card's H K, M ≈ 0.01 and p_seg ≈ 1).
    Resolved: smcSqueezeFoam on its spreading mesh (rim = free front), 8 cells across the gap,
    40 steps; gap-averaged: quarter disc, 2.5 mm cells. Compared at five gaps after the first 5 %
    of the stroke:

    * force, gap-averaged vs resolved: 5 % (issue 7; measured 0.6–1.4 %);
    * front radius, fill-fraction area √(4A/π) vs the resolved wetted platen: 2 % (measured 0.02 %);
    * charge-mean p_seg (Eq. (5.2)): gap-averaged vs resolved within 0.025 absolute (measured
      ≤ 0.014, the resolved value is high by the first steps' start-up), gap-averaged vs the
      disc closed form [2 − (2 + M0) e^(−M0)]/M0 within 0.005 (measured ≤ 0.001);
    * max p_seg → 1 at the front (p_m → 0) in both: ≥ 0.9 (measured 1.0 and 0.96).
    """
    from smcflow.foam.hele_shaw import read_field, time_names
    from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, run_squeeze, squeeze_diagnostics

    h0, h_end, v = 6.4e-3, 5.4e-3, 0.5e-3
    card = dataclasses.replace(default_card(), HK=7000.0, C=0.0)
    s = SqueezeSetup(mu=card.mu, h0=h0, h_end=h_end, R0=R0, speed=v, density=card.density, spread=True,
                     friction=FrictionSetup.from_card(card, evolution=False, segregation=False),
                     cells_gap=8, steps=40, writes=1)
    rs = run_squeeze(s, tmp_path / "resolved", progress=False)
    d = squeeze_diagnostics(s, rs.case_dir)
    L = 1.3 * R0 * math.sqrt(h0 / h_end)
    sc = MouldScene(rectangle(0, 0, L, L, "quarter platen"),
                    (Charge(sector(0, 0, R0, 0, math.pi / 2, "quarter disc"), plies=1, ply_thickness=h0),),
                    Press.constant_speed(h0, h_end, v), card, cell_size=2.5e-3, friction="evolving", n_writes=2)
    hs = run(sc, tmp_path / "gap_averaged", progress=False, vtk=False, plots=False)
    h = hs.history

    def at(gap_src, y, g):
        order = np.argsort(gap_src)
        return float(np.interp(g, np.asarray(gap_src)[order], np.asarray(y)[order]))

    for g in np.linspace(h0 - 0.05 * (h0 - h_end), h_end + 0.05 * (h0 - h_end), 5):
        F_hs, F_res = at(h["gap"], 4 * h["force"], g), at(rs.gap, rs.force, g)
        assert F_hs == pytest.approx(F_res, rel=0.05), (g, F_hs, F_res)
        R_hs = at(h["gap"], np.sqrt(4 * h["contact_area"] / np.pi), g)
        R_res = at(d["gap_m"], d["front_radius_m"], g)
        assert R_hs == pytest.approx(R_res, rel=0.02), (g, R_hs, R_res)
        ps_hs, ps_res = at(h["gap"], h["p_seg_mean"], g), at(d["gap_m"], d["mean_p_seg"], g)
        R = R0 * math.sqrt(h0 / g)
        M0 = 3 * card.mu * R**2 / (g**2 * card.HK * card.eps_hash)  # p_m(0)/τ#, Eqs. (4.28), (4.11), (5.1)
        ps_closed = (2 - (2 + M0) * math.exp(-M0)) / M0
        assert 0.3 < ps_closed < 0.9  # the regime the check is about: neither all-flowing nor all-stuck
        assert abs(ps_hs - ps_res) < 0.025, (g, ps_hs, ps_res)
        assert abs(ps_hs - ps_closed) < 0.005, (g, ps_hs, ps_closed)
    last = time_names(hs.case_dir)[-1]
    n = hs.summary["n_cells"]
    alpha, p_seg = (read_field(hs.case_dir, last, f, n) for f in ("alpha.charge", "pSeg"))
    assert p_seg[alpha > 0].max() >= 0.9 and d["max_p_seg"][-1] >= 0.9


def test_written_regime_fields_obey_5_2_in_every_cell(tmp_path):
    """Issue 15: the model class's rules, written the same way everywhere. A 3-ply disc touched
    at the start and a 1-ply disc the platen reaches only at h = 2 mm: at a write time between,
    the untouched disc and the empty mould carry no friction (τ# = 0) and are written as the
    friction-free limit M = Mmax = 1e3, p_seg = (M + 1) e^(−M) = 0 — never M = 0 with p_seg = 0
    against (5.2). Everywhere p_seg = (M + 1) e^(−M) to 1e-9 and 0 ≤ p_seg ≤ 1."""
    from smcflow.foam.hele_shaw import read_field, time_names

    charges = (Charge(disc(0.06, 0.06, 0.02, "thick"), plies=3), Charge(disc(0.2, 0.06, 0.03, "thin"), plies=1))
    sc = MouldScene(rectangle(0, 0, 0.28, 0.12, "box"), charges, Press.constant_speed(6e-3, 2.5e-3, 3e-3),
                    cell_size=5e-3, n_writes=2)
    res = run(sc, tmp_path, progress=False, vtk=False, plots=False)
    case, n = res.case_dir, res.summary["n_cells"]
    last = time_names(case)[-1]
    M, ps, tau, contact = (read_field(case, last, f, n) for f in ("M", "pSeg", "tauHash", "contact"))
    np.testing.assert_allclose(ps, (M + 1) * np.exp(-M), rtol=0, atol=1e-9)
    assert ps.min() >= 0 and ps.max() <= 1
    idle = contact <= 1e-12
    assert idle.sum() > 10                                       # the thin disc and the empty mould
    assert np.all(tau[idle] == 0) and np.all(M[idle] == 1e3) and np.all(ps[idle] == 0)
    assert np.all(tau[~idle] > 0)
