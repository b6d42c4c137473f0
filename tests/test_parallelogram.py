"""The omni arm's closed loop: an exact constant linear coupling of the tree joints."""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn

from .helpers import random_states


def _gap(robot, q):
    a = robot.frame_placement(q, "link3_tip").translation
    b = robot.frame_placement(q, "link4_closure").translation
    return float(np.linalg.norm(a - b))


def test_loop_closes_at_random_configurations(omni):
    (closure,) = omni.description.closures
    assert (closure.frame_a, closure.frame_b) == ("link3_tip", "link4_closure")
    gaps = [_gap(omni, q) for q, _ in random_states(omni, 200, seed=11)]
    assert max(gaps) < 1e-12


def test_loop_stays_closed_along_a_motion(omni):
    # integrating v = S(q) η keeps the passive joints on the coupling (exactly linear)
    q, eta = random_states(omni, 1, seed=5)[0]
    for _ in range(200):
        q = omni.integrate(q, omni.v(q, eta), 0.01)
    assert _gap(omni, q) < 1e-12


def test_a_wrong_coupling_opens_the_loop():
    # the test can fail: with link4 following 0.9 (q2 - q1) the hinge points separate
    robot = mmdyn.load("omni", couplings={})
    robot.coupling.G[1] *= 0.9
    gaps = [_gap(robot, q) for q, _ in random_states(robot, 20, seed=2)]
    assert min(gaps) > 1e-4


def test_reduced_arm_inertia_is_GT_M_G(omni):
    q, _ = random_states(omni, 1, seed=7)[0]
    M = omni.full(q, np.zeros(omni.nv)).M
    m = omni.model
    tree = ["q1_joint", "q2_joint", "link3_joint", "link4_joint", "q3_joint"]
    idx = [m.idx_vs[m.getJointId(n)] for n in tree]
    G = np.array([[1, 0, 0], [0, 1, 0], [1, -1, 0], [-1, 1, 0], [0, 0, 1]], dtype=float)
    arm = omni.reduced(q, omni.zero_velocity()).D[3:, 3:]
    np.testing.assert_allclose(arm, G.T @ M[np.ix_(idx, idx)] @ G, rtol=1e-12, atol=1e-15)


def test_parallelogram_needs_l3_equal_l1():
    with pytest.raises(mmdyn.ParameterError, match="l3 == l1"):
        mmdyn.load("omni", params={"arm": {"l3": 0.21}})
