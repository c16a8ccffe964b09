"""Mesoscale compaction: beam FE between overlap nodes with unilateral contacts (thesis §3.2–3.4).

See docs/design.md §2–3: beam elements (3.41)–(3.43), mesh and constraints (3.15)–(3.17), the exact
event-driven path (3.20)–(3.26) with contact release, VTK export.
"""
from smcflow.compaction.beam import (MODELS, BeamModel, bundle_stiffness, cantilever_flexibility,
                                     cantilever_rotation, element_stiffness, psi, section_properties)
from smcflow.compaction.mesh import BOTTOM, CONTACT, TOP, ContactMesh, build_mesh, dropped_gaps
from smcflow.compaction.rigid_bound import rigid_motion_bound
from smcflow.compaction.sampled import compact_sampled
from smcflow.compaction.solver import CompactionResult, CompactionState, compact
from smcflow.compaction.warm import compiled_aside, warm_up

__all__ = [
    "MODELS", "BeamModel", "section_properties", "psi", "element_stiffness", "bundle_stiffness",
    "cantilever_flexibility", "cantilever_rotation",
    "ContactMesh", "build_mesh", "dropped_gaps", "BOTTOM", "CONTACT", "TOP",
    "CompactionResult", "CompactionState", "compact", "compact_sampled", "rigid_motion_bound",
    "warm_up", "compiled_aside",
]
