"""Geometry as real files have it (issue 24, item 3): rounded axles, dropped wheel candidates
named with why, base-kind hints from the wheels' geometry, an end-effector guess that skips
collision helpers, casters and wheels."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.reduction.wheels import AXLE_TILT_TOLERANCE

_INERTIA = '<inertial><mass value="{m}"/><inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial>'


def _link(name: str, m: float = 1.0, i: float = 0.01, extra: str = "") -> str:
    return f'<link name="{name}">{_INERTIA.format(m=m, i=i)}{extra}</link>'


def _wheel(name: str, xyz: str, rpy: str, axis: str = "0 0 1", kind: str = "continuous") -> str:
    limit = '<limit lower="-1" upper="1" effort="10" velocity="1"/>' if kind == "revolute" else ""
    return _link(
        f"{name}_link",
        extra='<collision><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision>',
    ) + (
        f'<joint name="{name}" type="{kind}"><parent link="base_link"/><child link="{name}_link"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def _arm(extra: str = "") -> str:
    return (
        _link("arm_link") + '<joint name="arm_joint" type="revolute"><parent link="base_link"/><child link="arm_link"/>'
        '<origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>'
        + extra
    )


def _urdf(tmp_path, body: str, name: str = "real") -> str:
    path = tmp_path / f"{name}.urdf"
    path.write_text(f'<?xml version="1.0"?><robot name="{name}">{_link("base_link", 10.0, 0.2)}{body}</robot>')
    return str(path)


def _diff(
    tmp_path, left_rpy: str = "-1.57 0 0", right_rpy: str = "-1.57 0 0", name: str = "diff_real", right_axis="0 0 1"
) -> str:
    wheels = _wheel("left_wheel_joint", "0 0.2 0.1", left_rpy)
    wheels += _wheel("right_wheel_joint", "0 -0.2 0.1", right_rpy, right_axis)
    return _urdf(tmp_path, _arm() + wheels, name)


# ---------------------------------------------------------------------------- item 1: rounded axles


def test_rounded_axles_load_with_the_exact_horizontal_axle_and_a_warning(tmp_path):
    # 8e-4 and 1.6e-3 rad off horizontal (the right axle: +y turned about x by "3.14")
    path = _diff(tmp_path, "-1.57 0 0", "3.14 0 0", right_axis="0 1 0")
    with pytest.warns(mmdyn.MmdynWarning) as rec:
        robot = mmdyn.load(path)
    text = " | ".join(str(w.message) for w in rec)
    assert "wheel 'left_wheel_joint': its axle is tilted 0.000796 rad" in text
    assert "wheel 'right_wheel_joint': its axle is tilted 0.00159 rad" in text
    assert robot.base_kind == "differential" and robot.wheel_joints == ("left_wheel_joint", "right_wheel_joint")
    for w in robot.wheels:
        assert w.axis[2] == 0.0 and abs(np.linalg.norm(w.axis) - 1.0) < 1e-15
        np.testing.assert_allclose(np.abs(w.axis), [0, 1, 0], atol=0)
    # the same robot with exact axles has the same base map
    exact = mmdyn.load(_diff(tmp_path, "-1.5707963267948966 0 0", "3.141592653589793 0 0", "diff_exact", "0 1 0"))
    q, eta = exact.random_state(np.random.default_rng(0))
    np.testing.assert_allclose(robot.reduction.S(q), exact.reduction.S(q), atol=1e-15)


def test_explicit_wheel_joints_accept_a_rounded_axle(tmp_path):
    path = _diff(tmp_path)
    with (
        pytest.warns(mmdyn.MmdynWarning, match="'left_wheel_joint': its axle is tilted 0.000796 rad"),
        pytest.warns(mmdyn.MmdynWarning, match="'right_wheel_joint': its axle is tilted 0.000796 rad"),
    ):
        robot = mmdyn.load(path, base="differential", wheel_joints=["left_wheel_joint", "right_wheel_joint"])
    assert robot.wheel_joints == ("left_wheel_joint", "right_wheel_joint")


def test_a_tilted_axle_is_refused_naming_the_wheel_and_its_angle(tmp_path):
    assert AXLE_TILT_TOLERANCE == 5e-3
    path = _diff(tmp_path, "-1.55 0 0", "-1.5707963267948966 0 0", "diff_tilted")  # 0.0208 rad
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(path, base="differential", wheel_joints=["left_wheel_joint", "right_wheel_joint"])
    msg = str(err.value)
    assert len(msg.splitlines()) == 1
    assert "wheel joint 'left_wheel_joint'" in msg and "tilted 0.0208 rad (1.19°)" in msg and "rpy" in msg
    # found from the model: the tilted joint is no wheel, and the error says why
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert "cannot find the wheel joints" in msg
    assert "left_wheel_joint: axle tilted 0.0208 rad (1.19°) from horizontal (> 0.005 rad)" in msg


# ---------------------------------------------------------------------------- item 2: why a joint is no wheel


def test_cannot_find_the_wheels_names_each_dropped_candidate_and_why(tmp_path):
    body = (
        _arm()
        + _wheel("left_wheel_joint", "0 0.2 0.1", "-1.5707963267948966 0 0", kind="revolute")
        + _wheel("right_wheel_joint", "0 -0.2 0.1", "-1.52 0 0")
        + _link("roller_link")
        + '<joint name="roller_joint" type="continuous"><parent link="arm_link"/><child link="roller_link"/>'
        '<origin xyz="0.1 0 0"/><axis xyz="0 1 0"/></joint>'
    )
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(_urdf(tmp_path, body, "no_wheels"))
    msg = str(err.value)
    assert len(msg.splitlines()) == 1
    assert "cannot find the wheel joints" in msg and "on the base body: none" in msg
    assert "left_wheel_joint: not continuous (revolute with limits)" in msg
    assert "right_wheel_joint: axle tilted 0.0508 rad (2.91°) from horizontal (> 0.005 rad)" in msg
    assert "roller_joint: not on the base body (hangs from 'arm_joint')" in msg
    assert "arm_joint:" not in msg.split("joints of the model")[0]  # a vertical revolute joint is no candidate
    assert "Pass wheel_joints=[...] and base=KIND" in msg


# ---------------------------------------------------------------------------- item 3: kinds that fit the wheels


def test_four_unnamed_wheels_suggest_the_kinds_their_geometry_fits(tmp_path):
    from pathlib import Path

    skid = Path(__file__).parent / "data" / "skid_arm.urdf"
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(skid)
    msg = str(err.value)
    assert len(msg.splitlines()) == 1
    assert "their axles are parallel with 2 wheels on each side: base='skid' (standard wheels) or base='mecanum'" in msg
    # an X-drive: four omniwheels at the corners, axles radial (at ±45° to x)
    corners = [("fl", 0.2, 0.2, -45), ("fr", 0.2, -0.2, 45), ("rl", -0.2, 0.2, 45), ("rr", -0.2, -0.2, -45)]
    body = _arm() + "".join(
        _wheel(f"{n}_joint", f"{x} {y} 0.1", f"0 0 {float(np.radians(yaw))!r}", axis="0 1 0")
        for n, x, y, yaw in corners
    )
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(_urdf(tmp_path, body, "xdrive"))
    msg = str(err.value)
    assert "4 wheel joints ['fl_joint', 'fr_joint', 'rl_joint', 'rr_joint']" in msg
    assert "their axles are not parallel (at 45°, 135°, 135°, 45° to the base x axis): omniwheels, base='omni'" in msg
    assert "base='swedish' with roller_angle_deg" in msg and "'planar'" in msg
    robot = mmdyn.load(_urdf(tmp_path, body, "xdrive"), base="omni")
    assert robot.base_kind == "omni"


# ---------------------------------------------------------------------------- item 4: the end-effector guess


def test_the_end_effector_guess_skips_collision_helpers_wheels_and_casters(tmp_path):
    helpers = (
        _link("arm_link_sc")
        + '<joint name="arm_sc_joint" type="fixed"><parent link="arm_link"/><child link="arm_link_sc"/></joint>'
        + _link("arm_collision_box")
        + '<joint name="arm_box_joint" type="fixed"><parent link="arm_link"/><child link="arm_collision_box"/></joint>'
    )
    caster = (
        _link("caster_swivel_link") + '<joint name="caster_swivel_joint" type="continuous"><parent link="base_link"/>'
        '<child link="caster_swivel_link"/><origin xyz="-0.3 0 0.1"/><axis xyz="0 0 1"/></joint>'
        + _link(
            "caster_wheel_link",
            extra='<collision><geometry><cylinder radius="0.05" length="0.02"/></geometry></collision>',
        )
        + '<joint name="caster_wheel_joint" type="continuous"><parent link="caster_swivel_link"/>'
        '<child link="caster_wheel_link"/><origin xyz="-0.04 0 -0.05"/><axis xyz="0 1 0"/></joint>'
    )
    wheels = _wheel("left_wheel_joint", "0 0.2 0.1", "-1.5707963267948966 0 0")
    wheels += _wheel("right_wheel_joint", "0 -0.2 0.1", "-1.5707963267948966 0 0")
    robot = mmdyn.load(_urdf(tmp_path, _arm(helpers) + wheels + caster, "ee_guess"))
    assert robot.base_kind == "differential" and len(robot.casters) == 1
    assert robot.ee_frame == "arm_link"
    assert "longest chain (2 joints) (collision helpers, wheels and casters skipped)" in robot.ee_frame_how
    from mmdyn.description.end_effector import is_helper_frame

    assert is_helper_frame("arm_link_sc") and is_helper_frame("Arm_Collision_Box") and not is_helper_frame("sc_arm")


# ---------------------------------------------------------------------------- item 5: a massless arm


def test_a_massless_arm_is_a_singular_reduced_inertia_naming_its_joints(tmp_path):
    arm = (
        '<link name="upper_arm"/><joint name="shoulder_joint" type="revolute"><parent link="base_link"/>'
        '<child link="upper_arm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>'
        '<limit lower="-2" upper="2" effort="10" velocity="1"/></joint>'
        '<link name="fore_arm"/><joint name="elbow_joint" type="revolute"><parent link="upper_arm"/>'
        '<child link="fore_arm"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-2" upper="2" effort="10" velocity="1"/></joint>'
    )
    wheels = _wheel("left_wheel_joint", "0 0.2 0.1", "-1.5707963267948966 0 0")
    wheels += _wheel("right_wheel_joint", "0 -0.2 0.1", "-1.5707963267948966 0 0")
    path = _urdf(tmp_path, arm + wheels, "massless_arm")
    with pytest.raises(mmdyn.SingularInertiaError) as err:
        mmdyn.load(path)
    msg = str(err.value)
    assert isinstance(err.value, mmdyn.DescriptionError) and len(msg.splitlines()) == 1
    assert "the reduced inertia D̄ at the neutral configuration is singular" in msg
    assert "shoulder_joint (subtree mass 0 kg, largest inertia 0 kg·m²)" in msg
    assert "elbow_joint (subtree mass 0 kg" in msg and "left_wheel_joint" not in msg.split("carry")[0]
    assert "<inertial>" in msg and "lock_joints=" in msg
    # the fix: lock the massless joints
    robot = mmdyn.load(path, lock_joints={"shoulder_joint": 0.0, "elbow_joint": 0.0})
    assert robot.base_kind == "differential"


def test_omni_named_wheels_on_parallel_axles_suggest_mecanum(tmp_path):
    """Issue 24: four ``*_omni_wheel_joint``s (Robotnik's word for its mecanum wheels) are
    detected as an omni base by their names; the rank error says to pass base='mecanum'."""
    import re

    src = Path(mmdyn.load("tiago_pro").description.source)
    text = src.read_text()
    renamed = re.sub(r"wheel_(front|rear)_(left|right)_joint", r"\1_\2_omni_wheel_joint", text)
    path = tmp_path / "robotnik_like.urdf"
    path.write_text(renamed)
    with pytest.raises(mmdyn.BaseDetectionError, match=r"likely mecanum wheels.*base='mecanum'"):
        mmdyn.load(path)
    with pytest.raises(mmdyn.BaseDetectionError) as err:  # omniwheels on a triangle: no such hint
        mmdyn.load("omni", base="omni", wheel_joints=["wheel1_joint", "wheel2_joint"])
    assert "likely mecanum" not in str(err.value)
