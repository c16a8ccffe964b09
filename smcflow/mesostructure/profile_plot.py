"""Through-thickness profile plot N(z) of one or several stacks (thesis Figs 2.21–2.24).

Grey: each realization; blue: their mean ± one standard deviation; black: the bulky-stack
prediction, a rectangle of height N(z) = N e_b / h* and length h* (Eq. (2.34)), with
φ* from Eq. (2.18). z in mm on the plot (converted here, at the I/O boundary).
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from smcflow.errors import InputError
from smcflow.geometry.volume_fraction import bulky_thickness, bundles_per_layer
from smcflow.mesostructure.descriptors import layer_profile, projected_area
from smcflow.mesostructure.stack import Stack
from smcflow.ownership import save_figure

__all__ = ["plot_layer_profile"]


def plot_layer_profile(stacks: Stack | Sequence[Stack], path: str | Path | None = None, *, ax=None,
                       phi_theory: float | None = None, title: str | None = None):
    """Plot N(z) for realizations of the same stack; optionally save to ``path`` (png/pdf/svg).

    Parameters
    ----------
    stacks : Stack or sequence of Stack
        Realizations with the same N, sizes and domain.
    path : str or Path, optional
        Where to save the figure.
    ax : matplotlib Axes, optional
        Draw into it instead of a new figure.
    phi_theory : float, optional
        φ* for the prediction; default ``descriptors["phi_bulky_theory"]`` of the first stack.

    Returns
    -------
    matplotlib Axes
    """
    from matplotlib.figure import Figure  # no pyplot: leaves the user's backend alone

    if isinstance(stacks, Stack):
        stacks = [stacks]
    if len(stacks) == 0:
        raise InputError("stacks: expected at least one stack to plot")
    if ax is None:
        ax = Figure(figsize=(6, 3.5)).subplots()
    e = float(stacks[0].thickness.max())
    profiles = [layer_profile(s) for s in stacks]
    H = max(p.size for p in profiles)
    P = np.zeros((len(profiles), H))
    for k, p in enumerate(profiles):
        P[k, :p.size] = p
    z = (np.arange(H) + 0.5) * e * 1e3
    for p in P:
        ax.plot(z, p, color="0.75", lw=0.6)
    mean, std = P.mean(0), P.std(0)
    ax.plot(z, mean, color="C0", lw=1.5, label="mean")
    ax.fill_between(z, mean - std, mean + std, color="C0", alpha=0.25, lw=0)
    s0 = stacks[0]
    phi = phi_theory if phi_theory is not None else s0.descriptors.get("phi_bulky_theory")
    if phi:
        v = float(np.mean(projected_area(s0) * s0.thickness))
        h = bulky_thickness(s0.n, v, s0.size, phi)
        nz = bundles_per_layer(s0.n, e, h)
        ax.plot([0, h * 1e3, h * 1e3], [nz, nz, 0], color="k", lw=1.2, label="bulky stack, Eq. (2.34)")
    ax.set_xlabel("z (mm)")
    ax.set_ylabel("bundles per layer N(z)")
    ax.set_title(title or f"N = {s0.n}, L = {s0.size * 1e3:g} mm, {len(stacks)} realization(s)")
    ax.legend(loc="upper right", fontsize=8)
    if path is not None:
        ax.figure.tight_layout()
        save_figure(ax.figure, path, dpi=120)
    return ax
