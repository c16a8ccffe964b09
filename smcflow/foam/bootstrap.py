"""Bootstrap of the OpenFOAM toolchain and the project's solvers (cached, idempotent).

What :func:`bootstrap` does (docs/design.md §4):

1. A sourced OpenFOAM development environment (``wmake`` on ``PATH``, ``WM_PROJECT_DIR`` set)
   is used as it is: only step 7 runs.
2. Otherwise, on Debian/Ubuntu, the missing packages among ``openfoam`` (binaries + libraries),
   ``g++``, ``make`` and ``bzip2`` are installed with ``apt-get`` (root needed; otherwise the
   error says which command to run).
3. A ``deb-src`` entry for the distribution's archive is added (a copy of the existing ``deb``
   entry for the release suite, ``/etc/apt/sources.list.d/smcflow-deb-src.sources``) if none
   exists, and that entry alone is refreshed.
4. ``apt-get source --download-only openfoam=<installed source version>`` fetches the same
   version's source into ``<cache>/downloads``.
5. ``src/ wmake/ etc/ bin/ META-INFO`` and ``applications/solvers/multiphase/{VoF,interFoam}``
   are extracted to ``<cache>/openfoam-<version>/``.
6. wmake's tools are built (``make -C wmake/src``) and the ``lnInclude`` folders of every
   ``src/`` library are made (``wmakeLnInclude -u``).
7. ``solvers/Allwmake`` is run in the build environment: first the libraries (the friction
   model class ``libsmcFrictionModels`` both solvers link) into ``FOAM_USER_LIBBIN``
   (``<cache>/lib``), then the executables into ``FOAM_USER_APPBIN`` (``<cache>/bin`` with
   Debian's package).

Each step leaves a stamp in ``<cache>/openfoam-<version>/.smcflow-stamps``. Step 7 (stamp in
``<cache>/stamps``, log in ``<cache>/logs/solvers-Allwmake.log``) is redone only when the
SHA-256 of the sources under ``solvers/`` (or the toolchain) changed, or an
expected executable is missing. A second run therefore takes about a second.
"""
from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import re
import shutil
import subprocess
import tarfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterator, Sequence

from smcflow.errors import OpenFOAMError
from smcflow.terminal import stderr_is_terminal
from smcflow.foam.toolchain import (
    Toolchain,
    _find_libbin,
    cache_dir,
    debian_build_env,
    debian_source_tree,
    expected_libraries,
    expected_solvers,
    find_toolchain,
    solvers_source_dir,
)

__all__ = [
    "bootstrap",
    "pending_steps",
    "prepare_source_tree",
    "build_solvers",
    "solvers_hash",
    "APT_PACKAGES",
    "SOURCE_MEMBERS",
]

#: Debian packages the Debian path needs: binaries/libraries, a C++ compiler, make, and bzip2
#: for the source tarball. Open MPI headers, flex and zlib headers are not needed to compile
#: applications against the installed libraries.
APT_PACKAGES: tuple[str, ...] = ("openfoam", "g++", "make", "bzip2")

#: Members of the source tarball that are extracted (relative to its top folder).
SOURCE_MEMBERS: tuple[str, ...] = (
    "META-INFO", "src", "wmake", "etc", "bin",
    "applications/solvers/multiphase/VoF",
    "applications/solvers/multiphase/interFoam",
)

_SRC_LIST = Path("/etc/apt/sources.list.d/smcflow-deb-src.sources")
_STAMPS = ".smcflow-stamps"


# ----------------------------------------------------------------------------- small helpers


def _say(progress: bool, msg: str) -> None:
    if progress:
        from tqdm import tqdm
        tqdm.write(f"[smcflow bootstrap] {msg}")


def _run(cmd: Sequence[str], *, log: Path, cwd: Path | None = None,
         env: dict[str, str] | None = None, what: str) -> str:
    """Run ``cmd``, append its output to ``log``; raise OpenFOAMError quoting the tail on failure."""
    log.parent.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(list(cmd), cwd=cwd, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, errors="replace")
    with log.open("a") as fh:
        fh.write(f"$ {' '.join(cmd)}  (cwd={cwd or os.getcwd()})\n{proc.stdout}\n")
    if proc.returncode != 0:
        tail = "\n".join(proc.stdout.strip().splitlines()[-25:])
        raise OpenFOAMError(f"{what} failed (exit {proc.returncode}): {' '.join(cmd)}",
                            log=str(log), fatal=tail)
    return proc.stdout


@contextlib.contextmanager
def _locked(cache: Path) -> Iterator[None]:
    """Serialise concurrent bootstraps sharing one cache (several engineers, parallel CI jobs)."""
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / ".lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _is_root() -> bool:
    return os.geteuid() == 0


def _os_release() -> dict[str, str]:
    info: dict[str, str] = {}
    p = Path("/etc/os-release")
    if p.is_file():
        for line in p.read_text().splitlines():
            if "=" in line:
                k, v = line.split("=", 1)
                info[k] = v.strip().strip('"')
    return info


def _is_debian_like() -> bool:
    rel = _os_release()
    return "debian" in (rel.get("ID", "") + " " + rel.get("ID_LIKE", "")).split() \
        or Path("/etc/debian_version").exists()


def _dpkg_status(pkgs: Sequence[str]) -> dict[str, tuple[bool, str, str]]:
    """``{pkg: (installed, version, source version)}`` from dpkg-query."""
    out: dict[str, tuple[bool, str, str]] = {}
    for p in pkgs:
        r = subprocess.run(["dpkg-query", "-W", "-f", "${db:Status-Status}|${Version}|${source:Version}", p],
                           capture_output=True, text=True)
        status, ver, src = (r.stdout.split("|") + ["", "", ""])[:3] if r.returncode == 0 else ("", "", "")
        out[p] = (status == "installed", ver, src)
    return out


# ----------------------------------------------------------------------------- apt steps

def _ensure_packages(log: Path, progress: bool) -> None:
    status = _dpkg_status(APT_PACKAGES)
    missing = [p for p, (ok, _, _) in status.items() if not ok]
    if not missing:
        return
    cmd = ["apt-get", "install", "-y", "--no-install-recommends", *missing]
    if not _is_root():
        raise OpenFOAMError(f"Debian packages missing: {' '.join(missing)}. Fix: "
                            f"sudo apt-get update && sudo {' '.join(cmd)}   (then rerun smcflow bootstrap)")
    _say(progress, f"apt-get install {' '.join(missing)}")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    try:
        _run(cmd, log=log, env=env, what="apt-get install")
    except OpenFOAMError:
        _run(["apt-get", "update"], log=log, env=env, what="apt-get update")
        _run(cmd, log=log, env=env, what="apt-get install")


def _parse_deb822(text: str) -> list[dict[str, str]]:
    stanzas, cur = [], {}
    key = None
    for line in text.splitlines():
        if not line.strip():
            if cur:
                stanzas.append(cur)
            cur, key = {}, None
        elif line.startswith("#"):
            continue
        elif line[0] in " \t" and key:
            cur[key] += "\n" + line.strip()
        elif ":" in line:
            key, val = line.split(":", 1)
            key = key.strip()
            cur[key] = val.strip()
    if cur:
        stanzas.append(cur)
    return stanzas


def deb_src_stanza(codename: str, sources_dir: Path = Path("/etc/apt/sources.list.d"),
                   sources_list: Path = Path("/etc/apt/sources.list")) -> str | None:
    """The ``deb-src`` deb822 stanza to add, or None if a deb-src for ``codename`` already exists.

    The stanza copies the distribution's own ``deb`` entry for the release suite (URIs,
    Components, Signed-By), so that the mirror and keyring of the machine are reused.

    Raises
    ------
    OpenFOAMError
        When no ``deb`` entry for ``codename`` exists to copy.
    """
    entries: list[dict[str, str]] = []
    for f in sorted(sources_dir.glob("*.sources")) if sources_dir.is_dir() else []:
        entries += _parse_deb822(f.read_text(errors="replace"))
    one_line = [sources_list] + (sorted(sources_dir.glob("*.list")) if sources_dir.is_dir() else [])
    for f in one_line:
        if not f.is_file():
            continue
        for line in f.read_text(errors="replace").splitlines():
            m = re.match(r"^\s*(deb|deb-src)\s+(\[[^\]]*\]\s+)?(\S+)\s+(\S+)\s+(.*)$", line)
            if m:
                opts = m.group(2) or ""
                sb = re.search(r"signed-by=(\S+?)[\s\]]", opts + " ")
                entries.append({"Types": m.group(1), "URIs": m.group(3), "Suites": m.group(4),
                                "Components": m.group(5).split("#")[0].strip(),
                                **({"Signed-By": sb.group(1)} if sb else {})})
    base = None
    for e in entries:
        if e.get("Enabled", "yes").lower() == "no":
            continue
        suites = e.get("Suites", "").split()
        if codename not in suites:
            continue
        types = e.get("Types", "").split()
        if "deb-src" in types:
            return None
        if "deb" in types and base is None:
            base = e
    if base is None:
        raise OpenFOAMError(f"no apt `deb` entry for the release suite {codename!r} found in "
                            f"{sources_list} or {sources_dir}; add a deb-src line for it by hand "
                            f"(e.g. `deb-src http://deb.debian.org/debian {codename} main`), "
                            "run `apt-get update` and rerun smcflow bootstrap")
    lines = ["# added by smcflow bootstrap: OpenFOAM headers and wmake come from the source package",
             "Types: deb-src", f"URIs: {base['URIs']}", f"Suites: {codename}",
             f"Components: {base.get('Components', 'main')}"]
    if base.get("Signed-By"):
        lines.append(f"Signed-By: {base['Signed-By'].splitlines()[0]}")
    return "\n".join(lines) + "\n"


def _ensure_deb_src(log: Path, progress: bool) -> None:
    codename = _os_release().get("VERSION_CODENAME") or _os_release().get("UBUNTU_CODENAME", "")
    if not codename:
        raise OpenFOAMError("cannot read VERSION_CODENAME from /etc/os-release to add a deb-src entry")
    stanza = deb_src_stanza(codename)
    if stanza is None:
        return
    if not _is_root():
        raise OpenFOAMError("no deb-src entry for the OpenFOAM source package. Fix (as root): "
                            f"write this to {_SRC_LIST}:\n{stanza}then `apt-get update` and rerun")
    _say(progress, f"adding deb-src for {codename} ({_SRC_LIST})")
    _SRC_LIST.write_text(stanza)
    # refresh only our entry: a broken third-party repository must not stop the bootstrap
    _run(["apt-get", "update", "-o", f"Dir::Etc::sourcelist={_SRC_LIST}",
          "-o", "Dir::Etc::sourceparts=-", "-o", "APT::Get::List-Cleanup=0"],
         log=log, what="apt-get update (deb-src)")


def _download_source(source_version: str, downloads: Path, log: Path, progress: bool) -> Path:
    """The ``*.orig.tar.*`` of ``openfoam=<source_version>``, downloaded once into ``downloads``."""
    upstream = source_version.split(":")[-1].rsplit("-", 1)[0]
    pattern = f"openfoam_{upstream}.orig.tar.*"
    found = sorted(downloads.glob(pattern))
    if found:
        return found[0]
    downloads.mkdir(parents=True, exist_ok=True)
    _say(progress, f"apt-get source --download-only openfoam={source_version}")
    cmd = ["apt-get", "source", "--download-only", f"openfoam={source_version}"]
    try:
        _run(cmd, cwd=downloads, log=log, what="apt-get source")
    except OpenFOAMError:
        if not _is_root():
            raise
        _run(["apt-get", "update"], log=log, what="apt-get update")
        _run(cmd, cwd=downloads, log=log, what="apt-get source")
    found = sorted(downloads.glob(pattern))
    if not found:
        raise OpenFOAMError(f"apt-get source did not leave {pattern} in {downloads}", log=str(log))
    return found[0]


# ----------------------------------------------------------------------------- source tree

def _stamp(tree: Path, name: str) -> Path:
    return tree / _STAMPS / name


def _write_stamp(tree: Path, name: str, text: str = "") -> None:
    p = _stamp(tree, name)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text or time.strftime("%Y-%m-%dT%H:%M:%S"))


def _extract(tarball: Path, tree: Path, members: Sequence[str], progress: bool) -> None:
    with tarfile.open(tarball) as tf:
        first = tf.next()
    if first is None:
        raise OpenFOAMError(f"source tarball {tarball} is empty")
    top = first.name.split("/")[0]
    tmp = tree.with_name(tree.name + ".partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    _say(progress, f"extracting {' '.join(members)} from {tarball.name}")
    cmd = ["tar", "xvf", str(tarball), "-C", str(tmp), "--strip-components=1",
           *[f"{top}/{m}" for m in members]]
    from tqdm import tqdm

    # tar -v names each member as it is written: a counter of files (the total is not known
    # before the whole bzip2 stream is read)
    with tqdm(desc="extracting", unit="file", disable=not (progress and stderr_is_terminal()), leave=False) as bar:
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             errors="replace")
        assert p.stdout is not None
        for _ in p.stdout:
            bar.update()
        err = p.stderr.read() if p.stderr else ""
        p.wait()
    if p.returncode != 0:
        raise OpenFOAMError(f"tar extraction failed (exit {p.returncode}): {' '.join(cmd)}",
                            fatal=err[-2000:])
    if tree.exists():
        shutil.rmtree(tree)
    tmp.rename(tree)


def _library_dirs(src: Path, libraries: Sequence[str] | None) -> list[Path]:
    if libraries is not None:
        return [src / lib for lib in libraries]
    return sorted(p.parent.parent for p in src.rglob("Make/files") if "lnInclude" not in p.parts)


def prepare_source_tree(tarball: Path, tree: Path, env: dict[str, str], *,
                        libraries: Sequence[str] | None = None, progress: bool = True,
                        members: Sequence[str] = SOURCE_MEMBERS) -> None:
    """Extract headers + wmake from ``tarball`` into ``tree``, build wmake, make ``lnInclude``.

    Parameters
    ----------
    tarball : Path
        OpenFOAM source tarball (Debian's ``openfoam_<ver>.orig.tar.bz2``).
    tree : Path
        Destination, becomes the build environment's ``WM_PROJECT_DIR``.
    env : dict
        Build environment (:func:`smcflow.foam.toolchain.debian_build_env` for ``tree``).
    libraries : sequence of str, optional
        ``src/`` sub-folders to make ``lnInclude`` for; default all libraries of ``src/``.
    progress : bool
        Print steps and a tqdm bar.

    Each of the three steps is skipped when its stamp exists.
    """
    log = tree.parent / "logs" / "bootstrap.log"
    if not _stamp(tree, "source").is_file():
        _extract(tarball, tree, members, progress)
        _write_stamp(tree, "source", tarball.name)
    if not _stamp(tree, "wmake").is_file():
        _say(progress, "building wmake tools (make -C wmake/src)")
        _run(["make", "-C", str(tree / "wmake" / "src")], env=env, log=log, what="building wmake")
        _write_stamp(tree, "wmake")
    want = "all" if libraries is None else ",".join(libraries)
    st = _stamp(tree, "lninclude")
    if not st.is_file() or (st.read_text() != want and st.read_text() != "all"):
        dirs = _library_dirs(tree / "src", libraries)
        from tqdm import tqdm
        lninc = str(tree / "wmake" / "wmakeLnInclude")

        def one(d: Path) -> tuple[Path, int, str]:
            r = subprocess.run([lninc, "-u", str(d)], env=env, capture_output=True, text=True)
            return d, r.returncode, r.stdout + r.stderr

        with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 1)) as pool, \
                tqdm(total=len(dirs), desc="lnInclude", unit="lib", disable=not (progress and stderr_is_terminal())) as bar:
            for d, rc, out in pool.map(one, dirs):
                bar.update()
                if rc != 0:
                    raise OpenFOAMError(f"wmakeLnInclude failed for {d}", fatal=out[-2000:])
        _write_stamp(tree, "lninclude", want)


# ----------------------------------------------------------------------------- solvers

def solvers_hash(solvers_dir: Path, toolchain_id: str = "") -> str:
    """SHA-256 over the solver sources (paths + contents), ignoring build products.

    Build products are ``Make/<platform>/`` folders, ``lnInclude/`` and ``*.o``/``*.dep`` files.
    """
    h = hashlib.sha256(toolchain_id.encode())
    for p in sorted(solvers_dir.rglob("*")):
        rel = p.relative_to(solvers_dir)
        parts = rel.parts
        if not p.is_file() or "lnInclude" in parts or p.suffix in (".o", ".dep"):
            continue
        if "Make" in parts:
            i = parts.index("Make")
            if len(parts) > i + 2:       # Make/<platform>/...
                continue
        h.update(str(rel).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def _solver_stamp(appbin: Path, cache: Path | None = None) -> Path:
    # in the smcflow cache, not next to FOAM_USER_APPBIN (a user's OpenFOAM tree), one per appbin
    key = hashlib.sha1(str(appbin.resolve()).encode()).hexdigest()[:12]
    return (cache or cache_dir()) / "stamps" / f"solvers-{key}.sha256"


def _count_sources(solvers_dir: Path) -> int:
    """Number of compile steps ahead: the ``.C`` entries of every ``Make/files``."""
    n = 0
    for files in solvers_dir.rglob("Make/files"):
        if "lnInclude" not in files.parts:
            n += sum(1 for ln in files.read_text(errors="replace").splitlines()
                     if ln.strip().endswith((".C", ".cpp", ".cxx")))
    return n


_COMPILE_RE = re.compile(r"^\S*(g\+\+|clang\+\+|c\+\+|icpx?)\s.*\s-c\s", re.MULTILINE)


def _run_with_compile_bar(cmd: Sequence[str], cwd: Path, env: dict[str, str], log: Path,
                          total: int, progress: bool) -> subprocess.CompletedProcess:
    """Run the build with output to ``log``; a tqdm bar counts the compiler calls."""
    from tqdm import tqdm

    with open(log, "w") as out:
        p = subprocess.Popen(list(cmd), cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT)
    with tqdm(total=total or None, desc="compiling solvers", unit="file",
              disable=not (progress and stderr_is_terminal()), leave=False) as bar, open(log, errors="replace") as follow:
        buf = ""
        while True:
            rc = p.poll()
            chunk = follow.read()
            if chunk:
                buf += chunk
                cut = buf.rfind("\n") + 1
                n = len(_COMPILE_RE.findall(buf[:cut]))
                buf = buf[cut:]
                if n:
                    if bar.total is not None and bar.n + n > bar.total:
                        bar.total = bar.n + n      # more sources than Make/files listed
                    bar.update(n)
            if rc is not None:
                break
            time.sleep(0.2)
    return subprocess.CompletedProcess(cmd, p.returncode, log.read_text(errors="replace"), None)


def build_solvers(toolchain: Toolchain, solvers_dir: Path | None = None, *,
                  progress: bool = True, force: bool = False,
                  cache: Path | None = None) -> tuple[str, ...]:
    """Run ``solvers/Allwmake`` in the build environment unless the sources are unchanged.

    Parameters
    ----------
    toolchain : Toolchain
        Must have a build environment (:attr:`Toolchain.can_build`).
    solvers_dir : Path, optional
        Default :func:`smcflow.foam.toolchain.solvers_source_dir`.
    progress : bool
        Report what happens.
    force : bool
        Rebuild even if the hash matches.
    cache : Path, optional
        Cache folder holding the stamp and the build log (default
        :func:`smcflow.foam.toolchain.cache_dir`).

    Returns
    -------
    tuple of str
        The executables that ``Make/files`` declare (all present after a successful build).

    Raises
    ------
    OpenFOAMError
        When the build fails (quoting the compiler errors; the log is kept) or an expected
        executable is missing afterwards.
    """
    sdir = Path(solvers_dir) if solvers_dir is not None else solvers_source_dir()
    allwmake = sdir / "Allwmake"
    if not allwmake.is_file():
        _say(progress, f"no {allwmake} yet: skipping the solver build")
        return ()
    if not toolchain.can_build:
        raise OpenFOAMError("no build environment (wmake + headers); run `smcflow bootstrap`")
    expected = expected_solvers(sdir)
    libraries = expected_libraries(sdir)
    digest = solvers_hash(sdir, f"{toolchain.kind}:{toolchain.version}:{toolchain.source_dir}")
    cache = Path(cache) if cache is not None else cache_dir()
    stamp = _solver_stamp(toolchain.user_appbin, cache)
    up_to_date = (stamp.is_file() and stamp.read_text().strip() == digest
                  and all((toolchain.user_appbin / e).is_file() for e in expected)
                  and all((toolchain.user_libbin / lib).is_file() for lib in libraries))
    if up_to_date and not force:
        _say(progress, f"solvers up to date: {', '.join(expected) or '(none declared)'}")
        return expected
    toolchain.user_appbin.mkdir(parents=True, exist_ok=True)
    toolchain.user_libbin.mkdir(parents=True, exist_ok=True)
    log = cache / "logs" / "solvers-Allwmake.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    _say(progress, f"building solvers ({allwmake}); log: {log}")
    env = dict(toolchain.build_env or {})
    t0 = time.time()
    proc = _run_with_compile_bar(["bash", str(allwmake)], sdir, env, log,
                                 _count_sources(sdir), progress)
    # wmake-based Allwmake scripts often exit 0 after a failed compile, and a stale executable
    # from an earlier build may still be there: compiler/linker errors count as failure too
    errors = [ln for ln in proc.stdout.splitlines()
              if re.search(r"(\berror:|undefined reference|Error \d+\s*$)", ln)]
    missing = ([e for e in expected if not (toolchain.user_appbin / e).is_file()]
               + [lib for lib in libraries if not (toolchain.user_libbin / lib).is_file()])
    if proc.returncode != 0 or missing or errors:
        what = (f"missing after the build: {', '.join(missing)}" if missing
                else f"exit code {proc.returncode}, {len(errors)} error line(s)")
        quote = "\n".join(errors[:30]) or "\n".join(proc.stdout.splitlines()[-30:])
        raise OpenFOAMError(f"building the solvers in {sdir} failed ({what})",
                            case_dir=str(sdir), log=str(log), fatal=quote)
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(digest + "\n")
    _say(progress, f"built {', '.join(expected) or '(nothing declared)'} in {time.time() - t0:.0f} s "
                   f"-> {toolchain.user_appbin}")
    return expected


# ----------------------------------------------------------------------------- public entry

def pending_steps(cache: Path | None = None, solvers_dir: Path | None = None) -> list[str]:
    """Steps that :func:`bootstrap` would still do; empty when everything is cached.

    Possible entries: ``"openfoam"`` (no OpenFOAM found), ``"source"``, ``"wmake"``,
    ``"lninclude"``, ``"solvers"``.
    """
    cache = cache or cache_dir()
    try:
        tc = find_toolchain(cache)
    except OpenFOAMError:
        return ["openfoam", "source", "wmake", "lninclude", "solvers"]
    steps: list[str] = []
    if tc.kind == "debian":
        tree = debian_source_tree(tc.version, cache)
        steps += [s for s in ("source", "wmake", "lninclude") if not _stamp(tree, s).is_file()]
        if steps:
            tc = None  # type: ignore[assignment]
    sdir = Path(solvers_dir) if solvers_dir is not None else solvers_source_dir()
    if (sdir / "Allwmake").is_file():
        if tc is None:
            steps.append("solvers")
        else:
            digest = solvers_hash(sdir, f"{tc.kind}:{tc.version}:{tc.source_dir}")
            stamp = _solver_stamp(tc.user_appbin, cache)
            if not (stamp.is_file() and stamp.read_text().strip() == digest
                    and all(tc.has_solver(e) for e in expected_solvers(sdir))
                    and all((tc.user_libbin / lib).is_file() for lib in expected_libraries(sdir))):
                steps.append("solvers")
    return steps


def bootstrap(progress: bool = True, *, cache: Path | None = None,
              solvers_dir: Path | None = None, build: bool = True,
              force: bool = False, libraries: Sequence[str] | None = None) -> Toolchain:
    """Locate or install OpenFOAM, make a build environment, build the project's solvers.

    See the module docstring for the steps. Idempotent: every step is cached.

    Parameters
    ----------
    progress : bool
        Print what is done, with tqdm bars for long steps.
    cache : Path, optional
        Cache folder; default ``$SMCFLOW_CACHE`` or ``~/.cache/smcflow``.
    solvers_dir : Path, optional
        The solvers' folder; default ``solvers/`` of the checkout (``$SMCFLOW_SOLVERS``).
    build : bool
        Build the solvers (step 7). False stops after the build environment.
    force : bool
        Rebuild the solvers even when their sources are unchanged.
    libraries : sequence of str, optional
        ``src/`` libraries to make ``lnInclude`` for (e.g. ``["OpenFOAM", "OSspecific/POSIX",
        "finiteVolume", "meshTools"]``); default all of them, so any solver compiles.

    Returns
    -------
    Toolchain
        The toolchain as :func:`smcflow.foam.toolchain.find_toolchain` sees it afterwards.

    Raises
    ------
    OpenFOAMError
        With the fix, when a step cannot be done (not root, not Debian, build failure).
    """
    cache = Path(cache) if cache is not None else cache_dir()
    with _locked(cache):
        log = cache / "logs" / "bootstrap.log"
        tc: Toolchain | None
        try:
            tc = find_toolchain(cache)
        except OpenFOAMError:
            tc = None
        if tc is None or tc.kind == "debian":
            if not _is_debian_like():
                raise OpenFOAMError(
                    "no OpenFOAM development environment found (wmake not on PATH) and this is not "
                    "Debian/Ubuntu. Fix: install OpenFOAM and source its etc/bashrc, then rerun "
                    "`smcflow bootstrap`.")
            tree_ready = tc is not None and all(
                _stamp(debian_source_tree(tc.version, cache), s).is_file()
                for s in ("source", "wmake", "lninclude"))
            if tree_ready and tc is not None:
                # a Debian point release (new upstream patch level) needs its own headers
                _, _, src_now = _dpkg_status(["openfoam"])["openfoam"]
                upstream = src_now.split(":")[-1].rsplit("-", 1)[0]
                tree = debian_source_tree(tc.version, cache)
                if upstream and f"openfoam_{upstream}.orig" not in _stamp(tree, "source").read_text():
                    _say(progress, f"openfoam {src_now} differs from the cached headers: re-extracting")
                    shutil.rmtree(tree / _STAMPS)
                    tree_ready = False
            if not tree_ready:
                _ensure_packages(log, progress)
                installed, _, src_version = _dpkg_status(["openfoam"])["openfoam"]
                if not installed:
                    raise OpenFOAMError("package openfoam still not installed after apt-get", log=str(log))
                tc = find_toolchain(cache)
                tree = debian_source_tree(tc.version, cache)
                if not _stamp(tree, "source").is_file():
                    _ensure_deb_src(log, progress)
                    tarball = _download_source(src_version, cache / "downloads", log, progress)
                else:
                    tarball = Path(_stamp(tree, "source").read_text())
                libbin = tc.libbin or _find_libbin()
                assert libbin is not None
                env = debian_build_env(tree, os.environ, libbin, tc.user_appbin, tc.user_libbin,
                                       tc.version)
                prepare_source_tree(cache / "downloads" / tarball.name if not tarball.is_absolute()
                                    else tarball, tree, env, progress=progress,
                                    libraries=libraries)
                tc = find_toolchain(cache)
        else:
            _say(progress, f"using the sourced OpenFOAM {tc.version} at {tc.project_dir}")
        if build:
            build_solvers(tc, solvers_dir, progress=progress, force=force, cache=cache)
            tc = find_toolchain(cache)
        _say(progress, f"OpenFOAM {tc.version} ({tc.kind}); solvers in {tc.user_appbin}: "
                       f"{', '.join(tc.solvers) or 'none'}")
        return tc
