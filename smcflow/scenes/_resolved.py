"""The ``resolved`` level: the gap-resolved solver ``smcSqueezeFoam`` on an axisymmetric wedge (internal).

The front is followed either by a mesh that spreads with the mean radial flow of the charge
(``[numerics] front = "spreading"``, the default: the rim is the free front, R = R0 √(h0/h) (4.7))
or captured with VoF on the whole platens (``front = "vof"``). The scene becomes a :class:`smcflow.foam.squeeze.SqueezeSetup` (charge R0, h0; platens; press;
material card; mesh from ``[numerics]``) and runs through :func:`smcflow.foam.squeeze.run_squeeze`
(serial or ``[numerics] parallel`` MPI ranks). Resume: the case's ``controlDict`` is switched to
``startFrom latestTime`` and the solver continues; the ``forces`` history of both parts is merged
by :func:`smcflow.foam.results.read_forces`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from smcflow.errors import InputError
from smcflow.scenes._level import LevelResult, cut_at_force_limit
from smcflow.scenes.front import front_position

FILL_NAMES = ("alpha.charge",)


def setup_for(scene, card, cells_gap: int | None = None, cells_radial: int | None = None):
    """The :class:`SqueezeSetup` of a radial-squeeze scene (constant speed); ``[numerics] refine`` multiplies
    the cells across the gap and along the radius and the fixed steps by 2^refine and divides the
    Courant number by it (:mod:`smcflow.scenes.accuracy`)."""
    from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup

    where = f"{scene.source}: " if scene.source else ""
    if not scene.is_radial_squeeze:
        raise InputError(f"{where}[fidelity] resolved: the gap-resolved solver runs axisymmetric squeezes "
                         "(one disc charge centred between disc platens); use hele-shaw for this scene")
    if scene.press.speed is None:
        raise InputError(f"{where}[press] speed_profile: the gap-resolved solver needs a constant speed")
    charge = scene.charges[0]
    R0, h0, h_end = charge.shape.radius, charge.thickness, scene.press.final_gap
    Rm = scene.mould.shape.radius
    R_end = R0 * math.sqrt(h0 / h_end)
    if Rm <= R_end:
        raise InputError(f"{where}[mould] radius: the charge reaches R0·√(h0/h_end) = {R_end:.4g} m before the "
                         f"final gap (Eq. (4.7)); the resolved solver needs platens larger than that, got {Rm:g} m")
    friction = None
    if card.HK > 0:
        friction = FrictionSetup.from_card(card, evolution=scene.material.evolution,
                                           segregation=scene.material.segregation)
    n = scene.numerics
    T = (h0 - h_end) / scene.press.speed
    vof = n.front == "vof"
    if cells_radial is None and n.cell_size is not None:
        # the VoF mesh covers the platens; the spreading mesh covers the charge only
        cells_radial = max(4, int(round((Rm if vof else R0) / n.cell_size)))
    writes = max(1, int(round(T / n.write_interval))) if n.write_interval else 8
    setup = SqueezeSetup(mu=card.mu, h0=h0, h_end=h_end, R0=R0, speed=scene.press.speed, density=card.density,
                         platen_radius=Rm if vof else None, spread=not vof, friction=friction,
                         cells_gap=cells_gap or n.cells_gap, cells_radial=cells_radial, courant=n.courant,
                         writes=writes, **({} if vof else {"steps": n.steps}))
    refine = n.refine
    if refine == 0:
        return setup
    from dataclasses import replace

    k = 2.0 ** refine
    return replace(setup, cells_gap=max(2, int(round(setup.cells_gap * k))),
                   cells_radial=max(4, int(round(setup.n_radial * k))), courant=setup.courant / k,
                   steps=max(2, int(round(setup.steps * k))))


def solve(scene, card, out: Path, *, resume: bool = False, progress: bool = True, log=print,
          cells_gap: int | None = None, cells_radial: int | None = None) -> LevelResult:
    """Run (or continue) the resolved squeeze of a scene; fields converted to VTK."""
    from smcflow.foam import squeeze as sq
    from smcflow.foam.case import Case
    from smcflow.foam.results import foam_to_vtk
    from smcflow.foam.runner import run_solver
    from smcflow.foam.toolchain import find_toolchain

    setup = setup_for(scene, card, cells_gap, cells_radial)
    case = out / "case"
    tc = find_toolchain()
    log(f"resolved: {sq.SOLVER} on a {setup.wedge_deg:g}° wedge, {setup.n_radial} x {setup.cells_gap} cells, "
        f"{'VoF front' if setup.free_surface else 'spreading mesh'}, "
        f"{'friction ' + ('with evolution' if setup.friction.evolution else 'frozen') if setup.friction else 'Newtonian'}"
        f"{', segregation transport' if setup.friction and setup.friction.segregation else ''}, "
        f"{scene.numerics.parallel} rank(s), case {case}")
    last = 0.0
    if resume and (case / "system" / "controlDict").is_file():
        last = Case(case).last_complete_time(log=log)
    done = [t for t, _ in Case(case).times()] if last > 0 else []
    if resume and last > 0:
        from smcflow.foam.dictionary import update_foam_dict

        from smcflow.foam.runner import case_end_time

        if last >= case_end_time(case)[1] * (1 - 1e-9):
            # interrupted after the solver (e.g. in foamToVTK): nothing to solve again
            log("resolved: the solver had reached the end time; post-processing again")
        else:
            log(f"resolved: resuming from the last write time t = {done[-1]:g} s")
            update_foam_dict(case / "system" / "controlDict", {"startFrom": "latestTime"})
            run_solver(case, sq.SOLVER, parallel=scene.numerics.parallel, progress=progress, toolchain=tc)
        res = sq.read_squeeze_result(setup, case)
    else:
        res = sq.run_squeeze(setup, case, parallel=scene.numerics.parallel, progress=progress, toolchain=tc)
    t, gap, force = np.asarray(res.time), np.asarray(res.gap), np.asarray(res.force)
    keep = np.concatenate([[True], np.diff(t) > 0])        # a restart may repeat its start time
    t, gap, force = t[keep], gap[keep], force[keep]
    if scene.outputs.vtk:
        log("resolved: converting the written times to VTK (foamToVTK) and reading the fronts")
    vtks = foam_to_vtk(case, toolchain=tc) if scene.outputs.vtk else {}
    fronts, vol = _fronts(vtks, setup)
    scalars = {"cells": setup.n_radial * setup.cells_gap, "cells_gap": setup.cells_gap,
               "cells_radial": setup.n_radial, "wedge_deg": setup.wedge_deg,
               "friction": setup.friction is not None, "parallel": scene.numerics.parallel}
    if vol:
        v0 = vol[0]
        scalars["charge_volume_error"] = float(max(abs(v - v0) for v in vol) / v0)
    front = None
    if fronts:
        ft, fr = zip(*fronts)
        front = np.interp(t, ft, fr)
        scalars["front_radius_final_m"] = float(fr[-1])
    sqlog = sq.read_squeeze_log(case)
    scalars["worst_residual"] = float(np.max(sqlog["residual"]))
    scalars["time_step_cuts"] = int(np.sum(sqlog["cuts"]))
    scalars.update(_field_stats(vtks))
    t, gap, force, front = cut_at_force_limit(scene.press.force_limit, t, gap, force, front, scalars)
    return LevelResult(t, gap, force, front, scalars, case, tuple(vtks.values()))


def _fronts(vtks: dict, setup) -> tuple[list, list]:
    """Gap-averaged front radius and charge volume at each VTK time."""
    import meshio

    fronts, vols = [], []
    for tt, path in vtks.items():
        m = meshio.read(path)
        fill = next((np.concatenate([np.asarray(b) for b in m.cell_data[k]]) for k in FILL_NAMES
                     if k in m.cell_data), None)
        if fill is None:
            continue
        cen = np.concatenate([m.points[b.data].mean(axis=1) for b in m.cells])
        r = np.hypot(cen[:, 0], cen[:, 1])
        vol = np.concatenate([_cell_volumes(m.points, b) for b in m.cells])
        if setup.free_surface:
            fronts.append((tt, front_position(r, fill, vol)))
        else:
            # the spreading mesh's rim is the front: its radius, not a cell centre half a cell
            # inside it (issue 15)
            fronts.append((tt, float(np.hypot(m.points[:, 0], m.points[:, 1]).max())))
        vols.append(float((np.clip(fill, 0, 1) * vol).sum()))
    return fronts, vols


def _cell_volumes(points: np.ndarray, block) -> np.ndarray:
    """Approximate cell volumes (bounding-box volume of each cell: exact for the wedge's hexes
    up to the small wedge angle, enough to weight a front average)."""
    p = points[block.data]
    ext = p.max(axis=1) - p.min(axis=1)
    return np.prod(np.maximum(ext, 1e-300), axis=1)


def _field_stats(vtks: dict) -> dict:
    import meshio

    if not vtks:
        return {}
    m = meshio.read(list(vtks.values())[-1])
    out = {}
    for k in ("pSeg", "epsHash", "phiFibre", "phi", "M"):
        if k in m.cell_data:
            v = np.concatenate([np.asarray(b, float) for b in m.cell_data[k]])
            v = v[np.isfinite(v)] if k == "M" else v
            if v.size:
                out[f"{k}_min_final"] = float(v.min())
                out[f"{k}_max_final"] = float(v.max())
    return out
