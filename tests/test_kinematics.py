"""mmdyn.kinematics: forward kinematics and the generic (damped least squares) inverse kinematics
of the end-effector frame, on the papers' robots, TIAGo, erd's TIAGo Pro (mecanum) and the skid URDF.

Targets are the frame's position at a seeded random configuration (so reachable); every answer is
checked with an FK of its own (``pin.forwardKinematics`` + ``pin.updateFramePlacements`` on a fresh
``Data``), not with the solver's numbers.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import DimensionError, FrameNotFoundError, IKError, InvalidArgumentError, InvalidStateError
from mmdyn.kinematics import IKResult, forward_kinematics, inverse_kinematics

DATA = Path(__file__).parent / "data"
SKID = DATA / "skid_arm.urdf"
TOL = 1e-6  # m (and rad): the solver's default tol, checked independently


def _erd_urdf(sub: str, urdf: str) -> Path:
    from example_robot_data.robots_loader import getModelPath

    return Path(getModelPath(sub)).resolve() / sub / urdf


@pytest.fixture(scope="module")
def tiago_pro():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return mmdyn.load(_erd_urdf("tiago_pro_description", "robots/tiago_pro.urdf"), base="mecanum")


@pytest.fixture(scope="module")
def skid():
    return mmdyn.load(SKID, base="skid")


@pytest.fixture
def robots(diff, omni, tiago, tiago_pro, skid):
    return {"diff": diff, "omni": omni, "tiago": tiago, "tiago_pro": tiago_pro, "skid": skid}


ROBOTS = ["diff", "omni", "tiago", "tiago_pro", "skid"]


def _fk(robot, q, frame: str) -> pin.SE3:
    """The frame's world placement by an FK of its own (not the module's)."""
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    return pin.SE3(data.oMf[robot.model.getFrameId(frame)])


def _within_limits(robot, q) -> bool:
    m = robot.model
    for j in range(2, m.njoints):
        if m.nqs[j] == 1:
            i = m.idx_qs[j]
            if not (m.lowerPositionLimit[i] - 1e-12 <= q[i] <= m.upperPositionLimit[i] + 1e-12):
                return False
    return True


def _targets(robot, rng, n: int):
    """``n`` reachable targets: the frame's position at random configurations, with a start
    that has the target's base pose and the neutral joints."""
    for _ in range(n):
        qt, _ = robot.random_state(rng)
        q0 = robot.neutral()
        q0[:4] = qt[:4]
        yield qt, q0, _fk(robot, qt, robot.ee_frame)


@pytest.mark.parametrize("name", ROBOTS)
def test_reaches_random_targets_with_the_arm_only(name, robots):
    robot = robots[name]
    rng = np.random.default_rng(20261216)
    followers = set(robot.coupling.dependent) if robot.coupling is not None else set()
    for _qt, q0, M in _targets(robot, rng, 6):
        res = inverse_kinematics(robot, M.translation, q0=q0)
        assert isinstance(res, IKResult) and res.converged and res.frame == robot.ee_frame
        err = np.linalg.norm(_fk(robot, res.q, robot.ee_frame).translation - M.translation)
        assert err <= TOL and res.position_error <= TOL
        assert np.array_equal(res.q[:4], q0[:4])  # the base stays put
        assert _within_limits(robot, res.q)
        np.testing.assert_allclose(robot.close(res.q), res.q, atol=1e-12)  # dependent joints follow
        for j in range(2, robot.model.njoints):  # the other joints (wheels included) keep q0's values
            n = robot.model.names[j]
            if n not in res.joints and n not in followers:
                sl = slice(robot.model.idx_qs[j], robot.model.idx_qs[j] + robot.model.nqs[j])
                np.testing.assert_array_equal(res.q[sl], q0[sl], err_msg=n)
        assert set(res.joints) <= set(robot.independent_joints) and "base" not in res.joints


@pytest.mark.parametrize("name", ROBOTS)
def test_joints_all_moves_the_planar_base(name, robots):
    robot = robots[name]
    rng = np.random.default_rng(7)
    for _qt, _, M in _targets(robot, rng, 4):
        res = inverse_kinematics(robot, M.translation, joints="all")  # from robot.neutral(): base at the origin
        assert res.converged and res.joints[0] == "base"
        assert np.linalg.norm(_fk(robot, res.q, robot.ee_frame).translation - M.translation) <= TOL
        assert pin.isNormalized(robot.model, res.q, 1e-12) and _within_limits(robot, res.q)


def test_orientation_target_on_tiagos_7_dof_arm(tiago):
    rng = np.random.default_rng(3)
    for _ in range(5):
        qt, _ = tiago.random_state(rng)
        M = _fk(tiago, qt, tiago.ee_frame)
        q0 = tiago.integrate(qt, 0.2 * rng.standard_normal(tiago.nv) * (np.arange(tiago.nv) >= 3))  # a nearby start
        q0 = np.clip(q0, tiago.model.lowerPositionLimit, tiago.model.upperPositionLimit)  # (no cos/sin pair off ±1)
        res = inverse_kinematics(tiago, M.translation, orientation=M.rotation, q0=q0)
        got = _fk(tiago, res.q, tiago.ee_frame)
        assert res.converged and np.linalg.norm(got.translation - M.translation) <= TOL
        assert np.linalg.norm(pin.log3(M.rotation.T @ got.rotation)) <= TOL and res.orientation_error <= TOL
        assert _within_limits(tiago, res.q)
    # from the neutral arm, with the base free
    res = inverse_kinematics(tiago, M.translation, orientation=M.rotation, joints="all")
    got = _fk(tiago, res.q, tiago.ee_frame)
    assert np.linalg.norm(pin.log3(M.rotation.T @ got.rotation)) <= TOL


def test_forward_kinematics_is_the_frame_placement(tiago, skid, rng):
    for robot in (tiago, skid):
        q, _ = robot.random_state(rng)
        p, R = forward_kinematics(robot, q)
        M = _fk(robot, q, robot.ee_frame)
        np.testing.assert_allclose(p, M.translation, atol=1e-14)
        np.testing.assert_allclose(R, M.rotation, atol=1e-14)
        p2, _ = forward_kinematics(robot, q, frame="base_link")
        np.testing.assert_allclose(p2, _fk(robot, q, "base_link").translation, atol=1e-14)


def test_another_frame_by_name(skid, rng):
    qt, _ = skid.random_state(rng)
    q0 = skid.neutral()
    q0[:4] = qt[:4]
    target = _fk(skid, qt, "tool_link").translation
    res = inverse_kinematics(skid, target, q0=q0, frame="tool_link")
    assert res.converged and res.frame == "tool_link"
    assert np.linalg.norm(_fk(skid, res.q, "tool_link").translation - target) <= TOL
    chosen = mmdyn.load(SKID, base="skid", ee_frame="upper_arm_link")  # robot.ee_frame is the default frame
    target = _fk(chosen, qt, "upper_arm_link").translation
    res = inverse_kinematics(chosen, target, q0=q0)
    assert res.converged and res.frame == "upper_arm_link"
    assert res.joints == ("shoulder_pan_joint", "shoulder_lift_joint")  # the elbow does not move it
    assert np.linalg.norm(_fk(chosen, res.q, "upper_arm_link").translation - target) <= TOL


def test_mimic_coupled_fingertip_moves_its_primary(tiago_pro):
    """A frame on <mimic> joints: the solver moves the primary (gripper_left_finger_joint) and
    the dependent joints follow it (robot.close)."""
    robot, frame = tiago_pro, "gripper_left_fingertip_left_link"
    q_ref = robot.neutral()
    res0 = inverse_kinematics(robot, forward_kinematics(robot, q_ref, frame)[0], q0=q_ref, frame=frame)
    assert "gripper_left_finger_joint" in res0.joints
    assert not {"gripper_left_fingertip_left_joint", "gripper_left_inner_finger_left_joint"} & set(res0.joints)
    qt = robot.configuration(joints={"gripper_left_finger_joint": 0.5, "arm_left_2_joint": -0.4})
    res = inverse_kinematics(robot, forward_kinematics(robot, qt, frame)[0], q0=q_ref, frame=frame)
    assert res.converged
    assert np.linalg.norm(_fk(robot, res.q, frame).translation - _fk(robot, qt, frame).translation) <= TOL
    i = robot.model.idx_qs[robot.model.getJointId("gripper_left_finger_joint")]
    assert abs(res.q[i] - q_ref[i]) > 1e-3  # the primary moved ...
    np.testing.assert_allclose(robot.close(res.q), res.q, atol=1e-12)  # ... and its dependents with it
    assert _within_limits(robot, res.q)


def test_continuous_arm_joint_goes_through_integrate(tmp_path):
    text = SKID.read_text().replace(
        '<joint name="elbow_joint" type="revolute">', '<joint name="elbow_joint" type="continuous">'
    )
    path = tmp_path / "skid_continuous.urdf"
    path.write_text(text)
    robot = mmdyn.load(path, base="skid")
    jid = robot.model.getJointId("elbow_joint")
    assert robot.model.nqs[jid] == 2
    rng = np.random.default_rng(11)
    for _qt, q0, M in _targets(robot, rng, 4):
        res = inverse_kinematics(robot, M.translation, q0=q0)
        assert res.converged and pin.isNormalized(robot.model, res.q, 1e-12)
        assert np.linalg.norm(_fk(robot, res.q, robot.ee_frame).translation - M.translation) <= TOL


def test_unreachable_target_raises_naming_the_frame(tiago):
    far = [5.0, 0.0, 1.0]  # 5 m ahead of a base at the origin: out of the arm's reach
    with pytest.raises(IKError) as exc:
        inverse_kinematics(tiago, far)
    msg = str(exc.value)
    assert "'hand_grasping_frame'" in msg and "residual" in msg and "joints='all'" in msg and "q0" in msg
    assert isinstance(exc.value, mmdyn.MmdynError) and exc.value.residual > 1.0
    res = inverse_kinematics(tiago, far, raise_on_failure=False)
    assert not res.converged and res.residual == exc.value.residual and _within_limits(tiago, res.q)
    assert inverse_kinematics(tiago, far, joints="all").converged  # the fix the message names
    with pytest.raises(IKError, match="'hand_grasping_frame'"):
        inverse_kinematics(tiago, [0.0, 0.0, 10.0], joints="all")  # too high even with the base


def test_limits_hold_when_the_target_needs_more(tiago):
    """Straight above the neutral hand by 1 m: the torso (0 … 0.35 m) ends on its upper limit,
    never past it."""
    q0 = tiago.neutral()
    p, _ = forward_kinematics(tiago, q0)
    res = inverse_kinematics(tiago, p + [0.0, 0.0, 1.0], q0=q0, raise_on_failure=False)
    assert not res.converged and _within_limits(tiago, res.q)
    i = tiago.model.idx_qs[tiago.model.getJointId("torso_lift_joint")]
    assert res.q[i] == pytest.approx(0.35, abs=1e-12)


def test_bad_inputs_name_the_problem(tiago, skid):
    with pytest.raises(DimensionError, match=r"target .*shape \(3,\).*\(2,\)"):
        inverse_kinematics(skid, [0.1, 0.2])
    with pytest.raises(InvalidStateError, match="target has non-finite"):
        inverse_kinematics(skid, [0.1, np.nan, 0.2])
    with pytest.raises(InvalidStateError, match="not a rotation matrix"):
        inverse_kinematics(tiago, [0.5, 0, 1], orientation=2 * np.eye(3))
    with pytest.raises(DimensionError, match="3×3"):
        inverse_kinematics(tiago, [0.5, 0, 1], orientation=np.eye(4))
    with pytest.raises(FrameNotFoundError, match="'tol_link'.*'tool_link'"):
        inverse_kinematics(skid, [0.1, 0.2, 0.3], frame="tol_link")
    with pytest.raises(FrameNotFoundError):
        forward_kinematics(skid, skid.neutral(), frame="nope")
    with pytest.raises(InvalidArgumentError, match="joints must be one of"):
        inverse_kinematics(skid, [0.1, 0.2, 0.3], joints="legs")
    with pytest.raises(InvalidArgumentError, match="no independent joint moves frame 'base_link'"):
        inverse_kinematics(skid, [0.1, 0.2, 0.3], frame="base_link")
    with pytest.raises(DimensionError, match="q0"):
        inverse_kinematics(skid, [0.1, 0.2, 0.3], q0=np.zeros(3))


def test_lazy_exports():
    assert mmdyn.inverse_kinematics is inverse_kinematics and mmdyn.IKResult is IKResult
    assert mmdyn.forward_kinematics is forward_kinematics and mmdyn.IKError is IKError
