"""``smcflow stack``: generate a random planar stack and print its descriptors (thesis §2.4).

Sizes on the command line are in m (SI), angles in rad.
"""
from __future__ import annotations

import json
import time

import click

from smcflow.errors import InputError


def _parse_shape(spec: str) -> tuple[str, float | None]:
    kind, _, value = spec.partition(":")
    if kind == "straight" and not value:
        return kind, None
    if kind in ("curved", "folded", "tape", "disk") and value:
        try:
            return kind, float(value)
        except ValueError:
            pass
    raise InputError(f"--shape: expected straight, curved:ANGLE, folded:ANGLE (rad), tape:WIDTH or "
                     f"disk:DIAMETER (m), got {spec!r}")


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
@click.option("--n", "n", type=int, default=600, show_default=True, help="Number of bundles (objects).")
@click.option("--length", type=float, default=25e-3, show_default=True, help="Bundle length, m.")
@click.option("--width", type=float, default=1e-3, show_default=True, help="Bundle width, m.")
@click.option("--thickness", type=float, default=0.1e-3, show_default=True, help="Bundle thickness, m.")
@click.option("--size", type=float, default=50e-3, show_default=True, help="Side of the periodic square, m.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random generator.")
@click.option("--gamma", type=float, default=None, help="Orientations uniform on [-GAMMA, GAMMA], rad (default: isotropic).")
@click.option("--shape", default="straight", show_default=True,
              help="straight | curved:ANGLE | folded:ANGLE (rad) | tape:WIDTH | disk:DIAMETER (m).")
@click.option("--vtk", "vtk", type=click.Path(dir_okay=False), default=None, help="Write the 3D reconstruction (.vtu or .vtp).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, help="Write the N(z) profile plot (.png).")
@click.option("--json", "as_json", is_flag=True, help="Print the descriptors as one JSON object.")
def command(n, length, width, thickness, size, seed, gamma, shape, vtk, plot, as_json):
    """Generate a random planar fibre-bundle stack and its descriptors."""
    import numpy as np

    from smcflow import mesostructure as ms

    t0 = time.perf_counter()
    kind, value = _parse_shape(shape)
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
    if as_json:
        click.echo(json.dumps(d))
    else:
        theory = d.get("phi_bulky_theory")
        click.echo(f"{d['n']} {kind} objects on {size * 1e3:g} mm: {d['crossings']} crossings, {d['layers']} layers")
        click.echo(f"phi* = {d['phi_bulky']:.4f} (stack height), core {d['phi_bulky_core'] if d['phi_bulky_core'] is None else round(d['phi_bulky_core'], 4)}, "
                   f"theory {theory if theory is None else round(theory, 4)}; alpha = {d['alpha']:.4f} "
                   f"(theory {d.get('alpha_theory', np.nan):.4f}); {d['seconds']:.2f} s")
