"""``smcflow run SCENE.toml --out DIR``: a scene end to end (issue 8)."""
from __future__ import annotations

import json

import click

from smcflow.cli._options import allow_large_option, json_option, out_option, quantity, quiet_option, write_json
from smcflow.scenes.fidelity import choose_fidelity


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
    # the size check is run_scene's and run_ensemble's own, the same for a script
    if ensemble:
        import dataclasses

        from smcflow.scenes.ensemble import run_ensemble

        if scene.ensemble is None:
            raise click.UsageError(f"{scene_file}: --ensemble needs an [ensemble] table in the scene")
        if fidelity:
            scene = dataclasses.replace(scene, fidelity=fidelity)
        summary = run_ensemble(scene, out, progress=not quiet, scheduler=scheduler, allow_large=allow_large)
        if json_out is not None:
            write_json(summary, json_out)
        if json_out != "-":
            click.echo(json.dumps({k: summary[k] for k in ("scene", "executor", "members", "bands", "seconds")},
                                  indent=2))
        return
    summary = run_scene(scene, out, resume=resume, post_only=post_only, progress=not quiet, level=fidelity,
                        allow_large=allow_large)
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
