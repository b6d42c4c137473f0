"""Parameter files of the built-in robots (``urdf/<robot>.yaml``).

A parameter file is a YAML mapping of SI values with their provenance in comments; it is
data, and mmdyn parses it with a private loader (:func:`.sandbox.safe_load_yaml`) that knows
only the standard YAML tags, whatever else the process has registered on
``yaml.SafeLoader`` (xacro adds evaluating ``!degrees``-style tags there).  The
robot's xacro reads it with ``xacro.load_yaml``; mmdyn reads the same file to check it
before the xacro sees it.  Users change parameters either with a whole file of the same
shape (``mmdyn.load("diff", params="my.yaml")``) or with a nested mapping of overrides
(``mmdyn.load("diff", params={"wheels": {"spin_inertia": 1e-3}})``).
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..exceptions import ParameterError, close_matches
from .sandbox import RestrictedError, describe_yaml_error, safe_load_yaml

__all__ = ["load_params", "merge_params", "check_params", "dump_params"]

#: Keys whose values are free text, not numbers.
_TEXT_KEYS = {"robot", "paper"}
#: Keys that must be strictly positive (lengths, radii, masses of the main bodies).
_POSITIVE_KEYS = {
    "radius",
    "half_track",
    "lever",
    "length",
    "height",
    "l1",
    "l2",
    "l3",
    "l4",
    "l5",
    "mass",
    "gravity",
    "ixx",
    "iyy",
    "izz",
}
#: Keys allowed to be zero although they are in _POSITIVE_KEYS' family.
_NONNEGATIVE_KEYS = {"spin_inertia", "effort_limit", "wheel_effort_limit"}


def load_params(path: str | Path) -> dict[str, Any]:
    """Read a parameter file; a :class:`ParameterError` names the file and the problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"cannot read parameter file {path}: {exc.strerror or exc}") from None
    try:
        data = safe_load_yaml(text)
    except yaml.constructor.ConstructorError as exc:
        tag = (exc.problem or "").rsplit(" ", 1)[-1]
        if not _KNOWN_TAG.match(tag):  # the file's own text: never quoted
            tag = "(an unknown tag, not quoted)"
        mark = exc.problem_mark
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ParameterError(
            f"parameter file {path} uses the YAML tag {tag}{at}, which mmdyn does not accept: a "
            f"parameter file is data; write plain numbers, strings, lists and mappings"
        ) from None
    except yaml.YAMLError as exc:
        raise ParameterError(
            f"parameter file {path} is not valid YAML: {describe_yaml_error(exc)} (the message does not quote the file)"
        ) from None
    except RestrictedError as exc:
        raise ParameterError(f"parameter file {path}: {exc}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"parameter file {path} must hold a mapping, not {type(data).__name__}")
    return _numbers(data)


#: Tags a ConstructorError may name: xacro's unit tags and Python's (what an attack uses).
_KNOWN_TAG = re.compile(
    r"^'(!(degrees|radians|foot|feet|inches|meters|millimeters|centimeters|kilometers)|"
    r"tag:yaml\.org,2002:python/[a-z/_]+(:[\w.]+)?)'$"
)
_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _numbers(node: Any) -> Any:
    """YAML 1.1 reads ``1e-3`` (no dot) as text; read such strings as the numbers they are."""
    if isinstance(node, dict):
        return {k: (v if k in _TEXT_KEYS or k == "waive_physicality" else _numbers(v)) for k, v in node.items()}
    if isinstance(node, list):
        return [_numbers(v) for v in node]
    if isinstance(node, str) and _FLOAT.match(node.strip()):
        return float(node)
    return node


def merge_params(defaults: Mapping[str, Any], overrides: Mapping[str, Any], *, where: str = "") -> dict:
    """``defaults`` updated by the nested ``overrides``; unknown keys are errors."""
    out = copy.deepcopy(dict(defaults))
    for key, value in _numbers(dict(overrides)).items():
        path = f"{where}.{key}" if where else str(key)
        if key not in out:
            hint = close_matches(str(key), [str(k) for k in out])
            did = f" Did you mean {', '.join(map(repr, hint))}?" if hint else ""
            raise ParameterError(f"unknown parameter {path!r}.{did} Known at this level: {', '.join(map(str, out))}.")
        if isinstance(out[key], dict) and key != "waive_physicality":
            if not isinstance(value, Mapping):
                raise ParameterError(f"parameter {path!r} is a group; give a mapping, not {value!r}")
            out[key] = merge_params(out[key], value, where=path)
        else:
            out[key] = copy.deepcopy(value)
    return out


#: Built-in robots whose arm is the omni paper's parallelogram with three omni wheels (checked below).
_PARALLELOGRAM_ROBOTS = frozenset({"omni"})


def check_params(params: Mapping[str, Any], reference: Mapping[str, Any], *, source: str) -> None:
    """Check ``params`` against the shape of ``reference`` (the robot's default file).

    Raises :class:`ParameterError` for a missing or unknown key, a non-numeric value, a
    length/radius/mass that is not positive, and the robot-specific rules (the omni arm's
    parallelogram needs l3 == l1; wheel directions must be unit vectors).
    """
    _check_shape(params, reference, source, "")
    robot = params.get("robot")
    if robot in _PARALLELOGRAM_ROBOTS:
        arm = params["arm"]
        if not math.isclose(arm["l3"], arm["l1"], rel_tol=1e-12, abs_tol=0.0):
            raise ParameterError(
                f"{source}: arm.l3 = {arm['l3']} but the parallelogram (links 1-4) closes only "
                f"if l3 == l1 = {arm['l1']}; set both to the same length."
            )
        dirs = params["wheels"]["directions"]
        if len(dirs) != 3:
            raise ParameterError(f"{source}: wheels.directions must list 3 wheels, got {len(dirs)}")
        for i, dvec in enumerate(dirs, start=1):
            if len(dvec) != 2 or not math.isclose(math.hypot(*dvec), 1.0, rel_tol=1e-9):
                raise ParameterError(
                    f"{source}: wheels.directions[{i - 1}] = {dvec} must be a unit 2-vector "
                    f"(wheel {i}'s traction direction, a column of Ā)."
                )


def _check_shape(params: Any, reference: Any, source: str, where: str) -> None:
    if isinstance(reference, dict):
        if not isinstance(params, dict):
            raise ParameterError(f"{source}: {where or 'the file'} must be a mapping, got {params!r}")
        if where == "waive_physicality":
            for key, reason in params.items():
                if not isinstance(reason, str) or not reason.strip():
                    raise ParameterError(f"{source}: waive_physicality.{key} needs a reason (a non-empty string)")
            return
        missing = [k for k in reference if k not in params]
        if missing:
            raise ParameterError(f"{source}: missing parameter(s) {', '.join(_join(where, k) for k in missing)}")
        for key in params:
            if key not in reference:
                hint = close_matches(str(key), [str(k) for k in reference])
                did = f" Did you mean {', '.join(map(repr, hint))}?" if hint else ""
                raise ParameterError(f"{source}: unknown parameter {_join(where, key)!r}.{did}")
            _check_shape(params[key], reference[key], source, _join(where, key))
        return
    if isinstance(reference, list):
        if not isinstance(params, list):
            raise ParameterError(f"{source}: {where} must be a list, got {params!r}")
        for i, item in enumerate(params):
            _check_shape(item, reference[0] if reference else item, source, f"{where}[{i}]")
        return
    key = where.rsplit(".", 1)[-1].split("[")[0]
    if key in _TEXT_KEYS:
        return
    if isinstance(params, bool) or not isinstance(params, (int, float)):
        raise ParameterError(f"{source}: {where} must be a number (SI units), got {params!r}")
    if not math.isfinite(params):
        raise ParameterError(f"{source}: {where} = {params!r} is not finite")
    if key in _POSITIVE_KEYS and params <= 0:
        raise ParameterError(f"{source}: {where} = {params!r} must be > 0")
    if key in _NONNEGATIVE_KEYS and params < 0:
        raise ParameterError(f"{source}: {where} = {params!r} must be >= 0")


def _join(where: str, key: Any) -> str:
    return f"{where}.{key}" if where else str(key)


def dump_params(params: Mapping[str, Any], path: str | Path) -> None:
    """Write ``params`` as YAML (used to hand merged overrides to xacro)."""
    Path(path).write_text(yaml.safe_dump(dict(params), sort_keys=False), encoding="utf-8")
