"""Optimal control and MPC (mmdyn.ocp): crocoddyl models of the reduced dynamics.

Derivative checks: central finite differences of the action model's transition and cost
(s with step 1e-6, u with 1e-5), error = max|J - J_fd| / max(1, max|J_fd|), tolerance 1e-6;
crocoddyl's own ActionModelNumDiff (forward differences) agrees to 1e-4.  Seeded states.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

crocoddyl = pytest.importorskip("crocoddyl")

from mmdyn.ocp import (  # noqa: E402
    BasePathCost,
    EndEffectorCost,
    InfeasibleBoxError,
    JointTrackingCost,
    MPCController,
    MPCSettings,
    NodeReference,
    OCPDependencyError,
    ReducedStepAction,
    TorqueRegularisation,
    TreeState,
    VelocityTrackingCost,
    check_box,
)
from mmdyn.ocp.solver import box_solver, solve_budgeted  # noqa: E402
from mmdyn.simulation import simulate  # noqa: E402

TOL = 1e-6


def _rel(a, b) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


def _costs(robot):
    return [
        BasePathCost(robot, [10.0, 20.0, 5.0]),
        JointTrackingCost(robot, 3.0),
        VelocityTrackingCost(robot, 0.5),
        EndEffectorCost(robot, weights=[2.0, 1.0, 4.0]),
        TorqueRegularisation(robot, 0.05),
    ]


def _random_node(robot, rng, dt=0.02):
    m = ReducedStepAction(robot, dt, _costs(robot), limits=50.0)
    q, eta = robot.random_state(rng)
    s = m.tree_state.state_of(q, eta)
    u = rng.uniform(-2.0, 2.0, robot.nu)
    n_xi = 3 + len(robot.independent_joints)
    m.ref = NodeReference(
        xi=rng.normal(size=n_xi), eta=rng.normal(size=robot.n_eta), tau=rng.normal(size=robot.nu), ee=rng.normal(size=3)
    )
    return m, s, u


def _calc(m, s, u):
    d = m.createData()
    m.calc(d, s, u)
    return np.array(d.xnext), float(d.cost)


@pytest.mark.parametrize("name", ["diff", "omni"])
def test_calcdiff_matches_central_differences(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(14)
    worst = 0.0
    for _ in range(3):
        m, s, u = _random_node(robot, rng)
        d = m.createData()
        m.calc(d, s, u)
        m.calcDiff(d, s, u)
        n, nu = s.size, u.size
        Fx, Fu, Lx, Lu = np.empty((n, n)), np.empty((n, nu)), np.empty(n), np.empty(nu)
        for j in range(n):
            e = np.zeros(n)
            e[j] = 1e-6
            (xp, cp), (xm, cm) = _calc(m, s + e, u), _calc(m, s - e, u)
            Fx[:, j], Lx[j] = (xp - xm) / 2e-6, (cp - cm) / 2e-6
        for j in range(nu):
            e = np.zeros(nu)
            e[j] = 1e-5
            (xp, cp), (xm, cm) = _calc(m, s, u + e), _calc(m, s, u - e)
            Fu[:, j], Lu[j] = (xp - xm) / 2e-5, (cp - cm) / 2e-5
        errs = [_rel(np.array(d.Fx), Fx), _rel(np.array(d.Fu), Fu), _rel(np.array(d.Lx), Lx), _rel(np.array(d.Lu), Lu)]
        worst = max(worst, *errs)
        # crocoddyl's own numerical differentiation (forward differences: looser)
        nd = crocoddyl.ActionModelNumDiff(m, True)
        dd = nd.createData()
        nd.calc(dd, s, u)
        nd.calcDiff(dd, s, u)
        for k in ("Fx", "Fu", "Lx", "Lu"):
            assert _rel(np.array(getattr(d, k)), np.array(getattr(dd, k))) < 1e-4, k
    assert worst < TOL, worst


def test_cost_hessian_is_gauss_newton_exact_for_linear_residuals(omni):
    rng = np.random.default_rng(3)
    costs = [c for c in _costs(omni) if not isinstance(c, EndEffectorCost)]
    m = ReducedStepAction(omni, 0.01, costs)
    q, eta = omni.random_state(rng)
    s, u = m.tree_state.state_of(q, eta), rng.normal(size=omni.nu)
    m.ref = NodeReference(xi=rng.normal(size=6), eta=rng.normal(size=6), tau=rng.normal(size=6))
    Lx, Lu, Lxx, Luu, Lxu = m._cost_derivatives(s, u)
    H = np.empty((s.size, s.size))
    for j in range(s.size):
        e = np.zeros(s.size)
        e[j] = 1e-6
        H[:, j] = (m._cost_derivatives(s + e, u)[0] - m._cost_derivatives(s - e, u)[0]) / 2e-6
    assert _rel(Lxx, H) < TOL
    assert np.allclose(Luu, 0.05 * np.eye(omni.nu)) and np.allclose(Lxu, 0)


def test_state_round_trip_and_jacobians(omni):
    st = TreeState(omni)
    rng = np.random.default_rng(5)
    for _ in range(20):
        x0, x1 = st.rand(), st.rand()
        x1[st.mask] += 2 * np.pi * rng.integers(-2, 3, st.mask.sum())  # the same configuration
        d = st.diff(x0, x1)
        assert np.all(np.abs(d[st.mask]) <= np.pi)  # angles: the shortest rotation
        back = st.integrate(x0, d)
        k = (back - x1)[st.mask] / (2 * np.pi)
        assert np.allclose(back[~st.mask], x1[~st.mask], atol=1e-12)
        assert np.allclose(k, np.round(k), atol=1e-12)  # up to whole turns
    # Jacobians against central differences (away from the wrap point)
    x0, x1 = st.zero(), 0.3 * np.ones(st.nx)
    J0, J1 = st.Jdiff(x0, x1)
    Ji0, Ji1 = st.Jintegrate(x0, x1)
    n = st.nx
    F0, F1, G0, G1 = (np.empty((n, n)) for _ in range(4))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1e-6
        F0[:, j] = (st.diff(x0 + e, x1) - st.diff(x0 - e, x1)) / 2e-6
        F1[:, j] = (st.diff(x0, x1 + e) - st.diff(x0, x1 - e)) / 2e-6
        G0[:, j] = (st.integrate(x0 + e, x1) - st.integrate(x0 - e, x1)) / 2e-6
        G1[:, j] = (st.integrate(x0, x1 + e) - st.integrate(x0, x1 - e)) / 2e-6
    for A, B in ((J0, F0), (J1, F1), (Ji0, G0), (Ji1, G1)):
        assert _rel(A, B) < 1e-8
    # the measured heading π - ε and a predicted -π + ε are 2ε apart
    a, b = st.zero(), st.zero()
    a[2], b[2] = np.pi - 1e-3, -np.pi + 1e-3
    assert st.diff(a, b)[2] == pytest.approx(2e-3)


def _problem(robot, q0, limits, horizon=8, dt=0.02):
    st = TreeState(robot)
    ref = NodeReference(
        xi=np.concatenate([robot.coordinates(q0)[:3] + [0.5, -0.4, 0.3], robot.coordinates(q0)[3:] + 0.5]),
        eta=np.zeros(robot.n_eta),
    )
    costs = [
        BasePathCost(robot, 100.0),
        JointTrackingCost(robot, 100.0),
        VelocityTrackingCost(robot, 1.0),
        TorqueRegularisation(robot, 1e-3),
    ]
    run = [ReducedStepAction(robot, dt, costs, limits=limits, state=st) for _ in range(horizon)]
    term = ReducedStepAction(robot, dt, costs, terminal=True, state=st)
    for m in run + [term]:
        m.ref = ref
    s0 = st.state_of(q0, np.zeros(robot.n_eta))
    return crocoddyl.ShootingProblem(s0, run, term), s0


def test_box_fddp_respects_the_box(omni):
    q0 = omni.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])
    lim = 0.5
    problem, s0 = _problem(omni, q0, lim)
    solver = box_solver(problem)
    us = [np.zeros(omni.nu)] * problem.T
    stats = solve_budgeted(solver, problem.rollout(us), us, max_iter=20, is_feasible=True)
    U = np.array(solver.us)
    assert np.all(np.abs(U) <= lim + 1e-9)
    assert np.abs(U).max() > lim - 1e-6  # the box is active: the unconstrained solution wants more
    assert stats.cost < problem.calc(problem.rollout(us), us)  # and it did descend


def test_infeasible_box_is_refused_before_solving(omni, diff):
    q0 = omni.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])
    with pytest.raises(InfeasibleBoxError, match=r"q3_joint needs \|τ\| = 0\.0245"):
        check_box(omni, q0, 0.01)
    assert np.allclose(check_box(omni, q0, 3.0)[:3], 0, atol=1e-12)
    from mmdyn.papers.diff import DiffScenario

    scn = DiffScenario("circle", diff, quick=True)
    mpc = MPCController(diff, scn.reference, dt=0.005, limits=[20, 20, 5, 5], settings=MPCSettings(horizon=2))
    with pytest.raises(InfeasibleBoxError, match="phi1_joint needs") as exc:
        simulate(diff, mpc, t_final=0.01, dt=0.005, q0=scn.q0)
    assert mpc.log.t == []  # nothing was solved
    assert exc.value.needed[2] == pytest.approx(7.133, abs=1e-3)


def test_non_convergence_is_a_counted_event(omni):
    from mmdyn.papers.omni import OmniScenario

    scn = OmniScenario(omni, quick=True)
    st = MPCSettings(horizon=3, max_iter=1, th_stop=1e-12)
    mpc = MPCController(omni, scn.reference, dt=0.005, limits=3.0, settings=st)
    res = simulate(omni, mpc, t_final=0.05, dt=0.005, q0=scn.q0, closed_loop=False)
    summ = mpc.summary()
    assert summ["steps"] == 11 and summ["not_converged"] == 11  # every step, counted
    assert all(e.kind == "not_converged" and e.reason == "max_iter" and e.applied == "last_iterate" for e in mpc.events)
    assert np.all(np.abs(res.tau) <= 3.0 + 1e-12)
    # a zero time budget stops after one iteration, with that reason
    mpc2 = MPCController(
        omni,
        scn.reference,
        dt=0.005,
        limits=3.0,
        settings=MPCSettings(horizon=3, max_iter=50, time_budget=0.0, th_stop=1e-12),
    )
    simulate(omni, mpc2, t_final=0.01, dt=0.005, q0=scn.q0, closed_loop=False)
    assert [e.reason for e in mpc2.events] == ["time_budget"] * 3
    assert mpc2.log.iterations == [1, 1, 1]


def test_mpc_closed_loop_converges_on_diff(diff):
    from mmdyn.papers.diff import DiffScenario

    scn = DiffScenario("circle", diff, quick=True)
    mpc = MPCController(
        diff,
        scn.reference,
        dt=0.005,
        limits=diff.effort_limits,
        settings=MPCSettings(horizon=4, node_dt=0.04, max_iter=1, w_base=[1000, 1000, 100]),
    )
    res = simulate(diff, mpc, t_final=1.0, dt=0.005, q0=scn.q0)
    e = scn.errors(res)
    pos0, pos1 = np.abs(e["e"][0, :2]).max(), np.abs(e["e"][-1, :2]).max()
    arm0, arm1 = np.abs(e["e_phi"][0]).max(), np.abs(e["e_phi"][-1]).max()
    assert pos1 < 0.5 * pos0 and arm1 < 0.2 * arm0, (pos0, pos1, arm0, arm1)
    assert np.all(np.abs(res.tau) <= diff.effort_limits + 1e-12)


def test_mpc_closed_loop_converges_on_omni(omni):
    from mmdyn.papers.omni import OmniScenario

    scn = OmniScenario(omni, quick=True)
    mpc = MPCController(
        omni, scn.reference, dt=0.005, limits=3.0, settings=MPCSettings(horizon=4, node_dt=0.04, max_iter=1)
    )
    res = simulate(omni, mpc, t_final=1.5, dt=0.005, q0=scn.q0)
    e = scn.errors(res)["e"]
    assert np.abs(e[-1]).max() < 0.2 * np.abs(e[0]).max(), (np.abs(e[0]).max(), np.abs(e[-1]).max())
    assert np.all(np.abs(res.tau) <= 3.0 + 1e-12)


def test_missing_crocoddyl_names_the_extra(monkeypatch):
    from mmdyn.ocp.errors import crocoddyl as load

    monkeypatch.setitem(sys.modules, "crocoddyl", None)
    with pytest.raises(OCPDependencyError, match=r'pip install "mmdyn\[ocp\]"'):
        load()


def test_cli_infeasible_box_and_unknown_case_exit_2(tmp_path, capsys):
    from mmdyn.cli import main

    assert main(["mpc", "mpc-omni", "--limit", "0.01", "--out", str(tmp_path / "a")]) == 2
    err = capsys.readouterr().err.strip()
    assert "infeasible torque box" in err and "q3_joint" in err and "\n" not in err and "Traceback" not in err
    assert not (tmp_path / "a" / "mpc.md").exists()
    assert main(["mpc", "mpc-nope", "--out", str(tmp_path / "b")]) == 2
    assert "mpc-nope" in capsys.readouterr().err


def test_cli_mpc_quick_case_end_to_end(tmp_path, capsys):
    import json

    from mmdyn.cli import main

    out = tmp_path / "mpc"
    assert main(["mpc", "mpc-diff-circle", "--quick", "--out", str(out), "--no-progress"]) == 0
    report = (out / "mpc.md").read_text()
    assert "| MPC (Box-FDDP, receding horizon) |" in report and "not converged" in report
    summary = json.loads((out / "mpc.json").read_text())["cases"][0]
    mpc = summary["runs"][0]
    assert mpc["mpc"]["steps"] == 201 and mpc["peak_abs_u"] <= 50.0 + 1e-9
    assert (
        mpc["mpc"]["not_converged"] == sum(e["kind"] == "not_converged" for e in summary["events"])
        or len(summary["events"]) == 50
    )
    for f in ("mpc.npz", "ct_paper.npz", "errors.png", "torques.png", "solve_time.png", "compare_position.png"):
        assert (out / "mpc-diff-circle" / f).is_file(), f


def test_mpc_help_imports_no_heavy_package():
    import os
    import subprocess
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "src"
    code = (
        "import sys, runpy\nsys.argv = ['mmdyn', 'mpc', '--help']\n"
        "try:\n    runpy.run_module('mmdyn', run_name='__main__')\nexcept SystemExit:\n    pass\n"
        "print('HEAVY', [m for m in ('numpy', 'pinocchio', 'matplotlib', 'crocoddyl') if m in sys.modules])"
    )
    env = {**os.environ, "PYTHONPATH": str(src) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith("HEAVY []"), r.stdout[-300:]
    assert "mpc-omni" in r.stdout
