"""``smcflow calibrate``: fit the visco-friction model to squeeze-flow records, and check the round trip.

The model is (4.12) with the evolution law (docs/model.md), i.e. (4.13) at constant speed, fitted
along each record's own closing speed. ``--check`` re-simulates each record with the card of its
own fit at the closed-form level along its measured gap history.

Lab units on the command line (grams, millimetres, kg/m³; bundle geometry in metres as the
material card); every value in the JSON output is SI.
"""
from __future__ import annotations

import json
from pathlib import Path

import click

from smcflow.errors import InputError


@click.command(name="calibrate")
@click.argument("files", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--samples", "sheet", type=click.Path(path_type=Path),
              help="Sample sheet CSV: name, mass (g) [, density (kg/m3)].")
@click.option("--mass", type=float, help="Mass of every sample, grams (without a sheet).")
@click.option("--density", type=float, help="Density, kg/m3 (when the sheet gives none).")
@click.option("--films", type=float, default=0.0, show_default=True,
              help="Total thickness of the protective films, mm.")
@click.option("--compliance", type=click.Path(path_type=Path),
              help="Compliance record (platens closed on no sample).")
@click.option("--open-position", type=float,
              help="Gap at the start of the record, mm (for stroke/extension channels).")
@click.option("--columns", help="Column mapping for plain CSV: time=COL[:UNIT],displacement=COL[:UNIT],force=COL[:UNIT].")
@click.option("--displacement", type=click.Choice(["auto", "gap", "stroke", "extension"]), default="auto",
              show_default=True, help="What the displacement column measures.")
@click.option("--fiber-length", type=float, help="Fibre length l_f, m.")
@click.option("--bundle-width", type=float, help="Bundle width w_b, m.")
@click.option("--bundle-thickness", type=float, help="Bundle thickness e_b, m.")
@click.option("--fiber-fraction", type=float, help="Fibre volume fraction φ_f.")
@click.option("--alpha", type=float, default=1.0, show_default=True, help="Angular factor α.")
@click.option("--eta-fm", type=float, help="Friction constant η_fm, s, to derive G_f (thesis: 0.05).")
@click.option("--plots", type=click.Path(path_type=Path), help="Folder for figures like Figs 4.14–4.26.")
@click.option("--json", "json_out", required=True, type=click.Path(path_type=Path), help="Output JSON (SI).")
@click.option("--card", type=click.Path(path_type=Path), help="Write the batch's material card (TOML).")
@click.option("--name", default="calibrated", show_default=True, help="Material name for --card.")
@click.option("--diameter", type=float,
              help="Charge diameter, mm: h0 must agree with mass/(density·π D²/4) within 15 %.")
@click.option("--check", is_flag=True,
              help="Round trip: re-simulate each record with the card of its own fit (closed form, "
                   "along its measured gap history) and report the force error over its flow phase; "
                   "plots record vs model vs simulation into --plots (or next to --json).")
@click.option("--quiet", is_flag=True, help="No progress bar and no table.")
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
        geometry = BundleGeometry(fiber_length, bundle_width, bundle_thickness, fiber_fraction, alpha)
    if check and geometry is None:
        raise InputError("--check needs the bundle geometry (--fiber-length, --bundle-width, "
                         "--bundle-thickness, --fiber-fraction) to build each record's card")
    if card is not None and geometry is None:
        raise InputError("--card needs the bundle geometry (--fiber-length, --bundle-width, "
                         "--bundle-thickness, --fiber-fraction)")
    if mass is not None and not mass > 0:
        raise InputError(f"--mass must be positive (grams), got {mass!r}")
    result = calibrate_files(files, samples=sheet, mass=None if mass is None else mass * 1e-3,
                             density=density, films=films * 1e-3, compliance=compliance,
                             open_position=None if open_position is None else open_position * 1e-3,
                             columns=columns, displacement=displacement, progress=not quiet,
                             diameter=None if diameter is None else diameter * 1e-3)
    for f, n, reason in result.failed:
        click.echo(f"failed: {reason}", err=True)
    if not result.tests:
        raise InputError(f"no record could be processed ({len(result.failed)} failed); see the messages above")
    doc = batch_to_json(result, geometry, eta_fm)
    checks = []
    if check:
        from smcflow.calibration.round_trip import plot_round_trip, round_trip
        cdir = plots if plots is not None else json_out.parent / (json_out.stem + "_check")
        for t in result.tests:
            rt = round_trip(t, geometry, density)
            checks.append(rt)
            plot_round_trip(rt, cdir)
        doc["check"] = [dict(rt.to_dict(), file=t.source) for rt, t in zip(checks, result.tests)]
    json_out.parent.mkdir(parents=True, exist_ok=True)
    json_out.write_text(json.dumps(doc, indent=2), encoding="utf-8")
    if not quiet:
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
                   f"sim vs fit {100 * rt.model_error:.1e} %")
    click.echo(f"{len(result.tests)} record(s) fitted, {len(result.failed)} failed -> {json_out}")
    return 0
