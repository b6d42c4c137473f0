"""Descriptions: the xacros carry the papers' tables; kinematics match the papers' formulas."""

from __future__ import annotations

import io

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import mmdyn
from mmdyn.description import describe, load_params, render_xacro, urdf_dir

from .helpers import random_states


def _body(robot, link):
    """Pinocchio inertia of the body that carries URDF link ``link`` (fixed links merged)."""
    fid = robot.model.getFrameId(link)
    return robot.model.inertias[robot.model.frames[fid].parentJoint]


def test_total_masses_equal_the_papers(diff, omni):
    # diff, Table 1: m_1 + m_2 + m_3; omni, Table I: m_0 + ... + m_5
    assert diff.total_mass == pytest.approx(8.971 + 1.308 + 1.045, abs=1e-12)
    assert omni.total_mass == pytest.approx(11.8316 + 0.2404 + 0.1769 + 0.1647 + 0.6104 + 0.1350, abs=1e-12)


def test_diff_link_inertias_are_table_1(diff):
    I2 = _body(diff, "link1")
    assert I2.mass == pytest.approx(1.308)
    np.testing.assert_allclose(I2.lever, [0.2, 0, 0], atol=1e-15)
    np.testing.assert_allclose(I2.inertia, np.diag([0.0003358, 0.016, 0.017]), atol=1e-15)
    I3 = _body(diff, "link2")
    assert I3.mass == pytest.approx(1.045)
    np.testing.assert_allclose(I3.lever, [0.156532, 0, 0], atol=1e-15)
    np.testing.assert_allclose(I3.inertia, np.diag([0.0006392, 0.007, 0.008]), atol=1e-15)


def test_omni_link_inertias_follow_the_documented_mapping(omni):
    params = load_params(urdf_dir() / "omni.yaml")
    for k in range(1, 6):
        p = params["arm"][f"link{k}"]
        body = _body(omni, f"link{k}")
        assert body.mass == pytest.approx(p["mass"])
        np.testing.assert_allclose(body.lever, [p["com_x"], 0, p["com_z"]], atol=1e-15)
        expected = np.array(
            [[p["ixx"], p["ixy"], p["ixz"]], [p["ixy"], p["iyy"], p["iyz"]], [p["ixz"], p["iyz"], p["izz"]]]
        )
        np.testing.assert_allclose(body.inertia, expected, atol=1e-15)
    # link 3 as reconstructed: 1.53e-4 is the xy product
    assert _body(omni, "link3").inertia[0, 1] == pytest.approx(1.53e-4)


def test_omni_wheel_geometry_reproduces_A_bar_of_eq_20(omni):
    s3, L = np.sqrt(3) / 2, 0.28698
    A_bar = np.array([[-0.5, -0.5, 1.0], [s3, -s3, 0.0], [L, L, L]])
    np.testing.assert_allclose(omni.base_map.A_bar, A_bar, atol=1e-12)
    np.testing.assert_allclose(omni.base_map.R_bar, 0.0625 * np.eye(3), atol=1e-15)


def test_wheel_radius_and_track_are_read_from_the_urdf(diff, tiago):
    assert [w.radius for w in diff.wheels] == [pytest.approx(0.040)] * 2
    assert diff.base_map.half_track == pytest.approx(0.1125)
    # TIAGo: wheel cylinders of radius 0.0985 at y = ±0.2022 (tiago.urdf)
    assert [w.radius for w in tiago.wheels] == [pytest.approx(0.0985)] * 2
    assert tiago.base_map.half_track == pytest.approx(0.2022)


def _paper_diff_end_effector(p, qm):
    """Eq. (1) of the diff paper."""
    x, y, th, f1, f2 = qm
    Lx, Ly = p["arm"]["L_x"], p["arm"]["L_y"]
    L1, L2 = p["arm"]["link1"]["length"], p["arm"]["link2"]["length"]
    R, h = p["wheels"]["radius"], p["chassis"]["height"]
    reach = L1 * np.cos(f1) + L2 * np.cos(f1 + f2)
    return np.array(
        [
            x + Ly * np.cos(th) - Lx * np.sin(th) + reach * np.cos(th),
            y + Lx * np.cos(th) + Ly * np.sin(th) + reach * np.sin(th),
            R + h / 2 + L2 * np.sin(f1 + f2) + L1 * np.sin(f1),
        ]
    )


@pytest.mark.parametrize("L_x", [0.0, 0.035])
def test_diff_end_effector_matches_eq_1(L_x):
    # L_x = 0 in Table 1; a non-zero value exercises the lateral sign convention.
    robot = mmdyn.load("diff", params={"arm": {"L_x": L_x}})
    for q, _ in random_states(robot, 25, seed=1):
        qm = robot.coordinates(q)
        pos = robot.frame_placement(q, "end_effector").translation
        np.testing.assert_allclose(pos, _paper_diff_end_effector(robot.description.params, qm), atol=1e-12)


def test_xacro_renders_standalone_with_its_default_parameter_file():
    # `xacro urdf/diff.urdf.xacro` must work without mmdyn (load_yaml relative to the file)
    urdf = render_xacro(urdf_dir() / "diff.urdf.xacro")
    m1 = pin.buildModelFromXML(urdf, pin.JointModelPlanar())
    m2 = mmdyn.load("diff").model
    assert [n for n in m1.names] == [n for n in m2.names]
    for a, b in zip(m1.inertias, m2.inertias):
        np.testing.assert_allclose(a.toDynamicParameters(), b.toDynamicParameters(), atol=1e-15)


@pytest.mark.parametrize("name", ["diff", "omni"])
def test_pinocchio_kinematics_agree_with_yourdfpy(name):
    """An independent URDF reader (yourdfpy) gives the same link placements."""
    robot = mmdyn.load(name)
    urdf = yourdfpy.URDF.load(io.StringIO(robot.description.urdf), load_meshes=False, build_scene_graph=True)
    model, data = robot.model, robot.data
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = robot.neutral()
        cfg = {}
        for j in range(2, model.njoints):
            a = rng.uniform(-np.pi, np.pi)
            i = model.idx_qs[j]
            if model.nqs[j] == 2:
                q[i : i + 2] = [np.cos(a), np.sin(a)]
            else:
                q[i] = a
            cfg[model.names[j]] = a
        urdf.update_cfg(cfg)
        pin.framesForwardKinematics(model, data, q)
        for link in ("end_effector", "link2", "wheel_left_link" if name == "diff" else "wheel3_link"):
            T = urdf.get_transform(link, "base_link")
            np.testing.assert_allclose(data.oMf[model.getFrameId(link)].homogeneous, T, atol=1e-12)


def test_parameter_override_reaches_the_model():
    robot = mmdyn.load("diff", params={"wheels": {"spin_inertia": 2e-3}})
    wheel = _body(robot, "wheel_left_link")
    np.testing.assert_allclose(np.diag(wheel.inertia), [1e-3, 1e-3, 2e-3], atol=1e-15)
    # the chassis yaw inertia gives back the wheels' transverse inertia: total stays I_1zz
    chassis = describe("diff", params={"wheels": {"spin_inertia": 2e-3}}).links["chassis"]
    assert chassis.inertia[2, 2] == pytest.approx(0.098 - 2e-3)
