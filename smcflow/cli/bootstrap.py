"""``smcflow bootstrap``: locate/install OpenFOAM, make the build environment, build the solvers."""
from __future__ import annotations

from pathlib import Path

import click

from smcflow.cli._options import json_option, quiet_option, write_json

__all__ = ["command"]


@click.command("bootstrap")
@click.option("--cache", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Cache folder (default $SMCFLOW_CACHE or ~/.cache/smcflow).")
@click.option("--solvers", "solvers_dir", type=click.Path(file_okay=False, path_type=Path),
              default=None, help="Folder with Allwmake (default the checkout's solvers/).")
@click.option("--no-build", is_flag=True, help="Stop after the build environment; do not build the solvers.")
@click.option("--force", is_flag=True, help="Rebuild the solvers even if their sources did not change.")
@quiet_option("No progress output.")
@json_option("Write the toolchain found (OpenFOAM version, folders, solvers) as JSON to FILE (- for stdout).")
def command(cache: Path | None, solvers_dir: Path | None, no_build: bool, force: bool,
            quiet: bool, json_out) -> None:
    """Install/locate OpenFOAM and build smcflow's solvers (cached; a second run takes seconds).

    With wmake on PATH the sourced OpenFOAM environment is used. Otherwise, on Debian/Ubuntu,
    Debian's `openfoam` package is installed if missing (root), the same version's source
    package provides headers and wmake (in the cache), and solvers/Allwmake is built against
    Debian's libraries. See docs/openfoam.md.
    """
    from smcflow.foam.bootstrap import bootstrap

    tc = bootstrap(progress=not quiet, cache=cache, solvers_dir=solvers_dir, build=not no_build,
                   force=force)
    to_err = json_out == "-"
    if not quiet:
        click.echo(f"OpenFOAM {tc.version} ({tc.kind}) run dir {tc.project_dir}; "
                   f"build env: {tc.source_dir or 'none'}; solvers: {', '.join(tc.solvers) or 'none'} "
                   f"in {tc.user_appbin}", err=to_err)
    # numba compiles the compaction kernels on first use and caches them next to the sources:
    # do it here, once, rather than in a user's first `smcflow compact`
    from smcflow.compaction import warm_up
    if not quiet:
        click.echo("[smcflow bootstrap] compiling compaction kernels (once after a fresh clone, half a minute to "
                   "a minute or more with the machine's speed; seconds when cached)", err=to_err)
    seconds = warm_up(processes=2)
    if not quiet:
        click.echo(f"[smcflow bootstrap] compaction kernels ready ({seconds:.1f} s)", err=to_err)
    if json_out is not None:
        write_json({"openfoam_version": str(tc.version), "kind": tc.kind, "project_dir": str(tc.project_dir),
                    "build_env": str(tc.source_dir) if tc.source_dir else None, "solvers": list(tc.solvers),
                    "user_appbin": str(tc.user_appbin), "compaction_kernels_seconds": seconds}, json_out)
