"""``smcflow material``: material cards (TOML, SI units)."""
from __future__ import annotations

from pathlib import Path

import click

from smcflow.cli._options import OutputFile, json_option, quantity, quiet_option, write_json
from smcflow.errors import InputError


def _card_doc(card, path) -> dict:
    """The JSON document of a card: its values (SI) and derived descriptors."""
    return {"card": str(path), **card.to_dict(), "derived": {
        "phi": card.phi, "r": card.r, "eps_hash": card.eps_hash, "mu_hash_Pa_s": card.mu_hash,
        "HK_Pa_s": card.HK, "C": card.C}}


def _refuse_out(ctx, param, value):
    if value is not None:
        raise InputError("--out is a results folder: use --card FILE")
    return value


@click.group(name="material")
def command():
    """Material cards: build one from fitted parameters, or show one."""


@command.command(name="from-fit")
@quantity("--mu", kind="viscosity", required=True, help="Viscosity μ")
@quantity("--mu0", kind="friction_viscosity", required=True, help="Initial friction viscosity μ0#")
@quantity("--k0", kind="stress", low=-1e10, required=True, help="Relaxation stiffness k0 (either sign: k0 < 0, the friction grows)")
@quantity("--h0", kind="gap", required=True, help="Thickness at the start of the flow")
@quantity("--speed", kind="speed", required=True, help="Closing speed at the start of the flow")
@quantity("--fiber-length", kind="fibre", required=True, help="Fibre length")
@quantity("--bundle-width", kind="fibre", required=True, help="Bundle width")
@quantity("--bundle-thickness", kind="fibre", required=True, help="Bundle thickness")
@quantity("--fiber-fraction", kind="fraction", low=1e-6, high=0.999, required=True, help="Fibre volume fraction")
@quantity("--density", kind="density", required=True, help="Density")
@quantity("--alpha", kind="fraction", low=1e-3, default=1.0, show_default=True, help="Angular factor")
@click.option("--name", default="calibrated", show_default=True, help="Material name.")
@click.option("--card", "out", required=True, type=OutputFile(suffixes=(".toml",), replace=(".toml",)),
              help="Card to write (TOML); an existing file is replaced only if smcflow wrote it.")
@click.option("--out", "old_out", hidden=True, default=None, callback=_refuse_out, expose_value=True,
              help="Former name of --card, refused: --out is a results folder.")
@json_option("Write the card's values and descriptors as JSON to FILE (- for stdout).")
@quiet_option("Print nothing (the card is still written).")
def from_fit(mu, mu0, k0, h0, speed, fiber_length, bundle_width, bundle_thickness, fiber_fraction,
             density, alpha, name, out, old_out, json_out, quiet):
    """Card from μ, μ0#, k0: H·K = μ0#/ε0# (4.14), C = C0 (4.16)."""
    from smcflow.rheology import card_from_fit
    card = card_from_fit(name, mu, mu0, k0, h0, speed, fiber_length, bundle_width, bundle_thickness,
                         fiber_fraction, density, alpha,
                         description=f"from fit: mu={mu:g} Pa s, mu0={mu0:g} Pa s, k0={k0:g} Pa, "
                                     f"h0={h0:g} m, speed={speed:g} m/s")
    card.write(out)
    if json_out is not None:
        write_json(_card_doc(card, out), json_out)
    if quiet or json_out == "-":
        return
    click.echo(f"{out}: H·K = {card.HK:.6g} Pa·s, C = {card.C:.4g}, ε0# = {card.eps_hash:.4g}, "
               f"μ0# = {card.mu_hash:.6g} Pa·s")


@command.command(name="show")
@click.argument("card", type=click.Path(path_type=Path))
@json_option("Write the card's values and descriptors as JSON to FILE (- for stdout).")
@quiet_option("Print nothing; the exit code says whether the card is valid.")
def show(card, json_out, quiet):
    """Print a card and its derived descriptors."""
    from smcflow.rheology import MaterialCard, card_path
    path = card_path(str(card))
    c = MaterialCard.read(path)
    if json_out is not None:
        write_json(_card_doc(c, path), json_out)
    if quiet or json_out == "-":
        return
    click.echo(path.read_text(encoding="utf-8"))
    click.echo(f"# derived: phi = {c.phi:.4g}, r = {c.r:.4g}, eps_hash = {c.eps_hash:.4g}, "
               f"mu_hash = {c.mu_hash:.6g} Pa s")
