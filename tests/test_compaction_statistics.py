"""Contact-force statistics over 20 realizations at φ = 30 % against Eqs. (3.31) and (3.27).

Realization sizes (chosen for the 8-minute test budget, see benchmarks/results/compaction_benchmark.md):

* shear model: the thesis' own setup, 600 bundles 25 × 1 × 0.1 mm on a 50 mm torus, 20 seeds;
* Timoshenko Ψ = 0.3 and Ψ = 0.126 (E = 1000 GPa, the thesis' "bending" series, Fig. 3.19):
  150 bundles on 50 mm, 6 seeds (600-bundle Timoshenko runs take ~1 min each here); the thesis'
  15 % claim is asserted and fails (strict xfail) until the beam-model gap below is understood.

Measured: shear at N = 600 meets the thesis' claim, mean force within 15 % of
(3.31) with φ* the numerical bulky fraction. The pooled normalised forces are *narrower* than the
exponential law (coefficient of variation ≈ 0.85 instead of 1, fewer forces above 3 f#), so the
KS distance is ≈ 0.08, not < 0.05: the exponential law is an approximation of the distribution's
shape, not exact. Small stacks sit well above (3.31), and more so for beams: mean/theory ≈ 1.9
(Ψ = 0.3) and ≈ 2.9 (Ψ = 0.126) with 150 bundles, ≈ 4.8 and ≈ 9.8 with 100 bundles, against 1.18
for Ψ = 0.3 with 600 bundles (one realization, benchmarks/results/compaction_benchmark.md): the
finite-N effect of the thesis' Fig. 3.21, much stronger for bending, whose force grows as λ⁻³.
Their force distribution is close to exponential (KS ≈ 0.02 for Ψ = 0.3).
"""
import numpy as np
import pytest

from smcflow.compaction import BeamModel, compact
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
@pytest.mark.xfail(strict=True, reason="open (issue 4): with 150 bundles the beam models' mean force is "
                   "~1.9x (Psi = 0.3) and ~2.9x (Psi = 0.126) Eq. (3.31); the bundles carry almost no load "
                   "until phi ~ 2 phi* (they pivot without bending)")
@pytest.mark.parametrize("young", [5.625e12, 1e12], ids=["psi0.3", "psi0.126"])
def test_timoshenko_150_bundles_mean_force_eq_3_31(young):
    ratios, fit = series(150, 50e-3, BeamModel("timoshenko", G, young), BEAM_REALIZATIONS)
    # the thesis' claim, as for the shear model: mean force within 15 % of (3.31)
    assert abs(ratios.mean() - 1) < 0.15, ratios
