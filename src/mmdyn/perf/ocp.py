r"""The optimal-control node and solve against crocoddyl's native models, in one process.

For a robot (default: the omni and diff papers' robots) it builds, on the spot:

* **mmdyn**: the MPC's problem (:class:`mmdyn.ocp.ReducedStepAction` nodes: the first of the
  5 ms control period, then ``horizon - 1`` of ``node_dt``, a terminal node; base path,
  joint, velocity and torque costs; the torque box) — with the compiled node
  (:class:`mmdyn.fast.FastNode`) and, for the node alone, the plain path (``compiled=False``);
* **native**: crocoddyl's own C++ model of the robot's full Pinocchio tree (massless leaf
  joints locked, :func:`native_tree`: the diff robot's wheels) —
  ``DifferentialActionModelFreeFwdDynamics`` (every joint actuated, ``ActuationModelFull``)
  in an ``IntegratedActionModelRK`` (RK4), the same horizon and node steps, the same cost
  structure (a weighted state residual — positions 100, velocities 1 — and a control
  residual, weight 1e-2; terminal ×10) and a box on every joint; for the node also the
  **base + arm** tree (every wheel joint locked too: 8 DOF for omni, whose arm's parallelogram adds two joints);

and measures, interleaved in each repetition (so each ratio compares numbers taken under the
same load), medians over repetitions:

* **node**: one ``calc`` + ``calcDiff`` of a running node (µs), at a seeded random state;
* **solve**: one Box-FDDP solve of at most ``max_iter`` iterations from the same warm start
  (ms), with the number of ``calc`` and ``calcDiff`` calls per solve on each side (counted
  in a separate, untimed solve through counting wrappers: the same numbers, so the same path).

Reported as ratios of medians (mmdyn / native).  Benchmarks are not tests; nothing here
asserts a time.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

__all__ = ["bench_ocp", "bench_robot_ocp", "format_ocp", "native_problem", "native_tree", "mmdyn_problem"]

DT = 0.005  #: the control period (the first node's step)


def _croc() -> Any:
    from ..ocp.errors import crocoddyl

    return crocoddyl()


def mmdyn_problem(
    robot: Any, s0: np.ndarray, *, horizon: int, node_dt: float, limit: float, compiled: bool = True
) -> tuple[Any, list[Any], Any]:
    """``(ShootingProblem, running models, terminal model)`` of mmdyn's MPC problem from ``s0``."""
    from ..ocp import BasePathCost, JointTrackingCost, ReducedStepAction, TorqueRegularisation, VelocityTrackingCost
    from ..ocp.costs import NodeReference

    croc = _croc()
    costs = [BasePathCost(robot, 100.0), JointTrackingCost(robot, 100.0), VelocityTrackingCost(robot, 1.0),
             TorqueRegularisation(robot, 1e-2)]  # fmt: skip
    running = [ReducedStepAction(robot, DT if k == 0 else node_dt, costs, limits=limit, compiled=compiled)
               for k in range(horizon)]  # fmt: skip
    terminal = ReducedStepAction(robot, node_dt, costs, terminal=True, compiled=compiled)
    xi = np.zeros(3 + len(robot.independent_joints))
    for m in running:
        m.scale = m.dt / node_dt
        m.ref = NodeReference(xi=xi, eta=np.zeros(robot.n_eta))
    terminal.scale = 10.0
    terminal.ref = NodeReference(xi=xi, eta=np.zeros(robot.n_eta))
    return croc.ShootingProblem(s0, running, terminal), running, terminal


def native_tree(robot: Any, q: np.ndarray, v: np.ndarray, *, lock_wheels: bool = False
                ) -> tuple[Any, np.ndarray, list[str]]:  # fmt: skip
    """``(Pinocchio model, x0 = [q, v], locked joint names)``: the robot's full tree with its
    massless leaf joints locked at ``q`` (the diff robot's wheels: free forward dynamics is
    singular with them) — and with ``lock_wheels`` every wheel joint (the base + arm tree:
    8 DOF for omni, whose arm's parallelogram adds two joints) — and the state ``(q, v)`` on it."""
    import pinocchio as pin

    model = robot.model
    parents = {model.parents[j] for j in range(1, model.njoints)}
    wheels = set(robot.wheel_joints) if lock_wheels else set()

    def massless_leaf(j: int) -> bool:
        return j not in parents and model.inertias[j].mass == 0.0 and not np.any(model.inertias[j].inertia)

    locked = [j for j in range(2, model.njoints) if model.names[j] in wheels or massless_leaf(j)]
    if not locked:
        return model, np.concatenate([q, v]), []
    reduced = pin.buildReducedModel(model, locked, q)
    keep_q = [i for j in range(1, model.njoints) if j not in locked
              for i in range(model.idx_qs[j], model.idx_qs[j] + model.nqs[j])]  # fmt: skip
    keep_v = [i for j in range(1, model.njoints) if j not in locked
              for i in range(model.idx_vs[j], model.idx_vs[j] + model.nvs[j])]  # fmt: skip
    return reduced, np.concatenate([q[keep_q], v[keep_v]]), [model.names[j] for j in locked]


def native_problem(model: Any, x0: np.ndarray, *, horizon: int, node_dt: float, limit: float
                   ) -> tuple[Any, list[Any], Any]:  # fmt: skip
    """``(ShootingProblem, running models, terminal model)``: crocoddyl's native RK4 model of
    the Pinocchio ``model`` (:func:`native_tree`; see the module docstring) from ``x0 = [q, v]``."""
    croc = _croc()
    state = croc.StateMultibody(model)
    actuation = croc.ActuationModelFull(state)
    nu = actuation.nu
    xref = np.concatenate([np.array(x0[: model.nq]), np.zeros(model.nv)])
    w = np.concatenate([np.full(model.nv, 100.0), np.ones(model.nv)])

    def costs(scale: float, control: bool) -> Any:
        cm = croc.CostModelSum(state, nu)
        act = croc.ActivationModelWeightedQuad(w)
        cm.addCost("state", croc.CostModelResidual(state, act, croc.ResidualModelState(state, xref, nu)), scale)
        if control:
            act_u = croc.ActivationModelWeightedQuad(np.full(nu, 1e-2))
            cm.addCost("control", croc.CostModelResidual(state, act_u, croc.ResidualModelControl(state, nu)), scale)
        return cm

    def node(dt: float, scale: float, control: bool) -> Any:
        diff = croc.DifferentialActionModelFreeFwdDynamics(state, actuation, costs(scale, control))
        m = croc.IntegratedActionModelRK(diff, croc.RKType.four, dt)
        if control:
            m.u_lb, m.u_ub = np.full(nu, -limit), np.full(nu, limit)
        return m

    running = [node(DT if k == 0 else node_dt, (DT if k == 0 else node_dt) / node_dt, True) for k in range(horizon)]
    terminal = node(node_dt, 10.0, False)
    return croc.ShootingProblem(x0, running, terminal), running, terminal


def _counted(problem_of: Callable[[], tuple[Any, list[Any], Any]], xs: list, us: list, max_iter: int
             ) -> tuple[int, int]:  # fmt: skip
    """(calc, calcDiff) calls of one solve of the problem ``problem_of()`` builds, through
    counting wrappers (each delegates to the model and copies its data: the same numbers)."""
    croc = _croc()
    counts = [0, 0]

    class Counting(croc.ActionModelAbstract):  # type: ignore[misc]
        def __init__(self, inner: Any) -> None:
            croc.ActionModelAbstract.__init__(self, inner.state, inner.nu, inner.nr)
            self.inner = inner
            if inner.nu:
                self.u_lb, self.u_ub = inner.u_lb, inner.u_ub

        def calc(self, d: Any, x: np.ndarray, u: np.ndarray | None = None) -> None:
            counts[0] += 1
            self.inner.calc(d.inner, x) if u is None else self.inner.calc(d.inner, x, u)
            d.xnext, d.cost = d.inner.xnext, d.inner.cost

        def calcDiff(self, d: Any, x: np.ndarray, u: np.ndarray | None = None) -> None:
            counts[1] += 1
            self.inner.calcDiff(d.inner, x) if u is None else self.inner.calcDiff(d.inner, x, u)
            for k in ("Fx", "Fu", "Lx", "Lu", "Lxx", "Luu", "Lxu"):
                setattr(d, k, getattr(d.inner, k))

        def createData(self) -> Any:
            d = croc.ActionDataAbstract(self)
            d.inner = self.inner.createData()
            return d

    problem, running, terminal = problem_of()
    wrapped = croc.ShootingProblem(problem.x0, [Counting(m) for m in running], Counting(terminal))
    solver = croc.SolverBoxFDDP(wrapped)
    solver.th_stop = 1e-4
    solver.solve(xs, us, max_iter, True)
    return counts[0], counts[1]


def _node_time(model: Any, x: np.ndarray, u: np.ndarray, calls: int) -> float:
    d = model.createData()
    t0 = time.perf_counter()
    for _ in range(calls):
        model.calc(d, x, u)
        model.calcDiff(d, x, u)
    return (time.perf_counter() - t0) / calls


def _solve_time(problem: Any, xs: list, us: list, max_iter: int, solves: int) -> float:
    solver = _croc().SolverBoxFDDP(problem)
    solver.th_stop = 1e-4
    t0 = time.perf_counter()
    for _ in range(solves):
        solver.solve(xs, us, max_iter, True)
    return (time.perf_counter() - t0) / solves


def bench_robot_ocp(
    name: str, *, repeat: int = 5, horizon: int = 6, node_dt: float = 0.04, max_iter: int = 2, calls: int = 300,
    solves: int = 30, plain: bool = True, seed: int = 7,
) -> dict:  # fmt: skip
    """One robot's node and solve numbers (see the module docstring)."""
    from .. import load

    robot = load(name)
    rng = np.random.default_rng(seed)
    q, eta = robot.random_state(rng)
    eta = 0.3 * eta
    limit = 50.0
    prob, running, terminal = mmdyn_problem(robot, _state(robot, q, eta), horizon=horizon, node_dt=node_dt, limit=limit)
    s0 = np.array(prob.x0)
    tree, x0, locked = native_tree(robot, q, robot.v(q, eta))
    nprob, nrunning, _ = native_problem(tree, x0, horizon=horizon, node_dt=node_dt, limit=limit)
    small, x0s, _ = native_tree(robot, q, robot.v(q, eta), lock_wheels=True)
    _, srunning, _ = native_problem(small, x0s, horizon=horizon, node_dt=node_dt, limit=limit)
    us_small = 0.1 * rng.standard_normal(srunning[1].nu)
    xs_small = srunning[1].createData()
    srunning[1].calc(xs_small, x0s, us_small)
    plain_node = running[1]
    if plain:
        from ..ocp import ReducedStepAction

        plain_node = ReducedStepAction(robot, node_dt, running[1].costs, limits=limit, compiled=False)
        plain_node.ref = running[1].ref
    u = 0.1 * rng.standard_normal(robot.nu)
    un = 0.1 * rng.standard_normal(nrunning[1].nu)
    us = [u.copy() for _ in range(horizon)]
    uns = [un.copy() for _ in range(horizon)]
    xs, xns = list(prob.rollout(us)), list(nprob.rollout(uns))
    counts = {
        "mmdyn": _counted(lambda: mmdyn_problem(robot, s0, horizon=horizon, node_dt=node_dt, limit=limit), xs, us,
                          max_iter),
        "native": _counted(lambda: native_problem(tree, x0, horizon=horizon, node_dt=node_dt, limit=limit), xns,
                           uns, max_iter),
    }  # fmt: skip
    # warm-up: compile / load every kernel, touch every path
    _node_time(running[1], xs[1], u, 5)
    _node_time(nrunning[1], xns[1], un, 5)
    _solve_time(prob, xs, us, max_iter, 1)
    reps = []
    for _ in range(repeat):
        r = {
            "node_mmdyn": _node_time(running[1], xs[1], u, calls),
            "node_native": _node_time(nrunning[1], xns[1], un, calls),
            "node_native_base_arm": _node_time(srunning[1], x0s, us_small, calls),
            "solve_mmdyn": _solve_time(prob, xs, us, max_iter, solves),
            "solve_native": _solve_time(nprob, xns, uns, max_iter, solves),
        }
        if plain:
            r["node_plain"] = _node_time(plain_node, xs[1], u, max(10, calls // 20))
        reps.append(r)
    med = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
    out = {
        "robot": name,
        "nv": robot.model.nv,
        "n_eta": robot.n_eta,
        "nu": robot.nu,
        "native_nu": int(nrunning[1].nu),
        "native_locked": locked,
        "horizon": horizon,
        "node_dt_s": node_dt,
        "max_iter": max_iter,
        "repeat": repeat,
        "node_mmdyn_us": med["node_mmdyn"] * 1e6,
        "node_native_us": med["node_native"] * 1e6,
        "node_ratio": med["node_mmdyn"] / med["node_native"],
        "native_base_arm_nv": int(small.nv),
        "node_native_base_arm_us": med["node_native_base_arm"] * 1e6,
        "node_ratio_base_arm": med["node_mmdyn"] / med["node_native_base_arm"],
        "solve_mmdyn_ms": med["solve_mmdyn"] * 1e3,
        "solve_native_ms": med["solve_native"] * 1e3,
        "solve_ratio": med["solve_mmdyn"] / med["solve_native"],
        "calls_per_solve": {k: {"calc": c[0], "calcDiff": c[1]} for k, c in counts.items()},
        "repetitions": reps,
    }
    if plain:
        out["node_plain_us"] = med["node_plain"] * 1e6
        out["node_plain_ratio"] = med["node_plain"] / med["node_native"]
    return out


def _state(robot: Any, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
    from ..ocp import TreeState

    return TreeState(robot).state_of(q, eta)


def bench_ocp(robots: Sequence[str] = ("omni", "diff"), repeat: int = 5, **kw: Any) -> dict:
    """:func:`bench_robot_ocp` of each robot, with the machine's description and load."""
    from .bench import machine

    return {"machine": machine(), "robots": [bench_robot_ocp(r, repeat=repeat, **kw) for r in robots]}


def format_ocp(res: dict) -> str:
    """:func:`bench_ocp`'s result as a Markdown table."""
    lines = ["optimal control: mmdyn's node (compiled; plain) and Box-FDDP solve against crocoddyl's native RK4 "
             "model of the full tree, built on the spot (ratios of medians, one run)", "",
             "| robot | node µs: mmdyn / native | ratio | native base + arm tree: µs (ratio) | plain node µs (ratio) "
             "| solve ms: mmdyn / native | ratio | calc, calcDiff per solve: mmdyn / native |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in res["robots"]:
        c = r["calls_per_solve"]
        plain = f"{r['node_plain_us']:.0f} ({r['node_plain_ratio']:.1f}×)" if "node_plain_us" in r else "–"
        locked = f", locked {', '.join(r['native_locked'])}" if r["native_locked"] else ""
        lines.append(
            f"| {r['robot']} (nv {r['nv']}, nη {r['n_eta']}; native nu {r['native_nu']}{locked}) | "
            f"{r['node_mmdyn_us']:.1f} / {r['node_native_us']:.1f} | {r['node_ratio']:.2f}× | "
            f"{r['native_base_arm_nv']} DOF: {r['node_native_base_arm_us']:.1f} ({r['node_ratio_base_arm']:.2f}×) | "
            f"{plain} | "
            f"{r['solve_mmdyn_ms']:.2f} / {r['solve_native_ms']:.2f} | {r['solve_ratio']:.2f}× | "
            f"{c['mmdyn']['calc']}, {c['mmdyn']['calcDiff']} / {c['native']['calc']}, {c['native']['calcDiff']} |"
        )
    return "\n".join(lines)
