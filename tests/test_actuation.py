"""Actuation from the description (issue 24, item 2): transmissions as B, armature, joint
friction, the ``actuators=`` override, actuator-side effort limits, undriven reduced velocities.

The robots are mmdyn's own small test packages in ``tests/data/actuation/`` (a differential
base, a revolute and a prismatic joint, a finger with a ``<mimic>`` twin), plus erd's PR2 and
TIAGo.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.actuation import require_actuated
from mmdyn.exceptions import MmdynError, TransmissionError, UnderactuatedError

DATA = Path(__file__).parent / "data" / "actuation"


def _col(robot, joint: str) -> np.ndarray:
    """The row of B of a 1-DOF joint."""
    m = robot.model
    return robot.B[m.idx_vs[m.getJointId(joint)]]


def _entry(robot, actuator: str, joint: str) -> float:
    return float(_col(robot, joint)[robot.actuator_names.index(actuator)])


@pytest.mark.parametrize("form", ["ros1_pr2_form", "ros1_tiago_form"])
def test_ros1_reductions_in_both_places_become_B(form):
    r = mmdyn.load(DATA / f"{form}.urdf")
    expected = {
        "wheel_left_joint": 2.0,
        "wheel_right_joint": -2.0,
        "joint1": 50.0,
        "joint2": -4.0,
        "finger_a_joint": 3.0,
    }
    for joint, n in expected.items():
        assert _entry(r, joint, joint) == n  # an actuator driving one joint is named by it
    assert r.nu == 5 and not r.undriven
    # effort limits on the actuator side: effort / |n|
    lim = dict(zip(r.actuator_names, r.effort_limits))
    assert lim["joint1"] == pytest.approx(10 / 50) and lim["joint2"] == pytest.approx(100 / 4)
    info = r.info()["actuators"]
    units = {a["joint"]: a["effort_limit_unit"].split(" (")[0] for a in info}
    assert units["joint2"] == "N" and units["joint1"] == "N·m"


def test_two_places_disagreeing_is_an_error(tmp_path):
    text = (DATA / "ros1_pr2_form.urdf").read_text()
    act = '<actuator name="joint1_motor">'
    text = text.replace(act, act + "<mechanicalReduction>7</mechanicalReduction>")
    (tmp_path / "r.urdf").write_text(text)
    with pytest.raises(TransmissionError, match="joint1_trans.*disagree"):
        mmdyn.load(tmp_path / "r.urdf")


def test_ros2_control_command_interfaces_are_actuators():
    r = mmdyn.load(DATA / "ros2_control.urdf")
    # joint1 through the ros2 transmission (n = -30), the others 1:1 from their command interface
    assert _entry(r, "joint1", "joint1") == -30.0
    for j in ("wheel_left_joint", "wheel_right_joint", "joint2", "finger_a_joint"):
        assert _entry(r, j, j) == 1.0
    assert "finger_b_joint" not in r.actuator_names  # state interface only (and a mimic)
    assert r.nu == 5 and not r.undriven
    assert "torque/force input" in r.info()["actuation"]["inputs"]  # velocity/position commands: torques too
    # the ROS 2 <param name="motor_inertia"> reflects as n² J
    m = r.model
    assert m.armature[m.idx_vs[m.getJointId("joint1")]] == pytest.approx(30.0**2 * 0.002)


def test_partial_transmissions_leave_named_undriven_velocities():
    r = mmdyn.load(DATA / "partial.urdf")
    assert r.actuator_names == ("wheel_left_joint", "wheel_right_joint")
    assert r.undriven == ("joint1", "joint2", "finger_a_joint")
    assert r.info()["actuation"]["undriven"] == list(r.undriven)
    with pytest.raises(UnderactuatedError, match="joint1.*actuators='all'"):
        require_actuated(r, "mmdyn track")
    from mmdyn.control import ArmLeaderFollower

    with pytest.raises(UnderactuatedError, match="ArmLeaderFollower"):
        ArmLeaderFollower(r, lambda t: None)
    ok = mmdyn.load(DATA / "partial.urdf", allow_underactuated=True)
    require_actuated(ok, "mmdyn track")
    full = mmdyn.load(DATA / "partial.urdf", actuators="all")
    assert not full.undriven and full.nu == 5
    assert set(full.actuator_names) == {"wheel_left_joint", "wheel_right_joint", "joint1", "joint2", "finger_a_joint"}


def test_cli_track_refuses_an_underactuated_robot(tmp_path, capsys):
    from mmdyn import cli

    code = cli.main(["track", str(DATA / "partial.urdf"), "--quick", "--out", str(tmp_path / "t"), "--no-progress"])
    assert code != 0
    assert "--actuators all" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_one_actuator_driving_several_joints_and_a_differential():
    r = mmdyn.load(DATA / "multi_joint.urdf")
    assert r.actuator_names.count("finger_a_joint_motor") == 1
    assert _entry(r, "finger_a_joint_motor", "finger_a_joint") == 1.0
    assert _entry(r, "finger_a_joint_motor", "finger_b_joint") == 0.5  # the mimic twin: n_a / n_b = 2 = multiplier
    # ros_control's differential: τ1 = n_j1 (n_a1 τ_a1 + n_a2 τ_a2), τ2 = n_j2 (n_a1 τ_a1 − n_a2 τ_a2)
    assert _entry(r, "arm_motor_1", "joint1") == 2 * 10 and _entry(r, "arm_motor_2", "joint1") == 2 * 20
    assert _entry(r, "arm_motor_1", "joint2") == 0.5 * 10 and _entry(r, "arm_motor_2", "joint2") == -0.5 * 20
    lim = dict(zip(r.actuator_names, r.effort_limits))
    assert lim["finger_a_joint_motor"] == pytest.approx(min(4 / 1, 4 / 0.5))
    assert lim["arm_motor_1"] == pytest.approx(min(10 / 20, 100 / 5))


def test_mimic_disagreement_names_both_joints(tmp_path):
    act = '<actuator name="finger_a_joint_motor"><mechanicalReduction>'
    text = (DATA / "multi_joint.urdf").read_text().replace(act + "0.5<", act + "1.5<")
    (tmp_path / "m.urdf").write_text(text)
    with pytest.raises(TransmissionError, match="finger_b_joint.*finger_a_joint.*multiplier"):
        mmdyn.load(tmp_path / "m.urdf")


def test_unknown_type_and_bad_reduction_are_errors(tmp_path):
    base = (DATA / "ros1_tiago_form.urdf").read_text()
    (tmp_path / "u.urdf").write_text(
        base.replace("transmission_interface/SimpleTransmission", "acme/MagicTransmission", 1)
    )
    with pytest.raises(TransmissionError, match="'acme/MagicTransmission'"):
        mmdyn.load(tmp_path / "u.urdf")
    for bad in ("0", "nan", "fast"):
        (tmp_path / "b.urdf").write_text(base.replace("<mechanicalReduction>50.0<", f"<mechanicalReduction>{bad}<"))
        with pytest.raises(MmdynError, match="joint1_trans"):
            mmdyn.load(tmp_path / "b.urdf")


def test_armature_and_joint_friction_switch_on_and_off():
    path = DATA / "ros1_tiago_form.urdf"
    on = mmdyn.load(path)
    off = mmdyn.load(path, armature=False, joint_damping=False, joint_friction=False)
    m = on.model
    i1 = m.idx_vs[m.getJointId("joint1")]
    assert m.armature[i1] == pytest.approx(50.0**2 * 0.001)  # n² J
    assert not np.any(off.model.armature) and off.dynamics.passive is None
    rng = np.random.default_rng(3)
    q, eta = on.neutral(), rng.standard_normal(on.n_eta)
    t_on, t_off = on.dynamics.terms(q, eta), off.dynamics.terms(q, eta)
    k1 = on.eta_names.index("joint1")
    assert t_on.D[k1, k1] - t_off.D[k1, k1] == pytest.approx(2.5)
    # damping d = 0.5 and smoothed Coulomb f = 0.2 on joint1: F = −d q̇ − f tanh(q̇/ε)
    expect = -0.5 * eta[k1] - 0.2 * np.tanh(eta[k1] / mmdyn.actuation.COULOMB_SMOOTHING)
    assert t_on.F[k1] == pytest.approx(expect)
    only_damping = mmdyn.load(path, joint_friction=False)
    assert only_damping.dynamics.terms(q, eta).F[k1] == pytest.approx(-0.5 * eta[k1])
    given = mmdyn.load(path, armature={"joint2": 0.3})
    assert given.model.armature[m.idx_vs[m.getJointId("joint2")]] == 0.3
    info = on.info()["actuation"]
    assert {a["joint"] for a in info["armature"]} == {"joint1"}
    assert {f["joint"] for f in info["joint_friction"]} == {"joint1", "joint2"}


def test_joint_friction_derivatives_match_finite_differences():
    r = mmdyn.load(DATA / "ros1_tiago_form.urdf", armature=False)
    from mmdyn.reduction.derivatives import ReducedDerivatives

    rng = np.random.default_rng(5)
    q, eta, tau = r.neutral(), 0.05 * rng.standard_normal(r.n_eta), rng.standard_normal(r.nu)
    d_eta = ReducedDerivatives(r.dynamics)(q, eta, tau).deta
    h = 1e-7
    fd = np.column_stack(
        [
            (r.dynamics.eta_dot(q, eta + h * e, tau) - r.dynamics.eta_dot(q, eta - h * e, tau)) / (2 * h)
            for e in np.eye(r.n_eta)
        ]
    )
    assert np.max(np.abs(d_eta - fd)) < 1e-5 * max(1.0, float(np.max(np.abs(fd))))


def _erd(path: str) -> Path:
    from example_robot_data.robots_loader import getModelPath

    return Path(getModelPath(path)) / path


def test_pr2_applies_its_mechanical_reductions():
    import xml.etree.ElementTree as ET

    path = _erd("pr2_description/urdf/pr2.urdf")
    with pytest.warns(UserWarning, match="not physically valid"):
        r = mmdyn.load(path, base="planar")
    root = ET.parse(path).getroot()
    checked = 0
    for t in root.findall("transmission"):
        if t.get("type") != "SimpleTransmission":
            continue
        joint = t.find("joint").get("name")
        if not r.model.existJointName(joint):
            continue  # erd's PR2 makes its casters fixed
        assert _entry(r, joint, joint) == float(t.findtext("mechanicalReduction"))
        checked += 1
    assert checked >= 13 and _entry(r, "torso_lift_joint", "torso_lift_joint") == -52143.33
    # the differential wrist: τ_flex = n_f (n_r τ_r − n_l τ_l)
    assert _entry(r, "r_wrist_r_motor", "r_wrist_flex_joint") == pytest.approx(-60.1714285714)
    assert r.info()["actuation"]["unsupported_transmissions"][0]["type"] == "PR2GripperTransmission"
    assert set(r.undriven) == {"r_gripper_l_finger_joint", "l_gripper_l_finger_joint"}


def test_tiago_hand_motors_drive_several_joints():
    r = mmdyn.load("tiago")
    assert r.nu == 15 and r.n_eta == 48
    k = r.actuator_names.index("hand_mrl_motor")
    assert np.count_nonzero(r.B[:, k]) == 22
    assert len(r.undriven) == 33


REF = os.environ.get("MMDYN_TIAGO_REFERENCE", "/tmp/act6/tiago_ref.npz")


@pytest.mark.skipif(not Path(REF).is_file(), reason="reference npz of the code before issue 24 item 2 not present")
def test_tiago_without_the_new_terms_equals_the_reference():
    """The reduced dynamics of TIAGo with armature and joint friction off equal those computed
    by the code before this change (saved with /tmp/act6/ref.py on main, not committed)."""
    ref = np.load(REF)
    r = mmdyn.load("tiago", armature=False, joint_damping=False, joint_friction=False)
    worst = 0.0
    for k in range(5):
        t = r.dynamics.terms(ref[f"q{k}"], ref[f"eta{k}"])
        for key, val in (("D", t.D), ("h", t.h), ("G", t.G), ("C", t.C)):
            worst = max(worst, float(np.max(np.abs(val - ref[f"{key}{k}"]))))
    assert worst <= 1e-12


def test_papers_robots_have_no_new_terms():
    for name in ("diff", "omni"):
        r = mmdyn.load(name)
        assert not np.any(r.model.armature) and r.dynamics.passive is None and not r.undriven
        assert r.dynamics.fast is not None


def test_ros1_transmission_beside_ros2_control_is_one_actuator(tmp_path):
    """TurtleBot3's OpenMANIPULATOR-X: a ROS 1 ``<transmission>`` (for Gazebo) and a
    ``<ros2_control>`` command interface on the same joint are one actuator, and a
    ``<ros2_control>`` joint declared a mimic (``<param name="mimic">``) is none."""
    text = (DATA / "ros2_control.urdf").read_text()
    ros1 = (
        '<transmission name="joint2_gazebo_trans"><type>transmission_interface/SimpleTransmission</type>'
        '<joint name="joint2"><hardwareInterface>PositionJointInterface</hardwareInterface></joint>'
        '<actuator name="joint2_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>'
    )
    text = text.replace("<ros2_control ", ros1 + "<ros2_control ")
    b = '<joint name="finger_b_joint"><state_interface name="position"/></joint>'
    assert b in text
    text = text.replace(
        b,
        '<joint name="finger_b_joint"><param name="mimic">finger_a_joint</param><param name="multiplier">2</param>'
        '<command_interface name="position"/><state_interface name="position"/></joint>',
    )
    (tmp_path / "r.urdf").write_text(text)
    r = mmdyn.load(tmp_path / "r.urdf")
    assert r.nu == 5 and not r.undriven
    assert sorted(r.actuator_names) == sorted(
        ["wheel_left_joint", "wheel_right_joint", "joint1", "joint2", "finger_a_joint"]
    )
    assert np.count_nonzero(_col(r, "joint2")) == 1 and _entry(r, "joint2", "joint2") == 1.0
    assert not np.any(_col(r, "finger_b_joint"))
