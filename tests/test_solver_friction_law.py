"""The C++ friction model class (``libsmcFrictionModels``) against the Python law (issue 13 item 2).

One cell of ``smcSqueezeFoam`` (spreading wedge: the cell follows the mean flow, so its state is
the homogeneous squeeze) at constant closing speed from 6.4 to 1.8 mm. The friction stress the
solver writes each step (``squeeze.dat``, 12 digits) must equal
:func:`smcflow.rheology.evolution.friction_stress` at the logged gap and strain rate to 1e-10,
and — the law's point — the calibrated first-order model (4.13), τ# = μ0# ε̇0 − k0 ε, clipped at
0 once the network has released. Both signs of k0, including k0 < −τ0# (C < 0), one behaviour.
"""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.foam.dictionary import update_foam_dict
from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup, read_squeeze_log, write_squeeze_case
from smcflow.rheology.evolution import friction_stress, kappa_from_C

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])

PHI0, ALPHA_R, HK = 0.3, 40.0, 1.0e5       # ε0# = 11
H0, H_END, SPEED = 6.4e-3, 1.8e-3, 0.5e-3


def _one_cell(tmp_path, fr: FrictionSetup, name: str):
    from smcflow.foam.runner import run_solver, run_utility
    from smcflow.foam.toolchain import find_toolchain

    s = SqueezeSetup(mu=1e3, h0=H0, h_end=H_END, R0=0.05, speed=SPEED, spread=True, friction=fr,
                     cells_gap=2, cells_radial=2, steps=20)
    case = write_squeeze_case(s, tmp_path / name)
    bm = case / "system" / "blockMeshDict"
    text = bm.read_text()
    assert "(2 1 2)" in text
    bm.write_text(text.replace("(2 1 2)", "(1 1 1)"))
    # GAMG needs a coarse level: one cell takes a Krylov solver. One cell cannot carry the
    # lubrication pressure profile, so its creeping-flow loop has no meaningful tolerance; the
    # friction law under test does not depend on it (τ# needs only ε, ε̇ and φ)
    update_foam_dict(case / "system" / "fvSolution",
                     {"solvers": {"p": {"solver": "PCG", "preconditioner": "DIC"}},
                      "creepingFlow": {"pressureTolerance": 1.0}})
    tc = find_toolchain()
    run_utility(case, "blockMesh", [], tc)
    run_solver(case, "smcSqueezeFoam", progress=False, toolchain=tc)
    return read_squeeze_log(case)


#: κ = α r C − ε0#: relaxing (k0 > 0), compacting with −τ0# < k0 < 0, k0 < −τ0# (C < 0), and a
#: network that releases inside the stroke (ε# = 0 from ε = ε0#/κ = 0.55)
KAPPAS = {"k0>0": 5.0, "-tau0<k0<0": -5.0, "k0<-tau0 (C<0)": -15.0, "released": 20.0}


@pytest.mark.parametrize("kappa", list(KAPPAS.values()), ids=list(KAPPAS))
def test_cpp_evolving_model_equals_python_law_and_4_13(tmp_path, kappa):
    e0 = PHI0 * ALPHA_R - 1.0
    C = (kappa + e0) / ALPHA_R
    assert kappa_from_C(C, ALPHA_R, e0) == pytest.approx(kappa, rel=1e-14)
    d = _one_cell(tmp_path, FrictionSetup(HK=HK, phi0=PHI0, alpha_r=ALPHA_R, C=C), "evolving")
    eps = np.log(H0 / d["gap"])
    ref = friction_stress(eps, d["eps_dot"], HK, e0, kappa)
    tau = d["max_tau_hash"]
    assert len(tau) >= 20 and eps[-1] == pytest.approx(np.log(H0 / H_END), rel=1e-9)
    assert np.max(np.abs(tau - ref)) <= 1e-10 * np.max(np.abs(ref))
    # the calibrated model (4.13) with μ0# ε̇0 = H K ε0# v/h0 and k0 = H K (v/h0) κ
    eps_dot0 = SPEED / H0
    lin = np.maximum(HK * eps_dot0 * (e0 - kappa * eps), 0.0)
    assert np.max(np.abs(tau - lin)) <= 1e-10 * np.max(lin)
    if kappa < 0:
        assert tau[-1] > tau[0]            # the network compacts: friction grows, no freeze
    if kappa == KAPPAS["released"]:
        assert tau[-1] == 0.0 and tau[0] > 0


def test_cpp_frozen_model_keeps_mu_hash(tmp_path):
    e0 = PHI0 * ALPHA_R - 1.0
    d = _one_cell(tmp_path, FrictionSetup(HK=HK, phi0=PHI0, alpha_r=ALPHA_R, C=0.7, evolution=False),
                  "frozen")
    ref = HK * e0 * d["eps_dot"]
    assert np.max(np.abs(d["max_tau_hash"] - ref)) <= 1e-10 * np.max(ref)
