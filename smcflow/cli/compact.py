"""``smcflow compact``: generate a stack and compact it with beam elements and unilateral contacts.

Lengths in m, moduli in Pa, forces in N (SI at the command line too).
"""
from __future__ import annotations

import time
from contextlib import nullcontext

import click
import numpy as np

from smcflow.cli._options import (Count, OutputFile, allow_large_option, json_option, quantity, quiet_option,
                                  seed_option, write_json)
from smcflow.errors import InputError
from smcflow.job_size import check_size


def _theory(model, phi, phi0, length, width, thickness):
    from smcflow.statmech import mean_contact_force
    g = model.shear_modulus if model.kind != "bending" else np.inf
    e = model.young_modulus if model.kind != "shear" else np.inf
    return float(mean_contact_force(phi, phi0, length, width, thickness, g, e, model.section))


def run(n, length, width, thickness, size, model_kind, shear_modulus, young, phi_target, seed,
        section="rectangle", vtk=None, progress=False, max_layer_gap=None, mode="events", samples=300) -> dict:
    """Generate, compact and summarise; returns the JSON-able summary.

    ``mode``: "events" (the exact event path, :func:`~smcflow.compaction.compact`) or "sampled"
    (the equilibria at ``samples`` platen positions, :func:`~smcflow.compaction.compact_sampled`;
    shear model only, same states)."""
    from smcflow.compaction import BeamModel, build_mesh, compact, compact_sampled, compiled_aside, dropped_gaps
    from smcflow.mesostructure import generate_stack
    from smcflow.statmech import fit_forces
    if model_kind in ("bending", "timoshenko") and young is None:
        raise InputError(f"--young: the {model_kind} model needs Young's modulus E in Pa")
    if young is not None and young <= 0:
        raise InputError(f"--young: expected a strictly positive Young's modulus in Pa, got {young!r}")
    if shear_modulus <= 0:
        raise InputError(f"--shear-modulus: expected a strictly positive shear modulus in Pa, got {shear_modulus!r}")
    if mode == "sampled" and model_kind != "shear":
        raise InputError(f"--mode: the sampled mode solves the shear model only, got --model {model_kind}; "
                         f"use --mode events")
    model = BeamModel(model_kind, shear_modulus, young if model_kind != "shear" else None, section)
    t0 = time.perf_counter()
    # the shear network's event loop is half the compile on an empty cache: in a second process meanwhile
    with compiled_aside() if (model_kind, mode) == ("shear", "events") else nullcontext(False) as aside:
        if aside and progress:
            click.echo("[smcflow compact] compiling the compaction kernels (numba's cache is empty; once, "
                       "or at set-up with `smcflow bootstrap`)", err=True)
        stack = generate_stack(n, length, width, thickness, size, seed=seed)
        mesh = build_mesh(stack, max_layer_gap=max_layer_gap)
        if mode == "sampled":
            res = compact_sampled(stack, model, phi_target, mesh=mesh, samples=samples)
        else:
            res = compact(stack, model, phi_target, progress=progress, mesh=mesh)
    seconds = time.perf_counter() - t0
    st = res.final
    fc = st.contact_forces
    fit = fit_forces(fc) if fc.size >= 2 else None
    phi0 = float(res.mesh.phi(0.0))
    d = model.dofs_per_node
    out = dict(model=model.kind, n=int(n), crossings=int(stack.pairs.shape[0]), layers=int(stack.layer.max() + 1),
               mode=mode, events=res.events if mode == "events" else None,
               releases=res.releases if mode == "events" else None, phi_initial=phi0, phi_final=float(st.phi),
               active_contacts=int(fc.size), active_rows=int(res.active[-1]) if res.events else 0,
               platen_force_N=st.platen_force,
               mean_contact_force_N=float(fc.mean()) if fc.size else 0.0,
               mean_contact_force_theory_N=_theory(model, st.phi, phi0, float(np.mean(stack.length)),
                                                   float(np.mean(stack.width)), float(np.mean(stack.thickness))),
               ks_exponential=fit.ks if fit else None, dofs=int(d * res.mesh.n_nodes),
               seconds=round(seconds, 3), solver_seconds=round(res.seconds, 3))
    if mode == "sampled":
        out.update(samples=res.events, factorizations=res.refactorizations)
    if max_layer_gap is not None:
        g = dropped_gaps(mesh, stack, st.deflection)
        out.update(max_layer_gap=int(max_layer_gap), dropped_crossings=int(g.size),
                   dropped_crossings_interpenetrating=int(np.sum(g < 0)))
    if model.kind == "timoshenko":
        from smcflow.compaction import psi
        out["psi"] = float(psi(np.mean(stack.length), np.mean(stack.thickness), young, shear_modulus))
    if vtk:
        from smcflow.compaction.vtk import write_vtk
        out["vtk"] = str(write_vtk(vtk, stack, st))
    return out


@click.command("compact")
@click.option("--model", "model_kind", type=click.Choice(["shear", "bending", "timoshenko"]), default="shear",
              show_default=True, help="Beam kinematics, Eqs. (3.43), (3.42), (3.41).")
@click.option("--n", type=Count(2), default=600, show_default=True, help="Number of bundles; 1e4 is read as 10000.")
@quantity("--length", kind="fibre", default=25e-3, show_default=True, help="Bundle length")
@quantity("--width", kind="fibre", default=1e-3, show_default=True, help="Bundle width")
@quantity("--thickness", kind="fibre", default=0.1e-3, show_default=True, help="Bundle thickness")
@quantity("--size", kind="length", default=50e-3, show_default=True, help="Side of the periodic domain")
@quantity("--shear-modulus", kind="modulus", default=1e9, show_default=True, help="G")
@quantity("--young", kind="modulus", default=None, help="E (bending, timoshenko)")
@click.option("--section", type=click.Choice(["rectangle", "ellipse"]), default="rectangle", show_default=True)
@quantity("--phi-target", kind="fraction", low=1e-6, high=1.0, default=0.30, show_default=True,
          help="Final volume fraction")
@seed_option()
@click.option("--max-layer-gap", type=click.IntRange(1), default=None,
              help="Leave out crossings of bundles this many layers apart or more (the thesis listing uses 20); "
                   "the JSON then counts the dropped crossings that interpenetrate.")
@click.option("--vtk", type=OutputFile(suffixes=(".vtu",), replace=(".vtu",)), default=None,
              help="Write the compacted stack (.vtu).")
@click.option("--mode", type=click.Choice(["events", "sampled"]), default="events", show_default=True,
              help="events: the exact event path; sampled: the equilibria at --samples platen positions solved "
                   "directly (shear only, frictionless, same states; no event table).")
@click.option("--samples", type=click.IntRange(1), default=300, show_default=True,
              help="Platen positions of --mode sampled (equally spaced in platen travel).")
@json_option("Write the summary as JSON to FILE (- for stdout).")
@quiet_option("No progress bar and no table.")
@allow_large_option()
def command(model_kind, n, length, width, thickness, size, shear_modulus, young, section, phi_target, seed,
            max_layer_gap, vtk, mode, samples, json_out, quiet, allow_large):
    """Compact a random stack between platens (exact event-driven path with contact release)."""
    from smcflow.geometry import expected_crossings
    crossings = expected_crossings(n, length, size)
    check_size(f"compacting {n} bundles (~{crossings:.3g} crossings)", 4e3 * n + 6e3 * crossings, allow_large,
               seconds=1e-3 * crossings, model="~1 ms per crossing: contact events and sparse solves",
               hint="the crossings grow as n² (l/size)²")
    out = run(n, length, width, thickness, size, model_kind, shear_modulus, young, phi_target, seed,
              section=section, vtk=vtk, progress=not quiet and json_out != "-", max_layer_gap=max_layer_gap,
              mode=mode, samples=samples)
    if json_out is not None:
        write_json(out, json_out)
    if not quiet and json_out != "-":
        for k, v in out.items():
            click.echo(f"{k:30s} {v}")
