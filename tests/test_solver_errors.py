"""Broken smcSqueezeFoam cases end in an OpenFOAMError that names the case and quotes OpenFOAM."""
from __future__ import annotations

import numpy as np
import pytest

from smcflow.errors import OpenFOAMError
from smcflow.foam.runner import run_solver, run_utility
from smcflow.foam.squeeze import SOLVER, SqueezeSetup, write_squeeze_case

pytestmark = pytest.mark.openfoam(solvers=["smcSqueezeFoam"])

SMALL = dict(mu=1000.0, h0=6e-3, h_end=5e-3, R0=0.05, speed=1e-3, cells_gap=4, cells_radial=8, steps=2)


def _meshed_case(path):
    case = write_squeeze_case(SqueezeSetup(**SMALL), path)
    run_utility(case, "blockMesh")
    return case


def test_negative_viscosity_in_the_case_is_a_fatal_error(tmp_path):
    case = _meshed_case(tmp_path / "negmu")
    tp = case / "constant" / "transportProperties"
    text = tp.read_text()
    import re
    text = re.sub(r"(charge\s*\{[^}]*?nu\s+)([0-9.eE+-]+)", r"\1-0.5", text, count=1)
    tp.write_text(text)
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    err = e.value
    assert err.case_dir is not None and str(case) in err.case_dir
    assert err.fatal and "must be positive" in err.fatal
    assert "transportProperties" in err.fatal
    assert (case / "log.smcSqueezeFoam").is_file()
    assert str(case) in str(err)


def test_missing_field_file_is_a_fatal_error(tmp_path):
    case = _meshed_case(tmp_path / "noU")
    (case / "0" / "U").unlink()
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    assert e.value.fatal and "U" in e.value.fatal
    assert "cannot find file" in e.value.fatal.lower() or "cannot open" in e.value.fatal.lower()
    assert case.is_dir()


def test_unknown_platen_patch_is_a_fatal_error(tmp_path):
    case = _meshed_case(tmp_path / "nopatch")
    sp = case / "constant" / "squeezeProperties"
    sp.write_text(sp.read_text().replace("movingPlaten top", "movingPlaten lid"))
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    assert "lid" in e.value.fatal and "not a patch" in e.value.fatal


def test_unconverged_step_is_a_fatal_error_quoting_the_step(tmp_path):
    """Issue 15: a step that misses creepingFlow.pressureTolerance is never written."""
    from smcflow.foam.dictionary import update_foam_dict

    case = _meshed_case(tmp_path / "stall")
    update_foam_dict(case / "system" / "fvSolution",
                     {"creepingFlow": {"nOuterCorrectors": 2, "pressureTolerance": 1e-14}})
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    assert "not converged at step 1" in e.value.fatal and "t = " in e.value.fatal
    # cut-and-retry first: the step was halved maxTimeStepCuts (4) times, each retry logged
    assert "cut 4 times" in e.value.fatal
    retries = [ln for ln in (case / "log.smcSqueezeFoam").read_text().splitlines() if ln.startswith("Retry:")]
    assert len(retries) == 4 and "cut 4 of at most 4" in retries[-1]
    written = [p for p in case.iterdir() if p.is_dir() and p.name not in ("0", "constant", "system")
               and p.name.replace(".", "").replace("e-", "").isdigit()]
    assert written == []


def test_a_step_that_converges_with_half_the_time_step_is_cut_and_retried(tmp_path):
    """Issue 15: a step that misses the tolerance in nOuterCorrectors is taken back and retried
    with Δt/2; the rest of the step is covered with the cut step, the run goes on at the
    scheduled step, the cut is logged, counted in squeeze.dat (``cuts``) and in the diagnostics
    (``time_step_cuts``), the write times are kept, and the force is the uncut run's.

    The Uzawa loop needs more iterations the farther its start is from the solution; each step
    starts from the linear extrapolation of the last two (error ∝ Δt), the first from the
    initial field. Here the initial pressure is a good guess (a converged field of a reference
    run, scaled by (h/h0)³ as the lubrication pressure), so that halving the step shortens
    every step's iteration. With nOuterCorrectors one below what the reference's hardest step
    needed, that step fails at Δt and converges at a cut step."""
    import re

    from smcflow.foam.dictionary import nonuniform, update_foam_dict
    from smcflow.foam.squeeze import read_internal_field, read_squeeze_log, squeeze_diagnostics, write_times

    setup = SqueezeSetup(**{**SMALL, "steps": 4, "writes": 4})

    def case_with_guess(name, guess=None, n_outer=None):
        case = write_squeeze_case(setup, tmp_path / name)
        if guess is not None:
            update_foam_dict(case / "0" / "p", {"internalField": nonuniform(guess)})
        if n_outer is not None:
            update_foam_dict(case / "system" / "fvSolution", {"creepingFlow": {"nOuterCorrectors": n_outer}})
        run_utility(case, "blockMesh")
        run_solver(case, SOLVER, progress=False)
        return case

    def iterations(case):
        return [int(k) for k in re.findall(r"converged in (\d+) iterations", (case / "log.smcSqueezeFoam").read_text())]

    cold = case_with_guess("cold")
    t1 = write_times(cold)[0]
    h1 = setup.h0 - setup.speed * t1
    guess = read_internal_field(cold, t1, "p") * (h1 / setup.h0) ** 3
    ref = case_with_guess("reference", guess)
    need = iterations(ref)
    assert max(need) >= 3 and read_squeeze_log(ref)["cuts"].sum() == 0
    cut = case_with_guess("cut", guess, n_outer=max(need) - 1)
    log = read_squeeze_log(cut)
    retries = [ln for ln in (cut / "log.smcSqueezeFoam").read_text().splitlines() if ln.startswith("Retry:")]
    print(f"\niterations at the scheduled step {need}; with nOuterCorrectors = {max(need) - 1}: "
          f"{iterations(cut)}, {len(retries)} cut(s), steps at {log['time'].tolist()}")
    assert len(retries) >= 1 and log["cuts"].sum() == len(retries)
    assert squeeze_diagnostics(setup, cut)["time_step_cuts"] == len(retries)
    assert max(iterations(cut)) <= max(need) - 1
    assert len(log["time"]) > len(read_squeeze_log(ref)["time"])       # the cut step was covered in parts
    assert write_times(cut) == pytest.approx(write_times(ref), rel=1e-9)  # the write times are kept
    assert np.allclose(log["gap"], setup.h0 - setup.speed * log["time"], rtol=1e-9)  # the platen's schedule
    from smcflow.foam.squeeze import read_squeeze_result
    a, b = read_squeeze_result(setup, ref), read_squeeze_result(setup, cut)
    assert np.interp(b.time[-1], a.time, a.force) == pytest.approx(b.force[-1], rel=1e-3)


def test_unknown_friction_model_is_a_fatal_error(tmp_path):
    case = _meshed_case(tmp_path / "nomodel")
    fp = case / "constant" / "frictionProperties"
    fp.write_text(fp.read_text().replace("frictionModel frictionless", "frictionModel sticky"))
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    assert "sticky" in e.value.fatal and "evolving" in e.value.fatal
