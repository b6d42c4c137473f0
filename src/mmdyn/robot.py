"""A wheeled mobile manipulator: description + Pinocchio model + reduction, in one object.

Entry point::

    import mmdyn
    robot = mmdyn.load("diff")                 # or "omni", "tiago", "tiago_pro", or a URDF/xacro path
    q, eta = robot.neutral(), robot.zero_velocity()
    red = robot.reduced(q, eta)                # D̄, C̄, C̄η, Ḡ, P, S, Ṡη  (reduced coordinates η)
    full = robot.full(q, robot.S(q) @ eta)     # M, C, G, nle of the full Pinocchio tree
    etadot = robot.eta_dot(q, eta, tau)        # forward dynamics in η

Coordinates (see :mod:`mmdyn.conventions`):

* ``q``: Pinocchio configuration (``robot.nq``): planar base ``[x, y, cos θ, sin θ]`` in the
  world frame, then every joint (continuous wheels as ``[cos φ, sin φ]``).
* ``v``: Pinocchio velocity (``robot.nv``): body-frame base twist ``[v_x, v_y, ω]``, then
  joint rates.
* ``η``: reduced velocities (``robot.n_eta``), named by ``robot.eta_names``: the base's
  (``[v, ω]`` for a differential or skid-steered base; ``[ẋ, ẏ, θ̇]`` world-frame for an
  omni, mecanum, Swedish or planar base by default) followed by the independent joints'
  rates.  Base kinds: :data:`BASE_KINDS` and ``docs/base-kinds.md``.
* ``τ``: actuator torques (``robot.nu``), named by ``robot.actuator_names``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from . import bases
from .assembly import Assembly
from .description import Description, describe
from .description.robots import builtin_defaults
from .dynamics import FullTerms, check_configuration, full_terms
from .dynamics.threads import PerThread
from .exceptions import DimensionError, JointNotFoundError, NumericOverflowError
from .fast import Compiled, all_finite
from .options import LoadOptions
from .reduction import (
    ReducedTerms,
)

__all__ = ["BASE_KINDS", "MobileManipulator", "load"]


#: the base kinds (``base=`` / ``--base``), with what each needs (:mod:`mmdyn.bases`' registry)
BASE_KINDS = bases.summaries()


def _kinds_hint() -> str:
    return bases.hint()


def load(
    robot: str | Path | pin.Model | pin.RobotWrapper = "diff", options: LoadOptions | None = None, /, **overrides: Any
) -> MobileManipulator:
    """Load a mobile manipulator.

    The options are one object, :class:`mmdyn.LoadOptions` (``options``); keyword arguments
    override its fields: ``mmdyn.load("tiago", casters="lock")`` is
    ``mmdyn.load("tiago", LoadOptions(casters="lock"))``.  An unknown keyword is an
    :class:`~mmdyn.exceptions.InvalidArgumentError` naming the options.

    Args:
        robot: a built-in name (``mmdyn.known_robots()``: diff, omni, tiago, tiago_pro,
            tiago_dual ...) or the path of a ``.urdf`` or ``.xacro`` file.  A built-in may
            carry load options of its own (:func:`mmdyn.description.robots.builtin_defaults`:
            ``tiago_pro`` loads with ``base="mecanum"``); they fill only the arguments
            below left at ``None``, so ``mmdyn.load("tiago_pro", base="mecanum_o")`` is the
            O arrangement.  Or a ``pinocchio.RobotWrapper`` or ``pinocchio.Model`` the user
            built with a planar root joint
            (``RobotWrapper.BuildFromURDF(path, package_dirs, pin.JointModelPlanar())``):
            what a bare model lacks comes from the options below (``base``,
            ``wheel_joints``, ``wheel_radius``, ``couplings``, ``actuators`` or
            ``transmissions``, ``ee_frame``); see :mod:`mmdyn.description.frommodel` and
            ``docs/pinocchio.md``.
        params: built-in diff/omni only: a parameter file, or nested overrides such as
            ``{"wheels": {"spin_inertia": 1e-3}}``.
        base: the base kind (:data:`BASE_KINDS`, :mod:`mmdyn.bases`), by name or as an instance
            with its options (``base=mmdyn.bases.Skid(icr_offset=0.1)``; its options win over
            the keywords below): ``"differential"`` (``"diff"``), ``"skid"``,
            ``"omni"``, ``"mecanum"`` (X arrangement; ``"mecanum_o"``), ``"swedish"`` (with
            ``roller_angle_deg``) or ``"planar"``; found from the description if omitted
            (``<mmdyn:base type=...>``; else 2 wheels: differential, 3: omni; 4 or more:
            only if the wheel joints' or links' names say "mecanum"/"omni", else an error).
        wheel_joints: the wheel joint names; found if omitted (``<mmdyn:base>``, else the
            continuous joints with a horizontal axle on the base body, preferring those
            named ``*wheel*``).
        wheel_radius: metres (one number, or per joint); read from the URDF if omitted.
        base_velocity: holonomic bases (omni, mecanum, swedish, planar): ``"world"``
            (default, η_b = [ẋ, ẏ, θ̇]) or ``"body"`` (η_b = [v_x, v_y, ω]).
        roller_angle_deg: Swedish wheels' roller angle γ in degrees (one number, or per
            joint), see :class:`~mmdyn.reduction.wheels.SwedishDrive`; needed for
            ``base="swedish"``; for mecanum bases checked against the X/O arrangement.
        icr_offset: skid-steered bases: the instantaneous centre of rotation's offset x_ICR
            (m, forward of the wheels' centroid; default 0), see
            :class:`~mmdyn.reduction.wheels.SkidSteer`.
        couplings: extra closed-loop couplings ``{dependent: {independent: gain}}``.
        actuators: actuated joint names (1:1), in τ order, or ``"all"`` (every joint that
            moves); default: the description's transmissions and ``<ros2_control>``
            command interfaces (:mod:`mmdyn.actuation`), else the wheels and every
            independent joint.
        armature: reflected rotor inertia on the joints (``model.armature``): None/True —
            the transmissions' ``n² J`` where they state ``J``; False — none; a number
            (kg·m² or kg) for every actuated joint, or ``{joint: value}``.
        joint_damping, joint_friction: apply the joints' ``<dynamics damping>`` (viscous,
            ``−d q̇``) and ``<dynamics friction>`` (Coulomb, ``−f tanh(q̇/0.01)``) as passive
            generalized forces (numpy path); None: on for a user's description, off for the
            built-in robots (which keep their published numbers); False: off.
        allow_underactuated: let trackers, controllers and the MPC take a robot with
            reduced velocities no actuator moves (``robot.undriven``; otherwise
            :class:`~mmdyn.exceptions.UnderactuatedError`).
        strict_inertia: see :func:`mmdyn.description.describe`.
        trusted: run a ``.xacro`` from outside mmdyn's own ``urdf/`` as the program it is
            (full Python, environment, any file).  By default such a file is expanded
            under restricted rules in a bounded child process (no Python builtins, no
            ``$(env)``, no file outside its folder tree, 20 s / 1 GB); only pass True for
            files you trust.
        allow_nonphysical: ``{link: reason}``: load these links although their mass or
            inertia is not physical (negative mass, not positive semi-definite, triangle
            inequality); never a NaN or infinite value.
        package_dirs: folders in which to find ``package://`` meshes (for viewing).
        lock_joints: ``{joint: position}`` (m or rad): make these joints fixed at that
            position (see :mod:`mmdyn.description.passive`); also overrides the lock
            position of a suspension or caster joint.
        suspension: ``"lock"`` (default): passive suspension joints (prismatic/revolute, no
            transmission, carrying a wheel; erd's tiago_dual) are fixed at their zero
            (clipped into the limits), so the wheels hang from the base through fixed
            joints.  ``"passive"``: vertical prismatic suspension joints stay joints of the
            model, each an unactuated reduced coordinate (η entry = its rate, no actuator)
            with the spring–damper force ``f = −k (q − q_rest) − d q̇ + f_preload``
            (:mod:`mmdyn.reduction.passive`: q_rest the lock position, f_preload the weight
            it carries so the robot at rest sits at q_rest; the ground's vertical contact
            is not modelled; the compiled path does not apply).
        suspension_stiffness: ``suspension="passive"``: k in N/m (one value, or
            ``{joint: k}``); default: the carried weight deflects the spring by 1 mm.
        suspension_damping: ``suspension="passive"``: d in N·s/m (one value, or
            ``{joint: d}``); default: the URDF's ``<dynamics damping>``, else damping ratio 0.7.
        casters: passive caster joints (continuous, named ``*caster*``/``*castor*``, no
            transmission: a swivel on the base and its wheel).  ``"rolling"`` (default):
            they follow the base through the caster wheel's rolling and no-lateral-slip
            constraints (:mod:`mmdyn.reduction.casters`; configuration, not reduced
            velocities; their inertia counted; the compiled path does not apply);
            ``"lock"``: fixed at angle 0 (their mass rides on the base, their swivel/spin
            inertia and rolling constraint are neglected).
        ee_frame: the end-effector frame's name (traces, figures, IK): any frame of the
            model; default a documented guess (``end_effector``, else a frame named like
            a TCP/grasp/ee/tool/gripper/flange/hand, else the last frame of the longest
            chain; :mod:`mmdyn.description.end_effector`).  ``robot.ee_frame`` holds it and
            ``robot.ee_frame_how`` how it was chosen; an unknown name raises
            :class:`~mmdyn.exceptions.FrameNotFoundError` with close candidates.
        visual_model, collision_model: with a ``pinocchio.Model``: its geometry models
            (a ``RobotWrapper``'s own are used if omitted); they give ``robot.wrapper`` its
            geometry and the wheels' radii (cylinders).
        transmissions: ``{actuator: {joint: reduction}}`` in τ order (joint torque =
            reduction × actuator torque): the actuators of a model given to ``load`` (which
            has none), or in place of a description's transmissions.
        joint_order: the joints in the order η (and the default τ) lists them: by default a
            file's document order, a Pinocchio model's joint order; give a file's order
            (``[j.get("name") for j in ElementTree.parse(path).getroot().findall("joint")]``) to load a
            model with the η of ``mmdyn.load(path)``.  Every moving joint once (fixed ones
            may be listed).
        mimic: with a Pinocchio model: its ``<mimic>`` joints (``RobotWrapper.BuildFromURDF``
            reads them as plain joints), ``{joint: (primary, multiplier, offset)}`` with
            ``q = multiplier · q_primary + offset`` — the form of ``robot.mimic_joints``.
    """
    opts = (options or LoadOptions()).replace(**overrides)
    from .description.frommodel import model_input

    given = model_input(robot, opts.visual_model, opts.collision_model)
    if given is not None:
        desc = _describe_model(given, opts)
        arm = np.asarray(given.model.armature, dtype=float)
        if opts.armature is None and np.any(arm):  # the user's model.armature, joint by joint
            m = given.model
            opts = opts.replace(armature={m.names[j]: float(arm[m.idx_vs[j]]) for j in range(2, m.njoints)})
    else:
        if opts.mimic is not None:
            from .exceptions import ModelInputError

            raise ModelInputError(
                "mimic= goes with a Pinocchio model given to mmdyn.load; a file's <mimic> elements apply as written"
            )
        opts = opts.with_defaults(builtin_defaults(robot))  # type: ignore[arg-type]  # the built-in's own options
        desc = describe(robot, **opts.description_options())  # type: ignore[arg-type]
    from dataclasses import replace

    if opts.joint_order is not None:
        desc = replace(desc, joint_order=_joint_order(opts.joint_order, desc))
    if opts.transmissions is not None:
        from .description.frommodel import transmission_specs

        desc = replace(desc, actuators=transmission_specs(opts.transmissions, desc))
    out = MobileManipulator(desc, **opts.assembly_options())
    out._given = given
    return out


def _joint_order(order: Sequence[str], desc: Description) -> tuple[str, ...]:
    """``joint_order=`` checked against the description: every moving joint once."""
    from .exceptions import InvalidArgumentError

    if isinstance(order, str) or not all(isinstance(n, str) for n in order):
        raise InvalidArgumentError(f"joint_order must be a list of joint names, not {order!r}")
    moving = [n for n in desc.joint_order if desc.joint_types.get(n) != "fixed"]
    unknown = [n for n in order if n not in desc.joint_types]
    if unknown:
        raise JointNotFoundError(unknown[0], moving, role="joint in joint_order")
    missing = [n for n in moving if n not in order]
    twice = sorted({n for n in order if list(order).count(n) > 1})
    if missing or twice:
        raise InvalidArgumentError(
            "joint_order must list every moving joint once: "
            + (f"missing {missing}" if missing else f"listed twice {twice}")
        )
    return tuple(order)


def _describe_model(given: Any, opts: LoadOptions) -> Description:
    """The description of a user's Pinocchio model, inertias checked as a file's are."""
    from .description.frommodel import describe_model
    from .exceptions import ModelInputError

    for name in ("params", "xacro_args", "xacro_env", "stub_packages", "package_dirs"):
        if getattr(opts, name) is not None:
            raise ModelInputError(
                f"{name}= applies to a robot loaded from a name or a file; a Pinocchio model given to mmdyn.load "
                f"is already built (drop {name}=)"
            )
    return describe_model(
        given, strict_inertia=bool(opts.strict_inertia), allow_nonphysical=opts.allow_nonphysical, mimic=opts.mimic
    )


class MobileManipulator:
    """Pinocchio model of a wheeled mobile manipulator with its reduced dynamics.

    Thread-safe: one robot may be called from many threads at once (each thread has its own
    Pinocchio ``Data``, work buffers and memoised evaluation), with the serial answers, bit
    for bit (``tests/test_threads.py``).  Threads do not make the calls faster (they hold the
    GIL): use processes for parallel work.
    """

    #: the Pinocchio model (and geometry) the robot was loaded from (``mmdyn.load(model)``), or None
    _given: Any = None

    def __init__(self, description: Description, **options: Any) -> None:
        """A robot assembled from ``description``; ``options`` are the assembly options of
        :class:`mmdyn.LoadOptions` (:class:`mmdyn.assembly.Assembly` checks them; usually
        through :func:`mmdyn.load`)."""
        asm = Assembly(description, **options)
        #: how the robot was assembled (:class:`mmdyn.assembly.Assembly`, where each part is
        #: documented); the parts are the robot's attributes
        self.assembly = asm
        self.locked_joints = asm.locked_joints
        self.description = asm.description
        self.name = asm.name
        self.model = asm.model
        self.suspension = asm.suspension
        self.joint_names = asm.joint_names
        self.ee_frame = asm.ee_frame
        self.ee_frame_how = asm.ee_frame_how
        self.base_type = asm.base_type
        self.base_kind = asm.base_kind
        self.base_detection = asm.base_detection
        self.base_map = asm.base_map
        self.casters = asm.casters
        self.unused_wheel_like = asm.unused_wheel_like
        self.wheels = asm.wheels
        self.wheel_joints = asm.wheel_joints
        self.mimic_joints = asm.mimic_joints
        self.coupling = asm.coupling
        self.independent_joints = asm.independent_joints
        self.reduction = asm.reduction
        self.ignored_transmissions = asm.ignored_transmissions
        self.actuator_names = asm.actuator_names
        self.effort_limits = asm.effort_limits
        self.B = asm.B
        self.actuator_drives = asm.actuator_drives
        self.actuators_how = asm.actuators_how
        self.armature_how = asm.armature_how
        self.joint_friction = asm.joint_friction
        self.undriven = asm.undriven
        self.undriven_basis = asm.undriven_basis
        self.allow_underactuated = asm.allow_underactuated
        self.dynamics = asm.dynamics
        self._data = PerThread(self.model.createData)  # each thread's Pinocchio Data (the property data)

    @property
    def data(self) -> pin.Data:
        """This thread's Pinocchio ``Data`` of :attr:`model` (one per thread, built at its first
        use there: the robot's calls are thread-safe)."""
        return self._data.value

    # ------------------------------------------------------------------ Pinocchio interoperability
    @property
    def q0(self) -> np.ndarray:
        """The neutral configuration (:meth:`neutral`), as ``pinocchio.RobotWrapper.q0`` names it."""
        return self.neutral()

    @property
    def wrapper(self) -> pin.RobotWrapper:
        """A ``pinocchio.RobotWrapper`` of this robot: :attr:`model` (the same object) with its
        visual and collision models and ``q0`` = :meth:`neutral`.

        Built once, at first use.  From a description, the geometry comes from the same URDF,
        its meshes resolved through the robot's package index (its own package or folder and
        its ``package_dirs``; :mod:`mmdyn.description.packages`): a mesh outside them is a
        :class:`~mmdyn.description.packages.FileOutsideRobotError` before any file is read,
        a missing one a :class:`~mmdyn.exceptions.MeshNotFoundError`.  From a Pinocchio model
        (``mmdyn.load(model)``), the user's geometry models, re-attached to :attr:`model`'s
        joints and frames by name (none are read again)."""
        cached = self.__dict__.get("_wrapper")
        if cached is None:
            from .description.model import checked_geometry, reattached_geometry

            if self._given is not None:
                visual = reattached_geometry(self._given.visual_model, self._given.model, self.model)
                collision = reattached_geometry(self._given.collision_model, self._given.model, self.model)
            else:
                visual = checked_geometry(self.description, self.model, "visual")
                collision = checked_geometry(self.description, self.model, "collision")
            cached = pin.RobotWrapper(self.model, collision, visual)
            cached.q0 = self.neutral()
            self.__dict__["_wrapper"] = cached
        return cached

    # ------------------------------------------------------------------ sizes & names
    @property
    def nq(self) -> int:
        """Size of the Pinocchio configuration q."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of the Pinocchio (tree) velocity v."""
        return self.model.nv

    @property
    def n_eta(self) -> int:
        """Number of reduced velocities (the dimension of η)."""
        return self.reduction.n_eta

    @property
    def nu(self) -> int:
        """Number of actuators (the dimension of τ)."""
        return self.B.shape[1]

    @property
    def eta_names(self) -> tuple[str, ...]:
        """The names of the reduced velocities η, in order."""
        return self.reduction.names

    @property
    def eta_units(self) -> tuple[str, ...]:
        """The units of the reduced velocities η (m/s, rad/s, …), in order."""
        return self.reduction.units

    @property
    def dependent_joints(self) -> tuple[str, ...]:
        """Joints whose motion follows from η: wheels and closed-loop passive joints."""
        dep = self.coupling.dependent if self.coupling is not None else ()
        cast = tuple(n for c in self.casters for n in (c.swivel, c.wheel))
        return self.wheel_joints + cast + tuple(dep)

    @property
    def total_mass(self) -> float:
        """Sum of all body masses (kg)."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    # ------------------------------------------------------------------ configurations
    def neutral(self) -> np.ndarray:
        """Base at the world origin facing +x, every joint at zero (loops closed)."""
        q = pin.neutral(self.model)
        return self.close(q if self.suspension is None else self.suspension.set_rest(q))  # suspension at rest

    def zero_velocity(self) -> np.ndarray:
        """η = 0."""
        return np.zeros(self.n_eta)

    def close(self, q: np.ndarray) -> np.ndarray:
        """``q`` with closed-loop passive joints set from the independent ones and, on a steered
        base, the steering angles coordinated (:meth:`mmdyn.reduction.steered.SteeredBase.close`) (a copy)."""
        q = np.array(q, dtype=float)
        q = self.coupling.close(q) if self.coupling is not None else q
        close = getattr(self.base_map, "close", None)  # steered bases: the steering angles coordinated
        return close(q) if close is not None else q

    def configuration(
        self,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        joints: Mapping[str, float] | Sequence[float] | None = None,
    ) -> np.ndarray:
        """Pinocchio ``q`` from the base pose (m, m, rad; world frame) and joint positions.

        ``joints``: a mapping name → position, or a sequence in the order of
        ``robot.independent_joints``.  Wheels start at angle 0; closed loops are closed.
        With ``suspension="passive"`` each passive suspension joint not given in ``joints``
        starts at its spring's rest position q_rest (``robot.suspension.rest``), where the
        preload holds the robot at rest; other joints not given start at 0.
        """
        model = self.model
        q = pin.neutral(model)
        if self.suspension is not None:
            self.suspension.set_rest(q)  # springs in equilibrium unless ``joints`` says otherwise
        q[0:4] = [x, y, np.cos(theta), np.sin(theta)]
        if joints is not None:
            if not isinstance(joints, Mapping):
                vals = np.asarray(joints, dtype=float).ravel()
                if vals.shape != (len(self.independent_joints),):
                    raise DimensionError(
                        f"joints: give {len(self.independent_joints)} values for "
                        f"{list(self.independent_joints)}, got {vals.shape[0]}"
                    )
                joints = dict(zip(self.independent_joints, vals))
            for name, value in joints.items():
                if name not in self.independent_joints:
                    raise JointNotFoundError(name, self.independent_joints, role="independent joint")
                j = model.getJointId(name)
                if model.nqs[j] == 2:  # continuous
                    q[model.idx_qs[j] : model.idx_qs[j] + 2] = [np.cos(value), np.sin(value)]
                else:
                    q[model.idx_qs[j]] = value
        return self.close(q)

    def coordinates(self, q: np.ndarray, *, check: bool = True) -> np.ndarray:
        """Minimal coordinates ``[x, y, θ, independent joints...]`` (the papers' q).

        ``check=False`` skips the input checks (for hot loops that build q themselves).
        """
        if check:
            q = check_configuration(self.model, q)
        idx, cont = self._coord_idx
        out = q[idx]
        out[2] = np.arctan2(q[3], q[2])
        if cont.size:
            out[cont] = np.arctan2(q[idx[cont] + 1], q[idx[cont]])
        return out

    @property
    def _coord_idx(self) -> tuple[np.ndarray, np.ndarray]:
        cached = self.__dict__.get("_coord_idx_cache")
        if cached is None:
            idx, cont = [0, 1, 2], []
            for k, name in enumerate(self.independent_joints, start=3):
                j = self.model.getJointId(name)
                idx.append(self.model.idx_qs[j])
                if self.model.nqs[j] == 2:
                    cont.append(k)
            cached = self.__dict__["_coord_idx_cache"] = (np.array(idx, dtype=int), np.array(cont, dtype=int))
        return cached

    def random_state(self, rng: np.random.Generator, *, velocity_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """A random ``(q, η)``: base pose anywhere in ±5 m, joints in ±π, η ~ N(0, scale²)."""
        model = self.model
        q = pin.neutral(model)
        x, y, th = rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-np.pi, np.pi)
        q[0:4] = [x, y, np.cos(th), np.sin(th)]
        for j in range(2, model.njoints):
            i = model.idx_qs[j]
            if model.nqs[j] == 2:
                a = rng.uniform(-np.pi, np.pi)
                q[i : i + 2] = [np.cos(a), np.sin(a)]
            elif model.nqs[j] == 1:
                lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
                q[i] = rng.uniform(max(lo, -np.pi), min(hi, np.pi))
            else:
                q[i : i + model.nqs[j]] = pin.randomConfiguration(model)[i : i + model.nqs[j]]
        return self.close(q), velocity_scale * rng.standard_normal(self.n_eta)

    def integrate(self, q: np.ndarray, v: np.ndarray, dt: float = 1.0) -> np.ndarray:
        """``q ⊕ v·dt`` on the configuration manifold (``pinocchio.integrate``)."""
        return pin.integrate(self.model, q, np.asarray(v, dtype=float) * dt)

    # ------------------------------------------------------------------ kinematics
    def S(self, q: np.ndarray) -> np.ndarray:
        """S(q): v = S(q) η, shape (nv, n_eta)."""
        return self.reduction.S(check_configuration(self.model, q))

    def Sdot(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Ṡ(q, η), shape (nv, n_eta)."""
        q, eta = self.dynamics._check(q, eta)
        return self.reduction.Sdot(q, eta)

    def Sdot_eta(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Ṡ(q, η) η, shape (nv,)."""
        q, eta = self.dynamics._check(q, eta)
        return self.reduction.Sdot_eta(q, eta)

    def A(self, q: np.ndarray) -> np.ndarray:
        """Constraint matrix A(q) with A v = 0 for admissible v (A S = 0)."""
        return self.reduction.A(check_configuration(self.model, q))

    def v(self, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Tree velocity v = S(q) η."""
        return self.dynamics.v(q, eta)

    def frame_id(self, frame: str) -> int:
        """Pinocchio frame id of a URDF link or joint name."""
        if not self.model.existFrame(frame):
            names = [f.name for f in self.model.frames]
            raise JointNotFoundError(frame, names, role="frame")
        return self.model.getFrameId(frame)

    def frame_placement(self, q: np.ndarray, frame: str) -> pin.SE3:
        """World placement of a frame (a URDF link or joint name) at ``q``."""
        fid = self.frame_id(frame)
        q = check_configuration(self.model, q)
        data = self.data  # (this thread's)
        pin.framesForwardKinematics(self.model, data, q)
        return pin.SE3(data.oMf[fid])

    # ------------------------------------------------------------------ dynamics
    def full(self, q: np.ndarray, v: np.ndarray) -> FullTerms:
        """M, C, G, nle of the full tree at ``(q, v)`` (v: Pinocchio velocity, nv)."""
        return full_terms(self.model, self.data, q, v)

    def reduced(self, q: np.ndarray, eta: np.ndarray, *, coriolis_matrix: bool = True) -> ReducedTerms:
        """D̄, C̄, C̄η, Ḡ, P, S, Ṡη at ``(q, η)``.

        Raises :class:`~mmdyn.exceptions.NumericOverflowError` naming the η entry if the
        velocity terms C̄η (quadratic in η) overflow to inf/NaN from a finite, huge η.
        """
        fast = self.dynamics.fast
        if fast is not None and not coriolis_matrix:  # one compiled check (inputs, and a finite C̄η)
            out = fast.checked_reduced(q, eta)
            if out is not None:  # built as our ReducedTerms (``compile``'s ``terms_type``)
                return out  # type: ignore[return-value]
        terms = self.dynamics.terms(q, eta, coriolis_matrix=coriolis_matrix)
        if not (all_finite(terms.Ceta) and (terms.C is None or all_finite(terms.C))):
            from .overflow import largest

            k, name, value = largest(np.asarray(eta, dtype=float), self.eta_names)
            raise NumericOverflowError(
                f"reduced: the reduced velocity {name} = {value:.4g} {self.eta_units[k]} is too large — the "
                f"velocity terms C̄η (quadratic in η) leave the floating-point range (|x| ≤ 1.8e308); a physical "
                f"robot's reduced velocities are below about 1e3: check the state",
                quantity="eta",
                name=name,
                value=value,
            )
        return terms

    @property
    def compiled(self) -> Compiled | None:
        """The compiled reduced dynamics (:func:`mmdyn.fast.compile`), or None: the numpy path
        (no numba, or a velocity map not of the form S₀ R_b(θ))."""
        return self.dynamics.fast

    def eta_dot(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics η̇ = D̄⁻¹(P τ - C̄η - Ḡ); τ in ``actuator_names`` order.

        Raises :class:`~mmdyn.exceptions.NumericOverflowError` if finite but huge τ or η
        overflow the result (η̇ inf/NaN), naming the τ or η entry at fault and its value.
        """
        fast = self.dynamics.fast
        if fast is not None:  # float64 arrays, finite, on the manifold, finite result: one compiled check
            out = fast.checked_eta_dot(q, eta, tau)
            if out is not None:
                return out
        out = self.dynamics.eta_dot(q, eta, tau)
        if not np.isfinite(out).all():  # the only cost on the hot path; the diagnosis only on failure
            from .overflow import eta_dot_overflow

            q, eta = self.dynamics._check(q, eta)
            raise eta_dot_overflow(self, q, eta, np.asarray(tau, dtype=float)) from None
        return out

    def energy(self, q: np.ndarray, eta: np.ndarray) -> tuple[float, float]:
        """(kinetic, potential) energy in J."""
        return self.dynamics.kinetic_energy(q, eta), self.dynamics.potential_energy(q)

    # ------------------------------------------------------------------ summary
    def info(self) -> dict[str, Any]:
        """A JSON-able summary: sizes, joints and their roles, η, actuators, mass
        (:func:`mmdyn.summary.robot_info`)."""
        from .summary import robot_info

        return robot_info(self)

    def joint_table(self) -> Any:
        """Every joint with its q, v, η and τ indices, status and limit, and every actuator with
        its joints, reductions and limits on both sides, with units
        (:class:`mmdyn.jointtable.JointTable`; ``print(robot.joint_table().text())``)."""
        from .jointtable import joint_table

        return joint_table(self)

    def __repr__(self) -> str:
        return (
            f"MobileManipulator({self.name!r}: {self.base_kind} base, nq={self.nq}, nv={self.nv}, "
            f"n_eta={self.n_eta}, nu={self.nu})"
        )

    def eta_dot_derivatives(self, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> Any:
        """η̇ = f(q, η, τ) and its analytic Jacobians ∂f/∂q (nv columns: tangent coordinates of
        ``pinocchio.integrate``, the base's body-frame twist), ∂f/∂η and ∂f/∂τ.

        Returns a :class:`mmdyn.reduction.derivatives.ForwardDerivatives` with fields
        ``eta_dot``, ``dq``, ``deta``, ``dtau`` (see that module for the chain rule and
        ``docs/derivatives.md`` for the conventions).
        """
        deriv = self.__dict__.get("_derivatives")
        if deriv is None or deriv.dynamics is not self.dynamics:  # (a copy with new dynamics)
            from .reduction.derivatives import ReducedDerivatives

            deriv = self.__dict__["_derivatives"] = ReducedDerivatives(self.dynamics)
        return deriv(q, eta, tau)
