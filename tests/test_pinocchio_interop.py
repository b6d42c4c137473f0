"""Pinocchio interoperability: ``mmdyn.load(RobotWrapper | Model)`` and ``robot.wrapper``.

A model the user built from a file (``RobotWrapper.BuildFromURDF(path, dirs,
pin.JointModelPlanar())``), loaded with what a bare model lacks given as options, has the
same reduced dynamics as ``mmdyn.load(path)``: D̄, C̄η, Ḡ, P, S and η̇ within 1e-12
(relative to max(1, |x|∞)) at seeded random states.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import MmdynError, ModelInputError

DATA = Path(__file__).parent / "data"
TOL = 1e-12


def _file_of(ref: mmdyn.MobileManipulator, tmp_path: Path) -> Path:
    """The URDF file ``ref`` was described from (a built-in xacro's expansion written out)."""
    src = Path(ref.description.source)
    if src.suffix == ".urdf":
        return src
    out = tmp_path / "robot" / f"{ref.name}.urdf"
    out.parent.mkdir()
    out.write_text(ref.description.urdf)
    return out


def _what_a_model_lacks(ref: mmdyn.MobileManipulator, path: Path) -> dict:
    """The options a bare Pinocchio model needs to be ``ref``: base, wheels, transmissions,
    couplings, the file's joint order, the passive forces as ``ref`` has them."""
    kw: dict = {
        "base": ref.base_type,
        "wheel_joints": list(ref.wheel_joints),
        "transmissions": {a: dict(d) for a, d in zip(ref.actuator_names, ref.actuator_drives)},
        "joint_order": [j.get("name") for j in ET.parse(path).getroot().findall("joint")],
        "joint_damping": ref.joint_friction is not None,
        "joint_friction": ref.joint_friction is not None,
        "ee_frame": ref.ee_frame,
    }
    if ref.mimic_joints:  # BuildFromURDF reads <mimic> joints as plain ones: say which
        kw["mimic"] = dict(ref.mimic_joints)
    c = ref.coupling
    if c is not None:  # the file's own couplings (<mmdyn:coupling>), not the mimic joints
        kw["couplings"] = {
            dep: {ind: float(c.G[i, k]) for k, ind in enumerate(c.joints) if c.G[i, k]}
            for i, dep in enumerate(c.dependent)
            if dep not in ref.mimic_joints
        }
    return kw


def _same_dynamics(a: mmdyn.MobileManipulator, b: mmdyn.MobileManipulator, seed: int, n: int = 4) -> float:
    """The largest relative difference of D̄, C̄η, Ḡ, P, S, η̇ over ``n`` seeded random states."""
    assert a.eta_names == b.eta_names and a.actuator_names == b.actuator_names
    assert a.model.names.tolist() == b.model.names.tolist()  # the same q layout
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(n):
        q, eta = a.random_state(rng)
        tau = rng.standard_normal(a.nu)
        ra, rb = a.reduced(q, eta), b.reduced(q, eta)
        pairs = [(getattr(ra, k), getattr(rb, k)) for k in ("D", "Ceta", "G", "P", "S")]
        pairs.append((a.eta_dot(q, eta, tau), b.eta_dot(q, eta, tau)))
        for x, y in pairs:
            worst = max(worst, float(np.abs(x - y).max() / max(1.0, np.abs(x).max())))
    return worst


CASES = [
    ("diff", {}, 1),
    ("omni", {}, 2),
    ("tiago", {}, 3),
    (str(DATA / "skid_arm.urdf"), {"base": "skid"}, 4),
    (str(DATA / "caster_mimic.urdf"), {}, 5),
    (str(DATA / "tricycle_arm.urdf"), {}, 6),  # a steered base
]


@pytest.mark.filterwarnings("ignore::mmdyn.MmdynWarning")  # the papers' link inertias, merged (triangle inequality)
@pytest.mark.parametrize("name, options, seed", CASES, ids=lambda x: Path(str(x)).stem if isinstance(x, str) else None)
def test_a_user_built_robot_wrapper_has_the_files_reduced_dynamics(name, options, seed, tmp_path):
    ref = mmdyn.load(name, **options)
    path = _file_of(ref, tmp_path)
    wrapper = pin.RobotWrapper.BuildFromURDF(str(path), list(ref.description.package_dirs), pin.JointModelPlanar())
    robot = mmdyn.load(wrapper, **_what_a_model_lacks(ref, path))
    assert robot.base_kind == ref.base_kind and robot.wheel_joints == ref.wheel_joints
    assert robot.ee_frame == ref.ee_frame and robot.locked_joints.keys() == ref.locked_joints.keys()
    assert _same_dynamics(ref, robot, seed) <= TOL
    np.testing.assert_array_equal(robot.neutral(), ref.neutral())  # offsets of the mimic joints too
    assert robot.mimic_joints == ref.mimic_joints
    assert np.array_equal(robot.effort_limits, ref.effort_limits)
    assert robot.joint_table().to_dict() == ref.joint_table().to_dict()  # q, v, η, τ, limits, statuses
    # the wrapper's geometry came along: as many visual objects as the file's own
    assert len(robot.wrapper.visual_model.geometryObjects) == len(ref.wrapper.visual_model.geometryObjects)


@pytest.mark.filterwarnings("ignore::mmdyn.MmdynWarning")
def test_a_bare_pinocchio_model_loads_with_its_wheel_radius_given(tmp_path):
    ref = mmdyn.load("diff")
    path = _file_of(ref, tmp_path)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelPlanar())
    kw = _what_a_model_lacks(ref, path)
    robot = mmdyn.load(model, **kw, wheel_radius={w.joint: w.radius for w in ref.wheels})
    assert _same_dynamics(ref, robot, 11) <= TOL
    assert robot.wrapper.visual_model.ngeoms == 0  # no geometry given, none made up
    # the model order of η by default (no joint_order): the same robot, its η in Pinocchio's order
    kw.pop("joint_order")
    plain = mmdyn.load(model, **kw)
    assert set(plain.eta_names) == set(ref.eta_names)


def test_the_wheel_radius_comes_from_the_collision_cylinders(tmp_path):
    ref = mmdyn.load(str(DATA / "skid_arm.urdf"), base="skid")
    w = pin.RobotWrapper.BuildFromURDF(str(DATA / "skid_arm.urdf"), [], pin.JointModelPlanar())
    robot = mmdyn.load(w.model, base="skid", collision_model=w.collision_model, visual_model=w.visual_model)
    assert [x.radius for x in robot.wheels] == [x.radius for x in ref.wheels]


def test_robot_wrapper_of_a_file_robot_is_a_pinocchio_robot_wrapper():
    robot = mmdyn.load("tiago")
    w = robot.wrapper
    assert isinstance(w, pin.RobotWrapper) and w.model is robot.model
    assert w.visual_model.ngeoms > 10 and w.collision_model.ngeoms > 10
    assert np.array_equal(w.q0, robot.neutral()) and np.array_equal(robot.q0, robot.neutral())
    assert robot.wrapper is w  # built once
    # a Pinocchio call on it: the frames' placements are the robot's
    w.framesForwardKinematics(robot.q0)
    fid = robot.frame_id(robot.ee_frame)
    assert np.allclose(w.data.oMf[fid].homogeneous, robot.frame_placement(robot.q0, robot.ee_frame).homogeneous)
    for g in w.visual_model.geometryObjects:  # every mesh resolved to a real file
        if g.meshPath and Path(g.meshPath).suffix:
            assert Path(g.meshPath).is_file()


def test_robot_wrapper_refuses_a_mesh_outside_the_robots_folder(tmp_path):
    secret = tmp_path / "outside" / "secret.stl"
    secret.parent.mkdir()
    secret.write_text("solid x\nendsolid x\n")
    pkg = tmp_path / "robot"
    pkg.mkdir()
    text = (DATA / "skid_arm.urdf").read_text()
    bad = text.replace(
        '<link name="base_link">',
        '<link name="base_link"><visual><geometry><mesh filename="../outside/secret.stl"/></geometry></visual>',
        1,
    )
    assert bad != text
    (pkg / "r.urdf").write_text(bad)
    robot = mmdyn.load(str(pkg / "r.urdf"), base="skid")
    from mmdyn.description.packages import FileOutsideRobotError

    with pytest.raises(FileOutsideRobotError, match="secret.stl.*outside the robot's folders"):
        _ = robot.wrapper


@pytest.mark.parametrize(
    "root, words",
    [
        (pin.JointModelFreeFlyer(), "free-flyer root joint.*JointModelPlanar"),
        (None, "no root joint.*JointModelPlanar"),
    ],
)
def test_a_free_flyer_or_fixed_root_is_refused_with_the_fix(root, words):
    path = str(DATA / "skid_arm.urdf")
    model = pin.buildModelFromUrdf(path) if root is None else pin.buildModelFromUrdf(path, root)
    with pytest.raises(ModelInputError, match=words):
        mmdyn.load(model, base="skid")


def test_options_that_do_not_fit_a_model_are_refused():
    model = pin.buildModelFromUrdf(str(DATA / "skid_arm.urdf"), pin.JointModelPlanar())
    with pytest.raises(ModelInputError, match="params= applies to a robot loaded from a name or a file"):
        mmdyn.load(model, base="skid", params={"wheels": {}})
    with pytest.raises(ModelInputError, match="visual_model= and collision_model= go with a pinocchio.Model"):
        mmdyn.load("diff", visual_model=pin.GeometryModel())
    with pytest.raises(ModelInputError, match="not a moving joint of the model"):
        mmdyn.load(model, base="skid", transmissions={"m": {"nope": 1.0}})
    with pytest.raises(ModelInputError, match="finite non-zero"):
        mmdyn.load(model, base="skid", transmissions={"m": {"elbow_joint": 0.0}})
    with pytest.raises(ModelInputError, match=r"give \(primary joint, multiplier, offset\)"):
        mmdyn.load(model, base="skid", mimic={"elbow_joint": "shoulder_lift_joint"})
    with pytest.raises(ModelInputError, match="mimic= goes with a Pinocchio model"):
        mmdyn.load("diff", mimic={"phi2_joint": ("phi1_joint", 1.0, 0.0)})
    with pytest.raises(MmdynError, match="joint_order must list every moving joint once"):
        mmdyn.load(model, base="skid", joint_order=["elbow_joint"])


def test_the_docs_page_examples_run():
    """docs/pinocchio.md's Python blocks run as written (from the checkout's root)."""
    import os
    import re

    root = Path(__file__).parent.parent
    text = (root / "docs" / "pinocchio.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 3
    here = os.getcwd()
    os.chdir(root)
    try:
        scope: dict = {}
        for code in blocks:
            exec(compile(code, "docs/pinocchio.md", "exec"), scope)
    finally:
        os.chdir(here)
    assert scope["row"].tau == ((8, 1.0),) and scope["bare"].wheels[0].radius == 0.1651
