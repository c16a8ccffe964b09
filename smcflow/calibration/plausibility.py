"""Plausibility of a calibrated squeeze test: what is not a result never reaches a table or a card.

A fit is refused (an :class:`~smcflow.errors.InputError` with every reason, which the batch lists
under ``failed``) when

- μ ≤ 0 or μ0# ≤ 0 (a viscosity and a friction viscosity are positive, Eqs. (4.12), (4.11));
- h0 disagrees with the thickness the charge's mass, density and diameter give,
  h = m / (ρ π D²/4) (Eq. (4.6) inverted), by more than ``h0_tolerance`` (relative), when the
  diameter is known;
- the flow phase P2–P3 covers less than ``min_flow_fraction`` of the stroke from the contact P0
  to P3 (a P2 found in the compaction, or P0–P3 found in the wrong place);
- R² of the stress fit is below ``min_r2``.

The defaults are stated in docs/calibration.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from smcflow.errors import InputError

__all__ = ["Limits", "DEFAULT_LIMITS", "implausibilities", "check_plausible"]


@dataclass(frozen=True)
class Limits:
    """Plausibility limits of a calibrated test.

    Attributes
    ----------
    h0_tolerance : float, default 0.15
        Largest relative difference between h0 (gap at P2) and m/(ρ π D²/4).
    min_flow_fraction : float, default 0.3
        Smallest share of the P0–P3 stroke that the flow phase P2–P3 must cover.
    min_r2 : float, default 0.5
        Smallest coefficient of determination of the stress fit. Not higher: where the friction
        relaxes while the viscous stress grows, the stress of a flow phase is nearly flat and R²
        of a fit within 1 % of the truth can be 0.7 (docs/calibration.md).
    """

    h0_tolerance: float = 0.15
    min_flow_fraction: float = 0.3
    min_r2: float = 0.5

    def __post_init__(self):
        for f in ("h0_tolerance", "min_flow_fraction", "min_r2"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v <= 1):
                raise InputError(f"plausibility limit {f} must be a number in [0, 1], got {v!r}")


DEFAULT_LIMITS = Limits()


def implausibilities(test, diameter: float | None = None, limits: Limits = DEFAULT_LIMITS) -> list[str]:
    """Reasons why a processed test (:class:`~smcflow.calibration.SqueezeTest`) is not a result.

    Parameters
    ----------
    test : SqueezeTest
    diameter : float, optional
        Charge diameter, m (the h0 check needs it).
    limits : Limits

    Returns
    -------
    list of str
        Empty when the test is plausible.
    """
    out = []
    f = test.fit
    if not f.mu > 0:
        out.append(f"μ = {f.mu:.4g} Pa·s is not positive")
    if not f.mu0 > 0:
        out.append(f"μ0# = {f.mu0:.4g} Pa·s is not positive")
    if diameter is not None:
        h_m = test.mass / (test.density * math.pi * 0.25 * diameter ** 2)
        if abs(test.h0 / h_m - 1.0) > limits.h0_tolerance:
            out.append(f"h0 = {test.h0 * 1e3:.3f} mm disagrees with mass/(density·π D²/4) = "
                       f"{h_m * 1e3:.3f} mm (D = {diameter * 1e3:.4g} mm) by more than "
                       f"{limits.h0_tolerance:.0%}")
    s = test.segments
    stroke = float(test.gap[s.i0] - test.gap[s.i3])
    flow = float(test.h0 - test.gap[s.i3])
    if not (stroke > 0 and flow / stroke >= limits.min_flow_fraction):
        out.append(f"the flow phase P2–P3 covers {flow * 1e3:.3g} mm of the {stroke * 1e3:.3g} mm "
                   f"stroke P0–P3 (at least {limits.min_flow_fraction:.0%} expected)")
    if not f.r2 >= limits.min_r2:
        out.append(f"R² = {f.r2:.3f} of the stress fit is below {limits.min_r2:g}")
    return out


def check_plausible(test, diameter: float | None = None, limits: Limits = DEFAULT_LIMITS,
                    where: str = "record") -> None:
    """Raise :class:`InputError` with every reason if the test is not plausible."""
    reasons = implausibilities(test, diameter, limits)
    if reasons:
        raise InputError(f"{where}: implausible calibration, not used: " + "; ".join(reasons)
                         + ". Check the sample mass, density and diameter, --films, --compliance, "
                           "--open-position, or plot the record (--plots)")
