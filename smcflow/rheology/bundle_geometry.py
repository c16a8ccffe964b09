"""The bundle geometry of an SMC: fibre length, bundle width and thickness, fibre fraction, α.

One definition serves the material card (:class:`~smcflow.rheology.material_card.MaterialCard`
holds these five numbers and derives φ, r, ε0# through :attr:`MaterialCard.bundles`) and the
calibration (:mod:`smcflow.calibration.batch` derives H·K, C0 and G_f from it). Descriptors:
φ = (π/2) φ_f (4.32), r = (π/4) l_f / w_b (4.33), ε0# = (φ α r − 1)⁺ (4.1). SI units; every
value passes the one range check of :mod:`smcflow.quantities`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from smcflow.quantities import QuantityError, check, parse_quantity, within
from smcflow.rheology.descriptors import aspect_ratio, bundle_fraction
from smcflow.rheology.descriptors import eps_hash as _eps_hash

__all__ = ["BundleGeometry", "BUNDLE_FIELDS", "MAX_FIBER_FRACTION"]

#: The fields of a bundle geometry, in order (also the ``[bundles]`` table of a card).
BUNDLE_FIELDS = ("fiber_length", "bundle_width", "bundle_thickness", "fiber_fraction", "alpha")

#: Fibres fill 2/π of a bundle's section (4.32): φ_f < 2/π keeps the bundle fraction below 1.
MAX_FIBER_FRACTION = 2 / math.pi


def _fraction(name: str, value: str) -> float:
    """A fraction written with its unit (``"30%"``) as a number, refused in the style of
    :func:`~smcflow.quantities.check` ("NAME: expected a number ...")."""
    try:
        return parse_quantity(value, "fraction")
    except QuantityError as e:
        raise QuantityError(f"{name}: {e.reason}", e.reason, name) from None


@dataclass(frozen=True)
class BundleGeometry:
    """Bundle geometry and fibre fraction of a compound, SI units.

    Attributes
    ----------
    fiber_length, bundle_width, bundle_thickness : float
        Bundle geometry l_f, w_b, e_b, m (a unit suffix such as ``"50mm"`` is accepted).
    fiber_fraction : float
        Fibre volume fraction φ_f, in (0, 2/π) (``"30%"`` is accepted, as on the command line).
    alpha : float, default 1
        Angular factor α in (0, 1] (1: planar isotropic).

    Raises
    ------
    smcflow.quantities.QuantityError
        A value outside its range, with the "looks like millimetres" advice for lengths.
    """

    fiber_length: float
    bundle_width: float
    bundle_thickness: float
    fiber_fraction: float
    alpha: float = 1.0

    def __post_init__(self):
        for f in ("fiber_length", "bundle_width", "bundle_thickness"):
            object.__setattr__(self, f, check(f, getattr(self, f), "fibre"))
        for f in ("fiber_fraction", "alpha"):     # "30%": the unit rule of every other quantity
            if isinstance(getattr(self, f), str):
                object.__setattr__(self, f, _fraction(f, getattr(self, f)))
        object.__setattr__(self, "fiber_fraction", within(
            "fiber_fraction", self.fiber_fraction, 0.0, MAX_FIBER_FRACTION, open_low=True, open_high=True,
            why="so that the bundle fraction (pi/2) phi_f stays below 1"))
        object.__setattr__(self, "alpha", within("alpha", self.alpha, 0.0, 1.0, open_low=True,
                                                 why="the angular factor; 1 is planar isotropic"))

    @property
    def phi(self) -> float:
        """Bundle volume fraction φ = (π/2) φ_f, Eq. (4.32)."""
        return float(bundle_fraction(self.fiber_fraction))

    @property
    def r(self) -> float:
        """Bundle aspect ratio r = (π/4) l_f / w_b, Eq. (4.33)."""
        return aspect_ratio(self.fiber_length, self.bundle_width)

    @property
    def eps_hash(self) -> float:
        """Initial mesostructure compaction strain ε0# = (φ α r − 1)⁺, Eq. (4.1)."""
        return float(_eps_hash(self.phi, self.r, self.alpha))
