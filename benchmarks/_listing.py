"""Where the thesis's own code is: the Python listing of its Appendix I, the baseline the
compaction and stacking benchmarks run side by side with smcflow.

The listing is the thesis author's code and is not distributed with smcflow: give the path of a
transcription with ``SMCFLOW_THESIS_LISTING=/path/to/thesis_appendix_I.py`` (the benchmarks that
run it say so and stop when it is not set; ``benchmarks/baselines/thesis_stacking.py`` is the
project's own transcription of its stacking part).
"""
from __future__ import annotations

import os
from pathlib import Path

ENV = "SMCFLOW_THESIS_LISTING"


def thesis_listing() -> Path | None:
    """The listing's path from ``SMCFLOW_THESIS_LISTING``, or None when it is not set."""
    p = os.environ.get(ENV)
    return Path(p).expanduser() if p else None


def require_listing() -> Path:
    """The listing's path; stops the benchmark with the fix when it is not set or not a file."""
    p = thesis_listing()
    if p is None or not p.is_file():
        raise SystemExit(f"this benchmark runs the thesis's Appendix I listing side by side: set {ENV} to the path "
                         f"of its Python transcription" + (f" ({p} is not a file)" if p is not None else ""))
    return p
