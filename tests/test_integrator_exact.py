"""The integrators and the zero-order hold, exactly (issue 16).

Against an RK4 written here (the classical tableau: weights 1/6, 2/6, 2/6, 1/6, stages at
0, ½, ½, 1), to ≤ 1e-13 relative: numpy's default rtol (1e-5) let a wrong RK4 weight 1.4e-7
off through.  The zero-order hold's timing — the torque the controller computes at (t_k, s_k)
is held over [t_k, t_k + dt) — is checked step by step with a time-varying controller.  The
order of convergence: the error ratio on halving dt is ≈ 16 for RK4 (open loop, smooth
input; accepted 14-17) and ≈ 2 for the hold (:mod:`tests.test_closed_form`, accepted 1.8-2.2).
"""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.fast import FastZOHStep
from mmdyn.simulation import StateRate, ZOHStep, rk4_step, simulate

TOL = 1e-13


def my_rk4(f, y, h):
    """The classical Runge-Kutta step, written out independently of mmdyn."""
    a = f(y)
    b = f(y + (h / 2) * a)
    c = f(y + (h / 2) * b)
    d = f(y + h * c)
    return y + h * (a / 6 + b / 3 + c / 3 + d / 6)


def rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, float(np.max(np.abs(b)))))


def test_rk4_step_is_the_classical_tableau():
    def f(y):  # nonlinear, every stage different
        return np.array([np.sin(y[1]) + y[0] ** 2, -y[0] * y[2], np.cos(y[0]) - 0.3 * y[2] ** 3])

    y = np.array([0.7, -1.3, 0.4])
    for h in (0.1, 0.37, 1e-3):
        assert rel(rk4_step(f, y, h), my_rk4(f, y, h)) <= TOL
    # on ẏ = y one step is the degree-4 Taylor polynomial of e^h, exactly
    h = 0.5
    assert rk4_step(lambda y: y, np.array([1.0]), h)[0] == pytest.approx(1 + h + h**2 / 2 + h**3 / 6 + h**4 / 24,
                                                                          rel=1e-15, abs=0)  # fmt: skip


@pytest.fixture(scope="module")
def diff_state():
    diff = mmdyn.load("diff")
    rate = StateRate(diff)
    q0 = diff.configuration(1.0, 2.0, 0.3, joints=[0.4, -0.2])
    s0 = np.concatenate([rate.coords.from_q(q0), [0.2, 0.1, -0.3, 0.3]])
    return diff, rate, q0, s0


@pytest.mark.parametrize("name", ["diff", "omni"])
def test_zoh_steps_equal_an_independent_rk4(name):
    robot = mmdyn.load(name)
    rate = StateRate(robot)
    rng = np.random.default_rng(12)
    q0, eta0 = robot.random_state(rng, velocity_scale=0.5)
    s = np.concatenate([rate.coords.from_q(robot.close(q0)), eta0])
    tau = rng.standard_normal(robot.nu)
    dt = 2e-3
    slow, fast = ZOHStep(rate, dt), FastZOHStep(robot, dt)
    for _ in range(5):
        want = my_rk4(lambda y: rate(y, tau), s, dt)
        assert rel(slow(s, tau), want) <= TOL
        assert rel(fast(s, tau), want) <= TOL
        s = want


def test_simulate_holds_the_torque_computed_at_the_step_start(diff_state):
    """τ_k = controller(t_k, q_k, η_k) is applied over [t_k, t_k + dt): each recorded state is
    the independent RK4 step of the previous one with that torque held."""
    diff, rate, q0, s0 = diff_state
    calls = []

    def ctl(t, q, eta):  # time- and state-dependent, so a shifted sample is seen
        calls.append(t)
        return np.array([np.sin(7 * t) + 0.1 * eta[0], np.cos(5 * t), 2.0 + 10 * t, -1.0 + q[0] * 0.01])

    dt = 1e-2
    res = simulate(diff, ctl, t_final=5 * dt, dt=dt, q0=q0, eta0=s0[7:])
    assert np.allclose(calls, np.arange(6) * dt, rtol=0, atol=1e-15)
    s = np.concatenate([res.x[0], res.eta[0]])
    for k in range(5):
        tau = ctl(res.t[k], res.q[k], res.eta[k])
        assert np.array_equal(res.tau[k], tau)
        s = my_rk4(lambda y, tau=tau: rate(y, tau), s, dt)
        assert rel(np.concatenate([res.x[k + 1], res.eta[k + 1]]), s) <= TOL, k
        assert rel(res.q[k + 1], rate.q(s)) <= TOL


def test_rk4_is_fourth_order_on_the_robot(diff_state):
    """Open loop, constant torque, 0.4 s: the end-state error ratio on halving dt is ≈ 16
    (measured 15.4, 15.7; accepted 14-17) against a run at a quarter of the finest step."""
    diff, rate, q0, s0 = diff_state
    tau = np.array([0.5, 0.4, 3.0, 1.0])

    def run(n, T=0.4):
        s = s0
        for _ in range(n):
            s = my_rk4(lambda y: rate(y, tau), s, T / n)
        return s

    fine = run(512)
    errs = [np.abs(run(n) - fine).max() for n in (32, 64, 128)]
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(14 < r < 17 for r in ratios), (errs, ratios)
    # and mmdyn's step reproduces the same numbers (so it has the same order)
    step = FastZOHStep(diff, 0.4 / 32)
    s = s0
    for _ in range(32):
        s = step(s, tau)
    assert rel(s, run(32)) <= 1e-12
