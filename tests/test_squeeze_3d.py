"""smcSqueezeFoam on a full 3D mesh (issue 6): quarter of a square charge filling square platens.

Mesh: hexahedra on [0, a]² × [0, h], a = 50 mm, symmetry planes x = 0 and y = 0
(``geometry="3d"`` of :class:`smcflow.foam.squeeze.SqueezeSetup`), the outer sides at p = 0.

Reference (Newtonian, no slip, lubrication limit a/h ≫ 1, here a/h = 8.3 … 17): the gap-
averaged pressure solves ∇²p = −12 μ v/h³ on the square of side L = 2a with p = 0 on its
sides (Reynolds equation, the square analogue of the disc's (4.28)); its double sine series
integrates to

    F = (12 μ v / h³) L⁴ (64/π⁶) Σ_{m,n odd} 1/(m² n² (m² + n²))   (= 0.4217 μ v L⁴/h³).

Tolerances: |F/F_ref − 1| ≤ 3 % on 12 × 25 × 25 cells [0.9 … 2.2 %, error falling with the
mesh: 9–10 % on 6 × 12 × 12]; friction adds exactly μ# ε̇ L² (Eq. (4.12): the friction stress
is uniform and carried to the platens), to 1e-6 relative; 2 MPI ranks = serial within 0.5 %.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from smcflow.errors import InputError
from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, run_squeeze
from smcflow.rheology import default_card

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])

BASE = dict(mu=1000.0, h0=6e-3, h_end=3e-3, R0=0.05, speed=1e-3, geometry="3d")


def square_plate_force(gap, mu, a, v, terms=400):
    """Lubrication squeeze force of a square plate of side 2a (double sine series)."""
    m = np.arange(1, 2 * terms, 2, dtype=float)[:, None]
    n = m.T
    S = np.sum(1.0 / (m ** 2 * n ** 2 * (m ** 2 + n ** 2)))
    return 12.0 * mu * v / np.asarray(gap) ** 3 * (2 * a) ** 4 * 64.0 / math.pi ** 6 * S


def test_square_plate_series_is_the_known_coefficient():
    """Series check: F h³/(μ v L⁴) = 0.4217 (classical square-plate value), 1e-3 relative."""
    F = square_plate_force(1.0, 1.0, 0.5, 1.0)
    assert F == pytest.approx(0.4217, rel=1e-3)


def test_3d_newtonian_squeeze_matches_square_plate_law_and_converges(tmp_path):
    errs = {}
    for cg, nr in ((6, 12), (12, 25)):
        s = SqueezeSetup(**BASE, cells_gap=cg, cells_radial=nr, steps=4)
        r = run_squeeze(s, tmp_path / f"n{cg}", progress=False)
        assert np.all(np.isfinite(r.force)) and len(r.force) == 4
        errs[cg] = np.abs(r.force / square_plate_force(r.gap, s.mu, s.R0, s.speed) - 1.0)
    assert np.all(errs[12] < errs[6]), errs
    assert np.max(errs[12]) <= 0.03, errs[12]


def test_3d_friction_adds_mu_hash_eps_dot_area_and_runs_on_two_ranks(tmp_path):
    card = default_card()
    fr = FrictionSetup.from_card(card, evolution=False)
    s0 = SqueezeSetup(**BASE, cells_gap=6, cells_radial=12, steps=4)
    s1 = SqueezeSetup(**BASE, cells_gap=6, cells_radial=12, steps=4, friction=fr)
    newt = run_squeeze(s0, tmp_path / "newt", progress=False)
    fric = run_squeeze(s1, tmp_path / "fric", progress=False)
    eps_dot = s1.speed / fric.gap
    expected = fr.HK * fr.eps_hash0 * eps_dot * (2 * s1.R0) ** 2
    np.testing.assert_allclose(fric.force - newt.force, expected, rtol=1e-6)
    par = run_squeeze(s1, tmp_path / "par", parallel=2, progress=False)
    assert np.max(np.abs(par.force / fric.force - 1.0)) <= 0.005


@pytest.mark.parametrize("extra", [dict(spread=True), dict(platen_radius=0.2)])
def test_3d_is_only_written_for_a_charge_filling_the_platens(extra):
    with pytest.raises(InputError, match="geometry '3d'"):
        SqueezeSetup(**BASE, **extra)
