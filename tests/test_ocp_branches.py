"""mmdyn.ocp's less travelled branches: refused setups, subclassed costs, the state's
Jacobian selectors, the budgeted solver's stopping reasons and the MPC's fallback.

Derivatives are compared with central finite differences at seeded random states
(step 1e-6; tolerance stated at each comparison).  Horizons are short (≤ 3 nodes).
"""

from __future__ import annotations

import numpy as np
import pytest

crocoddyl = pytest.importorskip("crocoddyl")

from mmdyn.exceptions import UnsupportedOperationError  # noqa: E402
from mmdyn.ocp import (  # noqa: E402
    BasePathCost,
    EndEffectorCost,
    JointTrackingCost,
    MPCController,
    MPCSettings,
    NodeReference,
    OCPError,
    ReducedStepAction,
    TorqueRegularisation,
    TreeState,
    VelocityTrackingCost,
)
from mmdyn.ocp import mpc as mpc_module  # noqa: E402
from mmdyn.ocp.costs import Cost  # noqa: E402
from mmdyn.ocp.solver import box_solver, solve_budgeted  # noqa: E402
from mmdyn.ocp.state import wrap  # noqa: E402

H = 1e-6  # central-difference step


def _rel(a, b) -> float:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return float(np.abs(a - b).max() / max(1e-12, np.abs(b).max()))


def _random(robot, rng, m):
    q, eta = robot.random_state(rng)
    return m.tree_state.state_of(q, 0.3 * eta), rng.normal(size=robot.nu)


def _ref(robot, rng):
    return NodeReference(
        xi=rng.normal(size=3 + len(robot.independent_joints)),
        eta=rng.normal(size=robot.n_eta),
        tau=rng.normal(size=robot.nu),
        ee=rng.normal(size=3),
    )


class _ScaledBase(BasePathCost):
    """A base cost that redefines its residual (twice the plain one): not a packed selection."""

    def residual(self, s, u, ref):
        r, Rs, Ru = super().residual(s, u, ref)
        return 2.0 * r, 2.0 * Rs, Ru


class _OffsetTorque(TorqueRegularisation):
    """A torque cost about ``tau + 1`` (redefined residual: not packed)."""

    def residual(self, s, u, ref):
        r, Rs, Ru = super().residual(s, u, ref)
        return r - 1.0, Rs, Ru


class _FailingDerivative(Cost):
    """Value 0, but its residual (used by the derivatives) raises."""

    def __init__(self) -> None:
        super().__init__(np.ones(1))

    def value(self, s, u, ref):
        return 0.0

    def residual(self, s, u, ref):
        raise RuntimeError("no derivative here")


# ---------------------------------------------------------------------------- setups refused
@pytest.mark.parametrize("dt", [0.0, -0.01, float("nan"), float("inf")])
def test_node_refuses_a_non_positive_step(diff, dt):
    with pytest.raises(OCPError, match=r"node step dt must be a positive number of seconds, got"):
        ReducedStepAction(diff, dt, [])


@pytest.mark.parametrize("limits", [[1.0, 2.0, 3.0], [1.0, 1.0, 1.0, 0.0], -1.0, [1.0, 1.0, 1.0, float("nan")]])
def test_node_refuses_bad_torque_limits(diff, limits):
    assert diff.nu == 4
    with pytest.raises(OCPError, match=r"torque limits: need 4 values > 0 \(N·m\), got"):
        ReducedStepAction(diff, 0.01, [], limits=limits)


def test_node_limits_one_for_all_become_the_box(diff):
    m = ReducedStepAction(diff, 0.01, [], limits=7.5)
    np.testing.assert_array_equal(m.u_ub, [7.5] * 4)
    np.testing.assert_array_equal(m.u_lb, [-7.5] * 4)


@pytest.mark.parametrize(
    ("weights", "shown"),
    [([1.0, 2.0], "[1.0, 2.0]"), ([1.0, -1.0, 1.0], "[1.0, -1.0, 1.0]"), ([1.0, float("nan"), 1.0], "nan")],
)
def test_weights_are_checked(diff, weights, shown):
    with pytest.raises(OCPError, match=r"BasePathCost weights \(x, y, θ\): need 3 finite weights ≥ 0") as exc:
        BasePathCost(diff, weights)
    assert shown in str(exc.value)


def test_torque_and_end_effector_weights_name_their_entries(diff):
    with pytest.raises(OCPError, match=r"TorqueRegularisation weights \['wheel_right_joint', .*\]: need 4 finite"):
        TorqueRegularisation(diff, [1.0, 1.0, 1.0])
    with pytest.raises(OCPError, match=r"EndEffectorCost weights \(x, y, z\): need 3"):
        EndEffectorCost(diff, weights=[1.0, 1.0])


def test_end_effector_cost_needs_an_existing_frame(diff):
    with pytest.raises(OCPError, match=r"EndEffectorCost: .* has no frame 'no_such_frame'"):
        EndEffectorCost(diff, frame="no_such_frame")


def test_a_cost_without_a_residual_says_what_to_define():
    class Bare(Cost):
        pass

    with pytest.raises(UnsupportedOperationError, match=r"Bare does not define residual\(s, u, ref\)"):
        Bare(np.ones(1)).value(np.zeros(3), None, NodeReference())
    assert Bare(np.ones(1)).packed(NodeReference()) is None


def test_packed_rows_refuse_a_short_reference(diff):
    base = BasePathCost(diff)
    with pytest.raises(OCPError, match=r"BasePathCost: the reference's xi has too few entries for 3 rows"):
        base.packed(NodeReference(xi=np.zeros(2)))
    tor = TorqueRegularisation(diff)
    with pytest.raises(OCPError, match=r"TorqueRegularisation: the reference torque needs 4 entries, got shape \(3,\)"):
        tor.packed(NodeReference(tau=np.zeros(3)))
    # without a reference: zero targets
    cols, wrapf, w, t = tor.packed(NodeReference())
    np.testing.assert_array_equal(t, np.zeros(4))
    np.testing.assert_array_equal(cols, diff.nv + diff.n_eta + np.arange(4))


def test_selection_without_a_reference_is_the_state_itself(omni):
    st = TreeState(omni)
    rng = np.random.default_rng(31)
    q, eta = omni.random_state(rng)
    s = st.state_of(q, eta)
    r, _, Ru = VelocityTrackingCost(omni).residual(s, None, NodeReference())
    np.testing.assert_array_equal(r, s[omni.nv :])
    assert Ru is None
    r = BasePathCost(omni).residual(s + np.array([0, 0, 2 * np.pi] + [0] * (s.size - 3)), None, NodeReference())[0]
    np.testing.assert_allclose(r, s[:3], atol=1e-12)  # θ wrapped back to (-π, π]
    r = JointTrackingCost(omni).residual(s, None, NodeReference())[0]
    assert r.shape == (len(omni.independent_joints),)


# ---------------------------------------------------------------------------- subclassed costs
def test_subclassed_costs_are_not_packed_and_the_compiled_node_still_matches(diff):
    costs = [_ScaledBase(diff, [3.0, 1.0, 2.0]), _OffsetTorque(diff, 0.5), VelocityTrackingCost(diff, 0.7)]
    assert costs[0].packed(NodeReference()) is None and costs[1].packed(NodeReference()) is None
    fast = ReducedStepAction(diff, 0.01, costs, limits=50.0)
    plain = ReducedStepAction(diff, 0.01, costs, limits=50.0, compiled=False)
    assert fast.node is not None
    assert [type(c) for c in fast._others] == [_ScaledBase, _OffsetTorque]  # evaluated by residual()
    assert [type(c) for c in fast._packed] == [VelocityTrackingCost]
    rng = np.random.default_rng(11)
    for _ in range(3):
        s, u = _random(diff, rng, fast)
        ref = _ref(diff, rng)
        fast.ref = plain.ref = ref
        df, dp = fast.createData(), plain.createData()
        for m, d in ((fast, df), (plain, dp)):
            m.calc(d, s, u)
            m.calcDiff(d, s, u)
        for k in ("xnext", "cost", "Fx", "Fu", "Lx", "Lu", "Lxx", "Luu", "Lxu"):
            assert _rel(getattr(df, k), getattr(dp, k)) < 1e-12, k
        # the subclass's doubling is visible: base part of the cost is 4× the plain selection's
        plain_base = BasePathCost(diff, [3.0, 1.0, 2.0]).value(s, u, ref)
        assert costs[0].value(s, u, ref) == pytest.approx(4.0 * plain_base, rel=1e-12)
        # gradient of the cost against central differences of calc (1e-6 relative)
        n = s.size
        Lx = np.empty(n)
        for j in range(n):
            e = np.zeros(n)
            e[j] = H
            dpl, dmi = fast.createData(), fast.createData()
            fast.calc(dpl, s + e, u)
            fast.calc(dmi, s - e, u)
            Lx[j] = (dpl.cost - dmi.cost) / (2 * H)
        assert _rel(df.Lx, Lx) < 1e-6


def test_terminal_node_with_a_subclassed_cost_adds_its_derivatives(diff):
    costs = [_ScaledBase(diff, 2.0), JointTrackingCost(diff, 1.5), TorqueRegularisation(diff)]
    fast = ReducedStepAction(diff, 0.02, costs, terminal=True)
    plain = ReducedStepAction(diff, 0.02, costs, terminal=True, compiled=False)
    assert all(not c.needs_u for c in fast.costs)  # the torque cost is dropped at the terminal node
    rng = np.random.default_rng(12)
    s, _ = _random(diff, rng, fast)
    fast.ref = plain.ref = _ref(diff, rng)
    df, dp = fast.createData(), plain.createData()
    for m, d in ((fast, df), (plain, dp)):
        m.calc(d, s)
        m.calcDiff(d, s)
    assert df.cost == pytest.approx(dp.cost, rel=1e-12) and df.cost > 0
    assert _rel(df.Lx, dp.Lx) < 1e-12 and _rel(df.Lxx, dp.Lxx) < 1e-12
    np.testing.assert_array_equal(np.array(df.Fx), np.eye(s.size))


def test_a_failing_derivative_gives_nan_jacobians_not_an_exception(diff):
    ok = ReducedStepAction(diff, 0.01, [VelocityTrackingCost(diff)], limits=50.0)
    bad = ReducedStepAction(diff, 0.01, [VelocityTrackingCost(diff), _FailingDerivative()], limits=50.0)
    assert bad.node is not None and len(bad._others) == 1
    rng = np.random.default_rng(13)
    s, u = _random(diff, rng, bad)
    d_ok, d_bad = ok.createData(), bad.createData()
    ok.calcDiff(d_ok, s, u)
    bad.calc(d_bad, s, u)
    assert np.isfinite(d_bad.cost)  # the value is fine
    bad.calcDiff(d_bad, s, u)  # raised inside: caught
    assert np.all(np.isfinite(d_ok.Fx))
    assert np.all(np.isnan(d_bad.Fx)) and np.all(np.isnan(d_bad.Fu))
    assert np.array(d_bad.Fx).shape == (s.size, s.size) and np.array(d_bad.Fu).shape == (s.size, diff.nu)


class _FailingValue(_FailingDerivative):
    """Its value raises too (a user's cost that fails at the terminal node)."""

    def value(self, s, u, ref):
        raise RuntimeError("no value here")


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("cost", [_FailingDerivative, _FailingValue])
def test_a_failing_terminal_cost_gives_nan_not_an_exception(diff, compiled, cost):
    """The terminal node keeps the running nodes' contract: a user's cost that raises is never
    raised through crocoddyl (it would abort the solve): its value is NaN (the line search
    rejects the trial) or its derivatives are (the backward pass refuses them)."""
    bad = ReducedStepAction(diff, 0.01, [VelocityTrackingCost(diff), cost()], terminal=True, compiled=compiled)
    rng = np.random.default_rng(14)
    s, _ = _random(diff, rng, bad)
    d = bad.createData()
    bad.calc(d, s)
    assert np.isnan(d.cost) == (cost is _FailingValue)
    bad.calcDiff(d, s)
    assert np.all(np.isnan(d.Lx)) and np.all(np.isnan(d.Lxx))
    assert np.array(d.Lxx).shape == (s.size, s.size)


# ---------------------------------------------------------------------------- state
def test_wrap_maps_to_the_half_open_interval():
    a = np.array([np.pi, -np.pi, 3 * np.pi, 0.5, -0.5 - 4 * np.pi])
    np.testing.assert_allclose(wrap(a), [np.pi, np.pi, np.pi, 0.5, -0.5], atol=1e-12)


def test_diff_of_lists_wraps_like_arrays(omni):
    st = TreeState(omni)
    np.random.seed(21)  # TreeState.rand draws from numpy's global generator
    x0, x1 = st.rand(), st.rand()
    x1[2] = x0[2] + 1.5 * np.pi  # heading difference beyond π: wrapped
    d_list = st.diff(x0.tolist(), x1.tolist())  # not float64 arrays: the converting branch
    d_arr = st.diff(x0, x1)
    np.testing.assert_array_equal(d_list, d_arr)
    assert d_arr[2] == pytest.approx(-0.5 * np.pi, abs=1e-12)
    d32 = st.diff(x0.astype(np.float32), x1.astype(np.float32))
    assert d32.dtype == np.float64 and d32[2] == pytest.approx(-0.5 * np.pi, abs=1e-6)


def test_state_jacobian_selectors_match_finite_differences(omni):
    st = TreeState(omni)
    np.random.seed(22)  # TreeState.rand draws from numpy's global generator
    n = st.ndx
    for _ in range(3):
        x0, x1 = st.rand(), st.rand()
        # central differences of diff in x0 and in x1 (away from the wrap point: random states)
        J0, J1 = np.empty((n, n)), np.empty((n, n))
        for j in range(n):
            e = np.zeros(n)
            e[j] = H
            J0[:, j] = (st.diff(x0 + e, x1) - st.diff(x0 - e, x1)) / (2 * H)
            J1[:, j] = (st.diff(x0, x1 + e) - st.diff(x0, x1 - e)) / (2 * H)
        (first,) = st.Jdiff(x0, x1, crocoddyl.Jcomponent.first)
        (second,) = st.Jdiff(x0, x1, crocoddyl.Jcomponent.second)
        assert np.abs(first - J0).max() < 1e-8 and np.abs(second - J1).max() < 1e-8
        np.testing.assert_array_equal(first, -np.eye(n))
        (Jx,) = st.Jintegrate(x0, x1, crocoddyl.Jcomponent.first)
        (Jdx,) = st.Jintegrate(x0, x1, crocoddyl.Jcomponent.second)
        np.testing.assert_array_equal(Jx, np.eye(n))
        np.testing.assert_array_equal(Jdx, np.eye(n))
        Jin = np.arange(n * n, dtype=float).reshape(n, n)
        assert st.JintegrateTransport(x0, x1, Jin, crocoddyl.Jcomponent.first) is Jin


# ---------------------------------------------------------------------------- solver
def _problem(robot, horizon=2, extra=()):
    costs = [BasePathCost(robot, 10.0), VelocityTrackingCost(robot, 1.0), TorqueRegularisation(robot, 1e-2)]
    st = TreeState(robot)
    running = [ReducedStepAction(robot, 0.02, [*costs, *extra], limits=50.0, state=st) for _ in range(horizon)]
    terminal = ReducedStepAction(robot, 0.02, costs, terminal=True, state=st)
    ref = NodeReference(xi=np.array([0.05, 0.0, 0.0, 0.0, 0.0]), eta=np.zeros(robot.n_eta))
    for m in [*running, terminal]:
        m.ref = ref
    q = robot.neutral()
    s0 = st.state_of(q, np.zeros(robot.n_eta))
    return crocoddyl.ShootingProblem(s0, running, terminal), s0


def test_budgeted_solve_converges_inside_its_time_budget(diff):
    assert len(diff.independent_joints) == 2
    problem, s0 = _problem(diff)
    solver = box_solver(problem, th_stop=1e-9)
    us = [np.zeros(diff.nu)] * problem.T
    first = solve_budgeted(solver, problem.rollout(us), us, max_iter=50)
    assert first.converged and first.reason == "converged"
    # from the solution, within a generous budget: converges at once, in the per-iteration loop
    xs, us = list(solver.xs), list(solver.us)
    again = solve_budgeted(solver, xs, us, max_iter=20, time_budget=1e6, is_feasible=True)
    assert again.converged and again.reason == "converged" and again.iterations == 1
    assert again.cost == pytest.approx(first.cost, rel=1e-9)


def test_budgeted_solve_runs_out_of_iterations_before_its_time_budget(diff):
    problem, _ = _problem(diff)
    solver = box_solver(problem, th_stop=1e-300)  # never met
    us = [np.zeros(diff.nu)] * problem.T
    stats = solve_budgeted(solver, problem.rollout(us), us, max_iter=3, time_budget=1e6)
    assert not stats.converged and stats.reason == "max_iter" and stats.iterations == 3


def test_failing_derivatives_stop_the_solve_on_the_regulariser(diff):
    problem, _ = _problem(diff, extra=[_FailingDerivative()])  # in the running nodes
    solver = box_solver(problem)
    us = [np.zeros(diff.nu)] * problem.T
    stats = solve_budgeted(solver, problem.rollout(us), us, max_iter=3)
    assert not stats.converged and stats.reason == "regularisation"
    assert solver.preg >= solver.reg_max


# ---------------------------------------------------------------------------- MPC
class _Ref:
    """A standing reference: ξ_d = the start pose, η_d = 0 (vectorised over times)."""

    def __init__(self, robot) -> None:
        self.n_xi = 3 + len(robot.independent_joints)
        self.n_eta = robot.n_eta

    def __call__(self, times):
        from types import SimpleNamespace

        k = np.asarray(times).size
        z = np.zeros((k, self.n_eta))
        return SimpleNamespace(q=np.zeros((k, self.n_xi)), eta=z, eta_dot=z)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"settings": MPCSettings(horizon=0)}, r"MPC horizon must be ≥ 1 node, got 0"),
        (
            {"settings": MPCSettings(node_dt=0.0)},
            r"MPC dt and node_dt must be positive seconds, got dt=0\.01, node_dt=0\.0",
        ),
        ({"dt": float("nan")}, r"MPC dt and node_dt must be positive seconds, got dt=nan"),
        ({"settings": MPCSettings(max_iter=0)}, r"MPC max_iter must be ≥ 1, got 0"),
    ],
)
def test_mpc_refuses_bad_settings(diff, kw, message):
    args = {"dt": 0.01, "limits": 20.0, **kw}
    with pytest.raises(OCPError, match=message):
        MPCController(diff, _Ref(diff), **args)


def test_mpc_needs_a_torque_box(diff):
    with pytest.raises(OCPError, match=r"MPCController needs a torque box: limits \(N·m\)"):
        MPCController(diff, _Ref(diff), dt=0.01, limits=None)


def test_mpc_takes_the_costs_given(diff):
    costs = [VelocityTrackingCost(diff, 2.0), TorqueRegularisation(diff, 0.1)]
    mpc = MPCController(diff, _Ref(diff), dt=0.01, limits=20.0, settings=MPCSettings(horizon=2), costs=costs)
    assert mpc.cost_terms == costs
    assert all(m.costs == costs for m in mpc.running)
    assert mpc.terminal.costs == costs[:1]  # no torque cost at the terminal node
    u = mpc.command(0.0, diff.neutral(), np.zeros(diff.n_eta))
    assert u.shape == (diff.nu,) and np.all(np.abs(u) <= 20.0)


def test_mpc_falls_back_to_the_warm_start_on_a_non_finite_solution(diff, monkeypatch):
    real = mpc_module.solve_budgeted

    def poisoned(solver, xs, us, **kw):
        stats = real(solver, xs, us, **kw)
        solver.setCandidate(list(solver.xs), [np.full(diff.nu, np.nan) for _ in us], False)
        return stats

    monkeypatch.setattr(mpc_module, "solve_budgeted", poisoned)
    limits = np.array([0.5, 0.5, 30.0, 30.0])
    mpc = MPCController(diff, _Ref(diff), dt=0.01, limits=limits, settings=MPCSettings(horizon=2, max_iter=2))
    q = diff.neutral()
    u = mpc.command(0.0, q, np.zeros(diff.n_eta))
    # applied: the warm start (on the first step the feed-forward torque, clipped to the box)
    tau_ff = mpc._feedforward(np.array([0.0]), _Ref(diff)(np.array([0.0])))[0]
    np.testing.assert_array_equal(u, np.clip(tau_ff, -limits, limits))
    assert np.all(np.isfinite(u))
    (event,) = mpc.events
    assert (event.kind, event.reason, event.applied) == ("solver_failure", "non-finite solution", "previous_shifted")
    assert mpc.summary()["solver_failure"] == 1
    prev_t, prev_u = mpc._prev
    assert all(np.all(np.isfinite(v)) and np.all(np.abs(v) <= limits) for v in prev_u)
