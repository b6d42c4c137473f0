"""Bad input gets an mmdyn exception whose message names the problem and the fix."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import mmdyn
from mmdyn.description import urdf_dir


def test_unknown_robot_lists_the_known_ones():
    with pytest.raises(mmdyn.UnknownRobotError) as err:
        mmdyn.load("omnii")
    msg = str(err.value)
    assert "Did you mean 'omni'" in msg
    for name in ("diff", "omni", "tiago"):
        assert name in msg


def test_misspelled_wheel_joint_lists_the_joints():
    with pytest.raises(mmdyn.JointNotFoundError) as err:
        mmdyn.load("diff", wheel_joints=["wheel_rigth_joint", "wheel_left_joint"])
    msg = str(err.value)
    assert "'wheel_rigth_joint'" in msg and "Did you mean 'wheel_right_joint'" in msg
    assert "phi1_joint" in msg and "wheel_left_joint" in msg


def test_wheels_that_cannot_be_found_ask_for_their_names(tmp_path):
    text = mmdyn.load("diff").description.urdf.replace("wheel_", "roller_")
    text = text.replace('<mmdyn:base type="differential" wheels="roller_right_joint roller_left_joint"/>', "")
    path = tmp_path / "rollers.urdf"
    path.write_text(text)
    # found anyway: two continuous horizontal-axle joints on the base.  (The copied file has
    # no parameter file, so Table 1's waived inertias are only warned about.)
    with pytest.warns(mmdyn.MmdynWarning, match="link1: triangle inequality"):
        robot = mmdyn.load(path)
    assert set(robot.wheel_joints) == {"roller_right_joint", "roller_left_joint"}
    text3 = text.replace(
        "</robot>",
        textwrap.dedent("""
        <joint name="extra_joint" type="continuous"><parent link="chassis"/><child link="extra"/>
          <origin xyz="0.1 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
        <joint name="extra2_joint" type="continuous"><parent link="chassis"/><child link="extra2"/>
          <origin xyz="-0.1 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
        <link name="extra"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0"
          izz="1e-4"/></inertial></link>
        <link name="extra2"><inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0"
          izz="1e-4"/></inertial></link></robot>"""),
    )
    path.write_text(text3)
    with pytest.raises(mmdyn.BaseDetectionError, match="wheel_joints="), pytest.warns(mmdyn.MmdynWarning):
        mmdyn.load(path)
    with pytest.warns(mmdyn.MmdynWarning):
        robot = mmdyn.load(path, wheel_joints=["roller_right_joint", "roller_left_joint"])
    assert robot.base_kind == "differential"


def test_non_physical_inertia_names_link_and_condition():
    with pytest.raises(mmdyn.NonPhysicalInertiaError) as err:
        mmdyn.load("omni", params={"arm": {"link1": {"izz": 0.01}}})
    e = err.value
    assert e.link == "link1" and e.condition == "triangle inequality"
    assert "omni.yaml" in str(e) and "waive_physicality" in str(e)
    with pytest.raises(mmdyn.NonPhysicalInertiaError) as err:
        mmdyn.load("omni", params={"arm": {"link2": {"ixy": 5e-4}}})
    assert err.value.link == "link2" and err.value.condition == "positive definiteness"


def test_paper_inertias_need_their_waiver():
    # Table 1's arm inertias violate the triangle inequality; without the waiver: an error
    with pytest.raises(mmdyn.NonPhysicalInertiaError, match="link 'link1'.*triangle inequality"):
        mmdyn.load("diff", params={"waive_physicality": {}})
    robot = mmdyn.load("diff")
    assert {v.link for v in robot.description.waived} == {"link1", "link2"}


def test_parameter_mistakes_are_named():
    with pytest.raises(mmdyn.ParameterError, match="unknown parameter 'wheels.spin_inertial'.*'spin_inertia'"):
        mmdyn.load("diff", params={"wheels": {"spin_inertial": 1e-3}})
    with pytest.raises(mmdyn.ParameterError, match="wheels.radius = -0.04 must be > 0"):
        mmdyn.load("diff", params={"wheels": {"radius": -0.04}})
    with pytest.raises(mmdyn.ParameterError, match="must be a number"):
        mmdyn.load("diff", params={"chassis": {"mass": "heavy"}})
    with pytest.raises(mmdyn.ParameterError, match="unit 2-vector"):
        mmdyn.load("omni", params={"wheels": {"directions": [[1, 1], [0, 1], [1, 0]]}})


def test_incomplete_parameter_file(tmp_path):
    text = (urdf_dir() / "diff.yaml").read_text().replace("  half_track: 0.1125", "")
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(mmdyn.ParameterError, match=r"mine.yaml: missing parameter\(s\) wheels.half_track"):
        mmdyn.load("diff", params=path)
    path.write_text("chassis: [1, 2\n")
    with pytest.raises(mmdyn.ParameterError, match="not valid YAML"):
        mmdyn.load("diff", params=path)


def test_malformed_urdf_says_which_file_and_what(tmp_path):
    bad_xml = tmp_path / "broken.urdf"
    bad_xml.write_text('<robot name="x"><link name="a">\n</robot>')
    with pytest.raises(mmdyn.DescriptionError, match=r"broken.urdf: not well-formed XML: mismatched tag: line 2"):
        mmdyn.load(bad_xml)
    no_limits = tmp_path / "nolimits.urdf"
    no_limits.write_text(
        textwrap.dedent("""\
        <robot name="x"><link name="a"/><link name="b"/>
          <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>""")
    )
    with pytest.raises(mmdyn.DescriptionError, match=r"nolimits.urdf: Pinocchio cannot build.*does not specify limits"):
        mmdyn.load(no_limits)
    dangling = tmp_path / "dangling.urdf"
    dangling.write_text(
        textwrap.dedent("""\
        <robot name="x"><link name="a"/>
          <joint name="j" type="fixed"><parent link="a"/><child link="nowhere"/></joint></robot>""")
    )
    with pytest.raises(mmdyn.DescriptionError, match=r"dangling.urdf: joint 'j' names child link 'nowhere'"):
        mmdyn.load(dangling)


def test_malformed_xacro_says_which_file_and_what(tmp_path):
    bad = tmp_path / "bad.urdf.xacro"
    bad.write_text('<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="${nope}"/></robot>')
    with pytest.raises(mmdyn.DescriptionError, match=r"bad.urdf.xacro: xacro could not expand the file.*nope"):
        mmdyn.load(bad)
    find = tmp_path / "find.xacro"
    find.write_text(
        '<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:include filename="$(find my_pkg)/a.xacro"/></robot>'
    )
    with pytest.raises(mmdyn.DescriptionError, match=r"package 'my_pkg' .*--package-dir"):
        mmdyn.load(find)
    with pytest.raises(mmdyn.UnknownRobotError):
        mmdyn.load(tmp_path / "missing.xacro")


def test_wrong_state_sizes(diff):
    q, eta = diff.neutral(), diff.zero_velocity()
    with pytest.raises(mmdyn.DimensionError, match=r"eta must have shape \(4,\).*'v', 'omega'"):
        diff.reduced(q, np.zeros(3))
    with pytest.raises(mmdyn.DimensionError, match=r"tau must have shape \(4,\)"):
        diff.eta_dot(q, eta, np.zeros(2))
    with pytest.raises(mmdyn.JointNotFoundError, match="independent joint"):
        diff.configuration(joints={"phi3_joint": 0.1})
    with pytest.raises(mmdyn.JointNotFoundError, match="frame"):
        diff.frame_placement(q, "gripper")


def test_bad_base_options():
    with pytest.raises(mmdyn.MmdynError, match="base_velocity applies to omni"):
        mmdyn.load("diff", base_velocity="world")
    with pytest.raises(mmdyn.BaseDetectionError, match="differential drive needs 2 wheel joints"):
        mmdyn.load("omni", base="differential")


def test_all_errors_are_mmdyn_errors():
    for exc in (
        mmdyn.UnknownRobotError,
        mmdyn.DescriptionError,
        mmdyn.ParameterError,
        mmdyn.NonPhysicalInertiaError,
        mmdyn.JointNotFoundError,
        mmdyn.BaseDetectionError,
        mmdyn.DimensionError,
        mmdyn.InvalidStateError,
    ):
        assert issubclass(exc, mmdyn.MmdynError)
