"""One-cell-thick Cartesian mesh of a mould plane.

The cells are the squares of side ``dx`` of the outline's bounding box whose centre lies inside
the outline (a staircase of the outline, area error ~ perimeter·dx/2 at worst, and 0 for outlines
whose edges lie on grid lines), numbered row by row in the order OpenFOAM's cells get
(:attr:`PlaneMesh.cell_index`). The mesh has a thickness ``depth`` along z; its OpenFOAM polyMesh
is written by :func:`smcflow.foam.polymesh.write_polymesh`. SI units.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.errors import InputError
from smcflow.quantities import check
from smcflow.plane.outline import Outline, contains

__all__ = ["PlaneMesh", "plane_mesh"]


@dataclass(frozen=True)
class PlaneMesh:
    """Cartesian cells of the mould plane kept inside an outline.

    Attributes
    ----------
    x0, y0 : float
        Lower-left corner of the grid, m.
    dx : float
        Cell side, m.
    nx, ny : int
        Grid size of the bounding box.
    mask : ndarray (ny, nx) of bool
        Cells kept (centre inside the outline).
    depth : float
        Mesh thickness along z, m (arbitrary: the solver divides it out).
    """

    x0: float
    y0: float
    dx: float
    nx: int
    ny: int
    mask: np.ndarray
    depth: float

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return int(self.mask.sum())

    @property
    def cell_index(self) -> np.ndarray:
        """(ny, nx) array: OpenFOAM cell label of each grid cell, −1 outside."""
        idx = -np.ones(self.mask.shape, dtype=np.int64)
        idx[self.mask] = np.arange(self.n_cells)
        return idx

    @property
    def centres(self) -> np.ndarray:
        """(n_cells, 2) cell centres in OpenFOAM order, m."""
        j, i = np.nonzero(self.mask)
        return np.column_stack([self.x0 + (i + 0.5) * self.dx, self.y0 + (j + 0.5) * self.dx])

    @property
    def area(self) -> float:
        """Meshed area of the mould plane, m²."""
        return self.n_cells * self.dx**2

    def to_grid(self, values: np.ndarray, fill: float = np.nan) -> np.ndarray:
        """Scatter a per-cell array (OpenFOAM order) back to the (ny, nx) grid."""
        g = np.full(self.mask.shape, fill, dtype=float)
        g[self.mask] = values
        return g


def plane_mesh(outline: Outline, cell_size: float, depth: float | None = None) -> PlaneMesh:
    """Cartesian staircase mesh of an outline.

    Parameters
    ----------
    outline : Outline
        Mould outline.
    cell_size : float
        Cell side, m (> 0).
    depth : float, optional
        Mesh thickness along z, m; default ``cell_size``.

    Returns
    -------
    PlaneMesh

    Raises
    ------
    InputError
        Non-positive cell size, fewer than 4 cells, or more than 4 million cells.
    """
    cell_size = check("cell_size", cell_size, "length", where="mesh")
    xmin, ymin, xmax, ymax = outline.bounds
    nx = int(np.ceil((xmax - xmin) / cell_size - 1e-9))
    ny = int(np.ceil((ymax - ymin) / cell_size - 1e-9))
    if nx * ny > 4_000_000:
        raise InputError(f"mesh: cell_size {cell_size} m gives {nx}×{ny} cells for {outline.name}; "
                         "use a cell size at least "
                         f"{np.sqrt((xmax - xmin) * (ymax - ymin) / 4e6):.3g} m")
    xc = xmin + (np.arange(nx) + 0.5) * cell_size
    yc = ymin + (np.arange(ny) + 0.5) * cell_size
    X, Y = np.meshgrid(xc, yc)
    mask = contains(outline, X, Y)
    if mask.sum() < 4:
        raise InputError(f"mesh: only {int(mask.sum())} cells of {cell_size} m fit in {outline.name}; "
                         "use a smaller cell_size")
    return PlaneMesh(float(xmin), float(ymin), float(cell_size), nx, ny, mask,
                     float(depth if depth is not None else cell_size))
