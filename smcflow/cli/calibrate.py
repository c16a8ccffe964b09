"""``smcflow calibrate``: fit the visco-friction model to squeeze-flow records, and check the round trip.

The model is (4.12) with the evolution law (docs/model.md), i.e. (4.13) at constant speed, fitted
along each record's own closing speed. ``--check`` re-simulates each record with the card of its
own fit at the closed-form level along its measured gap history.

The unit rule of every smcflow command: a bare number is SI (kg, m, kg/m³), a unit suffix is
accepted (``--mass 95g``, ``--films 0.1mm``, ``--open-position 150mm``). Before issue 16 this
command took grams and millimetres; such a bare number is now out of range and the message says
what to write ("95 looks like grams: write 0.095 or 95g"). Every value in the JSON output is SI.
"""
from __future__ import annotations

from pathlib import Path

import click

from smcflow.cli._options import (InputPath, OutputDir, OutputFile, input_files, json_option, quantity, quiet_option,
                                  write_json)
from smcflow.errors import InputError
from smcflow.ownership import refuse_foreign
from smcflow.quantities import QuantityError


@click.command(name="calibrate")
@click.argument("files", nargs=-1, required=True, type=str, callback=input_files)
@click.option("--samples", "sheet", type=InputPath(path_type=Path),
              help="Sample sheet CSV: name, mass [, density] (a unit in the header or the cell; bare: SI); "
                   "smcflow:records/samples.csv is the shipped one.")
@quantity("--mass", kind="sample_mass", help="Mass of every sample (without a sheet)")
@quantity("--density", kind="density", help="Density (when the sheet gives none)")
@quantity("--films", kind="gap", allow_zero=True, default=0.0, show_default=True,
          help="Total thickness of the protective films")
@click.option("--compliance", type=InputPath(path_type=Path),
              help="Compliance record (platens closed on no sample); smcflow:REL for shipped data.")
@quantity("--open-position", kind="gap", help="Gap at the start of the record (for stroke/extension channels)")
@click.option("--columns", help="Column mapping for plain CSV: time=COL[:UNIT],displacement=COL[:UNIT],force=COL[:UNIT].")
@click.option("--displacement", type=click.Choice(["auto", "gap", "position", "stroke", "extension"]),
              default="auto", show_default=True,
              help="What the displacement column measures (docs/records.md, displacement kinds).")
@quantity("--fiber-length", kind="fibre", help="Fibre length l_f")
@quantity("--bundle-width", kind="fibre", help="Bundle width w_b")
@quantity("--bundle-thickness", kind="fibre", help="Bundle thickness e_b")
@quantity("--fiber-fraction", kind="fraction", low=1e-6, high=0.999,
          help="Fibre volume fraction φ_f (below 2/π: the bundle fraction (π/2) φ_f stays below 1)")
@quantity("--alpha", kind="fraction", low=1e-3, default=1.0, show_default=True, help="Angular factor α")
@quantity("--eta-fm", kind="time", low=1e-9, help="Friction constant η_fm, to derive G_f (thesis: 0.05 s)")
@click.option("--out", "--plots", "plots", type=OutputDir(), help="Results folder: figures like Figs 4.14–4.26 "
              "and the --check plots (--plots is a deprecated alias).")
@json_option("Output JSON (SI) to FILE (- for stdout).", required=True)
@click.option("--card", type=OutputFile(suffixes=(".toml",), replace=(".toml",)),
              help="Write the batch's material card (TOML); an existing file is replaced only if smcflow wrote it.")
@click.option("--name", default="calibrated", show_default=True, help="Material name for --card.")
@quantity("--diameter", kind="length",
          help="Charge diameter: h0 must agree with mass/(density·π D²/4) within 15 %")
@click.option("--check", is_flag=True,
              help="Round trip: re-simulate each record with the card of its own fit (closed form, "
                   "along its measured gap history) and report the force error over its flow phase; "
                   "plots record vs model vs simulation into --out (or next to --json), with "
                   "their data as <record>_check.csv, and writes <record>_scene.toml (with the "
                   "record's own card <record>_card.toml) to re-simulate it with OpenFOAM: "
                   "smcflow run <record>_scene.toml.")
@quiet_option()
def command(files, sheet, mass, density, films, compliance, open_position, columns, displacement,
            fiber_length, bundle_width, bundle_thickness, fiber_fraction, alpha, eta_fm, plots,
            json_out, card, name, diameter, check, quiet):
    """Fit μ, μ0#, k0 (Eq. 4.13 at constant speed) to squeeze-flow records FILE... and write OUT.json.

    Fits with μ ≤ 0 or μ0# ≤ 0, h0 off mass/(density·π D²/4) by more than 15 % (with --diameter),
    a flow phase under 30 % of the P0–P3 stroke, or R² < 0.5 are listed as failed, left out of
    the means and of the card."""
    from smcflow.calibration.batch import (BundleGeometry, batch_to_json, calibrate_files,
                                           card_from_batch, format_table)

    geo_opts = (fiber_length, bundle_width, bundle_thickness, fiber_fraction)
    geometry = None
    if any(v is not None for v in geo_opts):
        if any(v is None for v in geo_opts):
            raise InputError("bundle geometry needs all of --fiber-length, --bundle-width, "
                             "--bundle-thickness and --fiber-fraction")
        try:
            geometry = BundleGeometry(fiber_length, bundle_width, bundle_thickness, fiber_fraction, alpha)
        except QuantityError as e:        # a model bound (φ_f < 2/π): the flag's name, as for a unit
            if e.key is None:
                raise
            flag = "--" + e.key.replace("_", "-")
            raise click.BadParameter(e.reason, ctx=click.get_current_context(), param_hint=f"'{flag}'") from None
    if check and geometry is None:
        raise InputError("--check needs the bundle geometry (--fiber-length, --bundle-width, "
                         "--bundle-thickness, --fiber-fraction) to build each record's card")
    if card is not None and geometry is None:
        raise InputError("--card needs the bundle geometry (--fiber-length, --bundle-width, "
                         "--bundle-thickness, --fiber-fraction)")
    result = calibrate_files(files, samples=sheet, mass=mass, density=density, films=films,
                             compliance=compliance, open_position=open_position,
                             columns=columns, displacement=displacement, progress=not quiet,
                             diameter=diameter)
    for f, n, reason in result.failed:
        click.echo(f"failed: {reason}", err=True)
    if not result.tests:
        raise InputError(f"no record could be processed ({len(result.failed)} failed); see the messages above")
    if plots is not None:               # before anything is written: no user's figure is replaced
        from smcflow.calibration.plots import plot_files
        for path in plot_files([t.name for t in result.tests], plots):
            refuse_foreign(path, "calibrate --out")
    doc = batch_to_json(result, geometry, eta_fm)
    checks = []
    if check:
        from smcflow.calibration.round_trip import (plot_round_trip, refuse_foreign_check_files, round_trip,
                                                    write_round_trip_csv)
        if plots is not None:
            cdir = plots
        elif json_out != "-":
            cdir = json_out.parent / (json_out.stem + "_check")
        else:
            raise InputError("--check with --json - needs --out DIR for its plots")
        if cdir.exists() and not cdir.is_dir():
            raise InputError(f"{cdir}: is a file; --check writes its plots and data into this folder: "
                             "give --out DIR")
        for t in result.tests:          # before anything is written: no user's file is replaced
            refuse_foreign_check_files(t.name, cdir)
        for t in result.tests:
            rt = round_trip(t, geometry, density)
            checks.append(rt)
            plot_round_trip(rt, cdir)
            write_round_trip_csv(rt, cdir)
            _write_scene(rt, cdir)
        doc["check"] = [dict(rt.to_dict(), file=t.source) for rt, t in zip(checks, result.tests)]
    write_json(doc, json_out)
    if not quiet and json_out != "-":
        click.echo(format_table(result.tests))
        if geometry is not None:
            d = doc["summary"]["derived"]
            click.echo(f"H·K = {d['HK'] * 1e-6:.4g} MPa·s, C0 = {d['C0']:.3g}, k0/(η0K) = {d['k0_over_eta0K']:.3g}"
                       + (f", G_f = {d['G_f'] * 1e-9:.3g} GPa (η_fm = {eta_fm:g} s)" if eta_fm else ""))
    if plots is not None:
        from smcflow.calibration.plots import plot_batch, plot_test
        for t in result.tests:
            plot_test(t, plots)
        plot_batch(result.tests, plots)
    if card is not None:
        c = card_from_batch(result, geometry, density, name=name)
        c.write(card)
        if not quiet:
            click.echo(f"material card: {card}")
    for rt in checks:
        click.echo(f"check {rt.name}: max |F_sim/F_record - 1| = {100 * rt.max_error:.2f} % over the "
                   f"flow phase ({rt.time.size} samples; record smoothed over 0.5 s), "
                   f"sim vs fit {100 * rt.model_error:.1e} %", err=json_out == "-")
    click.echo(f"{len(result.tests)} record(s) fitted, {len(result.failed)} failed -> {json_out}",
               err=json_out == "-")
    return 0


def _write_scene(rt, cdir: Path) -> None:
    """``NAME_card.toml`` (the card of the record's own fit) and ``NAME_scene.toml``: the record's
    charge closed along its own gap history at the gap-averaged level (``smcflow run`` it)."""
    from smcflow.calibration.round_trip import check_files
    from smcflow.press import Press
    from smcflow.scenes.record_scene import record_scene_text

    files = check_files(rt.name, cdir)
    card_path, scene_path = files["card"], files["scene"]
    rt.card.write(card_path)
    press = Press.from_gap_history(rt.gap, rt.closing_speed)
    scene_path.write_text(record_scene_text(rt.name, card_path.name, rt.h0, rt.R0, press, rt.source),
                          encoding="utf-8")
