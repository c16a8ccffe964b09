"""Random planar mesostructures of fibre bundles (thesis §2.4): generator, shapes, export.

See DESIGN.md §2.
"""
from smcflow.mesostructure.descriptors import measure_descriptors
from smcflow.mesostructure.generator import generate_stack, stack_bundles
from smcflow.mesostructure.orientation import sample_density, sample_isotropic, sample_uniform
from smcflow.mesostructure.stack import Stack

__all__ = [
    "Stack",
    "generate_stack",
    "stack_bundles",
    "measure_descriptors",
    "sample_isotropic",
    "sample_uniform",
    "sample_density",
]
