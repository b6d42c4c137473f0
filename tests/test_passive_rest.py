"""``robot.configuration()`` starts passive suspension joints at their spring's rest position.

With ``suspension="passive"`` (:mod:`mmdyn.reduction.passive`) the spring–dampers are
preloaded to hold the robot at rest at q_rest, so ``configuration()`` puts each suspension
joint at q_rest unless ``joints`` gives it.  q_rest is the joint's lock position (0 clipped into
its URDF limits): 0 for erd's ``tiago_dual``; a copy of ``tests/data/caster_mimic.urdf`` with
suspension limits [2 mm, 5 mm] gives a nonzero rest (2 mm).  At that configuration, zero
velocity and τ holding the arms' gravity (least squares on P, as in
``tests/test_suspension_passive.py``), η̇ ≈ 0 (1e-9).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import mmdyn

from .test_passive_joints import SMALL

SUSP = ("suspension_left_joint", "suspension_right_joint")
REST = 0.002  # m: the lower limit of the shifted small robot's suspension joints


def _load(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the small URDF's cylinder-radius note
        return mmdyn.load(path, **kw)


@pytest.fixture(scope="module")
def robots(tmp_path_factory):
    text = SMALL.read_text()
    old = '<limit lower="-0.005" upper="0.005"'
    assert text.count(old) == 2
    shifted = tmp_path_factory.mktemp("rest") / "caster_mimic_rest.urdf"
    shifted.write_text(text.replace(old, f'<limit lower="{REST}" upper="0.005"'))
    return {
        "tiago_dual": _load("tiago_dual", suspension="passive", actuators="all"),  # its hands: every joint driven
        "shifted": _load(shifted, suspension="passive"),
    }


@pytest.fixture(params=["tiago_dual", "shifted"], scope="module")
def robot(request, robots):
    return robots[request.param]


def _susp_q(robot, q):
    return np.array([q[robot.model.idx_qs[robot.model.getJointId(n)]] for n in SUSP])


def test_the_rest_positions_are_the_lock_positions(robots):
    assert {e.joint: e.rest for e in robots["tiago_dual"].suspension.elements} == dict.fromkeys(SUSP, 0.0)
    assert {e.joint: e.rest for e in robots["shifted"].suspension.elements} == dict.fromkeys(SUSP, REST)


def test_configuration_puts_the_suspension_at_rest(robot):
    rest = {e.joint: e.rest for e in robot.suspension.elements}
    q = robot.configuration(0.3, -0.2, 0.4)
    assert np.array_equal(_susp_q(robot, q), [rest[n] for n in SUSP])
    assert np.array_equal(q, robot.configuration(0.3, -0.2, 0.4, joints={}))
    assert np.array_equal(robot.configuration(), robot.neutral())


def test_a_suspension_joint_given_in_joints_wins(robot):
    q = robot.configuration(joints={SUSP[0]: 0.004})
    rest = {e.joint: e.rest for e in robot.suspension.elements}
    assert np.array_equal(_susp_q(robot, q), [0.004, rest[SUSP[1]]])


def test_configuration_is_a_rest_equilibrium(robot):
    q, eta = robot.configuration(0.3, -0.2, 0.4), robot.zero_velocity()
    iu = [robot.eta_names.index(n) for n in SUSP]
    assert np.abs(robot.eta_dot(q, eta, np.zeros(robot.nu))[iu]).max() < 1e-9
    t = robot.reduced(q, eta, coriolis_matrix=False)
    tau, *_ = np.linalg.lstsq(t.P, t.h, rcond=None)  # hold the arms' weight
    assert np.abs(robot.eta_dot(q, eta, tau)).max() < 1e-9
