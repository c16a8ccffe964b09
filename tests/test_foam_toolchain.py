"""Toolchain discovery, the bootstrap's apt/stamp/hash logic, a fresh build from an empty
cache, and ``smcflow doctor``.

The fresh build test runs the Debian path of :func:`smcflow.foam.bootstrap.bootstrap` into an
empty cache (only the source tarball, downloaded by the CI's own ``smcflow bootstrap``, is
linked in): extraction, wmake's tools, all ``lnInclude`` folders, then an ``Allwmake`` that
compiles a small application which is run on a blockMesh box and must report its closed-form
cell count and volume. A second ``bootstrap`` must do nothing.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from smcflow.errors import OpenFOAMError
from smcflow.foam.bootstrap import (
    bootstrap,
    deb_src_stanza,
    pending_steps,
    solvers_hash,
)
from smcflow.foam.toolchain import MPI_ROOT_ENV, cache_dir, expected_solvers, find_toolchain

from conftest import write_cavity_case

DEBIAN_SOURCES = """\
Types: deb
# http://snapshot.debian.org/archive/debian/20250520T000000Z
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://deb.debian.org/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
"""

NODESOURCE = """\
Types: deb
URIs: https://deb.nodesource.com/node_20.x
Suites: nodistro
Components: main
"""


# ---------------------------------------------------------------- pure logic

def test_deb_src_stanza_copies_the_release_entry(tmp_path):
    d = tmp_path / "sources.list.d"
    d.mkdir()
    (d / "debian.sources").write_text(DEBIAN_SOURCES)
    (d / "nodesource.sources").write_text(NODESOURCE)
    (d / "google.list").write_text("deb https://packages.cloud.google.com/apt cloud-sdk-bookworm main\n")
    st = deb_src_stanza("bookworm", d, tmp_path / "sources.list")
    assert "Types: deb-src" in st and "URIs: http://deb.debian.org/debian\n" in st
    assert "Suites: bookworm\n" in st and "Components: main" in st
    assert "Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg" in st
    # idempotent: once a deb-src for the suite exists, nothing more is added
    (d / "smcflow-deb-src.sources").write_text(st)
    assert deb_src_stanza("bookworm", d, tmp_path / "sources.list") is None


def test_deb_src_stanza_one_line_format_and_missing_entry(tmp_path):
    d = tmp_path / "empty.d"
    d.mkdir()
    lst = tmp_path / "sources.list"
    lst.write_text("deb [signed-by=/k.gpg] http://archive.ubuntu.com/ubuntu jammy main universe\n")
    st = deb_src_stanza("jammy", d, lst)
    assert "URIs: http://archive.ubuntu.com/ubuntu" in st and "Components: main universe" in st
    assert "Signed-By: /k.gpg" in st
    lst.write_text(lst.read_text() + "deb-src http://archive.ubuntu.com/ubuntu jammy main universe\n")
    assert deb_src_stanza("jammy", d, lst) is None
    with pytest.raises(OpenFOAMError, match="no apt `deb` entry"):
        deb_src_stanza("trixie", d, lst)


def test_solvers_hash_tracks_sources_not_build_products(tmp_path):
    app = tmp_path / "myFoam"
    (app / "Make" / "linux64GccDPInt32Opt").mkdir(parents=True)
    (app / "myFoam.C").write_text("int main(){}\n")
    (app / "Make" / "files").write_text("myFoam.C\n\nEXE = $(FOAM_USER_APPBIN)/myFoam\n")
    (app / "Make" / "options").write_text("EXE_INC =\n")
    h0 = solvers_hash(tmp_path)
    (app / "Make" / "linux64GccDPInt32Opt" / "myFoam.o").write_bytes(b"\0obj")
    (app / "Make" / "linux64GccDPInt32Opt" / "options").write_text("generated")
    (app / "lnInclude").mkdir()
    (app / "lnInclude" / "x.H").write_text("link")
    assert solvers_hash(tmp_path) == h0
    (app / "UEqn.H").write_text("// new equation\n")
    assert solvers_hash(tmp_path) != h0
    assert solvers_hash(tmp_path, "toolchain-a") != solvers_hash(tmp_path, "toolchain-b")
    assert expected_solvers(tmp_path) == ("myFoam",)


def test_cache_dir_follows_smcflow_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("SMCFLOW_CACHE", str(tmp_path / "c"))
    assert cache_dir() == (tmp_path / "c").resolve()
    monkeypatch.delenv("SMCFLOW_CACHE")
    assert cache_dir() == Path.home() / ".cache" / "smcflow"


def test_find_toolchain_without_openfoam_says_how_to_fix(tmp_path):
    env = {"PATH": str(tmp_path), "HOME": str(tmp_path)}      # no wmake, no blockMesh
    with pytest.raises(OpenFOAMError, match="smcflow bootstrap"):
        find_toolchain(tmp_path, environ=env)


# ---------------------------------------------------------------- real toolchain

@pytest.mark.openfoam
def test_find_toolchain_run_environment(openfoam):
    tc = openfoam
    assert tc.version.startswith("v") and tc.api and tc.api >= 1906
    for k, v in MPI_ROOT_ENV.items():
        assert tc.run_env[k] == v
    assert tc.run_env["PATH"].split(os.pathsep)[0] == str(tc.user_appbin)
    # OpenFOAM finds its etc/controlDict only through the run environment's WM_PROJECT_DIR
    ctrl = Path(tc.run_env["WM_PROJECT_DIR"]) / "etc" / "controlDict"
    out = subprocess.run([str(tc.require("foamDictionary")), "-entry",
                          "OptimisationSwitches/fileHandler", "-value", str(ctrl)],
                         env=dict(tc.run_env), capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "uncollated", out.stdout + out.stderr


def _write_mesh_info_app(solvers: Path) -> Path:
    """A small application of ours: prints the global cell count and mesh volume."""
    app = solvers / "smcflowMeshInfo"
    (app / "Make").mkdir(parents=True)
    (app / "smcflowMeshInfo.C").write_text(
        '#include "fvCFD.H"\n'
        "int main(int argc, char *argv[])\n{\n"
        '    #include "setRootCase.H"\n    #include "createTime.H"\n    #include "createMesh.H"\n'
        '    Info<< "nCells " << returnReduce(mesh.nCells(), sumOp<label>())\n'
        '        << " volume " << gSum(mesh.V()) << endl;\n    return 0;\n}\n')
    (app / "Make" / "files").write_text("smcflowMeshInfo.C\n\nEXE = $(FOAM_USER_APPBIN)/smcflowMeshInfo\n")
    (app / "Make" / "options").write_text(
        "EXE_INC = -I$(LIB_SRC)/finiteVolume/lnInclude -I$(LIB_SRC)/meshTools/lnInclude\n"
        "EXE_LIBS = -lfiniteVolume -lmeshTools\n")
    (solvers / "Allwmake").write_text('#!/bin/sh\ncd "${0%/*}" || exit 1\nwmake smcflowMeshInfo\n')
    return app


def _mesh_info(case: Path, tc) -> tuple[int, float]:
    """Run smcflowMeshInfo on a 6×4×2 box of 0.3×0.2×0.1 m written with blockMesh."""
    from smcflow.foam.dictionary import box_block_mesh, write_foam_dict
    from smcflow.foam.runner import run_utility

    case = write_cavity_case(case)
    write_foam_dict(case / "system" / "blockMeshDict", box_block_mesh(
        (0, 0, 0), (0.3, 0.2, 0.1), (6, 4, 2),
        {s: "walls" for s in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")}))
    run_utility(case, "blockMesh", toolchain=tc)
    res = run_utility(case, "smcflowMeshInfo", toolchain=tc)
    assert res.command[0] == str(tc.user_appbin / "smcflowMeshInfo")     # ours, not a stock one
    line = next(ln for ln in res.log.read_text().splitlines() if ln.startswith("nCells"))
    return int(line.split()[1]), float(line.split()[3])


@pytest.mark.openfoam(build=True)
def test_fresh_cache_bootstrap_builds_and_runs_our_application(openfoam, tmp_path):
    """The Debian path from an empty cache; closed form: a 6×4×2 box of 0.3×0.2×0.1 m."""
    if openfoam.kind != "debian":
        pytest.skip("a sourced OpenFOAM environment is used as it is; no Debian build path")
    tarballs = sorted((cache_dir() / "downloads").glob("openfoam_*.orig.tar.*"))
    assert tarballs, "the CI's `smcflow bootstrap` should have downloaded the source tarball"
    cache = tmp_path / "cache"
    (cache / "downloads").mkdir(parents=True)
    os.symlink(tarballs[0], cache / "downloads" / tarballs[0].name)
    solvers = tmp_path / "solvers"
    app = _write_mesh_info_app(solvers)
    try:
        _fresh_bootstrap_checks(cache, solvers, app, tmp_path)
    finally:
        # ~10 000 files and links: deleting them takes longer than the test on a slow disk, so
        # they go in the background now instead of in some later pytest session's tmp rotation
        trash = tmp_path / "trash"
        cache.rename(trash)
        subprocess.Popen(["rm", "-rf", str(trash)], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _fresh_bootstrap_checks(cache: Path, solvers: Path, app: Path, tmp_path: Path) -> None:
    assert pending_steps(cache, solvers) == ["source", "wmake", "lninclude", "solvers"]
    # lnInclude only for what the application includes; the CI's own bootstrap makes all of src/
    libs = ["OpenFOAM", "OSspecific/POSIX", "finiteVolume", "meshTools"]
    tc = bootstrap(progress=False, cache=cache, solvers_dir=solvers, libraries=libs)
    assert tc.kind == "debian" and tc.can_build and tc.solvers == ("smcflowMeshInfo",)
    assert (cache / "openfoam-v1912" / "src" / "finiteVolume" / "lnInclude" / "fvCFD.H").exists()
    assert (cache / "openfoam-v1912" / "applications" / "solvers" / "multiphase" / "VoF"
            / "alphaEqnSubCycle.H").is_file()
    assert not (cache / "openfoam-v1912" / "tutorials").exists()    # selective extraction

    n, vol = _mesh_info(tmp_path / "box", tc)
    assert n == 48 and vol == pytest.approx(0.3 * 0.2 * 0.1, rel=1e-12)

    # cached: a second bootstrap does no work (the build log is not rewritten)
    log = cache / "logs" / "solvers-Allwmake.log"
    stamp = log.stat().st_mtime_ns
    assert pending_steps(cache, solvers) == []
    bootstrap(progress=False, cache=cache, solvers_dir=solvers)
    assert log.stat().st_mtime_ns == stamp
    # a changed source makes the solvers pending again
    (app / "smcflowMeshInfo.C").write_text((app / "smcflowMeshInfo.C").read_text() + "// edit\n")
    assert pending_steps(cache, solvers) == ["solvers"]


@pytest.mark.openfoam(build=True)
def test_failed_solver_build_raises_with_compiler_errors(openfoam, tmp_path):
    solvers = tmp_path / "solvers"
    app = solvers / "brokenFoam"
    (app / "Make").mkdir(parents=True)
    (app / "brokenFoam.C").write_text("int main() { undefinedThing(); }\n")
    (app / "Make" / "files").write_text("brokenFoam.C\n\nEXE = $(FOAM_USER_APPBIN)/brokenFoam\n")
    (app / "Make" / "options").write_text(
        "EXE_INC = -I$(LIB_SRC)/finiteVolume/lnInclude -I$(LIB_SRC)/meshTools/lnInclude\n"
        "EXE_LIBS = -lfiniteVolume -lmeshTools\n")
    (solvers / "Allwmake").write_text('#!/bin/sh\ncd "${0%/*}" || exit 1\nwmake brokenFoam\n')
    from smcflow.foam.bootstrap import build_solvers
    with pytest.raises(OpenFOAMError) as err:
        build_solvers(openfoam, solvers, progress=False, cache=tmp_path / "cache")
    assert "undefinedThing" in err.value.fatal and "brokenFoam" in str(err.value)
    assert Path(err.value.log).is_file()


@pytest.mark.openfoam
def test_doctor_reports_and_exits_nonzero_with_the_fix(tmp_path, monkeypatch):
    from smcflow.cli.doctor import command

    empty = tmp_path / "nosolvers"
    empty.mkdir()
    monkeypatch.setenv("SMCFLOW_SOLVERS", str(empty))
    good = CliRunner().invoke(command, [])
    assert good.exit_code == 0, good.output
    assert "v1912" in good.output or "version" in good.output
    assert "mpirun -np 2" in good.output and "PyFoam" in good.output and "all good" in good.output

    app = tmp_path / "solvers" / "smcflowNoSuchFoam" / "Make"
    app.mkdir(parents=True)
    (app / "files").write_text("x.C\n\nEXE = $(FOAM_USER_APPBIN)/smcflowNoSuchFoam\n")
    monkeypatch.setenv("SMCFLOW_SOLVERS", str(tmp_path / "solvers"))
    bad = CliRunner().invoke(command, ["--no-mpi-run"])
    assert bad.exit_code == 1
    assert "[FAIL] smcflowNoSuchFoam" in bad.output and "fix: smcflow bootstrap" in bad.output


@pytest.mark.openfoam(build=True)
def test_sourced_environment_is_used_as_it_is(openfoam, tmp_path, monkeypatch):
    """A workstation that sourced OpenFOAM's bashrc: wmake on PATH, WM_PROJECT_DIR set.

    Emulated with the bootstrap's own build environment exported into the process; the
    bootstrap must then not touch apt or the cache tree, and build into $FOAM_USER_APPBIN.
    """
    env = dict(openfoam.build_env)
    env["FOAM_USER_APPBIN"] = str(tmp_path / "user" / "bin")
    env["FOAM_USER_LIBBIN"] = str(tmp_path / "user" / "lib")
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    solvers = tmp_path / "solvers"
    _write_mesh_info_app(solvers)
    tc = bootstrap(progress=False, cache=tmp_path / "cache", solvers_dir=solvers)
    assert tc.kind == "sourced" and tc.project_dir == Path(env["WM_PROJECT_DIR"])
    assert tc.user_appbin == tmp_path / "user" / "bin" and tc.solvers == ("smcflowMeshInfo",)
    assert not (tmp_path / "cache" / "openfoam-v1912").exists()
    n, vol = _mesh_info(tmp_path / "box", tc)
    assert n == 48 and vol == pytest.approx(0.006, rel=1e-12)


@pytest.mark.parametrize("ci, outcome", [("", {"skipped": 1, "passed": 1}),
                                          ("true", {"errors": 1, "passed": 1})])
def test_openfoam_marker_skips_without_openfoam_but_fails_in_ci(pytester, monkeypatch, ci, outcome):
    import sys

    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text())
    pytester.makepyfile(test_inner="""
        import pytest

        @pytest.mark.openfoam
        def test_needs_openfoam():
            pass

        def test_plain():
            pass
    """)
    monkeypatch.setenv("PATH", str(Path(sys.executable).parent))   # hides blockMesh, wmake
    monkeypatch.delenv("WM_PROJECT_DIR", raising=False)
    monkeypatch.setenv("CI", ci)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "-rs")
    result.assert_outcomes(**outcome)
    result.stdout.fnmatch_lines(["*OpenFOAM not available*smcflow bootstrap*"])
