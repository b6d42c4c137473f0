"""What ``mmdyn info`` says about a robot: :func:`robot_info`, a JSON-able summary."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

__all__ = ["robot_info"]

_UNIT = {"prismatic": "N", "revolute": "N·m", "continuous": "N·m"}


def _actuator(robot: Any, k: int) -> dict[str, Any]:
    """One actuator: its name, the joints it drives (reduction n: τ_joint = n τ), its limit."""
    name, lim = robot.actuator_names[k], robot.effort_limits[k]
    drives = getattr(robot, "actuator_drives", None)
    entries = drives[k] if drives is not None else ((name, 1.0),)
    types = robot.description.joint_types
    units = {_UNIT.get(types.get(j, ""), "N·m") for j, _ in entries} or {"N or N·m (planar base)"}
    out: dict[str, Any] = {
        "joint": name,
        "effort_limit": (None if not np.isfinite(lim) else float(lim)),
        "effort_limit_unit": " / ".join(sorted(units)) + " (actuator side: min over its joints of effort/|n|)",
        "drives": [{"joint": j, "reduction": float(n)} for j, n in entries],
    }
    return out


def _actuation(robot: Any) -> dict[str, Any]:
    """How τ enters: where B came from, the undriven reduced velocities, armature, friction."""
    friction = getattr(robot, "joint_friction", None)
    coulomb = friction.coulomb if friction is not None and friction.coulomb is not None else None
    arm = np.asarray(robot.model.armature)
    return {
        "how": getattr(robot, "actuators_how", ""),
        "inputs": "every actuator is a torque/force input, also a ROS 2 joint commanded by velocity or position "
        "(the hardware's inner loops are not modelled)",
        "undriven": list(getattr(robot, "undriven", ())),
        "allow_underactuated": bool(getattr(robot, "allow_underactuated", False)),
        "armature": [
            {"joint": n, "value": float(arm[robot.model.idx_vs[robot.model.getJointId(n)]]), "how": how}
            for n, how in getattr(robot, "armature_how", {}).items()
        ],
        "joint_friction": [
            {
                "joint": e.joint,
                "damping": e.damping,
                "coulomb": float(coulomb[i]) if coulomb is not None else 0.0,
            }
            for i, e in enumerate(friction.elements if friction is not None else ())
        ],
        "unsupported_transmissions": [
            {"transmission": t, "type": ty, "reason": "nonlinear, not modelled: its joints are undriven"}
            for t, ty in getattr(robot.description, "unsupported_transmissions", ())
        ],
    }


def robot_info(robot: Any) -> dict[str, Any]:
    """A JSON-able summary of ``robot`` (a :class:`~mmdyn.MobileManipulator`; this module sits
    below it and reads only its attributes): sizes, joints and their roles, the base, η, the
    actuators and their limits, mass."""
    model = robot.model
    roles = {}
    bm = robot.base_map
    cast_roles = {}
    for c in robot.casters:
        geo = f"trail d = {c.offset:.4g} m, radius r = {c.radius:.4g} m"
        cast_roles[c.swivel] = f"passive caster swivel ({geo}; follows the base: rolling, no lateral slip)"
        cast_roles[c.wheel] = f"passive caster wheel ({geo}; follows the base: rolling, no lateral slip)"
    for n in robot.joint_names:
        if n in robot.wheel_joints or n in getattr(bm, "steer_joints", ()):
            roles[n] = robot.base_type.wheel_role(bm, n)
        elif n in cast_roles:
            roles[n] = cast_roles[n]
        elif robot.suspension is not None and n in {e.joint for e in robot.suspension.elements}:
            roles[n] = "passive suspension, kept passive: unactuated η entry with a spring–damper"
        elif n in robot.mimic_joints:
            p, m, off = robot.mimic_joints[n]
            roles[n] = f"mimic of {p!r}: q = {m:g}·q_{p} + {off:g} (follows η)"
        elif robot.coupling is not None and n in robot.coupling.dependent:
            roles[n] = "passive, closed loop (follows η)"
        else:
            roles[n] = "independent"
    joints = []
    for n in robot.joint_names:
        j = model.getJointId(n)
        joints.append(
            {
                "name": n,
                "type": model.joints[j].shortname(),
                "nq": int(model.nqs[j]),
                "nv": int(model.nvs[j]),
                "role": roles[n],
            }
        )
    base: dict[str, Any] = {
        "kind": robot.base_kind,
        "found": robot.base_detection,
        "wheels": [
            {
                "joint": w.joint,
                "radius_m": w.radius,
                "position_m": np.round(w.position, 9).tolist(),
                "axis": np.round(w.axis, 9).tolist(),
            }
            for w in robot.wheels
        ],
    }
    base.update(robot.base_type.describe(bm))
    return {
        "name": robot.name,
        "source": robot.description.source,
        "nq": model.nq,
        "nv": model.nv,
        "n_eta": robot.n_eta,
        "nu": robot.nu,
        "root_joint": "planar: q = [x, y, cos θ, sin θ] (world), v = [v_x, v_y, ω] (body frame)",
        "base": base,
        "joints": joints,
        "eta": [{"name": n, "unit": u} for n, u in zip(robot.eta_names, robot.eta_units)],
        "independent_coordinates": ["x", "y", "theta", *robot.independent_joints],
        "dependent_joints": list(robot.dependent_joints),
        "actuators": [_actuator(robot, k) for k in range(len(robot.actuator_names))],
        "actuation": _actuation(robot),
        "end_effector": {"frame": robot.ee_frame, "how": robot.ee_frame_how},
        "frames": [f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)],
        "unused_wheel_like_joints": list(robot.unused_wheel_like),
        "ignored_transmissions": [
            {"joint": n, "reason": "the URDF makes this joint fixed: its transmission drives nothing"}
            for n in robot.ignored_transmissions
        ],
        "casters": [
            {
                "swivel": c.swivel,
                "wheel": c.wheel,
                "swivel_position_m": np.round(c.position, 9).tolist(),
                "trail_m": np.round(c.trail, 9).tolist(),
                "radius_m": c.radius,
            }
            for c in robot.casters
        ],
        "locked_joints": [{"joint": n, "position": v, "reason": why} for n, (v, why) in robot.locked_joints.items()],
        "passive_joints": [
            {
                "joint": e.joint,
                "stiffness": e.stiffness,
                "damping": e.damping,
                "rest": e.rest,
                "preload": e.preload,
                "how": e.how,
            }
            for e in (robot.suspension.elements if robot.suspension else ())
        ],
        "mimic_joints": [
            {"joint": n, "primary": p, "multiplier": m, "offset": c} for n, (p, m, c) in robot.mimic_joints.items()
        ],
        "total_mass_kg": robot.total_mass,
        "joint_table": robot.joint_table().to_dict(),
        "waived_inertia_checks": [
            {"link": v.link, "condition": v.condition, "detail": v.detail} for v in robot.description.waived
        ],
    }
