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
