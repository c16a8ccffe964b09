"""``smcflow scene new NAME`` / ``smcflow scene check FILE``: scene templates and validation."""
from __future__ import annotations

import json

import click

from smcflow.cli._options import json_option, quiet_option, write_json
from smcflow.scenes.templates import TEMPLATES


@click.group("scene")
def command():
    """Scene files: write a commented template, check a scene."""


@command.command("new")
@click.argument("name", type=click.Choice(sorted(TEMPLATES)))
@json_option("Write the template's name and text as JSON to FILE (- for stdout).")
@quiet_option("Do not print the template (with --json FILE: only the file is written).")
def new(name, json_out, quiet):
    """Print the commented template NAME (redirect it: smcflow scene new squeeze > scene.toml)."""
    from smcflow.scenes.templates import template_text

    text = template_text(name)
    if json_out is not None:
        write_json({"template": name, "text": text}, json_out)
    if not quiet and json_out != "-":
        click.echo(text, nl=False)


@command.command("list")
@json_option("Write the templates (name: description) as JSON to FILE (- for stdout).")
@quiet_option("Print nothing.")
def list_(json_out, quiet):
    """List the templates."""
    if json_out is not None:
        write_json({"templates": dict(TEMPLATES)}, json_out)
    if not quiet and json_out != "-":
        for k, v in TEMPLATES.items():
            click.echo(f"{k:10s} {v}")


@command.command("check")
@click.argument("scene_file", type=click.Path(dir_okay=False))
@click.option("--fidelity", type=click.Choice(["auto", "analytic", "hele-shaw", "resolved"]), default=None)
@json_option("Also write the result as JSON to FILE (- for stdout only).")
@quiet_option("Print nothing; the exit code says whether the scene is valid.")
def check(scene_file, fidelity, json_out, quiet):
    """Validate SCENE_FILE (and its material card) and say which model would run and why (nothing runs)."""
    from smcflow.rheology import MaterialCard
    from smcflow.scenes import choose_fidelity, load_scene

    scene = load_scene(scene_file)
    if scene.material.card is not None:
        card = MaterialCard.read(scene.material.card)
        if scene.material.overrides:
            card.replace(**scene.material.overrides)
    choice = choose_fidelity(scene, fidelity)
    doc = {"scene": scene.name, "valid": True, "charges": len(scene.charges), "h0_m": scene.h0,
           "final_gap_m": scene.press.final_gap, "charge_volume_m3": scene.charge_volume, **choice.as_dict()}
    if json_out is not None:
        write_json(doc, json_out)
    if not quiet and json_out != "-":
        click.echo(json.dumps(doc, indent=2, ensure_ascii=False))
