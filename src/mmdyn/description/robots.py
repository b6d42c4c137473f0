"""Where robot descriptions come from: the built-in robots and files given by path.

Built-in robots:

``diff``
    2-link arm on a (2,0) differential-drive base (Pérez-Fuentevilla et al.), from
    ``urdf/diff.urdf.xacro`` and ``urdf/diff.yaml``.
``omni``
    3-DOF parallelogram arm on a three-omniwheel base (Villarreal-Cervantes et al.), from
    ``urdf/omni.urdf.xacro`` and ``urdf/omni.yaml``.
``tiago``, ``tiago_no_hand``
    PAL Robotics' TIAGo from ``example-robot-data`` (differential base with
    ``wheel_left_joint`` / ``wheel_right_joint``), which nobody here modelled.
"""

from __future__ import annotations

import tempfile
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

from ..exceptions import DescriptionError, NonPhysicalInertiaError, ParameterError, UnknownRobotError
from .params import check_params, dump_params, load_params, merge_params
from .urdf import Description, parse_description, read_description_file

__all__ = ["MmdynWarning", "urdf_dir", "known_robots", "describe"]


class MmdynWarning(UserWarning):
    """Something the user should know, that does not stop the computation."""


@dataclass(frozen=True)
class _Builtin:
    xacro: str
    params: str
    summary: str


@dataclass(frozen=True)
class _ExampleRobotData:
    subpath: str
    urdf: str
    summary: str


_BUILTIN: dict[str, _Builtin | _ExampleRobotData] = {
    "diff": _Builtin("diff.urdf.xacro", "diff.yaml", "2-link arm on a (2,0) differential-drive base"),
    "omni": _Builtin("omni.urdf.xacro", "omni.yaml", "3-DOF parallelogram arm on a 3-omniwheel base"),
    "tiago": _ExampleRobotData("tiago_description", "robots/tiago.urdf", "PAL TIAGo (example-robot-data)"),
    "tiago_no_hand": _ExampleRobotData(
        "tiago_description", "robots/tiago_no_hand.urdf", "PAL TIAGo without hand (example-robot-data)"
    ),
}


def known_robots() -> dict[str, str]:
    """Built-in robot names with a one-line summary each."""
    return {name: spec.summary for name, spec in _BUILTIN.items()}


def urdf_dir() -> Path:
    """The folder holding the built-in xacro and parameter files.

    Installed wheels carry it as ``mmdyn/urdf``; a source checkout has it at the top level.
    """
    packaged = Path(str(resources.files("mmdyn"))) / "urdf"
    if (packaged / "diff.urdf.xacro").is_file():
        return packaged
    checkout = Path(__file__).resolve().parents[3] / "urdf"
    if (checkout / "diff.urdf.xacro").is_file():
        return checkout
    raise DescriptionError(
        f"cannot find mmdyn's urdf/ folder (looked in {packaged} and {checkout}); "
        f"reinstall mmdyn with 'pip install .' from the repository root"
    )


def describe(
    robot: str | Path,
    *,
    params: str | Path | Mapping[str, Any] | None = None,
    strict_inertia: bool | None = None,
) -> Description:
    """The :class:`Description` of a built-in robot name or of a URDF/xacro path.

    ``params`` (built-in xacro robots only): a parameter file of the same shape as the
    robot's own, or a nested mapping of overrides.  ``strict_inertia``: raise
    :class:`NonPhysicalInertiaError` for a link whose inertia is not physically valid
    (default: True for built-in parameter files, whose waivers are honoured; False for
    other files, which get a :class:`MmdynWarning`).
    """
    key = str(robot)
    if key in _BUILTIN:
        spec = _BUILTIN[key]
        if isinstance(spec, _Builtin):
            return _describe_builtin(key, spec, params, True if strict_inertia is None else strict_inertia)
        if params is not None:
            raise ParameterError(f"robot {key!r} has no parameter file; params= applies to diff and omni")
        return _describe_erd(key, spec, bool(strict_inertia))
    path = Path(robot)
    if not path.exists():
        raise UnknownRobotError(key, _BUILTIN)
    if params is not None:
        raise ParameterError(
            f"params= applies to the built-in robots diff and omni; for {path}, pass xacro "
            f"arguments in the file or edit its parameters"
        )
    urdf = read_description_file(path)
    desc = parse_description(urdf, source=str(path), package_dirs=(str(path.resolve().parent),))
    return _checked(desc, bool(strict_inertia), waivers={})


def _describe_builtin(name: str, spec: _Builtin, params, strict: bool) -> Description:
    folder = urdf_dir()
    default_file = folder / spec.params
    defaults = load_params(default_file)
    if params is None:
        values, param_file = defaults, default_file
    elif isinstance(params, Mapping):
        values, param_file = merge_params(defaults, params), None
    else:
        param_file = Path(params)
        values = load_params(param_file)
    source = str(param_file) if param_file is not None else f"{default_file} with overrides"
    check_params(values, defaults, source=source)
    with tempfile.TemporaryDirectory(prefix="mmdyn-") as tmp:
        checked = Path(tmp) / spec.params  # the checked values, numbers normalised
        dump_params(values, checked)
        urdf = read_description_file(folder / spec.xacro, {"params": str(checked)})
    desc = parse_description(
        urdf,
        source=str(folder / spec.xacro),
        name=name,
        package_dirs=(str(folder),),
        param_file=param_file,
        params=values,
    )
    return _checked(desc, strict, waivers=values.get("waive_physicality") or {}, source=source)


def _describe_erd(name: str, spec: _ExampleRobotData, strict: bool) -> Description:
    try:
        from example_robot_data.robots_loader import getModelPath
    except ImportError as exc:  # pragma: no cover - it is a hard dependency
        raise DescriptionError(
            f"robot {name!r} comes from example-robot-data, which is not importable ({exc}); "
            f"install it with: pip install example-robot-data==5.0.0 example-robot-data-loaders==5.0.0"
        ) from None
    robots = Path(getModelPath(spec.subpath)).resolve()
    path = robots / spec.subpath / spec.urdf
    urdf = read_description_file(path)
    # Meshes are package://example-robot-data/robots/...: the package root is share/.
    desc = parse_description(
        urdf, source=str(path), name=name, package_dirs=(str(robots.parent.parent), str(robots.parent))
    )
    return _checked(desc, strict, waivers={})


def _checked(desc: Description, strict: bool, *, waivers: Mapping[str, str], source: str | None = None) -> Description:
    violations = desc.inertia_violations()
    unknown = sorted(set(waivers) - set(desc.links))
    if unknown:
        raise ParameterError(
            f"{source or desc.source}: waive_physicality names {', '.join(map(repr, unknown))}, "
            f"which are not links of the robot (links: {', '.join(desc.links)})"
        )
    waived = tuple(v for v in violations if v.link in waivers)
    open_ = [v for v in violations if v.link not in waivers]
    if open_:
        if strict:
            first = open_[0]
            raise NonPhysicalInertiaError(first.link, first.condition, first.detail, source or desc.source)
        listing = "; ".join(f"{v.link}: {v.condition} ({v.detail})" for v in open_)
        warnings.warn(
            f"{desc.source}: {len(open_)} link inertia(s) are not physically valid: {listing}",
            MmdynWarning,
            stacklevel=3,
        )
    return replace(desc, waived=waived)
