"""``robot.joint_table()``: every joint's q, v, η and τ indices and every actuator's joints,
reductions and limits on both sides, checked against the robot's own model, S and B."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.cli import main

DATA = Path(__file__).parent / "data"


def _erd(path: str) -> Path:
    from example_robot_data.robots_loader import getModelPath

    return Path(getModelPath(path)) / path


def _consistent(robot: mmdyn.MobileManipulator, seed: int) -> mmdyn.jointtable.JointTable:
    """The table agrees with the model (q, v), S (η) and B (τ, reductions) of ``robot``."""
    table = robot.joint_table()
    model = robot.model
    rows = [r for r in table.joints if r.type != "locked"]
    assert [r.name for r in rows] == list(model.names[1:])  # Pinocchio order, the root first
    assert sorted(i for r in rows for i in r.q) == list(range(model.nq))
    assert sorted(i for r in rows for i in r.v) == list(range(model.nv))
    for r in rows:
        j = model.getJointId(r.name)
        assert r.q[0] == model.idx_qs[j] and len(r.q) == model.nqs[j] and r.v[0] == model.idx_vs[j]
    # η: a joint's own entries are its rate (S's row = the unit vector), every η index once
    q, _ = robot.random_state(np.random.default_rng(seed))
    S = robot.S(q)
    assert sorted(k for r in rows for k in r.eta) == list(range(robot.n_eta))
    for r in rows[1:]:
        for v, k in zip(r.v, r.eta):
            assert S[v, k] == 1.0 and robot.eta_names[k].split("[")[0] == r.name
    # τ: the table's (actuator, reduction) pairs are exactly B's non-zero entries
    B = np.zeros_like(robot.B)
    for r in rows[1:]:
        for k, n in r.tau:
            B[r.v[0], k] = n
    for a in table.actuators:  # base='planar': actuators on the root's v entries
        for j, n in a.drives:
            if j.startswith(rows[0].name + "["):
                B[int(j.split("[")[1][:-1]), a.index] = n
    assert np.array_equal(B, robot.B)
    for a in table.actuators:
        assert a.name == robot.actuator_names[a.index]
        limits = [lim / abs(n) for (_, n), lim in zip(a.drives, a.joint_effort_limits) if lim is not None]
        assert a.effort_limit == (min(limits) if limits else None)
    json.dumps(table.to_dict())  # JSON-able (no inf, no numpy)
    return table


def test_tiago_tau_runs_in_transmission_order_and_the_table_says_so():
    robot = mmdyn.load("tiago")
    t = _consistent(robot, 1)
    assert [a.name for a in t.actuators[5:9]] == ["arm_5_joint", "arm_6_motor", "arm_7_motor", "arm_1_joint"]
    assert t.joint("arm_1_joint").tau == ((8, 1.0),)  # τ index 8, η index 5: three orders
    assert t.joint("arm_1_joint").eta == (5,) and t.joint("arm_1_joint").v == (4,)
    assert t.joint("arm_6_joint").tau == ((6, -1.0), (7, 1.0))  # the wrist's differential
    torso = t.joint("torso_lift_joint")
    assert (torso.type, torso.position_unit, torso.effort_unit, torso.effort_limit) == ("prismatic", "m", "N", 2000.0)
    assert t.actuator("torso_lift_joint").effort_unit == "N"
    assert t.joint("arm_1_joint").effort_unit == "N·m" and t.joint("arm_1_joint").position_unit == "rad"
    wheel = t.joint("wheel_left_joint")
    assert wheel.eta == () and wheel.status.startswith("wheel") and len(wheel.q) == 2
    assert t.joint("root_joint").eta == (0, 1) and robot.eta_names[:2] == ("v", "omega")


def test_pr2_reductions_and_limits_on_both_sides():
    with pytest.warns(UserWarning, match="not physically valid"):
        robot = mmdyn.load(_erd("pr2_description/urdf/pr2.urdf"), base="planar")
    t = _consistent(robot, 2)
    torso = t.actuator("torso_lift_motor") if "torso_lift_motor" in robot.actuator_names else None
    torso = torso or next(a for a in t.actuators if a.drives[0][0] == "torso_lift_joint")
    (joint, n), lim = torso.drives[0], torso.joint_effort_limits[0]
    assert joint == "torso_lift_joint" and n == -52143.33 and torso.effort_unit == "N"
    assert torso.effort_limit == pytest.approx(lim / 52143.33, rel=1e-15)  # actuator side = joint side / |n|
    wrist = t.actuator("r_wrist_r_motor")
    assert [j for j, _ in wrist.drives] == ["r_wrist_flex_joint", "r_wrist_roll_joint"]
    assert wrist.drives[0][1] == pytest.approx(-60.1714285714)
    text = t.text()
    assert "-52143.3" in text and "r_wrist_r_motor" in text


def test_a_mimic_robot_with_casters_and_locked_suspension():
    robot = mmdyn.load(str(DATA / "caster_mimic.urdf"))
    t = _consistent(robot, 3)
    b = t.joint("finger_b_joint")
    assert b.eta == () and b.tau == () and b.status.startswith("mimic of finger_a_joint")
    assert t.joint("caster_swivel_joint").status.startswith("passive caster swivel")
    lock = t.joint("suspension_left_joint")
    assert lock.type == "locked" and lock.q == () and "locked at 0" in lock.status


def test_info_prints_the_table_and_json_carries_it(capsys):
    assert main(["info", "tiago"]) == 0
    out = capsys.readouterr().out
    assert "joint table" in out and "arm_6_motor" in out and "limit (actuator side)" in out
    assert main(["info", "tiago", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    rows = {r["name"]: r for r in info["joint_table"]["joints"]}
    assert rows["arm_1_joint"]["tau"] == [[8, 1.0]] and rows["torso_lift_joint"]["effort_unit"] == "N"
