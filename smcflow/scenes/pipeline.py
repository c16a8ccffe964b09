"""The end-to-end pipeline: scene → material → descriptors → model → case → results folder.

:func:`run_scene` calibrates when the scene gives records, computes the mesostructure
descriptors φ*, α, r, ε# (2.18), (4.1), picks the model (:func:`smcflow.scenes.choose_fidelity`,
saying which and why), runs it with live progress and leaves in ``out_dir``::

    summary.json      fidelity_used, fidelity_reason, max_force_N, seconds, descriptors, ...
    force.csv         t_s, gap_m, force_N, front_m, ...
    plots/            force_gap.png, fill_pattern.png, pseg_map.png, phi_map.png
    vtk/, case/       VTK for ParaView, and the OpenFOAM case with case/case.foam (links to the
                      level's own folder, e.g. hele-shaw/case)
    material.toml     the material card used
    scene.toml        the scene as given
    run.log           what happened
    state.json        progress of the run (for --resume and --post-only)

A finished run is post-processed again with ``post_only=True`` (no solver); an interrupted
OpenFOAM run continues from its last write time with ``resume=True``.
"""
from __future__ import annotations

import json
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from smcflow.errors import InputError
from smcflow.rheology import MaterialCard
from smcflow.scenes._level import LevelResult, read_level, write_level
from smcflow.scenes.descriptors import scene_descriptors
from smcflow.scenes.fidelity import choose_fidelity
from smcflow.scenes.material import resolve_material
from smcflow.scenes.postprocess import write_plots
from smcflow.scenes.scene import Scene, load_scene

__all__ = ["run_scene", "solve_level", "LEVELS"]

LEVELS = ("analytic", "hele-shaw", "resolved")
STATE_JSON = "state.json"


class _Log:
    """Appends to ``run.log``; echoes to stderr when ``echo``."""

    def __init__(self, path: Path, echo: bool):
        self.path, self.echo = path, echo

    def __call__(self, msg: str) -> None:
        line = f"[{time.strftime('%H:%M:%S')}] {msg}"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line + "\n")
        if self.echo:
            print(line, file=sys.stderr, flush=True)


def solve_level(level: str, scene: Scene, card: MaterialCard, out: Path, *, resume: bool = False,
                progress: bool = True, log=print) -> LevelResult:
    """Run one fidelity level on a scene with a given card; results land in ``out``.

    Parameters
    ----------
    level : str
        ``analytic``, ``hele-shaw`` or ``resolved``.
    scene : Scene
        The scene.
    card : MaterialCard
        Material (mechanism switches already applied).
    out : Path
        Folder for the case and fields.
    resume : bool
        Continue an OpenFOAM case from its last write time.
    progress : bool
        Show a progress bar.
    log : callable
        Message sink.

    Returns
    -------
    LevelResult
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if level == "analytic":
        from smcflow.scenes import _analytic
        return _analytic.solve(scene, card, out, progress=progress, log=log)
    if level == "hele-shaw":
        from smcflow.scenes import _hele_shaw
        return _hele_shaw.solve(scene, card, out, resume=resume, progress=progress, log=log)
    if level == "resolved":
        from smcflow.scenes import _resolved
        return _resolved.solve(scene, card, out, resume=resume, progress=progress, log=log)
    raise InputError(f"fidelity level: expected one of {', '.join(LEVELS)}, got {level!r}")


def run_scene(scene: Scene | str | Path, out_dir: str | Path, *, resume: bool = False,
              post_only: bool = False, progress: bool = True, level: str | None = None) -> dict:
    """Run a scene end to end and return its summary (also written to ``summary.json``).

    Parameters
    ----------
    scene : Scene or path
        A validated scene, or the path of a scene TOML file.
    out_dir : path
        Results folder (created).
    resume : bool
        Continue an interrupted run: reuse its material card and continue the OpenFOAM case from
        its last write time; a finished run is only post-processed again.
    post_only : bool
        Re-make plots and summary of a finished run without running anything.
    progress : bool
        Live progress (log lines and a progress bar on stderr).
    level : str, optional
        Override the scene's fidelity level.

    Returns
    -------
    dict
        The summary: at least ``fidelity_used``, ``max_force_N``, ``seconds``.

    Raises
    ------
    InputError
        Bad scene, material or records (before any solver starts), or nothing to post-process.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    out = Path(out_dir)
    if not post_only:
        # an explicit level that does not fit the scene fails here, before anything is written
        choice = choose_fidelity(scene, level)
    out.mkdir(parents=True, exist_ok=True)
    log = _Log(out / "run.log", progress)
    t_start = time.perf_counter()
    state_path = out / STATE_JSON
    state = json.loads(state_path.read_text()) if state_path.is_file() else {}

    if post_only:
        if state.get("status") != "complete":
            raise InputError(f"{out}: --post-only needs a finished run (state: {state.get('status', 'none')}); "
                             "run the scene first or use --resume")
        log("post-processing only (no solver)")
        res = read_level(out)
        return _finish(out, scene, state, res, log, state.get("seconds_solve", float("nan")), t_start)

    if resume and state.get("status") == "complete":
        log("resume: the run is already complete; post-processing again")
        return _finish(out, scene, state, read_level(out), log, state.get("seconds_solve", float("nan")), t_start)

    log(f"scene {scene.name}" + (f" ({scene.source})" if scene.source else ""))
    if scene.source is not None and scene.source.resolve() != (out / "scene.toml").resolve():
        shutil.copyfile(scene.source, out / "scene.toml")
    # 1. material: reuse the card of an interrupted run, so a resumed case keeps its material
    if resume and (out / "material.toml").is_file() and state.get("material"):
        card = MaterialCard.read(out / "material.toml")
        mat = {"origin": state["material"]["origin"] + " (reused on resume)",
               "standard_errors": state["material"].get("standard_errors", {})}
        log(f"resume: reusing {out / 'material.toml'}")
    else:
        rm = resolve_material(scene.material, speed=scene.press.speed, log=log)
        card = rm.card
        card.write(out / "material.toml")
        mat = {"origin": rm.origin, "standard_errors": rm.standard_errors}
        if rm.calibration is not None:
            (out / "calibration.json").write_text(json.dumps(rm.calibration, indent=2, default=_json_default))
    _check_masses(scene, card)
    # 2. descriptors
    desc = scene_descriptors(card, scene.mesostructure, log=log)
    # 3. model choice (made above)
    log(f"fidelity: {choice.level}: {choice.reason}")
    state = {"status": "running", "level": choice.level, "requested": level or scene.fidelity,
             "choice": choice.as_dict(), "material": mat,
             "descriptors": desc.as_dict(), "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    state_path.write_text(json.dumps(state, indent=2, default=_json_default))
    # 4. solve
    t0 = time.perf_counter()
    res = solve_level(choice.level, scene, card, out, resume=resume, progress=progress, log=log)
    seconds = time.perf_counter() - t0
    write_level(out, res)
    state.update(status="complete", seconds_solve=seconds)
    state_path.write_text(json.dumps(state, indent=2, default=_json_default))
    log(f"solved in {seconds:.2f} s: max force {float(np.max(res.force)):.6g} N")
    return _finish(out, scene, state, res, log, seconds, t_start)


def _check_masses(scene: Scene, card: MaterialCard, tol: float = 0.05) -> None:
    """A charge's given mass must match its outline × thickness × the material density (5 %)."""
    for i, c in enumerate(scene.charges):
        if c.mass is None:
            continue
        m = c.volume * card.density
        if abs(m - c.mass) > tol * c.mass:
            where = f"{scene.source}: " if scene.source else ""
            raise InputError(f"{where}[charge][{i}] mass: {c.mass:g} kg given, but its outline area "
                             f"{c.outline.area:.4g} m² × thickness {c.thickness:.4g} m × density {card.density:g} "
                             f"kg/m³ = {m:.4g} kg (more than {tol:.0%} apart); fix the mass, the outline or the plies")


def _finish(out: Path, scene: Scene, state: dict, res: LevelResult, log, seconds: float, t_start: float) -> dict:
    files = write_plots(out, res, scene, state["level"]) if scene.outputs.plots else []
    case_foam = None
    if res.case_dir is not None:
        case = Path(res.case_dir)
        cf = case / "case.foam"
        if not cf.is_file():
            cf.touch()
        case_foam = str(cf)
        # the results folder's own entry points: DIR/case/case.foam and DIR/vtk, whatever the level
        for link, target in ((out / "case", case), (out / "vtk", case / "VTK")):
            if target.is_dir() and not link.exists() and link.resolve() != target.resolve():
                link.symlink_to(os.path.relpath(target, out))
    summary = {
        "scene": scene.name,
        "scene_file": str(scene.source) if scene.source else None,
        "fidelity_requested": state.get("requested", scene.fidelity),
        "fidelity_used": state["level"],
        "fidelity_reason": state["choice"]["reason"],
        "fidelity_rules": state["choice"]["rules"],
        "max_force_N": float(np.max(res.force)),
        "final_force_N": float(res.force[-1]),
        "h0_m": float(res.gap[0]),
        "final_gap_m": float(res.gap[-1]),
        "front_final_m": float(res.front[-1]) if res.front is not None else None,
        "seconds": float(seconds),
        "seconds_total": float(time.perf_counter() - t_start),
        "material": {**state["material"], "card": str(out / "material.toml")},
        "descriptors": state["descriptors"],
        "results": res.scalars,
        "files": {
            "force_csv": str(out / "force.csv"),
            "plots": [str(p) for p in files],
            "vtk": [str(p) for p in res.fields],
            "case_foam": case_foam,
            "log": str(out / "run.log"),
        },
        "reproduce": f"smcflow run {scene.source or 'SCENE.toml'} --out {out}",
    }
    summary = _finite(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=_json_default, allow_nan=False))
    log(f"results in {out}: summary.json, force.csv, {len(files)} plots")
    return summary


def _finite(o):
    """JSON has no inf/NaN: non-finite numbers (e.g. M = ∞ without friction) become None."""
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, (float, np.floating)) and not np.isfinite(o):
        return None
    return o


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serializable: {type(o).__name__}")
