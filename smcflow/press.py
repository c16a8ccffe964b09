"""The press: how the platens close, the one representation of every scene, level and solver.

A press closes to ``final_gap`` (m) in one of three ways:

* at a constant ``speed`` (m/s);
* along a ``speed_profile`` of (gap m, speed m/s) pairs, linear in the gap between them (the
  scene format's ``[press] speed_profile``; from a measured closing, :meth:`Press.from_gap_history`);
* along an explicit ``schedule`` of (time s, gap m) pairs, piecewise linear in time (a measured
  or computed closing, :meth:`Press.from_table`, :meth:`Press.time_profile`);

with an optional ``force_limit`` (N). The gap table h(t) that the gap-averaged solver reads
(:attr:`Press.times`, :attr:`Press.gaps`) needs the gap at t = 0, ``start_gap``: a scene leaves
it to the charges it lays (the thickest charge, :meth:`Press.starting_at`). For a speed profile
given against the gap, t(h) = ∫ dh / v(h) (trapezoidal). SI units; every value passes the one
range check of :mod:`smcflow.quantities`.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from smcflow.quantities import QuantityError, check, positive

__all__ = ["Press"]

#: Samples of the gap table of a speed profile given against the gap.
PROFILE_SAMPLES = 400


def _fail(name: str, why: str) -> QuantityError:
    """The refusal of a press value; ``key`` is the parameter, for a reader that adds its own place
    (the scene reader adds the file and line)."""
    return QuantityError(f"press: {name}: {why}", why, name)


@dataclass(frozen=True)
class Press:
    """The press closing (see the module docstring), SI units.

    Attributes
    ----------
    final_gap : float
        Gap at the end of the stroke, m.
    speed : float or None
        Constant closing speed, m/s.
    speed_profile : tuple of (gap, speed)
        Closing speed against the gap, m and m/s, at least two pairs, gaps strictly decreasing
        (the order of the closing), the first above ``final_gap``; linear between the pairs, held
        constant beyond the first and the last.
    force_limit : float or None
        The press stops closing at this force, N.
    start_gap : float or None
        Gap at t = 0, m; None until the charges set it (:meth:`starting_at`).
    schedule : tuple of (time, gap)
        An explicit gap table from t = 0, s and m, strictly decreasing gaps.
    """

    final_gap: float
    speed: float | None = None
    speed_profile: tuple = ()
    force_limit: float | None = None
    start_gap: float | None = None
    schedule: tuple = ()
    _table: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self):
        given = [k for k in ("speed", "speed_profile", "schedule") if getattr(self, k) not in (None, ())]
        if len(given) != 1:
            raise _fail("speed", "expected one of speed, speed_profile or a (time, gap) schedule, got "
                        + (" and ".join(given) if given else "none"))
        set_ = lambda k, v: object.__setattr__(self, k, v)   # noqa: E731 (frozen dataclass)
        if self.schedule:
            t, h = self._checked_schedule(self.schedule)
            set_("schedule", tuple(zip(t.tolist(), h.tolist())))
            for name, value, given in (("start_gap", h[0], self.start_gap), ("final_gap", h[-1], self.final_gap)):
                if given is not None and abs(check(name, given, "gap", where="press") - value) > 1e-12 * value:
                    raise _fail(name, f"expected the schedule's {'first' if name == 'start_gap' else 'last'} "
                                f"gap {value:g} m, got {given!r}")
            set_("start_gap", float(h[0]))
            set_("final_gap", float(h[-1]))
        set_("final_gap", check("final_gap", self.final_gap, "gap", where="press"))
        if self.speed is not None:
            set_("speed", check("speed", self.speed, "speed", where="press"))
        if self.speed_profile:
            set_("speed_profile", self._checked_profile(self.speed_profile))
            if self.speed_profile[0][0] <= self.final_gap:
                # none of it is on the stroke: a unit or a typing mistake, not a closing
                raise _fail("speed_profile", f"expected gaps above final_gap ({self.final_gap:g} m), where the "
                            f"press closes, got {self.speed_profile[0][0]:g} m and below")
        if self.force_limit is not None:
            set_("force_limit", check("force_limit", self.force_limit, "force", where="press", low=1e-6))
        if self.start_gap is not None:
            set_("start_gap", check("start_gap", self.start_gap, "gap", where="press"))
            if not self.final_gap < self.start_gap:
                raise _fail("final_gap", f"expected a gap smaller than start_gap ({self.start_gap:g} m): the "
                            f"press closes, got {self.final_gap:g} m")
            set_("_table", self._gap_table())

    # validation -------------------------------------------------------------------
    @staticmethod
    def _checked_schedule(schedule):
        try:
            a = np.asarray(schedule, dtype=float)
        except (TypeError, ValueError):
            raise _fail("schedule", f"expected (time s, gap m) pairs, got {schedule!r}") from None
        if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2:
            raise _fail("schedule", "expected at least two (time s, gap m) pairs")
        t, h = a[:, 0], a[:, 1]
        if not np.all(np.isfinite(a)):
            raise _fail("schedule", "expected finite times (s) and gaps (m)")
        if t[0] != 0 or np.any(np.diff(t) <= 0):
            raise _fail("times", f"expected times that start at 0 s and increase strictly, got {t.tolist()}")
        if np.any(h <= 0) or np.any(np.diff(h) >= 0):
            raise _fail("gaps", f"expected positive gaps (m) that decrease strictly (the press closes), "
                        f"got {h.tolist()}")
        return t, h

    @staticmethod
    def _checked_profile(profile) -> tuple:
        try:
            pairs = tuple(tuple(p) for p in profile) if not isinstance(profile, str) else ()
        except TypeError:
            pairs = ()
        if len(pairs) < 2 or any(len(p) != 2 for p in pairs):
            raise _fail("speed_profile", "expected a list of (gap m, speed m/s) pairs, at least two")
        pairs = tuple((check("speed_profile", g, "gap", where="press"),
                       check("speed_profile", v, "speed", where="press")) for g, v in pairs)
        gaps = [g for g, _ in pairs]
        if any(b >= a for a, b in zip(gaps, gaps[1:])):
            # two speeds at one gap, or a list in another order than the closing's (a time series)
            raise _fail("speed_profile", "expected gaps that decrease strictly from pair to pair (the "
                        f"order of the closing), got {', '.join(f'{g:g}' for g in gaps)} m")
        return pairs

    # construction -----------------------------------------------------------------
    @classmethod
    def constant_speed(cls, start_gap: float, final_gap: float, speed: float) -> "Press":
        """Close from ``start_gap`` to ``final_gap`` at constant ``speed`` (m, m, m/s)."""
        return cls(final_gap, speed=speed, start_gap=start_gap)

    @classmethod
    def from_table(cls, times, gaps) -> "Press":
        """The press of a gap table h(t): ``times`` from 0 (s), strictly decreasing ``gaps`` (m)."""
        t, h = np.asarray(times, float), np.asarray(gaps, float)
        if t.ndim != 1 or t.shape != h.shape:
            raise _fail("schedule", f"expected as many times as gaps, got {t.shape} and {h.shape}")
        if t.size < 2:
            raise _fail("schedule", "expected at least two (time s, gap m) pairs")
        return cls(float(h[-1]), schedule=tuple(zip(t.tolist(), h.tolist())))     # h.size == t.size >= 2

    @classmethod
    def from_gap_history(cls, gaps, speeds, pairs: int = 60) -> "Press":
        """The speed profile of a measured closing: ``pairs`` (gap, speed) points, the means of the
        samples in equal bins of the gap, and at the first and the last gap (``final_gap``) a line
        fitted over the end bin.

        ``gaps`` (m) and ``speeds`` (closing speed −ḣ, m/s) are the samples of a record's flow phase
        (e.g. ``NAME_check.csv`` of ``smcflow calibrate --check``), in the order of the closing; the
        averaging in bins removes the measurement noise and keeps the sag of a real press.
        """
        g, v = np.asarray(gaps, float), np.asarray(speeds, float)
        if g.ndim != 1 or g.shape != v.shape or g.size < 4:
            raise _fail("gap history", f"expected as many speeds as gaps, at least 4, got {g.shape} and {v.shape}")
        if not (np.all(np.isfinite(g)) and np.all(np.isfinite(v))):
            raise _fail("gap history", "expected finite gaps (m) and speeds (m/s)")
        if not g[-1] < g[0]:
            raise _fail("gap history", f"expected a closing (the last gap below the first), got "
                        f"{g[0]:g} -> {g[-1]:g} m")
        pairs = max(2, int(pairs))
        edges = np.linspace(g[0], g[-1], pairs + 1)

        def at_end(m, gap):                           # a line through the end bin, at its end gap
            if m.sum() < 3:
                return float(np.mean(v[m])) if m.any() else float(v[0] if gap == g[0] else v[-1])
            b, a = np.polyfit(g[m], v[m], 1)
            return float(a + b * gap)

        points = [(float(g[0]), at_end(g >= edges[1], g[0]))]
        for hi, lo in zip(edges[1:-1], edges[2:]):
            m = (g <= hi) & (g > lo)
            if m.any():
                points.append((float(np.mean(g[m])), float(np.mean(v[m]))))
        points.append((float(g[-1]), at_end(g <= edges[-2], g[-1])))
        kept = [points[0]]
        for q in points[1:]:
            if q[0] < kept[-1][0] * (1 - 1e-9):
                kept.append(q)
        return cls(kept[-1][0], speed_profile=tuple(kept), start_gap=kept[0][0])

    @classmethod
    def time_profile(cls, start_gap: float, final_gap: float, times, speeds, samples: int = 200) -> "Press":
        """Close from ``start_gap`` with a piecewise-linear speed v(t) (s, m/s) until ``final_gap``.

        The last speed is held beyond the last time until the final gap is reached.
        """
        t = np.asarray(times, float)
        v = np.asarray(speeds, float)
        if t.ndim != 1 or t.shape != v.shape or len(t) < 1 or t[0] != 0 or np.any(np.diff(t) <= 0):
            raise _fail("times", "expected times that start at 0 s and increase, one speed per time")
        v = positive("press: speeds", v, array=True)
        start_gap = check("start_gap", start_gap, "gap", where="press")
        final_gap = check("final_gap", final_gap, "gap", where="press")
        if not final_gap < start_gap:
            raise _fail("final_gap", f"expected a gap smaller than start_gap ({start_gap:g} m): the press "
                        f"closes, got {final_gap:g} m")
        stroke = start_gap - final_gap
        # travel at the knots (trapezoidal, exact for piecewise-linear v)
        s_knots = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
        if s_knots[-1] < stroke:
            t = np.append(t, t[-1] + (stroke - s_knots[-1]) / v[-1])
            v = np.append(v, v[-1])
        tt = np.unique(np.concatenate([t, np.linspace(0, t[-1], samples)]))
        vv = np.interp(tt, t, v)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (vv[1:] + vv[:-1]) * np.diff(tt))])
        # first sample at or past the stroke (the last one when round-off leaves it short)
        k = min(max(int(np.searchsorted(s, stroke)), 1), len(s) - 1)
        # end exactly at the final gap
        t_end = tt[k - 1] + (stroke - s[k - 1]) / max(0.5 * (vv[k - 1] + vv[k]), 1e-300)
        return cls.from_table(np.append(tt[:k], t_end), np.append(start_gap - s[:k], final_gap))

    def starting_at(self, start_gap: float) -> "Press":
        """This press closing from ``start_gap`` (m), e.g. the thickest charge of a scene."""
        if self.schedule:
            return self
        return replace(self, start_gap=start_gap)

    # the closing ------------------------------------------------------------------
    def speed_at(self, gap: float) -> float:
        """Closing speed (m/s, > 0) at a given gap, linear in the profile between its points."""
        if self.speed is not None:
            return float(self.speed)
        if self.schedule:
            t, h = self._table
            i = int(np.clip(np.searchsorted(-h, -gap), 1, len(h) - 1))
            return float((h[i - 1] - h[i]) / (t[i] - t[i - 1]))
        pts = self.speed_profile[::-1]          # increasing gaps
        if gap <= pts[0][0]:
            return pts[0][1]
        for (g0, v0), (g1, v1) in zip(pts, pts[1:]):
            if gap <= g1:
                return v0 + (v1 - v0) * (gap - g0) / (g1 - g0)
        return pts[-1][1]

    def _gap_table(self) -> tuple[np.ndarray, np.ndarray]:
        """(times, gaps), read-only: the press is frozen, so is its table."""
        h0, h_end = self.start_gap, self.final_gap
        if self.schedule:
            a = np.asarray(self.schedule, float)
            t, g = a[:, 0].copy(), a[:, 1].copy()
        elif self.speed is not None:
            t, g = np.array([0.0, (h0 - h_end) / self.speed]), np.array([h0, h_end])
        else:
            g = np.linspace(h0, h_end, PROFILE_SAMPLES)
            inv = 1.0 / np.array([self.speed_at(x) for x in g])
            t = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * -np.diff(g))])
        t.flags.writeable = False
        g.flags.writeable = False
        return t, g

    def _need_start(self) -> tuple[np.ndarray, np.ndarray]:
        if not self._table:
            raise _fail("start_gap", "the gap table h(t) needs the gap at t = 0: lay the charges "
                        "(Press.starting_at(thickness)) or give start_gap")
        return self._table

    @property
    def times(self) -> np.ndarray:
        """Times of the gap table from 0, s."""
        return self._need_start()[0]

    @property
    def gaps(self) -> np.ndarray:
        """Gaps of the gap table, m; ``gaps[-1]`` is the final gap."""
        return self._need_start()[1]

    @property
    def end_time(self) -> float:
        """Time at which the final gap is reached, s."""
        return float(self.times[-1])

    def gap(self, t) -> np.ndarray:
        """Gap at time(s) t, m."""
        return np.interp(t, self.times, self.gaps)
