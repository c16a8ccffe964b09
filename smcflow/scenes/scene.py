"""Scene files: "this material, this charge, this mould, this press" as validated objects.

A scene is a TOML file with the tables ``[scene]``, ``[mould]``, ``[[charge]]``, ``[press]``,
``[material]``, ``[fidelity]``, ``[numerics]`` and ``[outputs]``. Every length is in metres,
every speed in m/s, every mass in kg (SI, DESIGN.md §5.5). :func:`load_scene` checks the whole
file before anything runs: an unknown key (with the closest known one suggested), a value of the
wrong type, a length that is plausible only in millimetres, a charge outside the mould or a
missing record file raise :class:`~smcflow.errors.InputError` naming the file, the key, its line
and what was expected.
"""
from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from smcflow.errors import InputError

__all__ = [
    "Outline", "Charge", "Press", "MaterialSource", "Numerics", "Outputs", "Scene",
    "load_scene", "parse_scene", "FIDELITIES",
]

FIDELITIES = ("auto", "analytic", "hele-shaw", "resolved")

# Plausible ranges in SI. A value outside is a unit mistake far more often than a real part.
_LENGTH_RANGE = (1e-6, 10.0)        # m: mould and charge sizes
_GAP_RANGE = (1e-5, 0.2)            # m: thicknesses and gaps
_SPEED_RANGE = (1e-7, 1.0)          # m/s: press closing speeds

_KEYS = {
    "scene": {"name", "description"},
    "mould": {"shape", "radius", "width", "height", "vertices", "notches", "origin"},
    "charge": {"shape", "radius", "width", "height", "vertices", "center", "origin", "plies",
               "ply_thickness", "thickness", "mass", "name"},
    "press": {"speed", "speed_profile", "final_gap", "force_limit"},
    "material": {"card", "records", "samples", "mass", "density", "films", "compliance",
                 "open_position", "fiber_length", "bundle_width", "bundle_thickness",
                 "fiber_fraction", "alpha", "friction", "evolution", "segregation"},
    "fidelity": {"level"},
    "numerics": {"cell_size", "cells_gap", "courant", "parallel", "max_delta_t", "write_interval"},
    "outputs": {"dir", "vtk", "plots", "write_times"},
}
_REQUIRED_TABLES = ("mould", "charge", "press", "material")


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
class Outline:
    """A planar outline: ``disc`` (radius, centre), ``rectangle`` (width × height from its
    lower-left ``origin``) or ``polygon`` (vertices), with optional semicircular ``notches``
    (each ``{center=[x, y], radius=r}``) cut out of it. Metres."""

    shape: str
    radius: float | None = None
    width: float | None = None
    height: float | None = None
    origin: tuple[float, float] = (0.0, 0.0)
    vertices: tuple[tuple[float, float], ...] = ()
    notches: tuple[tuple[float, float, float], ...] = ()

    def polygon(self, n_arc: int = 64) -> list[tuple[float, float]]:
        """Vertices of the outline (a disc as a regular ``n_arc``-gon), without notches."""
        ox, oy = self.origin
        if self.shape == "disc":
            return [(ox + self.radius * math.cos(2 * math.pi * k / n_arc),
                     oy + self.radius * math.sin(2 * math.pi * k / n_arc)) for k in range(n_arc)]
        if self.shape == "rectangle":
            return [(ox, oy), (ox + self.width, oy), (ox + self.width, oy + self.height),
                    (ox, oy + self.height)]
        return list(self.vertices)

    def contains(self, x: float, y: float) -> bool:
        """Whether the point lies inside the outline and outside every notch."""
        for cx, cy, r in self.notches:
            if (x - cx) ** 2 + (y - cy) ** 2 < r * r:
                return False
        if self.shape == "disc":
            ox, oy = self.origin
            return (x - ox) ** 2 + (y - oy) ** 2 <= self.radius ** 2 * (1 + 1e-12)
        return _point_in_polygon(x, y, self.polygon())

    @property
    def area(self) -> float:
        """Area without notches, m²."""
        if self.shape == "disc":
            return math.pi * self.radius ** 2
        pts = self.polygon()
        return 0.5 * abs(sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1])))

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax), m."""
        if self.shape == "disc":
            ox, oy = self.origin
            return ox - self.radius, oy - self.radius, ox + self.radius, oy + self.radius
        xs, ys = zip(*self.polygon())
        return min(xs), min(ys), max(xs), max(ys)


def _point_in_polygon(x: float, y: float, pts: list[tuple[float, float]]) -> bool:
    inside = False
    n = len(pts)
    for k in range(n):
        (x0, y0), (x1, y1) = pts[k], pts[(k + 1) % n]
        if (y0 > y) != (y1 > y):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            if x < xc:
                inside = not inside
            elif x == xc:
                return True
    return inside


@dataclass(frozen=True)
class Charge:
    """One charge: its outline, ``plies`` plies of ``ply_thickness`` each (m), optional mass (kg)."""

    outline: Outline
    plies: int
    ply_thickness: float
    mass: float | None = None
    name: str = ""

    @property
    def thickness(self) -> float:
        """Initial charge thickness h0 = plies × ply thickness, m."""
        return self.plies * self.ply_thickness

    @property
    def volume(self) -> float:
        """Charge volume, m³."""
        return self.outline.area * self.thickness


@dataclass(frozen=True)
class Press:
    """Press closing: constant ``speed`` (m/s) or a ``speed_profile`` of (gap m, speed m/s)
    pairs, to ``final_gap`` (m); optional ``force_limit`` (N)."""

    final_gap: float
    speed: float | None = None
    speed_profile: tuple[tuple[float, float], ...] = ()
    force_limit: float | None = None

    def speed_at(self, gap: float) -> float:
        """Closing speed (m/s, > 0) at a given gap, linear in the profile between its points."""
        if not self.speed_profile:
            return float(self.speed)
        pts = sorted(self.speed_profile)
        if gap <= pts[0][0]:
            return pts[0][1]
        for (g0, v0), (g1, v1) in zip(pts, pts[1:]):
            if gap <= g1:
                return v0 + (v1 - v0) * (gap - g0) / (g1 - g0)
        return pts[-1][1]


@dataclass(frozen=True)
class MaterialSource:
    """Where the material comes from: a material ``card`` file, or ``records`` to calibrate
    with the bundle geometry; switches for the three mechanisms of the model."""

    card: Path | None = None
    records: tuple[Path, ...] = ()
    options: dict = field(default_factory=dict)
    friction: bool = True
    evolution: bool = True
    segregation: bool = True


@dataclass(frozen=True)
class Numerics:
    """Mesh size (m), cells across the gap, Courant number, MPI ranks, write interval (s)."""

    cell_size: float | None = None
    cells_gap: int = 10
    courant: float = 0.5
    parallel: int = 1
    max_delta_t: float | None = None
    write_interval: float | None = None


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
    mould: Outline
    charges: tuple[Charge, ...]
    press: Press
    material: MaterialSource
    fidelity: str = "auto"
    numerics: Numerics = Numerics()
    outputs: Outputs = Outputs()
    source: Path | None = None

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
        if self.mould.shape != "disc" or len(self.charges) != 1 or self.mould.notches:
            return False
        c = self.charges[0].outline
        return c.shape == "disc" and math.dist(c.origin, self.mould.origin) < 1e-9 * self.mould.radius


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
    text = path.read_text(encoding="utf-8")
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

    mould = _outline(w, "mould", data["mould"], None)
    charges_data = data["charge"] if isinstance(data["charge"], list) else [data["charge"]]
    charges = []
    for i, c in enumerate(charges_data):
        outline = _outline(w, "charge", c, i)
        plies = c.get("plies", 1)
        if not isinstance(plies, int) or isinstance(plies, bool) or plies < 1:
            raise w.error("charge", "plies", f"expected a whole number of plies ≥ 1, got {plies!r}", i)
        if "thickness" in c and "ply_thickness" in c:
            raise w.error("charge", "thickness", "give either thickness or ply_thickness, not both", i)
        if "thickness" in c:
            t = _gap(w, "charge", "thickness", c, i) / plies
        else:
            t = _gap(w, "charge", "ply_thickness", c, i)
        mass = _positive(w, "charge", "mass", c, i, "kg") if "mass" in c else None
        charge = Charge(outline, plies, t, mass, str(c.get("name", f"charge{i}")))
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
        for g, v in prof:
            _in_range(w, "press", "speed_profile", g, _GAP_RANGE, "m (a gap)")
            _in_range(w, "press", "speed_profile", v, _SPEED_RANGE, "m/s (a speed)")
        profile = tuple((float(g), float(v)) for g, v in prof)
    else:
        speed = _positive(w, "press", "speed", p, None, "m/s")
        _in_range(w, "press", "speed", speed, _SPEED_RANGE, "m/s")
    force_limit = _positive(w, "press", "force_limit", p, None, "N") if "force_limit" in p else None
    h0 = max(c.thickness for c in charges)
    if final_gap >= h0:
        raise w.error("press", "final_gap", f"the final gap {final_gap:g} m is not smaller than the charge "
                      f"thickness {h0:g} m: the press would never touch the charge")
    press = Press(final_gap, speed, profile, force_limit)

    material = _material(w, data["material"], base)
    level = data.get("fidelity", {}).get("level", "auto")
    if level not in FIDELITIES:
        raise w.error("fidelity", "level", f"expected one of {', '.join(FIDELITIES)}, got {level!r}"
                      + _suggest(str(level), FIDELITIES))
    n = data.get("numerics", {})
    numerics = Numerics(
        cell_size=_gap(w, "numerics", "cell_size", n, None, rng=_LENGTH_RANGE) if "cell_size" in n else None,
        cells_gap=_int(w, "numerics", "cells_gap", n, 10, 2),
        courant=_positive(w, "numerics", "courant", n, None, "") if "courant" in n else 0.5,
        parallel=_int(w, "numerics", "parallel", n, 1, 1),
        max_delta_t=_positive(w, "numerics", "max_delta_t", n, None, "s") if "max_delta_t" in n else None,
        write_interval=_positive(w, "numerics", "write_interval", n, None, "s") if "write_interval" in n else None,
    )
    o = data.get("outputs", {})
    outputs = Outputs(dir=(base / o["dir"]) if "dir" in o else None, vtk=bool(o.get("vtk", True)),
                      plots=bool(o.get("plots", True)))
    name = str(data.get("scene", {}).get("name", Path(path).stem))
    return Scene(name, mould, tuple(charges), press, material, level, numerics, outputs,
                 Path(path) if path != "<scene>" else None)


def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _number(w, table, key, d, index=None):
    v = d.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise w.error(table, key, f"expected a finite number, got {v!r}", index)
    return float(v)


def _positive(w, table, key, d, index, unit):
    if key not in d:
        raise w.error(table, None, f"missing key '{key}'" + (f" ({unit})" if unit else ""), index)
    v = _number(w, table, key, d, index)
    if v <= 0:
        raise w.error(table, key, f"expected a positive value{' in ' + unit if unit else ''}, got {v:g}", index)
    return v


def _int(w, table, key, d, default, minimum):
    v = d.get(key, default)
    if not isinstance(v, int) or isinstance(v, bool) or v < minimum:
        raise w.error(table, key, f"expected a whole number ≥ {minimum}, got {v!r}")
    return v


def _in_range(w, table, key, v, rng, unit, index=None):
    lo, hi = rng
    if not lo <= v <= hi:
        hint = ""
        if v > hi and lo <= v * 1e-3 <= hi:
            hint = f"; {v:g} looks like millimetres: write {v * 1e-3:g}"
        raise w.error(table, key, f"{v:g} is outside the plausible range [{lo:g}, {hi:g}] {unit}; "
                      f"values are in SI units{hint}", index)


def _gap(w, table, key, d, index=None, rng=_GAP_RANGE):
    v = _positive(w, table, key, d, index, "m")
    _in_range(w, table, key, v, rng, "m", index)
    return v


def _length(w, table, key, d, index):
    v = _positive(w, table, key, d, index, "m")
    _in_range(w, table, key, v, _LENGTH_RANGE, "m", index)
    return v


def _point(w, table, key, d, index, default=(0.0, 0.0)):
    v = d.get(key, list(default))
    if not (isinstance(v, list) and len(v) == 2 and all(isinstance(q, (int, float)) and not isinstance(q, bool) for q in v)):
        raise w.error(table, key, f"expected a point [x, y] in m, got {v!r}", index)
    for q in v:
        if abs(q) > _LENGTH_RANGE[1]:
            _in_range(w, table, key, abs(q), (0.0, _LENGTH_RANGE[1]), "m", index)
    return float(v[0]), float(v[1])


def _outline(w, table, d, index) -> Outline:
    shape = d.get("shape")
    shapes = ("disc", "rectangle", "polygon")
    if shape not in shapes:
        raise w.error(table, "shape" if "shape" in d else None,
                      f"expected shape = one of {', '.join(shapes)}, got {shape!r}{_suggest(str(shape), shapes)}", index)
    notches = []
    for k, nd in enumerate(d.get("notches", [])):
        if not isinstance(nd, dict) or set(nd) - {"center", "radius"}:
            raise w.error(table, "notches", "expected notches = [{center = [x, y], radius = r}, ...] in m", index)
        if "center" not in nd:
            raise w.error(table, "notches", "a notch needs center = [x, y] (m)", index)
        cx, cy = _point(w, table, "center", nd, index)
        if "radius" not in nd:
            raise w.error(table, "notches", "a notch needs radius = r (m)", index)
        r = _number(w, table, "radius", nd, index)
        _in_range(w, table, "notches", r, _LENGTH_RANGE, "m", index)
        notches.append((cx, cy, r))
    if shape == "disc":
        key = "center" if "center" in d else "origin"
        return Outline("disc", radius=_length(w, table, "radius", d, index),
                       origin=_point(w, table, key, d, index), notches=tuple(notches))
    if shape == "rectangle":
        width, height = _length(w, table, "width", d, index), _length(w, table, "height", d, index)
        if "center" in d:
            cx, cy = _point(w, table, "center", d, index)
            origin = (cx - width / 2, cy - height / 2)
        else:
            origin = _point(w, table, "origin", d, index)
        return Outline("rectangle", width=width, height=height, origin=origin, notches=tuple(notches))
    verts = d.get("vertices")
    if not (isinstance(verts, list) and len(verts) >= 3):
        raise w.error(table, "vertices", "a polygon needs vertices = [[x, y], ...] with at least 3 points (m)", index)
    pts = tuple(_point(w, table, "vertices", {"vertices": v}, index) for v in verts)
    out = Outline("polygon", vertices=pts, notches=tuple(notches))
    if out.area <= 0:
        raise w.error(table, "vertices", "the polygon has zero area", index)
    return out


def _check_inside(w, mould: Outline, charge: Charge, index: int) -> None:
    pts = charge.outline.polygon(32)
    # a charge may touch the mould wall: test points pulled a hair towards the charge's centroid
    cx = sum(p[0] for p in pts) / len(pts)
    cy = sum(p[1] for p in pts) / len(pts)
    eps = 1e-6
    outside = [(x, y) for x, y in pts if not mould.contains(x + (cx - x) * eps, y + (cy - y) * eps)]
    if outside:
        x, y = outside[0]
        raise w.error("charge", None, f"the charge reaches outside the mould (e.g. at x = {x:g} m, y = {y:g} m); "
                      "place it inside the mould outline", index)
    if charge.outline.area > mould.area * (1 + 1e-9):
        raise w.error("charge", None, f"the charge area {charge.outline.area:g} m² is larger than the mould "
                      f"area {mould.area:g} m²", index)


def _material(w, d: dict, base: Path) -> MaterialSource:
    flags = {k: bool(d.get(k, True)) for k in ("friction", "evolution", "segregation")}
    if "card" in d:
        if "records" in d:
            raise w.error("material", "records", "give either card or records, not both")
        card = base / d["card"]
        if not card.is_file():
            raise w.error("material", "card", f"material card file not found: {card}")
        return MaterialSource(card=card, **flags)
    if "records" not in d:
        raise w.error("material", None, "expected card = 'CARD.toml' or records = ['file.csv', ...] "
                      "with the bundle geometry")
    recs = d["records"]
    if isinstance(recs, str):
        recs = [recs]
    paths = []
    for r in recs:
        p = base / r
        if not p.is_file():
            raise w.error("material", "records", f"record file not found: {p}")
        paths.append(p)
    for key in ("compliance", "samples"):
        if key in d and not (base / d[key]).is_file():
            raise w.error("material", key, f"file not found: {base / d[key]}")
    for key in ("fiber_length", "bundle_width", "bundle_thickness"):
        if key not in d:
            raise w.error("material", None, f"calibrating from records needs '{key}' (m) for the bundle geometry")
        _gap(w, "material", key, d, rng=(1e-7, 1.0))
    if "fiber_fraction" not in d:
        raise w.error("material", None, "calibrating from records needs 'fiber_fraction' (volume fraction, 0-1)")
    ff = _number(w, "material", "fiber_fraction", d)
    if not 0 < ff < 1:
        raise w.error("material", "fiber_fraction", f"expected a volume fraction in (0, 1), got {ff:g}")
    opts = {k: v for k, v in d.items() if k not in ("card", "records", *flags)}
    for key in ("compliance", "samples"):
        if key in opts:
            opts[key] = base / opts[key]
    return MaterialSource(records=tuple(paths), options=opts, **flags)
