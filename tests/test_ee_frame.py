"""``ee_frame=``: the end-effector frame by name, else the documented guess
(mmdyn.description.end_effector), and where it is used (traces, ``mmdyn track``, ``mmdyn info``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.cases.runs import ee_positions
from mmdyn.description.end_effector import choose_end_effector
from mmdyn.exceptions import FrameNotFoundError, MmdynError

SKID = Path(__file__).parent / "data" / "skid_arm.urdf"


def test_unknown_frame_names_it_and_suggests_close_ones(tiago):
    with pytest.raises(FrameNotFoundError) as exc:
        choose_end_effector(tiago.model, "arm_tol_link")
    msg = str(exc.value)
    assert "'arm_tol_link'" in msg and "'arm_tool_link'" in msg and "--ee-frame" in msg
    assert isinstance(exc.value, MmdynError)
    with pytest.raises(FrameNotFoundError, match=r"no frame named 'wrist'.*Close candidates: .*'end_effector'"):
        mmdyn.load("diff", ee_frame="wrist")  # no close spelling: the link frames are listed instead


def test_unknown_frame_on_the_cli_is_one_line_and_status_2(capsys):
    from mmdyn.cli import main

    assert main(["info", str(SKID), "--base", "skid", "--ee-frame", "tool_lnk"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "'tool_lnk'" in err and "'tool_link'" in err and "Traceback" not in err


def test_default_guess_on_tiago_and_the_papers_robots(tiago):
    assert (tiago.ee_frame, tiago.ee_frame_how.split(":")[0]) == ("hand_grasping_frame", "guessed")
    for name in ("diff", "omni"):
        r = mmdyn.load(name)
        assert r.ee_frame == "end_effector" and "'end_effector'" in r.ee_frame_how
    skid = mmdyn.load(SKID, base="skid")
    assert skid.ee_frame == "tool_link"
    chosen = mmdyn.load(SKID, base="skid", ee_frame="forearm_link")
    assert (chosen.ee_frame, chosen.ee_frame_how) == ("forearm_link", "given (ee_frame=)")


def test_fallback_is_the_last_frame_of_the_longest_chain():
    """No frame named like an end effector: the deepest link frame (here c, 3 joints deep, not
    the 1-joint-deep side link)."""
    model = pin.Model()
    parent, frame = 0, 0
    for k, name in enumerate(("a", "b", "c")):
        parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([0.1 * k, 0, 0])), f"j{k}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
        frame = model.addBodyFrame(name, parent, pin.SE3.Identity(), frame)
    side = model.addJoint(0, pin.JointModelRY(), pin.SE3.Identity(), "js")
    model.addBodyFrame("side", side, pin.SE3.Identity(), 0)
    name, how = choose_end_effector(model)
    assert name == "c" and "longest chain (3 joints)" in how


def test_chosen_frame_is_the_one_traced_by_track(tmp_path):
    from mmdyn.apps.track.track import track

    robot = mmdyn.load(SKID, base="skid", ee_frame="forearm_link")
    s = track(robot, path="circle", t_final=0.3, dt=0.01, out=tmp_path / "t")
    assert s["ee_frame"] == "forearm_link" and s["ee_frame_how"] == "given (ee_frame=)"
    data = np.load(tmp_path / "t" / "track.npz")
    rows, ee = data["ee_rows"], data["ee"]
    model, d = robot.model, robot.model.createData()
    fid = model.getFrameId("forearm_link")
    for k in rows[:: max(1, len(rows) // 5)]:
        pin.framesForwardKinematics(model, d, data["q"][k])
        np.testing.assert_allclose(ee[np.flatnonzero(rows == k)[0]], d.oMf[fid].translation, atol=1e-12)
    # the default frame (tool_link) traces another path: the option is not ignored
    _, default = ee_positions(mmdyn.load(SKID, base="skid"), data["q"][rows])
    assert np.abs(default - ee).max() > 1e-3
    assert "frame `forearm_link`" in (tmp_path / "t" / "report.md").read_text()


def test_the_papers_traces_are_unchanged(diff, omni, rng):
    """The papers' figures trace ``end_effector``: the default gives the same numbers, bit for bit."""
    for robot in (diff, omni):
        qs = np.array([robot.random_state(rng)[0] for _ in range(5)])
        a, b = ee_positions(robot, qs), ee_positions(robot, qs, "end_effector")
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_info_shows_the_frame_and_how(capsys):
    from mmdyn.cli import main

    assert main(["info", str(SKID), "--base", "skid", "--ee-frame", "upper_arm_link"]) == 0
    assert "end effector: upper_arm_link (given (ee_frame=))" in capsys.readouterr().out
    assert main(["info", str(SKID), "--base", "skid", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["end_effector"]["frame"] == "tool_link" and "tool_link" in info["frames"]
