"""``smcflow demo``: the embedded default job, end to end.

1. The pipeline (``smcflow run``) on the embedded default scene
   (``smcflow/data/scenes/demo.toml``): calibration of the shipped example records, the
   mesostructure descriptors, the model choice and the solver run, into ``--out DIR``
   (``summary.json``, force history, plots, VTK and ``case.foam``, the material card, a log).
2. The Newtonian radial squeeze verification of the OpenFOAM backbone, into
   ``DIR/stefan_verification``. A charge of viscosity
1000 Pa·s fills circular platens of radius 50 mm; the top platen closes at 1 mm/s from a
6 mm to a 2 mm gap. The project's solver ``smcSqueezeFoam`` runs the gap-resolved
axisymmetric case; the platen force from the ``forces`` function object is compared with
Stefan's law F = 3πμR⁴(−ḣ)/(2h³) (thesis Eq. (4.30)).

Outputs of step 2: ``force_vs_gap.png``, ``squeeze.json`` (``gap_m``, ``force_N``,
``reference_force_N``...), the OpenFOAM case ``case/`` with ``case.foam`` (open it in
ParaView) and its VTK conversion ``case/VTK/``.
"""
from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np

from smcflow.cli._options import Count, json_option, out_option, quiet_option, write_json

__all__ = ["command", "run_stefan_demo"]

#: The verification case of issue 2 (SI units).
STEFAN_CASE = dict(mu=1000.0, h0=6e-3, h_end=2e-3, R0=0.05, speed=1e-3)


def run_stefan_demo(out: str | Path, *, cells_gap: int = 20, parallel: int = 1,
                    progress: bool = True) -> dict:
    """Run the Stefan squeeze verification into ``out`` and return its summary.

    Parameters
    ----------
    out : path
        Output folder (created).
    cells_gap : int
        Cells across the gap.
    parallel : int
        MPI ranks.
    progress : bool
        Show the solver's progress bar.

    Returns
    -------
    dict
        ``max_abs_deviation_R_over_h_ge_10`` and the paths written.
    """
    from smcflow.cli.squeeze import plot_force_gap
    from smcflow.foam.results import foam_to_vtk, write_case_foam
    from smcflow.foam.squeeze import SqueezeSetup, run_squeeze
    from smcflow.rheology import squeeze_force_at_gaps

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    setup = SqueezeSetup(**STEFAN_CASE, cells_gap=cells_gap, steps=40)
    res = run_squeeze(setup, out / "case", parallel=parallel, progress=progress)
    ref = squeeze_force_at_gaps(res.gap, mu=setup.mu, h0=setup.h0, R0=setup.R0, speed=setup.speed, fill=True)
    dev = res.force / ref - 1.0
    sel = setup.R0 / res.gap >= 10
    g = np.linspace(setup.h0, setup.h_end, 201)
    png = plot_force_gap(out / "force_vs_gap.png", res.gap, res.force, g,
                         squeeze_force_at_gaps(g, mu=setup.mu, h0=setup.h0, R0=setup.R0,
                                               speed=setup.speed, fill=True),
                         title="Newtonian squeeze, R = 50 mm, μ = 1000 Pa·s, 1 mm/s")
    vtk = foam_to_vtk(res.case_dir)
    case_foam = write_case_foam(res.case_dir)
    summary = {
        "case": "Stefan squeeze verification (issue 2): charge filling the platens, R constant",
        **{f"{k}": v for k, v in STEFAN_CASE.items()},
        "cells": setup.n_radial * setup.cells_gap,
        "time_s": res.time.tolist(), "gap_m": res.gap.tolist(), "force_N": res.force.tolist(),
        "reference_force_N": ref.tolist(), "relative_deviation": dev.tolist(),
        "max_abs_deviation_R_over_h_ge_10": float(np.max(np.abs(dev[sel]))),
        "plot": str(png), "case_foam": str(case_foam),
        "vtk": [str(p) for p in vtk.values()],
    }
    (out / "squeeze.json").write_text(json.dumps(summary, indent=1))
    return summary


@click.command("demo")
@out_option("Output folder.", default="results/demo", show_default=True)
@click.option("--cells-gap", type=Count(2, 400), default=20, show_default=True,
              help="Cells across the gap of the Stefan verification.")
@click.option("--parallel", type=Count(1), default=1, show_default=True,
              help="MPI ranks of the Stefan verification.")
@quiet_option("No progress bar and no report.")
@json_option("Write both results (the pipeline's summary and the Stefan verification) as JSON to FILE "
             "(- for stdout).")
def command(out_dir, cells_gap, parallel, quiet, json_out):
    """Run the embedded default job end to end: the default scene, then the Stefan verification."""
    from smcflow.scenes import default_scene_path, run_scene

    out = out_dir
    scene = default_scene_path()

    def say(text: str) -> None:
        if not quiet:
            click.echo(text, err=json_out == "-")

    say(f"[1/2] pipeline on the embedded default scene {scene}")
    summary = run_scene(scene, out, progress=not quiet)
    say(f"      fidelity: {summary.get('fidelity_used')}, max force "
        f"{summary.get('max_force_N', float('nan')):.4g} N, {summary.get('seconds', float('nan')):.1f} s; "
        f"results in {out}")
    say("[2/2] Stefan squeeze verification of the OpenFOAM solver")
    s = run_stefan_demo(Path(out) / "stefan_verification", cells_gap=cells_gap, parallel=parallel,
                        progress=not quiet)
    say(f"      max |F/F_Stefan - 1| = {100 * s['max_abs_deviation_R_over_h_ge_10']:.3f} % "
        f"for R/h >= 10 ({s['cells']} cells)")
    say(f"      plot: {s['plot']}\n      ParaView: {s['case_foam']}\n      VTK: {len(s['vtk'])} times in "
        f"{Path(s['case_foam']).parent / 'VTK'}")
    if json_out is not None:
        write_json({"out": str(out), "pipeline": summary, "stefan": s}, json_out)
    return 0
