"""The fast simulation path gives the reference path's results (benchmarks are not tests:
nothing here asserts a time; `mmdyn bench` measures)."""

from __future__ import annotations

import numpy as np
import pytest

from mmdyn.perf import StraightModel, reference_run
from mmdyn.reproduce.scenarios import scenario
from mmdyn.simulation import TreeCoordinates, simulate
from mmdyn.simulation.fast import FastZOHStep
from mmdyn.simulation.step import StateRate, ZOHStep

from .helpers import random_states


@pytest.mark.parametrize("case,t_final", [("omni", 2.0), ("diff-circle", 0.5)])
def test_simulation_path_equals_the_straightforward_reference(case, t_final):
    scn = scenario(case)
    fast = simulate(scn.robot, scn.controller(), t_final=t_final, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)
    ref = reference_run(scn.robot, scn.controller(model=StraightModel(scn.robot)), t_final=t_final, dt=scn.dt,
                        q0=scn.q0, eta0=scn.eta0)
    for mine, theirs in ((fast.x, ref["x"]), (fast.eta, ref["eta"]), (fast.tau, ref["tau"])):
        assert mine.shape == theirs.shape
        assert np.abs(mine - theirs).max() <= 1e-12 * max(1.0, np.abs(theirs).max())
    # and the run really moved: the comparison is not between two resting robots
    assert np.abs(fast.x[-1] - fast.x[0]).max() > 1e-2


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body", "tiago"])
def test_fast_step_equals_the_reference_step(robots, name):
    robot = robots[name]
    coords = TreeCoordinates(robot)
    ref, fast = ZOHStep(StateRate(robot), 1e-3), FastZOHStep(robot, 1e-3)
    rng = np.random.default_rng(8)
    for q, eta in random_states(robot, 3, seed=9, velocity_scale=0.2):
        tau = 0.05 * rng.standard_normal(robot.nu)
        a = b = np.concatenate([coords.from_q(q), eta])
        for _ in range(20):
            a, b = ref(a, tau), fast(b, tau)
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_the_controller_and_the_first_stage_share_one_evaluation(omni):
    """Computed torque and RK4's first stage at the same state: one crba + rnea, not two."""
    scn = scenario("omni")
    robot = scn.robot
    step = FastZOHStep(robot, scn.dt)
    ctl = scn.controller()
    s = np.concatenate([TreeCoordinates(robot).from_q(scn.q0), scn.eta0])
    q = step.q_of(s)
    tau = ctl(0.0, q, s[step.nx :])
    key = robot.dynamics.fast._key
    assert key == (q.tobytes(), s[step.nx :].tobytes())
    calls = []
    import pinocchio as pin

    original = pin.crba
    try:
        pin.crba = lambda *a: (calls.append(1), original(*a))[1]
        step(s, tau)
    finally:
        pin.crba = original
    assert len(calls) == 3  # stages 2-4 only
