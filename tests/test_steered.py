"""Steered standard wheels with zero offset (issue 23, item 3): Campion (1,1) and (1,2).

The test robots: ``tests/data/tricycle_arm.urdf`` (a fixed rear axle, one steered front wheel,
a 2-joint arm; ``base="steered"``) and ``tests/data/swerve3.urdf`` (three steered wheels,
one steer axis pointing down and the wheels' zero headings turned on their steer joints;
``base="swerve"``).  Everything the map claims is checked against Pinocchio's own frame
kinematics: the contact points do not move, the swerve's axles meet in one ICR, and the
reduced dynamics equal a constrained-dynamics solve ``M v̇ + h = Bτ + Jᵀλ, J v̇ + J̇v = 0``
built from Pinocchio's frame Jacobians and classical accelerations.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.reduction.steered import SteeredBase

from .helpers import energy_drift, random_states, rel_err

DATA = Path(__file__).parent / "data"
TRICYCLE = DATA / "tricycle_arm.urdf"
SWERVE = DATA / "swerve3.urdf"


@pytest.fixture(scope="module")
def robots():
    return {"steered": mmdyn.load(TRICYCLE, base="steered"), "swerve": mmdyn.load(SWERVE, base="swerve")}


def _states(robot, n, seed, velocity_scale=1.0):
    """Seeded random coordinated states away from the (1,2) singularity (the ICR at a wheel)."""
    out = []
    for q, eta in random_states(robot, 4 * n, seed=seed, velocity_scale=velocity_scale):
        if np.abs(robot.S(q)).max() < 30.0:
            out.append((q, eta))
        if len(out) == n:
            break
    assert len(out) == n
    return out


def _kin(robot, q, v):
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    pin.computeJointJacobians(model, data, q)
    return model, data


def _contact(robot, model, data, w):
    """(velocity of the wheel's material point at the contact, its Jacobian's xy rows, J̇v's xy)."""
    j = model.getJointId(w.joint)
    rho = np.array([0.0, 0.0, -w.radius])
    assert abs(data.oMi[j].translation[2] - w.radius) < 1e-9  # the centre is r above the ground
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    vel = pin.getVelocity(model, data, j, LWA)
    J = pin.getJointJacobian(model, data, j, LWA)
    Jc = J[:3] - pin.skew(rho) @ J[3:]
    acc = pin.getClassicalAcceleration(model, data, j, LWA)
    drift = acc.linear + np.cross(acc.angular, rho)
    return vel.linear + np.cross(vel.angular, rho), Jc[:2], drift[:2]


def _axle_lines(robot, model, data):
    """Each wheel's axle line in the base plane, homogeneous (l·[x, y, 1] = 0), from Pinocchio's
    placements; with the steer axes s_k and L_k (l = L_k a for the axle direction a)."""
    base_inv = data.oMi[1].inverse()
    out = []
    for s in robot.base_map.steered:
        jw, js = model.getJointId(s.wheel.joint), model.getJointId(s.steer)
        Tw, Ts = base_inv * data.oMi[jw], base_inv * data.oMi[js]
        a = Tw.rotation @ np.asarray(data.joints[jw].S).reshape(6, -1)[3:, 0]
        axis = Ts.rotation @ np.asarray(data.joints[js].S).reshape(6, -1)[3:, 0]
        c = Tw.translation
        L = np.array([[0.0, -1.0], [1.0, 0.0], [-c[1], c[0]]])  # l = (−a_y, a_x, −(a × c))
        out.append((L, a[:2], axis, model.idx_vs[js]))
    return out


def _coordination(robot, model, data, v=None):
    """(1,2) with three wheels: h = det[l_1; l_2; l_3] (zero iff the axles meet in one point),
    its Jacobian row and J̇v, from Pinocchio's axle directions (ȧ = β̇ s × a)."""
    lines = _axle_lines(robot, model, data)
    rows = [L @ a for L, a, _, _ in lines]
    da = [L @ np.cross(s, [*a, 0.0])[:2] for L, a, s, _ in lines]
    h = np.linalg.det(np.array(rows))
    J = np.zeros(model.nv)
    for k, (_, _, _, iv) in enumerate(lines):
        m = np.array(rows)
        m[k] = da[k]
        J[iv] = np.linalg.det(m)
    jdot_v = 0.0
    if v is not None:
        bd = [v[iv] for *_, iv in lines]
        for k in range(3):
            m = np.array(rows)
            m[k] = -rows[k]
            jdot_v += bd[k] ** 2 * np.linalg.det(m)
            for n in range(3):
                if n != k:
                    m = np.array(rows)
                    m[k], m[n] = da[k], da[n]
                    jdot_v += bd[k] * bd[n] * np.linalg.det(m)
    scale = np.prod([np.linalg.norm(r[:2]) for r in rows])
    return h, J, jdot_v, scale


# ---------------------------------------------------------------------------- loading


def test_the_steered_robots_load_and_take_the_plain_path(robots):
    tri, sw = robots["steered"], robots["swerve"]
    assert isinstance(tri.base_map, SteeredBase) and tri.base_map.mode == "1,1"
    assert isinstance(sw.base_map, SteeredBase) and sw.base_map.mode == "1,2"
    assert tri.reduction.names == ("u", "front_steer_joint", "arm_pan_joint", "arm_lift_joint")
    assert sw.reduction.names == ("u", "front_steer_joint", "kappa_dot")
    # S depends on the steering angles: the compiled form declines, the numpy path runs
    assert tri.dynamics.fast is None and sw.dynamics.fast is None
    assert "front_steer_joint" in tri.actuator_names and "front_wheel_joint" in tri.actuator_names
    assert {"front_steer_joint", "left_steer_joint", "right_steer_joint"} <= set(sw.actuator_names)
    assert "front_steer_joint" not in tri.locked_joints  # a steer joint is not a suspension
    assert tri.base_kind == "steered" and sw.base_kind == "swerve"
    roles = {j["name"]: j["role"] for j in sw.info()["joints"]}
    assert roles["left_steer_joint"].startswith("steer joint") and "coordinated" in roles["left_steer_joint"]
    assert roles["left_wheel_joint"].startswith("steered wheel under 'left_steer_joint'")
    assert tri.info()["base"]["campion_type"] == "(1,1)"


def test_kinds_that_do_not_fit_say_why():
    with pytest.raises(mmdyn.BaseDetectionError, match="base='swerve' takes steered wheels only"):
        mmdyn.load(TRICYCLE, base="swerve")
    with pytest.raises(mmdyn.BaseDetectionError, match="base='steered' needs a fixed axle"):
        mmdyn.load(SWERVE, base="steered")
    with pytest.raises(mmdyn.BaseDetectionError, match="icr_offset applies to skid-steered bases"):
        mmdyn.load(SWERVE, base="swerve", icr_offset=0.1)


def test_an_offset_steered_wheel_is_refused(tmp_path):
    text = TRICYCLE.read_text().replace(
        '<parent link="front_steer_link"/><child link="front_wheel_link"/>\n    <origin xyz="0 0 0"/>',
        '<parent link="front_steer_link"/><child link="front_wheel_link"/>\n    <origin xyz="-0.05 0 0"/>',
    )
    assert "-0.05 0 0" in text
    path = tmp_path / "offset.urdf"
    path.write_text(text)
    with pytest.raises(mmdyn.BaseDetectionError, match="from the axis of steer joint 'front_steer_joint'"):
        mmdyn.load(path, base="steered")


# ---------------------------------------------------------------------------- kinematics


@pytest.mark.parametrize("key", ["steered", "swerve"])
def test_every_contact_point_rolls_without_slip(robots, key):
    robot = robots[key]
    worst = 0.0
    for q, eta in _states(robot, 8, seed=11):
        v = robot.v(q, eta)
        model, data = _kin(robot, q, v)
        speed = max(1.0, np.abs(v).max())
        for w in robot.wheels:
            vc, _, _ = _contact(robot, model, data, w)
            worst = max(worst, np.abs(vc).max() / speed)
        # and the base does move: this is not the trivial η = 0
        assert np.linalg.norm(v[:3]) > 1e-3
    assert worst < 1e-12, worst


def test_the_swerve_axles_meet_in_one_icr(robots):
    robot = robots["swerve"]
    for q, eta in _states(robot, 8, seed=12):
        model, data = _kin(robot, q, robot.v(q, eta))
        h, _, _, scale = _coordination(robot, model, data)
        assert abs(h) < 1e-12 * scale
        # the ICR the axles meet in is the point of the base that does not move
        lines = np.array([L @ a for L, a, _, _ in _axle_lines(robot, model, data)])
        icr = np.linalg.lstsq(lines[:, :2], -lines[:, 2], rcond=None)[0]
        assert np.allclose(icr, robot.base_map.icr(q), atol=1e-9 * max(1.0, np.abs(icr).max()))
        # an uncoordinated configuration is detected by the same check, and robot.close fixes it
        bad = q.copy()
        s = robot.base_map.steered[2]
        bad[s.steer_q : s.steer_q + 2] = [np.cos(0.3 + s.angle(q)), np.sin(0.3 + s.angle(q))]
        model, data = _kin(robot, bad, np.zeros(model.nv))
        assert abs(_coordination(robot, model, data)[0]) > 1e-4 * scale


@pytest.mark.parametrize("key", ["steered", "swerve"])
def test_A_S_vanishes_and_S_has_full_rank(robots, key):
    robot = robots[key]
    for q, _eta in _states(robot, 5, seed=13):
        S, A = robot.S(q), robot.A(q)
        assert np.abs(A @ S).max() < 1e-12 * max(1.0, np.abs(S).max())
        assert np.linalg.matrix_rank(S) == robot.n_eta
        assert np.linalg.matrix_rank(A) == robot.model.nv - robot.n_eta


def test_the_tricycle_S_is_regular_for_every_steering_angle(robots):
    robot = robots["steered"]
    j = robot.model.getJointId("front_steer_joint")
    q = robot.neutral()
    for beta in np.linspace(-1.4, 1.4, 29):
        q[robot.model.idx_qs[j]] = beta
        S = robot.S(q)
        assert np.linalg.svd(S, compute_uv=False)[-1] > 0.5  # no steering angle is singular
        # the base turns about the rear axle's line at the rate the bicycle model says (L = 0.6 m)
        assert abs(S[2, 0] - np.sin(beta) / 0.6) < 1e-12 and abs(S[1, 0]) < 1e-12


@pytest.mark.parametrize("key", ["steered", "swerve"])
def test_Sdot_eta_is_the_derivative_of_S_along_the_motion(robots, key):
    robot = robots[key]
    for q, eta in _states(robot, 5, seed=14):
        v = robot.v(q, eta)
        h = 1e-5
        Sp, Sm = robot.S(pin.integrate(robot.model, q, h * v)), robot.S(pin.integrate(robot.model, q, -h * v))
        fd = (Sp - Sm) / (2 * h) @ eta
        an = robot.reduction.Sdot_eta(q, eta)
        assert np.abs(an - fd).max() <= 1e-6 * max(1.0, np.abs(fd).max()), np.abs(an - fd).max()
        assert np.abs(an).max() > 1e-3  # S does change along the motion


# ---------------------------------------------------------------------------- dynamics


def _reference_eta_dot(robot, q, eta, tau):
    """η̇ from M v̇ + h = Bτ + Jᵀλ, J v̇ + J̇v = 0 (contacts; for the swerve also the axles' ICR)."""
    v = robot.v(q, eta)
    model, data = _kin(robot, q, v)
    rows, drift = [], []
    for w in robot.wheels:
        _, Jc, dc = _contact(robot, model, data, w)
        rows.append(Jc)
        drift.append(dc)
    if robot.base_kind == "swerve":
        _, Jh, jdv, _ = _coordination(robot, model, data, v)
        rows.append(Jh[None, :])
        drift.append(np.array([jdv]))
    J, c = np.vstack(rows), np.concatenate(drift)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    nle = pin.nonLinearEffects(model, data, q, v)
    nv, k = model.nv, J.shape[0]
    K = np.block([[M, -J.T], [J, np.zeros((k, k))]])
    sol = np.linalg.lstsq(K, np.concatenate([robot.B @ tau - nle, -c]), rcond=None)[0]
    vdot = sol[:nv]
    S, Sde = robot.S(q), robot.reduction.Sdot_eta(q, eta)
    eta_dot, *_ = np.linalg.lstsq(S, vdot - Sde, rcond=None)
    # v̇ − Ṡη lies in the range of S: the constraints' acceleration level agrees with the map
    assert np.abs(S @ eta_dot - (vdot - Sde)).max() < 1e-9 * max(1.0, np.abs(vdot).max())
    return eta_dot


@pytest.mark.parametrize("key", ["steered", "swerve"])
def test_reduced_dynamics_equal_a_constrained_solve_from_frame_jacobians(robots, key):
    robot = robots[key]
    rng = np.random.default_rng(15)
    for q, eta in _states(robot, 5, seed=15):
        tau = rng.standard_normal(robot.nu)
        ref = _reference_eta_dot(robot, q, eta, tau)
        got = robot.eta_dot(q, eta, tau)
        assert rel_err(got, ref) < 1e-9, rel_err(got, ref)


@pytest.mark.parametrize("key", ["steered", "swerve"])
def test_unforced_motion_conserves_energy_to_fourth_order(robots, key):
    robot = robots[key]
    q0, eta0 = _states(robot, 1, seed=16, velocity_scale=0.5)[0]
    e1 = energy_drift(robot, q0, eta0, 0.4, 0.02)
    e2 = energy_drift(robot, q0, eta0, 0.4, 0.01)
    assert e1 < 1e-4
    assert 11.0 < e1 / e2 < 22.0, (e1, e2)


def test_a_simulated_swerve_stays_coordinated_and_close_projects(robots):
    from mmdyn.simulation import TreeCoordinates, rk4_step

    robot = robots["swerve"]
    q, eta = _states(robot, 1, seed=17, velocity_scale=0.5)[0]
    coords = TreeCoordinates(robot)
    n, tau = coords.nx, np.zeros(robot.nu)

    def f(s):
        qq = coords.to_q(s[:n])
        return np.concatenate([coords.rates(s[:n], robot.v(qq, s[n:])), robot.eta_dot(qq, s[n:], tau)])

    s = np.concatenate([coords.from_q(q), eta])
    for _ in range(25):
        s = rk4_step(f, s, 0.02)
    q1 = coords.to_q(s[:n])
    model, data = _kin(robot, q1, np.zeros(robot.model.nv))
    h1, _, _, scale = _coordination(robot, model, data)
    assert abs(h1) < 1e-6 * scale  # integrating v = S η keeps the coordination to the integrator's accuracy
    model, data = _kin(robot, robot.close(q1), np.zeros(robot.model.nv))
    assert abs(_coordination(robot, model, data)[0]) < 1e-13 * scale
