"""OpenFOAM layer (docs/design.md §2, §4): toolchain discovery and bootstrap, case dictionaries,
runner (serial and MPI) with progress and clear errors, and result readers.

``toolchain``   :func:`find_toolchain` -> :class:`Toolchain` (run/build environments, solvers, MPI)
``bootstrap``   ``smcflow.foam.bootstrap.bootstrap()``: Debian package + source headers + wmake +
                ``solvers/Allwmake`` (not re-exported here: the function would hide the module)
``case``        :class:`Case`: one case folder, its time and processor folders (PyFoam's
                ``SolutionDirectory``), logs, start/end times, restart point, ownership and clearing
``dictionary``  OpenFOAM dictionaries with PyFoam; ``blockMeshDict`` builders
``runner``      :func:`run_utility`, :func:`run_solver` raising :class:`~smcflow.errors.OpenFOAMError`
``results``     :func:`read_forces`, :func:`foam_to_vtk`, :func:`read_fields`, :func:`write_case_foam`
"""
from smcflow.foam.bootstrap import pending_steps
from smcflow.foam.case import Case
from smcflow.foam.dictionary import (
    block_mesh_dict,
    box_block_mesh,
    copy_case_template,
    decompose_par_dict,
    dimensions,
    foam_dict_text,
    foam_header,
    nonuniform,
    raw,
    read_foam_dict,
    uniform,
    update_foam_dict,
    vector,
    write_foam_dict,
)
from smcflow.foam.results import (
    ForceHistory,
    cell_centres,
    cell_values,
    foam_to_vtk,
    open_foam_reader,
    read_fields,
    read_forces,
    time_dirs,
    vtk_times,
    write_case_foam,
)
from smcflow.foam.friction import FRICTION_MODELS, friction_properties, write_friction_properties
from smcflow.foam.runner import RunResult, fatal_message, run_solver, run_utility
from smcflow.foam.toolchain import (Toolchain, cache_dir, expected_libraries, expected_solvers,
                                    find_toolchain, mpi_works)

__all__ = [
    "Toolchain", "find_toolchain", "cache_dir", "expected_solvers", "expected_libraries", "mpi_works",
    "FRICTION_MODELS", "friction_properties", "write_friction_properties",
    "pending_steps", "Case",
    "foam_header", "foam_dict_text", "write_foam_dict", "read_foam_dict", "update_foam_dict", "copy_case_template",
    "vector", "dimensions", "uniform", "nonuniform", "raw",
    "block_mesh_dict", "box_block_mesh", "decompose_par_dict",
    "RunResult", "run_utility", "run_solver", "fatal_message",
    "ForceHistory", "read_forces", "foam_to_vtk", "vtk_times", "read_fields", "write_case_foam", "time_dirs", "cell_values", "cell_centres",
    "open_foam_reader",
]
