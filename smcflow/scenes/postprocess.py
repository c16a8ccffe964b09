"""Post-processing of a solved scene: plots and fields from a results folder.

Everything here reads what the run left in the folder (``force.csv``, ``level.json``, the VTK
files), so a finished run can be post-processed again without re-running it. Plots: force vs
gap, fill pattern (front over time), p_seg and φ maps at the last write (the fields
``pSeg``, ``phi`` and ``alpha.charge`` written by the solvers, Eq. (5.2)).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.scenes._level import LevelResult

__all__ = ["write_plots", "field_maps"]


def _mpl():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_plots(out: Path, res: LevelResult, scene, level: str) -> list[Path]:
    """Write ``plots/force_gap.png``, ``fill_pattern.png``, ``pseg_map.png``, ``phi_map.png``.

    Parameters
    ----------
    out : Path
        Results folder.
    res : LevelResult
        The run's results as read back from the folder.
    scene : Scene
        The scene (for the outlines).
    level : str
        Fidelity level used.

    Returns
    -------
    list of Path
        The files written.
    """
    plt = _mpl()
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    files = []

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(res.gap * 1e3, res.force * 1e-3, lw=1.5, label=level)
    ax.set_xlabel("gap h (mm)")
    ax.set_ylabel("platen force F (kN)")
    ax.invert_xaxis()
    ax.grid(alpha=0.3)
    ax.set_title(f"{scene.name}: force vs gap ({level})")
    ax.legend()
    fig.tight_layout()
    files.append(pdir / "force_gap.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    maps = field_maps(res)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    _outline(ax, scene.mould.outline.vertices, "k-", "mould")
    for c in scene.charges:
        _outline(ax, c.outline.vertices, "k--", None)
    if maps is not None and "alpha.charge" in maps["fields"]:
        _tri(ax, maps, "alpha.charge", "fill fraction (last write)", plt, vmin=0, vmax=1)
    elif res.front is not None and scene.is_radial_squeeze:
        o = scene.charges[0].shape.center
        k = np.unique(np.linspace(0, len(res.front) - 1, 8).astype(int))
        th = np.linspace(0, 2 * np.pi, 200)
        for i in k:
            ax.plot(o[0] + res.front[i] * np.cos(th), o[1] + res.front[i] * np.sin(th), lw=1,
                    label=f"h = {res.gap[i] * 1e3:.2f} mm")
        ax.legend(fontsize=7, loc="upper right")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{scene.name}: fill pattern")
    fig.tight_layout()
    files.append(pdir / "fill_pattern.png")
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    for name, label, fname in (("pSeg", "p_seg = (M+1) exp(-M)", "pseg_map.png"), ("phi", "bundle fraction phi", "phi_map.png")):
        fig, ax = plt.subplots(figsize=(6, 4.5))
        if maps is not None and name in maps["fields"]:
            _tri(ax, maps, name, label, plt)
            ax.set_aspect("equal")
        else:
            ax.text(0.5, 0.5, f"no {name} field written", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(f"{scene.name}: {label} (last write)")
        fig.tight_layout()
        files.append(pdir / fname)
        fig.savefig(files[-1], dpi=110)
        plt.close(fig)
    return files


def _outline(ax, pts, style, label):
    pts = np.vstack([pts, pts[:1]])
    ax.plot(pts[:, 0], pts[:, 1], style, lw=1, label=label)


def _tri(ax, maps, name, label, plt, vmin=None, vmax=None):
    x, y, v = maps["x"], maps["y"], maps["fields"][name]
    v = np.asarray(v, float)
    if v.ndim > 1:
        v = np.linalg.norm(v, axis=1)
    sc = ax.scatter(x, y, c=v, s=max(2.0, 4000.0 / max(len(x), 1)), marker="s", vmin=vmin, vmax=vmax,
                    cmap="viridis", linewidths=0)
    plt.colorbar(sc, ax=ax, label=label)


def field_maps(res: LevelResult) -> dict | None:
    """Fields of the last VTK file as points in the plane (x, y, value per field); None if none.

    For a 3D or wedge mesh the two widest coordinate directions are used.
    """
    vtks = [p for p in res.fields if Path(p).suffix in (".vtu", ".vtk") and Path(p).is_file()]
    if not vtks:
        return None
    import meshio

    m = meshio.read(vtks[-1])
    pts = np.asarray(m.points, float)
    span = pts.max(axis=0) - pts.min(axis=0)
    ax = np.argsort(span)[::-1][:2]
    ax.sort()
    fields = {}
    if m.cell_data:
        centres = []
        for block in m.cells:
            centres.append(pts[block.data].mean(axis=1))
        xy = np.concatenate(centres)[:, ax]
        for k, blocks in m.cell_data.items():
            fields[k] = np.concatenate([np.asarray(b) for b in blocks])
    else:
        xy = pts[:, ax]
    for k, v in m.point_data.items():
        if k not in fields and len(v) == len(pts) and not m.cell_data:
            fields[k] = np.asarray(v)
    return {"x": xy[:, 0], "y": xy[:, 1], "fields": fields, "file": str(vtks[-1])}
