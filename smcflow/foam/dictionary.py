"""OpenFOAM dictionaries from Python: writing, reading and updating case files with PyFoam.

Python values map to OpenFOAM syntax as follows (rendered by PyFoam's ``FoamFileGenerator``):

=====================  ==============================================
Python                 OpenFOAM
=====================  ==============================================
``dict``               sub-dictionary, insertion order kept
``list``, ndarray      list ``( a b c )``
``tuple``              space-separated entry ``a b c`` (e.g. dimensioned values)
``bool``               ``yes`` / ``no``
:func:`vector`         ``(x y z)``
:func:`dimensions`     ``[0 2 -1 0 0 0 0]``
:func:`uniform`        ``uniform <value>``
:func:`nonuniform`     ``nonuniform List<scalar|vector> N ( ... )``
:func:`raw`            the text as it is (``#include``, ``$macro``, compact rows)
=====================  ==============================================

Values are written in SI units, as stored; full ``repr`` precision is kept for floats.
Every file smcflow writes for OpenFOAM starts with the one ``FoamFile`` header of
:func:`foam_header`. The ``blockMeshDict`` builders :func:`block_mesh_dict` and :func:`box_block_mesh` return plain
data for :func:`write_foam_dict`.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np
from PyFoam.Basics.DataStructures import (
    DictProxy,
    Dimension,
    Field,
    FixedLength,
    TupleProxy,
    Unparsed,
    Vector,
)
from PyFoam.Basics.FoamFileGenerator import FoamFileGenerator

from smcflow.errors import InputError
from smcflow.foam.case import Case

__all__ = [
    "vector",
    "dimensions",
    "uniform",
    "nonuniform",
    "raw",
    "foam_header",
    "foam_dict_text",
    "write_foam_dict",
    "read_foam_dict",
    "update_foam_dict",
    "copy_case_template",
    "block_mesh_dict",
    "box_block_mesh",
    "decompose_par_dict",
]


def _num(x: float) -> str:
    # shortest text that reads back to the same double (PyFoam's Vector uses %g: 6 digits)
    return repr(float(x))


def vector(x: float, y: float, z: float) -> Unparsed:
    """An OpenFOAM vector ``(x y z)`` at full double precision."""
    return Unparsed(f"({_num(x)} {_num(y)} {_num(z)})")


def dimensions(kg: int = 0, m: int = 0, s: int = 0, K: int = 0, mol: int = 0, A: int = 0,
               cd: int = 0) -> Dimension:
    """OpenFOAM dimension set ``[kg m s K mol A cd]`` (exponents of the SI base units)."""
    return Dimension(kg, m, s, K, mol, A, cd)


def uniform(value: float | Sequence[float]) -> Unparsed:
    """A ``uniform`` field value: a scalar, or a 3-vector given as a sequence."""
    if np.ndim(value) == 0:
        return Unparsed(f"uniform {_num(value)}")  # type: ignore[arg-type]
    v = np.asarray(value, dtype=float).ravel()
    if v.size != 3:
        raise InputError(f"uniform(value): expected a scalar or 3 components, got {v.size}")
    return Unparsed(f"uniform ({_num(v[0])} {_num(v[1])} {_num(v[2])})")


def nonuniform(values: np.ndarray) -> Unparsed:
    """A ``nonuniform List<scalar>`` (shape (n,)) or ``List<vector>`` (shape (n, 3)) value."""
    a = np.asarray(values, dtype=float)
    if a.ndim == 1:
        body = "\n".join(_num(x) for x in a)
        return Unparsed(f"nonuniform List<scalar> {len(a)}\n(\n{body}\n)")
    if a.ndim == 2 and a.shape[1] == 3:
        body = "\n".join(f"({_num(r[0])} {_num(r[1])} {_num(r[2])})" for r in a)
        return Unparsed(f"nonuniform List<vector> {len(a)}\n(\n{body}\n)")
    raise InputError(f"nonuniform(values): expected shape (n,) or (n, 3), got {a.shape}")


def raw(text: str) -> Unparsed:
    """Text written verbatim (``#include "x"``, ``$var``, or a compact row like a block)."""
    return Unparsed(text)


def _to_pyfoam(value: Any) -> Any:
    if isinstance(value, (DictProxy, Vector, Dimension, Field, Unparsed, TupleProxy)):
        return value
    if isinstance(value, Mapping):
        d = DictProxy()
        for k, v in value.items():
            d[str(k)] = _to_pyfoam(v)
        return d
    if isinstance(value, tuple):
        return TupleProxy([_to_pyfoam(v) for v in value])
    if isinstance(value, np.ndarray):
        return [_to_pyfoam(v) for v in value.tolist()]
    if isinstance(value, list):
        return [_to_pyfoam(v) for v in value]
    if isinstance(value, (np.floating,)):
        return float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, Path):
        return f'"{value}"'
    return value


def foam_header(cls: str, object_name: str, location: str | None = None, note: str | None = None) -> str:
    """The ``FoamFile`` header that opens an OpenFOAM file, followed by a blank line.

    Parameters
    ----------
    cls : str
        The ``class``: ``dictionary``, ``volScalarField``, ``labelList``, ``polyBoundaryMesh``...
    object_name : str
        The ``object`` (usually the file name).
    location : str, optional
        The ``location`` (the file's folder in the case: ``"system"``, ``"0"``,
        ``"constant/polyMesh"``).
    note : str, optional
        The ``note`` (OpenFOAM writes the mesh sizes there for a polyMesh).
    """
    for key, value in (("cls", cls), ("object_name", object_name), ("location", location or ""),
                       ("note", note or "")):
        if any(c in value for c in '";{}\n'):
            raise InputError(f"foam_header({key}): {value!r} holds a character OpenFOAM cannot read there "
                             "(quote, semicolon, brace or line break)")
    lines = ["FoamFile", "{", "    version     2.0;", "    format      ascii;", f"    class       {cls};"]
    if note:
        lines.append(f'    note        "{note}";')
    if location:
        lines.append(f'    location    "{location}";')
    lines += [f"    object      {object_name};", "}", "", ""]
    return "\n".join(lines)


def foam_dict_text(data: Mapping[str, Any], *, object_name: str, cls: str = "dictionary",
                   location: str | None = None) -> str:
    """Render ``data`` as an OpenFOAM dictionary file, with its ``FoamFile`` header.

    Parameters
    ----------
    data : Mapping
        Entries, see the module docstring for the mapping of Python values.
    object_name : str
        The ``object`` of the header (usually the file name).
    cls : str
        The ``class`` of the header: ``dictionary``, ``volScalarField``, ``volVectorField``...
    location : str, optional
        The ``location`` of the header (e.g. ``"system"``, ``"0"``).
    """
    if not isinstance(data, Mapping):
        raise InputError(f"foam_dict_text(data): expected a mapping, got {type(data).__name__}")
    body = FoamFileGenerator(_to_pyfoam(data), header=None, longListThreshold=None).makeString()
    return ("/*--------------------------------*- C++ -*----------------------------------*\\\n"
            "  written by smcflow (PyFoam FoamFileGenerator)\n"
            "\\*---------------------------------------------------------------------------*/\n"
            + foam_header(cls, object_name, location) + body
            + "\n// ************************************************************************* //\n")


def write_foam_dict(path: str | Path, data: Mapping[str, Any], *, cls: str = "dictionary",
                    object_name: str | None = None) -> Path:
    """Write ``data`` to ``path`` as an OpenFOAM dictionary; parent folders are created.

    The header's ``object`` is the file name and ``location`` its folder name (``system``,
    ``constant``, ``0``...) unless given.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(foam_dict_text(data, object_name=object_name or path.name, cls=cls,
                                   location=path.parent.name or None))
    return path


def read_foam_dict(path: str | Path) -> Any:
    """Parse an OpenFOAM dictionary file with PyFoam's ``ParsedParameterFile``.

    Returns
    -------
    PyFoam ``ParsedParameterFile``
        Supports ``pf["key"]`` access, ``pf.content`` (the parsed data), ``pf.writeFile()``.

    Raises
    ------
    InputError
        When the file does not exist or cannot be parsed (the message names the file).
    """
    from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile

    path = Path(path)
    if not path.is_file():
        raise InputError(f"OpenFOAM dictionary {path} does not exist")
    try:
        return ParsedParameterFile(str(path), doMacroExpansion=False)
    except Exception as e:  # PyFoam raises its own parse errors (FoamParserError, PyFoamException)
        raise InputError(f"cannot parse OpenFOAM dictionary {path}: {e}") from e


def _full_precision(obj: Any) -> Any:
    """Replace PyFoam vectors/tensors (written with ``%g``: 6 digits) by exact text, in place.

    Applied to everything PyFoam parsed, so that a template entry nobody changed keeps all
    its digits when :func:`update_foam_dict` writes the file back.
    """
    if isinstance(obj, FixedLength):
        return Unparsed("(" + " ".join(_num(v) if isinstance(v, float) else str(v)
                                       for v in obj.vals) + ")")
    if isinstance(obj, Field):
        obj.val = _full_precision(obj.val)
        return obj
    if isinstance(obj, dict):
        for k in list(obj.keys()):
            obj[k] = _full_precision(obj[k])
        return obj
    if isinstance(obj, list):
        for i, v in enumerate(obj):
            obj[i] = _full_precision(v)
        return obj
    return obj


def _merge(target: Any, changes: Mapping[str, Any], where: str) -> None:
    for key, val in changes.items():
        if isinstance(val, Mapping) and not isinstance(val, DictProxy) and key in target \
                and isinstance(target[key], (dict, DictProxy)):
            _merge(target[key], val, f"{where}/{key}")
        else:
            target[key] = _to_pyfoam(val)


def update_foam_dict(path: str | Path, changes: Mapping[str, Any]) -> Path:
    """Set entries of an existing dictionary file (nested mappings update sub-dictionaries).

    Used to fill a case template from ``of_cases/``: keys not in ``changes`` keep the
    template's values and comments-free formatting of PyFoam.

    Parameters
    ----------
    path : path
        The dictionary file (e.g. ``case/constant/transportProperties``).
    changes : Mapping
        ``{"endTime": 2.0, "functions": {"forces": {"patches": ["top"]}}}``.
    """
    pf = read_foam_dict(path)
    _full_precision(pf.content)
    _merge(pf.content, changes, str(path))
    pf.writeFile()
    return Path(path)


def copy_case_template(template: str | Path, case: str | Path, *, overwrite: bool = False) -> Path:
    """Copy a case template folder (``of_cases/<name>``) to ``case``.

    Parameters
    ----------
    template : path
        Folder with ``system/`` (and usually ``constant/`` and ``0/``).
    case : path
        Destination; must not exist unless ``overwrite``.
    overwrite : bool
        Clear an existing ``case`` first: only what a case of smcflow and OpenFOAM holds
        (:meth:`smcflow.foam.case.Case.clear`); a folder with the user's files is refused.

    Raises
    ------
    InputError
        When the template has no ``system/controlDict``, ``case`` exists (without ``overwrite``)
        or holds files smcflow did not write.
    """
    template, case = Path(template), Path(case)
    if not (template / "system" / "controlDict").is_file():
        raise InputError(f"case template {template}: expected system/controlDict inside")
    if case.exists():
        if not overwrite:
            raise InputError(f"case folder {case} exists; pass overwrite=True to replace it")
        Case(case).clear()
    shutil.copytree(template, case, dirs_exist_ok=True)
    return case


def _ints(seq: Iterable[int]) -> str:
    return "(" + " ".join(str(int(i)) for i in seq) + ")"


def block_mesh_dict(vertices: np.ndarray, blocks: Sequence[Mapping[str, Any]],
                    patches: Mapping[str, tuple[str, Sequence[Sequence[int]]]], *,
                    edges: Sequence[str] = (), scale: float = 1.0,
                    merge_patch_pairs: Sequence[tuple[str, str]] = ()) -> dict[str, Any]:
    """Data of a ``blockMeshDict``, ready for :func:`write_foam_dict`.

    Parameters
    ----------
    vertices : ndarray, shape (n, 3)
        Vertex coordinates in metres.
    blocks : sequence of mapping
        Each ``{"vertices": 8 ids, "cells": (nx, ny, nz), "grading": (gx, gy, gz)}``;
        ``grading`` is optional (uniform) and may hold blockMesh's multi-grading text.
    patches : mapping
        ``{name: (type, [face vertex ids, ...])}`` or ``{name: (type, faces, {extra entries})}``
        (e.g. ``{"neighbourPatch": "right"}`` for a ``cyclic``); type ``patch``, ``wall``,
        ``wedge``, ``empty``, ``symmetryPlane``, ``cyclic``...
    edges : sequence of str
        Curved edges, verbatim (``"arc 1 2 (x y z)"``).
    scale : float
        ``scale`` of v1912 (coordinates are multiplied by it).
    merge_patch_pairs : sequence of (str, str)
        Patch pairs to merge.

    Raises
    ------
    InputError
        For malformed vertices, blocks or faces.
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3 or not np.all(np.isfinite(v)):
        raise InputError(f"block_mesh_dict(vertices): expected finite (n, 3) coordinates, got shape {v.shape}")
    n = len(v)
    rows = []
    for i, b in enumerate(blocks):
        ids = list(b.get("vertices", ()))
        cells = list(b.get("cells", ()))
        if len(ids) != 8 or not all(0 <= int(j) < n for j in ids):
            raise InputError(f"block_mesh_dict(blocks[{i}]['vertices']): expected 8 ids in [0, {n}), got {ids}")
        if len(cells) != 3 or not all(int(c) >= 1 for c in cells):
            raise InputError(f"block_mesh_dict(blocks[{i}]['cells']): expected 3 counts >= 1, got {cells}")
        g = b.get("grading", (1, 1, 1))
        grading = g if isinstance(g, str) else "(" + " ".join(repr(float(x)) for x in g) + ")"
        rows.append(raw(f"hex {_ints(ids)} {_ints(cells)} simpleGrading {grading}"))
    boundary = []
    for name, spec in patches.items():
        if len(spec) not in (2, 3):
            raise InputError(f"block_mesh_dict(patches[{name!r}]): expected (type, faces) or "
                             f"(type, faces, extra entries), got {spec!r}")
        ptype, faces = spec[0], spec[1]
        extra = dict(spec[2]) if len(spec) == 3 else {}
        for f in faces:
            if len(f) not in (3, 4) or not all(0 <= int(j) < n for j in f):
                raise InputError(f"block_mesh_dict(patches[{name!r}]): face {list(f)} is not 3-4 ids in [0, {n})")
        boundary += [name, {"type": ptype, **extra, "faces": [raw(_ints(f)) for f in faces]}]
    return {
        "scale": float(scale),
        "vertices": [raw("(" + " ".join(repr(float(c)) for c in row) + ")") for row in v],
        "blocks": rows,
        "edges": [raw(e) for e in edges],
        "boundary": boundary,
        "mergePatchPairs": [raw(f"({a} {b})") for a, b in merge_patch_pairs],
    }


def box_block_mesh(lo: Sequence[float], hi: Sequence[float], cells: Sequence[int],
                   patches: Mapping[str, str], types: Mapping[str, str] | None = None) -> dict[str, Any]:
    """``blockMeshDict`` data of an axis-aligned box made of one block.

    Parameters
    ----------
    lo, hi : sequence of 3 float
        Opposite corners, in metres.
    cells : sequence of 3 int
        Cell counts along x, y, z.
    patches : mapping
        Patch name of each box face, keys ``xmin xmax ymin ymax zmin zmax``; faces given the
        same name form one patch.
    types : mapping, optional
        Patch type per patch name (default ``patch``); a value may also be a mapping with
        ``type`` and extra entries, e.g. ``{"type": "cyclic", "neighbourPatch": "right"}``.
    """
    lo_, hi_ = np.asarray(lo, float), np.asarray(hi, float)
    if lo_.shape != (3,) or hi_.shape != (3,) or not np.all(hi_ > lo_):
        raise InputError(f"box_block_mesh(lo, hi): expected 3 coordinates each with hi > lo, got {lo}, {hi}")
    x0, y0, z0 = lo_
    x1, y1, z1 = hi_
    verts = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                      [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    # outward-pointing faces (right-hand rule), as blockMesh expects
    faces = {"xmin": (0, 4, 7, 3), "xmax": (1, 2, 6, 5), "ymin": (0, 1, 5, 4),
             "ymax": (3, 7, 6, 2), "zmin": (0, 3, 2, 1), "zmax": (4, 5, 6, 7)}
    unknown = set(patches) - set(faces)
    if unknown or set(patches) != set(faces):
        raise InputError(f"box_block_mesh(patches): expected names for {sorted(faces)}, got {sorted(patches)}")
    types = dict(types or {})
    grouped: dict[str, tuple[str, list, dict]] = {}
    for side, name in patches.items():
        t = types.get(name, "patch")
        spec = dict(t) if isinstance(t, Mapping) else {"type": t}
        ptype = spec.pop("type", "patch")
        grouped.setdefault(name, (ptype, [], spec))[1].append(faces[side])
    return block_mesh_dict(verts, [{"vertices": range(8), "cells": cells}], grouped)


def decompose_par_dict(n: int, method: str = "simple",
                       split: Sequence[int] | None = None) -> dict[str, Any]:
    """``system/decomposeParDict`` data for ``n`` subdomains.

    Parameters
    ----------
    n : int
        Number of subdomains (MPI ranks).
    method : str
        ``"simple"`` (default): a geometric ``split`` of the bounding box. ``"scotch"``:
        graph partitioning; note that Debian 12's ``libscotchDecomp.so`` is a stub that
        refuses to run, so it is only for full OpenFOAM installations.
    split : sequence of 3 int, optional
        Subdomains along x, y, z for ``simple``; default ``(n, 1, 1)``.
    """
    if int(n) < 1:
        raise InputError(f"decompose_par_dict(n): expected >= 1 subdomains, got {n}")
    data: dict[str, Any] = {"numberOfSubdomains": int(n), "method": method}
    if method == "simple":
        sp = tuple(int(k) for k in (split or (n, 1, 1)))
        if len(sp) != 3 or math.prod(sp) != int(n) or min(sp) < 1:
            raise InputError(f"decompose_par_dict(split): expected 3 positive counts whose product is {n}, got {split}")
        data["simpleCoeffs"] = {"n": raw(f"({sp[0]} {sp[1]} {sp[2]})"), "delta": 0.001}
    elif method != "scotch":
        raise InputError(f"decompose_par_dict(method): expected 'simple' or 'scotch', got {method!r}")
    return data
