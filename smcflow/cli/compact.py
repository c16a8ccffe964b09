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
from smcflow.job_size import check_size, duration


#: The cost of a compaction, fitted to the benchmark's runs on the project's 2-core machine (bundles
#: 25 × 1 × 0.1 mm on L = 50 mm √(N/600), from the bulky state to φ = 30 %, Timoshenko at Ψ = 0.3):
#: (model, mode) → (a, k, b): seconds ≈ a (crossings / 1e5)^k, bytes ≈ 4 kB per bundle + b per
#: crossing, fitted from 1200 bundles on (the sizes that decide a refusal). The time grows faster
#: than the crossings: Θ(N) events, each changing the rates over the whole connected network; for
#: the beams, each a solve with an LU factor whose fill grows faster still (N^3.76 from 1200 to 2400
#: bundles). Measured in benchmarks/results/compaction_benchmark.json ("scale", "scale_timoshenko")
#: and compaction_sampled.json; the bending model was measured on 600 bundles only, alternated with
#: Timoshenko (compaction_beams.md: 4.3–5.9× its time), and takes 5× its cost.
#: tests/test_compact_cost.py holds the estimate to those measurements.
COST = {
    ("shear", "events"): (16.7, 2.10, 6e3),
    ("shear", "sampled"): (13.6, 2.33, 3e3),
    ("timoshenko", "events"): (1884.0, 3.76, 12e3),
    ("bending", "events"): (5.0 * 1884.0, 3.76, 12e3),
}
#: estimated seconds beyond which ``smcflow compact`` says how long it will take
LONG_SECONDS = 300.0


def cost_estimate(n: int, crossings: float, model_kind: str, mode: str = "events") -> tuple[float, float, str]:
    """(bytes, seconds on one core, the cost model in words) of compacting ``n`` bundles with
    ``crossings`` expected crossings (:data:`COST`; a mode the model does not have, which the run
    refuses, is estimated as the event path)."""
    a, k, b = COST.get((model_kind, mode), COST[(model_kind, "events")])
    seconds = a * (crossings / 1e5) ** k
    return 4e3 * n + b * crossings, seconds, f"measured: {duration(a)} at 1e5 crossings, growing as crossings^{k:g}"


def _theory(model, phi, phi0, length, width, thickness):
    from smcflow.statmech import mean_contact_force
    g = model.shear_modulus if model.kind != "bending" else np.inf
    e = model.young_modulus if model.kind != "shear" else np.inf
    return float(mean_contact_force(phi, phi0, length, width, thickness, g, e, model.section))


def _curve(res, points: int = 201) -> dict:
    """The platen force against the volume fraction: the bulky state (no load), at most ``points``
    platen positions of the result's table (its last row at each position; evenly spaced in row
    number, the first and the last included), then the final state when the platen moved on after
    the last row (the event path's last event comes before the target)."""
    last = np.r_[res.tau[1:] != res.tau[:-1], True] if res.tau.size else np.zeros(0, bool)
    phi_r, force_r = res.phi[last], res.platen_force[last]
    k = np.unique(np.linspace(0, phi_r.size - 1, min(points, phi_r.size)).round().astype(int))
    phi, force = phi_r[k].tolist(), force_r[k].tolist()
    phi0 = float(res.mesh.phi(0.0))
    if not phi or phi[0] > phi0:
        phi, force = [phi0, *phi], [0.0, *force]
    if res.final.tau > (res.tau[-1] if res.tau.size else 0.0):
        phi.append(float(res.final.phi))
        force.append(float(res.final.platen_force))
    return dict(phi=phi, platen_force_N=force)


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
    inputs = dict(length_m=length, width_m=width, thickness_m=thickness, size_m=size, phi_target=phi_target,
                  seed=seed, section=section, shear_modulus_Pa=shear_modulus if model.kind != "bending" else None,
                  young_modulus_Pa=young if model.kind != "shear" else None,
                  samples=int(samples) if mode == "sampled" else None, max_layer_gap=max_layer_gap)
    out = dict(model=model.kind, n=int(n), inputs=inputs, crossings=int(stack.pairs.shape[0]),
               layers=int(stack.layer.max() + 1),
               mode=mode, events=res.events if mode == "events" else None,
               releases=res.releases if mode == "events" else None, phi_initial=phi0, phi_final=float(st.phi),
               active_contacts=int(fc.size), active_rows=int(res.active[-1]) if res.events else 0,
               platen_gap_m=float(res.mesh.height - st.tau), platen_force_N=st.platen_force,
               mean_contact_force_N=float(fc.mean()) if fc.size else 0.0,
               mean_contact_force_theory_N=_theory(model, st.phi, phi0, float(np.mean(stack.length)),
                                                   float(np.mean(stack.width)), float(np.mean(stack.thickness))),
               ks_exponential=fit.ks if fit else None, curve=_curve(res), dofs=int(d * res.mesh.n_nodes),
               seconds=round(seconds, 3), solver_seconds=round(res.seconds, 3))
    if mode == "sampled":
        out.update(positions_solved=res.events, factorizations=res.refactorizations)   # samples and record points
    if max_layer_gap is not None:
        g = dropped_gaps(mesh, stack, st.deflection)
        out.update(dropped_crossings=int(g.size),
                   dropped_crossings_interpenetrating=int(np.sum(g < 0)))
        if np.any(g < 0):
            click.echo(f"[smcflow compact] warning: {int(np.sum(g < 0))} of the {g.size} crossings that "
                       f"--max-layer-gap {max_layer_gap} left out interpenetrate in the final state: their "
                       f"contact forces are missing from the result (raise --max-layer-gap, or leave it out)",
                       err=True)
    if model.kind == "timoshenko":
        from smcflow.compaction import psi
        out["psi"] = float(psi(np.mean(stack.length), np.mean(stack.thickness), young, shear_modulus))
    if vtk:
        from smcflow.compaction.vtk import write_vtk
        try:
            out["vtk"] = str(write_vtk(vtk, stack, st))
        except OSError as e:            # the summary is still written (command), then the error reported
            out["vtk_error"] = f"{e.filename or vtk}: {e.strerror or e}"
    return out


def _used_options(ctx, model_kind, young, mode) -> None:
    """Refuse an option that the run would ignore (a modulus the model does not have, samples of
    the event path): the user meant it to matter."""
    def given(name):
        return ctx.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE
    if model_kind == "shear" and young is not None:
        raise InputError("--young: the shear model has no Young's modulus (its bundles deform in shear only, "
                         "Eq. (3.43)); leave --young out, or use --model bending or timoshenko")
    if model_kind == "bending" and given("shear_modulus"):
        raise InputError("--shear-modulus: the bending model has no shear modulus (Euler-Bernoulli bundles, "
                         "Eq. (3.42)); leave --shear-modulus out, or use --model timoshenko")
    if mode != "sampled" and given("samples"):
        raise InputError("--samples: only --mode sampled solves sampled platen positions; add --mode sampled, "
                         "or leave --samples out")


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
@click.option("--max-layer-gap", type=Count(1), default=None,
              help="Leave out crossings of bundles this many layers apart or more (the thesis listing uses 20); "
                   "the JSON then counts the dropped crossings that interpenetrate.")
@click.option("--vtk", type=OutputFile(suffixes=(".vtu", ".vtk"), replace=(".vtu", ".vtk")), default=None,
              help="Write the compacted stack (.vtu, or legacy .vtk, for ParaView): bundles as line cells, one "
                   "per beam element, unwrapped across the periodic border (point data deflection in m, upwards "
                   "positive; bundle), loaded contacts as vertices (cell data contact_force in N, 0 on the "
                   "bundles' cells; bundle, width, thickness in m; a contact's point has deflection 0 and bundle "
                   "-1); coordinates in m.")
@click.option("--mode", type=click.Choice(["events", "sampled"]), default="events", show_default=True,
              help="events: the exact event path; sampled: the equilibria at --samples platen positions solved "
                   "directly (shear only, frictionless, same states: contact forces, platen force, deflections of "
                   "the loaded bundles; active_rows may also count touching rows at zero force; no event table).")
@click.option("--samples", type=Count(1), default=300, show_default=True,
              help="Platen positions of --mode sampled (equally spaced in platen travel).")
@json_option("Write the summary as JSON to FILE (- for stdout).")
@quiet_option("No progress bar and no table.")
@allow_large_option()
def command(model_kind, n, length, width, thickness, size, shear_modulus, young, section, phi_target, seed,
            max_layer_gap, vtk, mode, samples, json_out, quiet, allow_large):
    """Compact a random stack between platens (exact event-driven path with contact release).

    The summary (--json) holds the inputs (SI), the final state (platen gap, platen force, active
    contacts and rows), the platen force against the volume fraction (curve: the bulky state, at
    most 201 platen positions of the event table or of the samples, the final state), the run's
    counts (events: every activation and release of a row, zero-length steps at degenerate points
    included, so a run with other record points may count a few more or fewer; releases; in the
    sampled mode positions_solved and factorizations instead; dofs, the unknowns of the bundles'
    nodes), psi for Timoshenko (Ψ = (e/l)·√(E/G) of the mean bundle, Eq. (3.29)), the wall time
    (seconds; solver_seconds, the compaction alone) and the statistics of the contact forces:
    ks_exponential is the Kolmogorov-Smirnov distance of their distribution to the exponential law
    of the same mean, thesis Eq. (3.149) (0: exponential);
    mean_contact_force_theory_N is the statistical-mechanics estimate of the mean contact force
    (smcflow.statmech.mean_contact_force), a reference, not a check of the run: on small or thin
    stacks the simulated mean can differ from it several times over (measured:
    benchmarks/results/compaction_beam_statistics.md in the repository)."""
    from smcflow.geometry import expected_crossings
    _used_options(click.get_current_context(), model_kind, young, mode)
    crossings = expected_crossings(n, length, size)
    memory, seconds, cost_model = cost_estimate(n, crossings, model_kind, mode)
    what = f"compacting {n} bundles (~{crossings:.3g} crossings)"
    check_size(what, memory, allow_large, seconds=seconds, model=cost_model,
               hint="the crossings grow as n² (l/size)²")
    if seconds > LONG_SECONDS and not quiet:
        click.echo(f"{what}: about {duration(seconds)} on one core ({cost_model})", err=True)
    out = run(n, length, width, thickness, size, model_kind, shear_modulus, young, phi_target, seed,
              section=section, vtk=vtk, progress=not quiet and json_out != "-", max_layer_gap=max_layer_gap,
              mode=mode, samples=samples)
    if json_out is not None:
        write_json(out, json_out)
    if "vtk_error" in out:
        kept = f"; the summary is in {json_out}" if json_out not in (None, "-") else ""
        raise click.ClickException(f"cannot write the VTK file {out['vtk_error']}{kept}")
    if not quiet and json_out != "-":
        shown = {k: v for k, v in out.items() if k != "curve"}
        rows = [(f"{k}.{kk}", vv) for k, v in shown.items() for kk, vv in (v.items() if isinstance(v, dict) else [])]
        rows = [(k, v) for k, v in shown.items() if not isinstance(v, dict)] + rows
        rows.append(("curve", f"platen force against phi, {len(out['curve']['phi'])} points (in --json)"))
        rows = [(k, v) for k, v in rows if v is not None]
        width = max(len(k) for k, _ in rows)
        for k, v in rows:
            click.echo(f"{k:{width}s} {v}")
