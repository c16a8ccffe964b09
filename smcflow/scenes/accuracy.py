"""Accuracy on demand: an a-posteriori estimate of a run's discretisation error, and the cheapest
refinement of a scene whose estimate meets a tolerance (``[fidelity] tolerance``, ``--tolerance``).

Quantities of interest and their errors (docs/accuracy.md):

* the force history: max_t |F(t) − F_ref(t)| / max F_ref;
* the front: |R − R_ref| / R_ref at the end of the run, where the level follows a front;
* the fill time: |t_fill − t_fill,ref| / t_fill,ref, where the mould fills.

A *refinement* ``r`` divides every discretisation length and time step of the level by 2^r (the
hele-shaw level: the in-plane cell and the time-step limits; the resolved level: the cells across
the gap and along the radius, the fixed steps and the Courant number); ``r = 0`` is the scene's own
settings, ``r = -1`` and ``-2`` runs twice and four times coarser. Two runs ``r`` and ``r + 1`` differ by ``d``; with the
order ``p`` of the level's discretisation, Richardson extrapolation gives the error of the finer
run d / (2^p − 1) and that of the coarser d·2^p / (2^p − 1). No run is accepted before three exist:
each quantity's order is observed from the last three, p = log2(d01 / d12); an order outside
[0.5, 4] (the coarsest run not yet in the asymptotic range) is replaced by the level's nominal
order (both solvers: first-order Euler steps and upwind transport, p = 1). The two coarser
companions of the scene's own run cost 1/8 + 1/64 of it in the plane.

The closed form (``analytic``) has no discretisation error: it is exact for the scenes it accepts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from smcflow.errors import ConvergenceError, InputError
from smcflow.scenes._level import LevelResult

__all__ = ["ErrorEstimate", "relative_differences", "estimate_errors", "solve_to_tolerance", "NOMINAL_ORDER", "REFINEMENTS",
           "closed_form_estimate"]

#: order of each level's discretisation in space and time together (Euler steps, upwind transport)
NOMINAL_ORDER = {"hele-shaw": 1.0, "resolved": 1.0}
#: the refinements tried, coarsest first: r = -1 is a run twice coarser than the scene's settings
REFINEMENTS = (-2, -1, 0, 1, 2)
#: an observed order outside this range says the runs are not yet in the asymptotic range of the
#: quantity: the nominal order is used instead
_ORDER_RANGE = (0.5, 4.0)
#: runs needed before a run is accepted: three, so that every order is observed
_MIN_RUNS = 3


@dataclass(frozen=True)
class ErrorEstimate:
    """The estimated error of one run (relative, per quantity of interest) and how it was obtained."""

    method: str
    force: float
    front: float | None = None
    fill_time: float | None = None
    order: float | None = None
    refinement: int = 0
    tolerance: float | None = None
    runs: tuple = field(default_factory=tuple)
    orders: dict = field(default_factory=dict)

    @property
    def worst(self) -> float:
        """The largest of the estimated errors."""
        return max(v for v in (self.force, self.front, self.fill_time) if v is not None)

    def meets(self, tolerance: float) -> bool:
        """Whether every estimated error is within ``tolerance``."""
        return self.worst <= tolerance

    def as_dict(self) -> dict:
        """JSON-ready form (``summary.json``'s ``error_estimate``)."""
        return {"method": self.method, "force": self.force, "front": self.front, "fill_time": self.fill_time,
                "order": self.order, "refinement": self.refinement, "tolerance": self.tolerance,
                "met": None if self.tolerance is None else self.meets(self.tolerance),
                "orders": dict(self.orders), "runs": list(self.runs)}


def closed_form_estimate(tolerance: float | None = None) -> ErrorEstimate:
    """The closed form's estimate: no discretisation error."""
    return ErrorEstimate("closed form (exact for the scene)", 0.0, 0.0, None, None, 0, tolerance)


def _fill_time(res: LevelResult) -> float | None:
    t = res.scalars.get("fill_time_s")
    return float(t) if t is not None and math.isfinite(float(t)) and float(t) > 0 else None


def relative_differences(a: LevelResult, b: LevelResult) -> dict:
    """The differences of the coarser run ``a`` from the finer run ``b`` in the quantities of
    interest (relative to ``b``).

    The force histories are compared at ``a``'s output times within the time both runs cover, the
    finer (denser) history ``b`` interpolated linearly, so that the comparison adds no interpolation
    error of the coarser history; the fronts at the last common time.
    """
    ta, tb = np.asarray(a.t, float), np.asarray(b.t, float)
    t_end = min(ta[-1], tb[-1])
    keep = ta <= t_end * (1 + 1e-12)
    fa = np.asarray(a.force, float)[keep]
    fb = np.interp(ta[keep], tb, np.asarray(b.force, float))
    scale = float(np.max(np.abs(fb)))
    if not scale > 0:
        raise InputError("accuracy: the reference run has no force to compare with")
    out = {"force": float(np.max(np.abs(fa - fb)) / scale), "front": None, "fill_time": None}
    if a.front is not None and b.front is not None:
        ra = float(np.interp(t_end, ta, np.asarray(a.front, float)))
        rb = float(np.interp(t_end, tb, np.asarray(b.front, float)))
        if rb > 0:
            out["front"] = abs(ra - rb) / rb
    fa_t, fb_t = _fill_time(a), _fill_time(b)
    if fa_t is not None and fb_t is not None:
        out["fill_time"] = abs(fa_t - fb_t) / fb_t
    return out


def _observed_order(d01: float | None, d12: float | None, nominal: float) -> float:
    """p = log2(d01 / d12) of three runs; the nominal order when a difference is missing or zero,
    or when p falls outside :data:`_ORDER_RANGE` (the coarsest run outside the asymptotic range)."""
    if d01 and d12 and d01 > 0 and d12 > 0:
        p = math.log2(d01 / d12)
        if _ORDER_RANGE[0] <= p <= _ORDER_RANGE[1]:
            return float(p)
    return nominal


def _estimate(diffs: dict, orders: dict, finer: bool) -> dict:
    """Richardson: the error of the finer (``finer``) or the coarser run of a pair from their
    difference, each quantity with its own order."""
    out = {}
    for k, v in diffs.items():
        g = 2.0 ** orders[k]
        out[k] = None if v is None else v * (1.0 / (g - 1.0) if finer else g / (g - 1.0))
    return out


def estimate_errors(runs: dict[int, LevelResult], nominal: float,
                    tolerance: float | None = None) -> dict[int, ErrorEstimate]:
    """The Richardson estimate of every run of a refinement sequence (each run twice finer than the
    one before; at least two).

    Each quantity's order is observed from the last three runs (:func:`_observed_order`), or is
    ``nominal`` with two; a run with a finer companion gets the coarser-run estimate of that pair,
    the finest run the finer-run estimate of its pair with the run before.
    """
    done = sorted(runs)
    if len(done) < 2:
        raise InputError("accuracy: an estimate needs at least two runs of a refinement sequence")
    diffs = {a: relative_differences(runs[a], runs[b]) for a, b in zip(done, done[1:])}
    last = diffs[done[-2]]
    orders = {q: (_observed_order(diffs[done[-3]][q], last[q], nominal) if len(done) >= 3 else nominal)
              for q in last}
    record = tuple({"refinement": q, **({"differences_to_next": diffs[q]} if q in diffs else {})} for q in done)
    out = {}
    for k in done:
        est = _estimate(diffs[k], orders, finer=False) if k in diffs else _estimate(last, orders, finer=True)
        out[k] = ErrorEstimate("richardson", est["force"], est["front"], est["fill_time"], orders["force"], k,
                               tolerance, record, dict(orders))
    return out


def solve_to_tolerance(solve: Callable[[int, Path], LevelResult], level: str, out: Path, tolerance: float, *,
                       log=print) -> tuple[LevelResult, ErrorEstimate]:
    """Run a level at successive refinements until one run's estimated error meets ``tolerance``.

    Parameters
    ----------
    solve : callable
        ``solve(refinement, folder)`` runs the level at refinement ``r`` into ``folder`` (resumable:
        a finished case is only read back).
    level : str
        ``hele-shaw`` or ``resolved`` (its nominal order is :data:`NOMINAL_ORDER`).
    out : Path
        The runs go to ``out/refine-1``, ``out/refine+0``, ...
    tolerance : float
        Largest relative error accepted on every quantity of interest.

    Returns
    -------
    (LevelResult, ErrorEstimate)
        The coarsest run whose estimate meets the tolerance, and that estimate.

    Raises
    ------
    ConvergenceError
        No refinement up to ``max(REFINEMENTS)`` meets the tolerance (every run is kept).
    """
    if not (0 < tolerance < 1):
        raise InputError(f"[fidelity] tolerance: expected a relative error in (0, 1), got {tolerance!r}")
    nominal = NOMINAL_ORDER[level]
    e = None
    runs: dict[int, LevelResult] = {}
    for r in REFINEMENTS:
        folder = Path(out) / f"refine{r:+d}"
        try:
            log(f"accuracy: {level} at refinement {r:+d} (lengths and steps × 2^{-r:+d}) in {folder}")
            runs[r] = solve(r, folder)
        except InputError as err:
            if r < 0:                         # e.g. a charge that covers no cell of the coarser mesh
                log(f"accuracy: no coarser companion run ({err}); starting at the scene's settings")
                continue
            raise
        if len(runs) < _MIN_RUNS:
            continue
        for k, e in estimate_errors(runs, nominal, tolerance).items():
            log(f"accuracy: refinement {k:+d}: estimated error force {e.force:.3g}"
                + (f", front {e.front:.3g}" if e.front is not None else "")
                + (f", fill time {e.fill_time:.3g}" if e.fill_time is not None else "")
                + " (orders " + ", ".join(f"{q} {p:.2g}" for q, p in e.orders.items()
                                          if e.runs[-2]["differences_to_next"][q] is not None)
                + f"; tolerance {tolerance:g})")
            if e.meets(tolerance):
                return runs[k], e
    worst = e.worst if e is not None else float("nan")
    raise ConvergenceError(f"accuracy: the {level} level does not reach the tolerance {tolerance:g} within "
                           f"{max(REFINEMENTS)} refinements (estimated error {worst:.3g} at refinement "
                           f"{max(runs):+d}); the runs are kept in {out}: raise [fidelity] tolerance, or set "
                           "[numerics] finer yourself")
