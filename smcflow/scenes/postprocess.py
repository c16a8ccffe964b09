"""Post-processing of a solved scene: plots and fields from a results folder.

Everything here reads what the run left in the folder (``force.csv``, ``level.json``, the VTK
files), so a finished run can be post-processed again without re-running it. Plots: force vs
gap, fill pattern (front over time), p_seg and φ maps at three instants (the fields
``pSeg``, ``phi`` and ``alpha.charge`` written by the solvers, Eq. (5.2)).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.ownership import save_figure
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
    save_figure(fig, files[-1], dpi=110)
    plt.close(fig)

    maps = field_maps(res)
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    planar = maps is None or maps["planar"]
    if planar:
        _outline(ax, scene.mould.outline.vertices, "k-", "mould")
        for c in scene.charges:
            _outline(ax, c.outline.vertices, "k--", None)
    frames = [f for f in (field_maps(res, k) for k in range(len(_vtks(res)))) if f is not None] if maps else []
    frames = [f for f in frames if "alpha.charge" in f["fields"]]
    if len(frames) > 1 or (frames and not scene.is_radial_squeeze):
        cmap = plt.get_cmap("viridis")
        for k, f in enumerate(frames):
            a = np.clip(np.asarray(f["fields"]["alpha.charge"], float), 0, 1)
            col = cmap(k / max(len(frames) - 1, 1))
            if a.min() < 0.5 < a.max():
                ax.tricontour(f["x"], f["y"], a, levels=[0.5], colors=[col], linewidths=1)
            ax.plot([], [], color=col, label=f"write {k}")
        ax.legend(fontsize=7, loc="upper right")
        ax.set_title(f"{scene.name}: fill pattern (front, fill = 1/2, at each write)")
    elif res.front is not None and scene.is_radial_squeeze:
        o = scene.charges[0].shape.center
        k = np.unique(np.linspace(0, len(res.front) - 1, 8).astype(int))
        th = np.linspace(0, 2 * np.pi, 200)
        for i in k:
            ax.plot(o[0] + res.front[i] * np.cos(th), o[1] + res.front[i] * np.sin(th), lw=1,
                    label=f"h = {res.gap[i] * 1e3:.2f} mm")
        ax.legend(fontsize=7, loc="upper right")
        ax.set_title(f"{scene.name}: fill pattern (front radius)")
    if planar:
        ax.set_aspect("equal")
    ax.set_xlabel(maps["axes"][0] if maps else "x (m)")
    ax.set_ylabel(maps["axes"][1] if maps else "y (m)")
    fig.tight_layout()
    files.append(pdir / "fill_pattern.png")
    save_figure(fig, files[-1], dpi=110)
    plt.close(fig)

    # p_seg and φ at three instants of the stroke (a third, two thirds, the end): the regime
    # can change during the stroke (ε# may evolve to 0, leaving a suspension at the end)
    n_vtk = len(_vtks(res))
    picks = sorted({max(n_vtk // 3, 0), max(2 * n_vtk // 3, 0), n_vtk - 1}) if n_vtk else []
    snaps = [(i, field_maps(res, i)) for i in picks]
    for name, label, fname, lims in (("pSeg", "p_seg = (M+1) exp(-M)", "pseg_map.png", (0.0, 1.0)),
                                     ("phi", "bundle fraction phi", "phi_map.png", (None, None))):
        shown = [(i, mp) for i, mp in snaps if mp is not None and name in mp["fields"]]
        fig, axes = plt.subplots(1, max(len(shown), 1), figsize=(5.2 * max(len(shown), 1), 4.6), squeeze=False)
        if not shown:
            axes[0, 0].text(0.5, 0.5, f"no {name} field written", ha="center", va="center",
                            transform=axes[0, 0].transAxes)
        for ax, (i, mp) in zip(axes[0], shown):
            _tri(ax, mp, name, label, plt, *lims)
            if mp["planar"]:
                ax.set_aspect("equal")
            ax.set_xlabel(mp["axes"][0])
            ax.set_ylabel(mp["axes"][1])
            ax.set_title(_panel_title(res, Path(mp["file"])), fontsize=9)
        fig.suptitle(f"{scene.name}: {label} in the charge")
        fig.tight_layout()
        files.append(pdir / fname)
        save_figure(fig, files[-1], dpi=110)
        plt.close(fig)
    return files


def _outline(ax, pts, style, label):
    pts = np.vstack([pts, pts[:1]])
    ax.plot(pts[:, 0], pts[:, 1], style, lw=1, label=label)


def _tri(ax, maps, name, label, plt, vmin=None, vmax=None):
    """Cell-centre values on a Delaunay triangulation, blanked outside the charge (fill < 1/2)."""
    import matplotlib.tri as mtri

    x, y, v = maps["x"], maps["y"], np.asarray(maps["fields"][name], float)
    if v.ndim > 1:
        v = np.linalg.norm(v, axis=1)
    v = np.where(np.isfinite(v), v, np.nan)
    fill = maps["fields"].get("alpha.charge")
    try:
        tri = mtri.Triangulation(x, y)
    except (RuntimeError, ValueError):      # degenerate point set: plain markers instead
        sc = ax.scatter(x, y, c=v, s=6, cmap="viridis", vmin=vmin, vmax=vmax)
        plt.colorbar(sc, ax=ax, label=label)
        return
    if fill is not None:
        f = np.asarray(fill, float)
        tri.set_mask(f[tri.triangles].mean(axis=1) < 0.5)
    vv = np.nan_to_num(v, nan=np.nanmin(v) if np.isfinite(v).any() else 0.0)
    im = ax.tripcolor(tri, vv, shading="gouraud", vmin=vmin, vmax=vmax, cmap="viridis")
    plt.colorbar(im, ax=ax, label=label)


def _panel_title(res: LevelResult, vtu: Path) -> str:
    """A field panel's title: its time and the gap then ("t = 12.5 s, h = 3.2 mm"), from the time
    foamToVTK wrote in the file and the run's gap history."""
    from smcflow.foam.results import vtk_times

    try:
        times = {p.resolve(): t for t, p in vtk_times(vtu.parents[2], vtu.parents[1].name).items()}
    except (OSError, IndexError):
        times = {}
    t = times.get(vtu.resolve())
    if t is None:
        return f"VTK {vtu.parent.name}"
    if len(res.t) and len(res.gap):
        h = float(np.interp(t, np.asarray(res.t, float), np.asarray(res.gap, float)))
        return f"t = {t:.3g} s, h = {h * 1e3:.3g} mm"
    return f"t = {t:.3g} s"


def _vtks(res: LevelResult) -> list[Path]:
    return [Path(p) for p in res.fields if Path(p).suffix in (".vtu", ".vtk") and Path(p).is_file()]


def field_maps(res: LevelResult, index: int = -1) -> dict | None:
    """Fields of one VTK file of a run (default the last) as points in a plane: ``x``, ``y``
    (cell centres, or points when only point data exist), ``fields`` (name → values), the axis
    labels and whether the plane is the mould plane; None when the run wrote no VTK.

    For a 3D or wedge mesh the two widest coordinate directions are used (r–z for a wedge).
    """
    vtks = _vtks(res)
    if not vtks:
        return None
    import meshio

    m = meshio.read(vtks[index])
    pts = np.asarray(m.points, float)
    span = pts.max(axis=0) - pts.min(axis=0)
    ax = np.sort(np.argsort(span)[::-1][:2])
    # a thin wedge about the z axis: every point within a few degrees of the x–z plane, x ≥ 0
    tol = 1e-9 * max(span.max(), 1e-300)
    wedge = bool(span[2] > 0 and np.all(pts[:, 0] >= -tol)
                 and np.all(np.abs(pts[:, 1]) <= 0.1 * pts[:, 0] + tol))
    if wedge and tuple(ax) == (0, 1):
        # an axisymmetric wedge about z: map in the r–z plane (r = √(x² + y²))
        pts = np.column_stack([np.hypot(pts[:, 0], pts[:, 1]), np.zeros(len(pts)), pts[:, 2]])
        ax = np.array([0, 2])
    fields = {}
    if m.cell_data:
        xyz = np.concatenate([pts[block.data].mean(axis=1) for block in m.cells])
        for k, blocks in m.cell_data.items():
            fields[k] = np.concatenate([np.asarray(b) for b in blocks])
    else:
        xyz = pts
        for k, v in m.point_data.items():
            if len(v) == len(pts):
                fields[k] = np.asarray(v)
    xy = xyz[:, ax]
    # both solvers write one set of names (docs/fields.md); the maps call the bundle fraction phi
    for alias, name in (("phiFibre", "phi"),):
        if alias in fields and name not in fields:
            fields[name] = fields[alias]
    names = "rxz" if tuple(ax) == (0, 2) and wedge else "xyz"
    planar = tuple(ax) == (0, 1)
    return {"x": xy[:, 0], "y": xy[:, 1], "fields": fields, "file": str(vtks[index]), "planar": planar,
            "axes": (f"{names[ax[0]]} (m)", f"{names[ax[1]]} (m)") if names == "xyz" else ("r (m)", "z (m)")}
