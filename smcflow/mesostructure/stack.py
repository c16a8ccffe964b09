"""The planar random stack: the data contract between the generator and the compaction solver.

A bundle ``k`` is a straight segment of centre ``(x[k], y[k])``, orientation ``theta[k]`` in
[0, π) and length ``length[k]``, on a square periodic (torus) domain of side ``size``.
Its start point is ``centre - length/2 * (cos θ, sin θ)``; curvilinear abscissae ``s`` run from
0 at the start to ``length`` at the end. Bundles are deposited in index order, so in a crossing
``pairs[m] = (i, j)`` with ``i < j`` bundle ``i`` lies below bundle ``j``. The bottom face of
bundle ``k`` sits at ``z = layer[k] * thickness`` (thesis §2.4.2). SI units throughout.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Stack"]


@dataclass(frozen=True)
class Stack:
    """A random planar stack of fibre bundles and its crossings.

    Attributes
    ----------
    x, y : ndarray (n,)
        Bundle centres in [0, size), m.
    theta : ndarray (n,)
        Orientations in [0, π), rad.
    length, width, thickness : ndarray (n,)
        Bundle dimensions, m.
    size : float
        Side of the square periodic domain, m.
    pairs : ndarray (m, 2) of int
        Crossing pairs ``(i, j)``, ``i < j`` (``i`` below), each physical crossing once.
    points : ndarray (m, 2)
        Crossing points, wrapped into [0, size)², m.
    abscissae : ndarray (m, 2)
        Curvilinear abscissae of the crossing on bundle ``i`` and on bundle ``j``, m.
    layer : ndarray (n,) of int
        Layer index of each bundle (0 = on the bottom platen).
    descriptors : dict
        Measured descriptors (``phi_bulky``, ``alpha``, ``contacts_per_pair``, ...).
    shape : str
        ``"straight"`` for the segments above; other shapes add their geometry in ``extra``.
    extra : dict
        Shape-specific geometry (polyline vertices, tape or disk sizes).
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    length: np.ndarray
    width: np.ndarray
    thickness: np.ndarray
    size: float
    pairs: np.ndarray
    points: np.ndarray
    abscissae: np.ndarray
    layer: np.ndarray
    descriptors: dict = field(default_factory=dict)
    shape: str = "straight"
    extra: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of bundles."""
        return int(self.x.shape[0])

    @property
    def height(self) -> float:
        """Bulky stack height h = (max layer + 1) · thickness, m."""
        return float((self.layer.max() + 1) * self.thickness.max()) if self.n else 0.0
