"""Whether progress bars may be drawn: only on a terminal.

Off a terminal (a log file, CI, a pipe) a tqdm bar would fill the output with carriage returns,
so every bar of smcflow is shown only when stderr is a terminal; the commands print plain step
lines either way.
"""
from __future__ import annotations

import sys

__all__ = ["stderr_is_terminal"]


def stderr_is_terminal() -> bool:
    """Whether stderr is a terminal (False for a closed or replaced stream)."""
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False
