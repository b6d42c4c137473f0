"""Robot descriptions: built-in xacros and parameter files, URDF reading, Pinocchio models.

This is mmdyn's first layer; it depends on nothing else in mmdyn.
"""

from .inertia import InertiaViolation, check_inertia, inertia_matrix
from .model import build_geometry, build_model
from .params import check_params, load_params, merge_params
from .robots import MmdynWarning, describe, known_robots, urdf_dir
from .urdf import (
    MMDYN_NS,
    ActuatorSpec,
    BaseSpec,
    ClosureSpec,
    CouplingSpec,
    Description,
    LinkInertial,
    parse_description,
    read_description_file,
    render_xacro,
)

__all__ = [
    "MMDYN_NS",
    "ActuatorSpec",
    "BaseSpec",
    "ClosureSpec",
    "CouplingSpec",
    "Description",
    "InertiaViolation",
    "LinkInertial",
    "MmdynWarning",
    "build_geometry",
    "build_model",
    "check_inertia",
    "check_params",
    "describe",
    "inertia_matrix",
    "known_robots",
    "load_params",
    "merge_params",
    "parse_description",
    "read_description_file",
    "render_xacro",
    "urdf_dir",
]
