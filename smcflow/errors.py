"""The named errors of smcflow.

Every message says what was expected, what came, and what to do (docs/design.md §5.6).
"""
from __future__ import annotations

__all__ = ["SmcflowError", "InputError", "ConvergenceError", "OpenFOAMError"]


class SmcflowError(Exception):
    """Base class of all errors raised on purpose by smcflow."""


class InputError(SmcflowError, ValueError):
    """A parameter, file, line or column does not hold what was expected."""


class ConvergenceError(SmcflowError, RuntimeError):
    """A numerical procedure did not reach its tolerance or its target."""


class OpenFOAMError(SmcflowError, RuntimeError):
    """An OpenFOAM utility or solver failed, or the toolchain is missing.

    Parameters
    ----------
    message : str
        What failed and what to do.
    case_dir : str or None
        The case folder, kept for inspection.
    log : str or None
        Path of the log file of the failed command.
    fatal : str or None
        The ``FOAM FATAL ERROR`` text quoted from the log.
    """

    def __init__(self, message: str, case_dir: str | None = None, log: str | None = None,
                 fatal: str | None = None):
        parts = [message]
        if case_dir:
            parts.append(f"case kept in: {case_dir}")
        if log:
            parts.append(f"log: {log}")
        if fatal:
            parts.append("OpenFOAM said:\n" + fatal)
        super().__init__("\n".join(parts))
        self.case_dir = case_dir
        self.log = log
        self.fatal = fatal
