"""Every compiled formula equals its plain, readable reference (≤ 1e-12, relative to max(1, |ref|)).

The references (what a reader reads) and their compiled twins:

* the control laws — :mod:`mmdyn.control.laws` (each controller's ``reference_acceleration``)
  against the kernels of :data:`mmdyn.fast.laws.LAWS` (``Controller.acceleration`` runs the
  controller's ``law_kernel``), at seeded random states and times; a law added to ``LAWS``
  without a case here fails :func:`test_every_compiled_law_has_a_plain_reference_here`;
* the reduced dynamics — :func:`mmdyn.reduction.reduced.plain_terms` / ``plain_eta_dot``
  against the compiled terms and η̇ of :mod:`mmdyn.fast.reduced` (and the computed torque);
  whole runs against the straightforward loop: ``tests/test_perf.py``;
* the RK4 + ZOH step — :class:`mmdyn.simulation.ZOHStep` (:func:`mmdyn.simulation.rk4_step`)
  against :class:`mmdyn.fast.FastZOHStep`: ``tests/test_perf.py::test_fast_step_equals_the_reference_step``
  (and both against an RK4 written out independently: ``tests/test_integrator_exact.py``);
* the planar rotation — :func:`mmdyn.conventions.rotate` / ``rotate_back`` against ``rotation(θ)``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.control import ArmLeaderFollower, Controller, HolonomicComputedTorque, computed_torque
from mmdyn.control.generic import holonomic_reference, leader_follower_reference
from mmdyn.conventions import rotate, rotate_back, rotation
from mmdyn.fast.laws import LAWS, holonomic_law, leader_follower_law
from mmdyn.papers.diff import DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.papers.diff.reference import ArmGeometry
from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
from mmdyn.perf import StraightModel
from mmdyn.reduction.reduced import plain_eta_dot, plain_terms
from mmdyn.trajectories import Harmonic
from mmdyn.trajectories.planar import Lemniscate

from .helpers import random_states, rel_err

TOL = 1e-12
SKID = Path(__file__).parent / "data" / "skid_arm.urdf"
PATH = Lemniscate((0.0, 0.0), 1.5, 0.4)


def _arm(n: int) -> list[Harmonic]:
    return [Harmonic.sin(0.3 + 0.1 * j, 0.5 + 0.2 * j, 0.1 * j) for j in range(n)]


def _omni(robots):
    return OmniComputedTorque(robots["omni"], omni_paper_reference())


def _omni_body(robots):
    return OmniComputedTorque(robots["omni_body"], omni_paper_reference(eta_frame="body"))


def _diff(robots):
    robot = robots["diff"]
    return DiffLeaderFollower(
        robot,
        diff_paper_reference("lemniscate", ArmGeometry.from_robot(robot)),
        DiffGains([30, 40, 50, 60], [20, 30, 100, 300, 350]),
    )  # distinct gains: no mix-up hides


def _holonomic(robots, name):
    robot = robots[name]
    frame = "body" if name == "omni_body" else "world"
    ref = holonomic_reference(PATH, _arm(robot.n_eta - 3), theta=Harmonic.sin(0.4, 0.6), eta_frame=frame)
    return HolonomicComputedTorque(
        robot, ref, kp=np.linspace(1.0, 3.0, robot.n_eta), kd=np.linspace(2.0, 4.0, robot.n_eta)
    )


def _leader_follower(robots, name):
    robot = robots[name] if name in robots else _skid()
    n_arm = robot.n_eta - 2
    return ArmLeaderFollower(
        robot,
        leader_follower_reference(PATH, _arm(n_arm)),
        base_kp=(40.0, 60.0),
        base_k=(30.0, 20.0, 150.0),
        arm_kp=np.linspace(100, 400, n_arm),
        arm_kd=np.linspace(20, 50, n_arm),
    )


_SKID: list = []


def _skid():
    if not _SKID:
        _SKID.append(mmdyn.load(SKID, base="skid"))
    return _SKID[0]


#: (case, its compiled kernel, the controller builder); the papers' controllers run the
#: generic kernels on their own gain layout (checked here with distinct gains)
CASES = [
    ("omni", holonomic_law, _omni),
    ("omni_body", holonomic_law, _omni_body),
    ("diff", leader_follower_law, _diff),
    ("holonomic-omni", holonomic_law, lambda r: _holonomic(r, "omni")),
    ("holonomic-omni_body", holonomic_law, lambda r: _holonomic(r, "omni_body")),
    ("leader_follower-diff", leader_follower_law, lambda r: _leader_follower(r, "diff")),
    ("leader_follower-skid", leader_follower_law, lambda r: _leader_follower(r, "skid")),
]


def test_every_compiled_law_has_a_plain_reference_here():
    assert {id(k) for _, k, _ in CASES} == {id(k) for k in LAWS}


@pytest.mark.parametrize("case,kernel,build", CASES, ids=[c[0] for c in CASES])
def test_compiled_law_equals_its_plain_reference(robots, case, kernel, build):
    law: Controller = build(robots)
    assert law.law_kernel is kernel  # the twin under test is the one the compiled loop runs
    robot = law.robot
    rng = np.random.default_rng(1300 + len(case))
    worst = 0.0
    for q, eta in random_states(robot, 25, seed=1301 + len(case), velocity_scale=0.7):
        t = float(rng.uniform(0.0, 12.0))
        plain = law.reference_acceleration(t, q, eta)
        compiled = Controller.acceleration(law, t, q, eta)
        assert plain.shape == compiled.shape == (robot.n_eta,)
        assert np.all(np.isfinite(plain))
        worst = max(worst, rel_err(compiled, plain))
    assert worst <= TOL, worst


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body", "tiago"])
def test_compiled_reduced_dynamics_equal_the_plain_reference(robots, name):
    robot = robots[name]
    assert robot.dynamics.fast is not None
    data = robot.model.createData()
    rng = np.random.default_rng(77)
    for q, eta in random_states(robot, 5, seed=78):
        tau = rng.standard_normal(robot.nu)
        plain = plain_terms(robot.model, data, robot.reduction, robot.B, q, eta)
        fast = robot.dynamics.terms(q, eta, coriolis_matrix=False)
        for f in ("D", "h", "P", "S", "Sdot_eta"):
            assert rel_err(getattr(fast, f), getattr(plain, f)) <= TOL, f
        assert rel_err(robot.eta_dot(q, eta, tau), plain_eta_dot(plain, tau)) <= TOL
        # the computed torque (compiled, memoised) against the plain model's
        a = rng.standard_normal(robot.n_eta)
        if robot.nu == robot.n_eta:
            assert rel_err(computed_torque(robot, q, eta, a), computed_torque(StraightModel(robot), q, eta, a)) <= TOL


def test_the_planar_rotation_helpers_are_R_theta():
    rng = np.random.default_rng(5)
    th, x, y = rng.uniform(-4, 4, 50), rng.standard_normal(50), rng.standard_normal(50)
    wx, wy = rotate(th, x, y)
    bx, by = rotate_back(th, wx, wy)
    assert np.abs(bx - x).max() <= 1e-14 and np.abs(by - y).max() <= 1e-14
    for k in range(50):
        R = rotation(th[k])
        np.testing.assert_allclose(R @ [x[k], y[k], 0.3], [wx[k], wy[k], 0.3], rtol=0, atol=1e-15)
        np.testing.assert_allclose(R.T @ [x[k], y[k], 0.0], [*rotate_back(th[k], x[k], y[k]), 0.0], rtol=0, atol=1e-15)
