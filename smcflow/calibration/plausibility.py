"""Plausibility of a calibrated squeeze test: what is not a result never reaches a table or a card.

A fit is refused (an :class:`~smcflow.errors.InputError` with every reason, which the batch lists
under ``failed``) when

- μ ≤ 0 or μ0# ≤ 0 (a viscosity and a friction viscosity are positive, Eqs. (4.12), (4.11));
- h0 disagrees with the thickness the charge's mass, density and diameter give,
  h = m / (ρ π D²/4) (Eq. (4.6) inverted), by more than ``h0_tolerance`` (relative), when the
  diameter is known;
- the flow phase P2–P3 covers less than ``min_flow_fraction`` of the stroke from the contact P0
  to P3 (a P2 found in the compaction, or P0–P3 found in the wrong place);
- R² of the stress fit is below ``min_r2``;
- the platens open during the flow phase: the gap rises, anywhere in P2–P3, by more than
  ``max_opening`` of the flow stroke above its lowest value so far (a displacement column that is
  not the gap, or junk: a fit of such a "stroke" is no result, issue 16);
- a parameter is not identified: the total standard error of μ or μ0# (statistical and
  systematic, :attr:`~smcflow.calibration.FlowFit.se_total`: the film and compliance
  uncertainty of the gap) exceeds ``max_rel_se`` of its value.

The defaults are stated in docs/calibration.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from smcflow.calibration.fit import largest_opening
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
    max_opening : float, default 0.05
        Largest rise of the gap during the flow phase (above its running minimum), as a fraction
        of the flow stroke h0 − h(P3): the encoder noise (≤ 2 µm) is ~0.1 % of a 2 mm stroke.
    max_rel_se : float, default 0.1
        Largest relative total standard error of μ and of μ0# (docs/model.md §8,
        "Identifiability").
    """

    h0_tolerance: float = 0.15
    min_flow_fraction: float = 0.3
    min_r2: float = 0.5
    max_opening: float = 0.05
    max_rel_se: float = 0.1

    def __post_init__(self):
        for f in ("h0_tolerance", "min_flow_fraction", "min_r2", "max_opening", "max_rel_se"):
            v = getattr(self, f)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 <= v <= 1):
                raise InputError(f"plausibility limits: {f}: expected a number in [0, 1], got {v!r}")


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
    opening = largest_opening(test.gap[s.i2:s.i3 + 1])
    if not opening <= limits.max_opening * max(flow, 0.0):
        out.append(f"the platens open by {opening * 1e3:.3g} mm during the flow phase (of "
                   f"{flow * 1e3:.3g} mm of flow stroke; at most {limits.max_opening:.0%} expected): "
                   "the displacement column is not a closing gap")
    se = f.se_total
    for k, (name, val, unit) in enumerate((("μ", f.mu, "Pa·s"), ("μ0#", f.mu0, "Pa·s"))):
        if val > 0 and not se[k] <= limits.max_rel_se * val:
            out.append(f"{name} is not identified by this record: its standard error {se[k]:.3g} {unit} "
                       f"(statistical and film/compliance uncertainty) is {se[k] / val:.0%} of "
                       f"{name} = {val:.4g} {unit} (at most {limits.max_rel_se:.0%})")
    return out


def check_plausible(test, diameter: float | None = None, limits: Limits = DEFAULT_LIMITS,
                    where: str = "record") -> None:
    """Raise :class:`InputError` with every reason if the test is not plausible."""
    reasons = implausibilities(test, diameter, limits)
    if reasons:
        raise InputError(f"{where}: implausible calibration, not used: " + "; ".join(reasons)
                         + ". Check the sample mass, density and diameter, --films, --compliance, "
                           "--open-position, or plot the record (--plots)")
