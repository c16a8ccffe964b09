"""Running OpenFOAM utilities and solvers on a case, serial or with MPI, with live progress.

Every command writes its output to ``<case>/log.<name>`` (kept). A failed command raises
:class:`~smcflow.errors.OpenFOAMError` naming the case folder and the log and quoting the
``FOAM FATAL ERROR`` / ``FOAM FATAL IO ERROR`` block (or, for a crash without one, the signal
and the stack trace / last lines of the log). Nothing is deleted on failure.

Children die with their parent, whatever the signal: on Linux every command starts with
``prctl(PR_SET_PDEATHSIG)`` (:mod:`smcflow.children`; serial commands get SIGKILL, ``mpirun`` SIGTERM so that it stops its
ranks first), so a SIGTERM, SIGKILL or crash of smcflow leaves no solver running and writing. On
other systems (macOS, BSD) there is no such call: Ctrl-C and SIGTERM still stop the command (its
process group is signalled), a SIGKILL of smcflow does not. :func:`folder_lock` keeps two runs
out of one results folder (POSIX ``flock``; not on Windows).

Parallel runs (``parallel=N > 1``) write ``system/decomposeParDict`` (``simple``), run
``decomposePar -force``, ``mpirun -np N <solver> -parallel`` (as root with the Open MPI
variables of :data:`smcflow.foam.toolchain.MPI_ROOT_ENV`), then ``reconstructPar``.
"""
from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from smcflow.children import start_child
from smcflow.errors import InputError, OpenFOAMError
from smcflow.foam.case import Case
from smcflow.foam.dictionary import decompose_par_dict, read_foam_dict, write_foam_dict
from smcflow.foam.toolchain import Toolchain, find_toolchain
from smcflow.terminal import stderr_is_terminal

__all__ = ["RunResult", "run_utility", "run_solver", "fatal_message", "case_end_time", "folder_lock"]


class folder_lock:
    """Exclusive use of a results folder by one smcflow process (context manager).

    The lock is ``flock`` on ``<folder>/.smcflow.lock`` (the file stays; the lock goes with the
    process, also when it is killed). A second run on the same folder is refused with an
    :class:`~smcflow.errors.InputError` naming the process that holds it. Where ``fcntl`` is
    missing (Windows) nothing is locked.
    """

    def __init__(self, folder: str | Path, name: str = ".smcflow.lock"):
        self.folder, self.name, self._fh = Path(folder), name, None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:
            return self
        self.folder.mkdir(parents=True, exist_ok=True)
        path = self.folder / self.name
        fh = open(path, "a+", encoding="utf-8")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            fh.close()
            raise InputError(f"{self.folder}: in use by another smcflow run ({holder}); wait for it to end "
                             "or give another --out folder") from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()}, since {time.strftime('%Y-%m-%d %H:%M:%S')}\n")
        fh.flush()
        self._fh = fh
        return self

    def __exit__(self, *exc):
        if self._fh is not None:
            import fcntl
            fcntl.flock(self._fh, fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None
        return False


@dataclass(frozen=True)
class RunResult:
    """What a finished OpenFOAM command left behind.

    Attributes
    ----------
    case : Path
        The case folder.
    command : tuple of str
        The command line that ran.
    log : Path
        Its log file (``<case>/log.<name>``).
    wall_time_s : float
        Wall-clock duration in seconds.
    last_time : float or None
        Last simulated time seen in the log (``Time = ...``), for solvers.
    parallel : int
        Number of MPI ranks (1 = serial).
    """

    case: Path
    command: tuple[str, ...]
    log: Path
    wall_time_s: float
    last_time: float | None
    parallel: int


_FATAL_START = re.compile(r"^\s*(\[\d+\]\s*)?-->\s*FOAM FATAL (IO )?ERROR", re.MULTILINE)
_FATAL_END = re.compile(r"^\s*(\[\d+\]\s*)?FOAM (parallel run )?(exiting|aborting)", re.MULTILINE)
_TIME_RE = re.compile(r"^Time = ([-+0-9.eE]+)\s*$", re.MULTILINE)


def fatal_message(text: str) -> str | None:
    """The first ``FOAM FATAL (IO) ERROR`` block of an OpenFOAM log, or None.

    The block runs from the ``--> FOAM FATAL ...`` line to ``FOAM [parallel run] exiting`` or
    ``aborting`` (included), at most 60 lines; rank prefixes ``[n]`` of parallel runs are kept.
    """
    m = _FATAL_START.search(text)
    if not m:
        return None
    rest = text[m.start():]
    e = _FATAL_END.search(rest)
    block = rest[: e.end()] if e else rest
    lines = [ln.rstrip() for ln in block.strip("\n").splitlines()]
    return "\n".join(lines[:60])


def _crash_message(text: str, returncode: int) -> str:
    """Quote for a failure without a FATAL block: signal, stack trace, or the log's tail."""
    sig = ""
    code = -returncode if returncode < 0 else (returncode - 128 if returncode > 128 else 0)
    if code:
        try:
            sig = f"terminated by signal {signal.Signals(code).name}"
        except ValueError:
            pass
        else:
            if code == signal.SIGFPE:
                sig += (" (floating-point exception: the solution diverged or an input is "
                        "non-physical, e.g. a negative viscosity or a too large time step)")
            sig += "\n"
    lines = text.rstrip().splitlines()
    for i, ln in enumerate(lines):
        if "Foam::error::printStack" in ln or "Foam::sigFpe" in ln or "Foam::sigSegv" in ln:
            return sig + "\n".join(lines[max(0, i - 5): i + 15])
    return sig + "\n".join(lines[-25:])


def _log_tail(log: Path, nbytes: int = 2_000_000) -> str:
    """The end of a log (a fatal message is always near the end; logs can be very long)."""
    with open(log, "rb") as fh:
        fh.seek(0, os.SEEK_END)
        size = fh.tell()
        fh.seek(max(0, size - nbytes))
        return fh.read().decode(errors="replace")


def _check_case(case: str | Path) -> Path:
    return Case(case).checked().path


def case_end_time(case: str | Path) -> tuple[float, float]:
    """``(startTime, endTime)`` of a case, read from ``system/controlDict`` (:meth:`Case.time_range`)."""
    return Case(case).time_range()


def _execute(cmd: Sequence[str], case: Path, log: Path, env: dict[str, str], *,
             what: str, progress_total: tuple[float, float] | None = None,
             progress: bool = False, timeout: float | None = None, parallel: int = 1) -> RunResult:
    """Run ``cmd`` in ``case`` with output to ``log``; follow ``Time =`` lines for progress."""
    t0 = time.monotonic()
    env = dict(env, PWD=str(case))  # else OpenFOAM warns "PWD is not the cwd()" on every stack line
    last: float | None = None
    bar = None
    plain = progress and progress_total is not None and not stderr_is_terminal()
    if plain:
        # a bar redrawn with carriage returns would fill a log file: plain lines when not a terminal
        import sys
        print(f"{what} t={progress_total[0]:g}/{progress_total[1]:g} s: started", file=sys.stderr, flush=True)
    if progress and progress_total is not None and not plain:
        from tqdm import tqdm
        start, end = progress_total
        bar = tqdm(total=max(end - start, 0.0), desc=f"{what} t={start:g}/{end:g} s",
                   leave=False, bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")
    with open(log, "w") as out:
        try:
            # mpirun gets SIGTERM when smcflow dies, so that it stops its ranks; others SIGKILL
            sig = signal.SIGTERM if parallel > 1 else signal.SIGKILL
            proc = start_child(cmd, sig, cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT,
                               start_new_session=True)
        except OSError as e:
            if bar is not None:
                bar.close()
            raise OpenFOAMError(f"{what}: cannot start {cmd[0]}: {e}", case_dir=str(case), log=str(log))
    try:
        with open(log, errors="replace") as follow:
            buf = ""
            while True:
                rc = proc.poll()
                chunk = follow.read()
                if chunk:
                    buf = (buf + chunk)[-4096:]
                    times = _TIME_RE.findall(buf)
                    if times:
                        try:
                            last = float(times[-1])
                        except ValueError:
                            pass
                        buf = buf[buf.rfind("Time = "):]
                        buf = buf[buf.find("\n") + 1:] if "\n" in buf else buf
                        if bar is not None and last is not None:
                            bar.n = min(max(last - progress_total[0], 0.0), bar.total)  # type: ignore[index]
                            bar.set_description_str(f"{what} t={last:g}/{progress_total[1]:g} s",  # type: ignore[index]
                                                    refresh=False)
                            bar.refresh()
                if rc is not None:
                    break
                if timeout is not None and time.monotonic() - t0 > timeout:
                    os.killpg(proc.pid, signal.SIGTERM)
                    try:
                        proc.wait(10)
                    except subprocess.TimeoutExpired:
                        os.killpg(proc.pid, signal.SIGKILL)
                        proc.wait()
                    raise OpenFOAMError(f"{what} did not finish within {timeout:g} s (killed)",
                                        case_dir=str(case), log=str(log))
                time.sleep(0.1)
    except KeyboardInterrupt:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait()
        raise
    finally:
        if bar is not None:
            bar.close()
    if plain:
        import sys
        print(f"{what} t={last if last is not None else progress_total[0]:g}/{progress_total[1]:g} s: "
              f"ended (exit code {proc.returncode})", file=sys.stderr, flush=True)
    text = _log_tail(log)
    fatal = fatal_message(text)
    if proc.returncode != 0 or fatal:
        raise OpenFOAMError(f"{what} failed (exit code {proc.returncode}): {' '.join(cmd)}",
                            case_dir=str(case), log=str(log),
                            fatal=fatal or _crash_message(text, proc.returncode))
    return RunResult(case=case, command=tuple(cmd), log=log, wall_time_s=time.monotonic() - t0,
                     last_time=last, parallel=parallel)


def _ensure_decomposition(case: Path, parallel: int, method: str) -> None:
    """Keep the case's own decomposeParDict if it is for ``parallel`` ranks, else write one."""
    path = case / "system" / "decomposeParDict"
    if path.is_file():
        try:
            if int(read_foam_dict(path)["numberOfSubdomains"]) == parallel:
                return
        except (InputError, KeyError, TypeError, ValueError):
            pass
    write_foam_dict(path, decompose_par_dict(parallel, method))


def run_utility(case: str | Path, name: str, args: Sequence[str] = (),
                toolchain: Toolchain | None = None, *, log_name: str | None = None,
                timeout: float | None = None) -> RunResult:
    """Run an OpenFOAM utility (blockMesh, decomposePar, foamToVTK, ...) in ``case``.

    Parameters
    ----------
    case : path
        Case folder (must hold ``system/controlDict``).
    name : str
        Application name, looked up on the toolchain's run ``PATH``.
    args : sequence of str
        Extra command-line arguments.
    toolchain : Toolchain, optional
        Default :func:`smcflow.foam.toolchain.find_toolchain`.
    log_name : str, optional
        Log file name inside the case (default ``log.<name>``).
    timeout : float, optional
        Seconds after which the utility is killed and an error raised.

    Returns
    -------
    RunResult

    Raises
    ------
    InputError
        When the case folder or its ``system/controlDict`` is missing.
    OpenFOAMError
        When the utility is missing or fails; quotes OpenFOAM's fatal message.
    """
    case = _check_case(case)
    tc = toolchain or find_toolchain()
    exe = tc.require(name)
    log = case / log_name if log_name else Case(case).log(name)
    return _execute([str(exe), *map(str, args)], case, log, dict(tc.run_env), what=name,
                    timeout=timeout)


def run_solver(case: str | Path, solver: str, parallel: int = 1, progress: bool = True,
               end_time: float | None = None, toolchain: Toolchain | None = None, *,
               args: Sequence[str] = (), method: str = "simple", reconstruct: bool = True,
               timeout: float | None = None) -> RunResult:
    """Run a solver on ``case``, serial or on ``parallel`` MPI ranks, with a progress bar.

    Parameters
    ----------
    case : path
        Case folder with mesh and initial fields.
    solver : str
        Solver name (stock, e.g. ``icoFoam``, or one of the project's in ``FOAM_USER_APPBIN``).
    parallel : int
        Number of MPI ranks; > 1 decomposes, runs ``mpirun -np N ... -parallel`` and
        reconstructs.
    progress : bool
        Show a tqdm bar of simulated time / end time, followed in the log's ``Time =`` lines.
    end_time : float, optional
        End time for the bar; default ``endTime`` of ``system/controlDict``.
    toolchain : Toolchain, optional
        Default :func:`smcflow.foam.toolchain.find_toolchain`.
    args : sequence of str
        Extra solver arguments.
    method : str
        Decomposition method when the case has no ``system/decomposeParDict`` for ``parallel``
        ranks: ``"simple"`` (default; splits along x) or ``"scotch"`` (not with Debian's
        package, whose Scotch decomposition library is a stub).
    reconstruct : bool
        Run ``reconstructPar`` after a parallel run.
    timeout : float, optional
        Seconds after which the solver is killed and an error raised.

    Returns
    -------
    RunResult
        Of the solver run (the log is ``<case>/log.<solver>``).

    Raises
    ------
    InputError
        For a missing case/controlDict or ``parallel < 1``.
    OpenFOAMError
        When a step fails; names the case folder and log and quotes the fatal message.
    """
    case = _check_case(case)
    if int(parallel) != parallel or parallel < 1:
        raise InputError(f"run_solver(parallel): expected an integer >= 1, got {parallel!r}")
    parallel = int(parallel)
    tc = toolchain or find_toolchain()
    exe = tc.require(solver)
    start, end = case_end_time(case)
    if end_time is not None:
        if not math.isfinite(end_time):
            raise InputError(f"run_solver(end_time): expected a finite time, got {end_time}")
        end = float(end_time)
    env = dict(tc.run_env)
    log = Case(case).log(solver)
    if parallel == 1:
        return _execute([str(exe), *map(str, args)], case, log, env, what=solver,
                        progress_total=(start, end), progress=progress, timeout=timeout)
    if tc.mpirun is None:
        raise OpenFOAMError("mpirun not found; install Open MPI (Debian: apt-get install openmpi-bin)",
                            case_dir=str(case))
    _ensure_decomposition(case, parallel, method)
    run_utility(case, "decomposePar", ["-force"], tc, timeout=timeout)
    # shared-memory single-copy (CMA) is often forbidden in containers; the copy-in/out
    # path is as fast for these message sizes and avoids a warning per message
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    cmd = [str(tc.mpirun), "-np", str(parallel), str(exe), "-parallel", *map(str, args)]
    res = _execute(cmd, case, log, env, what=f"{solver} ({parallel} MPI ranks)",
                   progress_total=(start, end), progress=progress, timeout=timeout,
                   parallel=parallel)
    if reconstruct:
        run_utility(case, "reconstructPar", [], tc, timeout=timeout)
    return res
