"""Points P0–P3 that isolate the flow phase of a squeeze test (thesis §4.3.5.1, Fig. 4.12).

- P1: the compaction peak of the time derivative of the force, smoothed by a rolling average:
  the first peak whose prominence is at least half the largest prominence before P3 (a full
  record also has the ply-seating bumps before it, noise wiggles and the rising rate of the
  flow after it, which is not a peak); its time is the vertex of a parabola through the top of
  the peak (sub-sample);
- P0: the last point before P1 where the smoothed derivative is below 10 % of its P1 value,
  interpolated between samples, then corrected for the widening of the peak by the smoothing
  itself (the box filters' variances add to the peak's: docs/calibration.md); then P0 and P1 are
  refined by a least-squares fit of the force over the peak's rising flank with the integral of
  a Gaussian rate peak (:func:`_flank_fit`), which needs no differentiated, noisy rate;
- P2 = P1 + (P1 − P0) (the peak is taken symmetric about the inflection at P1), a time between
  samples (``t2``); the flow phase starts at the first sample at or after it;
- P3: the force maximum at the end of the compression: the largest force within 0.1 s of the
  sample where the platen stops (its smoothed closing velocity falls below half the speed it had
  when the force first reached 10 % of its maximum). Without a gap channel, the force maximum.
  A gap that opens (by more than 5 % of its fall) while the force rises to its maximum is refused:
  that displacement column is not the closing gap.

Before P0 the platen does not touch the charge, P0–P2 compacts it, P2–P3 is the flow. The force
before the contact gives the load cell's offset (``force_offset``), subtracted by the caller.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.calibration._signal import find_peaks, uniform_filter1d
from smcflow.errors import InputError

__all__ = ["Segments", "segment"]


@dataclass(frozen=True)
class Segments:
    """Sample indices of P0, P1, P2, P3 and the smoothed force rate used to find them.

    Attributes
    ----------
    i0, i1, i2, i3 : int
        Indices of P0 (contact), P1 (inflection), P2 (first sample of the flow), P3 (force maximum).
    force_rate : ndarray
        Rolling-average dF/dt, N/s.
    t0, t1, t2 : float
        Times of P0, P1, P2 between samples, s.
    force_offset : float
        Median force before the contact (load-cell offset), N.
    """

    i0: int
    i1: int
    i2: int
    i3: int
    force_rate: np.ndarray
    t0: float | None = None
    t1: float | None = None
    t2: float | None = None
    force_offset: float = 0.0


def _end_of_compression(t: np.ndarray, F: np.ndarray, gap: np.ndarray, window: float,
                        where: str = "record", max_opening: float = 0.05) -> int:
    from smcflow.calibration.fit import largest_opening
    from smcflow.calibration.velocity import closing_velocity
    ic = int(np.argmax(F > 0.1 * F.max()))
    # from 10 % of the force maximum to the maximum, the platens close: a gap that opens there by
    # more than ``max_opening`` of its fall is not the gap (a stroke column of the wrong kind, a
    # noisy channel), and its fit would be no viscosity (issue 16)
    im = int(np.argmax(F))
    g = np.asarray(gap[ic:im + 1], float)
    if g.size > 2:
        fall = float(g[0] - g.min())
        up = largest_opening(g)
        if not up <= max_opening * max(fall, 0.0):
            raise InputError(f"{where}: the platens open by {up * 1e3:.3g} mm while the force rises to its "
                             f"maximum (the gap falls by {fall * 1e3:.3g} mm there; at most "
                             f"{max_opening:.0%} of it expected): the displacement column is not a closing "
                             "gap — check the column mapping (--columns) and --displacement")
    v = closing_velocity(t, gap, 0.2)
    vref = float(np.median(v[ic:ic + max(5, int(0.5 / np.median(np.diff(t))))]))
    if vref <= 0:
        return int(np.argmax(F))
    stop = np.nonzero(v[ic:] < 0.5 * vref)[0]      # half-speed crossing of the smoothed velocity
    istop = ic + int(stop[0]) if stop.size else len(F) - 1
    k = max(2, int(round(0.1 / np.median(np.diff(t)))))
    lo, hi = max(ic, istop - k), min(len(F), istop + k + 1)
    return lo + int(np.argmax(F[lo:hi]))


def _vertex(t: np.ndarray, y: np.ndarray, i: int) -> float:
    """Time of the top of a peak: vertex of a least-squares parabola through its upper fifth."""
    lo = i
    while lo > 0 and y[lo - 1] >= 0.8 * y[i]:
        lo -= 1
    hi = i
    while hi < len(y) - 1 and y[hi + 1] >= 0.8 * y[i]:
        hi += 1
    lo, hi = min(lo, i - 1), max(hi, i + 1)
    if lo < 0 or hi >= len(y):
        return float(t[i])
    tt = t[lo:hi + 1] - t[i]
    a, b, _ = np.polyfit(tt, y[lo:hi + 1], 2)
    if a >= 0:
        return float(t[i])
    tv = -b / (2 * a)
    return float(t[i] + np.clip(tv, tt[0], tt[-1]))


def _flank_fit(t: np.ndarray, F: np.ndarray, rate: np.ndarray, i1: int, t0: float, t1: float,
               level: float, left: float = 3.0, right: float = 1.0) -> tuple[float, float] | None:
    """P0 and P1 refined by a fit of the force itself over the compaction peak's rising flank.

    The 10 % crossing of a smoothed rate is where the rate's noise matters most (a few noisy
    samples below the level move P0 towards P1: tens of newtons on a 1 kN compaction give a rate
    noise of a quarter of the peak at 1 kHz). The force is not differentiated here:
    F = b + A Φ((t − c)/σ), the integral of a Gaussian rate peak centred on P1 (a symmetric peak,
    as P2 = P1 + (P1 − P0) takes it), is fitted by least squares to the samples from c − ``left`` σ
    to c + ``right`` σ, refitted with the window moving with (c, σ) until it settles. It starts
    from P1 of the smoothed rate and the larger of the σ its 10 % and its half-height widths give
    (a Gaussian's half-widths at 10 % and 50 % are 2.15 σ and 1.18 σ). P0 = c − σ √(2 ln(1/level)),
    where that Gaussian rate is at ``level`` of its peak; P1 = c. None (keep the rate's points)
    unless the fit converges to a rising flank of 0.25–4 × the starting σ within 2 σ of P1.
    """
    from scipy.optimize import least_squares
    from scipy.special import ndtr

    sig = (t1 - t0) / np.sqrt(2.0 * np.log(1.0 / level))
    lo = i1
    while lo > 0 and rate[lo - 1] >= 0.5 * rate[i1]:
        lo -= 1
    if lo > 0 and rate[i1] > 0:
        sig = max(sig, float(t1 - t[lo]) / np.sqrt(2.0 * np.log(2.0)))
    if not (np.isfinite(sig) and sig > 0):
        return None
    sig_start, c = sig, t1
    for _ in range(6):
        m = (t >= c - left * sig) & (t <= c + right * sig)
        if np.count_nonzero(m) < 6:
            return None
        tt, ff = t[m], F[m]
        amp = float(np.ptp(ff)) or 1.0

        def res(p, tt=tt, ff=ff):
            return p[0] + p[1] * ndtr((tt - p[2]) / np.exp(p[3])) - ff

        r = least_squares(res, [float(ff[0]), amp / ndtr(right), c, np.log(sig)],
                          x_scale=[amp, amp, sig, 0.3], max_nfev=200)
        _, A, c_new, ls = (float(v) for v in r.x)
        s_new = float(np.exp(ls))
        if not (r.success and A > 0 and 0.25 * sig_start <= s_new <= 4.0 * sig_start
                and abs(c_new - t1) <= 2.0 * sig_start):
            return None
        done = abs(c_new - c) < 1e-3 * sig and abs(s_new / sig - 1.0) < 1e-3
        c, sig = c_new, s_new
        if done:
            break
    return c - np.sqrt(2.0 * np.log(1.0 / level)) * sig, c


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
        Fewest samples between P2 and P3 accepted as a flow phase (at least 8 at low sample
        rates: a 10 Hz record of a 5 s flow has 50).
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
    i3 = _end_of_compression(t, F, np.asarray(gap, float), window, where) if gap is not None else int(np.argmax(F))
    dt = float(np.median(np.diff(t)))
    # a weak compaction peak in a noisy, slowly sampled record can stay below six noise levels of
    # the rate smoothed over ``window``: smooth over 2, 4 and 8 × ``window`` before giving up (the
    # rate's noise falls as the window's power 3/2, the peak barely while the window is shorter
    # than it)
    quiet = np.nonzero(F[: i3 + 1] < 0.02 * F[i3] + (F[: i3 + 1].min() if i3 else 0.0))[0]
    for widen in (1, 2, 4, 8):
        nwin = max(3, int(round(widen * window / dt)))
        rate = uniform_filter1d(np.gradient(F, t), nwin, mode="nearest")
        # the rate up to P3 from the samples up to P3 only: a window reaching past the stop would
        # bend the rising rate of the flow down into a false peak just before P3
        seg = uniform_filter1d(np.gradient(F[: i3 + 1], t[: i3 + 1]), nwin, mode="nearest")
        rate = np.concatenate([seg, rate[i3 + 1:]])
        # noise of the smoothed rate: a robust scale of its sample-to-sample changes, over the
        # part of the record where the force is still small (approach)
        ref = seg[quiet] if quiet.size > 10 else seg[: max(i3 // 10, 5)]
        noise = float(1.4826 * np.median(np.abs(ref - np.median(ref)))) if ref.size else 0.0
        peaks, props = find_peaks(seg, height=max(6.0 * noise, 0.0), prominence=max(6.0 * noise, 1e-300))
        # a peak in the last window + 0.5 s before P3 is the rising flow rate bent down by the
        # stop (the servo slows the platen before P3), not the compaction
        keep = peaks < i3 - nwin - max(2, int(round(0.5 / dt)))
        peaks, prom = peaks[keep], props["prominences"][keep]
        if peaks.size:
            break
    if peaks.size == 0:
        raise InputError(f"{where}: no flow phase: the force rate has no compaction peak before the "
                         "force maximum (is this a compliance record, or was the test stopped early?)")
    # the first peak that stands out like the largest one (ply seating, noise and the rate of
    # the flow are lower or no peak at all)
    i1 = int(peaks[np.nonzero(prom >= 0.5 * prom.max())[0][0]])
    # a low force in a noisy record: P0 sits at 10 % of the peak, so the rate's noise must be well
    # below that — smooth more (up to the peak's own half-width) and find the peak again there
    b0 = np.nonzero(seg[:i1] < level * seg[i1])[0]
    pre = F[: int(b0[-1]) + 1] if b0.size else F[:0]
    if pre.size > 20 and seg[i1] > 0:
        sig_f = float(1.4826 * np.median(np.abs(np.diff(pre[-int(round(5.0 / dt)):]))) / np.sqrt(2.0))
        w_need = np.sqrt(2.0) * sig_f / (0.02 * seg[i1])
        half0 = float(t[i1] - t[int(b0[-1])])
        w2 = min(w_need, 1.5 * half0)
        if w2 > nwin * dt * 1.2:
            nwin = max(3, int(round(w2 / dt)))
            seg = uniform_filter1d(np.gradient(F[: i3 + 1], t[: i3 + 1]), nwin, mode="nearest")
            rate = np.concatenate([seg, rate[i3 + 1:]])
            k = max(1, int(round(half0 / dt)))
            lo, hi = max(0, i1 - k), min(i3 - 1, i1 + k)
            i1 = lo + int(np.argmax(seg[lo:hi + 1]))
    below = np.nonzero(seg[:i1] < level * seg[i1])[0]
    if below.size == 0:
        raise InputError(f"{where}: no flow phase: the record starts during the compaction "
                         f"(force rate never below {level:.0%} of its peak before P1)")
    i0 = int(below[-1])
    # P0 between samples, P1 at the vertex of the peak
    y0, y1 = seg[i0], seg[i0 + 1]
    thr = level * seg[i1]
    t0 = float(t[i0] + (t[i0 + 1] - t[i0]) * (thr - y0) / (y1 - y0)) if y1 != y0 else float(t[i0])
    t1 = _vertex(t, seg, i1)
    # the central difference (a box of 2 dt on dF/dt) and the rolling mean (nwin samples) widen
    # the peak: their variances add to its own; undo it for a peak of Gaussian-like flanks
    var = (4.0 + nwin ** 2 - 1.0) * dt * dt / 12.0
    half = t1 - t0
    half = float(np.sqrt(max(half * half - 2.0 * np.log(1.0 / level) * var, 0.25 * half * half)))
    t0 = t1 - half
    fl = _flank_fit(t[: i3 + 1], F[: i3 + 1], seg, i1, t0, t1, level)
    if fl is not None:
        t0, t1 = fl
    half = t1 - t0
    t2 = t1 + half
    i2 = int(np.searchsorted(t, t2))
    need = max(8, min(int(min_flow_points), int(0.5 * (i3 - i1))))
    if i2 >= i3 - need:
        raise InputError(f"{where}: no flow phase: P2 (t = {t2:.3g} s) is within {need} samples "
                         f"of the force maximum P3 (t = {t[i3]:.3g} s)")
    # load-cell offset: the force well before the contact
    pre = np.nonzero(t < t0 - 2.0 * half - 0.5)[0]
    pre = pre[-max(5, int(round(2.0 / dt))):] if pre.size else pre
    offset = float(np.median(F[pre])) if pre.size >= 5 else 0.0
    return Segments(i0=i0, i1=i1, i2=i2, i3=i3, force_rate=rate, t0=t0, t1=t1, t2=t2,
                    force_offset=offset)
