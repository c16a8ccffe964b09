"""A charge laid in the mould: its outline, its plies, optional mass — the one definition.

The scene model (:mod:`smcflow.scenes`), the gap-averaged case writer
(:mod:`smcflow.foam.hele_shaw`) and the closed forms all take this :class:`Charge`. The outline
is a :class:`~smcflow.plane.outline.Outline` polygon; its :class:`~smcflow.plane.outline.Shape`
records how it was given (a disc's polygon has the circle's area, not its radius). SI units; every value passes the one
range check of :mod:`smcflow.quantities`.
"""
from __future__ import annotations

from dataclasses import dataclass

from smcflow.plane.outline import Outline, Shape
from smcflow.quantities import QuantityError, check, integer

__all__ = ["Charge"]


@dataclass(frozen=True)
class Charge:
    """One SMC charge laid in the mould.

    Attributes
    ----------
    outline : Outline
        Its planar outline, m.
    plies : int, default 1
        Number of stacked plies (≥ 1).
    ply_thickness : float, default 2 mm
        Thickness of one ply, m.
    mass : float or None
        Its mass, kg, when weighed.
    name : str
        Label used in messages (default: the outline's name).
    shape : Shape or None
        How the outline was given; default the outline's own (:func:`~smcflow.plane.disc` and
        :func:`~smcflow.plane.rectangle` record it), else a polygon.
    """

    outline: Outline
    plies: int = 1
    ply_thickness: float = 2e-3
    mass: float | None = None
    name: str = ""
    shape: Shape | None = None

    def __post_init__(self):
        if not isinstance(self.outline, Outline):
            why = (f"expected an Outline (smcflow.plane: rectangle, disc, polygon, ...), got {self.outline!r}")
            raise QuantityError(f"charge {self.name}: outline: {why}" if self.name else f"charge: outline: {why}", why)
        if self.shape is None:
            object.__setattr__(self, "shape", self.outline.shape or Shape("polygon"))
        where = f"charge {self.name or self.outline.name}"
        object.__setattr__(self, "plies", integer("plies", self.plies, 1, where=where))
        object.__setattr__(self, "ply_thickness", check("ply_thickness", self.ply_thickness, "gap", where=where))
        if self.mass is not None:
            object.__setattr__(self, "mass", check("mass", self.mass, "mass", where=where))

    @property
    def thickness(self) -> float:
        """Initial charge thickness h0 = plies × ply_thickness, m."""
        return self.plies * self.ply_thickness

    @property
    def volume(self) -> float:
        """Charge volume area × thickness, m³."""
        return self.outline.area * self.thickness
