"""The benchmarks' power-law fit of a cost against a size: y = a N^k, least squares in logs."""
from __future__ import annotations

import numpy as np


def power_law(ns, ys) -> tuple[float, float]:
    """(a, k) of y = a N^k through the points (N, y)."""
    k, loga = np.polyfit(np.log(np.asarray(ns, float)), np.log(np.asarray(ys, float)), 1)
    return float(np.exp(loga)), float(k)
