"""Discovery of the OpenFOAM toolchain: where OpenFOAM is, how to run it, how to build against it.

Two kinds of installation are recognised (docs/design.md §4):

``sourced``
    A full OpenFOAM development environment is active in the calling shell: ``wmake`` is on
    ``PATH`` and ``WM_PROJECT_DIR`` is set (a workstation that sourced ``etc/bashrc``). The
    calling environment is used as it is, for running and for building.
``debian``
    Debian's/Ubuntu's binary ``openfoam`` package (v1912 on Debian 12): binaries in ``/usr/bin``,
    libraries in ``/usr/lib``, ``WM_PROJECT_DIR=/usr/share/openfoam`` for running. It ships no
    headers and no ``wmake``; :func:`smcflow.foam.bootstrap.bootstrap` extracts them from the
    same version's source package into the cache, and the build environment points there.

The cache folder is ``$SMCFLOW_CACHE`` or ``~/.cache/smcflow``. In the ``debian`` kind the
project's compiled solvers live in ``<cache>/bin`` (``FOAM_USER_APPBIN``) and its libraries in
``<cache>/lib`` (``FOAM_USER_LIBBIN``).
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from smcflow.errors import OpenFOAMError

__all__ = [
    "Toolchain",
    "find_toolchain",
    "cache_dir",
    "solvers_source_dir",
    "expected_solvers",
    "expected_libraries",
    "mpi_works",
    "MPI_ROOT_ENV",
    "DEBIAN_PROJECT_DIR",
]

#: Environment that lets Open MPI's ``mpirun`` start as root (CI) and place more ranks than
#: cores on a 2-core machine (docs/design.md §4).
MPI_ROOT_ENV: Mapping[str, str] = {
    "OMPI_ALLOW_RUN_AS_ROOT": "1",
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
    "OMPI_MCA_rmaps_base_oversubscribe": "1",
}

#: ``WM_PROJECT_DIR`` of Debian's binary package, used for running.
DEBIAN_PROJECT_DIR = Path("/usr/share/openfoam")

_WM_OPTIONS = "linux64GccDPInt32Opt"


def cache_dir() -> Path:
    """The smcflow cache folder: ``$SMCFLOW_CACHE`` if set, else ``~/.cache/smcflow``."""
    env = os.environ.get("SMCFLOW_CACHE")
    if env:
        return Path(env).expanduser().resolve()
    return Path.home() / ".cache" / "smcflow"


def solvers_source_dir() -> Path:
    """The project's ``solvers/`` folder (C++ applications in OpenFOAM's layout).

    ``$SMCFLOW_SOLVERS`` overrides the default, which is ``solvers/`` next to the ``smcflow``
    package in a source checkout.
    """
    env = os.environ.get("SMCFLOW_SOLVERS")
    if env:
        return Path(env).expanduser().resolve()
    return Path(__file__).resolve().parents[2] / "solvers"


_EXE_RE = re.compile(r"^\s*EXE\s*=\s*(\S+)", re.MULTILINE)


def expected_solvers(solvers_dir: Path | None = None) -> tuple[str, ...]:
    """Names of the applications that ``solvers/`` builds, read from each ``Make/files``.

    Parameters
    ----------
    solvers_dir : Path, optional
        Folder to scan; default :func:`solvers_source_dir`.

    Returns
    -------
    tuple of str
        Sorted executable names (the basename of each ``EXE = $(FOAM_USER_APPBIN)/name``).
    """
    return _make_targets(_EXE_RE, solvers_dir)


def _make_targets(pattern: re.Pattern, solvers_dir: Path | None, suffix: str = "") -> tuple[str, ...]:
    """Basenames of the targets ``pattern`` finds in every ``Make/files`` under ``solvers_dir``."""
    root = Path(solvers_dir) if solvers_dir is not None else solvers_source_dir()
    names = set()
    if root.is_dir():
        for files in root.rglob("Make/files"):
            if "lnInclude" in files.parts:
                continue
            for m in pattern.finditer(files.read_text(errors="replace")):
                names.add(m.group(1).rstrip("/").split("/")[-1] + suffix)
    return tuple(sorted(names))


_LIB_RE = re.compile(r"^\s*LIB\s*=\s*(\S+)", re.MULTILINE)


def expected_libraries(solvers_dir: Path | None = None) -> tuple[str, ...]:
    """File names of the shared libraries that ``solvers/`` builds (``LIB =`` in ``Make/files``).

    ``solvers/frictionModels`` declares ``LIB = $(FOAM_USER_LIBBIN)/libsmcFrictionModels``, the
    friction model class both solvers link; it is built first by ``solvers/Allwmake``.

    Parameters
    ----------
    solvers_dir : Path, optional
        Folder to scan; default :func:`solvers_source_dir`.

    Returns
    -------
    tuple of str
        Sorted file names, e.g. ``("libsmcFrictionModels.so",)``.
    """
    return _make_targets(_LIB_RE, solvers_dir, ".so")


@dataclass(frozen=True, eq=False)
class Toolchain:
    """A located OpenFOAM installation and the environments to run and build with it.

    Attributes
    ----------
    kind : str
        ``"sourced"`` (an active development environment) or ``"debian"`` (binary package).
    version : str
        OpenFOAM version as in ``WM_PROJECT_VERSION``, e.g. ``"v1912"``.
    api : int or None
        Numeric API (``OPENFOAM`` define), e.g. ``1912``.
    project_dir : Path
        ``WM_PROJECT_DIR`` used for running.
    libbin : Path or None
        Folder holding ``libOpenFOAM.so``.
    run_env : Mapping[str, str]
        Complete environment for OpenFOAM utilities, solvers and ``mpirun`` (includes
        :data:`MPI_ROOT_ENV`).
    build_env : Mapping[str, str] or None
        Complete environment for ``wmake``; ``None`` when no headers/wmake are available yet
        (run ``smcflow bootstrap``).
    source_dir : Path or None
        ``WM_PROJECT_DIR`` of the build environment (the headers and wmake tree).
    user_appbin, user_libbin : Path
        ``FOAM_USER_APPBIN`` / ``FOAM_USER_LIBBIN``: where the project's solvers are installed.
    solvers : tuple of str
        Executables found in ``user_appbin``.
    mpirun : Path or None
        The ``mpirun`` executable, if any.
    """

    kind: str
    version: str
    api: int | None
    project_dir: Path
    libbin: Path | None
    run_env: Mapping[str, str] = field(repr=False)
    build_env: Mapping[str, str] | None = field(repr=False)
    source_dir: Path | None
    user_appbin: Path
    user_libbin: Path
    solvers: tuple[str, ...]
    mpirun: Path | None

    @property
    def can_build(self) -> bool:
        """True when ``wmake`` and the headers are usable (``build_env`` is set)."""
        return self.build_env is not None

    def which(self, app: str) -> Path | None:
        """Full path of an OpenFOAM application as the run environment sees it, or None."""
        found = shutil.which(app, path=self.run_env.get("PATH", ""))
        return Path(found) if found else None

    def has_solver(self, name: str) -> bool:
        """True when the project solver ``name`` is compiled in ``user_appbin``."""
        return (self.user_appbin / name).is_file() and os.access(self.user_appbin / name, os.X_OK)

    def require(self, app: str) -> Path:
        """Path of ``app``; raise :class:`OpenFOAMError` with the fix when it is missing."""
        path = self.which(app)
        if path is None:
            hint = ("run `smcflow bootstrap` to build the project's solvers"
                    if app in expected_solvers() else
                    f"install the OpenFOAM application {app!r} (Debian: `apt-get install openfoam`)")
            raise OpenFOAMError(f"OpenFOAM application {app!r} not found on the run PATH; {hint}")
        return path


def _prepend(path_list: str | None, *entries: Path | str) -> str:
    parts = [str(e) for e in entries]
    if path_list:
        parts += [p for p in path_list.split(os.pathsep) if p and p not in parts]
    return os.pathsep.join(parts)


def _solvers_in(appbin: Path) -> tuple[str, ...]:
    if not appbin.is_dir():
        return ()
    return tuple(sorted(p.name for p in appbin.iterdir()
                        if p.is_file() and os.access(p, os.X_OK)))


def _bashrc_version(project_dir: Path) -> str | None:
    bashrc = project_dir / "etc" / "bashrc"
    if bashrc.is_file():
        m = re.search(r"^export WM_PROJECT_VERSION=(\S+)", bashrc.read_text(errors="replace"),
                      re.MULTILINE)
        if m:
            return m.group(1)
    return None


def _api_of(version: str | None) -> int | None:
    if version:
        m = re.search(r"(\d{4})", version)
        if m:
            return int(m.group(1))
    return None


def _find_libbin() -> Path | None:
    for d in (Path("/usr/lib/openfoam"), Path("/usr/lib"), Path("/usr/lib/x86_64-linux-gnu"),
              Path("/usr/lib64")):
        if (d / "libOpenFOAM.so").exists():
            return d
    return None


def debian_source_tree(version: str, cache: Path | None = None) -> Path:
    """Folder of the headers + wmake tree extracted by the bootstrap for ``version``."""
    return (cache or cache_dir()) / f"openfoam-{version}"


def debian_build_env(source: Path, base_env: Mapping[str, str], libbin: Path,
                     user_appbin: Path, user_libbin: Path, version: str) -> dict[str, str]:
    """Build environment for ``wmake`` against Debian's libraries with the cached source tree.

    Mirrors the variables Debian's own ``debian/rules`` exports when it builds the package,
    with ``WM_PROJECT_DIR`` at the cached tree (headers, ``wmake``) and ``FOAM_LIBBIN`` at the
    folder where Debian installed ``libOpenFOAM.so``.
    """
    env = dict(base_env)
    env.update({
        "WM_PROJECT": "OpenFOAM",
        "WM_PROJECT_VERSION": version,
        "WM_PROJECT_DIR": str(source),
        "WM_DIR": str(source / "wmake"),
        "WM_ARCH": "linux64",
        "WM_COMPILER": "Gcc",
        "WM_COMPILER_TYPE": "system",
        "WM_COMPILER_LIB_ARCH": "64",
        "WM_PRECISION_OPTION": "DP",
        "WM_LABEL_SIZE": "32",
        "WM_LABEL_OPTION": "Int32",
        "WM_COMPILE_OPTION": "Opt",
        "WM_MPLIB": "SYSTEMOPENMPI",
        "WM_OPTIONS": _WM_OPTIONS,
        "WM_NCOMPPROCS": str(os.cpu_count() or 1),
        "WM_PROJECT_USER_DIR": str(user_appbin.parent),
        "FOAM_SRC": str(source / "src"),
        "FOAM_ETC": str(source / "etc"),
        "FOAM_APP": str(source / "applications"),
        "FOAM_SOLVERS": str(source / "applications" / "solvers"),
        "FOAM_APPBIN": "/usr/bin",
        "FOAM_LIBBIN": str(libbin),
        "FOAM_EXT_LIBBIN": str(libbin),
        "FOAM_MPI": "openmpi-system",
        "FOAM_USER_APPBIN": str(user_appbin),
        "FOAM_USER_LIBBIN": str(user_libbin),
        "MPI_ARCH_PATH": "/usr/lib/x86_64-linux-gnu/openmpi",
    })
    env["PATH"] = _prepend(base_env.get("PATH"), source / "wmake", source / "bin", user_appbin)
    env["LD_LIBRARY_PATH"] = _prepend(base_env.get("LD_LIBRARY_PATH"), user_libbin)
    env.pop("MAKEFLAGS", None)
    return env


def find_toolchain(cache: Path | None = None, environ: Mapping[str, str] | None = None) -> Toolchain:
    """Locate OpenFOAM and return the environments to run and build with it.

    Parameters
    ----------
    cache : Path, optional
        Cache folder (default :func:`cache_dir`).
    environ : Mapping, optional
        Environment to start from (default ``os.environ``).

    Returns
    -------
    Toolchain

    Raises
    ------
    OpenFOAMError
        When no OpenFOAM installation is found; the message says how to get one.
    """
    base = dict(os.environ if environ is None else environ)
    cache = cache or cache_dir()
    wmake = shutil.which("wmake", path=base.get("PATH", ""))
    if wmake and base.get("WM_PROJECT_DIR"):
        project = Path(base["WM_PROJECT_DIR"])
        version = base.get("WM_PROJECT_VERSION") or _bashrc_version(project) or "unknown"
        appbin = Path(base.get("FOAM_USER_APPBIN") or cache / "bin")
        libbin_user = Path(base.get("FOAM_USER_LIBBIN") or cache / "lib")
        env = dict(base)
        env.setdefault("FOAM_USER_APPBIN", str(appbin))
        env.setdefault("FOAM_USER_LIBBIN", str(libbin_user))
        env["PATH"] = _prepend(base.get("PATH"), appbin)
        env["LD_LIBRARY_PATH"] = _prepend(base.get("LD_LIBRARY_PATH"), libbin_user)
        env.update(MPI_ROOT_ENV)
        libbin = Path(base["FOAM_LIBBIN"]) if base.get("FOAM_LIBBIN") else None
        return Toolchain(kind="sourced", version=version, api=_api_of(version),
                         project_dir=project, libbin=libbin, run_env=env, build_env=dict(env),
                         source_dir=project, user_appbin=appbin, user_libbin=libbin_user,
                         solvers=_solvers_in(appbin),
                         mpirun=Path(p) if (p := shutil.which("mpirun", path=env["PATH"])) else None)

    libbin = _find_libbin()
    blockmesh = shutil.which("blockMesh", path=base.get("PATH", ""))
    if libbin is None or blockmesh is None or not DEBIAN_PROJECT_DIR.is_dir():
        raise OpenFOAMError(
            "no OpenFOAM found: expected either a sourced OpenFOAM environment (wmake on PATH, "
            "WM_PROJECT_DIR set) or Debian's `openfoam` package (blockMesh in /usr/bin, "
            "libOpenFOAM.so in /usr/lib, /usr/share/openfoam). Fix: run `smcflow bootstrap` "
            "(as root on Debian/Ubuntu it installs the package), or source your OpenFOAM etc/bashrc.")
    version = _bashrc_version(DEBIAN_PROJECT_DIR) or "unknown"
    appbin, libbin_user = cache / "bin", cache / "lib"
    env = dict(base)
    env.update({
        "WM_PROJECT": "OpenFOAM",
        "WM_PROJECT_VERSION": version,
        "WM_PROJECT_DIR": str(DEBIAN_PROJECT_DIR),
        "FOAM_ETC": str(DEBIAN_PROJECT_DIR / "etc"),
        "FOAM_LIBBIN": str(libbin),
        "FOAM_APPBIN": str(Path(blockmesh).parent),
        "FOAM_USER_APPBIN": str(appbin),
        "FOAM_USER_LIBBIN": str(libbin_user),
    })
    env["PATH"] = _prepend(base.get("PATH"), appbin)
    env["LD_LIBRARY_PATH"] = _prepend(base.get("LD_LIBRARY_PATH"), libbin_user)
    env.update(MPI_ROOT_ENV)
    source = debian_source_tree(version, cache)
    ready = (source / ".smcflow-stamps" / "lninclude").is_file()
    build_env = (debian_build_env(source, base, libbin, appbin, libbin_user, version)
                 if ready else None)
    if build_env is not None:
        build_env.update(MPI_ROOT_ENV)
    mpirun = shutil.which("mpirun", path=env["PATH"])
    return Toolchain(kind="debian", version=version, api=_api_of(version),
                     project_dir=DEBIAN_PROJECT_DIR, libbin=libbin, run_env=env,
                     build_env=build_env, source_dir=source if ready else None,
                     user_appbin=appbin, user_libbin=libbin_user, solvers=_solvers_in(appbin),
                     mpirun=Path(mpirun) if mpirun else None)


def mpi_works(toolchain: Toolchain, timeout: float = 30.0) -> tuple[bool, str]:
    """Check that ``mpirun -np 2`` starts (as root too) with the run environment.

    Returns
    -------
    (bool, str)
        Whether it worked, and the command's output (or the reason it did not).
    """
    if toolchain.mpirun is None:
        return False, "mpirun not found (Debian: apt-get install openmpi-bin)"
    try:
        out = subprocess.run([str(toolchain.mpirun), "-np", "2", "true"], env=dict(toolchain.run_env),
                             capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as e:
        return False, str(e)
    return out.returncode == 0, (out.stdout + out.stderr).strip()
