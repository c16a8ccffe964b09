"""``smcflow material``: material cards (TOML, SI units)."""
from __future__ import annotations

from pathlib import Path

import click


@click.group(name="material")
def command():
    """Material cards: build one from fitted parameters, or show one."""


@command.command(name="from-fit")
@click.option("--mu", type=float, required=True, help="Viscosity μ, Pa·s.")
@click.option("--mu0", type=float, required=True, help="Initial friction viscosity μ0#, Pa·s.")
@click.option("--k0", type=float, required=True, help="Relaxation stiffness k0, Pa.")
@click.option("--h0", type=float, required=True, help="Thickness at the start of the flow, m.")
@click.option("--speed", type=float, required=True, help="Closing speed at the start of the flow, m/s.")
@click.option("--fiber-length", type=float, required=True, help="Fibre length, m.")
@click.option("--bundle-width", type=float, required=True, help="Bundle width, m.")
@click.option("--bundle-thickness", type=float, required=True, help="Bundle thickness, m.")
@click.option("--fiber-fraction", type=float, required=True, help="Fibre volume fraction.")
@click.option("--density", type=float, required=True, help="Density, kg/m3.")
@click.option("--alpha", type=float, default=1.0, show_default=True, help="Angular factor.")
@click.option("--name", default="calibrated", show_default=True, help="Material name.")
@click.option("--out", required=True, type=click.Path(path_type=Path), help="Card to write (TOML).")
def from_fit(mu, mu0, k0, h0, speed, fiber_length, bundle_width, bundle_thickness, fiber_fraction,
             density, alpha, name, out):
    """Card from μ, μ0#, k0: H·K = μ0#/ε0# (4.14), C = C0 (4.16)."""
    from smcflow.rheology import card_from_fit
    card = card_from_fit(name, mu, mu0, k0, h0, speed, fiber_length, bundle_width, bundle_thickness,
                         fiber_fraction, density, alpha,
                         description=f"from fit: mu={mu:g} Pa s, mu0={mu0:g} Pa s, k0={k0:g} Pa, "
                                     f"h0={h0:g} m, speed={speed:g} m/s")
    card.write(out)
    click.echo(f"{out}: H·K = {card.HK:.6g} Pa·s, C = {card.C:.4g}, ε0# = {card.eps_hash:.4g}, "
               f"μ0# = {card.mu_hash:.6g} Pa·s")


@command.command(name="show")
@click.argument("card", type=click.Path(path_type=Path))
def show(card):
    """Print a card and its derived descriptors."""
    from smcflow.rheology import MaterialCard
    c = MaterialCard.read(card)
    click.echo(Path(card).read_text(encoding="utf-8"))
    click.echo(f"# derived: phi = {c.phi:.4g}, r = {c.r:.4g}, eps_hash = {c.eps_hash:.4g}, "
               f"mu_hash = {c.mu_hash:.6g} Pa s")
