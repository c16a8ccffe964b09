"""Machine compliance: the deflection of the load train as a function of the force (thesis §4.3.4).

A compliance record is a test with the platens closed on no sample: past contact, every
displacement the machine reports is its own deflection δ(F). The crosshead then reports a gap
smaller than the true one by δ(F), so a sample's gap is corrected as h = h_read + δ(F).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smcflow.calibration.records import Record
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

    The loading branch (contact to force maximum) is averaged in ``bins`` geometrically spaced
    force bins; the
    displacement direction (gap decreasing or stroke increasing) is read from the data.

    Parameters
    ----------
    record : Record
        Compliance record (any supported layout).
    bins : int, default 60
        Number of force bins.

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
    Fl = F[ic:i3 + 1]
    xl = x[ic:i3 + 1]
    sign = 1.0 if xl[-1] >= xl[0] else -1.0          # stroke grows, gap shrinks
    # contact position by extrapolating the first loaded points to F = thr
    d = sign * (xl - xl[0])
    edges = np.geomspace(thr, fmax, bins + 1)     # fine bins where the seating curve bends
    idx = np.clip(np.digitize(Fl, edges) - 1, 0, bins - 1)
    cnt = np.bincount(idx, minlength=bins)
    ok = cnt > 0
    fb = (np.bincount(idx, Fl, bins)[ok] / cnt[ok])
    db = (np.bincount(idx, d, bins)[ok] / cnt[ok])
    db = np.maximum.accumulate(db)
    # deflection is counted from the first loaded sample, already past contact: a straight line
    # through the loaded samples below 3× the threshold (at least four), extrapolated to F = 0,
    # gives the deflection at contact (a quadratic through four samples is unstable when the
    # force noise exceeds the force step between samples, as in a slow, finely sampled record).
    # A record so fast that the force steps between samples dwarf the noise keeps the quadratic
    # through the first four (it follows the seating curve's bend where a line cannot).
    m = max(3, int(np.count_nonzero(Fl <= 3.0 * thr)))
    step = float(np.median(np.diff(Fl[:min(Fl.size, 8)]))) if Fl.size > 2 else 0.0
    quiet = step > 20.0 * noise
    if not quiet and m <= Fl.size and np.ptp(Fl[:m]) > 0:
        icpt = float(np.polyval(np.polyfit(Fl[:m], d[:m], 1), 0.0))
        db = db - min(icpt, db[0])
    elif min(4, Fl.size) >= 3:
        icpt = float(np.polyval(np.polyfit(Fl[:4], d[:4], 2), 0.0))
        db = db - min(icpt, db[0])
    force = np.concatenate([[0.0], fb])
    defl = np.concatenate([[0.0], np.maximum(db, 0.0)])
    keep = np.concatenate([[True], np.diff(force) > 0])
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
