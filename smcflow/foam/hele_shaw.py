"""Planar mould filling with the gap-averaged (Hele-Shaw) visco-friction solver ``smcHeleShawFoam``.

A scene is a mould outline, one or several charges (outline, ply count, ply thickness) and a
press closing profile. :func:`write_case` meshes the mould plane (:mod:`smcflow.plane.mesh`),
writes the fill fraction of each cell, the material (a :class:`~smcflow.rheology.MaterialCard`)
and the gap table h(t); :func:`run` runs the solver and :func:`post_process` writes
``summary.json`` (flow length, charge volume and its conservation error, final gap, mould width,
force, weld lines, wall time), ``force.csv``, plots and VTK. The reduced equations are derived in
``docs/model_hele_shaw.md``; they give Eqs. (4.12)/(4.13) for a homogeneous disc and the
plane-strain squeeze law for a long strip. SI units throughout; the CLI converts.
"""
from __future__ import annotations

import json
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smcflow.errors import InputError, OpenFOAMError
from smcflow.ownership import save_figure
from smcflow.rheology import MaterialCard, default_card
from smcflow.foam.case import Case
from smcflow.foam.dictionary import foam_header as _foam_header
from smcflow.foam.friction import write_friction_properties
from smcflow.foam.polymesh import write_polymesh
from smcflow.press import Press
from smcflow.quantities import check, choice, integer, within
from smcflow.plane import Charge, Outline, PlaneMesh, cell_fractions, contains, plane_mesh, rectangle, with_semicircular_notch

__all__ = ["Charge", "Press", "MouldScene", "HeleShawResult", "FRICTION_MODELS",
           "write_case", "run", "post_process", "read_history", "read_field", "time_names",
           "plate_mould_scene", "CASE_MARK", "gap_averaged_case"]

#: Friction of the scene: ``evolving`` (the law of smcflow.rheology.evolution, which reproduces
#: the calibrated (4.13) exactly at constant speed), ``frozen`` (ε# = ε0#), ``none`` (Newtonian);
#: written to ``constant/frictionProperties`` as the C++ models evolving / frozen / frictionless.
FRICTION_MODELS = ("evolving", "frozen", "none")
_CPP_MODEL = {"evolving": "evolving", "frozen": "frozen", "none": "frictionless"}
SOLVER = "smcHeleShawFoam"


@dataclass(frozen=True)
class MouldScene:
    """A planar mould-filling scene for the gap-averaged solver.

    Attributes
    ----------
    mould : Outline
        Cavity outline, m.
    charges : tuple of Charge
        Charges; overlapping charges stack (their thicknesses add).
    press : Press
        Closing profile.
    material : MaterialCard
        The SMC (μ, H·K, C, bundles).
    cell_size : float
        Mesh cell side, m.
    friction : str
        ``"evolving"`` (ε# = (ε0# − κε)⁺ e^(−ε), :func:`smcflow.rheology.evolution.network_strain`;
        (4.13) exactly at constant speed), ``"frozen"`` (ε# = ε0#) or ``"none"`` (Newtonian).
    stop_time : float or None
        Stop before the end of the stroke (short shot), s.
    n_writes : int
        Number of field snapshots over the run (fill pattern).
    flow_axis : str
        ``"x"`` or ``"y"``: direction along which the flow length is measured from the mould's
        lower bound.
    """

    mould: Outline
    charges: tuple
    press: Press
    material: MaterialCard = field(default_factory=default_card)
    cell_size: float = 5e-3
    friction: str = "evolving"
    stop_time: float | None = None
    n_writes: int = 10
    flow_axis: str = "x"
    time_step_scale: float = 1.0

    def __post_init__(self):
        if isinstance(self.charges, Charge):
            object.__setattr__(self, "charges", (self.charges,))      # one charge, not a tuple of one
        object.__setattr__(self, "charges", tuple(self.charges))
        if not self.charges:
            raise InputError("scene: at least one charge is needed")
        for k, c in enumerate(self.charges):
            if not isinstance(c, Charge):
                raise InputError(f"scene: charges[{k}]: expected a Charge (smcflow.plane.Charge), got {c!r}")
        if not isinstance(self.press, Press):
            raise InputError(f"scene: press: expected a Press (smcflow.press.Press, e.g. "
                             f"Press.constant_speed(start_gap, final_gap, speed)), got {self.press!r}")
        object.__setattr__(self, "cell_size", check("cell_size", self.cell_size, "length", where="scene"))
        if self.friction == "linearised":
            raise InputError("scene: friction 'linearised' is gone: 'evolving' now reproduces the "
                             "calibrated (4.13) exactly at constant speed and stays a local law "
                             "(τ# ∝ ε̇, never negative); use friction = \"evolving\"")
        choice("friction", self.friction, FRICTION_MODELS, where="scene")
        choice("flow_axis", self.flow_axis, ("x", "y"), where="scene")
        if self.stop_time is not None:
            object.__setattr__(self, "stop_time", check("stop_time", self.stop_time, "time", where="scene", low=1e-12))
        object.__setattr__(self, "n_writes", integer("n_writes", self.n_writes, 1, where="scene"))
        object.__setattr__(self, "time_step_scale", within("time_step_scale", self.time_step_scale, 0.0, 16.0,
                                                           open_low=True, where="scene"))
        if self.press.start_gap is None:
            object.__setattr__(self, "press", self.press.starting_at(max(c.thickness for c in self.charges)))

    @property
    def end_time(self) -> float:
        """Simulated end time: the stroke's end or the short-shot stop, s."""
        if self.stop_time is None:
            return self.press.end_time
        return min(self.stop_time, self.press.end_time)

    @property
    def end_gap(self) -> float:
        """Gap at the end of the run, m."""
        return float(self.press.gap(self.end_time))

    @property
    def charge_volume(self) -> float:
        """Geometric volume of all charges, m³."""
        return float(sum(c.volume for c in self.charges))


@dataclass(frozen=True)
class HeleShawResult:
    """What a run produced.

    Attributes
    ----------
    case_dir : Path
        The OpenFOAM case.
    summary : dict
        The content of ``summary.json``.
    history : dict of ndarray
        Per-step history (time, gap, force, ...), SI units.
    """

    case_dir: Path
    summary: dict
    history: dict


def plate_mould_scene(final_gap: float = 5e-3, speed: float = 2e-3, cell_size: float = 5e-3,
                      plies: int = 3, ply_thickness: float = 2e-3, notch: bool = True,
                      material: MaterialCard | None = None, stop_time: float | None = None,
                      friction: str = "evolving", n_writes: int = 10) -> MouldScene:
    """The thesis's plate mould (§2.2.3, Fig. 2.1).

    800 × 600 mm cavity with a semicircular notch of radius 75 mm at mid-height of the far short
    side (the side opposite the charge; Fig. 2.1 is not in the text, so the side is our choice),
    a 600 × 200 mm charge of ``plies`` plies at the left border (full width: a channel flow from
    left to right), closing at constant ``speed`` from the charge thickness to ``final_gap``
    (5, 4 or 3 mm in the thesis).
    """
    mould = _plate_outline(notch)
    charge = Charge(rectangle(0.0, 0.0, 0.2, 0.6, "charge"), plies=plies, ply_thickness=ply_thickness)
    if not final_gap < charge.thickness:
        raise InputError(f"plate mould: final gap {final_gap * 1e3:.3g} mm is not smaller than the charge "
                         f"({plies} × {ply_thickness * 1e3:.3g} mm): the platen never squeezes it; "
                         "choose a smaller final gap or more plies")
    press = Press.constant_speed(charge.thickness, final_gap, speed)
    return MouldScene(mould, (charge,), press, material or default_card(), cell_size, friction,
                      stop_time, n_writes, "x")


def _plate_outline(notch: bool) -> Outline:
    plate = rectangle(0.0, 0.0, 0.8, 0.6, "plate mould")
    return with_semicircular_notch(plate, (0.8, 0.3), 0.075, outward=True) if notch else plate


# --------------------------------------------------------------------------- case writing

def _check_scene(scene: MouldScene, mesh: PlaneMesh, fractions: list[np.ndarray]) -> None:
    """Refuse scenes the solver cannot answer, with the reason and the fix."""
    mould = scene.mould
    if not scene.material.mu > 0:
        raise InputError(f"material {scene.material.name}: mu: expected a viscosity > 0 (Pa s) for the "
                         f"gap-averaged flow, got {scene.material.mu!r}")
    for k, (c, f) in enumerate(zip(scene.charges, fractions), start=1):
        name = f"charge {k} ({c.outline.name})"
        v = c.outline.vertices
        # vertices on the wall are fine: test points pulled slightly towards the charge centre
        centre = v.mean(axis=0)
        inside = contains(mould, v[:, 0] + 1e-9 * (centre[0] - v[:, 0]), v[:, 1] + 1e-9 * (centre[1] - v[:, 1]))
        outside_area = float(f[~mesh.mask].sum()) * mesh.dx**2
        if not inside.all() or outside_area > 1e-6 * c.outline.area:
            bad = v[~inside][0] if (~inside).any() else None
            where = f" (vertex ({bad[0]:.4g}, {bad[1]:.4g}) m)" if bad is not None else ""
            raise InputError(f"{name} lies partly outside the mould {mould.name}{where}: "
                             f"{outside_area * 1e6:.0f} mm² of it is off the cavity; move it inside")
        if f.sum() == 0:
            raise InputError(f"{name} covers no mesh cell at cell_size {scene.cell_size} m; refine the mesh")
    thick = max(c.thickness for c in scene.charges)
    grid_thickness = sum(f * c.thickness for c, f in zip(scene.charges, fractions))
    h_contact = float(grid_thickness.max())
    if scene.press.start_gap < h_contact * (1 - 1e-9):
        raise InputError(f"press: start gap {scene.press.start_gap * 1e3:.3g} mm is smaller than the "
                         f"stacked charge ({h_contact * 1e3:.3g} mm); start at or above the charge")
    if scene.press.final_gap >= thick:
        raise InputError(f"press: final gap {scene.press.final_gap * 1e3:.3g} mm is not smaller than the "
                         f"thickest charge ({thick * 1e3:.3g} mm): the platen never squeezes the charge; "
                         "choose a smaller final gap or a thicker charge")
    volume = float(sum((f * c.thickness).sum() for c, f in zip(scene.charges, fractions))) * mesh.dx**2
    capacity = mesh.area * scene.end_gap
    if volume > capacity * (1 - 1e-9):
        raise InputError(f"the charges ({volume * 1e6:.4g} cm³) overfill the cavity at the gap "
                         f"{scene.end_gap * 1e3:.3g} mm ({capacity * 1e6:.4g} cm³): the mould is full at "
                         f"h = {volume / mesh.area * 1e3:.3g} mm; use a final gap above that, a smaller charge "
                         "or stop_time for a short shot")


def _write_scalar_field(case: Path, name: str, dims: str, values: np.ndarray) -> None:
    body = "\n".join(f"{v:.12g}" for v in values)
    text = (_foam_header("volScalarField", name, "0") + f"dimensions      {dims};\n\n"
            f"internalField   nonuniform List<scalar>\n{len(values)}\n(\n{body}\n)\n;\n\n"
            "boundaryField\n{\n    walls\n    {\n        type            zeroGradient;\n    }\n"
            "    frontAndBack\n    {\n        type            empty;\n    }\n}\n")
    (case / "0" / name).write_text(text)


#: The file that says smcflow wrote a gap-averaged case (its folder may then be cleared, see :class:`Case`).
CASE_MARK = ".smcflow-hele-shaw-case"


def gap_averaged_case(case_dir: str | Path) -> Case:
    """The :class:`Case` of a gap-averaged case folder, with the mark that says smcflow wrote it."""
    return Case(case_dir, mark=CASE_MARK)


def write_case(scene: MouldScene, case_dir: str | Path) -> tuple[PlaneMesh, float]:
    """Write the OpenFOAM case of a scene.

    Parameters
    ----------
    scene : MouldScene
        The scene.
    case_dir : str or Path
        Folder to create. An earlier case there is cleared first (:meth:`Case.clear`: its time
        folders, ``constant``, ``system``, logs, ``postProcessing``, ...), so that no time folder of
        an earlier run is read as this run's — only a case smcflow wrote (its :data:`CASE_MARK`);
        a folder holding anything else (a user's own OpenFOAM case included) is refused.

    Returns
    -------
    (PlaneMesh, float)
        The mesh and the discrete charge volume Σ α h A at t = 0, m³.

    Raises
    ------
    InputError
        A charge outside the mould, a final gap not below the charge, an overfilled cavity,
        a start gap below the charge; a case folder holding files smcflow did not write (nothing
        is deleted).
    """
    case = Path(case_dir)
    mesh = plane_mesh(scene.mould, scene.cell_size)
    fractions = [cell_fractions(c.outline, mesh.x0, mesh.y0, mesh.dx, mesh.nx, mesh.ny) for c in scene.charges]
    _check_scene(scene, mesh, fractions)

    h0 = scene.press.start_gap
    thickness = sum(f * c.thickness for c, f in zip(scene.charges, fractions))  # (ny, nx), m
    # label of the charge that contributes most material to a cell
    stack = np.stack([f * c.thickness for c, f in zip(scene.charges, fractions)])
    label = np.where(thickness > 0, np.argmax(stack, axis=0) + 1, 0).astype(float)
    alpha = (thickness / h0)[mesh.mask]
    # the material already touches both platens where the stack of the charges covering the cell
    # reaches the start gap (a partly covered edge cell of such a charge is a front cell)
    top = sum(np.where(f > 0, c.thickness, 0.0) for c, f in zip(scene.charges, fractions))
    contact = (top >= h0 * (1 - 1e-9))[mesh.mask].astype(float)
    card = scene.material
    # bundle volume per cell volume, α φ (docs/fields.md: the same field as smcSqueezeFoam's)
    phi_fibre = card.phi * alpha

    foam_case = gap_averaged_case(case)
    if case.exists():
        foam_case.clear()                   # an earlier run's time folders would be read as this run's
    for sub in ("0", "constant", "system"):
        (case / sub).mkdir(parents=True, exist_ok=True)
    foam_case.write_mark(f"written by smcflow ({SOLVER} case)\n")
    write_polymesh(mesh, case)
    _write_scalar_field(case, "alpha.charge", "[0 0 0 0 0 0 0]", alpha)
    _write_scalar_field(case, "p", "[1 -1 -2 0 0 0 0]", np.zeros(mesh.n_cells))
    _write_scalar_field(case, "phiFibre", "[0 0 0 0 0 0 0]", phi_fibre)
    _write_scalar_field(case, "tag", "[0 0 0 0 0 0 0]", label[mesh.mask])
    _write_scalar_field(case, "contact", "[0 0 0 0 0 0 0]", contact)

    alpha_r = card.alpha * card.r
    (case / "constant" / "smcProperties").write_text(
        _foam_header("dictionary", "smcProperties", "constant")
        + f"// material card {card.name}; SI units\n"
        f"mu              [1 -1 -1 0 0 0 0] {card.mu!r};   // Pa s (Eq. (4.12))\n")
    write_friction_properties(case, _CPP_MODEL[scene.friction], card.HK, alpha_r, card.C)
    rows = "\n".join(f"    ({t:.12g} {h:.12g})" for t, h in zip(scene.press.times, scene.press.gaps))
    (case / "constant" / "pressProperties").write_text(
        _foam_header("dictionary", "pressProperties", "constant")
        + f"// gap between the platens h(t), m; from {h0 * 1e3:.4g} mm to {scene.press.final_gap * 1e3:.4g} mm\n"
        f"gap             table\n(\n{rows}\n);\n\nfullTolerance   1e-6;\n")

    end = scene.end_time
    k = scene.time_step_scale          # accuracy on demand scales every time-step limit together
    (case / "system" / "controlDict").write_text(
        _foam_header("dictionary", "controlDict", "system")
        + f"application     {SOLVER};\nstartFrom       startTime;\nstartTime       0;\n"
        f"stopAt          endTime;\nendTime         {end:.12g};\ndeltaT          {end * 1e-4:.12g};\n"
        f"writeControl    adjustableRunTime;\nwriteInterval   {end / int(scene.n_writes):.12g};\n"
        "purgeWrite      0;\nwriteFormat     ascii;\nwritePrecision  15;\nwriteCompression off;\n"
        "timeFormat      general;\ntimePrecision   10;\nrunTimeModifiable false;\n"
        f"maxDeltaT       {end / 50 * k:.12g};\nmaxGapStep      {0.005 * k:.12g};\nmaxFillCo       {0.25 * k:.12g};\n")
    (case / "system" / "fvSchemes").write_text(
        _foam_header("dictionary", "fvSchemes", "system")
        + "ddtSchemes { default Euler; }\ngradSchemes { default Gauss linear; }\n"
        "divSchemes { default none; div(phi,state) Gauss upwind; }\n"
        "laplacianSchemes { default Gauss linear corrected; }\n"
        "interpolationSchemes { default linear; }\nsnGradSchemes { default corrected; }\n")
    (case / "system" / "fvSolution").write_text(
        _foam_header("dictionary", "fvSolution", "system")
        + "solvers\n{\n    p\n    {\n        solver          GAMG;\n        smoother        GaussSeidel;\n"
        "        tolerance       1e-12;\n        relTol          0;\n        maxIter         5000;\n    }\n}\n")
    volume0 = float((alpha * h0).sum()) * mesh.dx**2
    return mesh, volume0


# --------------------------------------------------------------------------- reading results

_HISTORY_COLUMNS = ("time", "gap", "gap_rate", "eps_dot", "force", "force_viscous", "force_friction",
                    "contact_area", "volume", "full_cells", "free_cells", "p_seg_mean", "tau_hash_mean")


def read_history(case_dir: str | Path) -> dict[str, np.ndarray]:
    """Per-step history written by the solver (``postProcessing/heleShaw/history.dat``), SI units."""
    path = Path(case_dir) / "postProcessing" / "heleShaw" / "history.dat"
    if not path.is_file():
        raise OpenFOAMError(f"{SOLVER} wrote no history file {path}", case_dir=str(case_dir))
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.shape[0] == 0:
        raise OpenFOAMError(f"{SOLVER} history {path} is empty: the run made no time step",
                            case_dir=str(case_dir))
    return {k: data[:, i] for i, k in enumerate(_HISTORY_COLUMNS)}


def time_names(case_dir: str | Path) -> list[str]:
    """Names of the written time folders of a case, sorted by time (``0`` included):
    :meth:`smcflow.foam.case.Case.time_names`."""
    return Case(case_dir).time_names()


_NUM = re.compile(r"internalField\s+(uniform\s+([^;]+);|nonuniform\s+List<(\w+)>\s*(\d+)\s*\()", re.S)


def read_field(case_dir: str | Path, time_name: str, name: str, n_cells: int) -> np.ndarray:
    """Internal values of an ASCII volScalarField/volVectorField written by the solver.

    Returns an (n_cells,) array for scalars and (n_cells, 3) for vectors.
    """
    path = Path(case_dir) / time_name / name
    if not path.is_file():
        raise OpenFOAMError(f"field {name} missing at time {time_name}", case_dir=str(case_dir))
    text = path.read_text()
    m = _NUM.search(text)
    if m is None:
        raise OpenFOAMError(f"cannot read internalField of {path}", case_dir=str(case_dir))
    if m.group(2) is not None:
        val = m.group(2).strip()
        if val.startswith("("):
            return np.tile(np.array(val.strip("()").split(), float), (n_cells, 1))
        return np.full(n_cells, float(val))
    kind, n = m.group(3), int(m.group(4))
    start = m.end()
    if kind == "scalar":
        end = text.index(")", start)
        arr = np.array(text[start:end].split(), float)
    else:
        end = text.index("\n)", start)
        arr = np.array(text[start:end].replace("(", " ").replace(")", " ").split(), float).reshape(n, 3)
    if arr.shape[0] != n:
        raise OpenFOAMError(f"{path}: expected {n} values, read {arr.shape[0]}", case_dir=str(case_dir))
    return arr


# --------------------------------------------------------------------------- running

def run(scene: MouldScene, out_dir: str | Path, progress: bool = True, vtk: bool = True,
        plots: bool = True, toolchain=None, log=None) -> HeleShawResult:
    """Write, run and post-process a scene.

    Parameters
    ----------
    scene : MouldScene
        The scene.
    out_dir : str or Path
        Output folder: ``case/`` (the OpenFOAM case), ``summary.json``, ``force.csv``, plots.
    progress : bool
        Show a progress bar in simulated time.
    vtk : bool
        Convert the case to VTK (``foamToVTK``) and write ``case.foam``.
    plots : bool
        Write the PNG plots.
    toolchain : Toolchain, optional
        OpenFOAM toolchain; found with :func:`smcflow.foam.toolchain.find_toolchain` by default.
    log : callable, optional
        Receives the line said when the solver ends and post-processing starts (by default it is
        printed on stderr when ``progress``).

    Returns
    -------
    HeleShawResult

    Raises
    ------
    InputError
        The scene cannot be run (see :func:`write_case`).
    OpenFOAMError
        The solver failed or is not compiled.
    """
    from smcflow.foam.runner import run_solver

    t0 = time.perf_counter()
    out = Path(out_dir)
    case = out / "case"
    mesh, volume0 = write_case(scene, case)
    t1 = time.perf_counter()
    run_solver(case, SOLVER, parallel=1, progress=progress, end_time=scene.end_time, toolchain=toolchain)
    t2 = time.perf_counter()
    # foamToVTK and the plots take seconds to minutes after the solver's bar: say so
    msg = "post-processing (" + ", ".join(["history"] + (["foamToVTK"] if vtk else []) + (["plots"] if plots else [])) + ") …"
    if log is not None:
        log(msg)
    elif progress:
        print(msg, file=sys.stderr, flush=True)
    result = post_process(scene, case, mesh, volume0, out, solver_seconds=t2 - t1, vtk=vtk, plots=plots,
                          toolchain=toolchain)
    result.summary["seconds"] = time.perf_counter() - t0
    (out / "summary.json").write_text(json.dumps(result.summary, indent=2))
    return result


def _front_position(mesh: PlaneMesh, alpha: np.ndarray, axis: str) -> tuple[float, np.ndarray]:
    """Mean front position along ``axis`` from the mould's lower bound, and the per-line positions.

    On each grid line along the axis that holds a full cell, the sharp front lies after the last
    full cell (α ≥ 0.999) by the fill fraction of the next cell: position = (k + 1 + α_{k+1}) dx.
    """
    g = mesh.to_grid(alpha, fill=0.0)
    if axis == "y":
        g = g.T
    n = g.shape[1]
    pos = []
    for row in g:
        full = np.nonzero(row >= 0.999)[0]
        if len(full) == 0:
            continue
        k = int(full[-1])
        nxt = min(float(row[k + 1]), 1.0) if k + 1 < n else 0.0
        pos.append((k + 1.0 + nxt) * mesh.dx)
    pos = np.array(pos)
    return (float(pos.mean()) if len(pos) else 0.0), pos


def _fill_time(hist: dict, area: float, full: float = 1 - 1e-3) -> float | None:
    """The time the charge first covers the cavity (contact area ≥ ``full`` × mould area),
    interpolated between steps; None when the mould does not fill."""
    a = np.asarray(hist["contact_area"], float) / area
    t = np.asarray(hist["time"], float)
    k = np.flatnonzero(a >= full)
    if not k.size:
        return None
    i = int(k[0])
    if i == 0 or a[i] == a[i - 1]:
        return float(t[i])
    return float(t[i - 1] + (full - a[i - 1]) * (t[i] - t[i - 1]) / (a[i] - a[i - 1]))


def _weld_faces(mesh: PlaneMesh, alpha: np.ndarray, tag: np.ndarray) -> int:
    """Number of cell faces between two filled cells carrying material of different charges."""
    a = mesh.to_grid(alpha, fill=0.0)
    t = np.rint(mesh.to_grid(tag, fill=0.0))
    filled = a >= 0.5
    n = 0
    for sl0, sl1 in (((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
                     ((slice(None, -1), slice(None)), (slice(1, None), slice(None)))):
        both = filled[sl0] & filled[sl1] & (t[sl0] > 0) & (t[sl1] > 0)
        n += int((both & (t[sl0] != t[sl1])).sum())
    return n


def post_process(scene: MouldScene, case_dir: str | Path, mesh: PlaneMesh, volume0: float,
                 out_dir: str | Path, solver_seconds: float = float("nan"), vtk: bool = True,
                 plots: bool = True, toolchain=None) -> HeleShawResult:
    """Summary, force CSV, plots and VTK of a finished run.

    ``summary.json`` holds (SI units): ``flow_length_m`` (mean front position along the flow
    axis at the end), ``flow_length_mass_conservation_m`` (charge volume / (mould width × final
    gap)), ``charge_volume_m3`` (geometric), ``charge_volume_discrete_m3``, ``charge_volume_error``
    (relative change of the material volume over the run), ``final_gap_m``, ``mould_width_m``
    (mould extent across the flow axis), ``max_force_N``, ``final_force_N``, ``filled``,
    ``short_shot``, ``weld_faces``/``weld_line_length_m``, ``p_seg_mean``, ``n_cells``,
    ``cell_size_m``, ``solver_seconds`` and ``seconds``.
    """
    case = Path(case_dir)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    hist = read_history(case)
    times = time_names(case)
    last = times[-1]
    n = mesh.n_cells
    alpha = read_field(case, last, "alpha.charge", n)
    tag = read_field(case, last, "tag", n)
    status = {}
    sp = case / "postProcessing" / "heleShaw" / "status.dat"
    if sp.is_file():
        for line in sp.read_text().splitlines():
            k, _, v = line.partition(" ")
            status[k] = float(v)
    # the history holds the state at the start of each step, then the final state (finalForce.H)
    final_gap = float(status.get("gap", scene.end_gap))
    flow_len, _ = _front_position(mesh, alpha, scene.flow_axis)
    xmin, ymin, xmax, ymax = scene.mould.bounds
    width = (ymax - ymin) if scene.flow_axis == "x" else (xmax - xmin)
    vol_final = float(np.sum(alpha)) * mesh.dx**2 * final_gap
    weld = _weld_faces(mesh, alpha, tag)
    summary = {
        "flow_length_m": flow_len,
        "flow_length_mass_conservation_m": scene.charge_volume / (width * final_gap),
        "charge_volume_m3": scene.charge_volume,
        "charge_volume_discrete_m3": volume0,
        "charge_volume_error": (vol_final - volume0) / volume0,
        "final_gap_m": final_gap,
        "mould_width_m": width,
        "mould_area_m2": mesh.area,
        "max_force_N": float(hist["force"].max()),
        "final_force_N": float(hist["force"][-1]),
        "final_time_s": float(status.get("endTime", hist["time"][-1])),
        "filled": bool(status.get("filled", 0.0)),
        "fill_time_s": _fill_time(hist, mesh.area),
        "short_shot": bool(scene.stop_time is not None and scene.stop_time < scene.press.end_time),
        "fill_fraction_of_cavity": float(np.minimum(alpha, 1).sum() / n),
        "weld_faces": weld,
        "weld_line_length_m": weld * mesh.dx,
        "p_seg_mean": float(hist["p_seg_mean"][-1]),
        "friction": scene.friction,
        "material": scene.material.name,
        "n_cells": n,
        "cell_size_m": mesh.dx,
        "steps": int(len(hist["time"])),
        "solver_seconds": solver_seconds,
        "seconds": solver_seconds,
    }
    header = "time_s,gap_m,force_N,force_viscous_N,force_friction_N,contact_area_m2,volume_m3,p_seg_mean"
    cols = np.column_stack([hist[k] for k in ("time", "gap", "force", "force_viscous", "force_friction",
                                              "contact_area", "volume", "p_seg_mean")])
    np.savetxt(out / "force.csv", cols, delimiter=",", header=header, comments="", fmt="%.10g")
    if plots:
        _plots(scene, case, mesh, times, hist, out)
    if vtk:
        from smcflow.foam.results import foam_to_vtk, write_case_foam
        write_case_foam(case)
        foam_to_vtk(case, toolchain=toolchain) if _accepts_toolchain(foam_to_vtk) else foam_to_vtk(case)
        summary["vtk_dir"] = str(case / "VTK")
        summary["case_foam"] = str(case / "case.foam")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return HeleShawResult(case, summary, hist)


def _accepts_toolchain(fn) -> bool:
    import inspect
    try:
        return "toolchain" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


def _plots(scene: MouldScene, case: Path, mesh: PlaneMesh, times: list[str], hist: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = mesh.n_cells
    x = mesh.x0 + (np.arange(mesh.nx) + 0.5) * mesh.dx
    y = mesh.y0 + (np.arange(mesh.ny) + 0.5) * mesh.dx
    mv = np.vstack([scene.mould.vertices, scene.mould.vertices[:1]]) * 1e3

    fig, ax = plt.subplots(figsize=(8, 6))
    ax.plot(mv[:, 0], mv[:, 1], "k-", lw=1.5)
    cmap = plt.get_cmap("viridis")
    tv = [float(t) for t in times]
    for k, tn in enumerate(times):
        a = mesh.to_grid(read_field(case, tn, "alpha.charge", n), fill=0.0)
        h = float(scene.press.gap(tv[k]))
        if a.max() >= 0.5 and a.min() < 0.5:
            ax.contour(x * 1e3, y * 1e3, a, levels=[0.5], colors=[cmap(k / max(len(times) - 1, 1))])
        ax.plot([], [], color=cmap(k / max(len(times) - 1, 1)), label=f"t = {tv[k]:.3g} s, h = {h * 1e3:.3g} mm")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("Fill pattern: front (α = 1/2) over time")
    ax.legend(fontsize=7, loc="upper right")
    save_figure(fig, out / "fill_pattern.png", dpi=120, bbox_inches="tight")
    plt.close(fig)

    last = times[-1]
    fig, axs = plt.subplots(1, 3, figsize=(16, 4.5))
    alpha = read_field(case, last, "alpha.charge", n)
    material = mesh.to_grid(alpha, fill=np.nan) >= 0.5
    for ax, name, label in zip(axs, ("pSeg", "phiFibre", "tauHash"),
                               ("p_seg (Eq. 5.2)", "bundle volume per cell volume αφ (Eq. 4.32)", "τ# (Pa)")):
        g = mesh.to_grid(read_field(case, last, name, n))
        g[~material] = np.nan
        im = ax.pcolormesh(x * 1e3, y * 1e3, g, shading="auto")
        ax.plot(mv[:, 0], mv[:, 1], "k-", lw=1)
        ax.set_aspect("equal")
        ax.set_title(f"{label} at t = {float(last):.3g} s, h = {float(scene.press.gap(float(last))) * 1e3:.3g} mm")
        fig.colorbar(im, ax=ax, shrink=0.8)
    save_figure(fig, out / "maps.png", dpi=110, bbox_inches="tight")
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.plot(hist["time"], hist["force"] / 1e3, label="total")
    a1.plot(hist["time"], hist["force_viscous"] / 1e3, "--", label="viscous")
    a1.plot(hist["time"], hist["force_friction"] / 1e3, ":", label="friction")
    a1.set_xlabel("t (s)")
    a1.set_ylabel("press force (kN)")
    a1.legend()
    a2.plot(hist["gap"] * 1e3, hist["force"] / 1e3)
    a2.invert_xaxis()
    a2.set_xlabel("gap h (mm)")
    a2.set_ylabel("press force (kN)")
    save_figure(fig, out / "force.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
