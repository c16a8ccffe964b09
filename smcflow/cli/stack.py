"""``smcflow stack``: generate a random planar stack and print its descriptors (thesis §2.4).

Sizes on the command line are in m (SI), angles in rad.
"""
from __future__ import annotations

import time

import click

from smcflow.cli._options import (PLOT_SUFFIXES, Count, OutputFile, allow_large_option, json_option, quantity,
                                  quiet_option, seed_option, write_json)
from smcflow.errors import InputError
from smcflow.job_size import check_size
from smcflow.quantities import check


def _parse_shape(spec: str) -> tuple[str, float | None]:
    kind, _, value = spec.partition(":")
    if kind == "straight" and not value:
        return kind, None
    if kind in ("curved", "folded", "tape", "disk") and value:
        return kind, check(f"--shape {kind}", value, "angle" if kind in ("curved", "folded") else "fibre")
    raise InputError(f"--shape: expected straight, curved:ANGLE, folded:ANGLE (rad), tape:WIDTH or "
                     f"disk:DIAMETER (m), got {spec!r}")


def _memory_estimate(n: int, length: float, size: float) -> float:
    """Bytes a stack needs, roughly: ~2 kB per bundle and ~200 B per expected crossing
    (:func:`smcflow.geometry.expected_crossings`)."""
    from smcflow.geometry import expected_crossings
    return 2e3 * n + 200.0 * expected_crossings(n, length, size)


def _seconds_estimate(n: int, length: float, size: float) -> float:
    """Seconds a stack takes on one core, roughly: ~20 µs per bundle and ~2.5 µs per crossing
    (measured: 20000 bundles, 3.2·10⁷ crossings in 69 s on a loaded 2-core machine)."""
    from smcflow.geometry import expected_crossings
    return 2e-5 * n + 2.5e-6 * expected_crossings(n, length, size)


def _jsonable(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if v is None or isinstance(v, (str, bool)):
            out[k] = v
        elif isinstance(v, int) or (hasattr(v, "dtype") and v.dtype.kind in "iu"):
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


@click.command("stack")
@click.option("--n", "n", type=Count(1), default=600, show_default=True, help="Number of bundles (objects); 1e4 is read as 10000.")
@quantity("--length", kind="fibre", default=25e-3, show_default=True, help="Bundle length")
@quantity("--width", kind="fibre", default=1e-3, show_default=True, help="Bundle width")
@quantity("--thickness", kind="fibre", default=0.1e-3, show_default=True, help="Bundle thickness")
@quantity("--size", kind="length", default=50e-3, show_default=True, help="Side of the periodic square")
@seed_option()
@quantity("--gamma", kind="angle", low=0.0, high=1.5708, default=None,
          help="Orientations uniform on [-GAMMA, GAMMA], GAMMA from 0 to pi/2 (default: isotropic)")
@click.option("--shape", default="straight", show_default=True,
              help="straight | curved:ANGLE | folded:ANGLE (rad) | tape:WIDTH | disk:DIAMETER (m).")
@click.option("--vtk", "vtk", type=OutputFile(suffixes=(".vtu", ".vtp"), replace=(".vtu", ".vtp")), default=None,
              help="Write the 3D reconstruction (.vtu or .vtp).")
@click.option("--plot", type=OutputFile(suffixes=PLOT_SUFFIXES, replace=PLOT_SUFFIXES), default=None,
              help="Write the N(z) profile plot (.png, .pdf, .svg).")
@json_option("Write the descriptors as one JSON object to FILE (- for stdout).")
@quiet_option("No summary lines.")
@allow_large_option()
def command(n, length, width, thickness, size, seed, gamma, shape, vtk, plot, json_out, quiet, allow_large):
    """Generate a random planar fibre-bundle stack and its descriptors."""
    import numpy as np

    from smcflow import mesostructure as ms

    kind, value = _parse_shape(shape)
    from smcflow.geometry import expected_crossings

    crossings = expected_crossings(n, length, size)
    check_size(f"a stack of {n} bundles (~{crossings:.3g} crossings)", _memory_estimate(n, length, size), allow_large,
               seconds=_seconds_estimate(n, length, size), model="~20 µs per bundle and ~2.5 µs per crossing",
               hint="the crossings grow as n² (l/size)²")
    t0 = time.perf_counter()
    if kind == "straight":
        st = ms.generate_stack(n, length, width, thickness, size, seed=seed, gamma=gamma)
    elif kind in ("curved", "folded"):
        st = ms.generate_polyline_stack(n, length, width, thickness, size, angle=value,
                                        kind="arc" if kind == "curved" else "folded", seed=seed, gamma=gamma)
    elif kind == "tape":
        st = ms.generate_tape_stack(n, length, value, thickness, size, seed=seed, gamma=gamma)
    else:
        if gamma is not None:
            raise InputError("--gamma: disks have no orientation; drop --gamma with --shape disk:D")
        st = ms.generate_disk_stack(n, value, thickness, size, seed=seed)
    d = dict(st.descriptors)
    d.update(n=st.n, shape=kind, seconds=time.perf_counter() - t0)
    if vtk:
        ms.write_vtk(st, vtk)
        d["vtk"] = str(vtk)
    if plot:
        ms.plot_layer_profile(st, plot)
        d["plot"] = str(plot)
    d = _jsonable(d)
    if json_out is not None:
        write_json(d, json_out)
    if not quiet and json_out != "-":
        theory = d.get("phi_bulky_theory")
        click.echo(f"{d['n']} {kind} objects on {size * 1e3:g} mm: {d['crossings']} crossings, {d['layers']} layers")
        click.echo(f"phi* = {d['phi_bulky']:.4f} (stack height), core {d['phi_bulky_core'] if d['phi_bulky_core'] is None else round(d['phi_bulky_core'], 4)}, "
                   f"theory {theory if theory is None else round(theory, 4)}; alpha = {d['alpha']:.4f} "
                   f"(theory {d.get('alpha_theory', np.nan):.4f}); {d['seconds']:.2f} s")
