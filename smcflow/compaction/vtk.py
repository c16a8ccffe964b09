"""VTK export of a compacted stack with its contact forces, for ParaView (meshio).

Each bundle is a chain of line cells, one per beam element (two consecutive nodes), at the
altitude of its neutral fibre
z = layer·e + e/2 + V (bundles are drawn unwrapped: a bundle crossing the periodic border runs
past it). Point data: ``deflection`` (m), ``bundle``; cell data: ``bundle``, ``width``,
``thickness``. Loaded bundle-on-bundle contacts are written as vertex cells at the contact
point (midway between the two fibres) with the cell data ``contact_force`` (N); other cells carry
0 there. Coordinates in m. The file carries smcflow's mark (:func:`smcflow.ownership.write_marked_vtk`):
a later call replaces it, never a file that smcflow did not write.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.compaction.mesh import CONTACT
from smcflow.compaction.solver import CompactionState
from smcflow.errors import InputError
from smcflow.mesostructure.stack import Stack
from smcflow.ownership import write_marked_vtk

__all__ = ["write_vtk", "stack_points"]


def stack_points(stack: Stack, state: CompactionState) -> np.ndarray:
    """3-D coordinates of every mesh node in the given state, m (nn, 3)."""
    mesh = state.mesh
    b = mesh.node_bundle
    e = float(np.max(stack.thickness))
    c, s_ = np.cos(stack.theta), np.sin(stack.theta)
    x0 = stack.x - 0.5 * stack.length * c
    y0 = stack.y - 0.5 * stack.length * s_
    pts = np.empty((mesh.n_nodes, 3))
    pts[:, 0] = x0[b] + mesh.node_s * c[b]
    pts[:, 1] = y0[b] + mesh.node_s * s_[b]
    pts[:, 2] = stack.layer[b] * e + 0.5 * stack.thickness[b] + state.deflection
    return pts


def write_vtk(path, stack: Stack, state: CompactionState) -> Path:
    """Write the compacted stack and its contact forces to a ``.vtu`` file.

    Parameters
    ----------
    path : str or Path
        Output file; must end with ``.vtu`` (or ``.vtk``). Its folders are created; an existing file
        is replaced only if smcflow wrote it.
    stack : Stack
    state : CompactionState
        e.g. ``result.final``.

    Raises
    ------
    InputError
        Another suffix, or ``path`` is a file that smcflow did not write.
    """
    import meshio
    path = Path(path)
    if path.suffix.lower() not in (".vtu", ".vtk"):
        raise InputError(f"vtk: expected a .vtu or .vtk file name, got {path.name!r}")
    mesh = state.mesh
    pts = stack_points(stack, state)
    nb = mesh.n_bundles
    start = mesh.bundle_start
    lines = np.concatenate([np.c_[np.arange(start[k], start[k + 1] - 1), np.arange(start[k] + 1, start[k + 1])]
                            for k in range(nb) if start[k + 1] - start[k] > 1])
    line_bundle = mesh.node_bundle[lines[:, 0]]
    sel = (mesh.con_kind == CONTACT) & (state.force > 0)
    q, p = mesh.con_node[sel, 0], mesh.con_node[sel, 1]
    cpts = 0.5 * (pts[q] + pts[p])
    allpts = np.vstack([pts, cpts])
    verts = (mesh.n_nodes + np.arange(cpts.shape[0])).reshape(-1, 1)
    cells = [("line", lines), ("vertex", verts)]
    zeros_l = np.zeros(lines.shape[0])
    cell_data = {
        "bundle": [line_bundle.astype(np.int32), -np.ones(verts.shape[0], np.int32)],
        "width": [stack.width[line_bundle], np.zeros(verts.shape[0])],
        "thickness": [stack.thickness[line_bundle], np.zeros(verts.shape[0])],
        "contact_force": [zeros_l, state.force[sel]],
    }
    point_data = {"deflection": np.r_[state.deflection, np.zeros(cpts.shape[0])],
                  "bundle": np.r_[mesh.node_bundle, -np.ones(cpts.shape[0], np.int64)].astype(np.int32)}
    grid = meshio.Mesh(allpts, cells, point_data=point_data, cell_data=cell_data)
    # legacy files in the 4.2 layout, which every VTK reader opens (VTK 9 refuses 5.1's int32 offsets)
    kw = {} if path.suffix.lower() == ".vtu" else dict(file_format="vtk42")
    return write_marked_vtk(path, lambda tmp: grid.write(tmp, **kw))
