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
``tiago_pro``
    PAL's TIAGo Pro (example-robot-data 5.0.0, ``tiago_pro_description/robots/tiago_pro.urdf``):
    two arms on 4 mecanum wheels; loads with ``base="mecanum"`` (X arrangement) by default.
``tiago_dual``
    PAL's TIAGo Dual (``tiago_description/robots/tiago_dual.urdf``): two arms on a
    differential base with passive suspension (locked by default) and four rolling casters.

The example-robot-data robots are that package's files as they are: ``mmdyn.load("tiago_pro")``
is ``mmdyn.load(<erd>/tiago_pro_description/robots/tiago_pro.urdf, base="mecanum")``, with
the ``package://`` meshes resolved in erd's ``share/`` folder.  A built-in's load options
(:func:`builtin_defaults`, e.g. tiago_pro's ``base="mecanum"``) fill only the
:func:`mmdyn.load` arguments left at ``None``: the caller's explicit arguments win.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from ..exceptions import (
    DescriptionError,
    DescriptionFileNotFoundError,
    MissingDependencyError,
    NonPhysicalDescriptionError,
    NonPhysicalInertiaError,
    ParameterError,
    RobotArgumentError,
    UnknownRobotError,
)
from .notices import MmdynWarning, urdf_dir, warn_user
from .params import check_params, dump_params, load_params, merge_params
from .urdf import Description, parse_description, read_description_file

__all__ = ["MmdynWarning", "urdf_dir", "known_robots", "builtin_defaults", "describe", "warn_user"]


#: Conditions a ``waive_physicality`` entry of a parameter file covers (the papers' tables).
_PARAM_WAIVABLE = ("triangle inequality",)
#: Conditions ``allow_nonphysical`` covers; a NaN or infinite value ("finiteness") never.
_ALLOWABLE = ("mass", "symmetry", "positive definiteness", "triangle inequality")
#: What a robot argument looks like when it is meant as a file.
_FILE_SUFFIXES = (".urdf", ".xacro", ".xml", ".sdf", ".yaml")


def _looks_like_path(key: str) -> bool:
    return os.sep in key or "/" in key or key.startswith(("~", ".")) or key.lower().endswith(_FILE_SUFFIXES)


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
    #: :func:`mmdyn.load` options for this robot, used where the caller leaves them at None
    defaults: Mapping[str, Any] = field(default_factory=dict)


_BUILTIN: dict[str, _Builtin | _ExampleRobotData] = {
    "diff": _Builtin("diff.urdf.xacro", "diff.yaml", "2-link arm on a (2,0) differential-drive base"),
    "omni": _Builtin("omni.urdf.xacro", "omni.yaml", "3-DOF parallelogram arm on a 3-omniwheel base"),
    "tiago": _ExampleRobotData("tiago_description", "robots/tiago.urdf", "PAL TIAGo (example-robot-data)"),
    "tiago_no_hand": _ExampleRobotData(
        "tiago_description", "robots/tiago_no_hand.urdf", "PAL TIAGo without hand (example-robot-data)"
    ),
    "tiago_pro": _ExampleRobotData(
        "tiago_pro_description",
        "robots/tiago_pro.urdf",
        "PAL TIAGo Pro, two arms, mecanum base (example-robot-data)",
        defaults={"base": "mecanum"},
    ),
    "tiago_dual": _ExampleRobotData(
        "tiago_description", "robots/tiago_dual.urdf", "PAL TIAGo Dual, two arms, casters (example-robot-data)"
    ),
}


def known_robots() -> dict[str, str]:
    """Built-in robot names with a one-line summary each."""
    return {name: spec.summary for name, spec in _BUILTIN.items()}


#: the built-in robots' actuation defaults: the joints' ``<dynamics damping friction>`` off
BUILTIN_ACTUATION: Mapping[str, Any] = {"joint_damping": False, "joint_friction": False}


def builtin_defaults(robot: str | Path) -> dict[str, Any]:
    """The :func:`mmdyn.load` options a built-in robot loads with unless the caller gives them.

    ``{}`` for paths; for every built-in :data:`BUILTIN_ACTUATION` (the joints'
    ``<dynamics>`` friction off: the built-ins keep the numbers they had), with
    ``"base": "mecanum"`` for ``tiago_pro``.
    Each key is a :func:`mmdyn.load` keyword whose own default is ``None``; it applies only
    where the caller left that argument at ``None``.
    """
    spec = _BUILTIN.get(str(robot))
    if spec is None:
        return {}
    out: dict[str, Any] = dict(BUILTIN_ACTUATION)  # the built-ins keep their published numbers
    if isinstance(spec, _ExampleRobotData):
        out.update(spec.defaults)
    return out


def describe(
    robot: str | Path,
    *,
    params: str | Path | Mapping[str, Any] | None = None,
    strict_inertia: bool | None = None,
    trusted: bool = False,
    allow_nonphysical: Mapping[str, str] | None = None,
    package_dirs: Sequence[str | Path] | None = None,
    xacro_args: Mapping[str, str] | None = None,
    xacro_env: Mapping[str, str] | None = None,
    stub_packages: Sequence[str] | None = None,
) -> Description:
    """The :class:`Description` of a built-in robot name or of a URDF/xacro path.

    ``params`` (built-in xacro robots only): a parameter file of the same shape as the
    robot's own, or a nested mapping of overrides.

    Physical validity (every description): a NaN/inf mass or inertia entry, a negative
    mass or an inertia tensor that is not positive semi-definite is refused with
    :class:`NonPhysicalInertiaError` naming the link and the condition (violations within
    :data:`.inertia.ATOL` / :data:`.inertia.RTOL`, rounding, are accepted).  A violated
    triangle inequality is an error for built-in parameter files (``waive_physicality``
    in the file waives it, and only it) and with ``strict_inertia=True``; otherwise a
    :class:`MmdynWarning`.  ``allow_nonphysical={"link": "reason"}`` is the explicit,
    per-link opt-out of every condition but finiteness.

    ``trusted``: a ``.xacro`` from outside mmdyn's own ``urdf/`` is expanded under
    restricted rules in a bounded child process unless ``trusted=True`` (see
    :func:`.urdf.render_xacro`).

    ``package_dirs``: folders whose sub-folders are packages (Pinocchio's meaning; also
    packages found below them by their ``package.xml`` name): ``$(find PKG)`` in a xacro and
    ``package://`` meshes resolve from them (searched before the robot's own folder).
    ``xacro_args``: the xacro's arguments (``$(arg NAME)``; ``--xacro-arg NAME:=VALUE``);
    ``xacro_env``: the only values ``$(env X)``/``$(optenv X)`` see (``--xacro-env X=VALUE``);
    ``stub_packages``: packages stood in for by an empty stub (``--stub-package NAME``).
    See :func:`.urdf.render_xacro`.
    """
    robot = checked_robot_argument(robot)
    allow = _allowances(allow_nonphysical)
    xacro = _xacro_options(robot, xacro_args, xacro_env, stub_packages)
    desc = _describe(robot, params, strict_inertia, trusted, allow, package_dirs or (), xacro)
    if package_dirs:
        extra = tuple(str(Path(d).expanduser().resolve()) for d in package_dirs)
        desc = replace(desc, package_dirs=extra + tuple(desc.package_dirs))
    return desc


def checked_robot_argument(robot: object) -> str | Path:
    """``robot`` if it is a built-in name or a path (``str`` or ``os.PathLike`` of str), else a
    :class:`~mmdyn.exceptions.RobotArgumentError` saying what was given (also for ``""``)."""
    if isinstance(robot, os.PathLike):
        fs = os.fspath(robot)
        if isinstance(fs, str):
            return robot if isinstance(robot, Path) else Path(fs)
    elif isinstance(robot, str):
        if not robot.strip():
            raise RobotArgumentError(
                f"empty robot name {robot!r}: give a built-in robot name (`mmdyn robots` lists them: "
                f"{', '.join(_BUILTIN)}) or the path of a .urdf/.xacro file"
            )
        return robot
    shown = repr(robot)
    shown = shown if len(shown) <= 60 else shown[:57] + "..."
    raise RobotArgumentError(
        f"robot must be a built-in name or a path to a .urdf/.xacro file, got {type(robot).__name__} {shown}"
        + ("; decode bytes first, e.g. robot.decode()" if isinstance(robot, bytes) else "")
    )


def _xacro_options(
    robot: str | Path,
    args: Mapping[str, str] | None,
    env: Mapping[str, str] | None,
    stubs: Sequence[str] | None,
) -> dict[str, Any]:
    """The xacro options, checked: string names and values; only for a ``.xacro`` path."""
    out: dict[str, Any] = {"mappings": {}, "xacro_env": {}, "stub_packages": ()}
    for what, given, key in (("xacro_args", args, "mappings"), ("xacro_env", env, "xacro_env")):
        if given is None:
            continue
        if not isinstance(given, Mapping):
            raise ParameterError(f"{what} must map names to values, e.g. {{'NAME': 'VALUE'}}, not {given!r}")
        for k, v in given.items():
            if not isinstance(k, str) or not k.strip() or not isinstance(v, str | int | float | bool):
                raise ParameterError(
                    f"{what}: {k!r}: {v!r}: give a name and a value (--{what[:-1].replace('_', '-')} ...)"
                )
        out[key] = {str(k): str(v) for k, v in given.items()}
    if stubs is not None:
        if isinstance(stubs, str) or not all(isinstance(n, str) and n.strip() for n in stubs):
            raise ParameterError(f"stub_packages must be a list of package names, not {stubs!r}")
        out["stub_packages"] = tuple(stubs)
    given_any = any(out[k] for k in ("mappings", "xacro_env", "stub_packages"))
    if given_any and not str(robot).endswith(".xacro"):
        raise ParameterError(f"xacro_args, xacro_env and stub_packages apply to a .xacro file; {robot} is not one")
    return out


def _describe(
    robot: str | Path,
    params: str | Path | Mapping[str, Any] | None,
    strict_inertia: bool | None,
    trusted: bool,
    allow: Mapping[str, str],
    package_dirs: Sequence[str | Path] = (),
    xacro: Mapping[str, Any] | None = None,
) -> Description:
    key = str(robot)
    if key in _BUILTIN:
        spec = _BUILTIN[key]
        if isinstance(spec, _Builtin):
            return _describe_builtin(key, spec, params, True if strict_inertia is None else strict_inertia, allow)
        if params is not None:
            raise ParameterError(f"robot {key!r} has no parameter file; params= applies to diff and omni")
        return _describe_erd(key, spec, bool(strict_inertia), allow)
    path = Path(robot).expanduser()
    if not path.exists():
        if _looks_like_path(key):
            raise DescriptionFileNotFoundError(key)
        raise UnknownRobotError(key, _BUILTIN)
    if path.is_dir():
        raise DescriptionError(f"{path} is a folder; give the path of a .urdf or .xacro file in it")
    if params is not None:
        raise ParameterError(
            f"params= applies to the built-in robots diff and omni; for {path}, pass xacro "
            f"arguments in the file or edit its parameters"
        )
    x = dict(xacro or {})
    urdf = read_description_file(
        path,
        x.get("mappings") or None,
        trusted=True if trusted else None,
        package_dirs=package_dirs,
        xacro_env=x.get("xacro_env"),
        stub_packages=x.get("stub_packages", ()),
    )
    desc = parse_description(urdf, source=str(path), package_dirs=(str(path.resolve().parent),))
    return _checked(desc, bool(strict_inertia), waivers={}, allow=allow)


def _allowances(allow: Mapping[str, str] | None) -> dict[str, str]:
    if allow is None:
        return {}
    if not isinstance(allow, Mapping):
        raise ParameterError(
            f"allow_nonphysical must map link names to the reason, e.g. {{'link1': 'as printed in "
            f"the paper'}}, not {allow!r}"
        )
    for link, reason in allow.items():
        if not isinstance(reason, str) or not reason.strip():
            raise ParameterError(f"allow_nonphysical[{link!r}] needs a reason (a non-empty string)")
    return dict(allow)


def _describe_builtin(
    name: str, spec: _Builtin, params: str | Path | Mapping[str, Any] | None, strict: bool, allow: Mapping[str, str]
) -> Description:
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
    return _checked(desc, strict, waivers=values.get("waive_physicality") or {}, source=source, allow=allow)


def _describe_erd(name: str, spec: _ExampleRobotData, strict: bool, allow: Mapping[str, str]) -> Description:
    try:
        from example_robot_data.robots_loader import getModelPath
    except ImportError:  # an extra: its robot files alone are about 460 MB
        raise MissingDependencyError(
            f"robot {name!r} comes from example-robot-data, which is not installed: pip install 'mmdyn[robots]'"
        ) from None
    robots = Path(getModelPath(spec.subpath)).resolve()
    path = robots / spec.subpath / spec.urdf
    urdf = read_description_file(path)
    # Meshes are package://example-robot-data/robots/...: the package root is share/.
    desc = parse_description(
        urdf, source=str(path), name=name, package_dirs=(str(robots.parent.parent), str(robots.parent))
    )
    return _checked(desc, strict, waivers={}, allow=allow)


def _checked(
    desc: Description,
    strict: bool,
    *,
    waivers: Mapping[str, str],
    source: str | None = None,
    allow: Mapping[str, str] | None = None,
) -> Description:
    allow = dict(allow or {})
    violations = desc.inertia_violations()
    for what, names in (("waive_physicality", waivers), ("allow_nonphysical", allow)):
        unknown = sorted(set(names) - set(desc.links))
        if unknown:
            where = f"{source or desc.source}: {what}" if what == "waive_physicality" else what
            raise ParameterError(
                f"{where} names {', '.join(map(repr, unknown))}, which are not links with an "
                f"<inertial> in {desc.source} (links: {', '.join(desc.links)})"
            )
    waived, hard, soft = [], [], []
    for v in violations:
        if v.link in allow and v.condition in _ALLOWABLE:
            waived.append(v)
        elif v.link in waivers and v.condition in _PARAM_WAIVABLE:
            waived.append(v)
        elif v.condition == "triangle inequality":
            soft.append(v)
        else:
            hard.append(v)
    if hard:
        first = hard[0]
        raise NonPhysicalDescriptionError(
            first.link,
            first.condition,
            first.detail,
            source or desc.source,
            waived_by_file=first.link in waivers,
        )
    if soft:
        if strict:
            first = soft[0]
            # a built-in robot's parameter file can waive it; any other file: allow_nonphysical
            cls = NonPhysicalInertiaError if source is not None else NonPhysicalDescriptionError
            raise cls(first.link, first.condition, first.detail, source or desc.source)
        listing = "; ".join(f"{v.link}: {v.condition} ({v.detail})" for v in soft)
        warn_user(
            f"{desc.source}: {len(soft)} link inertia(s) are not physically valid: {listing}. "
            f"Fix them, or pass allow_nonphysical={{link: reason}} to keep them deliberately."
        )
    return replace(desc, waived=tuple(waived))
