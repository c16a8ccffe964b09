"""Entry point of the ``smcflow`` command.

Sub-commands live one per module in ``smcflow/cli/``; each module exposes a click command
named ``command``. They are imported lazily so that ``smcflow --help`` stays fast and a
sub-command's heavy imports (numba, pyvista, OpenFOAM) are paid only when it runs.
"""
from __future__ import annotations

import errno
import importlib
import importlib.util
import re
import sys

import click

from smcflow.errors import SmcflowError

# sub-command name -> (module, one-line help)
_COMMANDS = {
    "doctor": ("smcflow.cli.doctor", "Check the OpenFOAM toolchain, compiled solvers, MPI and Python packages."),
    "bootstrap": ("smcflow.cli.bootstrap", "Install/locate OpenFOAM and build smcflow's solvers (cached)."),
    "squeeze": ("smcflow.cli.squeeze", "Squeeze flow of a charge between platens (analytic or OpenFOAM)."),
    "stack": ("smcflow.cli.stack", "Generate a random planar fibre-bundle stack and its descriptors."),
    "compact": ("smcflow.cli.compact", "Compact a stack with beam elements and unilateral contacts."),
    "records": ("smcflow.cli.records", "Show what smcflow reads from record files (columns, units, SI ranges)."),
    "calibrate": ("smcflow.cli.calibrate", "Fit the visco-friction model to squeeze-flow CSV records."),
    "material": ("smcflow.cli.material", "Material cards: build one from fitted parameters."),
    "mould": ("smcflow.cli.mould", "Fill a planar mould with the gap-averaged (Hele-Shaw) solver."),
    "scene": ("smcflow.cli.scene", "Scene files: write a commented template, check a scene."),
    "run": ("smcflow.cli.run", "Run a scene end to end: calibrate, choose the model, solve, post-process."),
    "demo": ("smcflow.cli.demo", "Run the embedded default job end to end."),
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx):
        return sorted(n for n, (mod, _) in _COMMANDS.items() if importlib.util.find_spec(mod) is not None)

    def get_command(self, ctx, name):
        if name not in _COMMANDS:
            return None
        module, _ = _COMMANDS[name]
        if importlib.util.find_spec(module) is None:
            return None
        return importlib.import_module(module).command

    def format_commands(self, ctx, formatter):
        rows = [(n, _COMMANDS[n][1]) for n in self.list_commands(ctx)]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(cls=_LazyGroup)
@click.version_option(package_name="smcflow")
def cli() -> None:
    """smcflow: SMC compression moulding from the fibre mesostructure to the press."""


_NO_ARGS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())


def _in_option_names(message: str, argv: list[str]) -> str:
    """An error of the library names its parameter as the Python API does (``phi_target: ...``);
    at the command line it names the sub-command's option instead (``--phi-target: ...``), when the
    user gave that option (a value derived from another option, say a tape's width from
    ``--shape tape:W``, keeps the library's name)."""
    name = next((a for a in argv if not a.startswith("-")), None)
    head = re.match(r"(\w+):", message)
    if name not in _COMMANDS or head is None:
        return message
    command = cli.get_command(None, name)
    for p in getattr(command, "params", ()):
        if isinstance(p, click.Option) and p.name == head.group(1):
            given = any(a == o or a.startswith(o + "=") for a in argv for o in p.opts)
            return p.opts[0] + message[head.end(1):] if given else message
    return message


def main(argv: list[str] | None = None) -> None:
    """Run the CLI. An ordinary mistake is printed as one ``error:`` line naming the option, key or
    path and the fix, never as a traceback: smcflow's own errors and a bad option (exit 2), a file
    that cannot be read or written (exit 1), memory exhausted (exit 1), Ctrl-C (exit 130)."""
    try:
        rv = cli.main(args=argv, prog_name="smcflow", standalone_mode=False)   # also as python -m smcflow.cli
    except (click.exceptions.Abort, KeyboardInterrupt):
        words = sys.argv[1:] if argv is None else list(argv)
        resume = "; `smcflow run SCENE --out DIR --resume` continues the run" if words[:1] == ["run"] else ""
        click.echo(f"error: interrupted (Ctrl-C){resume}", err=True)
        sys.exit(130)
    except _NO_ARGS_HELP as e:
        click.echo(e.format_message(), err=True)
        sys.exit(2)
    except click.UsageError as e:
        cmd = e.ctx.command_path if e.ctx is not None else "smcflow"
        click.echo(f"error: {cmd}: {e.format_message()}", err=True)
        click.echo(f"(see: {cmd} --help)", err=True)
        sys.exit(e.exit_code)
    except click.ClickException as e:
        click.echo(f"error: {e.format_message()}", err=True)
        sys.exit(e.exit_code)
    except SmcflowError as e:
        click.echo(f"error: {_in_option_names(str(e), sys.argv[1:] if argv is None else list(argv))}", err=True)
        sys.exit(2)
    except (PermissionError, IsADirectoryError, NotADirectoryError, FileNotFoundError, FileExistsError) as e:
        path = e.filename or ""
        fix = {PermissionError: "check the permissions or choose another folder",
               IsADirectoryError: "give a file name, not a folder",
               NotADirectoryError: "a part of the path is a file, not a folder",
               FileNotFoundError: "check the path",
               FileExistsError: "choose another name"}[type(e)]
        click.echo(f"error: {path}: {e.strerror}; {fix}", err=True)
        sys.exit(1)
    except OSError as e:
        if e.errno == errno.ENOSPC:
            click.echo(f"error: {e.filename or ''}: no space left on the device; free space or choose "
                       "another --out", err=True)
        elif e.errno == errno.EROFS:
            click.echo(f"error: {e.filename or ''}: read-only file system; choose another --out", err=True)
        else:
            click.echo(f"error: {e.filename + ': ' if e.filename else ''}{e.strerror or e}", err=True)
        sys.exit(1)
    except MemoryError:
        click.echo("error: out of memory; make the job smaller (fewer bundles, cells or realizations)", err=True)
        sys.exit(1)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":
    main()
