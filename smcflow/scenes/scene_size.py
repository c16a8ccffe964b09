"""The size of a scene's run, checked before any work starts, by the CLI and the Python API alike.

:func:`check_scene_size` estimates, for the chosen level, the gap-averaged plane mesh (cells,
memory, time: :func:`smcflow.job_size.check_plane_cells`), the realizations of an ensemble and of
the mesostructure, and refuses beyond the machine unless ``allow_large``. :func:`run_scene` and
:func:`run_ensemble` call it, so ``smcflow run`` and a script get the same refusal.
"""
from __future__ import annotations

from smcflow.job_size import check_plane_cells, check_size
from smcflow.scenes._hele_shaw import plane_cell_size

__all__ = ["check_scene_size", "RUN_COST"]

#: Rough cost of one solve of a scene by level, on one core: (seconds, bytes kept per ensemble member).
#: The hele-shaw level is estimated from its plane mesh (check_plane_cells).
RUN_COST = {"analytic": (0.05, 1e5), "hele-shaw": (None, 1e5), "resolved": (600.0, 1e5)}


def check_scene_size(scene, level: str, allow_large: bool = False, runs: int = 1) -> None:
    """Refuse a run of ``scene`` at ``level`` (``runs`` times: an ensemble) too large for this machine.

    Parameters
    ----------
    scene : Scene
    level : str
        The fidelity level chosen (:func:`smcflow.scenes.fidelity.choose_fidelity`).
    allow_large : bool
        Start anyway (``--allow-large``).
    runs : int
        Solves of the scene: its ensemble's realizations, or 1.

    Raises
    ------
    InputError
        With the memory and time estimates and how to make the run smaller.
    """
    if level == "hele-shaw":
        check_plane_cells(scene.mould.area, plane_cell_size(scene), allow_large, runs=runs)
    seconds, kept = RUN_COST.get(level, (0.05, 1e5))
    if runs > 1:
        check_size(f"[ensemble] realizations = {runs}", kept * runs, allow_large,
                   seconds=None if seconds is None else seconds * runs,
                   model=f"~{seconds:g} s per {level} run" if seconds is not None else "",
                   hint="use fewer realizations")
    meso = getattr(scene, "mesostructure", None)
    if meso is not None and meso.realizations > 1:
        per = 0.1 + 2e-5 * meso.bundles
        check_size(f"[mesostructure] realizations = {meso.realizations} of {meso.bundles} bundles",
                   2e3 * meso.bundles + 1e3 * meso.realizations, allow_large, seconds=per * meso.realizations,
                   model="~0.1 s + 20 µs per bundle per realization", hint="use fewer realizations")
