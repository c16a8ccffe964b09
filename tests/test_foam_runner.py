"""Runner, dictionaries and result readers on real stock OpenFOAM cases written from Python.

Closed forms: plane Couette flow (icoFoam) relaxes to the wall force F_x = -ν U A / h (per unit
density) and the linear profile U_x = U y / h, exact on any mesh; the tolerances below are
those of the solver settings (1e-12 linear-solver tolerance, 10 diffusion times) and of
float32 VTK output.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from smcflow.errors import InputError, OpenFOAMError
from smcflow.foam.dictionary import (
    box_block_mesh,
    decompose_par_dict,
    foam_dict_text,
    foam_header,
    nonuniform,
    read_foam_dict,
    update_foam_dict,
    vector,
    write_foam_dict,
)
from smcflow.foam.results import (
    cell_centres,
    cell_values,
    foam_to_vtk,
    open_foam_reader,
    read_fields,
    read_forces,
    vtk_times,
    write_case_foam,
)
from smcflow.foam.runner import fatal_message, run_solver, run_utility

NU, H, U_LID = 0.01, 0.01, 1.0
F_EXACT = -NU * U_LID * H * H / H      # -ν U A / h with A = h × h (per unit density), N/(kg/m³)


# ---------------------------------------------------------------- pure (no OpenFOAM needed)

def test_fatal_message_quotes_serial_and_parallel_blocks():
    log = ("Create time\n\n--> FOAM FATAL IO ERROR: \nkeyword nu is undefined\n\nfile: x\n"
           "    From function f\n\nFOAM exiting\n\nmore text\n")
    msg = fatal_message(log)
    assert msg.startswith("--> FOAM FATAL IO ERROR") and "keyword nu is undefined" in msg
    assert msg.endswith("FOAM exiting") and "more text" not in msg
    par = ("[1] \n[1] --> FOAM FATAL ERROR: \n[1] cannot find file \"p\"\n[1] \nFOAM parallel run exiting\n"
           "[0] --> FOAM FATAL ERROR: \n[0] cannot find file \"p\"\n/*---- banner of rank 0 ----*/\n")
    msg = fatal_message(par)
    assert "cannot find file" in msg and msg.endswith("FOAM parallel run exiting")
    assert "[0]" not in msg and "banner" not in msg         # one block, not the rest of the log
    assert fatal_message("Time = 1\nEnd\n") is None


def test_dictionary_text_keeps_full_precision_and_order():
    x = 0.1 + 0.2                      # 0.30000000000000004: any %g formatting would lose it
    txt = foam_dict_text({"b": x, "a": vector(x, 1e-30, -2.5), "sub": {"z": 1, "y": 2}},
                         object_name="test")
    assert "b 0.30000000000000004;" in txt and "(0.30000000000000004 1e-30 -2.5)" in txt
    assert txt.index("b 0.3") < txt.index("a (") and txt.index("z 1") < txt.index("y 2")
    assert "nonuniform List<vector> 2" in foam_dict_text({"f": nonuniform(np.ones((2, 3)))},
                                                        object_name="f")


def test_write_read_update_round_trip(tmp_path):
    p = write_foam_dict(tmp_path / "constant" / "transportProperties",
                        {"mu": 1234.5678901234567, "model": "Newtonian", "coeffs": {"k": 3}})
    assert 'location    "constant";' in p.read_text()
    update_foam_dict(p, {"mu": 2.5e-7, "coeffs": {"k": 4, "n": 0.5}})
    pf = read_foam_dict(p)
    assert pf["mu"] == 2.5e-7 and pf["model"] == "Newtonian"
    assert pf["coeffs"]["k"] == 4 and pf["coeffs"]["n"] == 0.5


def test_update_keeps_every_digit_of_untouched_template_entries(tmp_path):
    # PyFoam alone rewrites parsed vectors with %g (6 digits): -0.00123457
    p = tmp_path / "U"
    p.write_text("FoamFile { version 2.0; format ascii; class volVectorField; object U; }\n"
                 "internalField uniform (0 0 -0.001234567891);\n"
                 "pts nonuniform List<vector> 2((1.23456789 2 3) (0.1 0.2 0.30000000000000004));\n"
                 "boundaryField { top { type fixedValue; value uniform (0 0 -1.234567891e-3); } }\n"
                 "x 1;\n")
    update_foam_dict(p, {"x": 2})
    update_foam_dict(p, {"x": 3})
    txt = p.read_text()
    assert txt.count("(0 0 -0.001234567891)") == 2
    assert "(1.23456789 2 3)" in txt and "(0.1 0.2 0.30000000000000004)" in txt
    assert read_foam_dict(p)["x"] == 3


def test_bad_inputs_raise_input_error(tmp_path):
    with pytest.raises(InputError, match="patches"):
        box_block_mesh((0, 0, 0), (1, 1, 1), (2, 2, 2), {"xmin": "a"})
    with pytest.raises(InputError, match="hi > lo"):
        box_block_mesh((0, 0, 0), (1, -1, 1), (2, 2, 2), {})
    with pytest.raises(InputError, match="product is 4"):
        decompose_par_dict(4, "simple", split=(3, 1, 1))
    with pytest.raises(InputError, match="does not exist"):
        read_foam_dict(tmp_path / "nothing")
    with pytest.raises(InputError, match="case folder"):
        run_solver(tmp_path / "no-case", "icoFoam")
    (tmp_path / "c" / "system").mkdir(parents=True)
    with pytest.raises(InputError, match="system/controlDict"):
        run_utility(tmp_path / "c", "blockMesh")



def test_one_foamfile_header_for_every_file_smcflow_writes(tmp_path):
    """foam_header is the one writer of the FoamFile header: OpenFOAM's reader (PyFoam's parser)
    reads what it writes, and no other module of the package spells out a header."""
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

    p = tmp_path / "owner"
    p.write_text(foam_header("labelList", "owner", "constant/polyMesh", "nCells:2") + "2\n(\n0\n1\n)\n")
    header = ParsedParameterFile(str(p), listDictWithHeader=True).header
    assert header["class"] == "labelList" and header["object"] == "owner"
    assert header["location"] == '"constant/polyMesh"' and header["note"] == '"nCells:2"'
    with pytest.raises(InputError, match="foam_header"):
        foam_header("dictionary", "a;b")
    package = Path(__file__).resolve().parents[1] / "smcflow"
    spelled = [str(f.relative_to(package)) for f in package.rglob("*.py")
               if '"FoamFile' in f.read_text(encoding="utf-8") or "'FoamFile" in f.read_text(encoding="utf-8")]
    assert spelled == ["foam/dictionary.py"]

def test_read_forces_merges_restarts(tmp_path):
    base = tmp_path / "postProcessing" / "f"
    hdr = "# Force\n# CofR : (0 0 0)\n#\n# Time (total_x total_y total_z) (p) (v)\n"
    (base / "0").mkdir(parents=True)
    (base / "0" / "force.dat").write_text(hdr + "".join(
        f"{t:g}\t({t} 0 0)\t({t} 0 0)\t(0 0 0)\n" for t in (0.1, 0.2, 0.3, 0.4)))
    (base / "0.3").mkdir()            # restart from 0.3 overwrites 0.3 and later
    (base / "0.3" / "force.dat").write_text(hdr + "".join(
        f"{t:g}\t({-t} 0 0)\t({-t} 0 0)\t(0 0 0)\n" for t in (0.3, 0.4, 0.5)))
    f = read_forces(tmp_path, "f")
    assert np.allclose(f.time, [0.1, 0.2, 0.3, 0.4, 0.5])
    assert np.allclose(f.total[:, 0], [0.1, 0.2, -0.3, -0.4, -0.5])
    with pytest.raises(InputError, match="no forces output"):
        read_forces(tmp_path, "other")


# ---------------------------------------------------------------- real OpenFOAM runs

@pytest.mark.openfoam
def test_couette_serial_force_profile_vtk_and_progress(couette, capsys):
    case = couette()
    run_utility(case, "blockMesh")
    res = run_solver(case, "icoFoam", progress=True)
    assert math.isclose(res.last_time, 0.1) and res.log.is_file()
    assert "t=0.1/0.1 s" in capsys.readouterr().err          # live progress reached the end
    f = read_forces(case, "lidForce")
    assert len(f.time) == 50 and math.isclose(f.time[-1], 0.1)
    # steady wall shear after 10 diffusion times h²/ν: e^{-π²·10} ≈ 5e-44 of the start-up left
    assert f.total[-1, 0] == pytest.approx(F_EXACT, rel=1e-9)
    assert np.allclose(f.total, f.pressure + f.viscous + f.porous, rtol=0, atol=1e-15)
    # fields through foamToVTK -> meshio: linear profile, float32 accuracy
    mesh = read_fields(case, 0.1)
    y = cell_centres(mesh)[:, 1]
    ux = cell_values(mesh, "U")[:, 0]
    assert ux.shape == (8,)
    assert np.allclose(ux, U_LID * y / H, rtol=0, atol=2e-6)
    assert set(vtk_times(case)) == {0.1}
    with pytest.raises(InputError, match="not a time folder"):
        read_fields(case, 0.07)
    assert set(foam_to_vtk(case, [0.05])) == {0.05}
    assert set(foam_to_vtk(case)) == {0.0, 0.05, 0.1}
    # case.foam + pyvista reader see the same fields
    assert write_case_foam(case).name == "case.foam"
    reader = open_foam_reader(case)
    assert reader.time_values == pytest.approx([0.0, 0.05, 0.1])
    reader.set_active_time_value(0.1)
    blocks = reader.read()
    assert np.allclose(np.sort(blocks["internalMesh"].cell_data["U"][:, 0]), np.sort(ux), atol=2e-6)
    assert "lid" in blocks["boundary"].keys()


@pytest.mark.openfoam
def test_two_mpi_ranks_match_serial(couette):
    serial, par = couette("serial"), couette("parallel")
    write_foam_dict(par / "system" / "decomposeParDict", decompose_par_dict(2, split=(1, 2, 1)))
    for c in (serial, par):
        run_utility(c, "blockMesh")
    run_solver(serial, "icoFoam", progress=False)
    res = run_solver(par, "icoFoam", parallel=2, progress=False)
    assert res.parallel == 2 and res.command[1:3] == ("-np", "2")
    assert (par / "processor1").is_dir() and (par / "0.1" / "U").is_file()   # reconstructed
    fs, fp = read_forces(serial, "lidForce"), read_forces(par, "lidForce")
    assert np.allclose(fs.time, fp.time)
    # the whole start-up history agrees (issue 2 asks 0.5 %; same linear algebra to 1e-12)
    assert np.allclose(fp.total[:, 0], fs.total[:, 0], rtol=1e-6, atol=0)


@pytest.mark.openfoam
def test_restart_opens_a_new_forces_folder_and_is_merged(couette):
    case = couette(end_time=0.05)
    run_utility(case, "blockMesh")
    run_solver(case, "icoFoam", progress=False)
    update_foam_dict(case / "system" / "controlDict", {"startTime": 0.05, "endTime": 0.1})
    run_solver(case, "icoFoam", progress=False)
    assert (case / "postProcessing" / "lidForce" / "0.05" / "force.dat").is_file()
    f = read_forces(case, "lidForce")
    assert len(f.time) == 50 and np.all(np.diff(f.time) > 0)
    assert f.total[-1, 0] == pytest.approx(F_EXACT, rel=1e-9)


@pytest.mark.openfoam
def test_missing_field_file_names_case_and_quotes_fatal_error(couette):
    case = couette()
    run_utility(case, "blockMesh")
    (case / "0" / "p").unlink()
    with pytest.raises(OpenFOAMError) as err:
        run_solver(case, "icoFoam", progress=False)
    e = err.value
    assert e.case_dir == str(case) and str(case) in str(e)
    assert "FOAM FATAL" in e.fatal and "cannot find file" in e.fatal and "0/p" in e.fatal
    assert (case / "log.icoFoam").is_file() and e.log == str(case / "log.icoFoam")


@pytest.mark.openfoam
def test_missing_field_in_parallel_quotes_fatal_error(couette):
    case = couette()
    run_utility(case, "blockMesh")
    (case / "0" / "p").unlink()
    with pytest.raises(OpenFOAMError) as err:
        run_solver(case, "icoFoam", parallel=2, progress=False)
    assert "cannot find file" in err.value.fatal and err.value.case_dir == str(case)


@pytest.mark.openfoam
def test_negative_viscosity_is_an_openfoam_error_not_a_traceback(cavity):
    case = cavity(nu=-0.01)
    run_utility(case, "blockMesh")
    with pytest.raises(OpenFOAMError) as err:
        run_solver(case, "icoFoam", progress=False)
    e = err.value
    assert e.case_dir == str(case) and "SIGFPE" in e.fatal and "negative viscosity" in e.fatal
    assert "Foam::error::printStack" in e.fatal      # OpenFOAM's own stack trace is quoted


@pytest.mark.openfoam
def test_bad_dictionary_entry_and_missing_application(cavity):
    case = cavity()
    write_foam_dict(case / "system" / "blockMeshDict", {"scale": 1.0})
    with pytest.raises(OpenFOAMError) as err:
        run_utility(case, "blockMesh")
    assert "FOAM FATAL IO ERROR" in err.value.fatal and "vertices" in err.value.fatal
    with pytest.raises(OpenFOAMError, match="not found"):
        run_utility(case, "noSuchFoamApplication")


@pytest.mark.openfoam
def test_timeout_kills_the_solver_and_keeps_the_case(couette):
    case = couette(end_time=1e3, write_interval=10**9)
    run_utility(case, "blockMesh")
    with pytest.raises(OpenFOAMError, match="did not finish within 1 s") as err:
        run_solver(case, "icoFoam", progress=False, timeout=1.0)
    assert (case / "log.icoFoam").is_file() and err.value.case_dir == str(case)
