"""smcflow: statistical-mechanics visco-friction modelling of SMC compression moulding.

Layers (docs/design.md §2): ``geometry`` and ``mesostructure`` (Ch. 2), ``compaction`` and
``statmech`` (Ch. 3), ``rheology`` and ``calibration`` (Ch. 4–5), ``plane`` (outlines and plane
meshes of the mould), ``foam`` (OpenFOAM), ``scenes`` (user-facing scene files), ``cli`` (the
``smcflow`` command).
"""
from smcflow.errors import ConvergenceError, InputError, OpenFOAMError, SmcflowError

__version__ = "0.1.0"
__all__ = ["InputError", "ConvergenceError", "OpenFOAMError", "SmcflowError", "__version__"]
