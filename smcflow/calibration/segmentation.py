"""Points P0–P3 that isolate the flow phase of a squeeze test (thesis §4.3.5.1, Fig. 4.12).

- P1: first peak of the time derivative of the force, smoothed by a rolling average;
- P0: last point before P1 where the smoothed derivative is below 10 % of its P1 value;
- P2 = P1 + (P1 − P0) (the peak is taken symmetric about the inflection at P1);
- P3: the force maximum at the end of the compression: the largest force within 0.1 s of the
  sample where the platen stops (its smoothed closing velocity falls below half the speed it had
  when the force first reached 10 % of its maximum). Without a gap channel, the force maximum.

Before P0 the platen does not touch the charge, P0–P2 compacts it, P2–P3 is the flow.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d
from scipy.signal import find_peaks, peak_prominences

from smcflow.errors import InputError

__all__ = ["Segments", "segment"]


@dataclass(frozen=True)
class Segments:
    """Sample indices of P0, P1, P2, P3 and the smoothed force rate used to find them.

    Attributes
    ----------
    i0, i1, i2, i3 : int
        Indices of P0 (contact), P1 (inflection), P2 (start of flow), P3 (force maximum).
    force_rate : ndarray
        Rolling-average dF/dt, N/s.
    """

    i0: int
    i1: int
    i2: int
    i3: int
    force_rate: np.ndarray


def _end_of_compression(t: np.ndarray, F: np.ndarray, gap: np.ndarray, window: float) -> int:
    from smcflow.calibration.velocity import closing_velocity
    v = closing_velocity(t, gap, 0.2)
    ic = int(np.argmax(F > 0.1 * F.max()))
    vref = float(np.median(v[ic:ic + max(5, int(0.5 / np.median(np.diff(t))))]))
    if vref <= 0:
        return int(np.argmax(F))
    stop = np.nonzero(v[ic:] < 0.5 * vref)[0]      # half-speed crossing of the smoothed velocity
    istop = ic + int(stop[0]) if stop.size else len(F) - 1
    k = max(1, int(round(0.1 / np.median(np.diff(t)))))
    lo, hi = max(ic, istop - k), min(len(F), istop + k + 1)
    return lo + int(np.argmax(F[lo:hi]))


def segment(t: np.ndarray, force: np.ndarray, window: float = 0.3, level: float = 0.1,
            min_flow_points: int = 20, where: str = "record", gap: np.ndarray | None = None) -> Segments:
    """Find P0–P3 in a compressive force record.

    Parameters
    ----------
    t : ndarray
        Time, s.
    force : ndarray
        Compressive force, N (positive).
    window : float, default 0.3
        Rolling-average length for dF/dt, s.
    level : float, default 0.1
        Fraction of the P1 peak that defines P0 (10 % in the thesis).
    min_flow_points : int, default 20
        Fewest samples between P2 and P3 accepted as a flow phase.
    where : str
        Record description for error messages.
    gap : ndarray, optional
        Platen gap, m: locates the end of the compression for P3.

    Returns
    -------
    Segments

    Raises
    ------
    InputError
        No compaction peak before the force maximum, or too short a flow phase.
    """
    t = np.asarray(t, float)
    F = np.asarray(force, float)
    if F.max() <= 0 or int(np.argmax(F)) < 10:
        raise InputError(f"{where}: no compression: the force never rises before the end of the record")
    i3 = _end_of_compression(t, F, np.asarray(gap, float), window) if gap is not None else int(np.argmax(F))
    dt = float(np.median(np.diff(t)))
    nwin = max(3, int(round(window / dt)))
    rate = uniform_filter1d(np.gradient(F, t), nwin, mode="nearest")
    seg = rate[: i3 + 1]
    n0 = max(i3 // 10, 5)
    noise = float(np.std(seg[:n0]))
    top = float(np.max(seg))
    peaks, _ = find_peaks(seg, height=max(8.0 * noise, 0.03 * top))
    i1 = None
    if peaks.size:
        prom = peak_prominences(seg, peaks)[0]
        for p, pr in zip(peaks, prom):
            # a real peak stands out of the noise, not just a wiggle on the rising flank
            if pr >= max(0.2 * seg[p], 10.0 * noise) and p < i3 - 2:
                i1 = int(p)
                break
    if i1 is None:
        raise InputError(f"{where}: no flow phase: the force rate has no compaction peak before the "
                         "force maximum (is this a compliance record, or was the test stopped early?)")
    below = np.nonzero(seg[:i1] < level * seg[i1])[0]
    if below.size == 0:
        raise InputError(f"{where}: no flow phase: the record starts during the compaction "
                         f"(force rate never below {level:.0%} of its peak before P1)")
    i0 = int(below[-1])
    t2 = 2.0 * t[i1] - t[i0]
    i2 = int(np.searchsorted(t, t2))
    if i2 >= i3 - min_flow_points:
        raise InputError(f"{where}: no flow phase: P2 (t = {t2:.3g} s) is within {min_flow_points} samples "
                         f"of the force maximum P3 (t = {t[i3]:.3g} s)")
    return Segments(i0=i0, i1=i1, i2=i2, i3=i3, force_rate=rate)
