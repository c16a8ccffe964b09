"""Shared test set-up: the ``openfoam`` marker and fixture, and a small stock case writer.

``@pytest.mark.openfoam`` (optionally ``openfoam(solvers=["smcSqueezeFoam"], build=True)``)
marks a test that needs OpenFOAM (and those compiled solvers / a build environment). On a
machine without them the test is *skipped* with the reason and the fix; when the environment
variable ``CI`` is ``true`` it *fails* instead, so CI can never pass by skipping OpenFOAM.
The ``openfoam`` fixture returns the :class:`smcflow.foam.toolchain.Toolchain` under the
same rule.
"""
from __future__ import annotations

import os
import textwrap
from functools import lru_cache
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]      # tests of this file's skip-or-fail rule run an inner pytest


def _in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() == "true"


@lru_cache(maxsize=1)
def _toolchain_or_reason():
    from smcflow.errors import OpenFOAMError
    from smcflow.foam.toolchain import find_toolchain

    try:
        tc = find_toolchain()
    except OpenFOAMError as e:
        return None, str(e).splitlines()[0]
    if tc.which("blockMesh") is None:
        return None, "blockMesh not on the OpenFOAM run PATH"
    return tc, ""


def _missing(solvers=(), build=False) -> str:
    tc, reason = _toolchain_or_reason()
    if tc is None:
        return f"OpenFOAM not available: {reason} (fix: smcflow bootstrap)"
    if build and not tc.can_build:
        return "no OpenFOAM build environment (fix: smcflow bootstrap)"
    absent = [s for s in solvers if not tc.has_solver(s)]
    if absent:
        return f"solver(s) not compiled: {', '.join(absent)} (fix: smcflow bootstrap)"
    return ""


def _skip_or_fail(reason: str) -> None:
    if _in_ci():
        pytest.fail(f"CI=true and {reason}", pytrace=False)
    pytest.skip(reason)


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "openfoam(solvers=(), build=False): needs OpenFOAM (skipped without it, "
                   "failed when CI=true)")


def pytest_runtest_setup(item):
    marker = item.get_closest_marker("openfoam")
    if marker is None:
        return
    reason = _missing(tuple(marker.kwargs.get("solvers", ())), bool(marker.kwargs.get("build", False)))
    if reason:
        _skip_or_fail(reason)


@pytest.fixture(scope="session")
def openfoam():
    """The located OpenFOAM :class:`~smcflow.foam.toolchain.Toolchain` (skip / fail in CI)."""
    reason = _missing()
    if reason:
        _skip_or_fail(reason)
    return _toolchain_or_reason()[0]


def write_couette_case(case: Path, *, nu: float = 0.01, h: float = 0.01, lid_speed: float = 1.0,
                       ny: int = 8, end_time: float = 0.1, delta_t: float = 0.002,
                       write_interval: int = 25, forces: bool = True) -> Path:
    """A 1-D plane Couette icoFoam case written from Python (blockMesh + PyFoam dictionaries).

    One cell in x (``cyclic`` pair ``left``/``right``) and z (``empty``), ``ny`` cells across
    the gap ``h``; the bottom wall is
    fixed, the top (``lid``) moves at ``lid_speed`` along x. From rest, the lid's wall shear
    relaxes in a few ``h²/ν`` to the closed form ``F_x = -ν U A / h`` (per unit density), and
    the steady profile ``U_x = U y / h`` is linear, hence exact on any mesh.
    """
    from smcflow.foam.dictionary import (
        box_block_mesh,
        dimensions,
        raw,
        uniform,
        vector,
        write_foam_dict,
    )

    case = Path(case)
    write_foam_dict(case / "system" / "blockMeshDict", box_block_mesh(
        (0, 0, 0), (h, h, h), (1, ny, 1),
        {"xmin": "left", "xmax": "right", "zmin": "sides", "zmax": "sides",
         "ymin": "bottom", "ymax": "lid"},
        {"sides": "empty", "bottom": "wall", "lid": "wall",
         "left": {"type": "cyclic", "neighbourPatch": "right"},
         "right": {"type": "cyclic", "neighbourPatch": "left"}}))
    functions = {}
    if forces:
        functions["lidForce"] = {
            "type": "forces", "libs": [raw('"libforces.so"')], "writeControl": "timeStep",
            "writeInterval": 1, "patches": ["lid"], "rho": "rhoInf", "rhoInf": 1.0,
            "CofR": vector(0, 0, 0), "log": False}
    write_foam_dict(case / "system" / "controlDict", {
        "application": "icoFoam", "startFrom": "startTime", "startTime": 0, "stopAt": "endTime",
        "endTime": end_time, "deltaT": delta_t, "writeControl": "timeStep",
        "writeInterval": write_interval, "purgeWrite": 0, "writeFormat": "ascii",
        "writePrecision": 12, "writeCompression": "off", "timeFormat": "general",
        "timePrecision": 8, "runTimeModifiable": False, "functions": functions})
    write_foam_dict(case / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": raw("Gauss linear")},
        "divSchemes": {"default": "none", "div(phi,U)": raw("Gauss linear")},
        "laplacianSchemes": {"default": raw("Gauss linear corrected")},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"}})
    write_foam_dict(case / "system" / "fvSolution", {
        "solvers": {
            "p": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-12, "relTol": 0},
            "pFinal": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-12, "relTol": 0},
            "U": {"solver": "PBiCGStab", "preconditioner": "DILU", "tolerance": 1e-12, "relTol": 0}},
        "PISO": {"nCorrectors": 2, "nNonOrthogonalCorrectors": 0, "pRefCell": 0, "pRefValue": 0}})
    write_foam_dict(case / "constant" / "transportProperties", {"nu": (dimensions(m=2, s=-1), nu)})
    write_foam_dict(case / "0" / "U", {
        "dimensions": dimensions(m=1, s=-1), "internalField": uniform((0, 0, 0)),
        "boundaryField": {"lid": {"type": "fixedValue", "value": uniform((lid_speed, 0, 0))},
                          "bottom": {"type": "noSlip"}, "sides": {"type": "empty"},
                          "left": {"type": "cyclic"}, "right": {"type": "cyclic"}}},
        cls="volVectorField")
    write_foam_dict(case / "0" / "p", {
        "dimensions": dimensions(m=2, s=-2), "internalField": uniform(0),
        "boundaryField": {"lid": {"type": "zeroGradient"}, "bottom": {"type": "zeroGradient"},
                          "sides": {"type": "empty"}, "left": {"type": "cyclic"},
                          "right": {"type": "cyclic"}}},
        cls="volScalarField")
    return case


def write_cavity_case(case: Path, *, nu: float = 0.01, n: int = 10, end_time: float = 0.05) -> Path:
    """The lid-driven cavity of OpenFOAM's icoFoam tutorial (0.1 m square, lid at 1 m/s).

    Re-uses the Couette case files and replaces mesh and boundaries: a 2-D square with the
    ``lid`` on top, ``walls`` elsewhere (no slip) and ``frontAndBack`` empty.
    """
    from smcflow.foam.dictionary import box_block_mesh, dimensions, uniform, write_foam_dict

    case = write_couette_case(case, nu=nu, h=0.1, end_time=end_time, delta_t=0.005,
                              write_interval=5)
    write_foam_dict(case / "system" / "blockMeshDict", box_block_mesh(
        (0, 0, 0), (0.1, 0.1, 0.01), (n, n, 1),
        {"xmin": "walls", "xmax": "walls", "ymin": "walls", "ymax": "lid",
         "zmin": "frontAndBack", "zmax": "frontAndBack"},
        {"walls": "wall", "lid": "wall", "frontAndBack": "empty"}))
    write_foam_dict(case / "0" / "U", {
        "dimensions": dimensions(m=1, s=-1), "internalField": uniform((0, 0, 0)),
        "boundaryField": {"lid": {"type": "fixedValue", "value": uniform((1, 0, 0))},
                          "walls": {"type": "noSlip"}, "frontAndBack": {"type": "empty"}}},
        cls="volVectorField")
    write_foam_dict(case / "0" / "p", {
        "dimensions": dimensions(m=2, s=-2), "internalField": uniform(0),
        "boundaryField": {"lid": {"type": "zeroGradient"}, "walls": {"type": "zeroGradient"},
                          "frontAndBack": {"type": "empty"}}},
        cls="volScalarField")
    return case


@pytest.fixture
def couette(tmp_path):
    """Factory: ``couette(name, **kw)`` writes a Couette case under ``tmp_path``."""
    def make(name: str = "couette", **kw) -> Path:
        return write_couette_case(tmp_path / name, **kw)
    return make


@pytest.fixture
def cavity(tmp_path):
    """Factory: ``cavity(name, **kw)`` writes a lid-driven cavity case under ``tmp_path``."""
    def make(name: str = "cavity", **kw) -> Path:
        return write_cavity_case(tmp_path / name, **kw)
    return make


def disc_scene(*, mould_radius="0.15", charge_radius="0.05", plies="3", ply_thickness="2e-3",
               press="speed = 1e-3", final_gap="2e-3", card="smcflow:LF-SMC-30",
               material="segregation = false", head="", tail="") -> str:
    """The text of a scene file: a disc charge centred in a disc mould, closed by the press.

    The one scene most tests start from (the homogeneous radial squeeze of (4.12)/(4.13)); every
    value is written as given (a string such as ``"2.0e-3"`` stays so, for tests that edit the
    text), ``press`` holds the ``[press]`` lines besides ``final_gap`` (``speed = …`` or a
    ``speed_profile``), ``material`` the ``[material]`` lines besides ``card``, ``head`` what
    comes before ``[mould]`` and ``tail`` the sections after ``[material]``.
    """
    return (textwrap.dedent(head)
            + f'\n[mould]\nshape = "disc"\nradius = {mould_radius}\n\n'
            f'[[charge]]\nshape = "disc"\nradius = {charge_radius}\nplies = {plies}\n'
            f'ply_thickness = {ply_thickness}\n\n'
            f'[press]\n{textwrap.dedent(press).strip()}\nfinal_gap = {final_gap}\n\n'
            f'[material]\ncard = "{card}"\n' + (textwrap.dedent(material).strip() + "\n" if material.strip() else "")
            + textwrap.dedent(tail))


def hele_shaw_scene(cell_size="5e-3", write_interval="0.1") -> str:
    """A disc charge of 3 plies in a 0.12 m disc mould at the gap-averaged level (``smcHeleShawFoam``),
    on cells of ``cell_size`` m, writing every ``write_interval`` s."""
    return disc_scene(mould_radius="0.12", ply_thickness="2.1333e-3", press="speed = 0.5e-3",
                      final_gap="1.8e-3",
                      tail=f'\n[fidelity]\nlevel = "hele-shaw"\n\n[numerics]\ncell_size = {cell_size}\n'
                           f'write_interval = {write_interval}\n')


def process_alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie (Linux /proc; the state field follows the
    command name, which may hold spaces and parentheses)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def child_processes(pid: int) -> list[int]:
    """The live children of process ``pid`` (Linux /proc)."""
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            kids.append(int(stat.parent.name))
    return kids
