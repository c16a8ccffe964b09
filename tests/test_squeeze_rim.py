"""Issue 15: no negative pressure at the rim of the resolved squeeze.

The review of issue 15 found p and pPlaten dipping to −1.8 kPa in the last radial column of a
6.4 → 4.0 mm LF-SMC-30 run. With the current solver (p = 0 on the rim face, the plug transport
and the viscous pressure p = p_m − τ# of docs/model.md §2) the last column holds the pressure of
the Poiseuille flow half a cell inside the rim, which is positive; measured on 6.4 → 4.0 mm with 10
cells across the gap and 48 steps, spreading and filling, with and without segregation: min p
1.4–6.7 kPa at the last column. This test guards it on a shorter stroke, for the spreading charge
(rim = free front) and the charge filling the platens (rim = outlet), at every write time.
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, read_internal_field, run_squeeze, write_times
from smcflow.rheology import default_card

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])


@pytest.mark.parametrize("spread", [True, False], ids=["spreading", "filling"])
def test_pressure_is_not_negative_at_the_rim(tmp_path, spread):
    card = default_card()
    s = SqueezeSetup(mu=card.mu, h0=6.4e-3, h_end=5.0e-3, R0=0.05, speed=0.5e-3, density=card.density,
                     spread=spread, friction=FrictionSetup.from_card(card, evolution=True, segregation=True),
                     cells_gap=6, steps=14, writes=2)
    r = run_squeeze(s, tmp_path, progress=False)
    times = write_times(r.case_dir)
    assert len(times) == 2
    for t in times:
        p = read_internal_field(r.case_dir, t, "p").reshape(s.cells_gap, -1)
        pp = read_internal_field(r.case_dir, t, "pPlaten").reshape(s.cells_gap, -1)
        scale = np.abs(p).max()
        assert p.min() >= -1e-9 * scale, (t, p.min(), np.unravel_index(np.argmin(p), p.shape))
        assert pp.min() >= -1e-9 * scale, (t, pp.min())
        # the last column: positive and below its inner neighbour (p falls towards the rim)
        assert np.all(p[:, -1] > 0) and np.all(p[:, -1] < p[:, -2])
