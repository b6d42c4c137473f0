r"""What the public ``robot.eta_dot`` and ``robot.reduced`` cost over their compiled evaluation.

The public calls check their inputs at the boundary (one compiled check when they are
float64 arrays; the full checks only explain a refusal) and build their result; the compiled
evaluations they wrap — :meth:`mmdyn.fast.Compiled.eta_dot` and
:meth:`~mmdyn.fast.Compiled.reduced_terms` (``coriolis_matrix=False``) — skip the checks.
:func:`overhead` times both at one seeded random state (the same state every call, so the
memoised ``crba``/``rnea`` is shared and the difference is the boundary) and over a cycle of
new states (every call a new evaluation, whose checks a new state costs), interleaved in
short rounds, and reports the best round of each and the median of the rounds' differences in µs.  Benchmarks are
not tests: nothing asserts a time.

It also times what the thread safety costs on ``robot.eta_dot`` (``threads_over_us``): the
public call against the same call on an unprotected twin (:func:`unprotected`: one memo and
one set of buffers for all threads, as before the per-thread state), paired in the same way.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["ROBOTS", "format_overhead", "overhead", "robot_overhead", "unprotected"]

#: the robots :func:`overhead` measures by default
ROBOTS = ("diff", "omni", "tiago")


def _time(fn: Callable[..., Any], states: Sequence[tuple[np.ndarray, ...]]) -> float:
    """µs per call of ``fn`` called once on each of ``states`` (this thread's CPU time, which
    other processes do not count into)."""
    t0 = time.thread_time()
    for args in states:
        fn(*args)
    return (time.thread_time() - t0) / len(states) * 1e6


def _paired(
    public: Callable[..., Any], compiled: Callable[..., Any], states: Sequence[tuple[np.ndarray, ...]], rounds: int
) -> tuple[float, float, float]:
    """(best µs per call of ``public``, of ``compiled``, median of the per-round differences):
    ``rounds`` rounds, each timing both back to back over ``states``, in alternating order
    (a disturbance of one round touches both; the median ignores the odd disturbed one)."""
    best_p = best_c = float("inf")
    diffs = []
    for k in range(rounds):
        if k % 2:
            c, p = _time(compiled, states), _time(public, states)
        else:
            p, c = _time(public, states), _time(compiled, states)
        best_p, best_c = min(best_p, p), min(best_c, c)
        diffs.append(p - c)
    return best_p, best_c, float(np.median(diffs))


def unprotected(robot: MobileManipulator) -> MobileManipulator:
    """A twin of ``robot`` whose compiled path keeps one evaluation state for all threads
    (:meth:`mmdyn.fast.Compiled.unshared`): the same code as ``robot``'s without the per-thread
    lookup — NOT thread-safe, only the baseline of the thread safety's cost."""
    fast = robot.compiled
    if fast is None:
        from ..exceptions import MmdynError

        raise MmdynError(f"{robot.name}: no compiled path, so no unprotected twin to time the thread safety against")
    twin = copy.copy(robot)
    twin.dynamics = copy.copy(robot.dynamics)
    twin.dynamics.fast = fast.unshared()
    return twin


def robot_overhead(
    robot: MobileManipulator, *, number: int = 1000, rounds: int = 21, seed: int = 0, new_states: int = 64
) -> dict[str, Any]:
    """µs per call of ``robot.eta_dot``/``robot.reduced(…, coriolis_matrix=False)`` and of
    the compiled evaluations they wrap (the best of ``rounds`` rounds), and the public call's
    overhead (``*_over_us``: the median of the per-round differences, see :func:`_paired`):
    ``number`` calls a round at one state (keys ``eta_dot_us``, …, ``reduced_over_us``: the
    memoised evaluation, so the difference is the boundary), and ``number`` calls a round
    cycling through ``new_states`` states (keys prefixed ``new_``: every call a new
    evaluation, as in a loop — its checks included; noisier, on calls 2–3× as long).

    The thread safety's cost on ``robot.eta_dot``: ``threads_over_us`` (and ``new_threads_over_us``),
    the median per-round difference against the unprotected twin (:func:`unprotected`), whose
    best round is ``eta_dot_unprotected_us``."""
    fast = robot.compiled
    if fast is None:
        return {"robot": robot.name, "compiled": False}
    rng = np.random.default_rng(seed)
    pool = []
    for _ in range(max(2, new_states)):
        q, eta = robot.random_state(rng, velocity_scale=0.1)
        pool.append((q, eta, 0.1 * rng.standard_normal(robot.nu)))
    calls = {
        "eta_dot": robot.eta_dot,
        "eta_dot_compiled": fast.eta_dot,
        "reduced": lambda q, eta, tau: robot.reduced(q, eta, coriolis_matrix=False),
        "reduced_compiled": lambda q, eta, tau: fast.reduced_terms(q, eta),
        "eta_dot_unprotected": unprotected(robot).eta_dot,
    }
    for fn in calls.values():  # compile and warm every path
        fn(*pool[0])
    row: dict[str, Any] = {"robot": robot.name, "compiled": True}
    for prefix, states in (("", [pool[0]] * number), ("new_", [pool[i % len(pool)] for i in range(number)])):
        for name in ("eta_dot", "reduced"):
            p, c, over = _paired(calls[name], calls[f"{name}_compiled"], states, rounds)
            row[f"{prefix}{name}_us"], row[f"{prefix}{name}_compiled_us"], row[f"{prefix}{name}_over_us"] = p, c, over
        _, u, over = _paired(calls["eta_dot"], calls["eta_dot_unprotected"], states, rounds)
        row[f"{prefix}eta_dot_unprotected_us"], row[f"{prefix}threads_over_us"] = u, over
    return row


def overhead(robots: Sequence[str] = ROBOTS, **kwargs: Any) -> list[dict[str, Any]]:
    """:func:`robot_overhead` of each built-in robot of ``robots`` (``mmdyn.load`` names)."""
    from ..robot import load

    return [robot_overhead(load(name), **kwargs) for name in robots]


def format_overhead(rows: Sequence[dict[str, Any]]) -> str:
    """:func:`overhead`'s rows as lines: each public call, its compiled evaluation, the
    difference — at one state (memoised) and over new states."""
    lines = ["public call over its compiled evaluation (CPU µs: each side's best round, in brackets the "
             "median per-round difference; the same state each call / a new state each call):"]  # fmt: skip
    for r in rows:
        if not r["compiled"]:
            lines.append(f"  {r['robot']}: no compiled path")
            continue
        for prefix, label in (("", "same state"), ("new_", "new states")):
            if f"{prefix}eta_dot_us" not in r:
                continue
            lines.append(
                f"  {r['robot']} ({label}): eta_dot {r[prefix + 'eta_dot_us']:.2f} µs vs "
                f"{r[prefix + 'eta_dot_compiled_us']:.2f} µs ({r[prefix + 'eta_dot_over_us']:+.2f} µs); reduced "
                f"{r[prefix + 'reduced_us']:.2f} µs vs {r[prefix + 'reduced_compiled_us']:.2f} µs "
                f"({r[prefix + 'reduced_over_us']:+.2f} µs)"
            )
        if "threads_over_us" in r:
            lines.append(
                f"  {r['robot']}: thread safety on eta_dot (per-thread state, against the unprotected call; "
                f"same state / new states): {r['threads_over_us']:+.2f} µs / {r['new_threads_over_us']:+.2f} µs "
                f"(unprotected {r['eta_dot_unprotected_us']:.2f} µs / {r['new_eta_dot_unprotected_us']:.2f} µs)"
            )
    return "\n".join(lines)
