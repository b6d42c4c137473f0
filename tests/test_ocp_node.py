"""The compiled optimal-control node (mmdyn.fast.FastNode behind ReducedStepAction).

Equality with the plain path (``compiled=False``: ZOHStep, StepDerivatives and the costs'
own methods) at seeded random states, controls and references on omni (world-frame base
rotation) and diff (constant S₀): every field crocoddyl reads, ≤ 1e-12 relative to the
field's largest entry.  Against central finite differences of the compiled calc (s: 1e-6,
u: 1e-5): ≤ 1e-6 relative (as tests/test_ocp.py).  A solve with compiled nodes equals one
with plain nodes to 1e-9 (two Box-FDDP iterations amplify rounding).
"""

from __future__ import annotations

import numpy as np
import pytest

crocoddyl = pytest.importorskip("crocoddyl")

from mmdyn.ocp import (  # noqa: E402
    BasePathCost,
    EndEffectorCost,
    JointTrackingCost,
    NodeReference,
    ReducedStepAction,
    TorqueRegularisation,
    VelocityTrackingCost,
)
from mmdyn.ocp.solver import box_solver, solve_budgeted  # noqa: E402

FIELDS = ("xnext", "cost", "Fx", "Fu", "Lx", "Lu", "Lxx", "Luu", "Lxu")
EXACT = 1e-12


def _costs(robot, ee=False):
    out = [
        BasePathCost(robot, [10.0, 20.0, 5.0]),
        JointTrackingCost(robot, 3.0),
        VelocityTrackingCost(robot, 0.5),
        TorqueRegularisation(robot, 0.05),
    ]
    return out + [EndEffectorCost(robot, weights=[2.0, 1.0, 4.0])] if ee else out


def _ref(robot, rng):
    n_xi = 3 + len(robot.independent_joints)
    return NodeReference(
        xi=rng.normal(size=n_xi) * 2.0, eta=rng.normal(size=robot.n_eta), tau=rng.normal(size=robot.nu),
        ee=rng.normal(size=3),
    )  # fmt: skip


def _pair(robot, dt, costs, **kw):
    fast = ReducedStepAction(robot, dt, costs, limits=50.0, **kw)
    plain = ReducedStepAction(robot, dt, costs, limits=50.0, compiled=False, **kw)
    assert fast.node is not None and plain.node is None
    return fast, plain


def _rel(a, b) -> float:
    a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
    return float(np.abs(a - b).max() / max(1e-300, np.abs(b).max())) if np.abs(b).max() > 0 else float(np.abs(a).max())


def _evaluate(m, s, u):
    d = m.createData()
    m.calc(d, s, u)
    m.calcDiff(d, s, u)
    return {k: np.array(getattr(d, k), dtype=float) for k in FIELDS}


@pytest.mark.parametrize(
    "name, ee", [("omni", False), ("omni", True), ("diff", False), ("diff", True), ("omni_body", False),
                 ("tiago", False)]
)  # fmt: skip
def test_compiled_node_equals_the_plain_path(robots, name, ee):
    """omni_body: the omni base in body-frame velocities (constant S₀); tiago: 51 tree
    velocities, 48 reduced ones (two trials: its plain node takes tens of ms)."""
    robot = robots[name]
    rng = np.random.default_rng(2025 + ee)
    fast, plain = _pair(robot, 0.04, _costs(robot, ee))
    worst = dict.fromkeys(FIELDS, 0.0)
    for trial in range(2 if name == "tiago" else 6):
        q, eta = robot.random_state(rng)
        s = fast.tree_state.state_of(q, eta)
        u = rng.uniform(-3.0, 3.0, robot.nu)
        fast.ref = plain.ref = _ref(robot, rng)
        fast.scale = plain.scale = 0.5 + trial
        a, b = _evaluate(fast, s, u), _evaluate(plain, s, u)
        for k in FIELDS:
            worst[k] = max(worst[k], _rel(a[k], b[k]))
        assert np.abs(a["Fx"] - np.eye(s.size)).max() > 1e-3  # a real Jacobian, not the identity
    assert max(worst.values()) <= EXACT, worst


@pytest.mark.parametrize("name", ["omni", "diff"])
def test_terminal_node_equals_the_plain_path(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(8)
    fast, plain = _pair(robot, 0.04, _costs(robot, True), terminal=True)
    q, eta = robot.random_state(rng)
    s = fast.tree_state.state_of(q, eta)
    fast.ref = plain.ref = _ref(robot, rng)
    fast.scale = plain.scale = 10.0
    out = []
    for m in (fast, plain):
        d = m.createData()
        m.calc(d, s)
        m.calcDiff(d, s)
        out.append({k: np.array(getattr(d, k), dtype=float) for k in ("cost", "Lx", "Lxx", "Fx")})
    for k in out[0]:
        assert _rel(out[0][k], out[1][k]) <= EXACT, k


def _calc(m, d, s, u):
    m.calc(d, s, u)
    return np.array(d.xnext), float(d.cost)


@pytest.mark.parametrize("name", ["omni", "diff"])
def test_compiled_node_against_finite_differences(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(31)
    m = ReducedStepAction(robot, 0.02, _costs(robot), limits=50.0)
    for _ in range(2):
        q, eta = robot.random_state(rng)
        s, u = m.tree_state.state_of(q, eta), rng.uniform(-2.0, 2.0, robot.nu)
        m.ref = _ref(robot, rng)
        d, dd = m.createData(), m.createData()
        m.calc(d, s, u)
        m.calcDiff(d, s, u)
        n, nu = s.size, u.size
        Fx, Fu, Lx, Lu = np.empty((n, n)), np.empty((n, nu)), np.empty(n), np.empty(nu)
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1e-6
            (xp, cp), (xm, cm) = _calc(m, dd, s + e, u), _calc(m, dd, s - e, u)
            Fx[:, j], Lx[j] = (xp - xm) / 2e-6, (cp - cm) / 2e-6
        for j in range(nu):
            e = np.zeros(nu)
            e[j] = 1e-5
            (xp, cp), (xm, cm) = _calc(m, dd, s, u + e), _calc(m, dd, s, u - e)
            Fu[:, j], Lu[j] = (xp - xm) / 2e-5, (cp - cm) / 2e-5
        for got, want in ((d.Fx, Fx), (d.Fu, Fu), (d.Lx, Lx), (d.Lu, Lu)):
            err = np.abs(np.array(got) - want).max() / max(1.0, np.abs(want).max())
            assert err < 1e-6, err


def test_calcdiff_without_calc_at_that_point_recomputes_the_stages(omni):
    """crocoddyl's line search leaves a data's last calc at a rejected trial point: calcDiff
    at another point must not reuse those stages."""
    rng = np.random.default_rng(4)
    fast, plain = _pair(omni, 0.04, _costs(omni))
    fast.ref = plain.ref = _ref(omni, rng)
    (q0, e0), (q1, e1) = omni.random_state(rng), omni.random_state(rng)
    s0, s1 = fast.tree_state.state_of(q0, e0), fast.tree_state.state_of(q1, e1)
    u = rng.uniform(-2, 2, omni.nu)
    d = fast.createData()
    fast.calc(d, s1, u)
    xnext1 = np.array(d.xnext)
    fast.calcDiff(d, s0, u)  # not at the calc's point
    b = _evaluate(plain, s0, u)
    for k in ("Fx", "Fu", "Lx", "Lu"):
        assert _rel(np.array(getattr(d, k)), b[k]) <= EXACT, k
    assert np.array_equal(np.array(d.xnext), xnext1)  # calcDiff leaves calc's result alone


def test_a_failing_step_gives_a_nan_cost_and_nan_jacobians(omni):
    fast = ReducedStepAction(omni, 0.04, _costs(omni), limits=50.0)
    d = fast.createData()
    s = np.full(fast.n, np.nan)
    u = np.zeros(omni.nu)
    fast.calc(d, s, u)
    assert np.isnan(d.cost)
    fast.calcDiff(d, s, u)
    assert np.isnan(np.array(d.Fx)).all()
    fast.calc(d, np.zeros(fast.n + 1), u)  # a wrong size: rejected, never raised through crocoddyl
    assert np.isnan(d.cost)


@pytest.mark.parametrize("name", ["omni", "diff"])
def test_a_solve_with_compiled_nodes_equals_the_plain_one(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(12)
    q, eta = robot.random_state(rng)
    eta *= 0.1
    results = []
    for compiled in (True, False):
        costs = _costs(robot)
        running = [ReducedStepAction(robot, 0.04, costs, limits=5.0, compiled=compiled) for _ in range(4)]
        terminal = ReducedStepAction(robot, 0.04, costs, terminal=True, compiled=compiled)
        for m in (*running, terminal):
            m.ref = NodeReference(xi=np.zeros(3 + len(robot.independent_joints)), eta=np.zeros(robot.n_eta))
        s0 = running[0].tree_state.state_of(q, eta)
        problem = crocoddyl.ShootingProblem(s0, running, terminal)
        solver = box_solver(problem, 1e-9)
        us = [np.zeros(robot.nu)] * 4
        stats = solve_budgeted(solver, problem.rollout(us), us, max_iter=2, is_feasible=True)
        results.append((np.array(solver.us), np.array(solver.xs), stats.cost))
    (ua, xa, ca), (ub, xb, cb) = results
    assert _rel(ua, ub) < 1e-9 and _rel(xa, xb) < 1e-9 and abs(ca - cb) <= 1e-9 * abs(cb)
    assert np.abs(ua).max() > 1e-3  # the solver moved


def test_another_nodes_data_takes_the_plain_path(omni):
    """A data made by a node of another step (its buffers hold that dt) is not reused."""
    rng = np.random.default_rng(6)
    a, plain = _pair(omni, 0.04, _costs(omni))
    b = ReducedStepAction(omni, 0.005, _costs(omni), limits=50.0)
    a.ref = plain.ref = b.ref = _ref(omni, rng)
    q, eta = omni.random_state(rng)
    s, u = a.tree_state.state_of(q, eta), rng.uniform(-2, 2, omni.nu)
    d = b.createData()
    a.calc(d, s, u)
    a.calcDiff(d, s, u)
    want = _evaluate(plain, s, u)
    for k in ("xnext", "Fx", "Fu", "Lx"):
        assert _rel(np.array(getattr(d, k)), want[k]) <= EXACT, k
