"""``smcflow squeeze``: squeeze flow of a charge between platens, analytic or OpenFOAM.

Examples
--------
Newtonian verification against Stefan's law (charge filling the platens, R constant)::

    smcflow squeeze --fidelity resolved --mu 1000 --h0 6e-3 --h-end 2e-3 --R0 0.05 \\
        --speed 1e-3 --out stefan --plot stefan/force.png

Visco-friction charge spreading with a free front (material card)::

    smcflow squeeze --fidelity resolved --material smcflow:LF-SMC-30 --h0 6.4e-3 \\
        --h-end 1.8e-3 --R0 50mm --speed 0.5mm/s --no-segregation --out lf30

A bare number is in SI units (m, m/s, Pa·s); a unit suffix is accepted (``--R0 50mm``,
``--speed 1mm/s``). A resolved run writes its OpenFOAM case to ``DIR/case`` under ``--out DIR``
(or to ``--case``: a new or empty folder, or one an earlier ``smcflow squeeze`` wrote; files
smcflow did not write are never deleted). ``OUT.json`` (default ``DIR/squeeze.json``) holds ``gap_m``, ``force_N`` and
``time_s`` arrays, the reference curve (``reference_force_N``: Stefan's law or Eq. (4.12)
integrated) and its relative deviation.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import click
import numpy as np

from smcflow.cli._options import (PLOT_SUFFIXES, Count, OutputDir, OutputFile, allow_large_option, json_option,
                                  out_option, quantity, quiet_option, write_json)
from smcflow.errors import InputError
from smcflow.job_size import check_size
from smcflow.ownership import save_figure
# the case object of a squeeze folder, with the mark that says smcflow wrote it: only such a
# folder is cleared, and only of what smcflow writes (smcflow.foam.case.Case.clear)
from smcflow.foam.squeeze import squeeze_case
from smcflow.rheology.material_card import read_card
from smcflow.rheology.squeeze import radius, squeeze_force_at_gaps

__all__ = ["command", "plot_force_gap", "plot_fields"]




def _claim_case(out_dir, case_dir, setup, allow_large: bool) -> Path:
    """The case folder of a resolved run, checked before anything is written, and locked for this
    run until the command ends: DIR/case under ``--out DIR``, or ``--case``. A folder that holds
    files smcflow did not write is refused (never deleted); the size is checked against the machine."""
    from smcflow.foam.runner import folder_lock

    if out_dir is None and case_dir is None:
        raise InputError("squeeze --fidelity resolved writes an OpenFOAM case: give --out DIR "
                         "(the case goes to DIR/case, the results to DIR/squeeze.json)")
    case = Path(case_dir) if case_dir is not None else Path(out_dir) / "case"
    if case.exists() and not case.is_dir():
        raise InputError(f"{case}: is a file; the OpenFOAM case needs a folder")
    if case.is_dir() and any(case.iterdir()):
        # a folder without the mark is the user's entirely; a marked one may still hold a user's file
        names = squeeze_case(case).foreign_entries()
        if names:
            raise InputError(f"{case}: the folder holds files smcflow did not write ({', '.join(names[:3])}"
                             f"{', ...' if len(names) > 3 else ''}); smcflow never deletes them: move them out, "
                             "or give a new or empty folder" + (" with --case" if case_dir else " with --out"))
    cells = setup.n_radial * setup.cells_gap
    if cells >= 2 ** 31 - 1:
        raise InputError(f"--cells-gap/--cells-radial: {setup.n_radial} × {setup.cells_gap} = {cells:.3g} cells "
                         "is beyond what OpenFOAM can index (2³¹); use fewer cells")
    check_size(f"a squeeze case of {cells:.3g} cells ({setup.n_radial} radial × {setup.cells_gap} across the gap)",
               2e3 * cells, allow_large, seconds=2e-6 * cells * setup.steps,
               model=f"~2 µs per cell and time step, {setup.steps} steps", hint="OpenFOAM needs about 2 kB per cell")
    lock_dir = Path(out_dir) if out_dir is not None else case.parent
    name = ".smcflow.lock" if out_dir is not None else f".{case.name}.smcflow.lock"
    click.get_current_context().with_resource(folder_lock(lock_dir, name))
    return case


def plot_force_gap(path: str | Path, gap: np.ndarray, force: np.ndarray, ref_gap: np.ndarray,
                   ref_force: np.ndarray, *, label: str = "smcSqueezeFoam",
                   ref_label: str = "Stefan's law", title: str = "") -> Path:
    """Force-vs-gap plot of a resolved run against its closed form, with the deviation."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gap, force = np.asarray(gap), np.asarray(force)
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(np.asarray(ref_gap) * 1e3, np.asarray(ref_force) / 1e3, "k-", lw=1.2, label=ref_label)
    ax.plot(gap * 1e3, force / 1e3, "o", ms=3.5, label=label)
    ax.set_ylabel("platen force [kN]")
    ax.set_yscale("log")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    if title:
        ax.set_title(title)
    ref_at = np.interp(gap, np.asarray(ref_gap)[::-1] if ref_gap[0] > ref_gap[-1] else ref_gap,
                       np.asarray(ref_force)[::-1] if ref_gap[0] > ref_gap[-1] else ref_force)
    ax2.plot(gap * 1e3, 100 * (force / ref_at - 1), "o-", ms=3)
    ax2.axhline(0, color="k", lw=0.8)
    ax2.set_xlabel("gap h [mm]")
    ax2.set_ylabel("deviation [%]")
    ax2.grid(True, alpha=0.3)
    ax2.invert_xaxis()
    return _save_figure(fig, path, dpi=120)


def plot_fields(path: str | Path, setup, case_dir: str | Path, times, names=("pSeg", "phiFibre"),
                labels=None) -> Path:
    """Maps of cell fields over the (r, z) half-section of the wedge at a few times.

    The wedge mesh of :mod:`smcflow.foam.squeeze` is structured: cell i + n_r k sits at radius
    (i + ½) R(t)/n_r and height (k + ½) h/n_z, with R(t) = R0 √(h0/h) for a spreading mesh.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from smcflow.foam.squeeze import read_internal_field

    nr, nz = setup.n_radial, setup.cells_gap
    times = list(times)
    labels = labels or {"pSeg": "p_seg", "phiFibre": "φ (bundle fraction)", "M": "M",
                        "tauHash": "τ# [Pa]", "epsHash": "ε#", "p": "p [Pa]"}
    fig, axes = plt.subplots(len(names), len(times), figsize=(3.2 * len(times), 1.6 * len(names) + 0.6),
                             squeeze=False)
    for j, t in enumerate(times):
        h = setup.h0 - setup.speed * t
        R = radius(h, setup.h0, setup.R0) if setup.spread else setup.domain_radius
        r_edges = np.linspace(0, R, nr + 1) * 1e3
        z_edges = np.linspace(0, h, nz + 1) * 1e3
        for i, name in enumerate(names):
            v = read_internal_field(case_dir, t, name)
            v = np.full(nr * nz, v[0]) if v.size == 1 else v
            ax = axes[i, j]
            vmax = 1.0 if name == "pSeg" else None
            m = ax.pcolormesh(r_edges, z_edges, v.reshape(nz, nr), shading="flat",
                              vmin=0.0 if name in ("pSeg", "phiFibre") else None, vmax=vmax)
            fig.colorbar(m, ax=ax, fraction=0.05, pad=0.02)
            ax.set_title(f"{labels.get(name, name)}, h = {h * 1e3:.2f} mm", fontsize=8)
            ax.set_aspect("auto")
            if j == 0:
                ax.set_ylabel("z [mm]")
            if i == len(names) - 1:
                ax.set_xlabel("r [mm]")
    return _save_figure(fig, path, dpi=110)


def _save_figure(fig, path, dpi) -> Path:
    """Lay out, write (creating the folder) and close a figure."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=dpi)
    plt.close(fig)
    return path


@dataclass(frozen=True)
class _ClosedForm:
    """Mechanism switches of an analytic run: the closed form has no fibre transport."""

    evolution: bool
    segregation: bool = False


@click.command("squeeze")
@click.option("--fidelity", type=click.Choice(["resolved", "analytic"]), default="resolved",
              show_default=True, help="resolved: OpenFOAM (smcSqueezeFoam); analytic: closed form.")
@quantity("--mu", kind="viscosity", default=None, help="Newtonian viscosity (without --material)")
@click.option("--material", "material", default=None,
              help="Material card TOML (or smcflow:NAME): visco-friction charge.")
@quantity("--h0", kind="gap", required=True, help="Initial gap")
@quantity("--h-end", "h_end", kind="gap", required=True, help="Final gap")
@quantity("--R0", "R0", kind="length", required=True, help="Charge radius at h0")
@quantity("--speed", kind="speed", required=True, help="Closing speed")
@click.option("--charge", type=click.Choice(["fill", "spread", "vof"]), default=None,
              help="fill: the charge fills the platens (R = R0); spread: the mesh spreads with "
                   "the charge, free front at its rim (R = R0 √(h0/h)); vof: charge disc inside "
                   "larger platens, front captured with VoF against air (qualitative: its "
                   "contact line lags). Default: fill for a Newtonian run, spread with --material.")
@quantity("--platen-radius", kind="length", default=None,
          help="Platen radius of a --charge vof run (default 1.15 R0 √(h0/h_end))")
@quantity("--density", kind="density", default=None, help="Charge density (default card or 1900 kg/m³)")
@click.option("--no-friction", is_flag=True, help="Switch the fibre-network friction off.")
@click.option("--no-evolution", is_flag=True, help="Freeze the mesostructure (C = 0).")
@click.option("--no-segregation/--segregation", "no_segregation", default=True, show_default=True,
              help="Segregation transport of the fibres with the flowing fraction 1 − p_seg. Off "
                   "by default: a card is calibrated under the no-segregation assumption (4.9), and "
                   "the closed-form comparison holds only without it.")
@click.option("--cells-gap", type=Count(2), default=20, show_default=True, help="Cells across the gap.")
@click.option("--cells-radial", type=Count(1), default=None, help="Cells along the radius.")
@click.option("--steps", type=Count(2), default=40, show_default=True,
              help="Time steps over the stroke (fixed Δt; VoF runs adapt Δt to the Courant number).")
@click.option("--parallel", type=Count(1), default=1, show_default=True, help="MPI ranks.")
@out_option("Results folder of a resolved run: the OpenFOAM case DIR/case and DIR/squeeze.json.")
@click.option("--case", "case_dir", type=OutputDir(), default=None,
              help="OpenFOAM case folder instead of DIR/case: a new or empty folder, or one an earlier "
                   "smcflow squeeze wrote (then replaced); a folder holding other files is refused.")
@json_option("Write gap_m, force_N, time_s and the reference curve to FILE (- for stdout).")
@click.option("--plot", "plot_out", type=OutputFile(suffixes=PLOT_SUFFIXES, replace=PLOT_SUFFIXES), default=None,
              help="Force-vs-gap plot (.png, .pdf, .svg).")
@click.option("--vtk/--no-vtk", default=False, show_default=True,
              help="Convert the written times to VTK (foamToVTK).")
@quiet_option("No progress bar.")
@allow_large_option()
def command(fidelity, mu, material, h0, h_end, R0, speed, charge, platen_radius, density,
            no_friction, no_evolution, no_segregation, cells_gap, cells_radial, steps, parallel,
            out_dir, case_dir, json_out, plot_out, vtk, quiet, allow_large):
    """Squeeze flow of a charge between a fixed and a moving platen (SI units)."""
    from smcflow.foam.squeeze import FrictionSetup, SqueezeSetup

    card = read_card(material) if material else None
    if card is None and mu is None:
        raise InputError("give --mu (Newtonian charge, Pa·s) or --material CARD.toml")
    if card is not None and mu is not None:
        card = card.replace(mu=mu)
    visc = float(card.mu) if card is not None else float(mu)
    charge = charge or ("spread" if card is not None else "fill")
    fill = charge == "fill"
    friction = None
    if card is not None and not no_friction and fidelity == "analytic":
        # the closed form needs no solver set-up and takes the card as it is (any sign of C)
        friction = _ClosedForm(evolution=not no_evolution)
    elif card is not None and not no_friction:
        friction = FrictionSetup.from_card(card, evolution=not no_evolution,
                                           segregation=not no_segregation)
    if friction is not None and fill:
        raise InputError("--charge fill: the visco-friction model needs a spreading charge; "
                         "use --charge spread (default with --material) or --no-friction")
    rho = density if density is not None else (float(card.density) if card is not None else 1900.0)
    if charge == "vof" and platen_radius is None:
        # 15 % beyond the spread radius of Eq. (4.7) at the final gap: the front never reaches the rim
        platen_radius = 1.15 * radius(h_end, h0, R0) if h_end > 0 and h0 > 0 else None
    setup = SqueezeSetup(mu=visc, h0=h0, h_end=h_end, R0=R0, speed=speed, density=rho,
                         platen_radius=platen_radius if charge == "vof" else None,
                         spread=charge == "spread", friction=friction,
                         cells_gap=cells_gap, cells_radial=cells_radial, steps=steps)
    ref_card = card if friction is not None else None
    evolution = friction.evolution if friction is not None else False
    # the closed forms assume a homogeneous charge (4.9): no comparison with segregation on
    reference_valid = not (friction is not None and friction.segregation)

    out: dict = {"fidelity": fidelity, "charge": charge,
                 "parameters": {"mu_Pa_s": visc, "h0_m": h0, "h_end_m": h_end, "R0_m": R0,
                                "speed_m_s": speed, "density_kg_m3": rho,
                                "material": material, "friction": friction is not None,
                                "evolution": bool(friction and friction.evolution),
                                "segregation": bool(friction and friction.segregation)}}
    if json_out is None and out_dir is not None:       # a results folder always gets the document
        json_out = Path(out_dir) / "squeeze.json"
    if fidelity == "analytic":
        gap = np.linspace(h0, h_end, 201)
        force = squeeze_force_at_gaps(gap, mu=visc, h0=h0, R0=R0, speed=speed, fill=fill,
                                      card=ref_card, evolution=evolution)
        out.update({"time_s": ((h0 - gap) / speed).tolist(), "gap_m": gap.tolist(),
                    "force_N": force.tolist()})
        ref_gap, ref_force = gap, force
        if not quiet:
            click.echo(f"analytic squeeze: force {force[0]:.6g} N at h0 = {h0:g} m, {force[-1]:.6g} N at "
                       f"h_end = {h_end:g} m", err=json_out == "-")
    else:
        from smcflow.foam.squeeze import run_squeeze, squeeze_diagnostics

        case_dir = _claim_case(out_dir, case_dir, setup, allow_large)
        try:
            res = run_squeeze(setup, case_dir, parallel=parallel, progress=not quiet)
        finally:
            if Path(case_dir).is_dir():   # the mark that lets a later run replace this case
                squeeze_case(case_dir).write_mark("written by smcflow squeeze\n")
        if not quiet:        # the solver's bar has ended: say what the silence that follows is
            steps = ["reference force"] + (["diagnostics"] if setup.free_surface or setup.spread or friction
                                           is not None else []) + (["foamToVTK"] if vtk else []) \
                + (["plots"] if plot_out else [])
            click.echo(f"post-processing ({', '.join(steps)}) …", err=True)
        ref = squeeze_force_at_gaps(res.gap, mu=visc, h0=h0, R0=R0, speed=speed, fill=fill,
                                    card=ref_card, evolution=evolution)
        dev = res.force / ref - 1.0
        R_of_h = R0 if fill else radius(res.gap, h0, R0)
        sel = (R_of_h / res.gap) >= 10
        out.update({"time_s": res.time.tolist(), "gap_m": res.gap.tolist(),
                    "force_N": res.force.tolist(),
                    "reference_force_N": ref.tolist() if reference_valid else None,
                    "reference": (None if not reference_valid else
                                  "Stefan's law (4.30)" if ref_card is None else "Eq. (4.12)"),
                    "relative_deviation": dev.tolist() if reference_valid else None,
                    "max_abs_deviation_R_over_h_ge_10": (float(np.max(np.abs(dev[sel])))
                                                         if sel.any() and reference_valid else None),
                    "case_dir": str(Path(case_dir).resolve()),
                    "case_foam": str((Path(case_dir) / "case.foam").resolve()),
                    "cells": setup.n_radial * setup.cells_gap, "parallel": parallel})
        if setup.free_surface or setup.spread or friction is not None:
            out["diagnostics"] = squeeze_diagnostics(setup, case_dir)
        if vtk:
            from smcflow.foam.results import foam_to_vtk
            vt = foam_to_vtk(case_dir)
            out["vtk"] = {str(k): str(v) for k, v in vt.items()} if isinstance(vt, dict) else str(vt)
        ref_gap = np.linspace(h0, h_end, 201)
        ref_force = squeeze_force_at_gaps(ref_gap, mu=visc, h0=h0, R0=R0, speed=speed, fill=fill,
                                          card=ref_card, evolution=evolution)
        msg = out["max_abs_deviation_R_over_h_ge_10"]
        line = f"resolved squeeze: {len(res.gap)} samples, final force {res.force[-1]:.6g} N; "
        if not reference_valid:
            line += ("no closed-form comparison: (4.12) holds for a homogeneous charge (4.9), "
                     "and segregation moves the fibres")
        elif msg is not None:
            line += f"max |F/F_ref - 1| for R/h >= 10: {100 * msg:.3f} %"
        click.echo(line, err=json_out == "-")
    if json_out:
        click.echo(f"wrote {write_json(out, json_out)}", err=json_out == "-")
    if plot_out:
        plot_force_gap(plot_out, np.asarray(out["gap_m"]), np.asarray(out["force_N"]), ref_gap,
                       ref_force, label="closed form" if fidelity == "analytic" else "smcSqueezeFoam",
                       ref_label=("Stefan's law" if ref_card is None else "Eq. (4.12)")
                       + ("" if reference_valid else " (homogeneous charge, not this run)"))
        click.echo(f"wrote {plot_out}")
        if fidelity == "resolved" and friction is not None:
            from smcflow.foam.squeeze import write_times
            wt = write_times(case_dir)
            pick = [wt[k] for k in sorted({0, len(wt) // 2, len(wt) - 1})]
            names = ("pSeg", "phiFibre") if friction.segregation else ("pSeg", "M")
            fp = plot_fields(Path(plot_out).with_name(Path(plot_out).stem + "_fields.png"), setup,
                             case_dir, pick, names)
            click.echo(f"wrote {fp}")
    return 0
