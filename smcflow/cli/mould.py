"""``smcflow mould``: fill a planar mould with the gap-averaged (Hele-Shaw) solver.

Either a scene file, in the one scene format of ``smcflow run`` (``docs/scenes.md``: ``[mould]``,
``[[charge]]``, ``[press]``, ``[material]``, ``[numerics]``, ...), run at the ``hele-shaw`` level
whatever its ``[fidelity]``; or the command-line options, which build the thesis's plate mould. A
bare number is SI and a unit suffix is accepted (``--final-gap 3mm``, ``--speed 2mm/s``).
``--out DIR`` receives ``summary.json`` (flow_length_m, charge_volume_m3, final_gap_m,
mould_width_m, charge_volume_error, seconds, ...), ``force.csv``, the PNG plots and the OpenFOAM
case with VTK and ``case.foam``.

The layout ``mould --scene`` read before (``[run]``, a charge's ``x0``/``length``, a
``speed_profile`` of (time, speed) pairs) is refused with the translation into the scene format.
"""
from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

import click

from smcflow.cli._options import (Count, OutputDir, allow_large_option, json_option, quantity, quiet_option,
                                  write_json)
from smcflow.errors import InputError
from smcflow.job_size import check_plane_cells


#: What ``mould`` writes at the top of its results folder (see :func:`smcflow.foam.hele_shaw.run`).
MOULD_NAMES = ("case", "summary.json", "force.csv", "fill_pattern.png", "maps.png", "force.png", "state.json")


def _material(spec: str):
    from smcflow.rheology import default_card, read_card
    return read_card(spec) if spec else default_card()


# the layout of the mould file before the one scene format, and what each of its keys became
_OLD_LAYOUT = {
    ("run", None): "[run] is gone: cell_size goes to [numerics], material to [material] card = "
                   "\"smcflow:LF-SMC-30\" (or a card file), friction to [material] friction/evolution = "
                   "true/false, writes to [numerics] write_interval (s)",
    ("mould", "length"): "[mould] length/width (x/y) became shape = \"rectangle\", width (x), height (y), "
                         "origin = [x, y]",
    ("mould", "notch_radius"): "[mould] notch_radius/notch_centre became notches = [{center = [x, y], "
                               "radius = r, outward = true}]",
    ("charge", "x0"): "a [[charge]]'s x0/y0/length/width became shape = \"rectangle\", origin = [x0, y0], "
                      "width (x), height (y)",
    ("charge", "length"): "a [[charge]]'s length/width became shape = \"rectangle\", width (x), height (y)",
    ("charge", "centre"): "a [[charge]]'s centre/radius became shape = \"disc\", center = [x, y], radius",
    ("press", "start_gap"): "[press] start_gap is the thickest charge (plies × ply_thickness)",
    ("press", "stop_time"): "[press] stop_time became the option --stop-time (or [press] force_limit)",
}


def _refuse_old_layout(path: Path, data: dict) -> None:
    """Refuse the pre-scene-format mould layout with what each of its keys became."""
    found = []
    for (table, key), advice in _OLD_LAYOUT.items():
        entries = data.get(table)
        entries = entries if isinstance(entries, list) else [entries] if isinstance(entries, dict) else []
        if entries and (key is None or any(isinstance(e, dict) and key in e for e in entries)):
            found.append(advice)
    prof = data.get("press", {}).get("speed_profile") if isinstance(data.get("press"), dict) else None
    if found and prof is not None:
        found.append("[press] speed_profile is now (gap m, speed m/s) pairs, not (time, speed)")
    if found:
        raise InputError(f"{path}: this is the old layout of mould files; smcflow mould and smcflow run "
                         "now read one scene format (docs/scenes.md): " + "; ".join(found))


def scene_file_mould(path: str | Path, *, stop_time: float | None = None, log=lambda m: None):
    """The :class:`~smcflow.foam.hele_shaw.MouldScene` of a scene file, as ``smcflow run`` builds it
    for its ``hele-shaw`` level (the scene's ``[fidelity] level`` is not consulted).

    Raises
    ------
    InputError
        Missing file, invalid TOML, the old mould layout, or anything :func:`load_scene` refuses.
    """
    from smcflow.scenes._hele_shaw import mould_scene
    from smcflow.scenes.material import resolve_material
    from smcflow.scenes.scene import load_scene

    p = Path(path)
    try:
        scene = load_scene(p)
    except InputError as refused:
        # read the file a second time only when it is refused: an old layout gets its translation
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError):
            raise refused from None      # load_scene's message says what is wrong, with the line
        _refuse_old_layout(p, data)
        raise
    card = resolve_material(scene.material, speed=scene.press.speed, log=log).card
    ms = mould_scene(scene, card)
    return dataclasses.replace(ms, stop_time=stop_time) if stop_time else ms


@click.command(name="mould", help=(
    "Fill a planar mould with the gap-averaged (Hele-Shaw) visco-friction solver smcHeleShawFoam. "
    "Give a scene file (--scene; the scene format of smcflow run, docs/scenes.md) "
    "or use the options of the thesis's plate mould (800 x 600 mm, 600 x 200 mm charge). A bare number "
    "is SI; a unit suffix is accepted (--final-gap 3mm, --speed 2mm/s). "
    "--out DIR receives summary.json, force.csv, PNG plots and the OpenFOAM case with VTK/case.foam."))
@click.option("--scene", "scene_file", type=click.Path(dir_okay=False), default=None,
              help="Scene file (the format of smcflow run, docs/scenes.md), run at the hele-shaw level; "
              "overrides the plate-mould options below.")
@quantity("--final-gap", kind="gap", default=3e-3, show_default=True, help="Final gap")
@quantity("--speed", kind="speed", default=2e-3, show_default=True, help="Closing speed")
@click.option("--plies", type=Count(1), default=3, show_default=True, help="Plies of the 600 x 200 mm charge.")
@quantity("--ply-thickness", kind="gap", default=2e-3, show_default=True, help="Ply thickness")
@click.option("--no-notch", is_flag=True, help="Plate without the semicircular notch.")
@quantity("--stop-time", kind="time", low=1e-9, default=None, help="Stop at this time (short shot)")
@quantity("--cell-size", kind="length", default=5e-3, show_default=True, help="Mesh cell size")
@click.option("--friction", type=click.Choice(["evolving", "frozen", "none"]), default="evolving",
              show_default=True, help="Friction model of the fibrous network.")
@click.option("--material", default="", help="Material card TOML or shipped name (default LF-SMC-30).")
@click.option("--out", "out_dir", type=OutputDir(), required=True, help="Output folder.")
@click.option("--no-vtk", is_flag=True, help="Skip foamToVTK and case.foam.")
@click.option("--no-progress", is_flag=True, hidden=True, help="Deprecated alias of --quiet.")
@quiet_option("No progress bar and no summary on stdout.")
@json_option("Write the summary (SI) as JSON to FILE (- for stdout).")
@allow_large_option()
def command(scene_file, final_gap, speed, plies, ply_thickness, no_notch, stop_time, cell_size, friction,
            material, out_dir, no_vtk, no_progress, quiet, json_out, allow_large):
    from smcflow.foam.hele_shaw import plate_mould_scene, run
    from smcflow.scenes.pipeline import check_results_folder

    quiet = quiet or no_progress
    # the results folder is smcflow's when it holds the state.json of an earlier run (mould or run);
    # otherwise a file there with a name mould writes is the user's and is never overwritten
    check_results_folder(out_dir, None, written=MOULD_NAMES)

    if scene_file:
        scene = scene_file_mould(scene_file, stop_time=stop_time,
                                 log=(lambda m: None) if quiet else click.echo)
    else:
        scene = plate_mould_scene(final_gap=final_gap, speed=speed, cell_size=cell_size,
                                  plies=plies, ply_thickness=ply_thickness, notch=not no_notch,
                                  material=_material(material), stop_time=stop_time, friction=friction)
    check_plane_cells(scene.mould.area, scene.cell_size, allow_large)
    from smcflow.foam.runner import folder_lock

    from smcflow.scenes.pipeline import STATE_JSON, _write_state

    with folder_lock(out_dir):
        check_results_folder(out_dir, None, written=MOULD_NAMES)      # again, now that no one else writes
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        state = {"status": "running", "command": "mould"}
        _write_state(Path(out_dir) / STATE_JSON, state)
        res = run(scene, out_dir, progress=not quiet, vtk=not no_vtk)
        _write_state(Path(out_dir) / STATE_JSON, dict(state, status="done"))
    s = res.summary
    doc = {k: s[k] for k in ("flow_length_m", "flow_length_mass_conservation_m", "charge_volume_m3",
                             "charge_volume_error", "final_gap_m", "mould_width_m", "max_force_N", "filled",
                             "seconds")}
    if json_out is not None:
        write_json(doc, json_out)
    if not quiet and json_out != "-":
        click.echo(json.dumps(doc, indent=2))
        click.echo(f"wrote {Path(out_dir) / 'summary.json'}")
