"""3D reconstruction of a stack and export to VTK for ParaView (thesis §2.4.2, Figs 2.16–2.20).

Each bundle becomes a closed surface swept along its centre line at its layer height: an
elliptical cross-section of semi-axes w/2 and e/2 for fibre bundles (Fig. 2.16), a rectangle
w × e for tapes, a flat prism of the disk polygon for disks. The centre of the section of
bundle k is at z = (layer[k] + 1/2) e. Coordinates in m (unwrapped: bundles that cross the
periodic boundary stick out of [0, size)², as in Fig. 2.17). Cell data ``layer`` and
``bundle`` colour the mesh by layer or by bundle.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from smcflow.errors import InputError
from smcflow.mesostructure.stack import Stack
from smcflow.ownership import write_marked_vtk

__all__ = ["reconstruct", "write_vtk"]


def _centre_lines(stack: Stack) -> np.ndarray:
    """Centre-line vertices (n, k, 2) of every object, m."""
    if stack.shape == "curved":
        return np.asarray(stack.extra["vertices"])
    u = np.column_stack([np.cos(stack.theta), np.sin(stack.theta)])
    c = np.column_stack([stack.x, stack.y])
    h = 0.5 * stack.length[:, None]
    return np.stack([c - h * u, c + h * u], axis=1)


def _section(stack: Stack, sides: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit cross-section (lateral, vertical) coordinates, before scaling by (w/2, e/2)."""
    if stack.shape == "tape":
        return np.array([-1.0, 1.0, 1.0, -1.0]), np.array([-1.0, -1.0, 1.0, 1.0])
    a = 2 * np.pi * np.arange(sides) / sides
    return np.cos(a), np.sin(a)


def reconstruct(stack: Stack, *, sides: int = 12):
    """Surface mesh of the stack (pyvista.PolyData), one closed tube or prism per object.

    Parameters
    ----------
    stack : Stack
    sides : int
        Vertices of the elliptical section (>= 3), or of the disk polygon.

    Returns
    -------
    pyvista.PolyData
        Cell data ``layer`` and ``bundle`` (index), point data ``z`` (m).
    """
    import pyvista as pv

    if sides < 3:
        raise InputError(f"sides: expected at least 3 vertices per section, got {sides}")
    n = stack.n
    e = stack.thickness
    zc = (stack.layer + 0.5) * e
    if stack.shape == "disk":
        a = 2 * np.pi * np.arange(sides) / sides
        R = 0.5 * stack.length
        ring = np.stack([stack.x[:, None] + R[:, None] * np.cos(a), stack.y[:, None] + R[:, None] * np.sin(a)], -1)
        lo = np.concatenate([ring, (zc - e / 2)[:, None, None] * np.ones((1, sides, 1))], -1)
        hi = np.concatenate([ring, (zc + e / 2)[:, None, None] * np.ones((1, sides, 1))], -1)
        pts = np.stack([lo, hi], axis=1)  # (n, 2, sides, 3)
        nseg, m = 1, sides
        caps = True
    else:
        line = _centre_lines(stack)  # (n, k, 2)
        k = line.shape[1]
        d = np.gradient(line, axis=1) if k > 2 else np.repeat((line[:, 1] - line[:, 0])[:, None], 2, axis=1)
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        lat = np.stack([-d[..., 1], d[..., 0]], -1)  # in-plane normal
        cu, cv = _section(stack, sides)
        m = cu.size
        hw = 0.5 * stack.width[:, None, None, None]
        he = 0.5 * e[:, None, None, None]
        xy = line[:, :, None, :] + hw * cu[None, None, :, None] * lat[:, :, None, :]
        z = zc[:, None, None, None] + he * cv[None, None, :, None] * np.ones_like(xy[..., :1])
        pts = np.concatenate([xy, z], -1)  # (n, k, m, 3)
        nseg = k - 1
        caps = True
    kk = pts.shape[1]
    P = pts.reshape(-1, 3)
    base = (np.arange(n) * kk * m)[:, None, None]
    s = np.arange(nseg)[None, :, None]
    j = np.arange(m)[None, None, :]
    a0 = base + s * m + j
    a1 = base + s * m + (j + 1) % m
    quads = np.stack([a0, a1, a1 + m, a0 + m], -1).reshape(-1, 4)
    faces = [np.column_stack([np.full(len(quads), 4), quads]).ravel()]
    cell_bundle = [np.repeat(np.arange(n), nseg * m)]
    if caps:
        first = (np.arange(n) * kk * m)[:, None] + np.arange(m)[None, ::-1]
        last = (np.arange(n) * kk * m + (kk - 1) * m)[:, None] + np.arange(m)[None, :]
        for cap in (first, last):
            faces.append(np.column_stack([np.full(n, m), cap]).ravel())
            cell_bundle.append(np.arange(n))
    mesh = pv.PolyData(P, np.concatenate(faces))
    bundle = np.concatenate(cell_bundle)
    mesh.cell_data["bundle"] = bundle
    mesh.cell_data["layer"] = stack.layer[bundle]
    mesh.point_data["z"] = P[:, 2]
    return mesh


def write_vtk(stack: Stack, path: str | Path, *, sides: int = 12) -> Path:
    """Write the 3D reconstruction to ``.vtp`` (PolyData) or ``.vtu`` (UnstructuredGrid).

    Open in ParaView and colour by ``layer`` or ``bundle``. The folders of ``path`` are created; the
    file carries smcflow's mark (:func:`smcflow.ownership.write_marked_vtk`), so that a later call
    replaces it, never a file that smcflow did not write.

    Raises
    ------
    InputError
        If the suffix is neither ``.vtp`` nor ``.vtu``, or ``path`` is a file smcflow did not write.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".vtp", ".vtu"):
        raise InputError(f"path: expected a .vtp or .vtu file name, got {str(path)!r}")
    mesh = reconstruct(stack, sides=sides)
    grid = mesh if suffix == ".vtp" else mesh.cast_to_unstructured_grid()
    return write_marked_vtk(path, lambda tmp: grid.save(str(tmp)))
