"""Issue 13 floor at the resolved level: a card from the fit reproduces the calibrated (4.13).

For the Table 4.2, 4.3 and 4.5 means (LF-SMC-30, CF-SMC-50, HP-SMC-26 at 0.5 mm/s), the
Table 4.4 means (CF-SMC-50 at 1 mm/s, k0 < 0) and an LF-SMC-30 variant with k0 = −1.5 τ0#
(C < 0), smcSqueezeFoam at the defaults of ``smcflow squeeze --fidelity resolved
--no-segregation`` (spreading mesh, 20 cells across the gap, 40 steps) follows
F = πR²[(3/2)(R/h)² μ ε̇ + μ0# ε̇0 − k0 ε] from the table's h0 to 1.8 mm within 5 %
[measured 0.3–1.1 %; a run twice finer in space and time differs from the default by
0.2–0.8 % of the peak force].
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.calibration.synthetic import SERIES
from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, run_squeeze
from smcflow.rheology import card_from_fit

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])

MATERIALS = {"Table 4.2 LF-SMC-30": ("LF-SMC-30_0.5mm_s", None),
             "Table 4.3 CF-SMC-50": ("CF-SMC-50_0.5mm_s", None),
             "Table 4.5 HP-SMC-26": ("HP-SMC-26_0.5mm_s", None),
             "Table 4.4 CF-SMC-50 k0<0": ("CF-SMC-50_1mm_s", None),
             "LF-SMC-30 k0=-1.5 tau0#": ("LF-SMC-30_0.5mm_s", -1.5)}


@pytest.mark.parametrize("name", list(MATERIALS))
def test_resolved_default_reproduces_4_13_over_the_stroke(tmp_path, name):
    key, k0_over_tau0 = MATERIALS[name]
    s = SERIES[key]
    mu, mu0, k0, h0, R0 = s.means
    if k0_over_tau0 is not None:
        k0 = k0_over_tau0 * mu0 * s.speed / h0
    card = card_from_fit(s.material, mu, mu0, k0, h0, s.speed, s.fiber_length, s.bundle_width,
                         s.bundle_thickness, s.fiber_fraction, s.density)
    setup = SqueezeSetup(mu=card.mu, h0=h0, h_end=1.8e-3, R0=R0, speed=s.speed, density=card.density,
                         spread=True, friction=FrictionSetup.from_card(card, segregation=False),
                         cells_gap=20, steps=40)
    r = run_squeeze(setup, tmp_path / "run", progress=False)
    h = r.gap
    R = R0 * np.sqrt(h0 / h)
    eps = np.log(h0 / h)
    ref = np.pi * R**2 * (1.5 * (R / h) ** 2 * mu * s.speed / h + mu0 * s.speed / h0 - k0 * eps)
    assert h[-1] == pytest.approx(1.8e-3, rel=1e-6)
    assert np.max(np.abs(r.force / ref - 1.0)) < 0.05
