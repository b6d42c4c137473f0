r"""What the public ``robot.eta_dot`` and ``robot.reduced`` cost over their compiled evaluation.

The public calls check their inputs at the boundary (one compiled check when they are
float64 arrays; the full checks only explain a refusal) and build their result; the compiled
evaluations they wrap — :meth:`mmdyn.fast.Compiled.eta_dot` and
:meth:`~mmdyn.fast.Compiled.reduced_terms` (``coriolis_matrix=False``) — skip the checks.
:func:`overhead` times both at one seeded random state (the same state every call, so the
memoised ``crba``/``rnea`` is shared and the difference is the boundary), interleaved in
short rounds, and reports the best round of each and the difference in µs.  Benchmarks are
not tests: nothing asserts a time.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["ROBOTS", "format_overhead", "overhead", "robot_overhead"]

#: the robots :func:`overhead` measures by default
ROBOTS = ("diff", "omni", "tiago")


def _best(calls: dict[str, Callable[[], Any]], number: int, rounds: int) -> dict[str, float]:
    """The best per-call time (µs of this thread's CPU time, which other processes do not
    count into) of each of ``calls`` over ``rounds`` interleaved rounds of ``number`` calls
    (the best round is the least disturbed)."""
    best = dict.fromkeys(calls, float("inf"))
    for _ in range(rounds):
        for name, fn in calls.items():
            t0 = time.thread_time()
            for _ in range(number):
                fn()
            best[name] = min(best[name], (time.thread_time() - t0) / number * 1e6)
    return best


def robot_overhead(robot: MobileManipulator, *, number: int = 2000, rounds: int = 15, seed: int = 0) -> dict[str, Any]:
    """µs per call of ``robot.eta_dot``/``robot.reduced(…, coriolis_matrix=False)`` and of
    the compiled evaluations they wrap, and the differences (None without a compiled path)."""
    fast = robot.compiled
    if fast is None:
        return {"robot": robot.name, "compiled": False}
    rng = np.random.default_rng(seed)
    q, eta = robot.random_state(rng, velocity_scale=0.1)
    tau = 0.1 * rng.standard_normal(robot.nu)
    calls = {
        "eta_dot": lambda: robot.eta_dot(q, eta, tau),
        "eta_dot_compiled": lambda: fast.eta_dot(q, eta, tau),
        "reduced": lambda: robot.reduced(q, eta, coriolis_matrix=False),
        "reduced_compiled": lambda: fast.reduced_terms(q, eta),
    }
    for fn in calls.values():  # compile and warm every path
        fn()
    t = _best(calls, number, rounds)
    return {"robot": robot.name, "compiled": True, **{f"{k}_us": v for k, v in t.items()},
            "eta_dot_over_us": t["eta_dot"] - t["eta_dot_compiled"],
            "reduced_over_us": t["reduced"] - t["reduced_compiled"]}  # fmt: skip


def overhead(robots: Sequence[str] = ROBOTS, **kwargs: Any) -> list[dict[str, Any]]:
    """:func:`robot_overhead` of each built-in robot of ``robots`` (``mmdyn.load`` names)."""
    from ..robot import load

    return [robot_overhead(load(name), **kwargs) for name in robots]


def format_overhead(rows: Sequence[dict[str, Any]]) -> str:
    """:func:`overhead`'s rows as lines: each public call, its compiled evaluation, the difference."""
    lines = ["public call over its compiled evaluation (CPU µs, best of interleaved rounds, same state each call):"]
    for r in rows:
        if not r["compiled"]:
            lines.append(f"  {r['robot']}: no compiled path")
            continue
        lines.append(
            f"  {r['robot']}: eta_dot {r['eta_dot_us']:.2f} µs vs {r['eta_dot_compiled_us']:.2f} µs "
            f"(+{r['eta_dot_over_us']:.2f} µs); reduced {r['reduced_us']:.2f} µs vs "
            f"{r['reduced_compiled_us']:.2f} µs (+{r['reduced_over_us']:.2f} µs)"
        )
    return "\n".join(lines)
