"""Scenes: "this material, this charge, this mould, this press" → the cheapest model that answers.

Scene files (TOML) are validated into :class:`Scene` objects (:func:`load_scene`), the fidelity
level is chosen by explicit rules (:func:`choose_fidelity`), and :func:`run_scene` runs the
whole pipeline into a results folder. Ensembles and sweeps run through one executor interface
(:func:`make_executor`: local processes, or a Dask cluster). See docs/design.md §2.
"""
from smcflow.scenes.descriptors import Descriptors, scene_descriptors
from smcflow.scenes.ensemble import (Bands, DaskExecutor, Executor, LocalExecutor, Member, ensemble_members,
                                     force_bands, make_executor, run_ensemble, run_member)
from smcflow.scenes.fidelity import THIN_RATIO, FidelityChoice, choose_fidelity, in_plane_length
from smcflow.scenes.material import ResolvedMaterial, perturbed_card, resolve_material
from smcflow.scenes.pipeline import LEVELS, run_scene, solve_level
from smcflow.scenes.scene import (FIDELITIES, Charge, Ensemble, MaterialSource, Mesostructure, Mould, Numerics,
                                  Outputs, Press, Scene, Shape, load_scene, parse_scene, shipped_data)
from smcflow.scenes.front import front_position
from smcflow.plane import Outline
from smcflow.scenes.templates import TEMPLATES, default_scene_path, template_text

__all__ = [
    "Scene", "Mould", "Shape", "Charge", "Press", "MaterialSource", "Numerics", "Outputs", "Mesostructure", "Ensemble",
    "load_scene", "parse_scene", "shipped_data", "FIDELITIES",
    "FidelityChoice", "choose_fidelity", "in_plane_length", "THIN_RATIO",
    "ResolvedMaterial", "resolve_material", "perturbed_card",
    "Descriptors", "scene_descriptors",
    "run_scene", "solve_level", "LEVELS",
    "TEMPLATES", "template_text", "default_scene_path",
    "Outline", "front_position",
    "Executor", "LocalExecutor", "DaskExecutor", "make_executor", "Member", "ensemble_members", "run_member",
    "run_ensemble", "force_bands", "Bands",
]
