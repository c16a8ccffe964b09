"""The scene format: its tables, their keys, each key's kind of value and meaning, defined once.

:mod:`smcflow.scenes.scene` accepts exactly these keys (an unknown one is refused with the
closest known one suggested) and :mod:`smcflow.scenes._reference` renders this table as
``docs/scenes.md``, so the reference cannot drift from what the loader reads. A key's ``kind``
is either a kind of :data:`smcflow.quantities.KINDS` (a number in SI units, or a string with a
unit suffix, range-checked) or one of the value types of :data:`VALUE_TYPES`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Key", "TABLES", "TABLE_DOCS", "VALUE_TYPES", "REQUIRED_TABLES", "ARRAY_TABLES"]

#: value types that are not physical quantities
VALUE_TYPES = {
    "text": "a string",
    "bool": "true or false",
    "int": "a whole number",
    "choice": "a name, one of those in the meaning",
    "point": "[x, y] in m (each a number or a string with a unit)",
    "points": "a list of [x, y] points in m",
    "pairs": "a list of [gap, speed] pairs (m, m/s)",
    "notches": "a list of {center = [x, y], radius = r, outward = true|false} tables (m)",
    "file": "a file name, relative to the scene file, or smcflow:NAME for shipped data",
    "files": "a list of file names or glob patterns (relative to the scene file, or smcflow:...)",
    "names": "a list of the names listed",
    "speeds": "a list of speeds (m/s)",
    "address": "a Dask scheduler address such as tcp://host:8786",
}


@dataclass(frozen=True)
class Key:
    """One key of a table: its ``kind`` (a quantity kind or a value type) and what it means.
    ``default`` is what a missing key means, as text ('' if the key is required or has none)."""

    kind: str
    meaning: str
    default: str = ""
    low: float | None = None        # a narrower plausible range than the kind's, SI
    high: float | None = None
    allow_zero: bool = False

    @property
    def check_kw(self) -> dict:
        """Keyword arguments of :func:`smcflow.quantities.check` for this key's range."""
        kw = {k: v for k, v in (("low", self.low), ("high", self.high)) if v is not None}
        return {**kw, "allow_zero": True} if self.allow_zero else kw


_OUTLINE = {
    "shape": Key("choice", "disc | rectangle | polygon"),
    "radius": Key("length", "disc radius"),
    "center": Key("point", "disc centre, or rectangle centre instead of origin", "[0, 0]"),
    "origin": Key("point", "rectangle lower-left corner (a disc: its centre)", "[0, 0]"),
    "width": Key("length", "rectangle side along x"),
    "height": Key("length", "rectangle side along y"),
    "vertices": Key("points", "polygon corners, at least 3, in order"),
}

#: table → key → :class:`Key`
TABLES: dict[str, dict[str, Key]] = {
    "scene": {
        "name": Key("text", "the scene's name, in summaries and plots", "the file's stem"),
        "description": Key("text", "free text kept in the summary"),
    },
    "mould": {
        **_OUTLINE,
        "notches": Key("notches", "semicircles centred on an edge: outward = true adds a tab to the cavity, "
                       "false cuts an insert", "[]"),
    },
    "charge": {
        **_OUTLINE,
        "plies": Key("int", "number of stacked plies (≥ 1)", "1"),
        "ply_thickness": Key("gap", "thickness of one ply; h0 = plies × ply_thickness"),
        "thickness": Key("gap", "the whole charge thickness instead of ply_thickness"),
        "mass": Key("mass", "charge mass, checked against outline × thickness × the card's density"),
        "name": Key("text", "label of the charge", "charge0, charge1, ..."),
    },
    "press": {
        "speed": Key("speed", "constant closing speed (or speed_profile)"),
        "speed_profile": Key("pairs", "closing speed against the gap, linear between the pairs and held "
                                       "beyond them; gaps decreasing strictly (the order of the closing)"),
        "final_gap": Key("gap", "gap at the end of the stroke (smaller than the thickest charge)"),
        "force_limit": Key("force", "the run stops where the press force exceeds it", "none"),
    },
    "material": {
        "card": Key("file", "a material card (smcflow:LF-SMC-30 is the shipped one); or records"),
        "records": Key("files", "press records to calibrate a card from (with the bundle geometry below)"),
        "samples": Key("file", "samples sheet of the records (mass, diameter, films per sample)"),
        "mass": Key("sample_mass", "sample mass for records without a samples sheet"),
        "density": Key("density", "SMC density (records: the initial gap from mass and density; card: override)"),
        "films": Key("gap", "total thickness of the release films in the records", "0", allow_zero=True),
        "compliance": Key("file", "machine compliance record (empty-platen force vs deflection)"),
        "open_position": Key("gap", "platen distance where a stroke column is zero"),
        "fiber_length": Key("fibre", "bundle (fibre) length"),
        "bundle_width": Key("fibre", "bundle width"),
        "bundle_thickness": Key("fibre", "bundle thickness"),
        "fiber_fraction": Key("fraction", "fibre volume fraction φ", low=1e-6, high=2 / math.pi),
        "alpha": Key("fraction", "angular factor α of the bundles' orientation (card override)", low=1e-3),
        "mu": Key("viscosity", "matrix viscosity μ (card override)", low=1e-3, high=1e9),
        "HK": Key("friction_viscosity", "friction viscosity H·K (card override)"),
        "C": Key("number", "evolution coefficient C of the network strain law (card override)"),
        "name": Key("text", "name of the card used"),
        "friction": Key("bool", "the fibre network's friction τ# (false: the matrix alone)", "true"),
        "evolution": Key("bool", "the network strain evolves with the flow (false: frozen at ε0#)", "true"),
        "segregation": Key("bool", "fibres move with the flowing fraction 1 − p_seg (a card calibrated "
                           "without segregation is simulated without it)", "true"),
    },
    "fidelity": {
        "level": Key("choice", "auto | analytic | hele-shaw | resolved (smcflow mould always runs hele-shaw)",
                     "auto"),
        "tolerance": Key("fraction", "largest estimated relative error accepted on the force history, the front "
                         "and the fill time: the level runs at the cheapest refinement that meets it "
                         "(docs/accuracy.md)", "none: the scene's own settings, not estimated", low=1e-4, high=0.5),
    },
    "numerics": {
        "cell_size": Key("length", "in-plane cell size (hele-shaw); radial cell size of the resolved wedge",
                         "hele-shaw: the mould's size / 80; resolved: its own radial mesh"),
        "cells_gap": Key("int", "cells across the gap (resolved)", "10"),
        "courant": Key("number", "Courant number of the resolved VoF front", "0.5"),
        "parallel": Key("int", "MPI ranks of the resolved solver", "1"),
        "write_interval": Key("time", "interval between field writes", "10 writes over the stroke"),
        "front": Key("choice", "spreading | vof: the resolved level's front model", "spreading"),
        "steps": Key("int", "fixed time steps of a spreading mesh (resolved)", "100"),
        "refine": Key("int", "divide every cell and time step of the level by 2^refine (−3 … 4; docs/accuracy.md)",
                      "0"),
    },
    "outputs": {
        "dir": Key("text", "results folder, relative to the scene file (or --out)", "--out"),
        "vtk": Key("bool", "write VTK files and case.foam for ParaView", "true"),
        "plots": Key("bool", "write the PNG plots", "true"),
    },
    "mesostructure": {
        "bundles": Key("int", "bundles per realization (10 … 200 000)", "2000"),
        "size": Key("length", "side of the periodic domain", "4 fibre lengths"),
        "seed": Key("int", "seed of the random generator (≥ 0)", "0"),
        "realizations": Key("int", "stacks averaged", "1"),
    },
    "ensemble": {
        "realizations": Key("int", "runs of the scene", "len(speeds) or 1"),
        "seed": Key("int", "seed of the variations (≥ 0)", "0"),
        "vary": Key("names", "what varies between runs: mesostructure, material, speed", "[]"),
        "speeds": Key("speeds", "press speeds of a sweep"),
        "scheduler": Key("address", "a Dask scheduler; local processes when absent", "local"),
        "workers": Key("int", "local worker processes", "the machine's cores"),
    },
}

TABLE_DOCS = {
    "scene": "Name and description.",
    "mould": "The cavity outline (or the platens of a squeeze).",
    "charge": "One table per charge (`[[charge]]`); the outline keys are those of `[mould]`. "
              "Overlapping charges stack.",
    "press": "The closing: `speed` or `speed_profile`, and `final_gap`.",
    "material": "A material card, or press records to calibrate one, and the mechanism switches.",
    "fidelity": "Which solver answers the scene.",
    "numerics": "Meshes, time steps and parallel runs.",
    "outputs": "What is written.",
    "mesostructure": "A random planar stack of the scene's bundles, measured for φ* (2.18) and α (2.16).",
    "ensemble": "Many realizations or a sweep of the scene.",
}

REQUIRED_TABLES = ("mould", "charge", "press", "material")
#: tables given as arrays of tables (``[[charge]]``)
ARRAY_TABLES = ("charge",)
