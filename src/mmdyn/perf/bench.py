r"""The benchmark: mmdyn's simulation path against the reference path and bare Pinocchio.

For each case (the omni paper run: 150 s at 5 ms, computed torque every step; the diff
circle: 20 s at the reproduction's 1 ms, and at the omni paper's 5 ms) it measures, in one process, as medians
over repetitions:

(a) the straightforward reference loop (:mod:`.reference`: build S, form SᵀMS,
    ``np.linalg.solve``, one RK4 step at a time) — on a shorter horizon, per step;
(b) mmdyn's simulation path (:func:`mmdyn.simulation.simulate`, the compiled
    :class:`~mmdyn.fast.FastZOHStep`), the whole run;
(c) the bare Pinocchio calls a step needs: ``crba`` + ``rnea`` per RK4 stage, 4 per step,
    called from Python in a loop over the run's states;

and reports per-step costs and the ratios b/a and b/c.  Wall-clock numbers on a shared
machine are noisy: compare ratios measured in the same run.  Benchmarks are not tests;
nothing here asserts a time.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

__all__ = ["CASES", "TARGETS", "bench_case", "run_bench", "format_table", "format_targets", "machine", "machine_info"]

#: The targets the benchmark reports against (printed, never asserted): a whole run within
#: ``full_run_s`` wall seconds and ``real_time`` × faster than real time, and mmdyn's step
#: within ``b_over_c`` × the bare Pinocchio calls it needs.
TARGETS = {"full_run_s": 1.0, "real_time": 150.0, "b_over_c": 1.8}

#: name -> (scenario, horizon of the reference loop in s, step in s or None for the scenario's)
CASES = {
    "omni": ("omni", 10.0, None),
    "diff": ("diff-circle", 2.0, None),  # the reproduction's 1 ms step
    "diff-5ms": ("diff-circle", 10.0, 0.005),  # the omni paper's 5 ms step
}


def _scenario(name: str, dt: float | None = None) -> Any:
    from ..cases.registry import scenario

    return scenario(name, dt=dt)


def _controller(scn: Any, model: Any = None) -> Any:
    return scn.controller(model=model)


def bench_case(name: str, repeat: int = 3) -> dict:
    """Measure (a), (b), (c) for one case (see the module docstring).

    The three are interleaved in each repetition, so every repetition's ratios compare
    numbers taken under the same machine load; the medians over repetitions are reported.
    """
    from ..simulation import simulate
    from .reference import StraightModel, reference_run

    scn_name, ref_horizon, dt = CASES[name]
    scn = _scenario(scn_name, dt)
    robot = scn.robot
    steps = int(round(scn.t_final / scn.dt))
    ref_steps = int(round(ref_horizon / scn.dt))
    # warm-up: compile the kernels and touch every path once
    warm = simulate(robot, _controller(scn), t_final=scn.t_final, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)
    model, data = robot.model, robot.model.createData()
    stride = max(1, steps // 4000)
    Q, E = warm.q[::stride], warm.eta[::stride]
    V = np.array([robot.v(q, e) for q, e in zip(Q, E)])
    A = np.zeros_like(V)

    def timed(fn: Callable[[], object]) -> tuple[float, float]:
        """(wall s, this thread's CPU s) of fn(): CPU time ignores other processes' load."""
        w0, c0 = time.perf_counter(), time.thread_time()
        fn()
        return time.perf_counter() - w0, time.thread_time() - c0

    def run_b() -> None:
        simulate(robot, _controller(scn), t_final=scn.t_final, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)

    def run_a() -> None:
        ctl = _controller(scn, model=StraightModel(robot))
        reference_run(robot, ctl, t_final=ref_steps * scn.dt, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)

    def run_c() -> None:
        for q, v, a in zip(Q, V, A):
            for _stage in range(4):
                pin.crba(model, data, q)
                pin.rnea(model, data, q, v, a)

    reps = []
    for _ in range(repeat):
        (bw, bc), (aw, ac), (cw, cc) = timed(run_b), timed(run_a), timed(run_c)
        reps.append({"a": aw / ref_steps, "b": bw / steps, "c": cw / len(Q), "b_total": bw,
                     "a_cpu": ac / ref_steps, "b_cpu": bc / steps, "c_cpu": cc / len(Q)})  # fmt: skip
    med = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
    return {
        "case": name,
        "scenario": scn_name,
        "dt_s": scn.dt,
        "t_final_s": scn.t_final,
        "steps": steps,
        "repeat": repeat,
        "a_reference_step_us": med["a"] * 1e6,
        "b_mmdyn_step_us": med["b"] * 1e6,
        "c_bare_pinocchio_step_us": med["c"] * 1e6,
        "b_over_a": statistics.median(r["b"] / r["a"] for r in reps),
        "b_over_c": statistics.median(r["b"] / r["c"] for r in reps),
        "cpu_b_over_a": statistics.median(r["b_cpu"] / r["a_cpu"] for r in reps),
        "cpu_b_over_c": statistics.median(r["b_cpu"] / r["c_cpu"] for r in reps),
        "b_full_run_cpu_s": med["b_cpu"] * steps,
        "b_full_run_s": med["b_total"],
        "a_full_run_estimate_s": med["a"] * steps,
        "real_time_factor": scn.t_final / med["b_total"],
        "bare_calls_real_time_factor": scn.t_final / (med["c"] * steps),  # the cap with zero overhead
        "repetitions": reps,
    }


def machine_info() -> dict:
    """CPU model, logical cores, load average (1, 5, 15 min), Python, platform, Pinocchio."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    return {"cpu": cpu, "logical_cores": os.cpu_count(), "load_average": load, "python": platform.python_version(),
            "platform": platform.platform(), "pinocchio": pin.__version__}  # fmt: skip


def machine() -> str:
    """A one-line description of this machine."""
    m = machine_info()
    load = f"{m['load_average'][0]:.2f}" if m["load_average"] else "n/a"
    return f"{m['cpu']}, {m['logical_cores']} cores, load {load}; Python {m['python']}, pin {m['pinocchio']}"


def run_bench(cases: Sequence[str] = ("omni", "diff", "diff-5ms"), repeat: int = 3, *, overhead: bool = True) -> dict:
    """:func:`machine`, :func:`bench_case` of each of ``cases`` and — unless ``overhead`` is
    False — what the public ``eta_dot``/``reduced`` cost over their compiled evaluation
    (:func:`mmdyn.perf.overhead.overhead`): ``mmdyn bench``'s numbers."""
    res: dict = {"machine": machine(), "cases": [bench_case(c, repeat) for c in cases]}
    if overhead:
        from .overhead import overhead as boundary_overhead

        res["overhead"] = boundary_overhead()
    return res


def format_table(res: dict) -> str:
    """:func:`run_bench`'s result as a Markdown table, the targets and the CPU-time ratios."""
    lines = [f"machine: {res['machine']}", "",
             "| case | steps | (a) reference µs/step | (b) mmdyn µs/step | (c) bare Pinocchio µs/step | b/a | b/c "
             "| (b) full run | real time × |",
             "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for c in res["cases"]:
        lines.append(
            f"| {c['case']} ({c['t_final_s']:g} s at {c['dt_s'] * 1e3:g} ms) | {c['steps']} | "
            f"{c['a_reference_step_us']:.1f} | {c['b_mmdyn_step_us']:.1f} | {c['c_bare_pinocchio_step_us']:.1f} | "
            f"{c['b_over_a']:.3f} | {c['b_over_c']:.2f} | {c['b_full_run_s']:.2f} s | {c['real_time_factor']:.0f} |"
        )
    lines.append("")
    lines.append(format_targets(res))
    lines.append("")
    lines.append("same, in this thread's CPU time (insensitive to other processes): " + "; ".join(
        f"{c['case']}: b/a {c['cpu_b_over_a']:.3f}, b/c {c['cpu_b_over_c']:.2f}, full run {c['b_full_run_cpu_s']:.2f} s"
        for c in res["cases"]))  # fmt: skip
    if res.get("overhead"):
        from .overhead import format_overhead

        lines += ["", format_overhead(res["overhead"])]
    return "\n".join(lines)


def format_targets(res: dict) -> str:
    """One line per case: each number against :data:`TARGETS` (✓ met, ✗ not), and — where
    the real-time target is missed — the factor the bare Pinocchio calls alone would allow."""
    t = TARGETS
    lines = [f"targets: whole run ≤ {t['full_run_s']:g} s, ≥ {t['real_time']:g}× real time, b/c ≤ {t['b_over_c']:g}"]
    for c in res["cases"]:

        def mark(ok: bool) -> str:
            return "✓" if ok else "✗"

        rt = c["real_time_factor"]
        cap = "" if rt >= t["real_time"] else f" (the bare calls alone allow {c['bare_calls_real_time_factor']:.0f}×)"
        lines.append(
            f"  {c['case']}: {c['b_full_run_s']:.2f} s {mark(c['b_full_run_s'] <= t['full_run_s'])}, "
            f"{rt:.0f}× {mark(rt >= t['real_time'])}{cap}, "
            f"b/c {c['b_over_c']:.2f} {mark(c['b_over_c'] <= t['b_over_c'])}"
        )
    return "\n".join(lines)
