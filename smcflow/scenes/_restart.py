"""Restart of an interrupted OpenFOAM case from its last *complete* write time (internal).

A run stopped while writing leaves a last time folder with missing or truncated fields. Such
folders are renamed ``<time>.incomplete`` (OpenFOAM ignores non-numeric names; nothing is
deleted) so that ``startFrom latestTime`` picks the last folder whose fields are all there and
end with OpenFOAM's closing comment line.
"""
from __future__ import annotations

from pathlib import Path


def _times(case: Path) -> list[tuple[float, Path]]:
    out = []
    for p in case.iterdir():
        if p.is_dir():
            try:
                out.append((float(p.name), p))
            except ValueError:
                pass
    return sorted(out)


def _fields(d: Path) -> set[str]:
    return {f.name for f in d.iterdir() if f.is_file()}


def _complete(d: Path, names: set[str]) -> bool:
    for n in names:
        f = d / n
        if not f.is_file() or f.stat().st_size == 0:
            return False
        with open(f, "rb") as fh:
            fh.seek(max(0, f.stat().st_size - 200))
            tail = fh.read().decode("ascii", errors="replace").rstrip().splitlines()
        if not tail or not tail[-1].startswith("// *"):
            return False
    return True


def last_complete_time(case: str | Path, log=print) -> float:
    """The last complete write time of a case (0 when none after the initial one).

    Incomplete trailing time folders are renamed ``<time>.incomplete``.
    """
    case = Path(case)
    times = _times(case)
    while len(times) > 1:
        t, d = times[-1]
        ref = _fields(times[-2][1]) if times[-2][0] > 0 else set()
        need = ref | (_fields(times[0][1]) if not ref else set())
        if _complete(d, need):
            return t
        target = d.with_name(d.name + ".incomplete")
        if target.exists():
            import shutil
            shutil.rmtree(target)
        d.rename(target)
        log(f"restart: time {d.name} was written incompletely; kept as {target.name}")
        times.pop()
    return times[-1][0] if times else 0.0
