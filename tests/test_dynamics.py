"""Full-tree identities (after Pinocchio's unittest/python/bindings_rnea.py), per robot.

Tolerances: identities that hold to rounding are checked at 1e-10 relative; those that
use central finite differences (step 1e-6) at 1e-6 relative.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.conventions import world_bias, world_mass_matrix

from .helpers import along, random_states, rel_err

ROBOTS = ["diff", "omni", "tiago"]


@pytest.fixture(params=ROBOTS)
def robot(request, robots):
    return robots[request.param]


def _states(robot, n=10, seed=0):
    rng = np.random.default_rng(seed)  # one stream: a different tree velocity for each state
    return [(q, rng.standard_normal(robot.nv)) for q, _eta in random_states(robot, n, seed=seed)]  # any tree velocity


def test_mass_matrix_symmetric_and_psd(robot):
    for q, v in _states(robot):
        M = robot.full(q, v).M
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > -1e-12


def test_mass_matrix_definite_where_every_dof_has_inertia(omni, tiago, diff):
    # omni wheels carry J̄ and TIAGo's wheels their URDF inertia: M is positive definite.
    for robot in (omni, tiago):
        for q, v in _states(robot, 5):
            assert np.linalg.eigvalsh(robot.full(q, v).M).min() > 1e-9
    # diff follows the paper: massless wheels, so M is singular in the wheel rows ...
    q, v = _states(diff, 1)[0]
    M = diff.full(q, v).M
    w = [diff.model.idx_vs[diff.model.getJointId(n)] for n in diff.wheel_joints]
    assert np.abs(M[w]).max() == 0.0
    # ... and the reduced inertia D̄ is what is definite (tests/test_reduction.py)


def test_coriolis_times_v_plus_gravity_is_nle(robot):
    for q, v in _states(robot):
        t = robot.full(q, v)
        assert rel_err(t.C @ v + t.G, t.nle) < 1e-10


def test_gravity_is_rnea_at_rest(robot):
    m, d = robot.model, robot.data
    for q, v in _states(robot):
        G = robot.full(q, v).G
        assert rel_err(G, pin.rnea(m, d, q, np.zeros(m.nv), np.zeros(m.nv))) < 1e-12


def test_mass_matrix_columns_are_rnea_differences(robot):
    m, d = robot.model, robot.data
    q, v = _states(robot, 1)[0]
    t = robot.full(q, v)
    zero = np.zeros(m.nv)
    for i in range(0, m.nv, max(1, m.nv // 7)):
        e = np.zeros(m.nv)
        e[i] = 1.0
        col = pin.rnea(m, d, q, zero, e) - t.G
        assert rel_err(col, t.M[:, i]) < 1e-10


def test_Mdot_minus_2C_is_skew_with_Mdot_by_finite_differences(robot):
    eps = 1e-6
    for q, v in _states(robot, 5, seed=3):
        t = robot.full(q, v)
        Mp = robot.full(along(robot, q, v, eps), v).M
        Mm = robot.full(along(robot, q, v, -eps), v).M
        Mdot = (Mp - Mm) / (2 * eps)
        N = Mdot - 2 * t.C
        scale = max(1.0, np.abs(Mdot).max())
        assert np.abs(N + N.T).max() / scale < 1e-6
        # and Ṁ = C + Cᵀ (Pinocchio's C is the Christoffel one)
        assert np.abs(Mdot - t.C - t.C.T).max() / scale < 1e-6


def test_world_frame_conversion_matches_a_world_frame_model(robot):
    """A tree with root prismatic-x, prismatic-y, revolute-z has world-frame velocities.

    Its M and nle must equal mmdyn's body-frame ones converted with
    ``mmdyn.conventions``: M_w = Tᵀ M T, h_w = Tᵀ (M Ṫ q̇_w + h).
    """
    root = pin.JointModelComposite(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    mw = pin.buildModelFromXML(robot.description.urdf, root)
    mw.gravity = robot.model.gravity
    dw = mw.createData()
    for q, v in _states(robot, 4, seed=9):
        x, y, c, s = q[:4]
        th = np.arctan2(s, c)
        qw = np.concatenate([[x, y, th], q[4:]])
        qdot_w = np.concatenate([[c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]], v[3:]])
        t = robot.full(q, v)
        Mw = pin.crba(mw, dw, qw)
        Mw = np.triu(Mw) + np.triu(Mw, 1).T
        assert rel_err(world_mass_matrix(t.M, th), Mw) < 1e-10
        assert rel_err(world_bias(t.M, t.nle, th, qdot_w), pin.nonLinearEffects(mw, dw, qw, qdot_w)) < 1e-10


def test_bad_inputs_are_rejected_clearly(diff):
    q, v = diff.neutral(), np.zeros(diff.nv)
    with pytest.raises(mmdyn.DimensionError, match=r"shape \(10,\).*cos/sin"):
        diff.full(q[:5], v)
    with pytest.raises(mmdyn.DimensionError, match=r"v must have shape \(7,\)"):
        diff.full(q, v[:4])
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(mmdyn.InvalidStateError, match="non-finite entries at indices \\[3\\]"):
        diff.full(bad, v)
    bad = q.copy()
    bad[2] = 2.0  # cos θ = 2
    with pytest.raises(mmdyn.InvalidStateError, match="not on the configuration manifold"):
        diff.full(bad, v)
