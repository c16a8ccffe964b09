"""The material card: what the calibration produces and the OpenFOAM scenes consume.

A card holds the visco-friction parameters of one SMC (μ, H·K, C) and the bundle geometry that
sets its mesostructure (thesis §4.3.7.2, Eqs. (4.1), (4.11), (4.14), (4.16), (4.32), (4.33)).
It is stored as TOML, SI units::

    # smcflow material card (SI units)
    [material]
    name = "LF-SMC-30"
    description = "..."
    density = 1860.0            # kg/m3

    [rheology]
    mu = 1310.0                 # Pa s, matrix+fillers viscosity
    HK = 1238000.0              # Pa s, H*K (friction parameter x mesostructure stiffness)
    C = 0.79                    # -, evolution coefficient (4.16)

    [bundles]
    fiber_length = 0.05         # m
    bundle_width = 0.001        # m
    bundle_thickness = 0.0001   # m
    fiber_fraction = 0.3        # -, fibre volume fraction phi_f
    alpha = 1.0                 # -, angular factor (1 = planar isotropic)
"""
from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass, fields
from functools import cached_property
from importlib import resources
from pathlib import Path

import tomli_w

from smcflow.errors import InputError
from smcflow.ownership import CARD_MARK
from smcflow.quantities import QuantityError, check, finite, positive_number
from smcflow.rheology.bundle_geometry import BUNDLE_FIELDS, BundleGeometry
from smcflow.rheology.evolution import C0 as _C0
from smcflow.rheology.evolution import kappa_from_C as _kappa
from smcflow.rheology.friction import mu_hash as _mu_hash

__all__ = ["MaterialCard", "card_from_fit", "default_card", "DEFAULT_CARD_NAME", "SHIPPED_PREFIX",
           "shipped_cards", "shipped_card_file", "card_path", "read_card"]

DEFAULT_CARD_NAME = "LF-SMC-30"

_SECTIONS = {
    "material": ("name", "description", "density"),
    "rheology": ("mu", "HK", "C"),
    "bundles": BUNDLE_FIELDS,
}
_UNITS = {"density": "kg/m3", "mu": "Pa s", "HK": "Pa s", "C": "-", "fiber_length": "m",
          "bundle_width": "m", "bundle_thickness": "m", "fiber_fraction": "-", "alpha": "-"}
_OPTIONAL = {"description", "alpha"}
_KINDS = {"density": "density", "mu": "viscosity", "HK": "friction_viscosity", "C": "number",
          "fiber_length": "fibre", "bundle_width": "fibre", "bundle_thickness": "fibre",
          "fiber_fraction": "fraction", "alpha": "fraction"}


@dataclass(frozen=True)
class MaterialCard:
    """Visco-friction SMC material, SI units.

    Attributes
    ----------
    name : str
        Material reference, e.g. ``"LF-SMC-30"``.
    mu : float
        Viscosity μ of the compound, Pa·s (Eq. (4.12)).
    HK : float
        Product H·K of the friction parameter and the mesostructure stiffness, Pa·s
        (μ# = H K ε#, Eq. (4.11)).
    C : float
        Evolution coefficient C0 of Eq. (4.16), any sign. The evolution law
        ε# = (ε0# − κ ε)⁺ e^(−ε) uses κ = α r C − ε0# (:attr:`kappa`): C > ε0#/(α r) relaxes the
        friction (k0 > 0), a smaller C makes it grow (k0 < 0), C < 0 makes ε# e^ε grow
        (k0 < −τ0#). One law for every sign (docs/model.md, "Evolution law").
    fiber_length, bundle_width, bundle_thickness : float
        Bundle geometry l_f, w_b, e_b, m.
    fiber_fraction : float
        Fibre volume fraction φ_f, in (0, 2/π).
    density : float
        Compound density ρ, kg/m³.
    alpha : float, default 1
        Angular factor α in (0, 1] (1: planar isotropic).
    description : str, default ""
        Where the numbers come from.
    """

    name: str
    mu: float
    HK: float
    C: float
    fiber_length: float
    bundle_width: float
    bundle_thickness: float
    fiber_fraction: float
    density: float
    alpha: float = 1.0
    description: str = ""

    def __post_init__(self):
        where = f"material card {self.name!r}"
        if not isinstance(self.name, str) or not self.name.strip():
            raise QuantityError(f"material card: name: expected a non-empty string, got {self.name!r}",
                                f"name: expected a non-empty string, got {self.name!r}")
        # the one range check of smcflow.quantities ("50 looks like millimetres")
        for f in ("mu", "HK", "C", "density"):
            object.__setattr__(self, f, check(f, getattr(self, f), _KINDS[f], where=where,
                                              allow_zero=f in ("mu", "HK")))
        try:
            geometry = BundleGeometry(*(getattr(self, f) for f in BUNDLE_FIELDS))
        except QuantityError as e:
            raise QuantityError(f"{where}: {e}", e.reason, e.key) from None
        for f in BUNDLE_FIELDS:
            object.__setattr__(self, f, getattr(geometry, f))
        self.__dict__["bundles"] = geometry      # the value of the cached property: built and checked once
        if not isinstance(self.description, str):
            raise QuantityError(f"{where}: description: expected a string, got {self.description!r}",
                                f"description: expected a string, got {self.description!r}")

    # derived descriptors -------------------------------------------------------------
    @cached_property
    def bundles(self) -> BundleGeometry:
        """The card's bundle geometry (l_f, w_b, e_b, φ_f, α), the one definition of φ, r, ε0#; the
        one checked at construction (the card is frozen, so it stays that card's)."""
        return BundleGeometry(*(getattr(self, f) for f in BUNDLE_FIELDS))

    @property
    def phi(self) -> float:
        """Bundle volume fraction φ = (π/2) φ_f, Eq. (4.32)."""
        return self.bundles.phi

    @property
    def r(self) -> float:
        """Bundle aspect ratio r = (π/4) l_f / w_b, Eq. (4.33)."""
        return self.bundles.r

    @property
    def eps_hash(self) -> float:
        """Initial mesostructure compaction strain ε# = (φ α r − 1)⁺, Eq. (4.1)."""
        return self.bundles.eps_hash

    @property
    def kappa(self) -> float:
        """Evolution rate κ = α r C − ε0# = k0/(H K ε̇0) of the law ε# = (ε0# − κ ε)⁺ e^(−ε)."""
        return float(_kappa(self.C, self.alpha * self.r, self.eps_hash))

    @property
    def mu_hash(self) -> float:
        """Initial friction viscosity μ# = H K ε#, Eq. (4.11), Pa·s."""
        return float(_mu_hash(self.HK, self.eps_hash))

    # TOML I/O ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The card as the nested dict written to TOML."""
        d = asdict(self)
        return {sec: {k: d[k] for k in keys} for sec, keys in _SECTIONS.items()}

    @classmethod
    def from_dict(cls, data: dict, source: str = "material card") -> "MaterialCard":
        """Build a card from the nested dict layout of :meth:`to_dict`; ``source`` names the file."""
        if not isinstance(data, dict):
            raise InputError(f"{source}: expected a TOML table")
        kwargs = {}
        for sec in data:
            if sec not in _SECTIONS:
                raise InputError(f"{source}: unknown table [{sec}]; expected "
                                 + ", ".join(f"[{s}]" for s in _SECTIONS))
        for sec, keys in _SECTIONS.items():
            table = data.get(sec, {})
            if not isinstance(table, dict):
                raise InputError(f"{source}: [{sec}]: expected a table, got {table!r}")
            for k in table:
                if k not in keys:
                    raise InputError(f"{source}: unknown key {k!r} in [{sec}]; expected one of {', '.join(keys)}")
            for k in keys:
                if k in table:
                    v = table[k]
                    if isinstance(v, str) and k in _KINDS:   # a unit suffix: "25mm", "1.86g/cm3"
                        v = check(k, v, _KINDS[k], where=f"{source} [{sec}]")
                    kwargs[k] = v
                elif k not in _OPTIONAL:
                    unit = f" ({_UNITS[k]})" if k in _UNITS else ""
                    raise InputError(f"{source}: missing key {k!r}{unit} in [{sec}]")
        try:
            return cls(**kwargs)
        except InputError as e:
            msg, own = str(e), f"material card {kwargs.get('name')!r}: "
            if msg.startswith(own):          # the file names the card: one place, not two
                msg = msg[len(own):]
            raise InputError(f"{source}: {msg}") from None

    @classmethod
    def read(cls, path: str | Path) -> "MaterialCard":
        """Read a card from a TOML file (SI units).

        Raises
        ------
        InputError
            Missing file, invalid TOML (with its line), missing/unknown key, bad value.
        """
        p = Path(path)
        if not p.is_file():
            raise InputError(f"material card {p}: {'is a folder; expected a card TOML file' if p.is_dir() else 'file not found'}")
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError as e:
            raise InputError(f"material card {p}: not valid TOML ({e})") from None
        except UnicodeDecodeError:
            raise InputError(f"material card {p}: not a UTF-8 text file") from None
        return cls.from_dict(data, source=f"material card {p}")

    def write(self, path: str | Path) -> Path:
        """Write the card as TOML (SI units) and return the path."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        units = ", ".join(f"{k} [{u}]" for k, u in _UNITS.items())
        text = (CARD_MARK + ", SI units: " + units + "\n"
                "# mu_hash = HK * eps_hash, eps_hash = (phi*alpha*r - 1)+, phi = pi/2 * fiber_fraction,"
                " r = pi/4 * fiber_length / bundle_width (thesis Eqs. 4.1, 4.11, 4.32, 4.33)\n"
                + tomli_w.dumps(self.to_dict()))
        p.write_text(text, encoding="utf-8")
        return p

    def replace(self, **changes) -> "MaterialCard":
        """A copy with some fields changed (validated again)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d.update(changes)
        return MaterialCard(**d)


def card_from_fit(name: str, mu: float, mu0_hash: float, k0: float, h0: float, speed: float,
                  fiber_length: float, bundle_width: float, bundle_thickness: float,
                  fiber_fraction: float, density: float, alpha: float = 1.0,
                  description: str = "") -> MaterialCard:
    """Material card from fitted squeeze-flow parameters (thesis §4.3.7.2).

    H·K = μ0# / ε0# (Eqs. (4.11), (4.14)), C = C0 = (τ0# + k0)/(η0 K) (Eq. (4.16)) with
    ε̇0 = v / h0 and η0 = H ε̇0 α r. The card's evolution law then has κ = α r C − ε0# =
    k0/(H K ε̇0), and reproduces (4.13) with these μ, μ0#, k0 over the whole constant-speed
    stroke at speed v. Any sign of k0 is accepted (k0 < 0: the friction grows; k0 < −τ0#:
    C < 0), with the same law.

    Parameters
    ----------
    name : str
        Material reference.
    mu, mu0_hash : float
        Fitted viscosity and initial friction viscosity, Pa·s.
    k0 : float
        Fitted relaxation stiffness, Pa.
    h0 : float
        Thickness at the start of the flow, m.
    speed : float
        Closing speed at the start of the flow, m/s.
    fiber_length, bundle_width, bundle_thickness : float
        Bundle geometry, m.
    fiber_fraction : float
        Fibre volume fraction.
    density : float
        Compound density, kg/m³.
    alpha : float, default 1
        Angular factor.
    description : str
        Provenance.

    Returns
    -------
    MaterialCard
    """
    mu0_hash = positive_number("mu0", mu0_hash)
    k0 = finite("k0", k0)
    h0 = positive_number("h0", h0)
    speed = positive_number("speed", speed)
    probe = MaterialCard(name=name, mu=mu, HK=0.0, C=0.0, fiber_length=fiber_length,
                         bundle_width=bundle_width, bundle_thickness=bundle_thickness,
                         fiber_fraction=fiber_fraction, density=density, alpha=alpha)
    if probe.eps_hash <= 0:
        raise InputError(f"phi*alpha*r - 1 = {probe.phi * probe.alpha * probe.r - 1:.3g} <= 0: the bundles "
                         "are not in contact (eps_hash = 0), so H*K cannot be derived from mu0")
    HK = mu0_hash / probe.eps_hash
    C = _C0(mu0_hash, k0, speed / h0, probe.phi, probe.r, alpha)
    return probe.replace(HK=HK, C=C, description=description)


#: A reference ``smcflow:NAME`` names data shipped with smcflow (here: the card ``NAME``).
SHIPPED_PREFIX = "smcflow:"


def _materials() -> Path:
    return Path(str(resources.files("smcflow") / "data" / "materials"))


def shipped_cards() -> tuple[str, ...]:
    """Names of the material cards shipped with smcflow (``smcflow/data/materials/NAME.toml``)."""
    return tuple(sorted(p.stem for p in _materials().glob("*.toml")))


def shipped_card_file(name: str) -> Path:
    """Where the shipped card ``name`` (``LF-SMC-30`` or ``LF-SMC-30.toml``) is, whether or not it exists."""
    return _materials() / f"{name.removesuffix('.toml')}.toml"


def card_path(ref: str | Path, base: str | Path | None = None) -> Path:
    """The file of the material card ``ref``: the one resolver of every command and scene.

    ``smcflow:NAME`` (or a bare ``NAME`` that is no file) is a card shipped with smcflow;
    anything else is the path of a card TOML, relative to ``base`` (default: the working folder).

    Raises
    ------
    InputError
        No such file or shipped card; the message lists the shipped cards.
    """
    ref = str(ref)
    shipped = ", ".join(f"{SHIPPED_PREFIX}{n}" for n in shipped_cards())
    if ref.startswith(SHIPPED_PREFIX):
        p = shipped_card_file(ref[len(SHIPPED_PREFIX):])
        if not p.is_file():
            raise InputError(f"material card {ref}: no card of that name ships with smcflow (shipped: {shipped})")
        return p
    p = Path(ref) if base is None else Path(base) / ref
    if p.is_file():
        return p
    if ref and "/" not in ref and shipped_card_file(ref).is_file():
        return shipped_card_file(ref)
    found = "is a folder" if p.is_dir() else "file not found"
    raise InputError(f"material card {p}: {found}; give a card TOML file or a shipped card "
                     f"(shipped: {shipped})")


def read_card(ref: str | Path, base: str | Path | None = None) -> MaterialCard:
    """Read the material card ``ref`` (a TOML file or ``smcflow:NAME``, see :func:`card_path`)."""
    return MaterialCard.read(card_path(ref, base))


def default_card() -> MaterialCard:
    """The card shipped with smcflow (LF-SMC-30 from the means of thesis Table 4.2)."""
    return read_card(SHIPPED_PREFIX + DEFAULT_CARD_NAME)
