"""The command-line convention of smcflow, defined once (shared option decorators).

Every sub-command uses these, so that a flag means the same everywhere:

``--json FILE``   write the command's JSON document to FILE; ``-`` prints it on stdout. FILE must
                  be a file path (not a folder) whose parent can be created; an existing file is
                  replaced only when smcflow wrote it (a JSON object whose ``written_by`` is
                  ``"smcflow ..."``, which :func:`write_json` puts in every document).
``--card FILE``   a material card (TOML); an existing file is replaced only when its first line is
                  smcflow's ``# smcflow material card`` mark (never a scene or a hand-written card).
``--out DIR``     the results folder of a command that writes several files. It must not be a
                  file, nor lie under one, and must be writable. Files smcflow did not write
                  there are never deleted or overwritten.
``--quiet``       no progress bar and no table; errors are still printed.
quantities        every length, speed, mass, density, viscosity ... option takes a bare number in
                  SI units or a number with a unit suffix (``6.4mm``, ``95g``, ``0.5mm/s``,
                  ``1000Pa.s``), and is range-checked by :func:`smcflow.quantities.check`
                  ("50 looks like millimetres: write 0.05 or 50mm").
``--seed N``      a whole number ≥ 0.
``--allow-large`` run although the size estimate exceeds what this machine has: memory over 80 % of
                  the available memory, or a time estimate (a rough cost model per command, stated in
                  the message) over a day.
counts            ``--n``, ``realizations`` ...: a whole number; ``1e8`` is read as 100000000.

A mistake in any of them is one ``error:`` line naming the option and the fix, before any work
starts (:func:`smcflow.cli.main.main`).
"""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import click

from smcflow.errors import InputError
from smcflow.ownership import JSON_MARK, missing_mark, written_by_smcflow
from smcflow.quantities import QuantityError, check, describe

__all__ = ["Quantity", "OutputFile", "OutputDir", "quantity", "json_option", "out_option", "quiet_option",
           "seed_option", "allow_large_option", "write_json", "Count",
           "PLOT_SUFFIXES", "InputPath", "input_files"]

#: The prefix of data shipped with smcflow (``smcflow:records/samples.csv``), as in scene files.
SHIPPED = "smcflow:"


def _shipped(value: str) -> list[Path]:
    """The files of ``smcflow:REL`` under ``smcflow/data/`` (REL may be a glob pattern)."""
    from smcflow.scenes.scene import is_pattern, matching_files

    target, found = matching_files(value)
    if not found:
        raise InputError(f"{value}: no file shipped with smcflow matches it (under {target.parent})"
                         if is_pattern(target) else f"{value}: no such file ships with smcflow ({target})")
    return found


class InputPath(click.Path):
    """An input file: a path, or ``smcflow:REL`` for data shipped with smcflow, so that examples
    run from any folder."""

    def convert(self, value, param, ctx):
        if isinstance(value, str) and value.startswith(SHIPPED):
            try:
                found = _shipped(value)
            except InputError as e:
                self.fail(str(e), param, ctx)
            if len(found) != 1:
                self.fail(f"{value}: names {len(found)} files; give one", param, ctx)
            return found[0]
        return super().convert(value, param, ctx)


def input_files(ctx, param, values) -> tuple[Path, ...]:
    """Callback of a ``FILES...`` argument: each value a path, or ``smcflow:REL`` with an optional
    glob pattern (``smcflow:records/LF-SMC-30_0.5mm_s/3*.csv``) expanded here."""
    out: list[Path] = []
    for v in values:
        if str(v).startswith(SHIPPED):
            try:
                out.extend(_shipped(str(v)))
            except InputError as e:
                raise click.BadParameter(str(e), ctx=ctx, param=param) from None
        else:
            out.append(Path(v))
    return tuple(out)


#: File types matplotlib writes without extra packages.
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff", ".webp")


class Quantity(click.ParamType):
    """A physical quantity: bare SI number or number with a unit suffix, range-checked."""

    name = "quantity"

    def __init__(self, kind: str, **limits):
        self.kind, self.limits = kind, limits

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            return value
        try:
            return check("", value, self.kind, **self.limits)
        except QuantityError as e:
            self.fail(e.reason, param, ctx)

    def get_metavar(self, param, ctx=None):
        return "VALUE"


def _writable_parent(path: Path) -> str | None:
    """Why a file or folder cannot be created at ``path`` (None when it can)."""
    p = path.absolute()
    for anc in [p, *p.parents]:
        if anc.exists():
            if anc != p and not anc.is_dir():
                return f"{anc} is a file, not a folder"
            target = anc if anc.is_dir() else anc.parent
            if not os.access(target, os.W_OK | os.X_OK):
                return f"{target} is not writable (read-only or no permission)"
            return None
    return None


def _claim(path: Path, param, ctx) -> None:
    """Refuse ``path`` if another output file of the same command already names it (the second
    write would replace the first); the option declared later is the one named."""
    if ctx is None or param is None:
        return
    params = ctx.command.params
    for other in params:
        q = ctx.params.get(other.name) if other is not param and isinstance(other.type, OutputFile) else None
        if isinstance(q, Path) and q.resolve() == path.resolve():
            (first, _), (second, value) = sorted(((other, q), (param, path)), key=lambda pv: params.index(pv[0]))
            raise InputError(f"{second.opts[0]}: {value} is also the file of {first.opts[0]}; the second would "
                             f"replace the first: give each its own file")


class OutputFile(click.ParamType):
    """An output file: ``-`` (stdout, when ``dash``), else a path that is not a folder, whose parent
    is (or can be made) a writable folder, with one of ``suffixes`` when given. An existing file is
    replaced only if it has one of ``replace`` suffixes and, for the suffixes smcflow marks, if
    smcflow wrote it (:func:`smcflow.ownership.missing_mark`, the one place of the marks), or, when
    ``replace`` is one kind of file, if it is such a file smcflow wrote under another name (a JSON
    summary named ``out.txt`` by an earlier ``--json out.txt``). Two output files of one command
    may not be the same file."""

    name = "file"

    def __init__(self, dash: bool = False, suffixes: tuple[str, ...] = (), replace: tuple[str, ...] | None = None):
        self.dash, self.suffixes, self.replace = dash, suffixes, replace

    def convert(self, value, param, ctx):
        if isinstance(value, Path):
            value = str(value)
        if self.dash and value == "-":
            return "-"
        if not value:
            self.fail("expected a file name, got an empty one", param, ctx)
        if value.startswith("-"):
            self.fail(f"expected a file name{' (or - for stdout)' if self.dash else ''}, got the option "
                      f"{value!r}; give the file name right after the flag", param, ctx)
        p = Path(value)
        if p.is_dir() or value.endswith(("/", os.sep)):
            self.fail(f"{value} is a folder; give a file name, e.g. {Path(value) / 'out.json'}"
                      if not self.suffixes else f"{value} is a folder; give a file name", param, ctx)
        if self.suffixes and p.suffix.lower() not in self.suffixes:
            self.fail(f"{value}: unknown file type {p.suffix or '(none)'!r}; expected one of "
                      + ", ".join(self.suffixes), param, ctx)
        if (p.exists() and self.replace is not None and p.suffix.lower() not in self.replace
                and not (len(self.replace) == 1 and written_by_smcflow(p, suffix=self.replace[0]))):
            self.fail(f"{value} exists and is not a {'/'.join(self.replace)} file: smcflow does not overwrite "
                      "it; give a new file name", param, ctx)
        lacks = missing_mark(p) if p.exists() and self.replace is not None else None
        if lacks:
            self.fail(f"{value} exists and was not written by smcflow ({lacks}): smcflow does not overwrite "
                      f"it; give a new file name, or remove {value} yourself", param, ctx)
        why = _writable_parent(p)
        if why:
            self.fail(f"cannot write {value}: {why}", param, ctx)
        _claim(p, param, ctx)
        return p

    def get_metavar(self, param, ctx=None):
        return "FILE"


class OutputDir(click.ParamType):
    """A results folder: not a file, not under a file, writable (created when missing)."""

    name = "dir"

    def convert(self, value, param, ctx):
        if isinstance(value, Path):
            value = str(value)
        if value.startswith("-"):
            self.fail(f"expected a folder name, got the option {value!r}", param, ctx)
        p = Path(value)
        if p.exists() and not p.is_dir():
            self.fail(f"{value} is a file; give a folder for the results", param, ctx)
        why = _writable_parent(p)
        if why:
            self.fail(f"cannot write results in {value}: {why}; choose another --out folder", param, ctx)
        return p

    def get_metavar(self, param, ctx=None):
        return "DIR"


def quantity(*decls: str, kind: str, help: str = "", **kw):
    """A quantity option of ``kind`` (see :data:`smcflow.quantities.KINDS`); its help text ends with
    the unit rule ("m, or with a unit (mm, cm, ...)")."""
    limits = {k: kw.pop(k) for k in ("low", "high", "allow_zero") if k in kw}
    text = (help.rstrip(".") + ". " if help else "") + f"[{describe(kind)}]"
    return click.option(*decls, type=Quantity(kind, **limits), help=text, **kw)


def json_option(help: str = "Write the JSON document to FILE (- for stdout).", required: bool = False):
    """``--json FILE`` (``-`` for stdout); the value is passed as ``json_out`` (Path, ``"-"`` or None)."""
    return click.option("--json", "json_out", type=OutputFile(dash=True, replace=(".json",)),
                        default=None, required=required, help=help)


def out_option(help: str = "Results folder.", required: bool = False, default=None, show_default: bool = False):
    """``--out DIR``: the results folder, passed as ``out_dir`` (Path or None)."""
    return click.option("--out", "out_dir", type=OutputDir(), required=required, default=default,
                        show_default=show_default, help=help)


def quiet_option(help: str = "No progress bar and no table."):
    """``--quiet``, passed as ``quiet``."""
    return click.option("--quiet", is_flag=True, help=help)


def seed_option(default: int = 0, help: str = "Seed of the random generator (a whole number ≥ 0)."):
    """``--seed N``, N ≥ 0."""
    return click.option("--seed", type=Count(0, 2 ** 63 - 1), default=default, show_default=True,
                        help=help)


def allow_large_option():
    """``--allow-large``: run although the size estimate exceeds the machine."""
    return click.option("--allow-large", is_flag=True,
                        help="Run although the job looks too large for this machine: its memory estimate "
                             "above 80 % of the memory available, or its time estimate above a day on one core.")


def write_json(doc, target) -> str:
    """Write ``doc`` as JSON to ``target`` (a path, or ``"-"`` for stdout); returns where it went.

    A dict document gets ``"written_by": "smcflow VERSION"`` first, so that a later ``--json`` to
    the same file knows it may replace it (:func:`written_by_smcflow`)."""
    if isinstance(doc, dict) and JSON_MARK[0] not in doc:
        from smcflow import __version__
        doc = {JSON_MARK[0]: f"{JSON_MARK[1]} {__version__}", **doc}
    text = json.dumps(doc, indent=2, ensure_ascii=False)
    if target == "-" or target is None:
        click.echo(text)
        return "stdout"
    p = Path(target)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text + "\n", encoding="utf-8")
    return str(p)


class Count(click.IntRange):
    """A whole number from ``minimum`` to ``maximum`` (None: no bound): ``600``, or a float that is a
    whole number (``1e8``). The help shows the range, as click's ``IntRange`` does."""

    name = "count"

    def __init__(self, minimum: int = 0, maximum: int | None = None):
        super().__init__(min=minimum, max=maximum)

    def convert(self, value, param, ctx):
        if isinstance(value, int) and not isinstance(value, bool):
            n = value
        else:
            text = str(value).strip().replace("_", "")
            try:
                n = int(text)
            except ValueError:
                try:
                    f = float(text)
                except ValueError:
                    self.fail(f"expected a whole number {self._range()}, got {value!r}", param, ctx)
                if not (f == f and abs(f) != float("inf") and f.is_integer()):
                    self.fail(f"expected a whole number {self._range()}, got {value!r}", param, ctx)
                n = int(f)
        if n < self.min or (self.max is not None and n > self.max):
            self.fail(f"expected a whole number {self._range()}, got {value!r}", param, ctx)
        return n

    def _range(self) -> str:
        return f"≥ {self.min}" if self.max is None else f"from {self.min} to {self.max}"

    def get_metavar(self, param, ctx=None):
        return "N"


def stdout_is_json(json_out) -> bool:
    """Whether the JSON document goes to stdout (then nothing else may be printed there)."""
    return json_out == "-"


def echo(msg: str, quiet: bool = False, json_out=None) -> None:
    """A human-readable line: on stdout, or on stderr when the JSON document takes stdout."""
    if not quiet:
        click.echo(msg, err=stdout_is_json(json_out) or not sys.stdout)
