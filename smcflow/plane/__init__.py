"""Geometry of the mould plane: outlines of moulds and charges, and Cartesian plane meshes.

Pure computation on arrays (layer 1 of docs/design.md §2): the scene model (``smcflow.scenes``)
and the OpenFOAM case writers (``smcflow.foam``) both build on it, neither is imported here.

``outline``  :class:`Outline` polygons: rectangles, polygons, discs, sectors, the semicircular
             notch, with the :class:`Shape` they were given as; point-in-polygon
             (:func:`contains`) and grid coverage (:func:`cell_fractions`)
``charge``   :class:`Charge` (outline, plies, ply thickness, mass)
``mesh``     :class:`PlaneMesh`, :func:`plane_mesh`: the grid cells kept inside an outline
"""
from smcflow.plane.charge import Charge
from smcflow.plane.mesh import PlaneMesh, plane_mesh
from smcflow.plane.outline import (Outline, Shape, cell_fractions, contains, disc, polygon, rectangle, sector,
                                   with_semicircular_notch)

__all__ = [
    "Outline", "rectangle", "polygon", "disc", "sector", "with_semicircular_notch", "contains",
    "cell_fractions",
    "PlaneMesh", "plane_mesh", "Charge", "Shape",
]
