"""Broken smcSqueezeFoam cases end in an OpenFOAMError that names the case and quotes OpenFOAM."""
from __future__ import annotations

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
    written = [p for p in case.iterdir() if p.is_dir() and p.name not in ("0", "constant", "system")
               and p.name.replace(".", "").replace("e-", "").isdigit()]
    assert written == []


def test_unknown_friction_model_is_a_fatal_error(tmp_path):
    case = _meshed_case(tmp_path / "nomodel")
    fp = case / "constant" / "frictionProperties"
    fp.write_text(fp.read_text().replace("frictionModel frictionless", "frictionModel sticky"))
    with pytest.raises(OpenFOAMError) as e:
        run_solver(case, SOLVER, progress=False)
    assert "sticky" in e.value.fatal and "evolving" in e.value.fatal
