"""Thread safety: one robot's public calls from many threads give the serial answers, bit for bit.

Each of :data:`THREADS` threads calls the public API on its own seeded random states
(:data:`CALLS` calls, three in a row at each state, so the memoised evaluation is both hit
and missed) on ONE shared robot, with the interpreter switching threads every microsecond;
every answer must equal the one the same call gave serially.  Shared Pinocchio ``Data``,
work buffers or memo (the compiled path's last evaluation) would hand one thread another's
result: before the per-thread state, 4 threads got a wrong answer in 5–13 of ~10 000 calls.
"""

from __future__ import annotations

import copy
import dataclasses
import sys
import threading
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.control import computed_torque
from mmdyn.reduction import ReducedDynamics

THREADS = 8
CALLS = 2000  # per thread
STATES = 6  # per thread


def _bits(x: Any) -> Any:
    """A hashable, bit-exact image of a result (arrays by dtype, shape and bytes)."""
    if x is None or isinstance(x, (bool, int, str)):
        return x
    if isinstance(x, float):
        return np.float64(x).tobytes()
    if isinstance(x, np.ndarray):
        return (x.dtype.str, x.shape, np.ascontiguousarray(x).tobytes())
    if isinstance(x, pin.SE3):
        return _bits(np.array(x.homogeneous))
    if dataclasses.is_dataclass(x):
        return tuple(_bits(getattr(x, f.name)) for f in dataclasses.fields(x))
    if isinstance(x, (tuple, list)):
        return tuple(_bits(v) for v in x)
    raise TypeError(f"no bit image for {type(x)}")


def _calls(robot: mmdyn.MobileManipulator) -> list[tuple[str, Callable[..., Any]]]:
    """The public calls, each ``fn(q, eta, tau, acc)``."""
    frame = robot.ee_frame
    return [
        ("eta_dot", lambda q, e, t, a: robot.eta_dot(q, e, t)),
        ("reduced", lambda q, e, t, a: robot.reduced(q, e, coriolis_matrix=False)),
        ("eta_dot_derivatives", lambda q, e, t, a: robot.eta_dot_derivatives(q, e, t)),
        ("v", lambda q, e, t, a: robot.v(q, e)),
        ("computed_torque", lambda q, e, t, a: computed_torque(robot, q, e, a)),
        ("reduced_coriolis", lambda q, e, t, a: robot.reduced(q, e)),
        ("S", lambda q, e, t, a: robot.S(q)),
        ("Sdot_eta", lambda q, e, t, a: robot.Sdot_eta(q, e)),
        ("full", lambda q, e, t, a: robot.full(q, robot.v(q, e))),
        ("energy", lambda q, e, t, a: robot.energy(q, e)),
        ("frame_placement", lambda q, e, t, a: robot.frame_placement(q, frame)),
        ("generalized_force", lambda q, e, t, a: robot.dynamics.generalized_force(q, e, a)),
    ]


def _states(robot: mmdyn.MobileManipulator, seed: int) -> list[tuple[np.ndarray, ...]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(STATES):
        q, eta = robot.random_state(rng, velocity_scale=0.5)
        out.append((q, eta, rng.standard_normal(robot.nu), rng.standard_normal(robot.n_eta)))
    return out


def _plain(robot: mmdyn.MobileManipulator) -> mmdyn.MobileManipulator:
    """The same robot on the plain numpy path (no compiled dynamics)."""
    plain = copy.copy(robot)
    plain.__dict__.pop("_derivatives", None)
    plain.dynamics = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True, passive=robot.suspension)
    assert plain.compiled is None
    return plain


@pytest.fixture(scope="module", params=["diff", "omni", "tiago"])
def robot(request: pytest.FixtureRequest) -> mmdyn.MobileManipulator:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)  # (TIAGo's antenna inertias, see conftest)
        # a fresh robot: no other test's memo or buffers; TIAGo with every moving joint driven (computed torque)
        return mmdyn.load(request.param, **({"actuators": "all"} if request.param == "tiago" else {}))


def _mismatches(robot: mmdyn.MobileManipulator) -> tuple[int, int, dict[str, int]]:
    """(wrong answers, calls, wrong answers by call) of :data:`THREADS` threads on ``robot``."""
    calls = _calls(robot)
    pools = [_states(robot, 1000 + k) for k in range(THREADS)]
    schedule = [((i // 3) % STATES, i % len(calls)) for i in range(CALLS)]  # 3 calls a state: hits and misses
    serial = [{(s, c): _bits(calls[c][1](*pool[s])) for s, c in set(schedule)} for pool in pools]
    wrong = [0] * THREADS
    by_call: dict[str, int] = {}
    errors: list[BaseException] = []
    barrier = threading.Barrier(THREADS)

    def work(k: int) -> None:
        try:
            pool, expected = pools[k], serial[k]
            barrier.wait()
            for s, c in schedule:
                if _bits(calls[c][1](*pool[s])) != expected[s, c]:
                    wrong[k] += 1
                    by_call[calls[c][0]] = by_call.get(calls[c][0], 0) + 1
        except BaseException as exc:  # noqa: BLE001 — reported by the main thread
            errors.append(exc)

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # contention: switch threads every microsecond
    try:
        threads = [threading.Thread(target=work, args=(k,)) for k in range(THREADS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(old)
    if errors:
        raise errors[0]
    return sum(wrong), THREADS * CALLS, by_call


@pytest.mark.parametrize("backend", ["compiled", "plain"])
def test_one_robot_from_many_threads_gives_the_serial_answers(robot: mmdyn.MobileManipulator, backend: str) -> None:
    target = robot if backend == "compiled" else _plain(robot)
    if backend == "compiled" and target.compiled is None:
        pytest.skip("no compiled path (numba missing)")
    wrong, total, by_call = _mismatches(target)
    assert wrong == 0, f"{wrong} of {total} threaded calls differ from the serial answer: {by_call}"
