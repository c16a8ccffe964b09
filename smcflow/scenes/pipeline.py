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

import dataclasses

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
from smcflow.scenes.accuracy import closed_form_estimate, solve_to_tolerance
from smcflow.scenes.scene import Scene, load_scene
from smcflow.scenes.scene_size import check_scene_size

__all__ = ["run_scene", "solve_level", "LEVELS", "scene_hash", "check_results_folder", "OWN_NAMES"]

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
              post_only: bool = False, progress: bool = True, level: str | None = None,
              allow_large: bool = False) -> dict:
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
    allow_large : bool
        Start a run larger than this machine by the estimate of
        :func:`smcflow.scenes.scene_size.check_scene_size` (``--allow-large``).

    Returns
    -------
    dict
        The summary: at least ``fidelity_used``, ``max_force_N``, ``seconds``.

    Raises
    ------
    InputError
        Bad scene, material or records (before any solver starts), a run too large for the
        machine (with its estimate), or nothing to post-process.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    out = Path(out_dir)
    choice = None
    if not post_only:
        # an explicit level that does not fit the scene fails here, before anything is written
        choice = choose_fidelity(scene, level)
        # sizes before work starts, whoever calls (the CLI and a script alike)
        check_scene_size(scene, choice.level, allow_large)
    check_results_folder(out, scene, written=OWN_NAMES)
    from smcflow.foam.runner import folder_lock

    with folder_lock(out):
        return _run_locked(scene, out, choice, resume=resume, post_only=post_only, progress=progress,
                           level=level)


#: What smcflow writes at the top of a results folder; anything else there is the user's.
OWN_NAMES = ("summary.json", "force.csv", "level.json", "plots", "vtk", "case", "material.toml", "scene.toml",
             "accuracy",
             "run.log", STATE_JSON, "calibration.json", "hele-shaw", "resolved")


def scene_hash(scene: Scene) -> str:
    """SHA-256 of what a scene says: its TOML data with sorted keys (comments and layout do not
    count), or the validated object for a scene built in code. A resumed run must have the same."""
    import hashlib
    import tomllib

    if scene.source is not None and Path(scene.source).is_file():
        data = tomllib.loads(Path(scene.source).read_text(encoding="utf-8"))
        text = json.dumps(data, sort_keys=True, default=str)
    else:
        text = repr(scene)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_results_folder(out: Path, scene: Scene | None, written=OWN_NAMES) -> None:
    """Refuse a results folder where a file smcflow would write exists but is not smcflow's.

    A folder is smcflow's when it holds the ``state.json`` of an earlier run; otherwise any of the
    names ``written`` found there belongs to the user (e.g. ``--out .`` next to a hand-written
    ``material.toml``) and is never overwritten. The scene file and its material card may be there
    (they are read, not written).
    """
    if not out.is_dir():
        if out.exists():
            raise InputError(f"{out}: is a file; --out needs a folder for the results")
        return
    st = out / STATE_JSON
    if st.is_file():
        try:
            if "status" in json.loads(st.read_text(encoding="utf-8")):
                return
        except (ValueError, UnicodeDecodeError):
            pass
        raise InputError(f"{st}: not a state file of smcflow; smcflow never overwrites it: give another --out folder")
    for name in written:
        p = out / name
        if not (p.exists() or p.is_symlink()):
            continue
        inputs = [] if scene is None else [q for q in (scene.source, scene.material.card) if q is not None]
        if any(p.resolve() == Path(q).resolve() for q in inputs):
            continue          # the scene's own file or card: read, never written (see _run_locked)
        raise InputError(f"{p}: exists and was not written by smcflow (there is no {STATE_JSON} of an earlier run "
                         f"in {out}); smcflow never overwrites it: give another --out folder, e.g. "
                         f"{out / 'results'}")


def _run_locked(scene: Scene, out: Path, choice, *, resume: bool, post_only: bool, progress: bool,
                level: str | None) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    log = _Log(out / "run.log", progress)
    t_start = time.perf_counter()
    state_path = out / STATE_JSON
    state = json.loads(state_path.read_text()) if state_path.is_file() else {}
    digest = scene_hash(scene)
    if (resume or post_only) and state and state.get("scene_sha256", digest) != digest:
        raise InputError(f"{out}: holds a run of another scene (scene hash {state['scene_sha256'][:12]}, this "
                         f"scene {digest[:12]}); --resume and --post-only continue the same scene only: give "
                         "another --out, or run without --resume to start this scene over")
    if resume and state and choice is not None and state.get("level") not in (None, choice.level):
        raise InputError(f"{out}: the interrupted run used fidelity {state['level']}, this one would use "
                         f"{choice.level}; resume with --fidelity {state['level']}, or run without --resume")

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
        if scene.material.card is not None and Path(scene.material.card).resolve() == (out / "material.toml").resolve():
            log(f"material: the scene's card is {out / 'material.toml'} itself; left as it is")
        else:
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
             "choice": choice.as_dict(), "material": mat, "scene_sha256": digest,
             "descriptors": desc.as_dict(), "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    _write_state(state_path, state)
    # 4. solve
    t0 = time.perf_counter()
    try:
        res, estimate = _solve(choice.level, scene, card, out, resume=resume, progress=progress, log=log)
    except KeyboardInterrupt:
        state.update(status="interrupted", interrupted=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
        _write_state(state_path, state)
        log(f"interrupted; continue with: smcflow run {scene.source or 'SCENE.toml'} --out {out} --resume")
        raise
    seconds = time.perf_counter() - t0
    write_level(out, res)
    log("post-processing: summary and plots")
    state.update(status="complete", seconds_solve=seconds, error_estimate=estimate)
    _write_state(state_path, state)
    log(f"solved in {seconds:.2f} s: max force {float(np.max(res.force)):.6g} N")
    return _finish(out, scene, state, res, log, seconds, t_start)


def _solve(level: str, scene: Scene, card: MaterialCard, out: Path, *, resume: bool, progress: bool,
           log) -> tuple[LevelResult, dict]:
    """Solve the chosen level, at the scene's settings or, with ``[fidelity] tolerance``, at the
    cheapest refinement whose estimated error meets it; the error estimate as a dict."""
    tol = scene.tolerance
    if level == "analytic":
        res = solve_level(level, scene, card, out, resume=resume, progress=progress, log=log)
        return res, closed_form_estimate(tol).as_dict()
    if tol is None:
        res = solve_level(level, scene, card, out, resume=resume, progress=progress, log=log)
        return res, {"method": "not estimated: set [fidelity] tolerance (or --tolerance) for an estimate",
                     "tolerance": None}

    def at(refine: int, folder: Path) -> LevelResult:
        n = scene.numerics
        refined = dataclasses.replace(scene, numerics=dataclasses.replace(n, refine=n.refine + refine))
        res = solve_level(level, refined, card, folder, resume=resume, progress=progress, log=log)
        write_level(folder, res)        # each run's force history and scalars stay readable
        return res

    res, est = solve_to_tolerance(at, level, out / "accuracy", tol, log=log)
    return res, est.as_dict()


def _write_state(path: Path, state: dict) -> None:
    """Write ``state.json`` atomically (an interruption leaves the old or the new state, never half)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(state, indent=2, default=_json_default))
    tmp.replace(path)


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
        "error_estimate": state.get("error_estimate"),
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
