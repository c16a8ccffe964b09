"""The scene that re-simulates a calibrated press record with OpenFOAM (``smcflow calibrate --check``).

The closed-form round trip (:mod:`smcflow.calibration.round_trip`) re-simulates a record along its
own gap history; this scene does the same at the field level: the record's charge (the fitted h0 and
R0, Eqs. (4.6)–(4.7)) as a disc centred on disc platens larger than its final radius, closed along
the record's own (gap, speed) history (:meth:`smcflow.press.Press.from_gap_history`) to the last
gap of its flow phase, with the card of its own fit, without segregation (the calibration assumes
none, (4.9)), at the gap-averaged level (the gap-resolved solver runs constant speeds only).
``smcflow run NAME_scene.toml --out DIR`` then writes the force history to compare with the record.
"""
from __future__ import annotations

import numpy as np

from smcflow.ownership import SCENE_MARK
from smcflow.press import Press

__all__ = ["record_scene_text", "MOULD_MARGIN"]
#: Platen radius / the charge's final radius R0 √(h0/h_end).
MOULD_MARGIN = 1.25


def record_scene_text(name: str, card_file: str, h0: float, R0: float, press: Press,
                      source: str = "") -> str:
    """TOML text of the re-simulation scene of one record (SI units).

    Parameters
    ----------
    name : str
        The record's name (the scene's name).
    card_file : str
        The card of the record's own fit, relative to the scene file.
    h0, R0 : float
        Thickness and radius of the charge at the start of the flow, m.
    press : Press
        The record's closing (a speed profile against the gap, ending at its last flow gap).
    source : str
        The record's file, for the scene's description.
    """
    final_radius = R0 * np.sqrt(h0 / press.final_gap)
    pairs = ",\n    ".join(f"[{g:.9g}, {v:.9g}]" for g, v in press.speed_profile)
    desc = f"re-simulation of record {name}" + (f" ({source})" if source else "") + " along its own gap history"
    return f"""{SCENE_MARK}, written by `smcflow calibrate --check`: {desc}. SI units.
# Run it with `smcflow run THIS_FILE --out DIR`; compare DIR/force.csv with the record's *_check.csv.

[scene]
name = {_toml_str(name)}
description = {_toml_str(desc)}

[mould]                 # disc platens {MOULD_MARGIN:g}x the final charge radius
shape = "disc"
radius = {MOULD_MARGIN * final_radius:.9g}

[[charge]]              # the record's charge at the start of its flow phase (fitted h0, R0)
shape = "disc"
radius = {R0:.9g}
plies = 1
ply_thickness = {h0:.9g}

[press]                 # the record's own closing: (gap m, speed m/s), means over gap bins
speed_profile = [
    {pairs},
]
final_gap = {press.final_gap:.9g}

[material]
card = {_toml_str(card_file)}
segregation = false     # the calibration assumes none (4.9)

[fidelity]
level = "hele-shaw"     # the gap-resolved solver runs constant speeds only

[outputs]
vtk = true
plots = true
"""


def _toml_str(s: str) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'
