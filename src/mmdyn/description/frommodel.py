"""Descriptions from a Pinocchio model a user built (``mmdyn.load(model)``, ``mmdyn.load(wrapper)``).

A ``pinocchio.Model`` (or the ``model`` of a ``pinocchio.RobotWrapper``) holds the kinematic
tree and the inertias but not what mmdyn reads from a description on top of them: the base
kind, the wheels, the transmissions, the couplings.  :func:`describe_model` writes the model
back as URDF text — one link per body (its inertia, as Pinocchio merged it), every frame of a
fixed link as a massless link on a fixed joint, the joints with their axes, limits and
``<dynamics>``, and the primitive shapes (cylinders, spheres, boxes) of the geometry models
(wheel radii are read from the cylinders) — and parses it as any description, so that the
robot is assembled exactly as ``mmdyn.load(path)`` assembles the file the model came from.

What a model lacks is given to :func:`mmdyn.load` (:class:`mmdyn.LoadOptions`): ``base``,
``wheel_joints``, ``wheel_radius``, ``mimic`` (``RobotWrapper.BuildFromURDF`` reads a
``<mimic>`` joint as a plain joint: ``mimic={joint: (primary, multiplier, offset)}`` writes
it back) or ``couplings``, ``actuators`` or ``transmissions`` and ``ee_frame``; and
``joint_order`` for the file's η order (a model's joints are in Pinocchio's order).  Only a
planar root joint (``pin.JointModelPlanar()`` as the root joint of ``BuildFromURDF``) is
accepted; a free-flyer or fixed root is an
:class:`~mmdyn.exceptions.ModelInputError` that says so.  No file is read: meshes of the
geometry models stay where the user's Pinocchio loaded them (:attr:`ModelInput.visual_model`,
:attr:`ModelInput.collision_model`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from ..exceptions import ModelInputError
from .urdf import ActuatorSpec, Description, parse_description

__all__ = ["ModelInput", "describe_model", "model_input", "transmission_specs"]

#: Pinocchio's default gravity (m/s², world frame)
_DEFAULT_GRAVITY = np.array([0.0, 0.0, -9.81])


@dataclass(frozen=True)
class ModelInput:
    """A user's Pinocchio model and its (optional) geometry models."""

    model: pin.Model
    visual_model: pin.GeometryModel | None = None
    collision_model: pin.GeometryModel | None = None


def model_input(robot: object, visual_model: Any = None, collision_model: Any = None) -> ModelInput | None:
    """``robot`` as a :class:`ModelInput` if it is a ``pin.RobotWrapper`` or a ``pin.Model``,
    else None (a name or a path); ``visual_model``/``collision_model`` override a wrapper's."""
    if isinstance(robot, pin.RobotWrapper):
        return ModelInput(
            robot.model,
            visual_model if visual_model is not None else robot.visual_model,
            collision_model if collision_model is not None else robot.collision_model,
        )
    if isinstance(robot, pin.Model):
        return ModelInput(robot, visual_model, collision_model)
    if visual_model is not None or collision_model is not None:
        raise ModelInputError(
            "visual_model= and collision_model= go with a pinocchio.Model given to mmdyn.load; a robot loaded "
            "from a name or a file builds its own geometry (robot.wrapper)"
        )
    return None


def _num(x: float) -> str:
    return repr(float(x))


def _vec(v: Any) -> str:
    return " ".join(_num(x) for x in np.asarray(v, dtype=float).ravel())


def _origin(M: pin.SE3) -> str:
    rpy = pin.rpy.matrixToRpy(M.rotation)
    return f'<origin xyz="{_vec(M.translation)}" rpy="{_vec(rpy)}"/>'


def _joint_kind(model: pin.Model, data: pin.Data, j: int) -> tuple[str, np.ndarray]:
    """("revolute"|"continuous"|"prismatic", unit axis in the joint frame) of joint ``j``."""
    jm = model.joints[j]
    name, short = model.names[j], jm.shortname()
    if "Mimic" in short:
        raise ModelInputError(
            f"joint {name!r} is a Pinocchio mimic joint ({short}); build the model without mimic joints "
            f"(RobotWrapper.BuildFromURDF(..., mimic=False), the default) and give the coupling to mmdyn.load "
            f"(couplings={{{name!r}: {{primary: multiplier}}}})"
        )
    S = np.asarray(data.joints[j].S).reshape(6, -1)
    if model.nvs[j] == 1:
        lin, ang = S[:3, 0], S[3:, 0]
        if np.linalg.norm(lin) < 1e-12 and abs(np.linalg.norm(ang) - 1) < 1e-12:
            return ("continuous" if model.nqs[j] == 2 else "revolute"), ang
        if np.linalg.norm(ang) < 1e-12 and abs(np.linalg.norm(lin) - 1) < 1e-12 and model.nqs[j] == 1:
            return "prismatic", lin
    raise ModelInputError(
        f"joint {name!r} is a {short} (nq={model.nqs[j]}, nv={model.nvs[j]}); mmdyn takes a planar root joint "
        f"and revolute, continuous or prismatic joints below it (as a URDF gives them)"
    )


def _check_root(model: pin.Model) -> None:
    fix = (
        "build it with a planar root joint: pin.RobotWrapper.BuildFromURDF(path, package_dirs, "
        "pin.JointModelPlanar()) (or pin.buildModelFromUrdf(path, pin.JointModelPlanar()))"
    )
    short = model.joints[1].shortname() if model.njoints > 1 else ""
    if short == "JointModelFreeFlyer":
        raise ModelInputError(
            f"the Pinocchio model {model.name!r} has a free-flyer root joint {model.names[1]!r}; mmdyn needs a "
            f"planar root joint (the base moves in the plane, its wheels on the ground): {fix}"
        )
    if short != "JointModelPlanar" or model.parents[1] != 0:
        first = f" ({model.names[1]!r} hangs from the world)" if model.njoints > 1 else ""
        raise ModelInputError(
            f"the Pinocchio model {model.name!r} has no root joint: its base is fixed to the world{first}; a "
            f"mobile manipulator's base moves in the plane: {fix}"
        )
    for j in range(2, model.njoints):
        if model.joints[j].shortname() == "JointModelPlanar":
            raise ModelInputError(f"joint {model.names[j]!r}: only the root joint may be planar")


def _body_frames(model: pin.Model) -> dict[int, int]:
    """``{joint: frame id}`` of each joint's own body (the BODY frame right after its JOINT frame)."""
    out: dict[int, int] = {}
    for fid, f in enumerate(model.frames):
        if f.type != pin.FrameType.BODY or f.parentJoint in out:
            continue
        prev = model.frames[f.parentFrame]
        if prev.type == pin.FrameType.JOINT and prev.parentJoint == f.parentJoint:
            out[f.parentJoint] = fid
    for j in range(1, model.njoints):
        if j not in out:
            raise ModelInputError(
                f"joint {model.names[j]!r} carries no body frame (a model built by hand?); build the model from a "
                f"URDF (pin.RobotWrapper.BuildFromURDF or pin.buildModel with pin.JointModelPlanar())"
            )
    return out


def _parent_link(model: pin.Model, fid: int, body: Mapping[int, int]) -> int:
    """The frame of the link that frame ``fid`` (a JOINT, FIXED_JOINT or OP frame) hangs from."""
    f = model.frames[fid]
    prev = model.frames[f.parentFrame] if 0 <= f.parentFrame < len(model.frames) else None
    parent_joint = model.parents[f.parentJoint] if f.type == pin.FrameType.JOINT else f.parentJoint
    if prev is not None and prev.type == pin.FrameType.BODY and prev.parentJoint == parent_joint:
        return int(f.parentFrame)
    return body[parent_joint]


def _inertial(inertia: pin.Inertia) -> str:
    m = float(inertia.mass)
    c = np.asarray(inertia.lever)
    Ic = np.asarray(inertia.inertia)
    if m == 0.0 and not np.any(Ic):
        return ""
    return (
        f'<inertial><origin xyz="{_vec(c)}" rpy="0 0 0"/><mass value="{_num(m)}"/>'
        f'<inertia ixx="{_num(Ic[0, 0])}" ixy="{_num(Ic[0, 1])}" ixz="{_num(Ic[0, 2])}" '
        f'iyy="{_num(Ic[1, 1])}" iyz="{_num(Ic[1, 2])}" izz="{_num(Ic[2, 2])}"/></inertial>'
    )


def _shape(geometry: Any) -> str | None:
    """The URDF ``<geometry>`` of a primitive shape, or None (meshes and others)."""
    kind = type(geometry).__name__
    if kind == "Cylinder":
        return f'<cylinder radius="{_num(geometry.radius)}" length="{_num(2 * geometry.halfLength)}"/>'
    if kind == "Sphere":
        return f'<sphere radius="{_num(geometry.radius)}"/>'
    if kind == "Box":
        return f'<box size="{_vec(2 * np.asarray(geometry.halfSide))}"/>'
    return None


def _shapes(
    model: pin.Model, geometry: pin.GeometryModel | None, tag: str, link_of: Mapping[int, int]
) -> dict[int, str]:
    """``{link frame: '<visual>...'}``: the primitive shapes of ``geometry`` on each link."""
    out: dict[int, str] = {}
    if geometry is None:
        return out
    for g in geometry.geometryObjects:
        shape = _shape(g.geometry)
        if shape is None:
            continue
        fid = int(g.parentFrame)
        if not (0 <= fid < len(model.frames)) or model.frames[fid].parentJoint != g.parentJoint:
            continue
        link = link_of.get(fid)
        if link is None:
            continue
        placement = model.frames[link].placement.inverse() * g.placement
        out[link] = out.get(link, "") + f"<{tag}>{_origin(placement)}<geometry>{shape}</geometry></{tag}>"
    return out


def _mimic_elements(model: pin.Model, mimic: Mapping[str, Any] | None) -> dict[str, str]:
    """``{joint: '<mimic .../>'}`` from ``mimic={joint: (primary, multiplier, offset)}``, checked."""
    out: dict[str, str] = {}
    for joint, spec in (mimic or {}).items():
        ok = isinstance(spec, tuple | list) and len(spec) == 3 and isinstance(spec[0], str)
        nums = ok and all(isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) for x in spec[1:])
        if not nums:
            raise ModelInputError(
                f"mimic[{joint!r}] = {spec!r}: give (primary joint, multiplier, offset), e.g. "
                f"mimic={{{joint!r}: ('finger_a_joint', -1.0, 0.1)}} (q = multiplier · q_primary + offset)"
            )
        for name in (joint, spec[0]):
            if not model.existJointName(name) or model.getJointId(name) < 2:
                raise ModelInputError(
                    f"mimic: {name!r} is not a joint of the model; its joints: {', '.join(list(model.names)[2:])}"
                )
        out[joint] = f'<mimic joint={quoteattr(spec[0])} multiplier="{_num(spec[1])}" offset="{_num(spec[2])}"/>'
    return out


def model_urdf(
    model: pin.Model,
    visual_model: Any = None,
    collision_model: Any = None,
    mimic: Mapping[str, Any] | None = None,
) -> str:
    """The URDF text of ``model`` (see the module docstring), with ``<mimic>`` elements from
    ``mimic={joint: (primary, multiplier, offset)}``; an
    :class:`~mmdyn.exceptions.ModelInputError` for what mmdyn does not take."""
    _check_root(model)
    mimics = _mimic_elements(model, mimic)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    body = _body_frames(model)
    links: dict[int, str] = {}  # link frame id -> its inertial
    joints: list[str] = []
    for j in range(1, model.njoints):
        links[body[j]] = _inertial(model.inertias[j])
    for fid, f in enumerate(model.frames):  # fixed links: massless (Pinocchio merged their inertia)
        if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.SENSOR) and fid not in links:
            if f.parentJoint > 0:
                links[fid] = ""
    for fid in sorted(links):
        f = model.frames[fid]
        if f.parentJoint == 1 and fid == body[1]:
            continue  # the root link
        if fid == body.get(f.parentJoint):  # a moving joint's own link
            j = f.parentJoint
            jf = int(f.parentFrame)
            kind, axis = _joint_kind(model, data, j)
            parent = _parent_link(model, jf, body)
            origin = model.frames[parent].placement.inverse() * model.jointPlacements[j]
            iq, iv = model.idx_qs[j], model.idx_vs[j]
            lim = [f'effort="{_num(model.effortLimit[iv])}"'] if math.isfinite(model.effortLimit[iv]) else []
            if math.isfinite(model.velocityLimit[iv]):
                lim.append(f'velocity="{_num(model.velocityLimit[iv])}"')
            if kind != "continuous":
                lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
                if math.isfinite(lo) and math.isfinite(hi):
                    lim += [f'lower="{_num(lo)}"', f'upper="{_num(hi)}"']
            dyn = ""
            damping, friction = float(model.damping[iv]), float(model.friction[iv])
            if damping or friction:
                dyn = f'<dynamics damping="{_num(damping)}" friction="{_num(friction)}"/>'
            joints.append(
                f"<joint name={quoteattr(model.names[j])} type={quoteattr(kind)}>{_origin(origin)}"
                f"<parent link={quoteattr(model.frames[parent].name)}/><child link={quoteattr(f.name)}/>"
                f'<axis xyz="{_vec(axis)}"/>'
                + (f"<limit {' '.join(lim)}/>" if lim else "")
                + dyn
                + mimics.get(model.names[j], "")
                + "</joint>"
            )
        else:  # a fixed link: on a fixed joint named by its FIXED_JOINT frame
            prev = model.frames[f.parentFrame]
            # its own fixed joint's frame; not the universe frame (parentFrame 0, FIXED_JOINT too), which a
            # frame added with pin.Frame(name, joint, placement, type) hangs from
            own = prev.type == pin.FrameType.FIXED_JOINT and prev.parentJoint == f.parentJoint
            jname = prev.name if own else f"{f.name}_fixed_joint"
            hang = int(f.parentFrame) if own else fid
            parent = _parent_link(model, hang, body)
            origin = model.frames[parent].placement.inverse() * f.placement
            joints.append(
                f'<joint name={quoteattr(jname)} type="fixed">{_origin(origin)}'
                f"<parent link={quoteattr(model.frames[parent].name)}/><child link={quoteattr(f.name)}/></joint>"
            )
    visual = _shapes(model, visual_model, "visual", {fid: fid for fid in links})
    collision = _shapes(model, collision_model, "collision", {fid: fid for fid in links})
    parts = [f"<robot name={quoteattr(model.name or 'robot')}>"]
    for fid in sorted(links):
        inner = links[fid] + visual.get(fid, "") + collision.get(fid, "")
        parts.append(f"<link name={quoteattr(model.frames[fid].name)}>{inner}</link>")
    parts += joints
    parts.append("</robot>")
    return "\n".join(parts)


def transmission_specs(transmissions: Mapping[str, Mapping[str, float]], desc: Description) -> tuple[ActuatorSpec, ...]:
    """``transmissions`` (``{actuator: {joint: reduction}}``, τ_joint = reduction × τ_actuator) as
    the description's actuator entries, in the order given (τ order)."""
    if not isinstance(transmissions, Mapping):
        raise ModelInputError(
            f"transmissions must map each actuator to the joints it drives with their reductions, e.g. "
            f"{{'arm_1_motor': {{'arm_1_joint': 100.0}}}}, not {transmissions!r}"
        )
    out = []
    for act, drives in transmissions.items():
        if not isinstance(drives, Mapping) or not drives:
            raise ModelInputError(
                f"transmissions[{act!r}] must map joints to reductions, e.g. {{'arm_1_joint': 1.0}}, not {drives!r}"
            )
        for joint, n in drives.items():
            if joint not in desc.joint_types or desc.joint_types[joint] == "fixed":
                movable = [k for k, t in desc.joint_types.items() if t != "fixed"]
                raise ModelInputError(
                    f"transmissions[{act!r}]: {joint!r} is not a moving joint of the model; its joints: "
                    f"{', '.join(movable)}"
                )
            if not isinstance(n, int | float) or isinstance(n, bool) or not math.isfinite(n) or n == 0:
                raise ModelInputError(
                    f"transmissions[{act!r}][{joint!r}] = {n!r}: a reduction is a finite non-zero number"
                )
            out.append(
                ActuatorSpec(
                    name=str(act),
                    joint=joint,
                    reduction=float(n),
                    effort_limit=desc.effort_limits.get(joint),
                    transmission=str(act),
                    kind="simple" if len(drives) == 1 else "coupled (transmissions=)",
                )
            )
    return tuple(out)


def describe_model(
    given: ModelInput,
    *,
    strict_inertia: bool = False,
    allow_nonphysical: Mapping[str, str] | None = None,
    mimic: Mapping[str, Any] | None = None,
) -> Description:
    """The :class:`~mmdyn.description.Description` of a user's Pinocchio model (see the module
    docstring); its ``source`` names the model.  Its inertias are checked as a file's are
    (:func:`mmdyn.description.describe`'s ``strict_inertia`` and ``allow_nonphysical``)."""
    from .robots import _allowances, _checked

    model = given.model
    urdf = model_urdf(model, given.visual_model, given.collision_model, mimic)
    g = np.asarray(model.gravity.linear, dtype=float)
    params = None
    if not np.array_equal(g, _DEFAULT_GRAVITY):
        if np.any(g[:2]) or not g[2] < 0:
            raise ModelInputError(
                f"the model's gravity {g.tolist()} m/s² is not along −z; mmdyn's base moves on a horizontal "
                f"ground: set model.gravity.linear = [0, 0, -g]"
            )
        params = {"gravity": -float(g[2])}
    source = f"<pinocchio model {model.name or 'robot'!r}>"
    desc = parse_description(urdf, source=source, name=model.name or "robot", params=params)
    desc = replace(desc, params=params)
    return _checked(desc, strict_inertia, waivers={}, allow=_allowances(allow_nonphysical))
