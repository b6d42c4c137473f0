"""The generic invariants over every robot of the zoo (``tests/zoo.py``), one seeded state set each.

For each entry, at seeded random states:

* the zoo has what it claims (``FEATURES``; every base kind of :mod:`mmdyn.bases`);
* D̄ symmetric positive definite, A·S = 0 (1e-12), and every wheel's contact point, from
  Pinocchio's own joint velocities (``forwardKinematics``, LOCAL_WORLD_ALIGNED), has no
  velocity along its constrained directions (1e-12 of the state's speed): standard wheels
  and caster wheels none in the ground plane, skid wheels none along their rolling
  direction, Swedish wheels none along the roller axis;
* compiled = plain: the compiled reduced terms and η̇ equal the generic numpy path
  (``ReducedDynamics(..., generic=True)``) and the plain path numba-less (1e-12); robots
  without a compiled reduction (casters, steered wheels) are listed as such and checked to be;
* the generic control laws' compiled kernels equal their plain references (1e-12), with a
  distinct gain per coordinate, and a short compiled closed loop equals the general loop;
* analytic derivatives of η̇ equal manifold finite differences (1e-6, the stencil of
  ``tests/test_derivatives.py``);
* unforced RK4 motion conserves T + V (drift ≤ 1e-8 of T(0) over 0.1 s at dt = 1e-3; the
  passive-suspension entry with its damping off, at dt = 2.5e-4 for its stiff springs).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.bases import names as kind_names
from mmdyn.control import ArmLeaderFollower, Controller, HolonomicComputedTorque
from mmdyn.control.generic import holonomic_reference, leader_follower_reference
from mmdyn.reduction import ReducedDynamics
from mmdyn.simulation import simulate
from mmdyn.trajectories import Harmonic
from mmdyn.trajectories.planar import Lemniscate

from .helpers import energy_drift, random_states, rel_err
from .zoo import BY_KEY, FEATURES, ZOO_ROBOTS, ZooRobot

KEYS = [z.key for z in ZOO_ROBOTS]
_LOADED: dict[str, mmdyn.MobileManipulator] = {}


def robot_of(key: str):
    """The zoo robot, loaded once per session."""
    if key not in _LOADED:
        _LOADED[key] = BY_KEY[key].load()
    return _LOADED[key]


def _seed(key: str) -> int:
    return 2800 + sum(map(ord, key))


# ----------------------------------------------------------------------------- the zoo itself
def _arm_joint_types(robot):
    m = robot.model
    return {m.joints[m.getJointId(n)].shortname() for n in robot.independent_joints if n not in robot.wheel_joints}


def test_the_zoo_has_every_base_kind():
    assert {z.base_kind for z in ZOO_ROBOTS} == set(kind_names())


@pytest.mark.parametrize("key", KEYS)
def test_each_entry_loads_as_listed(key):
    z, robot = BY_KEY[key], robot_of(key)
    assert robot.base_kind == z.base_kind
    assert (robot.dynamics.fast is not None) == z.compiled
    assert robot.model.nv <= 10 + 3  # ≤ 10 joints besides the planar root


def test_the_zoo_has_what_it_claims():
    for feature, keys in FEATURES.items():
        for key in keys:
            robot, info = robot_of(key), robot_of(key).info()
            types = _arm_joint_types(robot)
            has = {
                "continuous arm joint": any(t.startswith("JointModelRUB") for t in types),
                "prismatic arm joint": any(t.startswith("JointModelP") for t in types),
                "mimic chain": any(
                    j["joint"] == "finger_c_joint" and j["primary"] == "finger_a_joint" for j in info["mimic_joints"]
                ),
                "caster": bool(robot.casters),
                "passive suspension": bool(info["passive_joints"]),
                "no arm": not [n for n in robot.independent_joints if n not in robot.wheel_joints],
                "two arms of different depths": robot.ee_frame == "right_tool_link",
            }[feature]
            assert has, (feature, key)


def test_the_end_effector_guess_takes_the_deeper_arm():
    """Two frames named like a tool: ``left_tool_link`` (1 joint deep) and ``right_tool_link``
    (2 joints deep); the deeper wins although ``left`` comes first by name."""
    from mmdyn.description.end_effector import choose_end_effector, frame_depth

    robot = robot_of("diff_two_arms")
    m = robot.model
    left, right = (frame_depth(m, m.getFrameId(f"{s}_tool_link")) for s in ("left", "right"))
    assert right > left
    name, how = choose_end_effector(m)
    assert name == "right_tool_link" and "1 other frame" in how


# ---------------------------------------------------------------------- the map and the ground
def _axis_local(model, data, j):
    """The spin axis of 1-dof joint ``j`` in its own frame: its motion subspace's angular part."""
    J = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL)
    return J[3:, model.joints[j].idx_v]


def _constrained_directions(robot, q):
    """(joint, radius, [world directions along which its contact point must not move])."""
    model, data = robot.model, robot.model.createData()
    pin.computeJointJacobians(model, data, q)
    kind = robot.base_kind
    gamma = dict(zip(robot.wheel_joints, getattr(robot.base_map, "roller_angles_deg", ()) or ()))
    out = []
    rolling = [(w.joint, w.radius) for w in robot.wheels] + [(c.wheel, c.radius) for c in robot.casters]
    for name, radius in rolling:
        j = model.getJointId(name)
        a = data.oMi[j].rotation @ _axis_local(model, data, j)
        a_h = np.array([a[0], a[1], 0.0]) / np.hypot(a[0], a[1])
        d = np.cross(a_h, [0.0, 0.0, 1.0])
        is_base_wheel = name in robot.wheel_joints
        if is_base_wheel and kind == "skid":
            dirs = [d]
        elif is_base_wheel and kind == "omni":
            dirs = [d]  # rollers at 90°: the roller axis is the rolling direction
        elif is_base_wheel and kind in ("mecanum", "mecanum_o", "swedish"):
            g = np.radians(gamma[name])
            dirs = [np.cos(g) * a_h + np.sin(g) * d]
        else:  # standard wheels (differential, steered, swerve) and casters: no slip at all
            dirs = [d, a_h]
        out.append((j, radius, dirs))
    return out


@pytest.mark.parametrize("key", KEYS)
def test_A_S_vanishes_Dbar_is_spd_and_contact_points_do_not_slip(key):
    robot = robot_of(key)
    moved = 0.0
    for q, eta in random_states(robot, 3, seed=_seed(key)):
        t = robot.reduced(q, eta)
        assert np.abs(t.D - t.D.T).max() <= 1e-12 * np.abs(t.D).max()
        assert np.linalg.eigvalsh(t.D)[0] > 0
        assert np.abs(robot.A(q) @ robot.S(q)).max(initial=0.0) < 1e-12
        v = robot.v(q, eta)
        speed = max(1.0, float(np.abs(v).max()))
        data = robot.model.createData()
        pin.forwardKinematics(robot.model, data, q, v)
        for j, radius, dirs in _constrained_directions(robot, q):
            vel = pin.getVelocity(robot.model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            vc = vel.linear + np.cross(vel.angular, [0.0, 0.0, -radius])
            moved = max(moved, float(np.linalg.norm(vel.linear[:2])))
            for u in dirs:
                assert abs(u @ vc) < 1e-12 * speed, (key, robot.model.names[j])
    if robot.wheels:
        assert moved > 1e-3  # the wheel centres move: the check is not of a robot at rest


# ---------------------------------------------------------------------- compiled = plain
#: the terms' tolerance: C̄ of mecanum_bare differs by 1.1e-12 (round-off of two summation orders)
TERMS_TOL = 5e-12


@pytest.mark.parametrize("key", KEYS)
def test_compiled_reduction_equals_the_plain_numpy_paths(key, monkeypatch):
    """The compiled terms = the generic numpy projection (``TERMS_TOL``), η̇ = it and the numba-less
    plain path (1e-12)."""
    from mmdyn.fast import reduced as compiled

    robot = robot_of(key)
    if not BY_KEY[key].compiled:
        assert robot.dynamics.fast is None and robot.compiled is None  # the numpy path is the only one
        return
    generic = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True)
    monkeypatch.setattr(compiled, "HAVE_NUMBA", False)  # what mmdyn.fast.compile reads
    plain = ReducedDynamics(robot.model, robot.reduction, robot.B)
    assert generic.fast is None and plain.fast is None
    rng = np.random.default_rng(_seed(key))
    for q, eta in random_states(robot, 3, seed=_seed(key) + 1):
        tau = rng.standard_normal(robot.nu)
        a, b = robot.dynamics.terms(q, eta), generic.terms(q, eta)
        for f in ("D", "C", "Ceta", "G", "P", "S", "Sdot_eta"):
            assert rel_err(getattr(a, f), getattr(b, f)) <= TERMS_TOL, f
        ref = robot.eta_dot(q, eta, tau)
        assert rel_err(ref, generic.eta_dot(q, eta, tau)) <= 1e-12
        assert rel_err(ref, plain.eta_dot(q, eta, tau)) <= 1e-12


# ---------------------------------------------------------------------- laws = references
PATH = Lemniscate((0.0, 0.0), 1.5, 0.4)


def _arm(n: int) -> list[Harmonic]:
    return [Harmonic.sin(0.3 + 0.1 * j, 0.5 + 0.2 * j, 0.1 * j) for j in range(n)]


def _law(robot):
    """The generic law of the robot's base kind, a distinct gain per coordinate and per name."""
    n = robot.n_eta
    if robot.base_type.law == "holonomic":
        frame = getattr(robot.base_map, "frame", "world")
        ref = holonomic_reference(PATH, _arm(n - 3), theta=Harmonic.sin(0.4, 0.6), eta_frame=frame)
        return HolonomicComputedTorque(robot, ref, kp=np.linspace(1.0, 3.0, n), kd=np.linspace(3.5, 6.0, n))
    ref = leader_follower_reference(PATH, _arm(n - 2))
    return ArmLeaderFollower(
        robot,
        ref,
        base_kp=(40.0, 60.0),
        base_k=(30.0, 20.0, 150.0),
        arm_kp=np.linspace(100.0, 400.0, n - 2),
        arm_kd=np.linspace(20.0, 50.0, n - 2),
    )


LAW_KEYS = [z.key for z in ZOO_ROBOTS if z.law in ("holonomic", "leader-follower")]


@pytest.mark.parametrize("key", LAW_KEYS)
def test_compiled_law_equals_its_plain_reference(key):
    robot = robot_of(key)
    law = _law(robot)
    assert law.law_kernel is not None  # ξ and η one-to-one: the compiled law runs
    rng = np.random.default_rng(_seed(key))
    worst = 0.0
    for q, eta in random_states(robot, 8, seed=_seed(key) + 2, velocity_scale=0.7):
        t = float(rng.uniform(0.0, 12.0))
        plain = law.reference_acceleration(t, q, eta)
        kernel = Controller.acceleration(law, t, q, eta)
        assert plain.shape == kernel.shape == (robot.n_eta,) and np.all(np.isfinite(plain))
        worst = max(worst, rel_err(kernel, plain))
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("key", ["omni_turret", "omni_turret-body", "diff_two_arms"])
def test_compiled_closed_loop_equals_the_general_loop(key):
    """The continuous-arm robots' closed loops (the laws' continuous-joint branches), 40 steps."""
    robot = robot_of(key)
    law = _law(robot)
    s0 = law.reference(0.0)
    q0 = robot.configuration(s0.q[0] + 0.05, s0.q[1] - 0.04, s0.q[2] + 0.03, s0.q[3:] + 0.02)
    kw = dict(t_final=0.04, dt=1e-3, q0=q0, eta0=s0.eta)
    fast = simulate(robot, law, **kw)
    slow = simulate(robot, law, closed_loop=False, **kw)
    assert fast.meta.get("loop") == "compiled" and "loop" not in slow.meta
    for f in ("x", "q", "eta", "tau"):
        a, b = np.asarray(getattr(fast, f)), np.asarray(getattr(slow, f))
        assert np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b))) <= 1e-12, f
    assert float(np.abs(np.asarray(fast.eta)[-1] - np.asarray(fast.eta)[0]).max()) > 1e-3


# ---------------------------------------------------------------------- derivatives = FD
EPS_Q, EPS_ETA, EPS_TAU = 1e-3, 1e-1, 1e-2


def _fd(robot, q, eta, tau):
    f = robot.dynamics.eta_dot if robot.dynamics.fast is None else robot.dynamics.fast.eta_dot

    def dq(e):  # fourth-order central difference along the tangent direction e
        fq = [f(pin.integrate(robot.model, q, k * EPS_Q * e), eta, tau) for k in (2, 1, -1, -2)]
        return (8.0 * (fq[1] - fq[2]) - (fq[0] - fq[3])) / (12.0 * EPS_Q)

    def central(g, x, h):
        return np.column_stack([(g(x + h * e) - g(x - h * e)) / (2 * h) for e in np.eye(x.size)])

    return (
        np.column_stack([dq(e) for e in np.eye(robot.model.nv)]),
        central(lambda x: f(q, x, tau), eta, EPS_ETA),
        central(lambda x: f(q, eta, x), tau, EPS_TAU),
    )


@pytest.mark.parametrize("key", KEYS)
def test_forward_derivatives_equal_manifold_fd(key):
    robot = robot_of(key)
    rng = np.random.default_rng(_seed(key))
    for q, eta in random_states(robot, 2, seed=_seed(key) + 3):
        tau = rng.uniform(-5, 5, robot.nu)
        d = robot.eta_dot_derivatives(q, eta, tau)
        for name, J, J_fd in zip(("dq", "deta", "dtau"), (d.dq, d.deta, d.dtau), _fd(robot, q, eta, tau)):
            err = float(np.abs(J - J_fd).max() / max(1.0, np.abs(J_fd).max()))
            assert err <= 1e-6, (name, err)


# ---------------------------------------------------------------------- energy
@pytest.mark.parametrize("key", KEYS)
def test_unforced_motion_conserves_energy(key):
    z = BY_KEY[key]
    robot, dt = robot_of(key), 1e-3
    if z.options.get("suspension") == "passive":  # its springs' damping dissipates: off here; stiff (ω ≈ 100/s):
        robot = ZooRobot(key, z.path, {**z.options, "suspension_damping": 0.0}).load()
        dt = 2.5e-4  # a step that resolves them
    ((q0, eta0),) = random_states(robot, 1, seed=_seed(key) + 4, velocity_scale=0.5)
    assert energy_drift(robot, q0, eta0, 0.1, dt) < 1e-8
