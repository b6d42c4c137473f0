"""The live observer's cost: the same stand-in simulation loop with a no-op observer and with
:class:`~mmdyn.viz.MeshcatObserver` streaming to a meshcat server (no browser needed).

``mmdyn bench`` prints it.  It was a test assertion (slowdown < 25 %) until a loaded
machine measured 29.8 %: a wall-clock ratio on a shared machine is a measurement, not a
pass/fail criterion, so it lives here; nothing asserts it.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import Observer

__all__ = ["observer_slowdown", "format_observer"]


class _Null:
    def start(self, robot: Any, info: dict) -> None:
        pass

    def update(self, t: float, q: np.ndarray, eta: np.ndarray | None, tau: np.ndarray | None) -> None:
        pass

    def close(self) -> None:
        pass


def _fake_run(
    robot: MobileManipulator, observer: Observer, qs: np.ndarray, ts: np.ndarray, steps: int, step_s: float
) -> float:
    """Wall seconds of ``steps`` iterations of ``step_s`` busy work each, ``observer`` told of each."""
    zeros_eta, zeros_tau = np.zeros(robot.n_eta), np.zeros(robot.nu)
    observer.start(robot, {"paths": {"base_desired": qs[:, :2]}, "dt": 0.01})
    t0 = time.perf_counter()
    for k in range(steps):
        end = time.perf_counter() + step_s
        while time.perf_counter() < end:
            pass
        i = k % len(ts)
        observer.update(ts[i] + ts[-1] * (k // len(ts)), qs[i], zeros_eta, zeros_tau)
    wall = time.perf_counter() - t0
    observer.close()
    return wall


def observer_slowdown(steps: int = 1500, step_s: float = 4e-4, repeat: int = 2, rate_hz: float = 30.0) -> dict:
    """Slowdown of a loop of ``steps`` × ``step_s`` s with the meshcat observer against a no-op one.

    Best of ``repeat`` interleaved runs each; returns the walls, the slowdown fraction and the
    observer's own statistics (its update time as a fraction of the wall time, draws, …).
    """
    import mmdyn

    from ..viz import MeshcatObserver, start_configuration

    robot = mmdyn.load("diff")
    ts = np.linspace(0.0, 4.0, 400)
    q0 = start_configuration(robot)
    phi = robot.coordinates(q0)[3:5]
    qs = np.array([robot.configuration(3.5, 3.0 + 0.2 * t, np.pi / 2 + 0.3 * t, joints=[phi[0] - 0.2 * t, phi[1]])
                   for t in ts])  # fmt: skip
    obs = MeshcatObserver(robot, rate_hz=rate_hz)
    try:
        _fake_run(robot, _Null(), qs, ts, 200, step_s)  # warm up
        null, mc = [], []
        for _ in range(repeat):
            null.append(_fake_run(robot, _Null(), qs, ts, steps, step_s))
            mc.append(_fake_run(robot, obs, qs, ts, steps, step_s))
        stats = dict(obs.stats)
    finally:
        obs.shutdown()
    return {"steps": steps, "step_s": step_s, "rate_hz": rate_hz, "null_wall_s": null, "meshcat_wall_s": mc,
            "slowdown": min(mc) / min(null) - 1.0, "observer_stats": stats}  # fmt: skip


def format_observer(res: dict) -> str:
    """One line: the slowdown and the observer's own overhead fraction."""
    s = res["observer_stats"]
    per_update = (s.get("update_time_s", 0.0) - s.get("draw_time_s", 0.0)) / max(1, s.get("updates", 1))
    return (f"live observer (meshcat, {res['rate_hz']:g} Hz): {100 * res['slowdown']:.1f} % slowdown of a "
            f"{res['steps']} × {res['step_s'] * 1e6:.0f} µs loop (best of {len(res['null_wall_s'])}); its own "
            f"overhead {100 * s.get('overhead_fraction', 0.0):.1f} % of the wall time, "
            f"{per_update * 1e6:.1f} µs bookkeeping per update, {s.get('draws', 0)} draws")  # fmt: skip
