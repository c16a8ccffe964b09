"""The one object of an OpenFOAM case folder: its time folders, processor folders, logs, and what
smcflow may delete in it.

Every module of :mod:`smcflow.foam` that lists time folders, finds a write time, names a log,
reads the run's start and end times or clears an earlier case goes through :class:`Case`:
the runner (:mod:`smcflow.foam.runner`), the gap-resolved squeeze (:mod:`smcflow.foam.squeeze`),
the gap-averaged solver (:mod:`smcflow.foam.hele_shaw`) and the result readers
(:mod:`smcflow.foam.results`).

Time folders are those of PyFoam's :class:`PyFoam.RunDictionary.SolutionDirectory` (tested on
the Debian OpenFOAM v1912 cases of smcflow: serial, decomposed ``processorN``, times such as
``1e-05``), with three guards of its own: only folders count (PyFoam also lists a *file* with a
numeric name), only finite numbers (``nan`` and ``inf`` parse as floats), and a fresh scan every
call (PyFoam caches its scan by the folder's ctime, in whole seconds, so a time written in the
same second would be missed). Processor folders are the real folders that ``_PROCESSOR`` names
(``processorN``, collated ``processorsN``), one rule for listing and for clearing.

Ownership (docs/design.md §7): smcflow never deletes what it did not write. :meth:`Case.clear`
deletes only the entries a case of smcflow and OpenFOAM hold (``system``, ``constant``, time
folders, ``log.*`` files, ``processorN`` folders, ``postProcessing``, ``VTK``, ``case.foam``, ``dynamicCode``,
the mark) and refuses, deleting nothing, when the folder holds anything else.
"""
from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

from smcflow.errors import InputError

__all__ = ["Case", "CASE_ENTRIES", "time_folders"]

#: What smcflow and OpenFOAM write at the top of a case (besides time folders, ``log.*`` files and
#: ``processorN`` folders): only these are ever deleted.
CASE_ENTRIES = ("constant", "system", "postProcessing", "VTK", "case.foam", "dynamicCode")


#: ``processorN`` (decomposed) and ``processorsN`` / ``processorsN_A-B`` (collated) folders.
_PROCESSOR = re.compile(r"(processors?)(\d+)(_\d+-\d+)?")


def _is_processor_dir(p: Path) -> bool:
    """Whether ``p`` is a processor folder (:data:`_PROCESSOR`, a real folder, not a link)."""
    return _PROCESSOR.fullmatch(p.name) is not None and p.is_dir() and not p.is_symlink()


def _processor_order(p: Path) -> tuple[str, int, str]:
    """Sort key of a processor folder: ``processorN`` by N, then the collated ``processorsN``."""
    kind, n, span = _PROCESSOR.fullmatch(p.name).groups()
    return kind, int(n), span or ""


def _number(name: str) -> float | None:
    try:
        v = float(name)
    except ValueError:
        return None
    return v if math.isfinite(v) else None


def time_folders(folder: str | Path) -> list[tuple[float, Path]]:
    """``(time, path)`` of the sub-folders of ``folder`` named by a number, sorted by it: the time
    folders of a case, or of a function object's output (``postProcessing/forces/0``).
    An absent folder has none."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    from PyFoam.RunDictionary.SolutionDirectory import SolutionDirectory

    names = SolutionDirectory(str(folder), archive=None, paraviewLink=False).getTimes()
    out = [(_number(n), folder / n) for n in names]
    return [(t, p) for t, p in out if t is not None and p.is_dir()]


class Case:
    """An OpenFOAM case folder.

    Parameters
    ----------
    path : str or Path
        The case folder (it need not exist yet).
    mark : str, optional
        Name of the file that says smcflow wrote the case (e.g. ``.smcflow-squeeze-case``);
        it counts as a case entry for :meth:`clear`.
    """

    def __init__(self, path: str | Path, mark: str | None = None):
        self.path = Path(path)
        self.mark = mark

    def __repr__(self) -> str:
        return f"Case({str(self.path)!r})"

    def __fspath__(self) -> str:
        return str(self.path)

    # layout -----------------------------------------------------------------------
    @property
    def control_dict(self) -> Path:
        """``system/controlDict``."""
        return self.path / "system" / "controlDict"

    def checked(self) -> "Case":
        """This case with an absolute path, if it is a case folder with ``system/controlDict``.

        Raises
        ------
        InputError
            The folder or its ``system/controlDict`` is missing.
        """
        case = Case(self.path.resolve(), self.mark)
        if not case.path.is_dir():
            raise InputError(f"case folder {case.path} does not exist")
        if not case.control_dict.is_file():
            raise InputError(f"case folder {case.path}: expected the file system/controlDict")
        return case

    def log(self, application: str) -> Path:
        """The log file of an application run in this case: ``log.<application>``."""
        return self.path / f"log.{application}"

    def logs(self) -> list[Path]:
        """The ``log.*`` files of the case, sorted by name."""
        return sorted(self.path.glob("log.*")) if self.path.is_dir() else []

    # time and processor folders -----------------------------------------------------
    def times(self) -> list[tuple[float, Path]]:
        """``(time, folder)`` of the case's time folders, sorted by time (``0`` included)."""
        return time_folders(self.path)

    def time_names(self) -> list[str]:
        """Names of the time folders as OpenFOAM wrote them (``"0"``, ``"1e-05"``), sorted by time."""
        return [p.name for _, p in self.times()]

    def time_dir(self, time: float) -> Path | None:
        """The time folder of ``time`` (to 1e-9 relative), or None."""
        for t, p in self.times():
            if abs(t - time) <= 1e-9 * max(1.0, abs(time)):
                return p
        return None

    def write_times(self, field: str) -> list[float]:
        """Times after the initial one at which ``field`` was written (a reconstructed case)."""
        return [t for t, p in self.times() if t > 0 and (p / field).is_file()]

    def processor_dirs(self) -> list[Path]:
        """The ``processorN`` folders (and the collated ``processorsN``, ``processorsN_A-B``) of a
        decomposed case, by number: the folders that :meth:`clear` counts as processor folders."""
        if not self.path.is_dir():
            return []
        return sorted((p for p in self.path.iterdir() if _is_processor_dir(p)), key=_processor_order)

    def time_range(self) -> tuple[float, float]:
        """``(startTime, endTime)`` of ``system/controlDict``, s.

        Raises
        ------
        InputError
            The entries are missing or not numbers.
        """
        from smcflow.foam.dictionary import read_foam_dict   # dictionary.py clears through Case

        pf = read_foam_dict(self.control_dict)
        try:
            return float(pf["startTime"]), float(pf["endTime"])
        except (KeyError, TypeError, ValueError) as e:
            raise InputError(f"{self.control_dict}: expected numeric startTime and endTime entries ({e})") from e

    def last_complete_time(self, log=print) -> float:
        """The last complete write time (0 when none after the initial one), for a restart.

        A run stopped while writing leaves a last time folder with missing or truncated fields;
        such folders are renamed ``<time>.incomplete`` (OpenFOAM ignores non-numeric names;
        nothing the user wrote is deleted, only an earlier ``.incomplete`` of smcflow's own) so
        that ``startFrom latestTime`` picks the last folder whose fields are all there and end
        with OpenFOAM's closing comment line.
        """
        times = self.times()
        while len(times) > 1:
            t, d = times[-1]
            ref = _fields(times[-2][1]) if times[-2][0] > 0 else set()
            need = ref | (_fields(times[0][1]) if not ref else set())
            if _complete(d, need):
                return t
            target = d.with_name(d.name + ".incomplete")
            if target.exists():
                shutil.rmtree(target)
            d.rename(target)
            log(f"restart: time {d.name} was written incompletely; kept as {target.name}")
            times.pop()
        return times[-1][0] if times else 0.0

    # ownership ----------------------------------------------------------------------
    def _is_entry(self, p: Path) -> bool:
        name = p.name
        real_dir = p.is_dir() and not p.is_symlink()
        return (name in CASE_ENTRIES or name == self.mark
                or (name.startswith("log.") and p.is_file())                       # log.<application>
                or _is_processor_dir(p)                                             # decomposed case
                or (_number(name) is not None and real_dir))                        # a time folder

    def is_marked(self) -> bool:
        """Whether the case holds smcflow's mark (it wrote the case)."""
        return self.mark is not None and (self.path / self.mark).is_file()

    def write_mark(self, text: str) -> Path:
        """Write the mark that says smcflow wrote this case."""
        if self.mark is None:
            raise ValueError("this Case has no mark name")
        p = self.path / self.mark
        p.write_text(text)
        return p

    def unknown_entries(self) -> list[str]:
        """The names at the top of the folder that neither smcflow nor OpenFOAM writes in a case
        (the user's files): a case holding any of them is never cleared."""
        return sorted(p.name for p in self.path.iterdir() if not self._is_entry(p)) if self.path.is_dir() else []

    def foreign_entries(self) -> list[str]:
        """What smcflow may not replace here: every name when the case has a mark name but not the
        mark (the folder is the user's entirely), else :meth:`unknown_entries`."""
        if not self.path.is_dir():
            return []
        if self.mark is not None and not self.is_marked():
            return sorted(p.name for p in self.path.iterdir())
        return self.unknown_entries()

    def clear(self) -> None:
        """Delete what an earlier case wrote here (time folders, ``constant``, ``system``, logs,
        ``postProcessing``, ``VTK``, ``processorN``, ``case.foam``, the mark), and nothing else; a
        case with a mark name is cleared only when it holds the mark (smcflow wrote it).

        Raises
        ------
        InputError
            The path is a file, or the folder holds files smcflow did not write: nothing is deleted.
        """
        case = self.path
        if not case.is_dir():
            raise InputError(f"{case}: is a file; the OpenFOAM case needs a folder")
        unknown = self.unknown_entries()
        if unknown:
            raise InputError(f"{case}: holds files smcflow did not write ({', '.join(unknown[:3])}"
                             f"{', ...' if len(unknown) > 3 else ''}); smcflow never deletes them: move them "
                             "out, or give a new or empty folder")
        if self.foreign_entries():           # no unknown entry left: a mark name but not the mark
            raise InputError(f"{case}: holds an OpenFOAM case or files that smcflow did not write (no "
                             f"{self.mark} mark); smcflow never deletes them: move them out, or give a new "
                             "or empty folder")
        for p in case.iterdir():
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()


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
