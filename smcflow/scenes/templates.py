"""Commented scene templates shipped with smcflow (``smcflow scene new NAME``)."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from smcflow.errors import InputError

__all__ = ["TEMPLATES", "template_text", "template_path", "default_scene_path"]

#: Template name → one-line description.
TEMPLATES = {
    "squeeze": "radial squeeze of a disc charge between disc platens (thesis Table 4.2 press test)",
    "plate": "the thesis's 800 x 600 mm plate mould with a 600 x 200 mm three-ply charge (Fig. 2.1)",
    "demo": "the embedded default job: example records calibrated, then the plate mould",
    "ensemble": "12 squeezes with the calibrated material scatter and random mesostructures (--ensemble)",
}
DEFAULT_SCENE = "demo"


def template_path(name: str) -> Path:
    """Path of a shipped template."""
    if name not in TEMPLATES:
        raise InputError(f"scene template: expected one of {', '.join(TEMPLATES)}, got {name!r}")
    return Path(str(resources.files("smcflow") / "data" / "scenes" / f"{name}.toml"))


def template_text(name: str) -> str:
    """The commented TOML text of a shipped template; its data references (``smcflow:...``)
    work from any folder."""
    return template_path(name).read_text(encoding="utf-8")


def default_scene_path() -> Path:
    """The embedded default scene (what ``make demo`` runs)."""
    return template_path(DEFAULT_SCENE)
