"""Random planar mesostructures of fibre bundles (thesis §2.4): generator, shapes, export.

See docs/design.md §2.
"""
from smcflow.mesostructure.descriptors import core_layers, layer_profile, measure_descriptors
from smcflow.mesostructure.generator import generate_stack, stack_bundles
from smcflow.mesostructure.orientation import sample_density, sample_isotropic, sample_uniform
from smcflow.mesostructure.profile_plot import plot_layer_profile
from smcflow.mesostructure.reconstruction import reconstruct, write_vtk
from smcflow.mesostructure.shapes import (generate_disk_stack, generate_polyline_stack, generate_tape_stack,
                                          polyline_vertices)
from smcflow.mesostructure.stack import Stack

__all__ = [
    "Stack",
    "generate_stack",
    "stack_bundles",
    "generate_polyline_stack",
    "generate_tape_stack",
    "generate_disk_stack",
    "polyline_vertices",
    "measure_descriptors",
    "layer_profile",
    "core_layers",
    "sample_isotropic",
    "sample_uniform",
    "sample_density",
    "reconstruct",
    "write_vtk",
    "plot_layer_profile",
]
