"""``smcflow run SCENE.toml --out DIR``: a scene end to end (issue 8)."""
from __future__ import annotations

import json

import click

from smcflow.cli._options import (allow_large_option, check_plane_cells, check_size, json_option, out_option,
                                  quantity, quiet_option, write_json)
from smcflow.scenes.fidelity import choose_fidelity


#: Rough cost of one solve of a scene by level, on one core: (seconds, bytes kept per ensemble member).
#: The hele-shaw level is estimated from its plane mesh (check_plane_cells).
_RUN_COST = {"analytic": (0.05, 1e5), "hele-shaw": (None, 1e5), "resolved": (600.0, 1e5)}


def _check_size(scene, fidelity, allow_large: bool, ensemble: bool = False) -> None:
    """Estimated before any work starts: the gap-averaged level's plane mesh, the mesostructure's
    realizations and, with ``--ensemble``, the realizations of the ensemble."""
    level = choose_fidelity(scene, fidelity).level
    runs = scene.ensemble.realizations if ensemble and scene.ensemble is not None else 1
    if level == "hele-shaw":
        xmin, ymin, xmax, ymax = scene.mould.bounds
        dx = (scene.numerics.cell_size or max(xmax - xmin, ymax - ymin) / 80.0) \
            * 2.0 ** -scene.numerics.refine                                      # as scenes/_hele_shaw.py
        check_plane_cells(scene.mould.area, dx, allow_large, runs=runs)
    seconds, kept = _RUN_COST.get(level, (0.05, 1e5))
    if runs > 1:
        check_size(f"[ensemble] realizations = {runs}", kept * runs, allow_large,
                   seconds=None if seconds is None else seconds * runs,
                   model=f"~{seconds:g} s per {level} run" if seconds is not None else "",
                   hint="use fewer realizations")
    meso = getattr(scene, "mesostructure", None)
    if meso is not None and meso.realizations > 1:
        per = 0.1 + 2e-5 * meso.bundles
        check_size(f"[mesostructure] realizations = {meso.realizations} of {meso.bundles} bundles",
                   2e3 * meso.bundles + 1e3 * meso.realizations, allow_large, seconds=per * meso.realizations,
                   model="~0.1 s + 20 µs per bundle per realization", hint="use fewer realizations")


@click.command("run")
@click.argument("scene_file", type=click.Path(dir_okay=False))
@out_option("Results folder (default: the scene's [outputs] dir, else results/<scene name>). Files "
            "smcflow did not write there are never overwritten; one run at a time per folder.")
@click.option("--fidelity", type=click.Choice(["auto", "analytic", "hele-shaw", "resolved"]), default=None,
              help="Override the scene's [fidelity] level.")
@quantity("--tolerance", kind="fraction", low=1e-4, high=0.5, default=None,
          help="Largest estimated relative error (force history, front, fill time): run the cheapest "
               "refinement that meets it and write error_estimate (overrides [fidelity] tolerance; e.g. 0.01 or 1%)")
@click.option("--resume", is_flag=True, help="Continue an interrupted run from its last write time.")
@click.option("--post-only", is_flag=True, help="Re-make plots and summary of a finished run; no solver.")
@click.option("--ensemble", "ensemble", is_flag=True,
              help="Run the scene's [ensemble] (realizations/sweep) instead of one run.")
@click.option("--scheduler", default=None, help="Dask scheduler address for --ensemble (default: local processes).")
@click.option("--dry-run", is_flag=True, help="Validate, choose the model, say why, and stop.")
@json_option("Write the run's summary (or the dry run's choice) as JSON to FILE (- for stdout).")
@quiet_option("No progress output.")
@allow_large_option()
def command(scene_file, out_dir, fidelity, tolerance, resume, post_only, ensemble, scheduler, dry_run, json_out,
            quiet, allow_large):
    """Run SCENE_FILE: calibrate, describe the mesostructure, choose the model, solve, post-process."""
    from pathlib import Path

    from smcflow.scenes import load_scene, run_scene

    scene = load_scene(scene_file)
    if tolerance is not None:
        import dataclasses

        scene = dataclasses.replace(scene, tolerance=tolerance)
    if dry_run:
        choice = choose_fidelity(scene, fidelity)
        doc = {"scene": scene.name, **choice.as_dict()}
        if json_out is not None:
            write_json(doc, json_out)
        if json_out != "-":
            click.echo(json.dumps(doc, indent=2, ensure_ascii=False))
        return
    out = Path(out_dir) if out_dir else (scene.outputs.dir or Path("results") / scene.name)
    if not post_only:
        _check_size(scene, fidelity, allow_large, ensemble=ensemble)
    if ensemble:
        import dataclasses

        from smcflow.scenes.ensemble import make_executor, run_ensemble

        if scene.ensemble is None:
            raise click.UsageError(f"{scene_file}: --ensemble needs an [ensemble] table in the scene")
        ex = make_executor(scheduler or scene.ensemble.scheduler, scene.ensemble.workers)
        if fidelity:
            scene = dataclasses.replace(scene, fidelity=fidelity)
        try:
            summary = run_ensemble(scene, out, executor=ex, progress=not quiet)
        finally:
            ex.close()
        if json_out is not None:
            write_json(summary, json_out)
        if json_out != "-":
            click.echo(json.dumps({k: summary[k] for k in ("scene", "executor", "members", "bands", "seconds")},
                                  indent=2))
        return
    summary = run_scene(scene, out, resume=resume, post_only=post_only, progress=not quiet, level=fidelity)
    if json_out is not None:
        write_json(summary, json_out)
    if json_out != "-":
        shown = {k: summary[k] for k in ("scene", "fidelity_used", "fidelity_reason", "max_force_N", "final_gap_m",
                                         "seconds")}
        est = summary.get("error_estimate") or {}
        if est.get("tolerance") is not None:
            shown["error_estimate"] = {k: est.get(k) for k in ("method", "force", "front", "fill_time", "refinement",
                                                               "met")}
        click.echo(json.dumps(shown, indent=2, ensure_ascii=False))
    click.echo(f"results: {out}/summary.json", err=True)
