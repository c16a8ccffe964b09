"""Machine compliance: the deflection of the load train as a function of the force (thesis §4.3.4).

A compliance record is a test with the platens closed on no sample: past contact, every
displacement the machine reports is its own deflection δ(F). The crosshead then reports a gap
smaller than the true one by δ(F), so a sample's gap is corrected as h = h_read + δ(F).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.calibration.records import Record
from smcflow.calibration.velocity import chebyshev_degree
from smcflow.errors import InputError
from smcflow.quantities import check, looks_like

__all__ = ["Compliance", "compliance_from_record", "MAX_DEFLECTION"]

#: the largest machine deflection a compliance record may show at its force maximum, m: a
#: load train deflects tenths of a millimetre at a squeeze test's force (thesis §4.3.4); a
#: record travelling millimetres under load squeezed a sample
MAX_DEFLECTION = 2e-3


@dataclass(frozen=True)
class Compliance:
    """Deflection of the machine versus force, interpolated in force.

    Attributes
    ----------
    force : ndarray
        Increasing compressive forces, N (starts at 0).
    deflection : ndarray
        Non-decreasing deflection δ(F), m (starts at 0).
    source : str
        The compliance record it was measured from.
    """

    force: np.ndarray
    deflection: np.ndarray
    source: str = ""

    def deflection_at(self, F: np.ndarray) -> np.ndarray:
        """δ(F), m: linear interpolation, 0 below contact, last slope extrapolated above the range."""
        F = np.asarray(F, float)
        d = np.interp(F, self.force, self.deflection, left=0.0)
        fmax = self.force[-1]
        if np.any(F > fmax):
            k = max(len(self.force) // 10, 1)
            slope = (self.deflection[-1] - self.deflection[-1 - k]) / max(fmax - self.force[-1 - k], 1e-300)
            d = np.where(F > fmax, self.deflection[-1] + slope * (F - fmax), d)
        return d


def compliance_from_record(record: Record, bins: int = 80) -> Compliance:
    """Measure δ(F) from a record of the platens closing on no sample.

    The loading branch (contact to force maximum), zeroed on the force just before the contact,
    gives δ(F) by a fit of the force on the time-smoothed displacement with a convex, increasing
    stiffness curve whose contact is fitted too (:func:`_stiffness_fit`): no force bins, no
    extrapolation of a few noisy samples to the contact. The displacement direction (gap
    decreasing or stroke increasing) is read from the data.

    Parameters
    ----------
    record : Record
        Compliance record (any supported layout).
    bins : int, default 80
        Unused (the force bins of an earlier estimate); kept for compatibility.

    Returns
    -------
    Compliance

    Raises
    ------
    InputError
        The record holds no loading branch, or it deflects more than :data:`MAX_DEFLECTION`
        under load (a sample record, or a displacement column in the wrong unit).
    """
    F = np.asarray(record.force, float)
    x = np.asarray(record.displacement, float)
    if F[np.argmax(np.abs(F))] < 0:
        F = -F
    i3 = int(np.argmax(F))
    fmax = F[i3]
    # the load cell's offset and drift: the force just before the contact is the zero (a baseline
    # from the start of a long record would carry the drift of the whole approach into δ(F))
    t = np.asarray(record.time, float)
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    low = np.nonzero(F[: i3 + 1] < 0.01 * fmax)[0]
    n = max(10, int(round(1.0 / dt)))
    if low.size:
        ie = int(low[-1])
        pre = F[max(0, ie - 2 * n): max(1, ie - n)]
    else:
        pre = F[:0]
    if pre.size >= 5:
        F = F - float(np.median(pre))
        fmax = F[i3]
        noise = float(1.4826 * np.median(np.abs(np.diff(pre))) / np.sqrt(2.0))
        k_noise = 5.0          # a clean zero: five standard deviations of the noise
    else:
        n0 = max(len(F) // 20, 5)
        noise = float(np.std(F[:n0])) if i3 > n0 else 0.0
        k_noise = 10.0
    thr = max(k_noise * noise, 0.0005 * fmax)
    above = np.nonzero(F[: i3 + 1] > thr)[0]
    if fmax <= 0 or above.size < 10:
        raise InputError(f"{record.source}: compliance record {record.name!r} has no loading branch "
                         "(the force never rises above the noise)")
    # the loading branch is the last run above the threshold that ends at the force maximum
    under = np.nonzero(F[: i3 + 1] <= thr)[0]
    ic = int(under[-1]) + 1 if under.size else int(above[0])
    sign = 1.0 if x[i3] >= x[ic] else -1.0          # stroke grows, gap shrinks
    try:
        force, defl = _stiffness_fit(t, F, sign * (x - x[ic]), ic, i3)
    except InputError as e:
        raise InputError(f"{record.source}: {e}") from None
    keep = np.concatenate([[True], np.diff(force) > 1e-9 * fmax])
    travel, f_top = float(defl[keep][-1]), float(force[keep][-1])
    if travel > MAX_DEFLECTION:
        sample = ("this looks like a sample record (a charge squeezed), not a compliance record "
                  "(platens closed on no sample); give the compliance record to --compliance")
        col, unit = record.columns[1], record.units[1]
        if looks_like(travel, "gap", high=MAX_DEFLECTION) is not None:
            # the one range check, for its "looks like millimetres" advice on the column's unit
            try:
                check(f"compliance record {record.name!r}: the displacement column {col!r}, read in "
                      f"{unit!r}, travels under load", travel, "gap", record.source, high=MAX_DEFLECTION,
                      fix=f"give the column's unit as {{suffix}} in the file or with --columns "
                          f"displacement={col}:{{suffix}}")
            except InputError as e:
                raise InputError(f"{e}; if that unit is right, {sample}") from None
        raise InputError(f"{record.source}: compliance record {record.name!r}: the platens travel "
                         f"{travel * 1e3:.3g} mm under load (up to {f_top / 1e3:.3g} kN), more than the "
                         f"{MAX_DEFLECTION * 1e3:g} mm a load train deflects: {sample}")
    return Compliance(force=force[keep], deflection=defl[keep], source=record.source)


#: Displacement before the contact (m) that the stiffness fit includes: it pins where the force
#: leaves zero
PRE_CONTACT = 30e-6
#: Ratio of successive knots of the piecewise-linear stiffness curve
KNOT_RATIO = 1.4


def _smooth_in_time(t: np.ndarray, x: np.ndarray, max_degree: int = 8) -> np.ndarray:
    """``x`` smoothed by one Chebyshev least-squares polynomial in t (degree by BIC, 1 … ``max_degree``).

    The crosshead of a compliance record moves smoothly (a constant command speed): one
    polynomial averages the encoder noise over every sample of the loading branch.
    """
    from numpy.polynomial import chebyshev as C

    u = 2.0 * (t - t[0]) / max(float(t[-1] - t[0]), 1e-300) - 1.0
    degree = chebyshev_degree(u, x, 1, int(max(1, min(max_degree, t.size - 3))))
    return C.chebval(u, C.chebfit(u, x, degree))


def _stiffness_fit(t: np.ndarray, F: np.ndarray, d: np.ndarray, ic: int, i3: int,
                   max_points: int = 400) -> tuple[np.ndarray, np.ndarray]:
    """δ(F) of a loading branch from the force regressed on the smoothed displacement.

    The displacement ``d`` (m, growing under load, 0 at sample ``ic``, the first above the force
    threshold; ``i3`` the force maximum) is smoothed in time (:func:`_smooth_in_time`), from
    :data:`PRE_CONTACT` before the contact. The force is then fitted as a function of it, where
    its noise is (the encoder's is averaged out):

        F(d) = a (d − d_c)⁺ + b (d − d_c)⁺²/y₁ + Σ_j u_j (d − k_j)⁺,   a, b, u_j ≥ 0,

    a convex, increasing curve that is zero before the contact d_c: the load train stiffens as its
    joints seat, then deflects linearly (thesis §4.3.4). The knots k_j are geometric from
    y₁ = max(2 µm, one sample step) past the first loaded sample up to the maximum (ratio
    :data:`KNOT_RATIO`); the coefficients by non-negative least squares, d_c by a bounded 1-D
    search between the first smoothed sample and the first loaded one. Long records are averaged
    in consecutive time bins first (at most ``max_points``; the first 60 samples kept as they are).

    Returns
    -------
    force, deflection : ndarray
        δ(F) = d − d_c tabulated at increasing forces from 0 (piecewise linear between knots).
    """
    from scipy.optimize import minimize_scalar, nnls

    i0 = ic
    while i0 > 0 and (d[i0 - 1] > -PRE_CONTACT or ic - i0 < 5):
        i0 -= 1
    dh = _smooth_in_time(np.asarray(t[i0:i3 + 1], float), np.asarray(d[i0:i3 + 1], float))
    Fs = np.asarray(F[i0:i3 + 1], float)
    step = float(np.median(np.abs(np.diff(dh)))) if dh.size > 1 else 0.0
    y1 = max(2e-6, step)
    d1 = float(dh[ic - i0])
    top = float(dh[-1] - d1)
    if not top > y1:
        raise InputError("compliance record: the loading branch is too short to measure a deflection")
    nk = max(1, int(np.floor(np.log(top / y1) / np.log(KNOT_RATIO))))
    knots = d1 + np.geomspace(y1, top, nk + 1)[:-1]
    m = dh.size
    if m > max_points:
        keep = min(m, 60)
        edges = np.unique(np.concatenate([np.arange(keep), np.linspace(keep, m, max_points - keep + 1).astype(int)]))
        cnt = np.diff(edges).astype(float)
        db, Fb = np.add.reduceat(dh, edges[:-1]) / cnt, np.add.reduceat(Fs, edges[:-1]) / cnt
    else:
        db, Fb, cnt = dh, Fs, np.ones(m)
    w = np.sqrt(cnt)

    def design(dc, dd):
        y = np.maximum(dd - dc, 0.0)
        return np.column_stack([y, y * y / y1, np.maximum(dd[:, None] - knots[None, :], 0.0)])

    def solve(dc):
        A = design(dc, db)
        sc = np.abs(A).max(axis=0)
        sc = np.where(sc > 0, sc, 1.0)
        u, rn = nnls((A / sc) * w[:, None], Fb * w)
        return u / sc, rn

    lo = float(dh[0])
    dc = float(minimize_scalar(lambda c: solve(c)[1], bounds=(lo, d1), method="bounded",
                               options={"xatol": 1e-9}).x) if d1 > lo else d1
    u, _ = solve(dc)
    grid = np.unique(np.concatenate([dc + np.linspace(0.0, knots[0] - dc, 12),
                                     np.linspace(knots[0], dh[-1], 60), knots, [dh[-1]]]))
    return design(dc, grid) @ u, grid - dc
