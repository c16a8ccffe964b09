"""Restart of an interrupted OpenFOAM case from its last *complete* write time (internal).

The rule (incomplete trailing time folders renamed ``<time>.incomplete``, nothing deleted) is
:meth:`smcflow.foam.case.Case.last_complete_time`, the one case object of smcflow.
"""
from __future__ import annotations

from pathlib import Path

from smcflow.foam.case import Case


def last_complete_time(case: str | Path, log=print) -> float:
    """The last complete write time of a case (0 when none after the initial one);
    see :meth:`Case.last_complete_time`."""
    return Case(case).last_complete_time(log=log)
