"""Entry point of the ``smcflow`` command.

Sub-commands live one per module in ``smcflow/cli/``; each module exposes a click command
named ``command``. They are imported lazily so that ``smcflow --help`` stays fast and a
sub-command's heavy imports (numba, pyvista, OpenFOAM) are paid only when it runs.
"""
from __future__ import annotations

import importlib
import importlib.util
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


def main() -> None:
    """Run the CLI; smcflow's own errors are printed as one clear message, exit code 2."""
    try:
        rv = cli.main(standalone_mode=False)
    except click.exceptions.Abort:
        sys.exit(130)
    except click.ClickException as e:
        e.show()
        sys.exit(e.exit_code)
    except SmcflowError as e:
        click.echo(f"error: {e}", err=True)
        sys.exit(2)
    sys.exit(rv if isinstance(rv, int) else 0)


if __name__ == "__main__":
    main()
