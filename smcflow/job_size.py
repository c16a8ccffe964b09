"""The size of a job, estimated before any work starts: memory and time, refused beyond the machine.

Every command and every Python entry point that starts a large job (a stack, a compaction, a
squeeze case, a plane mesh, a scene run and its ensemble) passes :func:`check_size` with its own
estimate and cost model; beyond 80 % of the available memory or :data:`MAX_SECONDS` on one core
it is refused with both estimates, unless explicitly allowed (``--allow-large``,
``allow_large=True``). Bottom layer: it imports nothing from smcflow but :mod:`smcflow.errors`.
"""
from __future__ import annotations

import os

from smcflow.errors import InputError

__all__ = ["available_memory", "MAX_SECONDS", "check_size", "duration", "check_plane_cells",
           "PLANE_BYTES_PER_CELL", "PLANE_SECONDS_PER_CELL_STEP", "PLANE_STEPS"]


def available_memory() -> int:
    """Bytes of memory available to a new job (``MemAvailable`` of /proc/meminfo; elsewhere the
    physical memory)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 62


#: Longest run smcflow starts without ``--allow-large``, by its time estimate (s): a day.
MAX_SECONDS = 24 * 3600.0


def duration(seconds: float) -> str:
    """A duration in words: "45 s", "3.2 min", "2.5 h", "4 days"."""
    for unit, sec in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if seconds >= 2 * sec:
            return f"{seconds / sec:.3g} {unit}"
    return f"{seconds:.3g} s"


def check_size(what: str, estimate_bytes: float, allow: bool, *, seconds: float | None = None, model: str = "",
               hint: str = "") -> None:
    """Refuse a job whose memory estimate exceeds 80 % of the available memory, or whose time
    estimate exceeds :data:`MAX_SECONDS`, unless ``allow``.

    Parameters
    ----------
    what : str
        The job, e.g. "a stack of 100000000 bundles".
    estimate_bytes : float
        Memory estimate (bytes).
    allow : bool
        ``--allow-large`` (``allow_large=True``) was given.
    seconds : float, optional
        Time estimate (s) of the rough cost model ``model`` (stated in the message).
    model : str
        The cost model, e.g. "~2 µs per crossing".
    hint : str
        How to make the job smaller.

    Raises
    ------
    InputError
        With both estimates, the memory available, the cost model and the override (``--allow-large``).
    """
    if allow:
        return
    avail = available_memory()
    too_big = estimate_bytes > 0.8 * avail
    too_long = seconds is not None and seconds > MAX_SECONDS
    if not (too_big or too_long):
        return
    when = "" if seconds is None else (f" and about {duration(seconds)} on one core"
                                       + (f" ({model})" if model else "")
                                       + (f", more than the {duration(MAX_SECONDS)} smcflow starts unasked"
                                          if too_long else ""))
    raise InputError(f"{what} needs about {estimate_bytes / 1e9:.3g} GB of memory (this machine has "
                     f"{avail / 1e9:.3g} GB available){when}; {hint or 'make it smaller'}, or "
                     "pass --allow-large (allow_large=True from Python) to try anyway")


#: Rough cost of the gap-averaged solver (smcHeleShawFoam): bytes per cell, and seconds per cell and
#: time step on one core, with the number of time steps a plate run takes (order of magnitude).
PLANE_BYTES_PER_CELL, PLANE_SECONDS_PER_CELL_STEP, PLANE_STEPS = 3e3, 5e-6, 500


def check_plane_cells(area: float, cell_size: float, allow: bool, *, runs: int = 1) -> None:
    """Refuse a plane mesh of more cells than OpenFOAM can index, or than fit in memory (about
    3 kB per cell for the gap-averaged solver) or in a day (~5 µs per cell and time step, ~500
    steps), before any work starts; ``runs`` solves of it (an ensemble) multiply the time."""
    cells = area / cell_size ** 2
    if cells >= 2 ** 31 - 1:
        raise InputError(f"cell size {cell_size:g} m over {area:g} m² makes {cells:.3g} cells, beyond what "
                         "OpenFOAM can index (2³¹); use a larger cell size")
    check_size(f"{f'{runs} runs of ' if runs > 1 else ''}a plane mesh of {cells:.3g} cells (cell size {cell_size:g} m)",
               PLANE_BYTES_PER_CELL * cells, allow,
               seconds=runs * PLANE_SECONDS_PER_CELL_STEP * PLANE_STEPS * cells,
               model=f"~{PLANE_SECONDS_PER_CELL_STEP * 1e6:g} µs per cell and time step, ~{PLANE_STEPS} steps"
                     + (f", × {runs} runs" if runs > 1 else ""),
               hint="use a larger cell size" + (" or fewer realizations" if runs > 1 else ""))
