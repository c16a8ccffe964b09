"""Contact-force statistics over 20 realizations at φ = 30 % against Eqs. (3.31) and (3.27).

Realization sizes (chosen for the test budget; the 600-bundle beam series are in
benchmarks/results/compaction_beam_statistics.md):

* shear model: the thesis' own setup, 600 bundles 25 × 1 × 0.1 mm on a 50 mm torus, 20 seeds;
* Timoshenko Ψ = 0.3 and Ψ = 0.126 (E = 1000 GPa, the thesis' "bending" series, Fig. 3.19):
  150 bundles on 50 mm, 6 seeds.

Measured (benchmarks/compaction_beam_statistics.py, 20 seeds unless said):

* shear, N = 600: mean force 1.078 ± 0.064 × (3.31) with φ* the numerical bulky fraction — the
  thesis' claim holds. The pooled normalised forces are *narrower* than exponential (cv ≈ 0.83,
  KS ≈ 0.08): the claim KS < 0.05 is asserted as a strict xfail.
* beams at the true φ = 30 %, N = 600: Ψ = 0.3 1.22 ± 0.12, Ψ = 0.126 1.51 ± 0.19 (10 seeds),
  KS 0.032 and 0.008 (the exponential law holds for beams). The departure is physical, not a
  solver artefact: a beam bundle can tilt rigidly, so the stack carries **no load at all** up to
  the rigid-motion bound φ_c ≈ 2.2 φ* (a linear programme independent of the solver gives the same
  onset, test below); the force then rises faster than (3.31) and crosses it near φ ≈ 0.2. At
  N = 150 the stack is ~5 thicknesses high at 30 % and even the shear model is 1.6 × (3.31).
* the thesis' own procedure (Appendix I: top platen 2e above the stack, φ computed without that
  clearance, so its nominal 30 % is a true 27 % for 600 bundles) reproduces its claim: ratios
  0.956 (shear), 0.986 (Ψ = 0.3), 1.128 (Ψ = 0.126) at N = 600, 0.924 for Ψ = 0.3 at N = 150
  (tested below).
"""
import numpy as np
import pytest

from smcflow.compaction import BeamModel, build_mesh, compact, rigid_motion_bound
from smcflow.mesostructure import generate_stack
from smcflow.statmech import fit_forces, mean_contact_force

L_B, W_B, E_B, G = 25e-3, 1e-3, 0.1e-3, 1e9
REALIZATIONS = 20


def series(n, size, model, realizations=REALIZATIONS):
    ratios, pooled = [], []
    for seed in range(realizations):
        s = generate_stack(n, L_B, W_B, E_B, size, seed=1000 + seed)
        r = compact(s, model, 0.30)
        f = r.final.contact_forces
        # the invariants hold on every realization too: no tension, no penetration beyond round-off
        # (measured: 1e-12 e for shear, up to 3e-9 e for Timoshenko after ~5 000 updated events)
        assert r.final.gap.min() >= -1e-8 * E_B
        assert r.final.force.min() >= -1e-9 * r.final.force.max()
        phi0 = float(r.mesh.phi(0.0))
        e = model.young_modulus if model.kind != "shear" else np.inf
        ratios.append(f.mean() / mean_contact_force(0.30, phi0, L_B, W_B, E_B, G, e))
        pooled.append(f / f.mean())
    return np.array(ratios), fit_forces(np.concatenate(pooled))


@pytest.fixture(scope="module")
def shear_series():
    return series(600, 50e-3, BeamModel("shear", G))


@pytest.mark.slow
def test_shear_600_bundles_20_realizations(shear_series):
    ratios, fit = shear_series
    assert abs(ratios.mean() - 1) < 0.15, ratios
    # documented departure from the exponential law: narrower distribution
    assert fit.ks < 0.10 and 0.75 < fit.cv < 1.0 and fit.tail_fraction < np.exp(-3)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured departure (issue 4): the pooled normalised shear forces are "
                   "narrower than the exponential law (3.27), cv ~0.85, KS ~0.08")
def test_shear_forces_exponential_law_ks_below_0_05(shear_series):
    # the thesis' claim (maximum entropy, Eq. (3.27)): the pooled normalised forces follow exp(−f/f#)
    _, fit = shear_series
    assert fit.ks < 0.05, fit


BEAM_REALIZATIONS = 6   # the thesis' claim fails by ~2x here, so fewer seeds say as much, cheaper


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured departure (issue 4): at the true phi = 30 % and N = 150 the beam "
                   "models' mean force is ~2.3x (Psi = 0.3) and ~3.7x (Psi = 0.126) Eq. (3.31): beams carry no load "
                   "below the rigid-motion bound phi_c ~ 2 phi*, then rise faster than (3.31), and the stack is ~5e "
                   "thick (the shear model is 1.6x there too)")
@pytest.mark.parametrize("young", [5.625e12, 1e12], ids=["psi0.3", "psi0.126"])
def test_timoshenko_150_bundles_mean_force_eq_3_31(young):
    ratios, fit = series(150, 50e-3, BeamModel("timoshenko", G, young), BEAM_REALIZATIONS)
    # the thesis' claim, as for the shear model: mean force within 15 % of (3.31)
    assert abs(ratios.mean() - 1) < 0.15, ratios


@pytest.mark.parametrize("young", [5.625e12, 1e12], ids=["psi0.3", "psi0.126"])
def test_beam_load_onset_is_the_rigid_motion_bound(young):
    """Beams (free rotation) carry no load until rigid tilts can no longer absorb the platen travel."""
    s = generate_stack(150, L_B, W_B, E_B, 50e-3, seed=1000)
    mesh = build_mesh(s)
    phi_c = float(mesh.phi(rigid_motion_bound(mesh)))
    phi0 = float(mesh.phi(0.0))
    assert phi_c > 1.5 * phi0  # measured 1.96 φ* here (2.12–2.41 φ* at N = 600)
    # translations only (the shear model's rigid mode): no travel at all
    assert rigid_motion_bound(mesh, rotation=False) == pytest.approx(0.0, abs=1e-9 * E_B)
    r = compact(s, BeamModel("timoshenko", G, young), 1.05 * phi_c, record_phi=[0.995 * phi_c], mesh=mesh)
    scale = G * W_B * E_B * E_B / L_B  # GSe/l, the force scale of (3.31)
    below, above = r.states
    assert below.platen_force < 1e-8 * scale
    assert above.platen_force > 1e-3 * scale
    onset = r.phi[np.flatnonzero(r.platen_force > 1e-6 * r.platen_force[-1])[0]]
    assert (1 - 1e-5) * phi_c <= onset < 1.005 * phi_c  # LP tolerance ~1e-7 below
    # the shear model (translation only) is loaded from the bulky state on
    rs = compact(s, BeamModel("shear", G), 1.05 * phi0, mesh=mesh)
    assert rs.final.platen_force > 1e-3 * scale


@pytest.mark.slow
def test_timoshenko_thesis_procedure_meets_eq_3_31():
    """The thesis' claim, tested with its own procedure (Appendix I, I.6–I.7): top platen 2e above the
    stack, φ computed without that clearance, so its nominal 30 % is the true 1/(2eA/V + 1/0.3)."""
    ratios = []
    for seed in range(1000, 1006):
        s = generate_stack(150, L_B, W_B, E_B, 50e-3, seed=seed)
        mesh = build_mesh(s)
        phi0 = float(mesh.phi(0.0))
        phi_true = 1.0 / (2 * E_B * mesh.area / mesh.volume + 1.0 / 0.30)
        r = compact(s, BeamModel("timoshenko", G, 5.625e12), phi_true, mesh=mesh)
        ratios.append(r.final.contact_forces.mean() / mean_contact_force(0.30, phi0, L_B, W_B, E_B, G, 5.625e12))
    assert abs(np.mean(ratios) - 1) < 0.15, ratios
