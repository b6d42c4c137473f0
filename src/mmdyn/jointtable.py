"""One table of a robot's joints and actuators: :meth:`mmdyn.MobileManipulator.joint_table`.

A robot has three orders: Pinocchio's (``q``, ``v``: the model's joints, depth first), η's
(the base's reduced velocities, then the independent joints in the description's order) and
τ's (the actuators, in the order of the description's ``<transmission>`` elements: TIAGo's
τ runs arm_5, arm_6, arm_7 motors, then arm_1 …).  :func:`joint_table` maps them, row by row:

* every joint (the planar root, each joint of the model, each joint locked before the model
  was built): its type, its ``q`` and ``v`` indices, its η index (or what it follows), the
  τ entries that drive it with their reductions, its status (independent, wheel, mimic,
  closed loop, caster, passive suspension, locked) and its effort limit on the joint side,
  with units (rad or m; N·m or N);
* every actuator: its τ index, the joints it drives (joint torque = reduction × actuator
  torque), its effort limit on the actuator side (min over its joints of limit/|n|) and the
  joints' own limits (joint side).

``mmdyn info`` prints it (:meth:`JointTable.text`); ``mmdyn info --json`` carries it as
``"joint_table"`` (:meth:`JointTable.to_dict`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

__all__ = ["ActuatorRow", "JointRow", "JointTable", "joint_table"]


@dataclass(frozen=True)
class JointRow:
    """One joint: where it sits in q, v, η and τ, what it is, its limit (joint side)."""

    name: str
    #: "planar", "revolute", "continuous", "prismatic" or "locked"
    type: str
    #: indices into q and v (empty for a locked joint)
    q: tuple[int, ...]
    v: tuple[int, ...]
    #: indices into η of the joint's own reduced velocities (empty: it follows η, or is locked)
    eta: tuple[int, ...]
    #: ``(τ index, reduction)`` of each actuator that drives it (τ_joint = Σ reduction × τ; for
    #: the planar root, in the order of its v entries an actuator drives)
    tau: tuple[tuple[int, float], ...]
    #: independent, wheel, mimic of …, closed loop, passive caster, passive suspension, locked at …
    status: str
    #: "rad" or "m" (the joint's position), "m, m, rad" for the planar root
    position_unit: str
    #: "N·m" or "N" (the joint's effort), "N, N, N·m" for the planar root
    effort_unit: str
    #: the joint's effort limit (joint side, ``<limit effort>``), or None
    effort_limit: float | None


@dataclass(frozen=True)
class ActuatorRow:
    """One actuator (one entry of τ): the joints it drives and its limits on both sides."""

    index: int
    name: str
    #: ``(joint, reduction)``: τ_joint = reduction × τ_actuator (``root_joint[i]``: the planar
    #: root's body-frame force F_x, F_y (i = 0, 1) or torque τ_z (i = 2), base='planar')
    drives: tuple[tuple[str, float], ...]
    #: the actuator-side limit (min over its joints of limit/|n|), or None
    effort_limit: float | None
    #: the joints' own limits (joint side), in the order of ``drives`` (None: not given)
    joint_effort_limits: tuple[float | None, ...]
    #: the unit of the actuator's effort (its joints' unit: N·m or N)
    effort_unit: str


@dataclass(frozen=True)
class JointTable:
    """Every joint and every actuator of a robot (see the module docstring)."""

    robot: str
    joints: tuple[JointRow, ...]
    actuators: tuple[ActuatorRow, ...]
    eta_names: tuple[str, ...]

    def joint(self, name: str) -> JointRow:
        """The row of joint ``name`` (:class:`~mmdyn.exceptions.JointNotFoundError` if none)."""
        for row in self.joints:
            if row.name == name:
                return row
        from .exceptions import JointNotFoundError

        raise JointNotFoundError(name, [r.name for r in self.joints], role="joint")

    def actuator(self, name: str) -> ActuatorRow:
        """The row of actuator ``name`` (:class:`~mmdyn.exceptions.JointNotFoundError` if none)."""
        for row in self.actuators:
            if row.name == name:
                return row
        from .exceptions import JointNotFoundError

        raise JointNotFoundError(name, [r.name for r in self.actuators], role="actuator")

    def to_dict(self) -> dict[str, Any]:
        """A JSON-able form (``mmdyn info --json``'s ``"joint_table"``)."""

        def clean(x: Any) -> Any:
            if isinstance(x, float) and not math.isfinite(x):
                return None
            if isinstance(x, list | tuple):
                return [clean(y) for y in x]
            if isinstance(x, dict):
                return {k: clean(v) for k, v in x.items()}
            return x

        return {
            "joints": [clean(asdict(r)) for r in self.joints],
            "actuators": [clean(asdict(r)) for r in self.actuators],
        }

    def text(self) -> str:
        """The table as ``mmdyn info`` prints it (fixed-width columns)."""
        header = ("joint", "type", "q", "v", "eta", "tau (x reduction)", "limit (joint side)", "status")
        rows = [header]
        for r in self.joints:
            eta = ", ".join(f"{k} {self.eta_names[k]}" for k in r.eta) if r.eta else "-"
            tau = ", ".join(f"{k}" + ("" if n == 1.0 else f" (x{n:g})") for k, n in r.tau) or "-"
            lim = f"{r.effort_limit:g} {r.effort_unit}" if r.effort_limit is not None else "-"
            rows.append((r.name, r.type, _span(r.q), _span(r.v), eta, tau, lim, r.status))
        out = ["joints (Pinocchio order; q, v, eta, tau: indices; positions in rad or m by type):"]
        out += _columns(rows)
        rows = [("tau", "actuator", "joint", "reduction", "limit (actuator side)", "limit (joint side)")]
        for a in self.actuators:
            lim = f"{a.effort_limit:g} {a.effort_unit}" if a.effort_limit is not None else "-"
            for i, ((j, n), jl) in enumerate(zip(a.drives, a.joint_effort_limits)):
                unit = a.effort_unit
                first = i == 0
                rows.append(
                    (
                        str(a.index) if first else "",
                        a.name if first else "",
                        j,
                        f"{n:g}",
                        lim if first else "",
                        "-" if jl is None else f"{jl:g} {unit}",
                    )
                )
        out.append("actuators (tau order; joint torque = reduction x actuator torque):")
        out += _columns(rows)
        return "\n".join(out)


def _span(idx: tuple[int, ...]) -> str:
    if not idx:
        return "-"
    return str(idx[0]) if len(idx) == 1 else f"{idx[0]}:{idx[-1] + 1}"


def _columns(rows: list[tuple[str, ...]]) -> list[str]:
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    return ["  " + "  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _kind(robot: Any, j: int) -> tuple[str, str, str]:
    """(type, position unit, effort unit) of model joint ``j``."""
    model = robot.model
    name = model.names[j]
    t = robot.description.joint_types.get(name)
    if t in ("revolute", "continuous", "prismatic"):
        return t, ("m" if t == "prismatic" else "rad"), ("N" if t == "prismatic" else "N·m")
    from .assembly import _rate_unit

    translational = _rate_unit(model, j) == "m/s"
    kind = "continuous" if model.nqs[j] == 2 else "prismatic" if translational else "revolute"
    return kind, ("m" if translational else "rad"), ("N" if translational else "N·m")


def _status(robot: Any, name: str) -> str:
    bm = robot.base_map
    if name in robot.wheel_joints:
        return "wheel (follows the base's η)"
    if name in getattr(bm, "steer_joints", ()):
        return "steering joint (follows the base's η)"
    for c in robot.casters:
        if name in (c.swivel, c.wheel):
            return "passive caster " + ("swivel" if name == c.swivel else "wheel") + " (follows the base)"
    if robot.suspension is not None and name in {e.joint for e in robot.suspension.elements}:
        return "passive suspension (spring-damper, own η entry, no actuator)"
    if name in robot.mimic_joints:
        p, m, off = robot.mimic_joints[name]
        return f"mimic of {p} (q = {m:g} q_{p} + {off:g})"
    if robot.coupling is not None and name in robot.coupling.dependent:
        return "passive, closed loop (follows η)"
    return "independent"


def joint_table(robot: Any) -> JointTable:
    """The :class:`JointTable` of ``robot`` (a :class:`~mmdyn.MobileManipulator`)."""
    model = robot.model
    eta_names = tuple(robot.eta_names)
    root = model.names[1]
    B = np.asarray(robot.B)
    drives = []  # an actuator on the planar root itself (base='planar'): root[0..2] = F_x, F_y, τ_z
    for k, entries in enumerate(robot.actuator_drives):
        if not entries:
            entries = tuple((f"{root}[{i}]", float(B[i, k])) for i in range(model.nvs[1]) if B[i, k])
        drives.append(tuple((j, float(n)) for j, n in entries))
    by_joint: dict[str, list[tuple[int, float]]] = {}
    for k, entries in enumerate(drives):
        for joint, n in entries:
            by_joint.setdefault(joint.split("[")[0], []).append((k, float(n)))
    limits = robot.description.effort_limits
    joint_eta = {n.split("[")[0] for n in eta_names} & set(robot.joint_names)
    base_eta = tuple(k for k, n in enumerate(eta_names) if n.split("[")[0] not in joint_eta)
    rows = [
        JointRow(
            name=model.names[1],
            type="planar",
            q=tuple(range(model.idx_qs[1], model.idx_qs[1] + model.nqs[1])),
            v=tuple(range(model.idx_vs[1], model.idx_vs[1] + model.nvs[1])),
            eta=base_eta,
            tau=tuple(by_joint.get(model.names[1], ())),
            status=f"{robot.base_kind} base: q = [x, y, cos θ, sin θ] (world), v = [v_x, v_y, ω] (body frame)",
            position_unit="m, m, rad",
            effort_unit="N, N, N·m",
            effort_limit=None,
        )
    ]
    for j in range(2, model.njoints):
        name = model.names[j]
        kind, pos_unit, eff_unit = _kind(robot, j)
        own = tuple(k for k, n in enumerate(eta_names) if n.split("[")[0] == name)
        lim = limits.get(name)
        if lim is None:
            lim = float(model.effortLimit[model.idx_vs[j]])
        rows.append(
            JointRow(
                name=name,
                type=kind,
                q=tuple(range(model.idx_qs[j], model.idx_qs[j] + model.nqs[j])),
                v=tuple(range(model.idx_vs[j], model.idx_vs[j] + model.nvs[j])),
                eta=own,
                tau=tuple(by_joint.get(name, ())),
                status=_status(robot, name),
                position_unit=pos_unit,
                effort_unit=eff_unit,
                effort_limit=_finite(lim),
            )
        )
    for name, (value, why) in robot.locked_joints.items():
        rows.append(
            JointRow(
                name=name,
                type="locked",
                q=(),
                v=(),
                eta=(),
                tau=(),
                status=f"locked at {value:g} (m or rad): {why}",
                position_unit="m or rad",
                effort_unit="N or N·m",
                effort_limit=None,
            )
        )
    units = {r.name: r.effort_unit for r in rows}
    units.update({f"{root}[0]": "N", f"{root}[1]": "N", f"{root}[2]": "N·m"})
    acts = []
    for k, name in enumerate(robot.actuator_names):
        entries = drives[k]
        unit = " / ".join(sorted({units.get(j, "N or N·m") for j, _ in entries})) or "N or N·m"
        acts.append(
            ActuatorRow(
                index=k,
                name=name,
                drives=entries,
                effort_limit=_finite(float(np.asarray(robot.effort_limits)[k])),
                joint_effort_limits=tuple(_finite(limits.get(j)) for j, _ in entries),
                effort_unit=unit,
            )
        )
    return JointTable(robot.name, tuple(rows), tuple(acts), eta_names)
