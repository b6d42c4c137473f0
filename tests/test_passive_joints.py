"""Passive joints on the wheel path: locked suspension, ``<mimic>`` joints, passive casters.

* erd's ``tiago_dual`` (its drive wheels hang from passive prismatic suspension joints,
  ±5 mm) and ``tests/data/caster_mimic.urdf`` (the same on a small base, plus one
  off-centred caster and a mimic chain) load; the suspension is locked at its zero (or
  at ``lock_joints=``) and ``info()`` says so;
* at seeded random states: D̄ symmetric (1e-12 relative) and positive definite; A S = 0
  (1e-12); every drive wheel's contact-point velocity from Pinocchio's joint velocities
  (LOCAL_WORLD_ALIGNED, r below the centre) vanishes, rolling and lateral (1e-12 of the
  state's speed);
* unforced RK4 motion (tree coordinates) conserves T + V: halving dt divides the drift
  by 16 (accepted: 11 to 22);
* mimic joints follow their primary in position (``close``) and velocity (v = S η), to
  1e-12; tiago_pro's gripper fingers are mimic joints of the two finger motors;
* passive casters (``casters="rolling"``, the default): every caster wheel's contact
  point is at rest (1e-12 of the state's speed), the swivel and spin rates follow from
  the base twist and β, Ṡ equals a central difference of S along the motion (1e-6
  relative), the casters' inertia is in D̄ (D̄ differs from the locked model's);
* bad input: a mimic loop, a mimic of a missing joint — errors naming both joints; a
  zero-offset caster — an error naming the joints and the geometry.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import CasterGeometryError, MimicError, MmdynError

from .helpers import energy_drift, random_states

DATA = Path(__file__).parent / "data"
SMALL = DATA / "caster_mimic.urdf"


TIAGO_DUAL = "tiago_dual"  # built-in: erd's tiago_description/robots/tiago_dual.urdf

CASES = {
    "tiago_dual": (TIAGO_DUAL, {}),
    "small": (SMALL, {}),
}


@pytest.fixture(scope="module")
def robots():
    return {key: mmdyn.load(path, **kw) for key, (path, kw) in CASES.items()}


@pytest.fixture(params=list(CASES), scope="module")
def robot(request, robots):
    return robots[request.param]


# ---------------------------------------------------------------------------- suspension


def test_tiago_dual_loads_with_its_suspension_locked(robots):
    r = robots["tiago_dual"]
    assert r.base_kind == "differential"
    assert set(r.wheel_joints) == {"wheel_left_joint", "wheel_right_joint"}
    assert len(r.casters) == 4 and all(abs(c.offset - 0.016) < 1e-12 for c in r.casters)
    for n in ("suspension_left_joint", "suspension_right_joint"):
        assert not r.model.existJointName(n)
        assert r.locked_joints[n][0] == 0.0
    info = r.info()
    locked = {e["joint"]: e for e in info["locked_joints"]}
    assert "suspension" in locked["suspension_left_joint"]["reason"]
    assert locked["suspension_left_joint"]["position"] == 0.0
    assert abs(info["base"]["half_track_m"] - 0.2022) < 1e-12
    assert "locked before building the model: suspension_right_joint at 0 (passive suspension)" in info["base"]["found"]


def test_lock_position_is_the_stated_one():
    with pytest.warns(UserWarning, match="cylinder radius 0.1 m differs from its height"):
        r = mmdyn.load(SMALL, lock_joints={"suspension_left_joint": -0.003})
    w = {w.joint: w for w in r.wheels}
    assert abs(w["wheel_left_joint"].position[2] - (0.1 - 0.003)) < 1e-12
    assert abs(w["wheel_right_joint"].position[2] - 0.1) < 1e-12
    assert r.locked_joints["suspension_left_joint"][0] == -0.003
    with pytest.raises(mmdyn.exceptions.JointNotFoundError, match="no_such_joint"):
        mmdyn.load(SMALL, lock_joints={"no_such_joint": 0.0})
    with pytest.raises(MmdynError, match="suspension='bogus'.*'lock'.*'passive'"):
        mmdyn.load(SMALL, suspension="bogus")


def test_Dbar_is_symmetric_positive_definite_and_A_S_vanishes(robot):
    for q, eta in random_states(robot, 4, seed=1):
        t = robot.reduced(q, eta)
        assert np.abs(t.D - t.D.T).max() <= 1e-12 * np.abs(t.D).max()
        assert np.linalg.eigvalsh(t.D)[0] > 0
        assert np.abs(robot.A(q) @ robot.S(q)).max(initial=0.0) < 1e-12
        assert np.linalg.matrix_rank(robot.S(q)) == robot.n_eta


def test_drive_wheels_roll_without_slipping(robot):
    model = robot.model
    data = model.createData()
    for q, eta in random_states(robot, 4, seed=2):
        v = robot.v(q, eta)
        pin.forwardKinematics(model, data, q, v)
        speed = max(1.0, np.abs(v).max())
        for w in robot.wheels:
            j = model.getJointId(w.joint)
            vel = pin.getVelocity(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            assert abs(data.oMi[j].translation[2] - w.radius) < 1e-9
            vc = vel.linear + np.cross(vel.angular, [0.0, 0.0, -w.radius])
            assert np.abs(vc).max() < 1e-12 * speed, (w.joint, vc)


ENERGY = {"tiago_dual": (0.2, 0.01), "small": (0.5, 0.01)}


@pytest.mark.parametrize("key", list(ENERGY))
def test_unforced_motion_conserves_energy_to_fourth_order(robots, key):
    robot = robots[key]
    q0, eta0 = random_states(robot, 1, seed=5, velocity_scale=0.5)[0]
    t_end, dt = ENERGY[key]
    e1 = energy_drift(robot, q0, eta0, t_end, dt)
    e2 = energy_drift(robot, q0, eta0, t_end, dt / 2)
    assert e1 < 1e-3
    assert 11.0 < e1 / e2 < 22.0, (e1, e2)


# ---------------------------------------------------------------------------- mimic


def _q_of(robot, q, name):
    j = robot.model.getJointId(name)
    i = robot.model.idx_qs[j]
    return q[i] if robot.model.nqs[j] == 1 else np.arctan2(q[i + 1], q[i])


def _v_of(robot, v, name):
    return v[robot.model.idx_vs[robot.model.getJointId(name)]]


@pytest.mark.parametrize("key", ["small", "tiago_pro"])
def test_mimic_joints_follow_their_primary(robots, key):
    robot = robots[key] if key in robots else mmdyn.load("tiago_pro", base="mecanum")
    assert robot.mimic_joints
    for dep, (primary, _, _) in robot.mimic_joints.items():
        assert dep not in robot.independent_joints and primary in robot.independent_joints
        assert dep not in robot.eta_names
    for q, eta in random_states(robot, 4, seed=3):
        v = robot.v(q, eta)
        for dep, (primary, m, c) in robot.mimic_joints.items():
            assert abs(_q_of(robot, q, dep) - (m * _q_of(robot, q, primary) + c)) < 1e-12
            assert abs(_v_of(robot, v, dep) - m * _v_of(robot, v, primary)) < 1e-12
    roles = {j["name"]: j["role"] for j in robot.info()["joints"]}
    for dep, (primary, _, _) in robot.mimic_joints.items():
        assert roles[dep].startswith(f"mimic of {primary!r}")


def test_mimic_chain_resolves_onto_the_first_primary(robots):
    r = robots["small"]
    assert r.mimic_joints["finger_b_joint"] == ("finger_a_joint", -1.0, 0.1)
    assert r.mimic_joints["finger_c_joint"] == ("finger_a_joint", -0.5, 0.05)
    q = r.configuration(joints={"finger_a_joint": 0.3})
    assert abs(_q_of(r, q, "finger_b_joint") - (-0.3 + 0.1)) < 1e-15
    assert abs(_q_of(r, q, "finger_c_joint") - 0.5 * (-0.3 + 0.1)) < 1e-15


def test_tiago_pro_gripper_fingers_are_mimic_joints():
    r = mmdyn.load("tiago_pro", base="mecanum")
    primaries = {p for p, _, _ in r.mimic_joints.values()}
    assert primaries == {"gripper_left_finger_joint", "gripper_right_finger_joint"}
    assert len(r.mimic_joints) == 10


def _edited(tmp_path, old, new):
    text = SMALL.read_text()
    assert old in text
    path = tmp_path / "edited.urdf"
    path.write_text(text.replace(old, new))
    return path


def test_a_mimic_loop_names_both_joints(tmp_path):
    path = _edited(
        tmp_path,
        '<limit lower="-1" upper="1" effort="2" velocity="2"/>',
        '<limit lower="-1" upper="1" effort="2" velocity="2"/><mimic joint="finger_b_joint"/>',
    )
    with pytest.raises(MimicError, match="mimic loop.*finger_a_joint.*finger_b_joint"):
        mmdyn.load(path)


def test_a_mimic_of_a_missing_joint_names_both_joints(tmp_path):
    path = _edited(tmp_path, '<mimic joint="finger_a_joint"', '<mimic joint="finger_z_joint"')
    with pytest.raises(MimicError, match="'finger_b_joint' mimics joint 'finger_z_joint', which is not a joint"):
        mmdyn.load(path)


# ---------------------------------------------------------------------------- casters


def test_caster_contact_points_do_not_move(robot):
    model = robot.model
    data = model.createData()
    assert robot.casters
    for q, eta in random_states(robot, 4, seed=4):
        v = robot.v(q, eta)
        pin.forwardKinematics(model, data, q, v)
        speed = max(1.0, np.abs(v).max())
        for c in robot.casters:
            j = model.getJointId(c.wheel)
            vel = pin.getVelocity(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            assert abs(data.oMi[j].translation[2] - c.radius) < 1e-9
            vc = vel.linear + np.cross(vel.angular, [0.0, 0.0, -c.radius])
            assert np.abs(vc).max() < 1e-12 * speed, (c.wheel, vc)
            # and the caster does turn and spin when the base moves
            if np.abs(v[:3]).max() > 0.1:
                assert abs(v[c.wheel_v]) > 1e-6


def test_caster_Sdot_is_the_derivative_of_S_along_the_motion(robot):
    h = 1e-6
    for q, eta in random_states(robot, 3, seed=6):
        v = robot.v(q, eta)
        fd = (robot.S(pin.integrate(robot.model, q, v * h)) - robot.S(pin.integrate(robot.model, q, -v * h))) / (2 * h)
        Sd = robot.Sdot(q, eta)
        assert np.abs(Sd - fd).max() < 1e-6 * max(1.0, np.abs(Sd).max())


def test_caster_inertia_is_counted(robots):
    rolling = robots["small"]
    locked = mmdyn.load(SMALL, casters="lock")
    assert "caster_swivel_joint" in locked.locked_joints and not locked.casters
    q_r, q_l = rolling.neutral(), locked.neutral()
    D_r = rolling.reduced(q_r, rolling.zero_velocity()).D
    D_l = locked.reduced(q_l, locked.zero_velocity()).D
    assert abs(rolling.total_mass - locked.total_mass) < 1e-12
    # the caster wheel spins at v/r: its spin inertia adds I_spin / r² to the forward mass
    assert D_r[0, 0] - D_l[0, 0] > 0.5 * 3.1e-4 / 0.05**2
    roles = {j["name"]: j["role"] for j in rolling.info()["joints"]}
    assert roles["caster_swivel_joint"].startswith("passive caster swivel (trail d = 0.04 m, radius r = 0.05 m")
    assert "caster_wheel_joint" in rolling.dependent_joints


def test_forward_derivatives_run_through_the_finite_difference_fallback(robots):
    r = robots["small"]
    q, eta = random_states(r, 1, seed=7)[0]
    tau = np.linspace(-1.0, 1.0, r.nu)
    out = r.eta_dot_derivatives(q, eta, tau)
    assert np.abs(out.eta_dot - r.eta_dot(q, eta, tau)).max() < 1e-10
    h = 1e-6
    fd = np.column_stack(
        [(r.eta_dot(q, eta + h * e, tau) - r.eta_dot(q, eta - h * e, tau)) / (2 * h) for e in np.eye(r.n_eta)]
    )
    assert np.abs(out.deta - fd).max() < 1e-6 * max(1.0, np.abs(fd).max())


def test_a_zero_offset_caster_names_the_joints_and_the_geometry(tmp_path):
    path = _edited(tmp_path, '<origin xyz="-0.04 0 -0.07"/>', '<origin xyz="0 0 -0.07"/>')
    with pytest.raises(
        CasterGeometryError, match="'caster_swivel_joint' \\(swivel\\) / 'caster_wheel_joint' \\(wheel\\).*trail d = 0"
    ):
        mmdyn.load(path)
    assert mmdyn.load(path, casters="lock").locked_joints["caster_wheel_joint"][0] == 0.0


def test_cli_casters_and_lock_joint_flags(capsys):
    """`--casters lock` and `--lock-joint J=V` reach mmdyn.load; bad values are one line."""
    import json

    from mmdyn.cli import main

    assert main(["info", str(SMALL), "--json"]) == 0
    rolling = json.loads(capsys.readouterr().out)
    assert rolling["casters"] and not any(lk["reason"].startswith("--") for lk in rolling["locked_joints"])
    assert main(["info", str(SMALL), "--casters", "lock", "--json"]) == 0
    locked = json.loads(capsys.readouterr().out)
    assert not locked["casters"] and rolling["nv"] > locked["nv"]
    joint = rolling["locked_joints"][0]["joint"]
    assert main(["info", str(SMALL), "--lock-joint", f"{joint}=0.002", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {"joint": joint, "position": 0.002} in [
        {k: lk[k] for k in ("joint", "position")} for lk in info["locked_joints"]
    ]
    assert main(["info", str(SMALL)]) == 0
    text = capsys.readouterr().out
    assert "caster " in text and "locked: " in text and "mimic: " in text
    with pytest.raises(SystemExit):
        main(["info", str(SMALL), "--lock-joint", "no-value"])
    assert "give JOINT=VALUE" in capsys.readouterr().err
