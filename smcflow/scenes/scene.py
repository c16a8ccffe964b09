"""Scene files: "this material, this charge, this mould, this press" as validated objects.

A scene is a TOML file with the tables ``[scene]``, ``[mould]``, ``[[charge]]``, ``[press]``,
``[material]``, ``[fidelity]``, ``[numerics]`` and ``[outputs]``. A bare number is SI (lengths in
m, speeds in m/s, masses in kg, docs/design.md §6); a string with a unit suffix is accepted
(``radius = "150mm"``, ``speed = "1mm/s"``) and every value is range-checked by
:func:`smcflow.quantities.check`. Optional tables ``[mesostructure]``
(a random stack measured for φ* and α) and ``[ensemble]`` (realizations, sweeps, executor) follow.
A file reference ``"smcflow:NAME"`` points to data shipped with smcflow (``smcflow:LF-SMC-30`` is
the default material card, ``smcflow:records/*.csv`` the example records); other references are
relative to the scene file, and record lists may use glob patterns. :func:`load_scene` checks the whole
file before anything runs: an unknown key (with the closest known one suggested), a value of the
wrong type, a length that is plausible only in millimetres, a charge outside the mould or a
missing record file raise :class:`~smcflow.errors.InputError` naming the file, the key, its line
and what was expected.

Every table and key, with its kind, unit and default, is in :mod:`smcflow.scenes.scene_format`,
rendered as ``docs/scenes.md`` (``python -m smcflow.scenes._reference > docs/scenes.md``);
``smcflow scene new squeeze|plate|demo|ensemble`` prints commented examples.
"""
from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from smcflow.errors import InputError
from smcflow.quantities import QuantityError, check, parse_quantity
from smcflow.plane import outline as _ol
from smcflow.plane.charge import Charge   # the one charge, shared with foam/
from smcflow.plane.outline import Outline, Shape
from smcflow.press import Press                  # the one press, shared with foam/
from smcflow.plane.outline import contains as _contains
from smcflow.rheology.material_card import shipped_card_file
from smcflow.scenes.scene_format import REQUIRED_TABLES, TABLES, VALUE_TYPES

__all__ = [
    "Shape", "Mould", "Charge", "Press", "MaterialSource", "Numerics", "Outputs", "Mesostructure",
    "Ensemble", "Scene", "load_scene", "parse_scene", "shipped_data", "matching_files", "is_pattern", "FIDELITIES",
    "ENSEMBLE_VARIATIONS",
]

FIDELITIES = ("auto", "analytic", "hele-shaw", "resolved")

# Plausible ranges and units are those of smcflow.quantities (one rule for flags, cards, scenes
# and sheets): a bare number is SI, a string may carry a unit suffix ("6.4mm", "0.5mm/s").

# the tables and keys of the format, defined once in smcflow.scenes.scene_format (docs/scenes.md)
_KEYS = {table: set(keys) for table, keys in TABLES.items()}
ENSEMBLE_VARIATIONS = ("mesostructure", "material", "speed")
# material values a scene may set on top of a card (the card's own validation still applies)
_CARD_OVERRIDES = ("mu", "HK", "C", "alpha", "fiber_fraction", "fiber_length", "bundle_width",
                   "bundle_thickness", "density", "name")
_REQUIRED_TABLES = REQUIRED_TABLES
# realizations beyond this are refused at load time (each is a full run: days of work at best)
# realizations beyond this cannot be indexed; a large count below it is refused with a memory and time
# estimate, and an override (--allow-large), by smcflow run before work starts (cli/run.py)
_MAX_REALIZATIONS = 2 ** 31 - 1
# the kind (smcflow.quantities) and range of each number of [material], from the scene format
_MATERIAL_KINDS = {k: (key.kind, key.check_kw) for k, key in TABLES["material"].items()
                   if key.kind not in VALUE_TYPES}


class _Where:
    """Finds the line of a key in the scene's text, for error messages."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.lines = text.splitlines()

    def line(self, table: str, key: str | None = None, index: int | None = None) -> int | None:
        header = re.compile(r"^\s*\[\[?\s*" + re.escape(table) + r"\s*\]\]?\s*(#.*)?$")
        starts = [i for i, ln in enumerate(self.lines) if header.match(ln)]
        if not starts:
            return None
        start = starts[min(index or 0, len(starts) - 1)]
        if key is None:
            return start + 1
        pat = re.compile(r"^\s*" + re.escape(key) + r"\s*=")
        for i in range(start + 1, len(self.lines)):
            if re.match(r"^\s*\[", self.lines[i]):
                break
            if pat.match(self.lines[i]):
                return i + 1
        return start + 1

    def error(self, table: str, key: str | None, message: str, index: int | None = None) -> InputError:
        ln = self.line(table, key, index)
        where = f"{self.path}" + (f", line {ln}" if ln else "")
        name = f"[{table}]" + (f"[{index}]" if index is not None else "") + (f" {key}" if key else "")
        return InputError(f"{where}: {name}: {message}")


@dataclass(frozen=True)
class Mould:
    """The mould cavity (or the platens of a squeeze): its outline polygon and how it was given."""

    outline: Outline
    shape: Shape

    def contains(self, x: float, y: float) -> bool:
        """Whether the point lies inside the cavity."""
        return bool(_contains(self.outline, x, y))

    @property
    def area(self) -> float:
        """Cavity area, m²."""
        return self.outline.area

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax), m."""
        return self.outline.bounds


@dataclass(frozen=True)
class MaterialSource:
    """Where the material comes from: a material ``card`` file, or ``records`` to calibrate
    with the bundle geometry; switches for the three mechanisms of the model.

    ``overrides`` holds card values the scene sets itself (``mu`` Pa·s, ``HK`` Pa·s, ``C``,
    ``alpha``, ``fiber_fraction``, bundle sizes in m, ``density`` kg/m³); ``options`` the
    calibration settings (``mass``, ``films``, ``compliance``, ... as the calibrate command)."""

    card: Path | None = None
    records: tuple[Path, ...] = ()
    options: dict = field(default_factory=dict)
    friction: bool = True
    evolution: bool = True
    segregation: bool = True
    overrides: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Mesostructure:
    """A random planar stack of the scene's bundles, generated to measure φ* (2.18) and α (2.16):
    ``bundles`` per realization, periodic domain side ``size`` (m; default 4 fibre lengths),
    ``seed`` of the numpy Generator, ``realizations`` averaged."""

    bundles: int = 2000
    size: float | None = None
    seed: int = 0
    realizations: int = 1


@dataclass(frozen=True)
class Ensemble:
    """Many realizations or a sweep of one scene: ``realizations`` runs with varied
    ``vary`` ⊆ {mesostructure, material, speed}, optional explicit press ``speeds`` (m/s),
    a Dask ``scheduler`` address (local processes when None) and ``workers``."""

    realizations: int = 1
    seed: int = 0
    vary: tuple[str, ...] = ()
    speeds: tuple[float, ...] = ()
    scheduler: str | None = None
    workers: int | None = None


@dataclass(frozen=True)
class Numerics:
    """In-plane cell size (m), cells across the gap and Courant number (resolved), MPI ranks
    (resolved), field write interval (s); ``refine`` divides every discretisation length and time
    step of the level by 2^refine (:mod:`smcflow.scenes.accuracy`)."""

    cell_size: float | None = None
    cells_gap: int = 10
    courant: float = 0.5
    parallel: int = 1
    write_interval: float | None = None
    front: str = "spreading"
    steps: int = 100
    refine: int = 0


@dataclass(frozen=True)
class Outputs:
    """Results folder and what to write."""

    dir: Path | None = None
    vtk: bool = True
    plots: bool = True


@dataclass(frozen=True)
class Scene:
    """A validated scene. Built by :func:`load_scene` / :func:`parse_scene`."""

    name: str
    mould: Mould
    charges: tuple[Charge, ...]
    press: Press
    material: MaterialSource
    fidelity: str = "auto"
    numerics: Numerics = Numerics()
    outputs: Outputs = Outputs()
    source: Path | None = None
    mesostructure: Mesostructure | None = None
    ensemble: Ensemble | None = None
    description: str = ""
    tolerance: float | None = None

    @property
    def h0(self) -> float:
        """Initial gap: the thickest charge, m."""
        return max(c.thickness for c in self.charges)

    @property
    def charge_volume(self) -> float:
        """Total charge volume, m³."""
        return sum(c.volume for c in self.charges)

    @property
    def is_radial_squeeze(self) -> bool:
        """One disc charge centred in a disc mould (the homogeneous radial squeeze)."""
        m = self.mould.shape
        if m.kind != "disc" or len(self.charges) != 1 or m.notches:
            return False
        c = self.charges[0].shape
        return c.kind == "disc" and math.dist(c.center, m.center) < 1e-9 * m.radius


def load_scene(path: str | Path) -> Scene:
    """Read and validate a scene file.

    Raises
    ------
    InputError
        Naming the file, the key, its line and what was expected.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: scene file not found")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not a UTF-8 text file (byte {e.start}: {e.reason}); save the scene "
                         "as UTF-8 (most editors: 'Save with encoding')") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"{path}: not valid TOML: {e}") from None
    return parse_scene(data, str(path), text, base=path.parent)


def parse_scene(data: dict, path: str = "<scene>", text: str = "", base: Path | None = None) -> Scene:
    """Validate a scene given as a dict (as read from TOML); see :func:`load_scene`."""
    w = _Where(path, text)
    base = base or Path(".")
    for table in data:
        if table not in _KEYS:
            raise w.error(table, None, f"unknown table{_suggest(table, _KEYS)}; expected one of "
                          + ", ".join(f"[{k}]" for k in _KEYS))
    for table in _REQUIRED_TABLES:
        if table not in data:
            raise InputError(f"{path}: missing table [{table}]" if table != "charge"
                             else f"{path}: missing [[charge]]: at least one charge is needed")
    for table, value in data.items():
        entries = value if isinstance(value, list) else [value]
        for i, entry in enumerate(entries):
            if not isinstance(entry, dict):
                raise w.error(table, None, "expected a table")
            for key in entry:
                if key not in _KEYS[table]:
                    raise w.error(table, key, f"unknown key{_suggest(key, _KEYS[table])}; expected one of "
                                  + ", ".join(sorted(_KEYS[table])), i if isinstance(value, list) else None)

    mould = Mould(*_outline(w, "mould", data["mould"], None))
    charges_data = data["charge"] if isinstance(data["charge"], list) else [data["charge"]]
    charges = []
    for i, c in enumerate(charges_data):
        outline, shape = _outline(w, "charge", c, i)
        plies = c.get("plies", 1)
        if not isinstance(plies, int) or isinstance(plies, bool) or plies < 1:
            raise w.error("charge", "plies", f"expected a whole number of plies ≥ 1, got {plies!r}", i)
        if "thickness" in c and "ply_thickness" in c:
            raise w.error("charge", "thickness", "give either thickness or ply_thickness, not both", i)
        if "thickness" in c:
            t = _gap(w, "charge", "thickness", c, i) / plies
        else:
            t = _gap(w, "charge", "ply_thickness", c, i)
        mass = _qty(w, "charge", "mass", c, "mass", i) if "mass" in c else None
        charge = Charge(outline, plies, t, mass, str(c.get("name", f"charge{i}")), shape)
        _check_inside(w, mould, charge, i)
        charges.append(charge)

    p = data["press"]
    final_gap = _gap(w, "press", "final_gap", p)
    if "speed" in p and "speed_profile" in p:
        raise w.error("press", "speed_profile", "give either speed or speed_profile, not both")
    profile: tuple = ()
    speed = None
    if "speed_profile" in p:
        prof = p["speed_profile"]
        if not (isinstance(prof, list) and len(prof) >= 2 and all(isinstance(q, list) and len(q) == 2 for q in prof)):
            raise w.error("press", "speed_profile", "expected a list of [gap_m, speed_m_per_s] pairs, at least two")
        pairs = []
        for g, v in prof:
            pairs.append((_checked(w, "press", "speed_profile", g, "gap"),
                          _checked(w, "press", "speed_profile", v, "speed")))
        profile = tuple(pairs)
    elif "speed" not in p:
        raise w.error("press", None, "missing key 'speed' (m/s), or 'speed_profile' ([gap, speed] pairs)")
    else:
        speed = _qty(w, "press", "speed", p, "speed")
    force_limit = _qty(w, "press", "force_limit", p, "force", low=1e-6) if "force_limit" in p else None
    h0 = max(c.thickness for c in charges)
    if final_gap >= h0:
        raise w.error("press", "final_gap", f"the final gap {final_gap:g} m is not smaller than the charge "
                      f"thickness {h0:g} m: the press would never touch the charge")
    try:
        press = Press(final_gap, speed, profile, force_limit)
    except QuantityError as e:        # the press's own checks (e.g. the profile's order), at its line
        raise w.error("press", e.key, e.reason) from None

    material = _material(w, data["material"], base)
    fid = data.get("fidelity", {})
    level = fid.get("level", "auto")
    tolerance = (_qty(w, "fidelity", "tolerance", fid, "fraction", **TABLES["fidelity"]["tolerance"].check_kw)
                 if "tolerance" in fid else None)
    if level not in FIDELITIES:
        raise w.error("fidelity", "level", f"expected one of {', '.join(FIDELITIES)}, got {level!r}"
                      + _suggest(str(level), FIDELITIES))
    n = data.get("numerics", {})
    numerics = Numerics(
        cell_size=_gap(w, "numerics", "cell_size", n, None, kind="length") if "cell_size" in n else None,
        cells_gap=_int(w, "numerics", "cells_gap", n, 10, 2),
        courant=_qty(w, "numerics", "courant", n, "number", low=1e-4, high=50.0) if "courant" in n else 0.5,
        parallel=_int(w, "numerics", "parallel", n, 1, 1),
        write_interval=_qty(w, "numerics", "write_interval", n, "time", low=1e-9) if "write_interval" in n else None,
        front=n.get("front", "spreading"),
        steps=_int(w, "numerics", "steps", n, 100, 2),
        refine=_int(w, "numerics", "refine", n, 0, -3, 4),
    )
    if numerics.front not in ("spreading", "vof"):
        raise w.error("numerics", "front", f"expected 'spreading' or 'vof', got {numerics.front!r}"
                      + _suggest(str(numerics.front), ("spreading", "vof")))
    o = data.get("outputs", {})
    for k in ("vtk", "plots"):
        if not isinstance(o.get(k, True), bool):
            raise w.error("outputs", k, f"expected true or false, got {o[k]!r}")
    if "dir" in o and not isinstance(o["dir"], str):
        raise w.error("outputs", "dir", f"expected a folder name, got {o['dir']!r}")
    outputs = Outputs(dir=(base / o["dir"]) if "dir" in o else None, vtk=o.get("vtk", True),
                      plots=o.get("plots", True))
    name = str(data.get("scene", {}).get("name", Path(path).stem))
    meso = _mesostructure(w, data["mesostructure"]) if "mesostructure" in data else None
    ens = _ensemble(w, data["ensemble"]) if "ensemble" in data else None
    if ens and "speed" in ens.vary and not ens.speeds:
        raise w.error("ensemble", "vary", "varying the speed needs speeds = [v1, v2, ...] (m/s)")
    if ens and "mesostructure" in ens.vary and meso is None:
        raise w.error("ensemble", "vary", "varying the mesostructure needs a [mesostructure] table")
    return Scene(name, mould, tuple(charges), press, material, level, numerics, outputs,
                 Path(path) if path != "<scene>" else None, meso, ens,
                 str(data.get("scene", {}).get("description", "")), tolerance)


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _number(w, table, key, d, index=None, kind="number"):
    """A number of the scene, or a string with a unit suffix of ``kind``, as SI float."""
    v = d.get(key)
    try:
        q = parse_quantity(v, kind)
    except QuantityError as e:
        raise w.error(table, key, e.reason, index) from None
    if not math.isfinite(q):
        raise w.error(table, key, f"expected a finite number, got {v!r}", index)
    return q


def _qty(w, table, key, d, kind, index=None, **kw):
    """A required quantity ``key`` of ``d``, parsed and range-checked (:func:`smcflow.quantities.check`)."""
    if key not in d:
        from smcflow.quantities import KINDS
        unit = KINDS[kind].unit
        raise w.error(table, None, f"missing key '{key}'" + (f" ({unit})" if unit else ""), index)
    return _checked(w, table, key, d[key], kind, index, **kw)


def _checked(w, table, key, v, kind, index=None, **kw):
    try:
        return check("", v, kind, **kw)
    except QuantityError as e:
        raise w.error(table, key, e.reason, index) from None


def _int(w, table, key, d, default, minimum, maximum=None):
    v = d.get(key, default)
    if isinstance(v, float) and v.is_integer():
        v = int(v)                        # 1e8 is a whole number written as a float
    if not isinstance(v, int) or isinstance(v, bool) or v < minimum:
        raise w.error(table, key, f"expected a whole number ≥ {minimum}, got {v!r}")
    if maximum is not None and v > maximum:
        raise w.error(table, key, f"expected at most {maximum}, got {v}: split it into several scenes")
    return v


def _gap(w, table, key, d, index=None, kind="gap"):
    return _qty(w, table, key, d, kind, index)


def _length(w, table, key, d, index):
    return _qty(w, table, key, d, "length", index)


def _point(w, table, key, d, index, default=(0.0, 0.0)):
    v = d.get(key, list(default))
    if not (isinstance(v, list) and len(v) == 2 and all(isinstance(q, (int, float, str)) and not isinstance(q, bool) for q in v)):
        raise w.error(table, key, f"expected a point [x, y] in m, got {v!r}", index)
    out = []
    for q in v:
        x = _number(w, table, key, {key: q}, index, "length")
        if x != 0:
            _checked(w, table, key, abs(x), "position", index)
        out.append(x)
    return out[0], out[1]


def _outline(w, table, d, index) -> tuple[Outline, Shape]:
    shape = d.get("shape")
    shapes = ("disc", "rectangle", "polygon")
    if shape not in shapes:
        raise w.error(table, "shape" if "shape" in d else None,
                      f"expected shape = one of {', '.join(shapes)}, got {shape!r}{_suggest(str(shape), shapes)}", index)
    label = f"[{table}]" + (f"[{index}]" if index is not None else "")
    try:
        if shape == "disc":
            key = "center" if "center" in d else "origin"
            r = _length(w, table, "radius", d, index)
            c = _point(w, table, key, d, index)
            out = _ol.disc(c[0], c[1], r, name=label)
            spec = out.shape
        elif shape == "rectangle":
            width, height = _length(w, table, "width", d, index), _length(w, table, "height", d, index)
            if "center" in d:
                cx, cy = _point(w, table, "center", d, index)
                origin = (cx - width / 2, cy - height / 2)
            else:
                origin = _point(w, table, "origin", d, index)
            out = _ol.rectangle(origin[0], origin[1], width, height, name=label)
            spec = out.shape
        else:
            verts = d.get("vertices")
            if not (isinstance(verts, list) and len(verts) >= 3):
                raise w.error(table, "vertices", "a polygon needs vertices = [[x, y], ...] with at least 3 points (m)", index)
            pts = [_point(w, table, "vertices", {"vertices": v}, index) for v in verts]
            out = _ol.polygon(pts, name=label)
            spec = Shape("polygon", None, tuple(float(q) for q in out.vertices.mean(axis=0)))
    except InputError as e:
        raise w.error(table, None, str(e), index) from None
    notches = d.get("notches", [])
    if not isinstance(notches, list):
        raise w.error(table, "notches", "expected notches = [{center = [x, y], radius = r}, ...] in m", index)
    for nd in notches:
        if not isinstance(nd, dict) or set(nd) - {"center", "radius", "outward"}:
            raise w.error(table, "notches", "expected notches = [{center = [x, y], radius = r, outward = false}, ...] "
                          "in m (a semicircle centred on an edge; outward = true adds a tab)", index)
        if "center" not in nd:
            raise w.error(table, "notches", "a notch needs center = [x, y] (m)", index)
        cx, cy = _point(w, table, "center", nd, index)
        if "radius" not in nd:
            raise w.error(table, "notches", "a notch needs radius = r (m)", index)
        r = _checked(w, table, "notches", nd["radius"], "length", index)
        try:
            out = _ol.with_semicircular_notch(out, (cx, cy), r, outward=bool(nd.get("outward", False)))
        except InputError as e:
            raise w.error(table, "notches", str(e), index) from None
    if notches:
        spec = Shape(spec.kind, spec.radius, spec.center, len(notches))
    return out, spec


def _check_inside(w, mould: Mould, charge: Charge, index: int) -> None:
    v = charge.outline.vertices
    c = v.mean(axis=0)
    # a charge may touch the mould wall: test its vertices pulled a hair towards its centroid
    p = v + (c - v) * 1e-6
    inside = _contains(mould.outline, p[:, 0], p[:, 1])
    if not inside.all():
        x, y = p[~inside][0]
        raise w.error("charge", None, f"the charge reaches outside the mould (e.g. at x = {x:g} m, y = {y:g} m); "
                      "place it inside the mould outline", index)
    if charge.outline.area > mould.area * (1 + 1e-9):
        raise w.error("charge", None, f"the charge area {charge.outline.area:g} m² is larger than the mould "
                      f"area {mould.area:g} m²", index)


def shipped_data(ref: str) -> Path:
    """Path of a data file shipped with smcflow, from ``"smcflow:REL"`` (REL under
    ``smcflow/data/``; a bare card name like ``smcflow:LF-SMC-30`` means
    ``materials/LF-SMC-30.toml``)."""
    rel = ref.split(":", 1)[1] if ref.startswith("smcflow:") else ref
    if "/" not in rel and not rel.endswith(".toml"):
        return shipped_card_file(rel)
    return Path(str(resources.files("smcflow") / "data" / rel))


def _resolve(base: Path, ref: str) -> Path:
    return shipped_data(ref) if ref.startswith("smcflow:") else base / ref


def is_pattern(path: Path) -> bool:
    """Whether the last part of a path is a glob pattern."""
    return any(ch in path.name for ch in "*?[")


def matching_files(ref: str, base: Path = Path(".")) -> tuple[Path, list[Path]]:
    """The files a reference names: ``smcflow:REL`` (data shipped with smcflow) or a path relative
    to ``base``, its last part possibly a glob pattern; returns the resolved target and the files
    (sorted; empty when none exists)."""
    target = _resolve(base, ref)
    if is_pattern(target):
        return target, sorted(target.parent.glob(target.name)) if target.parent.is_dir() else []
    return target, [target] if target.is_file() else []


def _material(w, d: dict, base: Path) -> MaterialSource:
    flags = {}
    for k in ("friction", "evolution", "segregation"):
        v = d.get(k, True)
        if not isinstance(v, bool):
            raise w.error("material", k, f"expected true or false, got {v!r}")
        flags[k] = v
    overrides = {}
    for k in _CARD_OVERRIDES:
        if k not in d or ("records" in d and k not in ("mu", "HK", "C", "name")):
            continue
        if k == "name":
            overrides[k] = str(d[k])
            continue
        kind, kw = _MATERIAL_KINDS[k]
        overrides[k] = _qty(w, "material", k, d, kind, **kw)
    if "card" in d:
        if "records" in d:
            raise w.error("material", "records", "give either card or records, not both")
        if not isinstance(d["card"], str):
            raise w.error("material", "card", f"expected a file name, got {d['card']!r}")
        card = _resolve(base, d["card"])
        if not card.is_file():
            raise w.error("material", "card", f"material card file not found: {card}")
        return MaterialSource(card=card, overrides=overrides, **flags)
    if "records" not in d:
        raise w.error("material", None, "expected card = 'CARD.toml' or records = ['file.csv', ...] "
                      "with the bundle geometry")
    recs = d["records"]
    if isinstance(recs, str):
        recs = [recs]
    if not isinstance(recs, list) or not recs or not all(isinstance(r, str) for r in recs):
        raise w.error("material", "records", f"expected a list of CSV file names, got {d['records']!r}")
    paths = []
    for r in recs:
        target, found = matching_files(r, base)
        if not found:
            raise w.error("material", "records", f"no record file matches {target}" if is_pattern(target)
                          else f"record file not found: {target}")
        paths.extend(found)
    for key in ("compliance", "samples"):
        if key in d and not isinstance(d[key], str):
            raise w.error("material", key, f"expected a file name, got {d[key]!r}")
        if key in d and not _resolve(base, d[key]).is_file():
            raise w.error("material", key, f"file not found: {_resolve(base, d[key])}")
    for key in ("fiber_length", "bundle_width", "bundle_thickness"):
        if key not in d:
            raise w.error("material", None, f"calibrating from records needs '{key}' (m) for the bundle geometry")
        _gap(w, "material", key, d, kind="fibre")
    if "fiber_fraction" not in d:
        raise w.error("material", None, "calibrating from records needs 'fiber_fraction' (volume fraction, 0-1)")
    _qty(w, "material", "fiber_fraction", d, "fraction", low=1e-6, high=1 - 1e-9)
    opts = {k: v for k, v in d.items() if k not in ("card", "records", "mu", "HK", "C", *flags)}
    for k in opts:
        if k in _MATERIAL_KINDS:
            kind, kw = _MATERIAL_KINDS[k]
            opts[k] = _qty(w, "material", k, d, kind, **kw)
    for key in ("compliance", "samples"):
        if key in opts:
            opts[key] = _resolve(base, opts[key])
    return MaterialSource(records=tuple(paths), options=opts, overrides=overrides, **flags)


def _mesostructure(w, d: dict) -> Mesostructure:
    size = _length(w, "mesostructure", "size", d, None) if "size" in d else None
    seed = d.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise w.error("mesostructure", "seed", f"expected a whole number ≥ 0, got {seed!r}")
    bundles = _int(w, "mesostructure", "bundles", d, 2000, 10)
    if bundles > 200_000:
        raise w.error("mesostructure", "bundles", f"expected at most 200000 bundles, got {bundles}")
    return Mesostructure(bundles=bundles, size=size, seed=seed,
                         realizations=_int(w, "mesostructure", "realizations", d, 1, 1, _MAX_REALIZATIONS))


def _ensemble(w, d: dict) -> Ensemble:
    vary = d.get("vary", [])
    if isinstance(vary, str):
        vary = [vary]
    if not isinstance(vary, list) or any(v not in ENSEMBLE_VARIATIONS for v in vary):
        bad = [v for v in (vary if isinstance(vary, list) else [vary]) if v not in ENSEMBLE_VARIATIONS]
        raise w.error("ensemble", "vary", f"expected a list from {', '.join(ENSEMBLE_VARIATIONS)}, got {bad!r}"
                      + (_suggest(str(bad[0]), ENSEMBLE_VARIATIONS) if bad else ""))
    speeds = d.get("speeds", [])
    if not isinstance(speeds, list):
        raise w.error("ensemble", "speeds", f"expected a list of speeds in m/s, got {speeds!r}")
    for v in speeds:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise w.error("ensemble", "speeds", f"expected numbers (m/s), got {v!r}")
        _checked(w, "ensemble", "speeds", v, "speed")
    sched = d.get("scheduler")
    if sched is not None and not (isinstance(sched, str) and re.match(r"^[a-z]+://\S+$", sched)):
        raise w.error("ensemble", "scheduler", f"expected a Dask scheduler address like 'tcp://host:8786', got {sched!r}")
    seed = d.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise w.error("ensemble", "seed", f"expected a whole number ≥ 0, got {seed!r}")
    workers = _int(w, "ensemble", "workers", d, 1, 1) if "workers" in d else None
    n = _int(w, "ensemble", "realizations", d, max(1, len(speeds)), 1, _MAX_REALIZATIONS)
    return Ensemble(realizations=n, seed=seed, vary=tuple(vary), speeds=tuple(float(v) for v in speeds),
                    scheduler=sched, workers=workers)
