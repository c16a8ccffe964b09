"""Reading OpenFOAM results back: forces function object, fields via foamToVTK/meshio, case.foam.

* Platen forces come from the ``forces`` function object (full double precision text), never
  from float32 VTK files (docs/design.md §4). In v1912 it writes
  ``postProcessing/<name>/<startTime>/force.dat`` with tab-separated vector columns
  ``Time (total) (pressure) (viscous) [(porous)]``; a restarted run opens a new
  ``<startTime>`` folder (and ``force_<t>.dat`` if the file exists). Older ESI versions wrote
  ``forces.dat`` with ``Time ((pressure) (viscous) (porous)) ((moments))``; both are read.
* Fields: ``foamToVTK`` writes ``VTK/<case>_<timeIndex>/internal.vtu`` (listed with their
  times in ``VTK/<case>.vtm.series``); meshio reads those (wedge cells included).
* ``case.foam``: an empty file that ParaView and pyvista's ``OpenFOAMReader`` open directly
  (patches, moving meshes).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Sequence

import numpy as np

from smcflow.errors import InputError
from smcflow.foam.case import time_folders
from smcflow.foam.runner import run_utility
from smcflow.foam.toolchain import Toolchain

if TYPE_CHECKING:  # heavy imports only when used
    import meshio
    import pyvista

__all__ = [
    "ForceHistory",
    "read_forces",
    "foam_to_vtk",
    "vtk_times",
    "read_fields",
    "write_case_foam",
    "open_foam_reader",
    "time_dirs",
    "cell_values",
    "cell_centres",
]

_NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?nan|[-+]?inf", re.IGNORECASE)


@dataclass(frozen=True)
class ForceHistory:
    """Integrated force on the patches of a ``forces`` function object, in newtons.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Simulated time, s (increasing; restarts merged).
    total, pressure, viscous : ndarray, shape (n, 3)
        Force vectors, N (in the coordinate system of the function object).
    porous : ndarray, shape (n, 3)
        Porous-media contribution, N (zeros when not written).
    """

    time: np.ndarray
    total: np.ndarray
    pressure: np.ndarray
    viscous: np.ndarray
    porous: np.ndarray


def _parse_force_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Rows of numbers of a force file: ``(time (n,), values (n, k))``; header lines skipped."""
    times, rows = [], []
    for lineno, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        nums = _NUM.findall(s)
        if len(nums) < 2:
            raise InputError(f"{path}:{lineno}: expected a time and force vectors, got {s[:80]!r}")
        times.append(float(nums[0]))
        rows.append([float(x) for x in nums[1:]])
    if not rows:
        return np.empty(0), np.empty((0, 9))
    width = {len(r) for r in rows}
    if len(width) != 1:
        # a run killed mid-write leaves a truncated last line
        keep = max(width, key=lambda w: sum(len(r) == w for r in rows))
        pairs = [(t, r) for t, r in zip(times, rows) if len(r) == keep]
        times, rows = [p[0] for p in pairs], [p[1] for p in pairs]
    return np.asarray(times), np.asarray(rows)


def _to_components(values: np.ndarray, legacy: bool, path: Path) -> tuple[np.ndarray, ...]:
    n, k = values.shape
    zeros = np.zeros((n, 3))
    if not legacy:
        # v1912 force.dat: total, pressure, viscous [, porous]
        if k not in (9, 12):
            raise InputError(f"{path}: expected 9 or 12 force components per line "
                             f"(total, pressure, viscous[, porous]), got {k}")
        total, pres, visc = values[:, 0:3], values[:, 3:6], values[:, 6:9]
        por = values[:, 9:12] if k == 12 else zeros
        return total, pres, visc, por
    # legacy forces.dat: ((pressure) (viscous) (porous)) ((moments ...)) -> first 9 are forces
    if k < 6:
        raise InputError(f"{path}: expected at least pressure and viscous vectors, got {k} numbers")
    pres, visc = values[:, 0:3], values[:, 3:6]
    por = values[:, 6:9] if k >= 9 else zeros
    return pres + visc + por, pres, visc, por


#: ``(time, path)`` of the numbered sub-folders of a case or of a function object's output, sorted:
#: :func:`smcflow.foam.case.time_folders`, the listing of :class:`~smcflow.foam.case.Case`.
time_dirs = time_folders


def read_forces(case: str | Path, name: str = "forces") -> ForceHistory:
    """Read the force history of the ``forces`` function object called ``name``.

    Parameters
    ----------
    case : path
        Case folder.
    name : str
        Name of the function object (its sub-dictionary name in ``controlDict.functions``).

    Returns
    -------
    ForceHistory
        Restarts merged: each later ``<startTime>`` folder replaces the rows at and after its
        start time.

    Raises
    ------
    InputError
        When no output of that function object exists or a file is malformed.
    """
    base = Path(case) / "postProcessing" / name
    starts = time_dirs(base)
    if not starts:
        raise InputError(f"no forces output in {base}: expected <startTime>/force.dat; "
                         "is a `forces` function object called "
                         f"{name!r} in system/controlDict and did the solver run?")
    t_all = np.empty(0)
    v_all: list[np.ndarray] | None = None
    for t0, folder in starts:
        files = sorted(folder.glob("force*.dat"), key=lambda p: (p.name != "force.dat", p.name))
        legacy = False
        if not files:
            files = sorted(folder.glob("forces*.dat"))
            legacy = True
        for f in files:
            t, vals = _parse_force_file(f)
            if t.size == 0:
                continue
            comps = _to_components(vals, legacy or f.name.startswith("forces"), f)
            keep = t_all < t[0]
            t_all = np.concatenate([t_all[keep], t])
            if v_all is None:
                v_all = list(comps)
            else:
                v_all = [np.vstack([a[keep], c]) for a, c in zip(v_all, comps)]
    if v_all is None:
        raise InputError(f"forces output in {base} holds no data rows yet")
    order = np.argsort(t_all, kind="stable")
    return ForceHistory(time=t_all[order], total=v_all[0][order], pressure=v_all[1][order],
                        viscous=v_all[2][order], porous=v_all[3][order])


_VTU_TIME = re.compile(r"time='([^']+)'")


def vtk_times(case: str | Path, vtk_dir: str = "VTK") -> dict[float, Path]:
    """``{time: internal.vtu path}`` of the foamToVTK output already in ``<case>/<vtk_dir>``.

    The time of each ``<case>_<index>/internal.vtu`` is read from the comment foamToVTK
    writes on its second line (``<!-- case='..' time='0.05' index='10' -->``); the
    ``.vtm.series`` file is not used because each foamToVTK call rewrites it with only the
    times of that call.
    """
    case = Path(case).resolve()
    out: dict[float, Path] = {}
    for vtu in sorted((case / vtk_dir).glob("*/internal.vtu")):
        with open(vtu, "rb") as fh:
            head = fh.read(400).decode("ascii", errors="replace")
        m = _VTU_TIME.search(head)
        if m:
            try:
                out[float(m.group(1))] = vtu
            except ValueError:
                continue
    return dict(sorted(out.items()))


def foam_to_vtk(case: str | Path, times: str | Sequence[float] | None = None, *,
                fields: Sequence[str] | None = None, toolchain: Toolchain | None = None,
                boundary: bool = True) -> dict[float, Path]:
    """Run ``foamToVTK`` and return ``{time: path of internal.vtu}``.

    Parameters
    ----------
    case : path
        Case folder (reconstructed if it ran in parallel).
    times : "latest", sequence of float, or None
        Which times to convert: all (None), the latest, or the given ones.
    fields : sequence of str, optional
        Restrict to these fields.
    toolchain : Toolchain, optional
        Default :func:`smcflow.foam.toolchain.find_toolchain`.
    boundary : bool
        Also write the patches (``boundary/*.vtp``).
    """
    args: list[str] = []
    names: dict[float, str] = {}
    if times == "latest":
        args.append("-latestTime")
    elif times is not None:
        folders = time_dirs(Path(case))
        for t in times:
            hit = [(v, d.name) for v, d in folders if _same_time(v, float(t))]
            if not hit:
                raise InputError(f"foam_to_vtk(times): {float(t):g} is not a time folder of {case}; "
                                 f"available: {', '.join(d.name for _, d in folders)}")
            names[hit[0][0]] = hit[0][1]
        args += ["-time", ",".join(names.values())]
    if fields:
        args += ["-fields", "(" + " ".join(fields) + ")"]
    if not boundary:
        args.append("-no-boundary")
    run_utility(case, "foamToVTK", args, toolchain)
    found = vtk_times(case)
    if times is None or times == "latest":
        return found if times is None else dict(list(found.items())[-1:])
    return {t: p for t, p in found.items() if any(_same_time(t, w) for w in names)}


def _same_time(a: float, b: float) -> bool:
    # time folder names carry timePrecision digits (6 by default); VTK headers ~6 too
    return abs(a - b) <= 1e-6 * max(abs(a), abs(b), 1e-12)


def read_fields(case: str | Path, time: float | str = "latest", *,
                toolchain: Toolchain | None = None) -> "meshio.Mesh":
    """Cell and point fields of the internal mesh at ``time``, as a :class:`meshio.Mesh`.

    Runs ``foamToVTK`` for that time if its ``internal.vtu`` is not there yet. Values are
    float32 (foamToVTK's binary output): use function objects for quantitative integrals.

    Raises
    ------
    InputError
        When the case has no such time.
    """
    import meshio

    case = Path(case)
    available = [t for t, _ in time_dirs(case)]
    if not available:
        raise InputError(f"case {case} has no time folders")
    t = available[-1] if time == "latest" else float(time)
    match = [a for a in available if _same_time(a, t)]
    if not match:
        raise InputError(f"read_fields(time): {t:g} is not a time folder of {case}; "
                         f"available: {', '.join(f'{a:g}' for a in available)}")
    t = match[0]
    have = vtk_times(case)
    vtu = next((p for tt, p in have.items() if _same_time(tt, t)), None)
    if vtu is None:
        got = foam_to_vtk(case, [t], toolchain=toolchain)
        if not got:
            raise InputError(f"foamToVTK wrote no internal.vtu for time {t:g} in {case / 'VTK'}")
        vtu = next(iter(got.values()))
    return meshio.read(vtu)


def cell_values(mesh: "meshio.Mesh", name: str) -> np.ndarray:
    """Cell field ``name`` of a :func:`read_fields` mesh as one array, in VTK cell order.

    meshio splits the cells into one block per run of equal cell type (an axisymmetric wedge
    alternates ``wedge`` and ``hexahedron`` blocks), and ``mesh.cell_data[name]`` is a list
    with one array per block; this joins them. foamToVTK keeps OpenFOAM's cell order (cells
    it decomposes, i.e. polyhedra, come last).

    Raises
    ------
    InputError
        When the mesh has no cell field ``name``.
    """
    if name not in mesh.cell_data:
        raise InputError(f"cell_values(name): no cell field {name!r}; "
                         f"available: {', '.join(sorted(mesh.cell_data))}")
    return np.concatenate([np.asarray(a) for a in mesh.cell_data[name]], axis=0)


def cell_centres(mesh: "meshio.Mesh") -> np.ndarray:
    """Vertex-average centre of every cell of a meshio mesh, shape (n_cells, 3), in metres.

    Exact centroid for parallelepipeds and for triangular prisms (the ``wedge`` cells that
    foamToVTK writes on the axis of an axisymmetric mesh); for distorted hexahedra it is the
    usual vertex average (OpenFOAM's own centres weight by volume).
    """
    pts = np.asarray(mesh.points, dtype=float)
    return np.concatenate([pts[blk.data].mean(axis=1) for blk in mesh.cells], axis=0)


def write_case_foam(case: str | Path) -> Path:
    """Create the empty ``<case>/case.foam`` that ParaView and pyvista open directly."""
    case = Path(case)
    if not case.is_dir():
        raise InputError(f"case folder {case} does not exist")
    p = case / "case.foam"
    p.touch()
    return p


def open_foam_reader(case: str | Path, *, cell_to_point: bool = False,
                     patches: bool = True) -> "pyvista.OpenFOAMReader":
    """A pyvista ``OpenFOAMReader`` on ``<case>/case.foam`` (created if missing).

    Reads the case itself (internal mesh, patches, moving meshes), reconstructed or, via
    ``reader.case_type = "decomposed"``, decomposed. Select a time with
    ``reader.set_active_time_value(t)`` then ``reader.read()``.

    Parameters
    ----------
    cell_to_point : bool
        Let VTK interpolate cell data to points (off: raw cell values).
    patches : bool
        Also read all patches (``boundary`` block).
    """
    import pyvista

    reader = pyvista.OpenFOAMReader(str(write_case_foam(case)))
    reader.cell_to_point_creation = cell_to_point
    if patches:
        for name in reader.patch_array_names:
            if name.startswith("patch/"):  # "group/..." entries would duplicate them
                reader.enable_patch_array(name)
    return reader
