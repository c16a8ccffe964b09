"""Gap-resolved squeeze flow between a fixed and a moving platen, as an OpenFOAM case.

A :class:`SqueezeSetup` (the scene of one squeeze: charge, press, material, mesh) becomes a
case of the project's solver ``smcSqueezeFoam`` (``solvers/smcSqueezeFoam``) from the
template ``of_cases/squeeze``:

* an axisymmetric wedge (OpenFOAM ``wedge`` patches, angle ``wedge_deg``) about the z axis,
  with a Python-built ``blockMeshDict``: the bottom platen ``bottom`` at z = 0, the moving
  platen ``top`` at z = h, the rim ``outlet`` at r = R_domain (pressure 0);
* the solver moves the platen and the mesh points itself (``platenMotion affine``): every
  point keeps its relative height, i.e. a uniform compression of the cells;
* three ways to hold the charge:

  - ``fill`` (default): the charge fills the platens, R = R0 constant (the issue-2 Stefan
    verification), no interface;
  - ``spread=True``: the charge spreads and the mesh expands with the mean (gap-averaged)
    flow, r ∝ √(h0/h) (Eq. (4.7)); the rim of the mesh *is* the free front (p = 0 there,
    fountain flow through it), charge volume conserved by construction;
  - ``platen_radius=...``: a disc of radius R0 inside larger platens, front captured with
    VoF/MULES against air (``freeSurface``). Known limit: with no-slip platens the contact
    line only moves by numerical slip, so the wetted radius lags the charge's volume radius
    and the force is low (about −25 % against Eq. (4.7)-based laws at 10 cells across the
    gap); use ``spread=True`` for quantitative squeeze forces.
* the fibre-network friction of the visco-friction model (``constant/squeezeProperties``,
  docs/model.md), switched off for a Newtonian charge;
* ``geometry="3d"``: a full 3D hexahedral mesh of one quarter of a square charge of half-side
  R0 filling square platens (``symmetryPlane`` patches ``symX``, ``symY``), verified against the
  lubrication law of the square plate (tests/test_squeeze_3d.py);
* a ``forces`` function object on ``top`` gives the platen force per time step.

Closed forms are not repeated here: Stefan's law and (4.12)/(4.13) live in
:mod:`smcflow.rheology`. SI units throughout.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from smcflow.errors import InputError
from smcflow.foam.case import Case, time_folders
from smcflow.press import Press
from smcflow.quantities import choice, integer, positive_number, within
from smcflow.foam.friction import write_friction_properties
from smcflow.foam.dictionary import (block_mesh_dict, nonuniform, update_foam_dict,
                                     write_foam_dict)

if TYPE_CHECKING:  # pragma: no cover
    from smcflow.foam.toolchain import Toolchain
    from smcflow.rheology import MaterialCard

__all__ = ["FrictionSetup", "SqueezeSetup", "SqueezeResult", "SOLVER", "template_dir",
           "write_squeeze_case", "run_squeeze", "read_squeeze_result", "read_squeeze_log",
           "squeeze_diagnostics", "read_internal_field", "write_times", "squeeze_case", "CASE_MARK"]

#: The project's OpenFOAM application for squeeze flows (solvers/smcSqueezeFoam).
SOLVER = "smcSqueezeFoam"


def template_dir() -> Path:
    """Folder of the case template ``of_cases/squeeze`` of the source tree."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        cand = parent / "of_cases" / "squeeze"
        if (cand / "system" / "controlDict").is_file():
            return cand
    raise InputError("case template of_cases/squeeze not found next to the smcflow package; "
                     "run smcflow from its source checkout (pip install -e .)")


@dataclass(frozen=True)
class FrictionSetup:
    """Fibre-network friction of the visco-friction model (thesis Eqs. (4.1), (4.10)–(4.11)).

    Parameters
    ----------
    HK : float
        Friction parameter times mechanical parameter, H·K, Pa·s (μ# = H K ε#, Eq. (4.11)).
    phi0 : float
        Initial fibre-bundle volume fraction φ (Eq. (4.32)).
    alpha_r : float
        Angular factor times bundle aspect ratio α r (Eq. (4.33)); ε# = (φ α r − 1)⁺ (4.1).
    C : float
        Evolution coefficient of Eq. (4.16) (the card's ``C``), any sign: the solver's
        ``evolving`` friction model carries ε# = (ε0# − κε)⁺ e^(−ε) with κ = α r C − ε0#
        (:func:`smcflow.rheology.evolution.network_strain`).
    evolution : bool
        Evolve the network strain with C (off: the ``frozen`` model, ε# = ε0#, μ# constant).
    segregation : bool
        Transport the fibre fraction with the flowing fraction 1 − p_seg (5.2); the law of
        every cell stays the same, from its local bundle fraction.
    phi_max : float
        Packing limit of the bundle fraction, φ ≤ φmax (bundles fill the volume at 1); the
        segregation transport keeps 0 ≤ φ ≤ φmax (docs/model.md §4).
    slip : bool
        With segregation, let the segregated states slip behind the matrix (the default);
        off, the fibres ride with the flowing states only and the run equals the one
        without segregation (a verification switch).
    """

    HK: float
    phi0: float
    alpha_r: float
    C: float = 0.0
    evolution: bool = True
    segregation: bool = False
    phi_max: float = 1.0
    slip: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.HK) and self.HK >= 0):
            raise InputError(f"friction HK: expected H·K >= 0 in Pa·s, got {self.HK!r}")
        positive_number("friction phi0 (bundle volume fraction)", self.phi0)
        positive_number("friction alpha_r (α r)", self.alpha_r)
        if not math.isfinite(self.C):
            raise InputError(f"friction C: expected a finite evolution coefficient (any sign), "
                             f"got {self.C!r}")
        if not (math.isfinite(self.phi_max) and self.phi0 < self.phi_max <= 1.0):
            raise InputError(f"friction phi_max: expected a packing limit in (phi0, 1] = "
                             f"({self.phi0:g}, 1], got {self.phi_max!r}")

    @property
    def eps_hash0(self) -> float:
        """Initial mesostructure strain ε0# = (φ α r − 1)⁺, Eq. (4.1)."""
        return max(self.phi0 * self.alpha_r - 1.0, 0.0)

    @property
    def model(self) -> str:
        """Name of the solver's friction model (``constant/frictionProperties``)."""
        return "evolving" if self.evolution else "frozen"

    @classmethod
    def from_card(cls, card: "MaterialCard", *, evolution: bool = True,
                  segregation: bool = False) -> "FrictionSetup":
        """Friction parameters of a :class:`smcflow.rheology.MaterialCard`."""
        return cls(HK=float(card.HK), phi0=float(card.phi), alpha_r=float(card.alpha * card.r),
                   C=float(card.C), evolution=evolution, segregation=segregation)


@dataclass(frozen=True)
class SqueezeSetup:
    """One squeeze at constant closing speed, and the mesh that resolves it.

    Parameters
    ----------
    mu : float
        Viscosity of the charge (matrix), Pa·s.
    h0, h_end : float
        Gap at the start and at the end of the stroke, m (h_end < h0).
    R0 : float
        Charge radius at h0, m.
    speed : float
        Closing speed −ḣ > 0, m/s.
    density : float
        Charge density, kg/m³ (only the negligible inertia uses it).
    platen_radius : float or None
        Radius of the computational domain (platens) of a VoF run, m. ``None``: no VoF; the
        charge fills the domain (R = R0, or R = R0 √(h0/h) with ``spread``). Otherwise the
        charge spreads with a VoF free front; ``platen_radius`` must exceed the final radius
        R0 √(h0/h_end) (Eq. (4.7)).
    spread : bool
        Without VoF: the mesh spreads with the mean flow of the charge (free front at its
        rim, Eq. (4.7)); off, the charge fills fixed platens of radius R0.
    friction : FrictionSetup or None
        Fibre-network friction; ``None`` is a Newtonian charge.
    cells_gap : int
        Cells across the gap.
    cells_radial : int or None
        Cells along the radius (default: keeps cells about as long as 4 gap cells at h0).
    wedge_deg : float
        Total wedge angle, degrees (``geometry="wedge"``).
    geometry : {"wedge", "3d"}
        ``"wedge"``: axisymmetric wedge about z (disc charge of radius R0). ``"3d"``: full 3D
        hexahedral mesh of one quarter (x, y ≥ 0, ``symmetryPlane`` patches ``symX``,
        ``symY``) of a **square** charge of half-side R0 filling square platens (fixed
        platens: no ``spread``, no VoF); ``cells_radial`` cells along each side.
    steps : int
        Time steps of the stroke without VoF (fixed Δt).
    courant : float
        Maximum Courant number with a free front (adaptive Δt).
    writes : int
        Number of field write times over the stroke.
    air_mu, air_density : float
        The second phase (VoF only). ``air_mu`` None: μ/1000 — not air's 1.8e-5 Pa·s, whose
        contrast of 1e8 stalls the creeping-flow iteration at the front; the air's pressure
        drop stays ~1e-3 of the charge's either way.
    """

    mu: float
    h0: float
    h_end: float
    R0: float
    speed: float
    density: float = 1900.0
    platen_radius: float | None = None
    spread: bool = False
    friction: FrictionSetup | None = None
    cells_gap: int = 10
    cells_radial: int | None = None
    wedge_deg: float = 2.0
    geometry: str = "wedge"
    steps: int = 100
    courant: float = 0.5
    writes: int = 8
    air_mu: float | None = None
    air_density: float = 1.2

    def __post_init__(self) -> None:
        positive_number("mu (charge viscosity, Pa·s)", self.mu)
        positive_number("h0 (initial gap, m)", self.h0)
        positive_number("h_end (final gap, m)", self.h_end)
        positive_number("R0 (charge radius, m)", self.R0)
        positive_number("speed (closing speed, m/s)", self.speed)
        positive_number("density (kg/m3)", self.density)
        if self.air_mu is not None:
            positive_number("air_mu (Pa·s)", self.air_mu)
        positive_number("air_density (kg/m3)", self.air_density)
        if self.h_end >= self.h0:
            raise InputError(f"h_end: expected a final gap smaller than h0 = {self.h0} m, got {self.h_end} m")
        if self.platen_radius is not None and self.spread:
            raise InputError("spread: the spreading mesh and a VoF domain (platen_radius) are "
                             "exclusive; give one of them")
        if self.platen_radius is not None:
            R_end = self.R0 * math.sqrt(self.h0 / self.h_end)
            if not float(self.platen_radius) > R_end:
                raise InputError(f"platen_radius: the charge reaches R0·√(h0/h_end) = {R_end:.4g} m at "
                                 f"the end of the stroke (Eq. (4.7)); expected a larger domain, got "
                                 f"{self.platen_radius} m (or None for a charge filling the platens)")
        integer("cells_gap", self.cells_gap, 2)
        if self.cells_radial is not None:
            integer("cells_radial", self.cells_radial, 2)
        choice("geometry", self.geometry, ("wedge", "3d"))
        if self.geometry == "3d" and (self.spread or self.platen_radius is not None):
            raise InputError("geometry '3d': only a charge filling fixed square platens is "
                             "written (no spread, no platen_radius); use the wedge for a "
                             "spreading or VoF charge")
        within("wedge_deg", self.wedge_deg, 0.0, 10.0, open_low=True, unit="degrees")
        integer("steps", self.steps, 2)
        integer("writes", self.writes, 1)
        positive_number("courant", self.courant)

    @property
    def press(self) -> Press:
        """The press of this squeeze, the one :class:`smcflow.press.Press`: constant ``speed``
        from ``h0`` to ``h_end``."""
        return Press.constant_speed(self.h0, self.h_end, self.speed)

    @property
    def air_viscosity(self) -> float:
        """Viscosity of the second (air) phase, Pa·s."""
        return float(self.air_mu) if self.air_mu is not None else 1e-3 * self.mu

    @property
    def free_surface(self) -> bool:
        """Whether a VoF front is tracked (charge smaller than the platens)."""
        return self.platen_radius is not None

    @property
    def domain_radius(self) -> float:
        """Radius of the computational domain, m."""
        return float(self.platen_radius) if self.platen_radius is not None else self.R0

    @property
    def stroke_time(self) -> float:
        """Duration of the stroke (h0 − h_end)/speed, s (that of :attr:`press`)."""
        return self.press.end_time

    @property
    def n_radial(self) -> int:
        """Cells along the radius."""
        if self.cells_radial is not None:
            return int(self.cells_radial)
        dz = self.h0 / self.cells_gap
        return max(4, int(round(self.domain_radius / (4.0 * dz))))

    @property
    def wedge_fraction(self) -> float:
        """Fraction of the full charge that the mesh covers (force scaling): wedge_deg/360 of the
        disc, or the quarter of the square in 3D."""
        return float(self.wedge_deg) / 360.0 if self.geometry == "wedge" else 0.25

    def with_mesh(self, cells_gap: int, cells_radial: int | None = None) -> "SqueezeSetup":
        """The same squeeze on another mesh."""
        return replace(self, cells_gap=cells_gap, cells_radial=cells_radial)


@dataclass(frozen=True)
class SqueezeResult:
    """Platen force history of a resolved squeeze.

    Attributes
    ----------
    time : ndarray
        Simulated time, s.
    gap : ndarray
        Gap h = h0 − speed·t, m.
    force : ndarray
        Compressive platen force on the full disc, N (pressure + viscous).
    case_dir : Path
        The OpenFOAM case (kept).
    setup : SqueezeSetup
        What was run.
    """

    time: np.ndarray
    gap: np.ndarray
    force: np.ndarray
    case_dir: Path
    setup: SqueezeSetup = field(repr=False)


def _wedge_block_mesh(setup: SqueezeSetup) -> dict:
    """blockMeshDict data of the axisymmetric wedge (axis along z, collapsed hex at r = 0)."""
    R = setup.domain_radius
    half = math.radians(setup.wedge_deg) / 2.0
    c, s = math.cos(half), math.sin(half)
    h = setup.h0
    verts = np.array([
        [0.0, 0.0, 0.0], [R * c, -R * s, 0.0], [R * c, R * s, 0.0],
        [0.0, 0.0, h], [R * c, -R * s, h], [R * c, R * s, h],
    ])
    blocks = [{"vertices": (0, 1, 2, 0, 3, 4, 5, 3), "cells": (setup.n_radial, 1, setup.cells_gap)}]
    patches = {
        "top": ("wall", [(3, 4, 5, 3)]),
        "bottom": ("wall", [(0, 0, 2, 1)]),
        "outlet": ("patch", [(1, 2, 5, 4)]),
        "front": ("wedge", [(0, 1, 4, 3)]),
        "back": ("wedge", [(0, 3, 5, 2)]),
        "axis": ("empty", [(0, 3, 3, 0)]),
    }
    return block_mesh_dict(verts, blocks, patches)


def _quarter_box_block_mesh(setup: SqueezeSetup) -> dict:
    """blockMeshDict data of the 3D quarter [0, R0]² × [0, h0] of a square charge.

    ``symX`` (x = 0) and ``symY`` (y = 0) are symmetry planes; ``outlet`` the two outer
    sides (pressure 0); ``bottom`` and ``top`` the platens.
    """
    a, h, n = setup.R0, setup.h0, setup.n_radial
    verts = np.array([[0, 0, 0], [a, 0, 0], [a, a, 0], [0, a, 0],
                      [0, 0, h], [a, 0, h], [a, a, h], [0, a, h]], dtype=float)
    blocks = [{"vertices": tuple(range(8)), "cells": (n, n, setup.cells_gap)}]
    patches = {
        "top": ("wall", [(4, 5, 6, 7)]),
        "bottom": ("wall", [(0, 3, 2, 1)]),
        "outlet": ("patch", [(1, 2, 6, 5), (3, 7, 6, 2)]),
        "symX": ("symmetryPlane", [(0, 4, 7, 3)]),
        "symY": ("symmetryPlane", [(0, 1, 5, 4)]),
    }
    return block_mesh_dict(verts, blocks, patches)


def _initial_alpha(setup: SqueezeSetup) -> np.ndarray:
    """Charge fraction per cell: the disc r < R0, exact area fraction in the straddling cells.

    blockMesh numbers the cells radius first, then gap. In the wedge, a cell's area between
    radii r_i, r_{i+1} is proportional to r_{i+1}² − r_i².
    """
    n_r, n_z = setup.n_radial, setup.cells_gap
    r = np.linspace(0.0, setup.domain_radius, n_r + 1)
    frac = np.clip((setup.R0 ** 2 - r[:-1] ** 2) / (r[1:] ** 2 - r[:-1] ** 2), 0.0, 1.0)
    return np.tile(frac, n_z)


#: The file that says smcflow wrote a squeeze case (its folder may then be cleared, see :class:`Case`).
CASE_MARK = ".smcflow-squeeze-case"


def squeeze_case(case_dir: str | Path) -> Case:
    """The :class:`~smcflow.foam.case.Case` of a squeeze case folder, with its mark."""
    return Case(case_dir, mark=CASE_MARK)


def clear_case(case_dir: str | Path) -> None:
    """Delete what an earlier squeeze wrote in ``case_dir``, and nothing else (:meth:`Case.clear`).

    Raises
    ------
    InputError
        The folder holds files smcflow did not write: nothing is deleted.
    """
    squeeze_case(case_dir).clear()


def write_squeeze_case(setup: SqueezeSetup, case_dir: str | Path, *, overwrite: bool = True) -> Path:
    """Write the OpenFOAM case of ``setup`` into ``case_dir`` (mesh not yet generated).

    Parameters
    ----------
    setup : SqueezeSetup
        The squeeze.
    case_dir : path
        Destination folder (an earlier case there is cleared when ``overwrite``, see :func:`clear_case`).
    overwrite : bool
        Replace an existing case (only what smcflow wrote there; other files are refused).

    Returns
    -------
    Path
        The case folder, with ``case.foam`` for ParaView.
    """
    from smcflow.foam.results import write_case_foam

    case = Path(case_dir)
    if case.exists():
        if not overwrite:
            raise InputError(f"case folder {case} exists; pass overwrite=True to replace it")
        squeeze_case(case).clear()
    shutil.copytree(template_dir(), case, dirs_exist_ok=True)

    if setup.geometry == "3d":
        write_foam_dict(case / "system" / "blockMeshDict", _quarter_box_block_mesh(setup))
        sym = {"symX": {"type": "symmetryPlane"}, "symY": {"type": "symmetryPlane"}}
        for name in ("U", "p", "alpha.charge"):
            update_foam_dict(case / "0" / name, {"boundaryField": sym})
    else:
        write_foam_dict(case / "system" / "blockMeshDict", _wedge_block_mesh(setup))

    T = setup.stroke_time
    if setup.free_surface:
        dt0 = T / (20.0 * setup.steps)
        time_ctl = {"deltaT": dt0, "adjustTimeStep": True, "maxCo": float(setup.courant),
                    "maxDeltaT": T / setup.steps}
    else:
        time_ctl = {"deltaT": T / setup.steps, "adjustTimeStep": False}
    friction = setup.friction
    update_foam_dict(case / "system" / "controlDict", {
        "endTime": T, "writeInterval": T / setup.writes, **time_ctl,
        "functions": {"forces": {"p": "pPlaten" if friction is not None else "p"}},
    })

    update_foam_dict(case / "constant" / "transportProperties", {
        "charge": {"nu": setup.mu / setup.density, "rho": setup.density},
        "air": {"nu": setup.air_viscosity / setup.air_density, "rho": setup.air_density},
    })

    if friction is None:
        write_friction_properties(case, "frictionless")
        fibres: dict = {"segregation": False}
    else:
        write_friction_properties(case, friction.model, friction.HK, friction.alpha_r, friction.C)
        fibres = {"phi0": friction.phi0, "segregation": bool(friction.segregation),
                  "slip": bool(friction.slip), "phiMax": friction.phi_max}
    update_foam_dict(case / "constant" / "squeezeProperties",
                     {"freeSurface": setup.free_surface, "fibres": fibres,
                      "platenMotion": {"type": "affine", "speed": setup.speed,
                                       "spreading": bool(setup.spread)}})
    if setup.free_surface:
        update_foam_dict(case / "0" / "alpha.charge", {"internalField": nonuniform(_initial_alpha(setup))})
    else:
        # no VoF: α is not solved and the rim is the charge's own front (spreading mesh) or
        # outlet; a fixed 0 there would show a false front at the rim in ParaView (issue 15)
        update_foam_dict(case / "0" / "alpha.charge",
                         {"boundaryField": {"outlet": {"type": "zeroGradient"}}})
    write_case_foam(case)
    return case


def read_squeeze_result(setup: SqueezeSetup, case_dir: str | Path) -> SqueezeResult:
    """Platen force history of a finished case (``forces`` function object on ``top``).

    The wedge carries the fraction ``wedge_deg/360`` of the disc; the force is scaled to the
    full disc. Compression is positive.
    """
    from smcflow.foam.results import read_forces

    hist = read_forces(case_dir, "forces")
    t = hist.time
    force = hist.total[:, 2] / setup.wedge_fraction
    gap = setup.h0 - setup.speed * t
    return SqueezeResult(time=t, gap=gap, force=force, case_dir=Path(case_dir), setup=setup)


def run_squeeze(setup: SqueezeSetup, case_dir: str | Path, *, parallel: int = 1,
                progress: bool = True, toolchain: "Toolchain | None" = None,
                timeout: float | None = None) -> SqueezeResult:
    """Write, mesh and run the squeeze case; return its platen force history.

    Parameters
    ----------
    setup : SqueezeSetup
        The squeeze.
    case_dir : path
        Case folder (replaced). Kept after the run, also on failure.
    parallel : int
        MPI ranks (> 1: decomposePar, mpirun, reconstructPar).
    progress : bool
        Show a progress bar of simulated time.
    toolchain : Toolchain, optional
        Default: :func:`smcflow.foam.toolchain.find_toolchain`.
    timeout : float, optional
        Seconds after which a step is killed.

    Returns
    -------
    SqueezeResult

    Raises
    ------
    OpenFOAMError
        When blockMesh or the solver fails (the message names the case and quotes OpenFOAM).
    """
    from smcflow.foam.runner import run_solver, run_utility
    from smcflow.foam.toolchain import find_toolchain

    tc = toolchain or find_toolchain()
    case = write_squeeze_case(setup, case_dir)
    run_utility(case, "blockMesh", [], tc, timeout=timeout)
    run_solver(case, SOLVER, parallel=parallel, progress=progress, toolchain=tc, timeout=timeout)
    return read_squeeze_result(setup, case)


_LOG_COLUMNS = ("time", "gap", "eps_dot", "charge_volume", "wetted_platen_area", "fibre_volume",
                "mean_p_seg", "max_p_seg", "segregated_fraction", "platen_mean_M",
                "max_tau_hash", "min_phi_fibre", "max_phi_fibre", "residual", "cuts")


def read_squeeze_log(case_dir: str | Path) -> dict[str, np.ndarray]:
    """Per-step diagnostics written by smcSqueezeFoam (``postProcessing/squeeze/*/squeeze.dat``).

    Returns
    -------
    dict of ndarray
        Columns ``time, gap, eps_dot, charge_volume, wetted_platen_area, fibre_volume,
        mean_p_seg, max_p_seg, segregated_fraction, platen_mean_M, max_tau_hash,
        min_phi_fibre, max_phi_fibre, residual, cuts`` (wedge volumes and areas, SI units;
        ``residual`` is the converged |dp|/|p| of the step's creeping-flow loop, ``cuts`` how
        often the step's time step was halved before it converged).
    """
    base = Path(case_dir) / "postProcessing" / "squeeze"
    starts = time_folders(base)
    if not starts:
        raise InputError(f"no solver diagnostics in {base}: did smcSqueezeFoam run in {case_dir}?")
    rows: list[list[float]] = []
    for _, folder in starts:
        f = folder / "squeeze.dat"
        if not f.is_file():
            continue
        for line in f.read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                vals = [float(x) for x in line.split()]
                if len(vals) == len(_LOG_COLUMNS) - 1:   # a case of a solver before cut-and-retry
                    vals.append(0.0)
                if len(vals) == len(_LOG_COLUMNS):
                    rows.append(vals)
    if not rows:
        raise InputError(f"solver diagnostics in {base} hold no rows")
    a = np.asarray(rows)
    a = a[np.argsort(a[:, 0], kind="stable")]
    return {name: a[:, i] for i, name in enumerate(_LOG_COLUMNS)}


def squeeze_diagnostics(setup: SqueezeSetup, case_dir: str | Path) -> dict:
    """Charge-level results of a resolved squeeze, as JSON-ready lists (SI units).

    * ``front_radius_m``: radius of the wetted area of the moving platen, √(A_wet/π) of the
      full disc (cell-resolved front; the equal-area radius for the 3D square);
    * ``volume_radius_m``: radius of the equal-volume cylinder √(V/(π h)), i.e. Eq. (4.7) when
      the charge volume is conserved;
    * ``charge_volume_drift``, ``fibre_volume_drift``: relative change since the first step;
    * ``mean_p_seg``, ``max_p_seg``: charge-averaged and maximum p_seg (5.2);
    * ``segregated_fraction``: volume fraction of the charge with M < 1 (5.1);
    * ``platen_mean_M``: M averaged over the wetted moving platen;
    * ``worst_residual``: the largest converged |dp|/|p| of any step (a step above the
      solver's ``pressureTolerance`` is never written: it is retried with half the time step,
      up to ``maxTimeStepCuts`` times, then the run fails);
    * ``time_step_cuts``: how often a time step was halved and retried over the run.
    """
    log = read_squeeze_log(case_dir)
    wf = setup.wedge_fraction
    V = log["charge_volume"] / wf
    A = log["wetted_platen_area"] / wf
    Vf = log["fibre_volume"] / wf
    area0 = math.pi * setup.R0 ** 2 if setup.geometry == "wedge" else (2.0 * setup.R0) ** 2
    V0 = area0 * setup.h0
    out = {
        "time_s": log["time"].tolist(),
        "gap_m": log["gap"].tolist(),
        "front_radius_m": np.sqrt(A / math.pi).tolist(),
        "volume_radius_m": np.sqrt(V / (math.pi * log["gap"])).tolist(),
        "charge_volume_m3": V.tolist(),
        "charge_volume_initial_m3": V0,
        "charge_volume_drift": float(V[-1] / V[0] - 1.0),
        "mean_p_seg": log["mean_p_seg"].tolist(),
        "max_p_seg": log["max_p_seg"].tolist(),
        "segregated_fraction": log["segregated_fraction"].tolist(),
        "platen_mean_M": log["platen_mean_M"].tolist(),
        "max_tau_hash_Pa": log["max_tau_hash"].tolist(),
        "worst_residual": float(np.max(log["residual"])),
        "time_step_cuts": int(np.sum(log["cuts"])),
    }
    if setup.friction is not None:
        out["fibre_volume_m3"] = Vf.tolist()
        out["fibre_volume_drift"] = float(Vf[-1] / Vf[0] - 1.0) if Vf[0] > 0 else 0.0
        out["phi_fibre_range"] = [float(log["min_phi_fibre"].min()), float(log["max_phi_fibre"].max())]
    return out


def write_times(case_dir: str | Path) -> list[float]:
    """Write times of a (reconstructed) case, without the initial time (:meth:`Case.write_times`)."""
    return Case(case_dir).write_times("U")


def read_internal_field(case_dir: str | Path, time: float, name: str) -> np.ndarray:
    """Cell values of an ASCII scalar field written by the solver, at full precision.

    (foamToVTK's float32 output is for plots; identities like p_seg = (M + 1) e^(−M) are
    checked on these.) A ``uniform`` field is returned as a one-element array.
    """
    folder = Case(case_dir).time_dir(time)
    if folder is None:
        raise InputError(f"read_internal_field: no time {time:g} in {case_dir}")
    f = folder / name
    if not f.is_file():
        raise InputError(f"read_internal_field: field {name} not written at {time:g} in {case_dir}")
    text = f.read_text()
    i = text.index("internalField")
    entry = text[i:i + 200].split(";")[0]
    if "nonuniform" not in entry:
        return np.array([float(entry.split()[-1])])
    body = text[i:].split("(", 1)[1].split(")", 1)[0]
    return np.array([float(x) for x in body.split()])
