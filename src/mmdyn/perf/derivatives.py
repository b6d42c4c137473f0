r"""Benchmark of the derivatives: ``robot.eta_dot_derivatives`` against one ``robot.eta_dot``.

Per robot, over a fixed set of seeded random states ``(q, η, τ)`` (each call at another
state, so no memoised evaluation is reused), it times, interleaved in every repetition:

* ``f``: ``robot.eta_dot(q, η, τ)`` — the reduced forward dynamics;
* ``df``: ``robot.eta_dot_derivatives(q, η, τ)`` — f and its three Jacobians;
* for context, bare Pinocchio on the unconstrained tree: ``pin.aba`` and
  ``pin.computeABADerivatives`` (its own derivative-to-value ratio);
* one ``ZOHStep`` of the simulator and its :class:`~mmdyn.simulation.derivatives.StepDerivatives`.

It reports per-call wall-clock medians (µs) and the medians over repetitions of the
ratios ``df/f`` (target: at most :data:`TARGET_RATIO`), ``dABA/ABA`` and ``dstep/step``,
and the same ratio in CPU time of the calling thread (``time.thread_time``: insensitive to
the other processes of a shared machine, which can stretch wall-clock ratios 2× from one
run to the next; the computations are single-threaded at these sizes).  Benchmarks are not
tests: nothing asserts a time.
"""

from __future__ import annotations

import statistics
import time
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import ZOHStep
    from ..simulation.derivatives import StepDerivatives

__all__ = ["TARGET_RATIO", "bench_derivatives", "format_derivatives_table"]

#: The issue's target: the derivatives cost at most this many evaluations of f.
TARGET_RATIO = 4.0


def _load(name: str) -> MobileManipulator:
    """A built-in robot; ``"omni-body"``: the omni robot with body-frame base velocities."""
    from .. import load
    from ..description import MmdynWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MmdynWarning)  # TIAGo's antenna inertias
        if name == "omni-body":
            return load("omni", base_velocity="body")
        return load(name)


def bench_derivatives(
    robots: Sequence[str] = ("diff", "omni", "omni-body", "tiago"),
    *,
    states: int = 200,
    repeat: int = 7,
    seed: int = 14,
) -> list[dict]:
    """Time f, its derivatives, Pinocchio's ABA and its derivatives, a step and its
    derivatives, per robot (see the module docstring); returns one dict per robot."""
    from ..simulation import StateRate, TreeCoordinates, ZOHStep
    from ..simulation.derivatives import StepDerivatives

    rows = []
    for name in robots:
        robot = _load(name)
        model, data = robot.model, robot.model.createData()
        rng = np.random.default_rng(seed)
        X = []
        for _ in range(states):
            q, eta = robot.random_state(rng)
            X.append((q, eta, rng.uniform(-5, 5, robot.nu)))
        V = [robot.v(q, eta) for q, eta, _ in X]
        T = [rng.uniform(-5, 5, model.nv) for _ in X]
        step = ZOHStep(StateRate(robot), 0.005)
        dstep = StepDerivatives(step)
        coords = TreeCoordinates(robot)
        n_step = max(10, states // 10)
        Sx = [(np.concatenate([coords.from_q(q), eta]), tau) for q, eta, tau in X[:n_step]]

        # The timed closures run inside this iteration; the defaults bind this robot's values anyway.
        def f(X: list = X, robot: MobileManipulator = robot) -> None:
            for q, eta, tau in X:
                robot.eta_dot(q, eta, tau)

        def df(X: list = X, robot: MobileManipulator = robot) -> None:
            for q, eta, tau in X:
                robot.eta_dot_derivatives(q, eta, tau)

        def aba(
            X: list = X, V: np.ndarray = V, T: np.ndarray = T, model: pin.Model = model, data: pin.Data = data
        ) -> None:
            for (q, _, _), v, t in zip(X, V, T):
                pin.aba(model, data, q, v, t)

        def daba(
            X: list = X, V: np.ndarray = V, T: np.ndarray = T, model: pin.Model = model, data: pin.Data = data
        ) -> None:
            for (q, _, _), v, t in zip(X, V, T):
                pin.computeABADerivatives(model, data, q, v, t)

        def st(Sx: list = Sx, step: ZOHStep = step) -> None:
            for s, tau in Sx:
                step(s, tau)

        def dst(Sx: list = Sx, dstep: StepDerivatives = dstep) -> None:
            for s, tau in Sx:
                dstep(s, tau)

        fns = {"f": (f, states), "df": (df, states), "aba": (aba, states), "daba": (daba, states),
               "step": (st, n_step), "dstep": (dst, n_step)}  # fmt: skip
        for fn, _ in fns.values():  # warm-up (compiled kernels, caches)
            fn()
        reps = []
        for _ in range(repeat):
            rep = {}
            for key, (fn, n) in fns.items():
                w0, c0 = time.perf_counter(), time.thread_time()
                fn()
                rep[key] = (time.perf_counter() - w0) / n
                rep[key + "_cpu"] = (time.thread_time() - c0) / n
            reps.append(rep)

        def med(key: str, reps: list = reps) -> float:
            return statistics.median(r[key] for r in reps)

        def ratio(a: str, b: str, reps: list = reps) -> float:
            return statistics.median(r[a] / r[b] for r in reps)

        rows.append({
            "robot": name, "nv": model.nv, "n_eta": robot.n_eta, "nu": robot.nu, "states": states,
            "repeat": repeat,
            "f_us": med("f") * 1e6, "df_us": med("df") * 1e6, "df_over_f": ratio("df", "f"),
            "cpu_df_over_f": ratio("df_cpu", "f_cpu"),
            "aba_us": med("aba") * 1e6, "daba_us": med("daba") * 1e6, "daba_over_aba": ratio("daba", "aba"),
            "f_cpu_us": med("f_cpu") * 1e6, "df_cpu_us": med("df_cpu") * 1e6,
            "cpu_daba_over_aba": ratio("daba_cpu", "aba_cpu"),
            "step_us": med("step") * 1e6, "dstep_us": med("dstep") * 1e6, "dstep_over_step": ratio("dstep", "step"),
            "cpu_dstep_over_step": ratio("dstep_cpu", "step_cpu"),
            "target_df_over_f": TARGET_RATIO,
        })  # fmt: skip
    return rows


def format_derivatives_table(rows: list[dict]) -> str:
    """A plain-text table of :func:`bench_derivatives`' rows (thread CPU time, then wall clock)."""
    head = (
        f"{'robot':<10}{'nv':>4}{'nη':>4}{'f µs':>8}{'∂f µs':>8}{'∂f/f':>7}{'wall':>7}"
        f"{'ABA µs':>8}{'∂ABA µs':>9}{'∂ABA/ABA':>10}{'step µs':>9}{'∂step µs':>10}{'∂step/step':>11}"
    )
    lines = [head]
    for r in rows:
        lines.append(
            f"{r['robot']:<10}{r['nv']:>4}{r['n_eta']:>4}{r['f_cpu_us']:>8.1f}{r['df_cpu_us']:>8.1f}"
            f"{r['cpu_df_over_f']:>7.2f}{r['df_over_f']:>7.2f}{r['aba_us']:>8.1f}{r['daba_us']:>9.1f}"
            f"{r['cpu_daba_over_aba']:>10.2f}{r['step_us']:>9.1f}{r['dstep_us']:>10.1f}{r['cpu_dstep_over_step']:>11.2f}"
        )
    met = [r["robot"] for r in rows if r["cpu_df_over_f"] <= TARGET_RATIO]
    missed = [f"{r['robot']} ({r['cpu_df_over_f']:.2f}×)" for r in rows if r["cpu_df_over_f"] > TARGET_RATIO]
    lines.append(
        f"f, ∂f: CPU µs per call (thread time); ∂f/f: CPU ratio, 'wall': wall-clock ratio; ratios are medians of "
        f"{rows[0]['repeat'] if rows else 0} interleaved repetitions; ABA and step columns: wall µs, CPU ratio"
    )
    lines.append(
        f"target ∂f ≤ {TARGET_RATIO:g}× f: met by {', '.join(met) or 'none'}"
        + (f"; missed by {', '.join(missed)}" if missed else "")
    )
    return "\n".join(lines)
