"""The VoF option of smcSqueezeFoam (charge disc inside larger platens, air around it).

Qualitative by design (docs/model.md §1): with no-slip platens the contact line moves by
numerical slip only, so the wetted radius lags the volume radius and the force is low. What is
checked: MULES conserves the charge volume (≤ 0.1 % [4e-11]), alpha stays in [0, 1], the front
advances, and the force has Stefan's magnitude early in the stroke (within 10 % [3.5 %]).
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.foam.squeeze import (SqueezeSetup, read_internal_field, run_squeeze, squeeze_diagnostics,
                                  write_times)
from smcflow.rheology import squeeze_force_at_gaps

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])


def test_vof_front_conserves_the_charge(tmp_path):
    s = SqueezeSetup(mu=1000.0, h0=6e-3, h_end=4.5e-3, R0=0.05, speed=1e-3, cells_gap=8, steps=20,
                     platen_radius=0.07)
    r = run_squeeze(s, tmp_path / "vof", progress=False)
    d = squeeze_diagnostics(s, r.case_dir)
    assert abs(d["charge_volume_drift"]) <= 1e-3
    assert d["charge_volume_m3"][0] == pytest.approx(np.pi * 0.05 ** 2 * 6e-3, rel=2e-3)
    front = np.asarray(d["front_radius_m"])
    assert front[-1] > front[0] + 1e-3
    for t in write_times(r.case_dir):
        a = read_internal_field(r.case_dir, t, "alpha.charge")
        assert a.min() >= -1e-6 and a.max() <= 1 + 1e-6   # flux divergence-free to solver tolerance
    F = squeeze_force_at_gaps(r.gap, mu=1000.0, h0=6e-3, R0=0.05, speed=1e-3, fill=False)
    assert abs(r.force[0] / F[0] - 1) <= 0.10
