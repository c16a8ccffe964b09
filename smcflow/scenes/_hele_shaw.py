"""The ``hele-shaw`` level: the gap-averaged solver ``smcHeleShawFoam`` on the mould plane (internal).

The scene becomes a :class:`smcflow.foam.hele_shaw.MouldScene` (the outlines are already
:class:`smcflow.plane.Outline` polygons; the press a gap table h(t), integrated from a
speed profile given against the gap) and runs through :func:`smcflow.foam.hele_shaw.run` into
``out/hele-shaw``. Resume: ``startFrom latestTime``, the solver's per-step history of the first
part is kept and merged, then :func:`smcflow.foam.hele_shaw.post_process` runs as usual.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.foam.case import Case
from smcflow.scenes._level import LevelResult, cut_at_force_limit
from smcflow.scenes.front import front_position


def press_table(scene):
    """The press of a scene closing from its thickest charge: its gap table h(t) is that of
    :class:`smcflow.press.Press` (constant speed, or t(h) = ∫ dh / v(h) for a speed profile
    given as (gap, speed) pairs)."""
    return scene.press.starting_at(scene.h0)


def plane_cell_size(scene, cell_size: float | None = None) -> float:
    """The in-plane cell size of the scene's plane mesh, m: ``cell_size``, else ``[numerics]
    cell_size``, else 1/80 of the mould's larger extent; divided by 2^refine."""
    xmin, ymin, xmax, ymax = scene.mould.bounds
    dx = cell_size or scene.numerics.cell_size or max(xmax - xmin, ymax - ymin) / 80.0
    return dx * 2.0 ** -scene.numerics.refine


def mould_scene(scene, card, cell_size: float | None = None):
    """The :class:`MouldScene` of a scene, with its cell size (m); ``[numerics] refine`` divides the
    cell and every time-step limit by 2^refine (:mod:`smcflow.scenes.accuracy`)."""
    from smcflow.foam import hele_shaw as hs

    refine = scene.numerics.refine
    dx = plane_cell_size(scene, cell_size)
    charges = scene.charges          # the one Charge of smcflow.plane, as the case writer takes it
    press = press_table(scene)
    T = press.end_time
    n_writes = max(1, int(round(T / scene.numerics.write_interval))) if scene.numerics.write_interval else 10
    evolution = getattr(getattr(scene, "material", None), "evolution", True)
    friction = "none" if card.HK == 0 else ("evolving" if evolution else "frozen")
    return hs.MouldScene(mould=scene.mould.outline, charges=charges, press=press, material=card, cell_size=dx,
                         friction=friction, n_writes=n_writes, time_step_scale=2.0 ** -refine)


def solve(scene, card, out: Path, *, resume: bool = False, progress: bool = True, log=print,
          cell_size: float | None = None) -> LevelResult:
    """Run (or continue) the gap-averaged solver on a scene."""
    from smcflow.foam import hele_shaw as hs
    from smcflow.foam.runner import run_solver
    from smcflow.foam.toolchain import find_toolchain

    if scene.numerics.parallel > 1:
        log("hele-shaw: the gap-averaged solver runs serially; [numerics] parallel is ignored for it")
    if scene.numerics.courant != 0.5:
        log("hele-shaw: the gap-averaged solver limits its time step by the fill Courant number 0.25 "
            "of its case; [numerics] courant is ignored for it")
    ms = mould_scene(scene, card, cell_size)
    hdir = out / "hele-shaw"
    case = hdir / "case"
    tc = find_toolchain()
    log(f"hele-shaw: {hs.SOLVER}, cells {ms.cell_size:g} m, friction {ms.friction}, "
        f"{len(ms.charges)} charge(s), end time {ms.end_time:.4g} s, case {case}")
    last = 0.0
    if resume and (case / "system" / "controlDict").is_file():
        last = Case(case).last_complete_time(log=log)
    done = Case(case).time_names() if last > 0 else []
    if resume and last > 0:
        from smcflow.foam.dictionary import update_foam_dict
        from smcflow.plane import plane_mesh

        log(f"hele-shaw: resuming from the last write time t = {done[-1]} s")
        mesh = plane_mesh(ms.mould, ms.cell_size)
        volume0 = float(hs.read_field(case, "0", "alpha.charge", mesh.n_cells).sum()) * ms.press.start_gap * mesh.dx ** 2
        hist = case / "postProcessing" / "heleShaw" / "history.dat"
        if last >= ms.end_time * (1 - 1e-9):
            # interrupted after the solver (e.g. in foamToVTK): its history is complete, do not rerun
            log("hele-shaw: the solver had reached the end time; post-processing again")
        else:
            before = _history_before(hist, last)
            update_foam_dict(case / "system" / "controlDict", {"startFrom": "latestTime"})
            run_solver(case, hs.SOLVER, parallel=1, progress=progress, end_time=ms.end_time, toolchain=tc)
            if before is not None:
                _merge_history(before, hist, last)
        log("hele-shaw: post-processing (history, fronts" + (", foamToVTK)" if scene.outputs.vtk else ")"))
        res = hs.post_process(ms, case, mesh, volume0, hdir, vtk=scene.outputs.vtk, plots=False, toolchain=tc)
    else:
        res = hs.run(ms, hdir, progress=progress, vtk=scene.outputs.vtk, plots=False, toolchain=tc,
                     log=lambda m: log(f"hele-shaw: {m}"))       # said when the solver ends, before foamToVTK
        mesh = plane_mesh_of(ms)
    h = res.history
    t, gap, force = h["time"], h["gap"], h["force"]
    fronts = _front_history(scene, ms, case, mesh)
    front = np.interp(t, *zip(*fronts)) if len(fronts) > 1 else None
    scalars = dict(res.summary)
    scalars["cell_size_m"] = ms.cell_size
    vtks = ()
    if scene.outputs.vtk:
        from smcflow.foam.results import vtk_times
        vtks = tuple(vtk_times(case).values())
    t, gap, force, front = cut_at_force_limit(scene.press.force_limit, t, gap, force, front, scalars)
    return LevelResult(np.asarray(t), np.asarray(gap), np.asarray(force), front, scalars, case, vtks,
                       columns={"p_seg_mean": h["p_seg_mean"][:len(t)], "volume_m3": h["volume"][:len(t)]})


def plane_mesh_of(ms):
    from smcflow.plane import plane_mesh

    return plane_mesh(ms.mould, ms.cell_size)


def _rows(path: Path) -> np.ndarray:
    """Complete numeric rows of a history file (a killed run may leave a truncated last line)."""
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    n = max((len(r) for r in rows), default=0)
    if n == 0:                      # an empty history (a restart that wrote nothing yet)
        return np.zeros((0, 0))
    good = []
    for r in rows:
        if len(r) == n:
            try:
                good.append([float(v) for v in r])
            except ValueError:
                continue
    return np.array(good, float).reshape(-1, n)


def _header(path: Path) -> str:
    return "".join(ln for ln in path.read_text().splitlines(keepends=True) if ln.startswith("#")) \
        if path.is_file() else ""


def _join(a: np.ndarray, b: np.ndarray, t_split: float) -> np.ndarray:
    """Rows of ``a`` up to ``t_split``, then rows of ``b`` after it (either may be empty)."""
    tol = t_split * (1 + 1e-12)
    parts = [x for x in (a[a[:, 0] <= tol] if a.size else a, b[b[:, 0] > tol] if b.size else b) if x.size]
    if not parts:
        return np.zeros((0, 0))
    n = max(p.shape[1] for p in parts)
    return np.vstack([p for p in parts if p.shape[1] == n])


def _write_rows(path: Path, header: str, rows: np.ndarray) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(header + "\n".join(" ".join(f"{v:.12g}" for v in row) for row in rows) + "\n")
    tmp.replace(path)   # atomic: an interruption leaves the old file or the new one, never half of it


def _history_before(hist: Path, t_restart: float) -> Path | None:
    """The solver's history up to a restart time, accumulated over every earlier part of the run in
    ``history_before_resume.dat`` (the solver starts ``history.dat`` anew on each restart). A part
    that left an empty or shorter ``history.dat`` never replaces rows already kept."""
    before = hist.with_name("history_before_resume.dat")
    kept = _rows(before) if before.is_file() else np.zeros((0, 0))
    cur = _rows(hist) if hist.is_file() else np.zeros((0, 0))
    if not kept.size and not cur.size:
        return None
    if cur.size and kept.size and kept.shape[1] == cur.shape[1]:
        rows = np.vstack([kept[kept[:, 0] < cur[0, 0] * (1 - 1e-12)], cur])
    else:
        rows = cur if cur.size else kept
    rows = rows[rows[:, 0] <= t_restart * (1 + 1e-12)] if rows.size else rows
    _write_rows(before, _header(before) or _header(hist), rows)
    return before


def _merge_history(first: Path, hist: Path, t_restart: float) -> None:
    """History of the first part up to the restart time, then the resumed part."""
    a, b = _rows(first), _rows(hist) if hist.is_file() else np.zeros((0, 0))
    merged = _join(a, b, t_restart)
    _write_rows(hist, _header(first) or _header(hist), merged)


def _front_history(scene, ms, case: Path, mesh) -> list[tuple[float, float]]:
    """Front position at each written time: radius from the charge centre for a radial squeeze,
    else the distance along x from the mould's lower x bound (:func:`front_position`)."""
    from smcflow.foam import hele_shaw as hs

    cen = mesh.centres
    if scene.is_radial_squeeze:
        c = scene.charges[0].shape.center
        coord = np.hypot(cen[:, 0] - c[0], cen[:, 1] - c[1])
    else:
        coord = cen[:, 0] - scene.mould.bounds[0]
    out = []
    for tn in Case(case).time_names():
        try:
            a = hs.read_field(case, tn, "alpha.charge", mesh.n_cells)
        except Exception:  # a time folder without alpha (e.g. being written): skip it
            continue
        out.append((float(tn), front_position(coord, a, bin_width=1.5 * mesh.dx)))
    return out
