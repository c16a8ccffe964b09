"""``smcflow mould``: fill a planar mould with the gap-averaged (Hele-Shaw) solver.

Either a small TOML file (SI units)::

    [mould]                       # rectangle (+ optional semicircular notch) or polygon
    length = 0.8                  # m, along x
    width = 0.6                   # m, along y
    notch_radius = 0.075          # m, optional
    notch_centre = [0.8, 0.3]     # m, on an edge (default: middle of the x = length side)
    # vertices = [[0, 0], [0.5, 0], [0.3, 0.4]]   # a polygon instead of length/width

    [[charge]]                    # one table per charge
    x0 = 0.0                      # rectangle: lower-left corner, length (x), width (y), m
    y0 = 0.0
    length = 0.2
    width = 0.6
    plies = 3
    ply_thickness = 2e-3          # m
    # centre = [0.4, 0.3], radius = 0.1   -> a disc;  vertices = [...] -> a polygon

    [press]
    final_gap = 3e-3              # m
    speed = 2e-3                  # m/s (constant), or speed_profile = [[t, v], ...] (s, m/s)
    # start_gap = 6e-3            # m, default: the thickest charge
    # stop_time = 1.0             # s: short shot

    [run]
    cell_size = 5e-3              # m
    friction = "evolving"         # evolving | frozen | none
    material = "LF-SMC-30"        # shipped card name or path of a card TOML
    writes = 10

or the command-line options, which build the thesis's plate mould by default. In the file and on
the command line a bare number is SI and a unit suffix is accepted (``--final-gap 3mm``,
``--speed 2mm/s``, ``length = "800mm"``); before issue 16 the options took mm and mm/s, and such a
bare number is now refused with the fix ("3 looks like millimetres: write 0.003 or 3mm"). ``--out DIR`` receives ``summary.json`` (flow_length_m, charge_volume_m3,
final_gap_m, mould_width_m, charge_volume_error, seconds, ...), ``force.csv``, the PNG plots and
the OpenFOAM case with VTK and ``case.foam``.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import click

from smcflow.cli._options import OutputDir, allow_large_option, check_plane_cells, quantity, quiet_option
from smcflow.errors import InputError
from smcflow.quantities import check, parse_quantity

_TABLES = {
    "mould": {"length", "width", "notch_radius", "notch_centre", "notch_outward", "vertices"},
    "charge": {"x0", "y0", "length", "width", "plies", "ply_thickness", "centre", "radius", "vertices", "name"},
    "press": {"final_gap", "speed", "speed_profile", "start_gap", "stop_time"},
    "run": {"cell_size", "friction", "material", "writes", "flow_axis"},
}


# the kind of each number of the mould TOML (smcflow.quantities: SI or a unit suffix, range-checked)
_KINDS = {"length": "length", "width": "length", "radius": "length", "notch_radius": "length",
          "x0": "position", "y0": "position", "ply_thickness": "gap", "final_gap": "gap", "start_gap": "gap",
          "speed": "speed", "stop_time": "time", "cell_size": "length"}


def _number(table: dict, key: str, where: str, default=None, positive: bool = True):
    if key not in table:
        if default is None:
            raise InputError(f"{where}: missing key {key!r}")
        return default
    v = table[key]
    kind = _KINDS.get(key, "number")
    if not positive:
        x = parse_quantity(v, kind) if not isinstance(v, bool) else None
        if x is None or not math.isfinite(x):
            raise InputError(f"{where}: {key}: expected a finite number, got {v!r}")
        if x != 0:
            check(key, abs(x), kind, where=where)
        return x
    return check(key, v, kind, where=where)


def _material(spec: str):
    from smcflow.rheology import default_card, read_card
    return read_card(spec) if spec else default_card()


def _outline_from(table: dict, where: str, kind: str):
    from smcflow.plane import disc, polygon, rectangle
    name = str(table.get("name", where))
    if "vertices" in table:
        return polygon(table["vertices"], name)
    if "radius" in table:
        c = table.get("centre")
        if not (isinstance(c, list) and len(c) == 2):
            raise InputError(f"{where}: a disc needs centre = [x, y] (m) with radius")
        return disc(float(c[0]), float(c[1]), _number(table, "radius", where), name)
    x0 = _number(table, "x0", where, 0.0, positive=False) if kind == "charge" else 0.0
    y0 = _number(table, "y0", where, 0.0, positive=False) if kind == "charge" else 0.0
    return rectangle(x0, y0, _number(table, "length", where), _number(table, "width", where), name)


def scene_from_toml(path: str | Path):
    """Build a :class:`~smcflow.foam.hele_shaw.MouldScene` from the TOML layout above.

    Raises
    ------
    InputError
        Missing file, invalid TOML (with its line), unknown table or key, bad value.
    """
    from smcflow.foam.hele_shaw import Charge, MouldScene, Press
    from smcflow.plane import with_semicircular_notch

    p = Path(path)
    if not p.is_file():
        raise InputError(f"mould scene {p}: file not found")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"mould scene {p}: not valid TOML ({e})") from None
    for t, content in data.items():
        if t not in _TABLES:
            raise InputError(f"mould scene {p}: unknown table [{t}]; expected "
                             + ", ".join(f"[{k}]" for k in _TABLES))
        for item in (content if isinstance(content, list) else [content]):
            for k in item:
                if k not in _TABLES[t]:
                    raise InputError(f"mould scene {p}: unknown key {k!r} in [{t}]; expected one of "
                                     + ", ".join(sorted(_TABLES[t])))
    mt = data.get("mould")
    if not isinstance(mt, dict):
        raise InputError(f"mould scene {p}: missing table [mould]")
    mould = _outline_from(mt, f"{p} [mould]", "mould")
    if "notch_radius" in mt:
        xmin, ymin, xmax, ymax = mould.bounds
        centre = mt.get("notch_centre", [xmax, 0.5 * (ymin + ymax)])
        mould = with_semicircular_notch(mould, (float(centre[0]), float(centre[1])),
                                        _number(mt, "notch_radius", f"{p} [mould]"),
                                        outward=bool(mt.get("notch_outward", True)))
    ch = data.get("charge")
    if not isinstance(ch, list) or not ch:
        raise InputError(f"mould scene {p}: give at least one [[charge]] table")
    charges = []
    for k, c in enumerate(ch, start=1):
        where = f"{p} [[charge]] #{k}"
        plies = c.get("plies", 1)
        if isinstance(plies, bool) or not isinstance(plies, int):
            raise InputError(f"{where}: plies must be an integer, got {plies!r}")
        charges.append(Charge(_outline_from(c, where, "charge"), plies,
                              _number(c, "ply_thickness", where, 2e-3)))
    pt = data.get("press")
    if not isinstance(pt, dict):
        raise InputError(f"mould scene {p}: missing table [press]")
    wp = f"{p} [press]"
    final_gap = _number(pt, "final_gap", wp)
    start_gap = _number(pt, "start_gap", wp, max(c.thickness for c in charges))
    if "speed_profile" in pt:
        prof = pt["speed_profile"]
        try:
            times, speeds = zip(*[(check("speed_profile time", a, "time", where=wp),
                                   check("speed_profile speed", b, "speed", where=wp)) for a, b in prof])
        except (TypeError, ValueError) as e:
            if isinstance(e, InputError):
                raise
            raise InputError(f"{wp}: speed_profile must be a list of [time (s), speed (m/s)] pairs") from None
        press = Press.speed_profile(start_gap, final_gap, times, speeds)
    else:
        press = Press.constant_speed(start_gap, final_gap, _number(pt, "speed", wp))
    stop = _number(pt, "stop_time", wp, -1.0, positive=False)
    rt = data.get("run", {})
    wr = f"{p} [run]"
    return MouldScene(mould, tuple(charges), press, _material(str(rt.get("material", ""))),
                      _number(rt, "cell_size", wr, 5e-3), str(rt.get("friction", "evolving")),
                      stop if stop > 0 else None, int(rt.get("writes", 10)), str(rt.get("flow_axis", "x")))


@click.command(name="mould", help=(
    "Fill a planar mould with the gap-averaged (Hele-Shaw) visco-friction solver smcHeleShawFoam. "
    "Give a scene TOML (--scene; layout in docs/model_hele_shaw.md and smcflow/cli/mould.py) "
    "or use the options of the thesis's plate mould (800 x 600 mm, 600 x 200 mm charge). A bare number "
    "is SI; a unit suffix is accepted (--final-gap 3mm, --speed 2mm/s). "
    "--out DIR receives summary.json, force.csv, PNG plots and the OpenFOAM case with VTK/case.foam."))
@click.option("--scene", "scene_file", type=click.Path(dir_okay=False), default=None,
              help="Mould scene TOML (SI units); overrides the plate-mould options below.")
@quantity("--final-gap", kind="gap", default=3e-3, show_default=True, help="Final gap")
@quantity("--speed", kind="speed", default=2e-3, show_default=True, help="Closing speed")
@click.option("--plies", type=click.IntRange(1), default=3, show_default=True, help="Plies of the 600 x 200 mm charge.")
@quantity("--ply-thickness", kind="gap", default=2e-3, show_default=True, help="Ply thickness")
@click.option("--no-notch", is_flag=True, help="Plate without the semicircular notch.")
@quantity("--stop-time", kind="time", low=1e-9, default=None, help="Stop at this time (short shot)")
@quantity("--cell-size", kind="length", default=5e-3, show_default=True, help="Mesh cell size")
@click.option("--friction", type=click.Choice(["evolving", "frozen", "none"]), default="evolving",
              show_default=True, help="Friction model of the fibrous network.")
@click.option("--material", default="", help="Material card TOML or shipped name (default LF-SMC-30).")
@click.option("--out", "out_dir", type=OutputDir(), required=True, help="Output folder.")
@click.option("--no-vtk", is_flag=True, help="Skip foamToVTK and case.foam.")
@click.option("--no-progress", is_flag=True, help="No progress bar (same as --quiet).")
@quiet_option("No progress bar.")
@allow_large_option()
def command(scene_file, final_gap, speed, plies, ply_thickness, no_notch, stop_time, cell_size, friction,
            material, out_dir, no_vtk, no_progress, quiet, allow_large):
    from smcflow.foam.hele_shaw import plate_mould_scene, run

    if scene_file:
        scene = scene_from_toml(scene_file)
    else:
        scene = plate_mould_scene(final_gap=final_gap, speed=speed, cell_size=cell_size,
                                  plies=plies, ply_thickness=ply_thickness, notch=not no_notch,
                                  material=_material(material), stop_time=stop_time, friction=friction)
    check_plane_cells(scene.mould.area, scene.cell_size, allow_large)
    from smcflow.foam.runner import folder_lock

    with folder_lock(out_dir):
        res = run(scene, out_dir, progress=not (no_progress or quiet), vtk=not no_vtk)
    s = res.summary
    click.echo(json.dumps({k: s[k] for k in ("flow_length_m", "flow_length_mass_conservation_m",
                                             "charge_volume_m3", "charge_volume_error", "final_gap_m",
                                             "mould_width_m", "max_force_N", "filled", "seconds")}, indent=2))
    click.echo(f"wrote {Path(out_dir) / 'summary.json'}")
