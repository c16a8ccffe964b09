"""``smcflow doctor``: report the OpenFOAM toolchain, compiled solvers, MPI and Python packages.

Exits 0 when everything the project needs is there, 1 otherwise; every problem line says the fix.
"""
from __future__ import annotations

import importlib.metadata
import importlib.util
import shutil
import subprocess
import sys

import click

from smcflow.cli._options import json_option, quiet_option, write_json

__all__ = ["command", "PYTHON_PACKAGES"]

#: (import name, distribution name) of the Python packages smcflow needs at run time.
PYTHON_PACKAGES: tuple[tuple[str, str], ...] = (
    ("numpy", "numpy"), ("scipy", "scipy"), ("numba", "numba"), ("qdldl", "qdldl"),
    ("threadpoolctl", "threadpoolctl"), ("PyFoam", "PyFoam"),
    ("meshio", "meshio"), ("pyvista", "pyvista"), ("matplotlib", "matplotlib"),
    ("click", "click"), ("tqdm", "tqdm"), ("tomli_w", "tomli-w"),
)


def _first_line(cmd: list[str], env: dict[str, str] | None = None) -> str:
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=20)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"({e})"
    text = (out.stdout or out.stderr).strip().splitlines()
    return text[0] if text else ""


@click.command("doctor")
@click.option("--no-mpi-run", is_flag=True, help="Do not launch `mpirun -np 2 true` to test MPI.")
@quiet_option("Print only the problems (and nothing when all is well); the exit code says which.")
@json_option("Write every check (label, ok, text, fix) as JSON to FILE (- for stdout).")
def command(no_mpi_run: bool, quiet: bool, json_out) -> None:
    """Check the OpenFOAM toolchain, compiled solvers, MPI and Python packages."""
    from smcflow.errors import OpenFOAMError
    from smcflow.foam.bootstrap import pending_steps
    from smcflow.foam.toolchain import (
        cache_dir,
        expected_solvers,
        find_toolchain,
        mpi_works,
        solvers_source_dir,
    )

    problems: list[str] = []
    checks: list[dict] = []
    to_err = json_out == "-"              # the JSON document takes stdout: the text goes to stderr

    def say(text: str) -> None:
        if not quiet:
            click.echo(text, err=to_err)

    def ok(label: str, text: str) -> None:
        checks.append({"label": label, "ok": True, "text": text})
        say(f"  [ok]   {label:<18} {text}")

    def bad(label: str, text: str, fix: str) -> None:
        checks.append({"label": label, "ok": False, "text": text, "fix": fix})
        click.echo(f"  [FAIL] {label:<18} {text}\n         fix: {fix}", err=to_err)
        problems.append(label)

    say("OpenFOAM")
    try:
        tc = find_toolchain()
    except OpenFOAMError as e:
        tc = None
        bad("installation", str(e).splitlines()[0], "smcflow bootstrap   (root on Debian/Ubuntu)")
    if tc is not None:
        ok("version", f"{tc.version} (api {tc.api}), {tc.kind} installation")
        ok("WM_PROJECT_DIR", f"{tc.project_dir}  (for running)")
        ok("libraries", str(tc.libbin))
        for app in ("blockMesh", "decomposePar", "reconstructPar", "foamToVTK"):
            p = tc.which(app)
            (ok if p else bad)(app, str(p) if p else "not found",
                               *(() if p else ("apt-get install openfoam",)))
        if tc.can_build:
            wm = shutil.which("wmake", path=(tc.build_env or {}).get("PATH", ""))
            ok("build env", f"WM_PROJECT_DIR={tc.source_dir}; wmake {wm}")
        else:
            bad("build env", "no headers/wmake (Debian's package has none)", "smcflow bootstrap")
        ok("FOAM_USER_APPBIN", str(tc.user_appbin))

    say("Solvers (solvers/*/Make/files)")
    sdir = solvers_source_dir()
    expected = expected_solvers(sdir)
    if not expected:
        say(f"  [--]   {'declared':<18} none in {sdir}")
    for name in expected:
        if tc is not None and tc.has_solver(name):
            ok(name, str(tc.user_appbin / name))
        else:
            bad(name, "not compiled", "smcflow bootstrap")
    if tc is not None and expected and "solvers" in pending_steps(cache_dir(), sdir) \
            and all(tc.has_solver(n) for n in expected):
        bad("solver sources", "changed since the last build", "smcflow bootstrap")

    say("MPI")
    if tc is None or tc.mpirun is None:
        bad("mpirun", "not found", "apt-get install openmpi-bin")
    else:
        ok("mpirun", f"{tc.mpirun}  ({_first_line([str(tc.mpirun), '--version'], dict(tc.run_env))})")
        if not no_mpi_run:
            works, out = mpi_works(tc)
            if works:
                ok("mpirun -np 2", "starts (root allowed, oversubscribe on)")
            else:
                bad("mpirun -np 2", out.splitlines()[-1] if out else "failed",
                    "check Open MPI; as root export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

    say(f"Python {sys.version.split()[0]} ({sys.executable})")
    for mod, dist in PYTHON_PACKAGES:
        if importlib.util.find_spec(mod) is None:
            bad(dist, "not importable", f"{sys.executable} -m pip install {dist}   (or make setup)")
            continue
        try:
            ver = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            ver = "?"
        ok(dist, ver)

    if json_out is not None:
        write_json({"ok": not problems, "problems": problems, "checks": checks}, json_out)
    if problems:
        click.echo(f"\n{len(problems)} problem(s): {', '.join(problems)}", err=to_err)
        sys.exit(1)
    say("\nall good")
