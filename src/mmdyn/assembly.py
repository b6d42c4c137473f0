"""Assembling a robot from its description: the model, the base, the reduction, the actuators.

:class:`Assembly` turns a :class:`~mmdyn.description.Description` and the assembly options
of :class:`mmdyn.LoadOptions` into the parts a :class:`~mmdyn.MobileManipulator` is made of:

1. joints to lock (suspension, casters, ``lock_joints``), then the Pinocchio model
   (:func:`mmdyn.description.build_model`, checked against the description);
2. the end-effector frame;
3. the base: its kind (:mod:`mmdyn.bases`: ``base=``, ``<mmdyn:base>``, else detected from
   the wheels), the wheels' geometry and the base's velocity map; rolling casters;
4. the couplings (``<mimic>``, ``<mmdyn:coupling>``, ``couplings=``) and the independent
   joints, hence the reduction q̇ = S(q) η;
5. the actuators (:mod:`mmdyn.actuation`: ``actuators=``, else the transmissions and
   ``<ros2_control>`` command interfaces, else the wheels and the independent joints) and
   B, the armature and joint friction, the reduced dynamics, the undriven reduced velocities.

The robot is a facade over these parts (its attributes of the same names).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from . import bases
from .description import CouplingSpec, Description, build_model
from .exceptions import BaseDetectionError, JointNotFoundError, MmdynError, SingularInertiaError
from .reduction import (
    JointIdentity,
    LinearCoupling,
    ReducedDynamics,
    Reduction,
    VelocityMap,
    wheel_geometry,
)
from .reduction.casters import Caster, CasteredBase, caster_geometry

__all__ = ["Assembly", "INERTIA_RATIO_FLOOR"]

#: Smallest ratio of D̄'s smallest to largest eigenvalue at the neutral configuration that
#: mmdyn accepts when loading (the built-in and test robots are above 1e-6); below it the
#: reduced inertia is taken as singular: some reduced velocity moves (almost) no inertia.
INERTIA_RATIO_FLOOR = 1e-12


def _kinds_hint() -> str:
    return bases.hint()


def _rate_unit(model: pin.Model, j: int) -> str:
    """ "m/s" for a translational 1-DOF joint, else "rad/s" (from its motion subspace)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    motion = np.asarray(data.joints[j].S).reshape(6, -1)
    return "m/s" if model.nvs[j] == 1 and np.linalg.norm(motion[3:, 0]) < 1e-12 else "rad/s"


def _locks(
    desc: Description, lock_joints: Mapping[str, float] | None, suspension: str, casters: str
) -> dict[str, tuple[float, str]]:
    """``{joint: (position, why)}`` of the joints to make fixed."""
    from .description.passive import find_casters, find_suspension, lock_position

    if suspension not in ("lock", "passive"):
        raise MmdynError(
            f"suspension={suspension!r}: use 'lock' (passive suspension joints fixed at a stated position; choose "
            f"it with lock_joints={{joint: position}}) or 'passive' (kept as unactuated spring–damper joints)"
        )
    if casters not in ("lock", "rolling"):
        raise MmdynError(
            f"casters={casters!r}: use 'rolling' (passive casters follow the base: rolling, no lateral slip) "
            f"or 'lock' (caster joints fixed at angle 0)"
        )
    out: dict[str, tuple[float, str]] = {}
    for n in find_suspension(desc) if suspension == "lock" else ():
        out[n] = (lock_position(desc, n), "passive suspension (suspension='lock')")
    for n in find_casters(desc) if casters == "lock" else ():
        out[n] = (
            lock_position(desc, n),
            "passive caster (casters='lock'): its mass rides on the base; its "
            "swivel/spin inertia and rolling constraint are neglected",
        )
    for n, value in (lock_joints or {}).items():
        if n not in desc.joint_types:
            raise JointNotFoundError(n, desc.joint_order, role="locked joint")
        out[n] = (float(value), "lock_joints=" if n not in out else out[n][1] + ", position from lock_joints=")
    return out


def _straighten_axles(model: pin.Model, wheels: Sequence[Any]) -> None:
    """Turn each wheel joint's placement in ``model`` so that it spins about its exact
    horizontal axle (``wheel.axis``, base frame), where the URDF's rounding tilted it (at most
    :data:`~mmdyn.reduction.wheels.AXLE_TILT_TOLERANCE`): the tree's wheel then rolls as the
    base map says, its contact point without slip (TurtleBot3's ``rpy="-1.57 0 0"``, 8e-4 rad,
    left 2.6e-7 m/s of slip).  The joint's position is kept; its child turns with it (by the
    tilt).  Wheels already horizontal are left as they are."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    base_inv = data.oMi[1].inverse()
    for w in wheels:
        j = model.getJointId(w.joint)
        R_par = (base_inv * data.oMi[model.parents[j]]).rotation
        motion = np.asarray(data.joints[j].S).reshape(6, -1)[3:, 0]
        a = (base_inv * data.oMi[j]).rotation @ motion
        a = a / np.linalg.norm(a)
        h = np.asarray(w.axis, dtype=float)
        k = np.cross(a, h)
        s = float(np.linalg.norm(k))
        if s == 0.0:
            continue
        R_fix = pin.AngleAxis(float(np.arctan2(s, float(a @ h))), k / s).matrix()
        M = model.jointPlacements[j]
        model.jointPlacements[j] = pin.SE3(R_par.T @ R_fix @ R_par @ M.rotation, M.translation)


#: a swivel's trail (m: the horizontal distance from its vertical axis to its wheel's centre)
#: at or below which it is a zero-trail swivel (:func:`_swivel_locks`)
SWIVEL_TRAIL_TOLERANCE = 1e-4


def _swivel_locks(
    desc: Description,
    base: str | bases.BaseKind | None,
    locks: Mapping[str, tuple[float, str]],
    wheel_joints: Sequence[str] | None = None,
) -> dict[str, tuple[float, str]]:
    """``{swivel: (position, why)}``: the zero-trail swivels above driven wheels that no base
    kind claims, to lock.

    A zero-trail swivel is a 1-DOF joint on the base body turning about the vertical, whose
    child is one wheel (a continuous joint with a horizontal axle) with its centre on the
    swivel's axis (trail ≤ :data:`SWIVEL_TRAIL_TOLERANCE`); its wheel is driven (it has an
    actuator, or the description declares none and it is no passive caster wheel).  youBot
    hangs each mecanum wheel so (for Gazebo).  It is locked at
    :func:`~mmdyn.description.passive.lock_position` when the swivel has no actuator (the
    description declares actuators, none for it) and the base kind (``base=``,
    ``<mmdyn:base>``) does not steer, or when ``base=`` names a kind that does not steer (the
    swivel's actuator then drives a fixed joint: ignored).  A steered kind (``'steered'``,
    ``'swerve'``) claims it; a swivel with an actuator (declared, or by default when none is)
    and no kind given is left to the base detection, and so is a wheel ``wheel_joints=``
    does not name.  ``lock_joints=`` wins."""
    from .description.passive import find_casters, lock_position
    from .description.passive import lock_joints as _lock
    from .reduction.steered import steer_mounts

    parents = {desc.joint_parents[n] for n, t in desc.joint_types.items() if t == "continuous"}
    if not any(t != "fixed" and desc.joint_children[n] in parents for n, t in desc.joint_types.items()):
        return {}  # no joint carries a continuous joint: no swivel (and no model to build)
    model = build_model(_lock(desc, {n: v for n, (v, _) in locks.items()}))
    mounts = steer_mounts(model)
    if not mounts:
        return {}
    kind = bases.make(base) if base is not None else None
    if kind is None and desc.base is not None:
        kind = bases.make(desc.base.kind)
    if kind is not None and (not kind.wheeled or kind.wheel_mounts(model)):
        return {}  # a steered kind claims its swivels; a wheel-less base has no wheels under them
    actuated = {a.joint for a in desc.actuators}
    casters = set(find_casters(desc))
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    out: dict[str, tuple[float, str]] = {}
    for j in mounts:
        swivel = model.names[j]
        kids = [k for k in range(j + 1, model.njoints) if model.parents[k] == j and model.nqs[k] == 2]
        if swivel in locks or len(kids) != 1:
            continue
        wheel = model.names[kids[0]]
        trail = float(np.linalg.norm((data.oMi[j].inverse() * data.oMi[kids[0]]).translation[:2]))
        driven = wheel in actuated if actuated else wheel not in casters  # none declared: all but casters
        if trail > SWIVEL_TRAIL_TOLERANCE or not driven:
            continue
        if wheel_joints is not None and wheel not in wheel_joints:
            continue  # not one of the base's wheels (wheel_joints= names them)
        motor = swivel in actuated if actuated else True  # none declared: every joint that moves is driven
        if not motor:
            why = "no actuator, and no base kind steers it"
        elif kind is None:
            continue  # a steer motor, perhaps: base='swerve' / 'steered' would claim it
        else:
            why = f"base={kind.name!r} does not steer" + (
                "; its transmission drives nothing" if swivel in actuated else ""
            )
        out[swivel] = (
            lock_position(desc, swivel),
            f"zero-trail swivel above the driven wheel {wheel!r} (trail {trail:.2g} m; {why}): locked; "
            f"lock_joints={{{swivel!r}: angle}} for another angle, base='swerve' or 'steered' to steer it",
        )
    return out


class Assembly:
    """The parts of a robot assembled from ``description`` (see the module docstring); the
    keyword arguments are :meth:`mmdyn.LoadOptions.assembly_options`."""

    def __init__(
        self,
        description: Description,
        *,
        base: str | bases.BaseKind | None = None,
        wheel_joints: Sequence[str] | None = None,
        wheel_radius: float | Mapping[str, float] | None = None,
        base_velocity: str | None = None,
        couplings: Mapping[str, Mapping[str, float]] | None = None,
        actuators: Sequence[str] | str | None = None,
        roller_angle_deg: float | Mapping[str, float] | None = None,
        icr_offset: float | None = None,
        lock_joints: Mapping[str, float] | None = None,
        suspension: str = "lock",
        casters: str = "rolling",
        ee_frame: str | None = None,
        suspension_stiffness: float | Mapping[str, float] | None = None,
        suspension_damping: float | Mapping[str, float] | None = None,
        armature: bool | float | Mapping[str, float] | None = None,
        joint_damping: bool | None = None,
        joint_friction: bool | None = None,
        allow_underactuated: bool = False,
    ) -> None:
        from .description.passive import lock_joints as _lock
        from .description.passive import mimic_specs

        locks = _locks(description, lock_joints, suspension, casters)
        for n, lock in _swivel_locks(description, base, locks, wheel_joints).items():
            locks.setdefault(n, lock)
        from .description.passive import find_suspension, lock_position

        springs = (
            {}
            if suspension != "passive"
            else {  # suspension='passive': {joint: q_rest}
                n: lock_position(description, n) for n in find_suspension(description) if n not in locks
            }
        )
        if suspension == "lock" and (suspension_stiffness is not None or suspension_damping is not None):
            raise MmdynError("suspension_stiffness/suspension_damping apply to suspension='passive' only")
        #: joints made fixed before building the model: ``{joint: (position, why)}``
        self.locked_joints: dict[str, tuple[float, str]] = locks
        description = _lock(description, {n: v for n, (v, _) in locks.items()})
        self.description = description
        self.name = description.name
        self.model = build_model(description)
        model = self.model
        from .reduction.passive import suspension_springs

        #: passive suspension joints kept as spring–dampers (suspension='passive'), or None
        self.suspension = (
            suspension_springs(model, springs, stiffness=suspension_stiffness, damping=suspension_damping)
            if springs
            else None
        )
        self._through = tuple(model.getJointId(n) for n in springs)  # joints a wheel may hang from
        self.joint_names: tuple[str, ...] = tuple(model.names[j] for j in range(2, model.njoints))
        base_type, wheel_names, how = self._resolve_base(
            base, wheel_joints, velocity_frame=base_velocity, roller_angle_deg=roller_angle_deg, icr_offset=icr_offset
        )
        #: the base kind (:mod:`mmdyn.bases`) with its options, and its name
        self.base_type: bases.BaseKind = base_type
        self.base_kind = kind = base_type.name
        if locks:  # (the CLI's text view prints this line)
            how += "; locked before building the model: " + ", ".join(
                f"{n} at {v:g} ({why.split(' (')[0].split(':')[0]})" for n, (v, why) in locks.items()
            )
        self.base_detection = how
        wheels = wheel_geometry(
            model,
            wheel_names,
            cylinder_radii=description.cylinder_radii,
            child_links=description.joint_children,
            radius=wheel_radius,
            through=self._through,
        )
        _straighten_axles(model, wheels)
        base_map = base_type.velocity_map(wheels, self.description.base, model=model)
        self.base_map = base_map
        #: passive casters following the base (casters='rolling'), see :mod:`mmdyn.reduction.casters`
        self.casters: tuple[Caster, ...] = ()
        if casters == "rolling":
            self.casters = tuple(self._casters())
        #: joints that look like wheels (continuous, horizontal axle on the base body, named
        #: *wheel*) but are not the base's: independent driven joints (warned about)
        self.unused_wheel_like: tuple[str, ...] = tuple(
            n for n in self._wheel_candidates() if "wheel" in n.lower() and n not in wheel_names
        )
        if self.unused_wheel_like and base_type.wheeled:
            from .description.robots import warn_user

            warn_user(
                f"{description.source}: joints {list(self.unused_wheel_like)} look like wheels (continuous, "
                f"horizontal axle on the base body) but the {kind} base uses {list(wheel_names)}; they become "
                f"independent joints driven by their own actuators, with no rolling constraint. If they are wheels, "
                f"name them all (wheel_joints=[...]) with the right kind (base='skid', 'mecanum', ...)"
            )
        self.wheels = tuple(wheels)
        self.wheel_joints = tuple(w.joint for w in wheels)
        from .description.end_effector import choose_end_effector
        from .description.passive import find_casters

        #: the end-effector frame (``ee_frame=``, else the guess of :mod:`mmdyn.description.end_effector`,
        #: which passes over the wheels and casters) and how it was chosen
        self.ee_frame, self.ee_frame_how = choose_end_effector(
            model,
            ee_frame,
            skip_joints={
                *self.wheel_joints,
                *getattr(base_map, "steer_joints", ()),
                *self.unused_wheel_like,
                *(n for c in self.casters for n in (c.swivel, c.wheel)),
                *find_casters(description),
            },
        )

        specs = list(description.couplings)
        #: ``<mimic>`` joints: ``{joint: (primary, multiplier, offset)}``, couplings on the primary
        self.mimic_joints: dict[str, tuple[str, float, float]] = {}
        coupled = {s.joint for s in specs}
        for s in mimic_specs(description):
            if s.joint not in coupled:
                specs.append(s)
                self.mimic_joints[s.joint] = (s.terms[0][0], s.terms[0][1], s.offset)
        for dep, terms in (couplings or {}).items():
            specs.append(CouplingSpec(dep, tuple((j, float(g)) for j, g in terms.items())))
        maps: list[VelocityMap] = [CasteredBase(base_map, self.casters) if self.casters else base_map]
        self.coupling = self._coupling(specs) if specs else None
        if self.coupling is not None:
            maps.append(self.coupling)
        #: steer joints driven by the base map (steered kinds, :mod:`mmdyn.bases.steered`)
        self.steer_joints: tuple[str, ...] = tuple(getattr(base_map, "steer_joints", ()))
        taken: set[str | None] = {*self.wheel_joints, *self.steer_joints}
        taken |= {n for c in self.casters for n in (c.swivel, c.wheel)}
        if self.coupling is not None:
            taken |= set(self.coupling.joints) | set(self.coupling.dependent)
        free = [n for n in self.joint_names if n not in taken]
        self.independent_joints: tuple[str, ...] = tuple(
            n
            for n in (description.joint_order or self.joint_names)
            if n in free or (self.coupling is not None and n in self.coupling.joints)
        )
        if free:
            v_idx, names, units = [], [], []
            for n in free:
                j = model.getJointId(n)
                unit = _rate_unit(model, j)
                for k in range(model.nvs[j]):
                    v_idx.append(model.idx_vs[j] + k)
                    names.append(n if model.nvs[j] == 1 else f"{n}[{k}]")
                    units.append(unit)
            ident = JointIdentity(names, v_idx, units)
            ident.joints = tuple(nm.split("[")[0] for nm in names)
            maps.append(ident)
        self.reduction = Reduction(model.nv, maps, joint_order=description.joint_order or self.joint_names)

        from .actuation import actuator_map, armature_values, undriven_directions
        from .actuation import joint_friction as friction_forces

        moving = [*self.wheel_joints, *self.steer_joints] + [n for n in self.independent_joints if n not in springs]
        amap, ignored = actuator_map(
            model,
            description,
            actuators=actuators,
            base_actuators=base_type.base_actuators,
            default_joints=moving,
            all_joints=moving,
            mimic=self.mimic_joints,
            joint_names=self.joint_names,
        )
        #: transmissions on joints that the URDF makes fixed (erd's PR2: its casters): not actuators
        self.ignored_transmissions: tuple[str, ...] = ignored
        #: the actuators (τ order), the joints each drives with its reduction, how they were chosen
        self.actuator_names: tuple[str, ...] = amap.names
        self.actuator_drives = amap.drives
        self.actuators_how = amap.how
        #: per actuator, on the actuator side: min over its joints of effort_j / |n_j|
        self.effort_limits = amap.effort_limits
        self.B = B = amap.B
        #: reflected rotor inertia on the joints (``model.armature``) and where each came from
        armature_, self.armature_how = armature_values(model, amap.drives, amap.motors, description, armature)
        if np.any(armature_):
            model.armature = armature_
        #: joints' viscous damping and Coulomb friction (<dynamics>), a passive generalized force, or None
        self.joint_friction = friction_forces(
            model,
            [n for n in self.joint_names if n not in springs],
            damping=joint_damping is not False,
            friction=joint_friction is not False,
        )
        passive = self.suspension.joined(self.joint_friction) if self.suspension is not None else self.joint_friction
        self.dynamics = ReducedDynamics(model, self.reduction, B, passive=passive)
        #: whether trackers, controllers and the MPC accept undriven reduced velocities
        self.allow_underactuated = bool(allow_underactuated)
        passive_eta = [k for k, n in enumerate(self.reduction.names) if self.suspension is not None and n in springs]
        q0 = pin.neutral(model)
        self._check_inertia(q0)
        P = self.reduction.S(q0).T @ B
        #: the reduced velocities no actuator moves (names in η's coordinates; passive springs aside)
        self.undriven, self.undriven_basis = undriven_directions(P, self.reduction.names, passive_eta)

    def _check_inertia(self, q0: np.ndarray) -> None:
        """:class:`SingularInertiaError` if D̄(q0) is singular or ill-conditioned (smallest over
        largest eigenvalue below :data:`INERTIA_RATIO_FLOOR`), naming the reduced velocities of
        its (near) null directions and the mass and inertia their joints' subtrees carry."""
        n = len(self.reduction.names)
        if n == 0:
            return
        D = self.dynamics.terms(q0, np.zeros(n), coriolis_matrix=False).D
        w, V = np.linalg.eigh(0.5 * (D + D.T))
        top = float(w[-1])
        if top > 0 and w[0] > INERTIA_RATIO_FLOOR * top:
            return
        null = V[:, w <= INERTIA_RATIO_FLOOR * max(top, 0.0)]
        names = [self.reduction.names[k] for k in range(n) if np.abs(null[k]).max() > 0.1]
        model = self.model
        parts = []
        for name in names:
            joint = name.split("[")[0]
            if not model.existJointName(joint):
                parts.append(name)
                continue
            sub = model.subtrees[model.getJointId(joint)]
            mass = sum(model.inertias[k].mass for k in sub)
            rot = max(float(np.abs(model.inertias[k].inertia).max()) for k in sub)
            parts.append(f"{name} (subtree mass {mass:.3g} kg, largest inertia {rot:.3g} kg·m²)")
        ratio = float(w[0]) / top if top > 0 else 0.0
        raise SingularInertiaError(
            f"{self.description.source}: the reduced inertia D̄ at the neutral configuration is singular "
            f"(smallest/largest eigenvalue {ratio:.3g}, below {INERTIA_RATIO_FLOOR:g}): the bodies moved by "
            f"{', '.join(parts)} carry (almost) no mass and inertia. Give their links an <inertial> with a mass "
            f"and an inertia in the URDF, or make the joints fixed (lock_joints={{joint: position}})"
        )

    def _resolve_base(
        self, base: str | bases.BaseKind | None, wheel_joints: Sequence[str] | None, **options: Any
    ) -> tuple[bases.BaseKind, tuple[str, ...], str]:
        """(kind with its options, wheel joints, how they were found) from ``base=``,
        ``wheel_joints=``, the description's ``<mmdyn:base>`` and, failing those, the model's
        geometry (:func:`mmdyn.bases.detect`)."""
        desc, model = self.description, self.model
        kind = bases.make(base, **options)
        how = []
        if kind is not None:
            how.append(f"kind from base={base!r}")
        if kind is not None and not kind.wheeled:
            if wheel_joints:
                raise BaseDetectionError(
                    f"base={kind.name!r} has no wheels (the planar joint is driven by body-frame forces), but "
                    f"wheel_joints={list(wheel_joints)} was given; drop one of the two"
                )
            return kind, (), "; ".join(how)
        if kind is not None:  # wheels may hang from the kind's mounts (steer joints)
            self._through = tuple(dict.fromkeys((*self._through, *kind.wheel_mounts(model))))
        if wheel_joints is not None:
            names = tuple(wheel_joints)
            how.append("wheels from wheel_joints=")
        elif desc.base is not None:
            names = desc.base.wheels
            if kind is None:
                kind = bases.make(desc.base.kind, **options)
                how.append(f"kind from <mmdyn:base type={desc.base.kind!r}>")
            how.append("wheels from <mmdyn:base wheels=...>")
            assert kind is not None
            self._through = tuple(dict.fromkeys((*self._through, *kind.wheel_mounts(model))))
            if not kind.wheeled:
                return kind, (), "; ".join(how)
        else:
            names = self._find_wheels()
            how.append(f"wheels found: {len(names)} continuous joint(s) with a horizontal axle on the base body")
        for n in names:
            if not model.existJointName(n):
                raise JointNotFoundError(n, self.joint_names, role="wheel joint")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise BaseDetectionError(
                f"wheel joint(s) {', '.join(map(repr, twice))} named more than once in {list(names)}; "
                f"name each wheel joint once (--wheel-joints A B ...)"
            )
        if kind is None:
            words = " ".join([*names, *(desc.joint_children.get(n, "") for n in names)]).lower()
            cls, why = bases.detect(len(names), words, desc.source, names, self._axles(names))
            kind = cls(**{k: v for k, v in options.items() if v is not None})
            how.append(why)
        return kind, names, "; ".join(how)

    def _casters(self) -> list[Caster]:
        """The passive casters' (swivel, wheel) pairs and their geometry."""
        from .description.passive import find_casters

        model = self.model
        names = [n for n in find_casters(self.description) if model.existJointName(n)]
        pairs, paired = [], set()
        for s in names:
            js = model.getJointId(s)
            if model.parents[js] != 1:
                continue
            kids = [w for w in names if model.parents[model.getJointId(w)] == js]
            if len(kids) != 1:
                raise BaseDetectionError(
                    f"caster swivel {s!r} carries {len(kids)} caster joints {kids}; a caster is one swivel on the "
                    f"base and one wheel on it. Lock the casters (casters='lock') or rename the joints"
                )
            pairs.append((s, kids[0]))
            paired |= {s, kids[0]}
        stray = [n for n in names if n not in paired]
        if stray:
            raise BaseDetectionError(
                f"caster joints {stray} are not part of a swivel (on the base body) + wheel pair; lock the casters "
                f"(casters='lock') or lock these joints (lock_joints={{...}})"
            )
        return caster_geometry(
            model, pairs, cylinder_radii=self.description.cylinder_radii, child_links=self.description.joint_children
        )

    def _axles(self, names: Sequence[str]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each joint's (centre, axis) in the base frame at the neutral configuration."""
        model = self.model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        out = []
        for n in names:
            j = model.getJointId(n)
            placement = data.oMi[1].inverse() * data.oMi[j]
            motion = np.asarray(data.joints[j].S).reshape(6, -1)[:, 0]
            out.append((placement.translation.copy(), placement.rotation @ motion[3:]))
        return out

    def _wheel_candidates(self) -> list[str]:
        """Continuous (unbounded) joints on the base body with a horizontal axle (within
        :data:`~mmdyn.reduction.wheels.AXLE_TILT_TOLERANCE`)."""
        return self._wheel_survey()[0]

    def _wheel_survey(self) -> tuple[list[str], dict[str, str]]:
        """(the wheel candidates, ``{joint: why it is not one}`` for the joints that look a little
        like wheels: continuous joints anywhere, joints named *wheel*, revolute joints on the base
        body with a horizontal axle)."""
        from .reduction.wheels import AXLE_TILT_TOLERANCE, axle_tilt

        model = self.model
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        candidates: list[str] = []
        dropped: dict[str, str] = {}
        for j in range(2, model.njoints):
            name = model.names[j]
            pj = model.parents[j]
            on_base = pj == 1 or (pj in self._through and model.parents[pj] == 1)
            continuous = model.nvs[j] == 1 and model.nqs[j] == 2
            motion = np.asarray(data.joints[j].S).reshape(6, -1)[:, 0] if model.nvs[j] == 1 else None
            rotation = motion is not None and np.linalg.norm(motion[3:]) > 0.5
            tilt = None
            if motion is not None and rotation:
                tilt = axle_tilt((data.oMi[1].inverse() * data.oMi[j]).rotation @ motion[3:])
            if continuous and on_base and tilt is not None and tilt <= AXLE_TILT_TOLERANCE:
                candidates.append(name)  # wheels: continuous joints on the base body (or a passive suspension)
                continue
            if not (
                continuous or "wheel" in name.lower() or (on_base and tilt is not None and tilt <= AXLE_TILT_TOLERANCE)
            ):
                continue
            why = []
            if not on_base:
                why.append(f"not on the base body (hangs from {model.names[pj]!r})")
            if not continuous:
                kind = "revolute with limits" if rotation and model.nvs[j] == 1 else model.joints[j].shortname()
                why.append(f"not continuous ({kind})")
            if tilt is None and continuous:
                why.append("not a rotation")
            elif tilt is not None and tilt > AXLE_TILT_TOLERANCE:
                why.append(
                    f"axle tilted {tilt:.3g} rad ({np.degrees(tilt):.3g}°) from horizontal "
                    f"(> {AXLE_TILT_TOLERANCE:g} rad)"
                )
            dropped[name] = ", ".join(why)
        return candidates, dropped

    def _find_wheels(self) -> tuple[str, ...]:
        candidates, dropped = self._wheel_survey()
        named = [n for n in candidates if "wheel" in n.lower()]
        pick = (
            named
            if len(named) in (2, 3)
            else candidates
            if len(candidates) in (2, 3)
            else named
            if len(named) >= 4
            else candidates
            if len(candidates) >= 4
            else None
        )
        if pick is None:
            from .reduction.steered import steer_mounts

            not_wheels = "; ".join(f"{n}: {why}" for n, why in dropped.items()) or "none"
            mounts = [self.model.names[j] for j in steer_mounts(self.model)]
            steer = (
                f" The wheels hang from vertical joints {mounts}: base='swerve' or 'steered' steers them with "
                f"their motors; a kind that does not steer (base='mecanum', 'skid', 'differential', ...) locks "
                f"the zero-trail ones (the wheel on the joint's axis) at 0."
                if mounts
                else ""
            )
            raise BaseDetectionError(
                f"{self.description.source}: cannot find the wheel joints (continuous joints with a "
                f"horizontal axle on the base body: {candidates or 'none'}; joints that are not wheels: "
                f"{not_wheels}).{steer} Pass wheel_joints=[...] and base=KIND (one of {_kinds_hint()}; "
                f"base='planar' for a base without wheels); joints of the model: {', '.join(self.joint_names)}"
            )
        return tuple(
            sorted(
                pick, key=lambda n: self.description.joint_order.index(n) if n in self.description.joint_order else 0
            )
        )

    def _coupling(self, specs: list[CouplingSpec]) -> LinearCoupling:
        model = self.model
        order = list(self.description.joint_order or self.joint_names)
        dependent = [s.joint for s in specs]
        independent: list[str] = []
        for s in specs:
            for j, _ in s.terms:
                if j not in independent:
                    independent.append(j)
        independent.sort(key=lambda n: order.index(n) if n in order else len(order))
        for n in dependent + independent:
            if not model.existJointName(n):
                raise JointNotFoundError(n, self.joint_names, role="coupled joint")
            j = model.getJointId(n)
            if model.nqs[j] != 1 or model.nvs[j] != 1:
                raise MmdynError(
                    f"coupled joint {n!r} is a {model.joints[j].shortname()}; a linear coupling needs "
                    f"joints with one position and one velocity (revolute with limits, or prismatic)"
                )
        clash = set(dependent) & set(independent)
        if clash:
            raise MmdynError(f"joints {sorted(clash)} are both dependent and independent in the couplings")
        G = np.zeros((len(dependent), len(independent)))
        for i, s in enumerate(specs):
            for j, g in s.terms:
                G[i, independent.index(j)] += g
        jid = [model.getJointId(n) for n in independent]
        jdep = [model.getJointId(n) for n in dependent]
        return LinearCoupling(
            independent,
            dependent,
            G,
            [model.idx_vs[j] for j in jid],
            [model.idx_vs[j] for j in jdep],
            offsets=[s.offset for s in specs],
            q_idx_independent=[model.idx_qs[j] for j in jid],
            q_idx_dependent=[model.idx_qs[j] for j in jdep],
        )
