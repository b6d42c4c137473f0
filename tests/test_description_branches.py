"""Branches of :mod:`mmdyn.description` that the other tests leave out (issue 28).

Each test drives one refusal, fallback or rarely taken path of the description layer and
asserts its own effect: the error naming the problem and the fix, the value the fallback
gives, the warning text.  Fixtures are built in ``tmp_path``; no test needs the network or
a ROS installation.  Models are tiny (a box base, two wheels, an arm joint, a slider), so
the whole file runs in a few seconds.
"""

from __future__ import annotations

import io
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.description import frommodel, packages, params, passive, sandbox, urdf
from mmdyn.description import model as dmodel
from mmdyn.description.consistency import check_model
from mmdyn.description.end_effector import _matches, choose_end_effector
from mmdyn.description.inertia import check_inertia, inertia_matrix
from mmdyn.description.robots import checked_robot_argument, describe, known_robots
from mmdyn.exceptions import (
    DescriptionError,
    FrameNotFoundError,
    JointNotFoundError,
    MeshNotFoundError,
    MimicError,
    ModelInputError,
    ParameterError,
    TransmissionError,
    UntrustedXacroError,
)

TOL = 1e-12

_INERTIAL = (
    '<inertial><origin xyz="{c}" rpy="0 0 0"/><mass value="{m}"/>'
    '<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>'
)


def _inertial(m: float = 1.0, i: float = 0.01, c: str = "0 0 0") -> str:
    return _INERTIAL.format(m=m, i=i, c=c)


def _robot(extra_links: str = "", extra_joints: str = "", *, name: str = "mini", head: str = "") -> str:
    """A small wheeled robot: a box base, two wheels (cylinders), an arm joint with limits and
    ``<dynamics>``, a slider, a massless tool link on a fixed joint."""
    return f"""<robot name="{name}" xmlns:mmdyn="{urdf.MMDYN_NS}">{head}
  <link name="base_link">{_inertial(10.0, 0.5, "0 0 0.1")}
    <visual><geometry><box size="0.4 0.3 0.1"/></geometry></visual></link>
  <link name="wheel_l">{_inertial(0.5, 0.01)}
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <link name="wheel_r">{_inertial(0.5, 0.01)}
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry></collision></link>
  <link name="arm_link">{_inertial(2.0, 0.02, "0 0 0.2")}
    <visual><geometry><sphere radius="0.05"/></geometry></visual></link>
  <link name="slider">{_inertial(1.0, 0.01)}</link>
  <link name="tool0"/>
  {extra_links}
  <joint name="wheel_l_joint" type="continuous"><origin xyz="0 0.2 0" rpy="0 0 0"/>
    <parent link="base_link"/><child link="wheel_l"/><axis xyz="0 1 0"/><limit effort="5" velocity="10"/></joint>
  <joint name="wheel_r_joint" type="continuous"><origin xyz="0 -0.2 0" rpy="0 0 0"/>
    <parent link="base_link"/><child link="wheel_r"/><axis xyz="0 1 0"/><limit effort="5" velocity="10"/></joint>
  <joint name="arm_joint" type="revolute"><origin xyz="0.1 0 0.15" rpy="0 0 0.3"/>
    <parent link="base_link"/><child link="arm_link"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/><dynamics damping="0.1" friction="0.2"/></joint>
  <joint name="slide_joint" type="prismatic"><origin xyz="0 0 0.4" rpy="0 0 0"/>
    <parent link="arm_link"/><child link="slider"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" effort="50" velocity="0.5"/></joint>
  <joint name="tool_joint" type="fixed"><origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="slider"/><child link="tool0"/></joint>
  {extra_joints}
</robot>"""


def _desc(text: str, source: str = "mini.urdf", **kw) -> urdf.Description:
    return urdf.parse_description(text, source=source, **kw)


def _model(text: str | None = None, root: pin.JointModel | None = None, **kw) -> pin.Model:
    text = _robot() if text is None else text
    return pin.buildModelFromXML(text, pin.JointModelPlanar() if root is None else root, **kw)


# --------------------------------------------------------------------------- frommodel
def test_model_input_takes_a_wrapper_a_model_or_nothing():
    text = _robot()
    model = _model(text)
    visual = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    collision = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    wrapper = pin.RobotWrapper(model, collision, visual)
    given = frommodel.model_input(wrapper)
    assert given.model is model and given.visual_model is visual and given.collision_model is collision
    other = pin.GeometryModel()
    assert frommodel.model_input(wrapper, visual_model=other).visual_model is other  # overrides the wrapper's
    bare = frommodel.model_input(model, collision_model=collision)
    assert bare.model is model and bare.visual_model is None and bare.collision_model is collision
    assert frommodel.model_input("diff") is None
    with pytest.raises(ModelInputError, match="visual_model= and collision_model= go with a pinocchio.Model"):
        frommodel.model_input("diff", collision_model=collision)


def test_describe_model_writes_the_model_back_as_its_urdf():
    text = _robot()
    model = _model(text)
    visual = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.VISUAL)
    collision = pin.buildGeomFromUrdfString(model, text, pin.GeometryType.COLLISION)
    desc = frommodel.describe_model(frommodel.ModelInput(model, visual, collision))
    ref = _desc(text)
    assert desc.source == "<pinocchio model 'mini'>" and desc.params is None  # Pinocchio's own gravity
    assert set(desc.joint_order) == set(ref.joint_order)
    assert {k: v for k, v in desc.joint_types.items() if v != "fixed"} == {
        k: v for k, v in ref.joint_types.items() if v != "fixed"
    }
    assert desc.cylinder_radii == {"wheel_l": 0.1, "wheel_r": 0.1}  # from the collision cylinders
    assert desc.effort_limits == {"wheel_l_joint": 5.0, "wheel_r_joint": 5.0, "arm_joint": 10.0, "slide_joint": 50.0}
    lim = desc.joint_limits["arm_joint"]
    assert (lim.lower, lim.upper, lim.velocity) == (-1.5, 1.5, 2.0)
    assert desc.joint_limits["wheel_l_joint"].lower is None  # continuous: no position limits written
    root = ET.fromstring(desc.urdf)
    arm = root.find("joint[@name='arm_joint']")
    assert arm.find("dynamics").attrib == {"damping": "0.1", "friction": "0.2"}
    assert root.find("joint[@name='slide_joint']/dynamics") is None  # no damping, no friction: none written
    assert root.find("link[@name='arm_link']/visual/geometry/sphere").get("radius") == "0.05"
    assert root.find("link[@name='base_link']/visual/geometry/box").get("size") == "0.4 0.3 0.1"
    assert root.find("joint[@name='tool_joint']").get("type") == "fixed"  # named by its FIXED_JOINT frame
    # the same inertias: the rebuilt model is the model
    again = dmodel.build_model(desc)
    for j in range(1, model.njoints):
        name = model.names[j]
        k = again.getJointId(name)
        assert np.allclose(again.inertias[k].matrix(), model.inertias[j].matrix(), atol=TOL)


def test_describe_model_reads_a_non_default_gravity_and_refuses_a_tilted_one():
    model = _model()
    model.gravity.linear = np.array([0.0, 0.0, -1.62])  # the Moon
    desc = frommodel.describe_model(frommodel.ModelInput(model))
    assert desc.params == {"gravity": 1.62}
    assert np.allclose(dmodel.build_model(desc).gravity.linear, [0.0, 0.0, -1.62], atol=TOL)
    for g in ([0.5, 0.0, -9.81], [0.0, 0.0, 9.81]):
        model.gravity.linear = np.array(g)
        with pytest.raises(ModelInputError, match=r"is not along −z.*model.gravity.linear = \[0, 0, -g\]"):
            frommodel.describe_model(frommodel.ModelInput(model))


def test_an_op_frame_a_massless_moving_link_and_an_infinite_limit_are_written_back():
    text = _robot(
        extra_links='<link name="flap"/>',
        extra_joints='<joint name="flap_joint" type="prismatic"><parent link="slider"/><child link="flap"/>'
        '<axis xyz="1 0 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>',
    )
    model = _model(text)
    jid = model.getJointId("arm_joint")
    marker = pin.SE3(np.eye(3), np.array([0.0, 0.05, 0.0]))
    # the usual way to add a frame: its parent frame is 0, the universe (a FIXED_JOINT frame); it was
    # taken for the link's own fixed joint, and model_urdf failed with a bare KeyError: 0
    model.addFrame(pin.Frame("marker", jid, marker, pin.FrameType.OP_FRAME))
    assert model.frames[model.getFrameId("marker")].parentFrame == 0
    model.addFrame(pin.Frame("world_marker", 0, marker, pin.FrameType.OP_FRAME))  # on the world: no link
    iq = model.idx_qs[model.getJointId("flap_joint")]
    model.lowerPositionLimit[iq], model.upperPositionLimit[iq] = -np.inf, np.inf
    iv = model.idx_vs[model.getJointId("flap_joint")]
    model.effortLimit[iv], model.velocityLimit[iv] = np.inf, np.inf
    text_back = frommodel.model_urdf(model)
    root = ET.fromstring(text_back)
    fixed = root.find("joint[@name='marker_fixed_joint']")
    assert fixed is not None and fixed.find("parent").get("link") == "arm_link"
    assert [float(x) for x in fixed.find("origin").get("xyz").split()] == pytest.approx([0.0, 0.05, 0.0], abs=TOL)
    assert root.find("link[@name='world_marker']") is None
    assert root.find("link[@name='flap']/inertial") is None  # zero mass and inertia: no <inertial>
    assert root.find("joint[@name='flap_joint']/limit") is None  # every bound infinite: no <limit>


def test_shapes_skip_meshes_joint_frames_and_foreign_frames():
    import coal

    model = _model()
    geometry = pin.GeometryModel()
    jid = model.getJointId("arm_joint")
    arm = model.getFrameId("arm_link")
    joint_frame = model.getFrameId("arm_joint")
    wheel = model.getFrameId("wheel_l")
    objects = [
        ("capsule", jid, arm, coal.Capsule(0.1, 0.2)),  # not a primitive URDF shape: left out
        ("on_joint", jid, joint_frame, coal.Sphere(0.3)),  # on a JOINT frame: no link
        ("mismatch", jid, wheel, coal.Sphere(0.4)),  # frame of another joint
        ("faraway", jid, 10_000, coal.Sphere(0.5)),  # no such frame
        ("kept", jid, arm, coal.Box(0.2, 0.4, 0.6)),
    ]
    for name, j, f, shape in objects:
        geometry.addGeometryObject(pin.GeometryObject(name, j, f, pin.SE3.Identity(), shape))
    root = ET.fromstring(frommodel.model_urdf(model, visual_model=geometry))
    boxes = [b.get("size") for b in root.iter("box")]
    assert boxes == ["0.2 0.4 0.6"]
    assert not list(root.iter("sphere")) and not list(root.iter("capsule"))


def test_mimic_given_to_a_model_is_written_and_checked():
    model = _model()
    text = frommodel.model_urdf(model, mimic={"slide_joint": ("arm_joint", 0.5, 0.1)})
    el = ET.fromstring(text).find("joint[@name='slide_joint']/mimic")
    assert el.attrib == {"joint": "arm_joint", "multiplier": "0.5", "offset": "0.1"}
    for bad in (("arm_joint", True, 0.0), ("arm_joint", 1.0), ("arm_joint", float("nan"), 0.0), [1, 2, 3]):
        with pytest.raises(ModelInputError, match=r"give \(primary joint, multiplier, offset\)"):
            frommodel.model_urdf(model, mimic={"slide_joint": bad})
    with pytest.raises(
        ModelInputError,
        match="mimic: 'nope' is not a joint of the model; its joints: arm_joint, slide_joint, wheel_l_joint",
    ):
        frommodel.model_urdf(model, mimic={"slide_joint": ("nope", 1.0, 0.0)})
    with pytest.raises(ModelInputError, match="mimic: 'root_joint' is not a joint of the model"):
        frommodel.model_urdf(model, mimic={"root_joint": ("arm_joint", 1.0, 0.0)})


def test_a_pinocchio_mimic_joint_is_refused_with_the_fix():
    text = _robot().replace(
        '<limit lower="0" upper="0.3" effort="50" velocity="0.5"/></joint>',
        '<limit lower="0" upper="0.3" effort="50" velocity="0.5"/><mimic joint="arm_joint" multiplier="2"/></joint>',
    )
    model = _model(text, mimic=True)
    with pytest.raises(ModelInputError, match=r"'slide_joint' is a Pinocchio mimic joint.*mimic=False"):
        frommodel.model_urdf(model)


@pytest.mark.parametrize(
    "jtype, words",
    [
        ("floating", r"'free_joint' is a JointModelFreeFlyer \(nq=7, nv=6\); mmdyn takes a planar root joint"),
        ("planar", "joint 'free_joint': only the root joint may be planar"),
    ],
)
def test_joints_mmdyn_does_not_take_below_the_root_are_refused(jtype, words):
    text = _robot(
        extra_links=f'<link name="free">{_inertial()}</link>',
        extra_joints=f'<joint name="free_joint" type="{jtype}"><parent link="slider"/><child link="free"/>'
        '<axis xyz="0 0 1"/></joint>',
    )
    with pytest.raises(ModelInputError, match=words):
        frommodel.model_urdf(_model(text))


def test_a_free_flyer_root_is_refused_with_the_fix():
    model = _model(root=pin.JointModelFreeFlyer())
    with pytest.raises(ModelInputError, match="'mini' has a free-flyer root joint 'root_joint'; mmdyn needs a planar"):
        frommodel.model_urdf(model)


def test_a_model_without_joints_or_body_frames_is_refused():
    bare = pin.buildModelFromXML(f'<robot name="lone"><link name="only">{_inertial()}</link></robot>')
    with pytest.raises(ModelInputError, match=r"'lone' has no root joint: its base is fixed to the world; a mobile"):
        frommodel.model_urdf(bare)
    by_hand = pin.Model()
    by_hand.name = "hand"
    by_hand.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "root_joint")
    with pytest.raises(ModelInputError, match="joint 'root_joint' carries no body frame.*BuildFromURDF"):
        frommodel.model_urdf(by_hand)


def test_transmission_specs_of_a_model_are_checked():
    desc = _desc(_robot())
    specs = frommodel.transmission_specs(
        {"m1": {"arm_joint": 100.0}, "diff": {"wheel_l_joint": 1, "wheel_r_joint": -1}}, desc
    )
    assert [(s.name, s.joint, s.reduction, s.kind) for s in specs] == [
        ("m1", "arm_joint", 100.0, "simple"),
        ("diff", "wheel_l_joint", 1.0, "coupled (transmissions=)"),
        ("diff", "wheel_r_joint", -1.0, "coupled (transmissions=)"),
    ]
    assert specs[0].effort_limit == 10.0
    with pytest.raises(ModelInputError, match=r"transmissions must map each actuator.*not \['arm_joint'\]"):
        frommodel.transmission_specs(["arm_joint"], desc)
    for drives in ({}, ["arm_joint"]):
        with pytest.raises(ModelInputError, match=r"transmissions\['m'\] must map joints to reductions"):
            frommodel.transmission_specs({"m": drives}, desc)
    with pytest.raises(
        ModelInputError,
        match="'tool_joint' is not a moving joint of the model; its joints: wheel_l_joint, wheel_r_joint, arm_joint",
    ):
        frommodel.transmission_specs({"m": {"tool_joint": 1.0}}, desc)
    for n in (True, math.inf, "2"):
        with pytest.raises(ModelInputError, match="a reduction is a finite non-zero number"):
            frommodel.transmission_specs({"m": {"arm_joint": n}}, desc)


# --------------------------------------------------------------------------- model
_STL = (
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
)


def _mesh_robot(tmp_path: Path, visual: str) -> urdf.Description:
    folder = tmp_path / "robot"
    folder.mkdir(exist_ok=True)
    text = _robot().replace('<link name="tool0"/>', f'<link name="tool0">{visual}</link>')
    (folder / "r.urdf").write_text(text)
    return _desc(text, source=str(folder / "r.urdf"), package_dirs=(str(folder),))


def test_build_model_names_what_urdfdom_refuses():
    text = _robot(extra_links=f'<link name="stray">{_inertial()}</link>')  # a second root link
    desc = _desc(text)
    with pytest.raises(DescriptionError, match="mini.urdf: Pinocchio cannot build a model from this URDF"):
        dmodel.build_model(desc)


def test_missing_meshes_looks_where_each_kind_of_filename_points(tmp_path):
    meshes = "".join(
        f'<visual><geometry><mesh filename="{name}"/></geometry></visual>'
        for name in ("file:///nowhere/a.stl", "/nowhere/b.stl", "c.stl", "package://ghost/d.stl", "e.stl")
    )
    desc = _mesh_robot(tmp_path, meshes)
    (tmp_path / "robot" / "e.stl").write_text(_STL)  # next to the URDF: found
    assert dmodel.missing_meshes(desc) == [
        ("tool0", "file:///nowhere/a.stl", "visual"),
        ("tool0", "/nowhere/b.stl", "visual"),
        ("tool0", "c.stl", "visual"),
        ("tool0", "package://ghost/d.stl", "visual"),
    ]
    from dataclasses import replace

    assert dmodel.missing_meshes(replace(desc, urdf="<robot")) == []  # not XML: the parser says so elsewhere


def test_checked_geometry_resolves_each_found_mesh_once(tmp_path):
    (tmp_path / "robot").mkdir()
    (tmp_path / "robot" / "m.stl").write_text(_STL)
    mesh = '<visual><geometry><mesh filename="m.stl"/></geometry></visual>'
    desc = _mesh_robot(tmp_path, mesh + mesh)
    model = dmodel.build_model(desc)
    geom = dmodel.checked_geometry(desc, model, "visual")
    paths = [g.meshPath for g in geom.geometryObjects if g.meshPath.endswith(".stl")]
    assert paths == [str((tmp_path / "robot" / "m.stl").resolve())] * 2  # the checked, resolved path
    # one missing: MeshNotFoundError names it (checked_geometry leaves it to build_geometry)
    gone = _mesh_robot(tmp_path, '<visual><geometry><mesh filename="gone.stl"/></geometry></visual>')
    with pytest.raises(MeshNotFoundError, match="the visual mesh 'gone.stl' of link 'tool0' is not on disk"):
        dmodel.checked_geometry(gone, model, "visual")


def test_mesh_candidates_follow_missing_meshes_order(tmp_path):
    desc = _mesh_robot(tmp_path, "")
    index = packages.PackageIndex(packages={"pkg": tmp_path / "pkg"})
    base = tmp_path / "robot"
    assert dmodel._mesh_candidates(desc, "package://pkg/m/a.stl", index)[:2] == [
        tmp_path / "pkg" / "m" / "a.stl",
        base / "pkg" / "m" / "a.stl",
    ]
    assert dmodel._mesh_candidates(desc, "package://solo", index)[0] == base / "solo"  # no folder part
    assert dmodel._mesh_candidates(desc, "file:///x/y.stl", index) == [Path("/x/y.stl")]
    assert dmodel._mesh_candidates(desc, "/x/z.stl", index) == [Path("/x/z.stl")]
    assert dmodel._mesh_candidates(desc, "w.stl", index) == [base / "w.stl", base / "w.stl"]


def test_a_geometry_pinocchio_cannot_load_is_a_description_error(tmp_path):
    deep = Path(*(["d" * 100] * 7))  # Pinocchio's message names the path: more than 600 characters
    (tmp_path / "robot" / deep).mkdir(parents=True)
    (tmp_path / "robot" / deep / "bad.stl").write_bytes(b"\x00\x01 not a mesh at all")
    desc = _mesh_robot(tmp_path, f'<visual><geometry><mesh filename="{deep}/bad.stl"/></geometry></visual>')
    model = dmodel.build_model(desc)
    with pytest.raises(
        DescriptionError, match="cannot load its visual geometry .a mesh file that is missing, unread"
    ) as info:
        dmodel.build_geometry(desc, model, "visual")
    details = str(info.value).split("not a mesh?): ", 1)[1]
    assert len(details) == 600 + len(" ...") and details.endswith(" ...")
    from dataclasses import replace

    broken = replace(desc, urdf="<robot")  # not XML: straight to Pinocchio, which refuses it
    with pytest.raises(DescriptionError, match="cannot load its collision geometry"):
        dmodel.checked_geometry(broken, model, "collision")


def test_reattached_geometry_follows_frames_by_name():
    import coal

    text = _robot()
    source = _model(text)
    assert dmodel.reattached_geometry(None, source, source).ngeoms == 0
    geom = pin.GeometryModel()
    jid = source.getJointId("arm_joint")
    arm = source.getFrameId("arm_link")
    slider = source.getFrameId("slider")
    offset = pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.1]))
    geom.addGeometryObject(pin.GeometryObject("on_frame", jid, arm, offset, coal.Sphere(0.1)))
    geom.addGeometryObject(pin.GeometryObject("on_joint", jid, slider, offset, coal.Sphere(0.2)))  # not its frame
    geom.addGeometryObject(
        pin.GeometryObject("gone", source.getJointId("slide_joint"), slider, offset, coal.Sphere(0.3))
    )
    # the target: the slider locked (no slide_joint, no joint frame of that name)
    locked = passive.lock_joints(_desc(text), {"slide_joint": 0.1})
    target = pin.buildModelFromXML(locked.urdf, pin.JointModelPlanar())
    out = dmodel.reattached_geometry(geom, source, target)
    names = [g.name for g in out.geometryObjects]
    assert names == ["on_frame", "on_joint", "gone"]
    by = {g.name: g for g in out.geometryObjects}
    assert by["on_joint"].parentFrame == target.getFrameId("arm_joint")  # attached to the joint's frame
    # "gone" was on the slider frame: in the target the slider hangs 0.1 m further along z
    assert by["gone"].parentFrame == target.getFrameId("slider")
    only = pin.buildModelFromXML(_robot().replace("arm_joint", "other_joint"), pin.JointModelPlanar())
    kept = dmodel.reattached_geometry(geom, source, only)
    assert [g.name for g in kept.geometryObjects] == ["on_frame", "gone"]  # no frame 'arm_joint': not shown


# --------------------------------------------------------------------------- urdf
def test_parse_number_says_an_empty_text_is_empty():
    with pytest.raises(DescriptionError, match=r"mass: not a plain number \(it is empty\)"):
        urdf.parse_number("", "mass")


@pytest.mark.parametrize(
    "change, words",
    [
        (('<link name="tool0"/>', "<link/>"), "a <link> has no name"),
        (('type="fixed">', ">"), "a <joint> lacks its name or type"),
        (('<child link="tool0"/>', ""), "joint 'tool_joint' needs <parent> and <child>"),
        (('<child link="tool0"/>', '<child link="nowhere"/>'), "names child link 'nowhere', which is not a <link>"),
        (
            ('<origin xyz="0 0 0.05"', '<origin xyz="0 0.05"'),
            r"joint 'tool_joint': <origin> xyz='0 0.05' is not 3 numbers",
        ),
        (
            ('xyz="0 0 0.1" rpy="0 0 0"/><mass value="10.0"', 'xyz="0 0 0.1" rpy="nan 0 0"/><mass value="10.0"'),
            r"link 'base_link': <inertial><origin> rpy='nan 0 0' is not finite",
        ),
    ],
)
def test_malformed_links_and_joints_are_named(change, words):
    text = _robot()
    assert change[0] in text
    with pytest.raises(DescriptionError, match=words):
        _desc(text.replace(change[0], change[1], 1))


def test_a_root_in_mmdyns_namespace_is_not_a_robot():
    with pytest.raises(DescriptionError, match=r"the root element is <\{.*\}robot>, a URDF needs <robot>"):
        _desc(f'<m:robot xmlns:m="{urdf.MMDYN_NS}"><link name="a"/></m:robot>')


def test_foreign_namespaced_elements_that_are_not_urdf_are_skipped():
    text = _robot(head='<x:plugin xmlns:x="urn:other"><x:gain>3</x:gain></x:plugin>')
    desc = _desc(text)
    assert desc.joint_order == ("wheel_l_joint", "wheel_r_joint", "arm_joint", "slide_joint")


def test_defaults_of_a_joint_without_axis_or_effort():
    text = _robot(
        extra_links=f'<link name="pin">{_inertial()}</link>',
        extra_joints='<joint name="pin_joint" type="revolute"><parent link="slider"/><child link="pin"/>'
        '<limit lower="-1" upper="1" velocity="1"/></joint>',
    )
    desc = _desc(text)
    assert np.array_equal(desc.joint_axes["pin_joint"], [1.0, 0.0, 0.0])  # urdfdom's default axis
    assert "pin_joint" not in desc.effort_limits and desc.joint_limits["pin_joint"].effort is None


def test_a_link_loop_is_left_to_urdfdom():
    text = _robot(
        extra_joints='<joint name="back" type="fixed"><parent link="tool0"/><child link="base_link"/></joint>'
    )
    desc = _desc(text)  # the depth check stops at the loop
    assert desc.joint_parents["back"] == "tool0"
    with pytest.raises(DescriptionError, match="Pinocchio cannot build a model from this URDF"):
        dmodel.build_model(desc)


def test_mmdyn_base_extension_is_checked():
    def base(attrs: str) -> str:
        return _robot(head=f"<mmdyn:base {attrs}/>")

    with pytest.raises(DescriptionError, match="<mmdyn:base type='hover'>: type must be one of differential, skid"):
        _desc(base('type="hover"'))
    ok = _desc(base('type="mecanum" wheels="wheel_l_joint wheel_r_joint" roller_angles_deg="45 -45"'))
    assert ok.base.roller_angles_deg == (45.0, -45.0)
    one = _desc(base('type="mecanum" wheels="wheel_l_joint wheel_r_joint" roller_angles_deg="45"'))
    assert one.base.roller_angles_deg == (45.0,)
    for bad in ("", "45 45 45", "inf"):
        with pytest.raises(DescriptionError, match="give one finite angle in degrees, or one per wheel"):
            _desc(base(f'type="mecanum" wheels="wheel_l_joint wheel_r_joint" roller_angles_deg="{bad}"'))


def test_a_coupling_term_needs_its_gain():
    text = _robot(head='<mmdyn:coupling joint="slide_joint"><mmdyn:term joint="arm_joint"/></mmdyn:coupling>')
    with pytest.raises(DescriptionError, match="<mmdyn:term> needs the attribute 'gain'"):
        _desc(text)


def test_read_description_file_names_a_missing_or_unreadable_file(tmp_path):
    with pytest.raises(mmdyn.exceptions.DescriptionFileNotFoundError, match="none.urdf"):
        urdf.read_description_file(tmp_path / "none.urdf")
    with pytest.raises(mmdyn.exceptions.DescriptionFileNotFoundError, match="none.xacro"):
        urdf.render_xacro(tmp_path / "none.xacro")
    bad = tmp_path / "latin1.urdf"
    bad.write_bytes("<robot name='é'/>".encode("latin-1"))
    with pytest.raises(DescriptionError, match="cannot read URDF file .*latin1.urdf.*codec can't decode"):
        urdf.read_description_file(bad)


def test_a_builtin_check_without_mmdyns_urdf_folder_is_false(monkeypatch, tmp_path):
    from mmdyn.description import notices

    def gone() -> Path:
        raise DescriptionError("no urdf folder")

    monkeypatch.setattr(notices, "urdf_dir", gone)
    assert urdf._is_builtin_file(tmp_path / "x.urdf.xacro") is False


def test_xacro_failure_hints():
    failure = urdf._xacro_failure(Path("r.xacro"), "XacroException", "substitution args not supported:  find pkg")
    assert "Hint: mmdyn resolves $(find pkg) from its own package index" in str(failure)
    assert "xacro could not expand the file: XacroException: substitution args not supported: find pkg." in str(failure)
    plain = urdf._xacro_failure(Path("r.xacro"), "NameError", "name 'x' is not defined")
    assert "Hint" not in str(plain)


def test_a_trusted_xacro_that_fails_names_the_file_and_the_error(tmp_path):
    path = tmp_path / "r" / "bad.urdf.xacro"
    path.parent.mkdir()
    path.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="${nope}"/></robot>')
    with pytest.raises(DescriptionError, match=r"bad.urdf.xacro: xacro could not expand the file: .*nope"):
        urdf.render_xacro(path, trusted=True)


def test_packages_found_twice_are_a_warning(tmp_path):
    for d in ("a", "b"):
        pkg = tmp_path / d / "twin"
        pkg.mkdir(parents=True)
        (pkg / "package.xml").write_text("<package><name>twin</name></package>")
    path = tmp_path / "robot" / "r.urdf.xacro"
    path.parent.mkdir()
    path.write_text("<robot/>")
    with pytest.warns(mmdyn.MmdynWarning, match=r"packages found twice in the package folders, the first wins: twin: "):
        index, subst = urdf._substitution_context(path, [tmp_path / "a", tmp_path / "b"], None, ())
    assert subst["packages"]["twin"] == str((tmp_path / "a" / "twin").resolve())
    assert index.duplicates[0][2] == (tmp_path / "b" / "twin").resolve()


def test_run_bounded_survives_a_child_that_reads_nothing():
    import sys

    run = urdf._run_bounded(
        [sys.executable, "-c", "import sys; sys.stdin.close(); print('done')"],
        b"x" * (8 << 20),  # more than a pipe holds: the write breaks
        max_stdout=1 << 10,
        max_stderr=1 << 10,
        wall=30,
    )
    assert run.returncode == 0 and run.stdout.strip() == b"done" and not run.timed_out


@pytest.mark.parametrize(
    "run, words",
    [
        (
            dict(returncode=None, stdout=b"", timed_out=True),
            r"exceeded 1 s / 64 MB \(no result after 7 s of wall time\)",
        ),
        (dict(returncode=3, stdout=b"{not json\n"), r"\(the expanding process ended with status 3\)"),
        (dict(returncode=0, stdout=b'{"ok": true, "urdf_bytes": 99}\n<robot/>'), "answer is incomplete"),
    ],
)
def test_an_abnormal_child_answer_is_an_untrusted_xacro_error(monkeypatch, tmp_path, run, words):
    path = tmp_path / "r" / "r.urdf.xacro"
    path.parent.mkdir()
    path.write_text("<robot/>")
    monkeypatch.delenv(urdf.AUDIT_ENV, raising=False)  # no audit list in a made-up answer
    child = urdf._ChildRun(**{"stderr": b"", "overflow": False, "timed_out": False, **run})
    monkeypatch.setattr(urdf, "_run_bounded", lambda *a, **k: child)
    with pytest.raises(UntrustedXacroError, match=words):
        urdf.render_xacro(path, max_seconds=1, max_mb=64)


# --------------------------------------------------------------------------- params
def test_load_params_refuses_an_unreadable_file_and_a_non_mapping(tmp_path):
    with pytest.raises(ParameterError, match=r"cannot read parameter file .*: Is a directory"):
        params.load_params(tmp_path)
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(ParameterError, match="list.yaml must hold a mapping, not list"):
        params.load_params(tmp_path / "list.yaml")


def test_merge_params_reads_exponents_and_refuses_unknown_keys():
    defaults = {"arm": {"l1": 1.0, "l2": 2.0}, "mass": 3.0}
    assert params.merge_params(defaults, {"arm": {"l1": "1e-3"}})["arm"] == {"l1": 0.001, "l2": 2.0}
    with pytest.raises(
        ParameterError, match=r"unknown parameter 'arm.l11'\. Did you mean 'l1'.*Known at this level: l1, l2"
    ):
        params.merge_params(defaults, {"arm": {"l11": 1.0}})
    with pytest.raises(ParameterError, match=r"unknown parameter 'zzz'\. Known at this level: arm, mass"):
        params.merge_params(defaults, {"zzz": 1.0})
    with pytest.raises(ParameterError, match="parameter 'arm' is a group; give a mapping, not 5"):
        params.merge_params(defaults, {"arm": 5})


_OMNI = {
    "robot": "omni",
    "arm": {"l1": 0.5, "l3": 0.5},
    "wheels": {"directions": [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]], "radius": 0.1, "spin_inertia": 0.0},
    "paper": "the omni paper",
    "offsets": [0.1, 0.2],
    "waive_physicality": {},
}


def _omni(**changes) -> dict:
    import copy

    out = copy.deepcopy(_OMNI)
    for key, value in changes.items():
        group, _, leaf = key.partition("__")
        if leaf:
            out[group][leaf] = value
        else:
            out[group] = value
    return out


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"arm__l3": 0.6}, r"arm.l3 = 0.6 but the parallelogram .* closes only if l3 == l1 = 0.5"),
        ({"wheels__directions": [[1.0, 0.0]]}, "wheels.directions must list 3 wheels, got 1"),
        (
            {"wheels__directions": [[1.0, 0.0], [0.6, 0.6], [0.0, 1.0]]},
            r"wheels.directions\[1\] = \[0.6, 0.6\] must be a",
        ),
        ({"arm": [1.0]}, "arm must be a mapping, got"),
        ({"waive_physicality": {"link1": " "}}, "waive_physicality.link1 needs a reason"),
        ({"arm": {"l1": 0.5}}, r"missing parameter\(s\) arm.l3"),
        ({"arm": {"l1": 0.5, "l3": 0.5, "l33": 1.0}}, r"unknown parameter 'arm.l33'. Did you mean 'l3'"),
        ({"wheels__directions": "east"}, "wheels.directions must be a list, got 'east'"),
        ({"offsets": [0.1, "x"]}, r"offsets\[1\] must be a number \(SI units\), got 'x'"),
        ({"wheels__radius": True}, r"wheels.radius must be a number \(SI units\), got True"),
        ({"wheels__radius": math.inf}, "wheels.radius = inf is not finite"),
        ({"wheels__radius": 0.0}, r"wheels.radius = 0.0 must be > 0"),
        ({"wheels__spin_inertia": -1.0}, r"wheels.spin_inertia = -1.0 must be >= 0"),
    ],
)
def test_check_params_names_each_problem(changes, words):
    params.check_params(_OMNI, _OMNI, source="omni.yaml")  # the reference itself passes
    with pytest.raises(ParameterError, match="omni.yaml: " + words):
        params.check_params(_omni(**changes), _OMNI, source="omni.yaml")


def test_check_params_of_a_whole_file_that_is_no_mapping():
    with pytest.raises(ParameterError, match="p.yaml: the file must be a mapping, got 3"):
        params.check_params(3, _OMNI, source="p.yaml")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- packages
def _package(folder: Path, name: str | None = None, manifest: str | None = None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    text = manifest if manifest is not None else f"<package><name>{name or folder.name}</name></package>"
    (folder / "package.xml").write_text(text)
    return folder


def test_homes_skip_an_empty_home_and_a_missing_passwd_entry(monkeypatch, tmp_path):
    import pwd

    monkeypatch.setenv("HOME", "")
    monkeypatch.setattr(os.path, "expanduser", lambda p: str(tmp_path / "me"))

    def no_entry(uid: int):
        raise KeyError(uid)

    monkeypatch.setattr(pwd, "getpwuid", no_entry)
    assert packages._homes() == {Path(os.path.realpath(tmp_path / "me"))}


def test_a_malformed_manifest_names_the_package_by_its_folder(tmp_path):
    pkg = _package(tmp_path / "broken_pkg", manifest="<package><name>unclosed")
    assert packages.package_name(pkg) == "broken_pkg"


def test_package_scan_of_files_packages_ignored_and_twice_given_folders(tmp_path):
    top = _package(tmp_path / "ws" / "direct", "direct_pkg")
    not_a_dir = tmp_path / "ws" / "file.txt"
    not_a_dir.write_text("x")
    src = tmp_path / "src"
    _package(src / "group" / "inner", "inner_pkg")
    _package(src / "group" / "skipped" / "deep", "deep_pkg")
    (src / "group" / "skipped" / "COLCON_IGNORE").write_text("")
    index = packages.PackageIndex.build(None, [top, not_a_dir, tmp_path / "missing", src, src])
    assert index.packages["direct_pkg"] == top.resolve()  # the folder given is itself a package
    assert index.packages["inner_pkg"] == (src / "group" / "inner").resolve()
    assert "deep_pkg" not in index.packages  # below a COLCON_IGNORE
    assert index.duplicates == []  # the same folder given twice is no duplicate
    other = _package(tmp_path / "other" / "inner", "inner_pkg")
    index._scan(other)
    assert index.duplicates == [("inner_pkg", (src / "group" / "inner").resolve(), other.resolve())]


def test_package_scan_passes_over_folders_it_cannot_list(monkeypatch, tmp_path):
    src = tmp_path / "src"
    _package(src / "a" / "b", "b_pkg")
    (src / "locked").mkdir()
    real_iterdir = Path.iterdir

    def iterdir(self: Path):
        if self.name in ("locked", "denied"):
            raise PermissionError(13, "Permission denied", str(self))
        return real_iterdir(self)

    monkeypatch.setattr(Path, "iterdir", iterdir)
    index = packages.PackageIndex.build(None, [src])
    assert index.packages["b_pkg"] == (src / "a" / "b").resolve() and "locked" in index.packages
    (tmp_path / "denied").mkdir()
    empty = packages.PackageIndex.build(None, [tmp_path / "denied"])
    assert empty.packages == {}


def test_package_index_check_says_why_a_file_is_outside(tmp_path):
    robot = _package(tmp_path / "robot", "robot_pkg")
    (robot / "ok.stl").write_text(_STL)
    (robot / ".hidden.stl").write_text(_STL)
    outside = tmp_path / "elsewhere.stl"
    outside.write_text(_STL)
    index = packages.PackageIndex.build(robot / "r.urdf")
    assert index.check(robot / "ok.stl", "the mesh") == (robot / "ok.stl").resolve()
    with pytest.raises(
        packages.FileOutsideRobotError, match=r"the mesh: .*\.hidden\.stl is a dot-file or lies in a dot"
    ):
        index.check(robot / ".hidden.stl", "the mesh")
    with pytest.raises(
        packages.FileOutsideRobotError, match=r"it leads to .*elsewhere.stl, outside the robot's folders"
    ):
        index.check(outside, "the mesh")
    homeless = packages.PackageIndex()
    with pytest.raises(
        packages.FileOutsideRobotError, match=r"folders \(none\) \(the description file lies in a folder"
    ):
        homeless.check(outside, "the mesh")


# --------------------------------------------------------------------------- passive
def test_vertical_revolutes_skip_malformed_and_zero_axes():
    root = ET.fromstring(
        "<robot>"
        '<joint name="steer" type="revolute"><axis xyz="0 0 1"/></joint>'
        '<joint name="bad" type="revolute"><axis xyz="0 0"/></joint>'
        '<joint name="zero" type="revolute"><axis xyz="0 0 0"/></joint>'
        '<joint name="tilted" type="revolute"><origin rpy="1.5707963267948966 0 0"/><axis xyz="0 1 0"/></joint>'
        "</robot>"
    )
    assert passive._vertical_revolutes(root) == {"steer", "tilted"}


def test_lock_joints_checks_positions_and_joints():
    desc = _desc(_robot().replace('<origin xyz="0 0 0.4" rpy="0 0 0"/>', ""))  # slide_joint: no <origin>
    with pytest.raises(JointNotFoundError, match="nope"):
        passive.lock_position(desc, "nope")
    for value in (math.nan, 2e3):
        with pytest.raises(
            DescriptionError, match=r"lock position of joint 'arm_joint' is .*; give a number in \[-1000"
        ):
            passive.lock_joints(desc, {"arm_joint": value})
    with pytest.raises(
        DescriptionError, match="joint 'tool_joint' is 'fixed'; only prismatic, revolute and continuous"
    ):
        passive.lock_joints(desc, {"tool_joint": 0.0})
    with pytest.raises(JointNotFoundError, match="ghost"):
        passive.lock_joints(desc, {"arm_joint": 0.1, "ghost": 0.0})
    locked = passive.lock_joints(desc, {"slide_joint": 0.25})
    origin = ET.fromstring(locked.urdf).find("joint[@name='slide_joint']/origin")
    assert [float(x) for x in origin.get("xyz").split()] == pytest.approx([0.0, 0.0, 0.25], abs=TOL)


def test_mimic_multiplier_and_offset_must_be_finite_numbers():
    def mimic(attrs: str) -> urdf.Description:
        return _desc(_robot().replace('effort="50" velocity="0.5"/>', f'effort="50" velocity="0.5"/><mimic {attrs}/>'))

    with pytest.raises(
        MimicError, match=r"joint 'slide_joint' <mimic joint='arm_joint' multiplier='two'.*must be numbers"
    ):
        passive.mimic_specs(mimic('joint="arm_joint" multiplier="two"'))
    with pytest.raises(MimicError, match="joint 'slide_joint' <mimic>: multiplier and offset must be finite"):
        passive.mimic_specs(mimic('joint="arm_joint" offset="inf"'))


# --------------------------------------------------------------------------- transmissions
def _with_transmission(body: str) -> str:
    return _robot(extra_joints=body)


@pytest.mark.parametrize(
    "body, words",
    [
        (
            '<transmission name="t"><type>SimpleTransmission</type><joint name="arm_joint"/>'
            '<actuator name="m"><motorInertia>-1</motorInertia></actuator></transmission>',
            r"transmission 't': motor inertia '-1': a rotor inertia must be a finite number ≥ 0",
        ),
        (
            '<transmission name="t"><type>SimpleTransmission</type><joint name="elbow"/></transmission>',
            "transmission 't' names joint 'elbow', which is not a <joint> of the file",
        ),
        (
            '<transmission name="t"><type>SimpleTransmission</type><joint name="arm_joint"/>'
            '<actuator name="m1"/><actuator name="m2"/></transmission>',
            r"transmission 't' \(SimpleTransmission\) has 2 actuators; a simple transmission has one",
        ),
        (
            '<transmission name="t"><type>DifferentialTransmission</type><joint name="arm_joint"/>'
            '<joint name="slide_joint"/><actuator name="m1"/></transmission>',
            r"needs 2 actuators and 2 joints, has 1 and 2",
        ),
        (
            '<transmission name="t"><type>WristTransmission</type><rightActuator name="r"/>'
            '<flexJoint name="arm_joint"/></transmission>',
            r"\(WristTransmission\) lacks leftActuator, rollJoint \(with name=\)",
        ),
        (
            '<ros2_control name="hw"><joint name="elbow"><command_interface name="effort"/></joint></ros2_control>',
            "<ros2_control name='hw'> names joint 'elbow', which is not a <joint> of the file",
        ),
    ],
)
def test_transmission_errors_name_the_transmission(body, words):
    with pytest.raises(TransmissionError, match=words):
        _desc(_with_transmission(body))


def test_transmission_without_actuator_and_with_a_motor_inertia_param():
    desc = _desc(
        _with_transmission(
            '<transmission name="t1"><type>SimpleTransmission</type><joint name="arm_joint"/></transmission>'
            '<transmission name="t2"><type>SimpleTransmission</type><joint name="slide_joint"/>'
            '<actuator name="m2"><param name="other">7</param><param name="motor_inertia">0.002</param></actuator>'
            "</transmission>"
        )
    )
    a1, a2 = desc.actuators
    assert (a1.name, a1.reduction, a1.motor_inertia) == ("arm_joint", 1.0, None)  # named by its joint
    assert (a2.name, a2.motor_inertia) == ("m2", 0.002)


def test_a_four_bar_transmission_in_written_order():
    desc = _desc(
        _with_transmission(
            '<transmission name="fb"><type>FourBarLinkageTransmission</type>'
            '<actuator name="m1"><mechanicalReduction>2</mechanicalReduction></actuator><actuator name="m2"/>'
            '<joint name="arm_joint"><mechanicalReduction>3</mechanicalReduction></joint><joint name="slide_joint"/>'
            "</transmission>"
        )
    )
    rows = [(a.name, a.joint, a.reduction, a.kind) for a in desc.actuators]
    assert rows == [
        ("m1", "arm_joint", 6.0, "four-bar"),
        ("m1", "slide_joint", -3.0 * 1.0 * 2.0, "four-bar"),
        ("m2", "slide_joint", 1.0, "four-bar"),
    ]


# --------------------------------------------------------------------------- robots, notices
def test_robot_arguments_and_options_that_do_not_fit(monkeypatch, tmp_path):
    assert "diff" in known_robots() and known_robots()["diff"]

    class BytesPath:
        def __fspath__(self) -> bytes:
            return b"/tmp/r.urdf"

    with pytest.raises(mmdyn.exceptions.RobotArgumentError, match="got BytesPath"):
        checked_robot_argument(BytesPath())
    with pytest.raises(ParameterError, match=r"xacro_args must map names to values.*not \['a:=1'\]"):
        describe("diff", xacro_args=["a:=1"])
    with pytest.raises(ParameterError, match="robot 'tiago' has no parameter file; params= applies to diff and omni"):
        describe("tiago", params={"arm": {}})
    path = tmp_path / "r" / "r.urdf"
    path.parent.mkdir()
    path.write_text(_robot())
    with pytest.raises(ParameterError, match="params= applies to the built-in robots diff and omni; for .*r.urdf"):
        describe(path, params={"arm": {}})
    with pytest.raises(
        ParameterError, match=r"allow_nonphysical must map link names to the reason.*not \['arm_link'\]"
    ):
        describe(path, allow_nonphysical=["arm_link"])
    import sys

    monkeypatch.setitem(sys.modules, "example_robot_data.robots_loader", None)  # not installed
    with pytest.raises(mmdyn.exceptions.MissingDependencyError, match=r"pip install 'mmdyn\[robots\]'"):
        describe("tiago")


def test_urdf_dir_prefers_the_packaged_folder_and_says_when_there_is_none(monkeypatch, tmp_path):
    from mmdyn.description import notices

    packaged = tmp_path / "site" / "urdf"
    packaged.mkdir(parents=True)
    (packaged / "diff.urdf.xacro").write_text("<robot/>")
    monkeypatch.setattr(notices.resources, "files", lambda pkg: tmp_path / "site")
    assert notices.urdf_dir() == packaged
    (packaged / "diff.urdf.xacro").unlink()
    monkeypatch.setattr(notices, "__file__", str(tmp_path / "a" / "b" / "c" / "d" / "notices.py"))
    with pytest.raises(
        DescriptionError, match=r"cannot find mmdyn's urdf/ folder .*reinstall mmdyn with 'pip install \.'"
    ):
        notices.urdf_dir()


# --------------------------------------------------------------------------- end effector, inertia, consistency
def test_end_effector_given_matched_inside_a_name_or_absent():
    model = _model(_robot().replace('"tool0"', '"my_end_effector_mount"'))
    assert choose_end_effector(model, "slider") == ("slider", "given (ee_frame=)")
    with pytest.raises(FrameNotFoundError, match="nope"):
        choose_end_effector(model, "nope")
    name, how = choose_end_effector(model)
    assert name == "my_end_effector_mount" and "like 'ee/eef/end_effector/endeffector'" in how
    assert _matches("left_end_effector_x", ("end_effector",)) and not _matches("end_of_line", ("end_effector",))
    assert choose_end_effector(pin.Model()) == (None, "the model has no link frame")


def test_inertia_matrix_and_an_asymmetric_tensor():
    assert np.array_equal(inertia_matrix(1, 2, 3, 0.1, 0.2, 0.3), [[1, 0.1, 0.2], [0.1, 2, 0.3], [0.2, 0.3, 3]])
    bad = np.array([[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    (v,) = check_inertia("arm_link", 1.0, bad)
    assert (v.link, v.condition) == ("arm_link", "symmetry")


def test_the_consistency_check_passes_over_joints_without_an_axis():
    text = _robot(
        extra_links=f'<link name="puck">{_inertial()}</link>',
        extra_joints='<joint name="puck_joint" type="floating"><parent link="slider"/><child link="puck"/></joint>',
    )
    desc = _desc(text)
    assert "puck_joint" in desc.joint_order and "puck_joint" not in desc.joint_axes
    model = dmodel.build_model(desc)  # no error: the free joint is not compared with an axis
    assert model.nvs[model.getJointId("puck_joint")] == 6
    check_model(desc, model, "")


# --------------------------------------------------------------------------- sandbox: substitutions, YAML, evaluator
def test_substitution_arguments_are_counted():
    kw = {"packages": {"p": "/p"}, "current_file": "r.xacro"}
    with pytest.raises(sandbox.SubstitutionError, match=r"\$\(find a b\) in r.xacro: \$\(find PKG\) takes one package"):
        sandbox.resolve_substitution("find a b", **kw)
    with pytest.raises(sandbox.SubstitutionError, match=r"\$\(env\) in r.xacro: \$\(env NAME\) takes one variable"):
        sandbox.resolve_substitution("env", **kw)
    with pytest.raises(
        sandbox.SubstitutionError, match=r"\$\(optenv\) in r.xacro: \$\(optenv NAME \[default\]\) needs"
    ):
        sandbox.resolve_substitution("optenv", **kw)
    assert sandbox.resolve_substitution("optenv X a b", **kw) == "a b"
    assert sandbox.resolve_substitution("cwd", **kw) is None


def test_safe_load_yaml_with_extra_constructors():
    def degrees(loader, node):
        return float(loader.construct_scalar(node)) * math.pi / 180

    assert sandbox.safe_load_yaml("a: !degrees 180", extra_constructors={"!degrees": degrees}) == {"a": math.pi}
    import yaml

    with pytest.raises(yaml.YAMLError):
        sandbox.safe_load_yaml("a: !degrees 180")  # not without them


@pytest.mark.parametrize(
    "expr, symbols, value",
    [
        ("sum([1, 2.5], 1)", {}, 4.5),
        ("len(range(3))", {}, 3),
        ("{'a': 1, 'b': x}['b']", {"x": 2}, 2),
        ("d.a + d.get('b', 0)", {"d": {"a": 3}}, 3),
        ("0 and x", {}, 0),
        ("1 or x", {}, 1),
        ("'a-b'.replace('-', '+')", {}, "a+b"),
        ("','.join(reversed(['1', '2']))", {}, "2,1"),  # an iterator: was used up by the size check ('')
        ("[1] + [2]", {}, [1, 2]),
        ("'%s-%d' % ('a', 3)", {}, "a-3"),
    ],
)
def test_restricted_eval_values(expr, symbols, value):
    assert sandbox.restricted_eval(expr, symbols) == value


class _NS(dict):
    """A namespace type, as xacro's NameSpace is one."""


@pytest.mark.parametrize(
    "expr, symbols, words",
    [
        ("ns", {"ns": _NS(a=1)}, "is a namespace: an untrusted xacro may only use its members"),
        ("1j", {}, "complex numbers are not allowed"),
        ("a @ a", {"a": [1]}, "operator MatMult is not allowed"),
        ("{**d}", {"d": {}}, r"'\*\*' in a dict display is not allowed"),
        ("python", {}, "the 'python' namespace cannot be used"),
        ("x._y", {"x": {}}, r"names starting with '_' \('_y'\) cannot be used"),
        ("(1).real", {}, r"attribute '.real' of a int is not allowed"),
        ("abs(*[1])", {}, r"'\*args' and '\*\*kwargs' are not allowed"),
        ("(1).bit_length()", {}, r"calling '.bit_length\(\)' of a int is not allowed"),
        ("range(10**7)", {}, "range.* has 10000000 items, more than the 1000000 allowed"),
        ("sum(['a'])", {}, r"sum\(\) of a str is not allowed"),
        ("s + s", {"s": "x" * 600_000}, "a value of 1200000 items is more than the 1000000 allowed"),
        ("'ab'.join(l)", {"l": ["x"] * 600_000}, "str.join would make more than 1000000 characters"),
    ],
)
def test_restricted_eval_refusals(expr, symbols, words):
    with pytest.raises(sandbox.RestrictedError, match=words):
        sandbox.restricted_eval(expr, symbols, None, (_NS,))


def test_restricted_eval_namespace_members():
    ns = _NS(a=1)
    assert sandbox.restricted_eval("ns.a + 1", {"ns": ns}, None, (_NS,)) == 2
    with pytest.raises(NameError, match="name 'b' is not defined"):
        sandbox.restricted_eval("ns.b", {"ns": ns}, None, (_NS,))
    assert sandbox.restricted_eval("'ab'.upper()", {"ns": ns}, sandbox._default_allowed(), (_NS,)) == "AB"


def test_weight_of_odd_values_and_deep_nests():
    assert sandbox._weight(object()) == 1
    assert sandbox._weight([object(), "ab"]) == 1 + 1 + 2
    nested: list = []
    for _ in range(sandbox.MAX_DEPTH + 3):
        nested = [nested, 1.5]
    with pytest.raises(sandbox.RestrictedError, match="a value nested more than 100 levels deep"):
        sandbox._weight(nested)
    wide = [["x" * 1000] * 10] * 200  # stops counting once over the cap
    assert sandbox._weight(wide) > sandbox.MAX_SEQ


def test_str_replace_that_does_not_grow_is_allowed():
    assert sandbox.restricted_eval("s.replace('ab', 'c')", {"s": "ab" * 10}) == "c" * 10


# --------------------------------------------------------------------------- sandbox: allowed files, child helpers
def test_allowed_files_and_why_not(tmp_path):
    root = tmp_path / "robot"
    (root / ".git").mkdir(parents=True)
    (root / "a.xacro").write_text("<robot/>")
    top = tmp_path / "top.xacro"
    top.write_text("<robot/>")
    link = root / "out"
    link.symlink_to(tmp_path / "elsewhere")
    allowed = sandbox.Allowed([str(root)], [str(top)], own=False)
    assert allowed.root_of(str(root)) == str(root.resolve())
    assert allowed.allows(str(root / "a.xacro")) and allowed.allows(str(top))
    assert not allowed.allows(str(root / ".git" / "config"))
    assert allowed.why_not(str(root / ".git" / "config")).startswith("is a dot-file or lies in a dot-folder of")
    why = allowed.why_not(str(link / "x.yaml"))
    assert "is outside the folder tree of the robot's own package" in why and "(it leads to " in why
    assert "move the robot into a folder of its own" in why  # own=False
    assert "leads to" not in sandbox.Allowed([]).why_not("/nowhere/x") and "(none)" in sandbox.Allowed([]).why_not("/x")


def test_refusals_are_recorded_up_to_ten(monkeypatch):
    monkeypatch.setattr(sandbox, "_REFUSALS", [])
    errors = [sandbox._refuse(f"open {k}") for k in range(12)]
    assert isinstance(errors[0], sandbox.SandboxRefusal)
    assert str(errors[11]) == "the expansion tried to open 11, which the sandbox refuses"
    assert len(sandbox._REFUSALS) == 10
    assert sandbox._event_path(Path("/a/b")) == "/a/b" and sandbox._event_path(b"/c") == "/c"


def test_cause_finds_the_wrapped_refusal_through_loops():
    inner = sandbox.RestrictedError("no")
    outer = RuntimeError("xacro failed")
    outer.exc = inner  # xacro's own wrapper keeps it here
    outer.__context__ = outer  # a loop: visited once
    assert sandbox._cause(outer) is inner
    assert sandbox._cause(ValueError("plain")) is None


def test_sink_passes_the_first_characters_on_and_counts_the_rest():
    target = io.StringIO()
    sink = sandbox._Sink(target, 5)
    assert sink.write("abc") == 3 and sink.write("defgh") == 5 and sink.write("ij") == 2
    sink.flush()
    assert target.getvalue() == "abcde" and sink.dropped == 5 and sink.isatty() is False
    assert sandbox._short("x" * 10) == "x" * 10
    assert sandbox._short("x" * (sandbox.MAX_MESSAGE + 1)).endswith(" [...]")


@pytest.fixture
def restricted_xacro(monkeypatch):
    """render_restricted in this process, xacro's module state put back afterwards."""
    import xacro

    for name in ("safe_eval", "load_yaml", "get_include_files", "eval_extension", "_global_symbols"):
        monkeypatch.setattr(xacro, name, getattr(xacro, name))
    monkeypatch.setattr(xacro, "all_includes", list(xacro.all_includes))
    sandbox._preload()
    return sandbox.render_restricted


_XACRO = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
#: a YAML "billion laughs": 2 · 10**5 values through aliases
_LAUGHS = b"a: &a [1, 1]\n" + b"".join(
    b"%s: &%s [%s]\n" % (k, k, b", ".join([b"*" + p] * 10))
    for p, k in zip([b"a", b"b", b"c", b"d", b"e"], [b"b", b"c", b"d", b"e", b"f"])
)


def test_render_restricted_expands_a_robot_with_yaml_includes_and_args(restricted_xacro, tmp_path):
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / "p.yaml").write_text("r: !degrees 90\nn: 2\n")
    (robot / "part.xacro").write_text(f'<robot {_XACRO}><link name="part_${{n}}"/></robot>')
    (robot / "r.urdf.xacro").write_text(
        f'<robot name="r" {_XACRO}><xacro:arg name="suffix" default="x"/>'
        '<xacro:property name="p" value="${xacro.load_yaml(\'$(dirname)/p.yaml\')}"/>'
        '<xacro:property name="n" value="${p.n}"/><xacro:include filename="$(find robot_pkg)/part.xacro"/>'
        '<xacro:include filename="$(find stubbed)/accessory.xacro"/>'
        '<link name="base_$(arg suffix)_${int(round(p.r * 2 / pi))}"/><link name="e_$(optenv WHERE inside)"/></robot>'
    )
    subst = {"packages": {"robot_pkg": str(robot)}, "stubs": ["stubbed"], "env": {}}
    text = restricted_xacro(str(robot / "r.urdf.xacro"), {"suffix": "y"}, None, subst)
    names = [el.get("name") for el in ET.fromstring(text).iter("link")]
    assert names == ["part_2", "base_y_1", "e_inside"]


@pytest.mark.parametrize(
    "body, files, error, words",
    [
        (
            "<link name=\"${xacro.load_yaml('/etc/hostname')}\"/>",
            {},
            "RestrictedError",
            "xacro.load_yaml of '/etc/hostname'",
        ),
        (
            '<xacro:include filename="/etc/x.xacro"/>',
            {},
            "RestrictedError",
            r"xacro:include of '/etc/x.xacro' is outside",
        ),
        ('<link name="$(eval 1)"/>', {}, "RestrictedError", r"\$\(eval 1\) runs Python; an untrusted xacro may only"),
        ('<link name="$(arg missing)"/>', {}, "XacroException", "xacro argument 'missing' is not defined"),
        ("<link name=\"${xacro.load_yaml('none.yaml')}\"/>", {}, "XacroException", "none.yaml.*No such file"),
        ("<link name=\"${xacro.load_yaml('bin.yaml')}\"/>", {"bin.yaml": b"\xff\xfe"}, "XacroException", "not UTF-8"),
        ("<link name=\"${xacro.load_yaml('bad.yaml')}\"/>", {"bad.yaml": b"a: [1"}, "XacroException", "not valid YAML"),
        (
            "<link name=\"${xacro.load_yaml('big.yaml')}\"/>",
            {"big.yaml": _LAUGHS},
            "RestrictedError",
            "expands .through aliases. to more than",
        ),
    ],
)
def test_render_restricted_refuses_what_a_robot_may_not_do(restricted_xacro, tmp_path, body, files, error, words):
    robot = tmp_path / "robot"
    robot.mkdir()
    for name, data in files.items():
        (robot / name).write_bytes(data)
    (robot / "r.urdf.xacro").write_text(f'<robot name="r" {_XACRO}>{body}</robot>')
    with pytest.raises(Exception) as info:
        restricted_xacro(str(robot / "r.urdf.xacro"))
    found = sandbox._cause(info.value) or info.value
    assert type(found).__name__ == error or type(info.value).__name__ == error, repr(info.value)
    import re

    assert re.search(words, str(found)) or re.search(words, str(info.value)), str(info.value)


def test_render_restricted_caps_the_urdf_it_makes(restricted_xacro, tmp_path, monkeypatch):
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / "r.urdf.xacro").write_text(f'<robot name="r" {_XACRO}><link name="{"x" * 200}"/></robot>')
    monkeypatch.setattr(sandbox, "MAX_URDF_CHARS", 100)
    with pytest.raises(sandbox.RestrictedError, match="the expanded URDF has .* characters, more than the 100 allowed"):
        restricted_xacro(str(robot / "r.urdf.xacro"))


def test_render_restricted_with_the_allowed_files_given_and_a_yaml_size_cap(restricted_xacro, tmp_path, monkeypatch):
    robot = tmp_path / "robot"
    robot.mkdir()
    (robot / "p.yaml").write_text("name: long_enough_to_be_capped\n")
    (robot / "r.urdf.xacro").write_text(
        f"<robot name=\"r\" {_XACRO}><link name=\"${{xacro.load_yaml('p.yaml')['name']}}\"/></robot>"
    )
    allowed = sandbox.Allowed([str(robot)], [str(robot / "r.urdf.xacro")])
    text = restricted_xacro(str(robot / "r.urdf.xacro"), None, allowed)
    assert ET.fromstring(text).find("link").get("name") == "long_enough_to_be_capped"
    monkeypatch.setattr(sandbox, "MAX_YAML_BYTES", 10)
    with pytest.raises(Exception) as info:
        restricted_xacro(str(robot / "r.urdf.xacro"), None, allowed)
    found = sandbox._cause(info.value)
    assert isinstance(found, sandbox.RestrictedError) and "the file is larger than 10 bytes" in str(found)
