"""Position of the charge's flow front from a fill-fraction field, the same way for every level.

The front is where the gap-averaged fill fraction, averaged over bins of a flow coordinate
(the radius from the charge centre for a radial squeeze, x for a plate), falls through 1/2.
For the gap-resolved solver the cells of a bin span the gap, so this is the gap-averaged front
(the mid-plane front leads it by the fountain flow); for the gap-averaged solver the front
cells are partly filled. Used to compare the levels' fronts with one definition.
"""
from __future__ import annotations

import numpy as np

__all__ = ["front_position"]


def front_position(coord: np.ndarray, fill: np.ndarray, weight: np.ndarray | None = None,
                   bin_width: float | None = None) -> float:
    """Front position along a flow coordinate.

    Parameters
    ----------
    coord : ndarray (n,)
        Flow coordinate of each cell centre, m (radius, or distance along the flow).
    fill : ndarray (n,)
        Fill fraction of each cell (charge volume fraction), clipped to [0, 1].
    weight : ndarray (n,), optional
        Cell volumes (default equal).
    bin_width : float, optional
        Bin size, m (default: 1.5 × the median spacing of distinct coordinates).

    Returns
    -------
    float
        Coordinate where the binned mean fill crosses 1/2 (the last such crossing), m;
        0 when nothing is filled, the largest coordinate when everything is.
    """
    c = np.asarray(coord, float)
    a = np.clip(np.asarray(fill, float), 0.0, 1.0)
    w = np.ones_like(c) if weight is None else np.asarray(weight, float)
    if c.size == 0 or not np.any(a > 0):
        return 0.0
    if bin_width is None:
        u = np.unique(np.round(c, 12))
        bin_width = 1.5 * float(np.median(np.diff(u))) if len(u) > 1 else 1.0
    edges = np.arange(c.min(), c.max() + bin_width, bin_width)
    if len(edges) < 2:
        return float(c.max())
    k = np.clip(np.digitize(c, edges) - 1, 0, len(edges) - 2)
    num = np.bincount(k, w * a, len(edges) - 1)
    den = np.bincount(k, w, len(edges) - 1)
    ok = den > 0
    mid = 0.5 * (edges[:-1] + edges[1:])[ok]
    mean = num[ok] / den[ok]
    above = np.nonzero(mean >= 0.5)[0]
    if len(above) == 0:
        return float(mid[int(np.argmax(mean))])
    i = int(above[-1])
    if i == len(mean) - 1:
        return float(c.max())
    m0, m1 = mean[i], mean[i + 1]
    return float(mid[i] + (m0 - 0.5) / max(m0 - m1, 1e-300) * (mid[i + 1] - mid[i]))
