"""Segregation moves the fibres and leaves the evolution law alone (issue 13 item 3).

smcSqueezeFoam, homogeneous spreading squeeze of the Table 4.2 material (LF-SMC-30). The
friction model of every cell is the same with segregation on or off (its local bundle fraction
and strain since contact); segregation only transports φ. Hence:

* with the slip of the segregated states switched off, segregation on = off to 1e-6;
* with p_seg ≈ 0 everywhere (M ≫ 1: a viscous charge with a weak network), on = off within 1 %.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from smcflow.calibration.synthetic import SERIES
from smcflow.foam.squeeze import (FrictionSetup, SqueezeSetup, read_internal_field, read_squeeze_log,
                                  run_squeeze, write_times)
from smcflow.rheology import card_from_fit

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])


def _card():
    s = SERIES["LF-SMC-30_0.5mm_s"]
    mu, mu0, k0, h0, R0 = s.means
    card = card_from_fit(s.material, mu, mu0, k0, h0, s.speed, s.fiber_length, s.bundle_width,
                         s.bundle_thickness, s.fiber_fraction, s.density)
    return card, h0, R0, s.speed


def _pair(tmp_path, card, h0, R0, v, **fr_kw):
    out = {}
    for seg in (False, True):
        fr = dataclasses.replace(FrictionSetup.from_card(card, segregation=seg), **fr_kw)
        s = SqueezeSetup(mu=card.mu, h0=h0, h_end=3.0e-3, R0=R0, speed=v, density=card.density,
                         spread=True, friction=fr, cells_gap=8, steps=10)
        out[seg] = (s, run_squeeze(s, tmp_path / f"seg{int(seg)}", progress=False))
    return out


def test_segregation_without_slip_equals_no_segregation(tmp_path):
    card, h0, R0, v = _card()
    runs = _pair(tmp_path, card, h0, R0, v, slip=False)
    f_off, f_on = runs[False][1].force, runs[True][1].force
    assert np.max(np.abs(f_on / f_off - 1.0)) <= 1e-6
    # the fibres stayed homogeneous: they ride the plug (mean) kinematics, which the spreading
    # mesh follows, so φ = φ0 exactly (written with 10 digits)
    case = runs[True][1].case_dir
    phi = read_internal_field(case, write_times(case)[-1], "phiFibre")
    assert np.max(np.abs(phi - card.phi)) <= 1e-9


def test_segregation_with_p_seg_near_zero_equals_no_segregation(tmp_path):
    """M ≫ 1: μ = 10⁵ Pa·s against H·K/10⁴ [mean p_seg over the charge ≈ 2e-2 at the first step, < 1e-2 after]."""
    card, h0, R0, v = _card()
    weak = card.replace(mu=1e5, HK=card.HK * 1e-4)
    runs = _pair(tmp_path, weak, h0, R0, v)
    f_off, f_on = runs[False][1].force, runs[True][1].force
    assert np.max(np.abs(f_on / f_off - 1.0)) <= 0.01
    log = read_squeeze_log(runs[True][1].case_dir)
    assert np.max(log["mean_p_seg"]) < 0.05 and np.max(log["mean_p_seg"][1:]) < 1e-2


# --- the force difference, field by field (benchmarks/segregation_fields.py) ---------------------------

def _segregation_fields():
    """The field-by-field analysis of ``benchmarks/segregation_fields.py`` (one implementation)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "segregation_fields.py"
    spec = importlib.util.spec_from_file_location("segregation_fields", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_force_difference_is_the_fibre_accumulation_under_the_same_law(tmp_path):
    """Segregation on vs off (slip on, 6.4 → 3.0 mm, 8 cells across the gap, 10 steps).

    At every write time, each run's platen force recomputed from its own written fields — ε# and
    τ# = H K ε# ε̇ by the one law (smcflow.rheology.evolution) from the written φ, plus the written
    viscous pressure p on the platen cells — equals the solver's ``forces`` (pressure part) to 1e-8
    [measured 4e-10], and the written ε#, τ# equal the law of the written φ to 1e-8 [6e-10]. The
    difference ΔF closes as ΔF_φ (φ of the on run put through the law, the rest of the off run)
    + ΔF_p (viscous pressure: 0, p does not depend on the fibres) + ΔF_visc (0) to 1e-7 of F
    [measured < 1e-9]; ΔF_φ is the sum of the accumulation (φ up, inside the initial footprint)
    and the depletion (φ down at the spread front, where the network lets go). ΔF itself is
    not small [+3.0 kN of 16 kN at 3.0 mm], so the checks can fail.
    """
    sf = _segregation_fields()
    card, h0, R0, v = _card()
    runs = _pair(tmp_path, card, h0, R0, v)
    setup = runs[False][0]
    rows = sf.analyse(card, setup, runs[False][1].case_dir, runs[True][1].case_dir)
    assert len(rows) >= 4
    for r in rows:
        F = r["F_solver_off_N"]
        for tag in ("off", "on"):
            assert r[f"F_fields_{tag}_N"] == pytest.approx(r[f"F_solver_pressure_{tag}_N"], rel=1e-8)
            assert r[f"eps_hash_law_err_{tag}"] <= 1e-8 and r[f"tau_law_err_{tag}"] <= 1e-8
        assert abs(r["dF_p_N"]) <= 1e-9 * F and abs(r["dF_viscous_N"]) <= 1e-9 * F
        assert abs(r["dF_remainder_N"]) <= 1e-7 * F
        assert r["dF_phi_accumulation_N"] + r["dF_phi_depletion_N"] == pytest.approx(r["dF_phi_N"], rel=1e-9,
                                                                                     abs=1e-9 * F)
        assert r["dF_phi_accumulation_N"] > 0 > r["dF_phi_depletion_N"]
    last = rows[-1]
    print(f"\nh = {last['gap_m'] * 1e3:.2f} mm: F_off {last['F_solver_off_N']:.1f} N, F_on {last['F_solver_on_N']:.1f} N, "
          f"dF {last['dF_N']:.1f} N = dF_phi {last['dF_phi_N']:.1f} (accumulation {last['dF_phi_accumulation_N']:.1f}, "
          f"depletion {last['dF_phi_depletion_N']:.1f}) + dF_p {last['dF_p_N']:.2g} + remainder {last['dF_remainder_N']:.2g}")
    assert last["dF_N"] > 0.05 * last["F_solver_off_N"]


def test_squeeze_with_segregation_prints_no_comparison_against_the_homogeneous_closed_form(tmp_path):
    """``smcflow squeeze --segregation``: no ``max |F/F_ref − 1|`` line and no reference in the JSON
    (the closed form holds for a homogeneous charge, (4.9)); without segregation the line is there."""
    import json
    import subprocess
    import sys

    out = {}
    for flag in ("--segregation", "--no-segregation"):
        js = tmp_path / f"{flag}.json"
        r = subprocess.run([sys.executable, "-m", "smcflow.cli.main", "squeeze", "--material", "smcflow:LF-SMC-30",
                            "--h0", "6.4mm", "--h-end", "5mm", "--R0", "51.3mm", "--speed", "0.5mm/s", flag,
                            "--cells-gap", "4", "--steps", "4", "--out", str(tmp_path / flag), "--quiet",
                            "--json", str(js)], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out[flag] = (r.stdout + r.stderr, json.loads(js.read_text()))
    text, doc = out["--segregation"]
    assert "max |F/F_ref" not in text and "no closed-form comparison" in text
    assert doc["reference_force_N"] is None and doc["relative_deviation"] is None
    assert doc["max_abs_deviation_R_over_h_ge_10"] is None and doc["parameters"]["segregation"] is True
    text, doc = out["--no-segregation"]
    assert "max |F/F_ref - 1|" in text and doc["reference_force_N"] is not None
