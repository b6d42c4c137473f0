"""Stream a running simulation to meshcat: :class:`MeshcatObserver`.

The observer follows the protocol of :mod:`mmdyn.simulation.observers`::

    obs = MeshcatObserver(robot)           # starts a server on 127.0.0.1, prints the URL
    obs.start(robot, {"paths": {"base_desired": B, "ee_desired": E}})
    for ...: obs.update(t, q, eta, tau)    # after every step
    obs.close()                            # final state drawn; the server stays up
    obs.shutdown()                         # stop the server (or at the end of the process)

**Cost.**  :meth:`~MeshcatObserver.update` keeps a copy of ``q`` every
:attr:`~MeshcatObserver.trace_dt` seconds of *simulation* time and otherwise only reads the
clock; it draws (robot placements, the new trace points) at most ``rate_hz`` times per
second of *wall* time, and never more often than keeps the time spent drawing within
:attr:`~MeshcatObserver.max_overhead` (5 %) of the wall time: after a draw that took
``d`` seconds the next one waits at least ``d / max_overhead``.  :attr:`~MeshcatObserver.stats`
reports what it measured.

**Never blocking.**  A draw's commands are pipelined to the meshcat server without
waiting for its answers (which come at once, whether or not a browser is connected); the
next draw only happens once the server has acknowledged the previous one.  If it stops
answering for ``send_timeout`` (2 s), the observer warns once and stops drawing; the
simulation goes on.
"""

from __future__ import annotations

import math
import numbers
import sys
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ..description import MmdynWarning
from ..description.robots import warn_user
from ..exceptions import MmdynError
from .deps import require_meshcat
from .live import LiveViewer
from .scene import RobotScene, Trace
from .server import ServerTimeout

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["MeshcatObserver"]


class MeshcatObserver:
    """Observer that shows the simulated robot, its reference paths and its actual traces.

    Args:
        robot: the :class:`~mmdyn.MobileManipulator` (``start`` may pass another).
        open: open the page in a browser (if the machine has a display).
        rate_hz: at most this many draws per second of wall time.
        zmq_url: an existing meshcat server's ZeroMQ address (``meshcat-server``); by
            default a server is started whose web page binds 127.0.0.1 (another address:
            the environment variable ``MMDYN_MESHCAT_HOST``).

    ``url`` is the page to open.  Paths drawn at ``start``: ``info["paths"]``, named
    (N, 3) arrays of world points; traces drawn as the run goes: ``"ee_actual"`` (the
    robot's end-effector frame, ``robot.ee_frame``, if it has one) and ``"base_actual"``.
    """

    #: Largest fraction of wall time spent drawing.
    max_overhead = 0.05
    #: Simulation time (s) between two points of the traces.
    trace_dt = 0.02
    #: Seconds to wait for the server's answer while streaming (setup: 15 s).
    send_timeout = 2.0

    def __init__(
        self, robot: MobileManipulator | None, *, open: bool = False, rate_hz: float = 30.0, zmq_url: str | None = None
    ) -> None:
        if not (isinstance(rate_hz, numbers.Real) and math.isfinite(rate_hz) and rate_hz > 0):
            raise MmdynError(f"rate_hz must be a positive number of draws per second, got {rate_hz!r}")
        require_meshcat()
        import zmq  # a dependency of meshcat

        self._conn_errors = (ServerTimeout, zmq.ZMQError)
        self.robot = robot
        self.rate_hz = float(rate_hz)
        self.live = LiveViewer(zmq_url=zmq_url)
        self.url: str = self.live.url
        print(f"mmdyn: meshcat viewer at {self.url}", file=sys.stderr, flush=True)
        if open:
            self.live.open()
        self.scene: RobotScene | None = None
        self.paths: dict[str, np.ndarray] = {}
        self.failure: Exception | None = None
        self._reset()

    def _reset(self) -> None:
        self._samples: list[np.ndarray] = []
        self._last_sample_t: float | None = None
        self._last_q: np.ndarray | None = None
        self._framed = False
        self._ee: Trace | None = None
        self._base: Trace | None = None
        self._n_updates = 0
        self._n_draws = 0
        self._update_time = 0.0
        self._draw_time = 0.0
        self._max_draw = 0.0
        self._t0 = time.perf_counter()
        self._t_end: float | None = None
        self._next_draw = self._t0

    # ------------------------------------------------------------------ protocol
    def start(self, robot: MobileManipulator | None, info: dict[str, Any]) -> None:
        """Load the robot and draw ``info["paths"]`` (and the robot at ``info["q0"]`` if given)."""
        if robot is not None:
            self.robot = robot
        info = info or {}
        self._reset()
        self.failure = None
        if not self.live.alive():
            self._fail(MmdynError("the meshcat server started for this observer has exited"))
            return
        window = self.live.window
        window.timeout = 15.0
        try:
            self.scene = scene = RobotScene(self.robot, self.live.visualizer)
            self.paths = scene.draw_paths(info.get("paths"))
            points = [p for p in self.paths.values() if len(p)]
            q0 = info.get("q0")
            if q0 is not None:
                q0 = np.asarray(q0, dtype=float)
                points.append(scene.robot_points(q0))
                scene.display(q0)
            if points:
                scene.frame(np.vstack(points))
                self._framed = True
            if scene.ee_frame is not None:
                self._ee = Trace(scene, "ee_actual")
            self._base = Trace(scene, "base_actual")
        except self._conn_errors as exc:
            self._fail(exc)
        finally:
            window.timeout = self.send_timeout
        self._t0 = self._next_draw = time.perf_counter()

    def update(self, t: float, q: np.ndarray, eta: np.ndarray, tau: np.ndarray) -> None:
        """Record the state; draw it if the rate and the overhead budget allow."""
        if self.scene is None or self.failure is not None:
            return
        now = time.perf_counter()
        self._n_updates += 1
        self._last_q = q  # the latest state (copied when drawn)
        last = self._last_sample_t
        if last is None or t - last >= self.trace_dt or t < last:
            self._samples.append(np.array(q, dtype=float))
            self._last_sample_t = t
        if now >= self._next_draw:
            self._draw(np.array(q, dtype=float), now)
        self._update_time += time.perf_counter() - now

    def close(self) -> None:
        """Draw the final state and the whole trace; the server stays up (see :meth:`shutdown`)."""
        if self.scene is not None and self.failure is None and self._last_q is not None:
            now = time.perf_counter()
            self._draw(np.array(self._last_q, dtype=float), now, final=True)
            self._update_time += time.perf_counter() - now
        self._t_end = time.perf_counter()

    # ------------------------------------------------------------------ extras
    def shutdown(self) -> None:
        """Stop the meshcat server started for this observer (idempotent)."""
        self.live.close()

    def __enter__(self) -> MeshcatObserver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()

    @property
    def stats(self) -> dict[str, float]:
        """What streaming cost: updates, draws, seconds spent (in all, drawing, longest draw),
        wall time since ``start`` and the fraction of it spent in the observer."""
        wall = (self._t_end or time.perf_counter()) - self._t0
        return {
            "updates": self._n_updates,
            "draws": self._n_draws,
            "update_time_s": self._update_time,
            "draw_time_s": self._draw_time,
            "max_draw_s": self._max_draw,
            "wall_time_s": wall,
            "overhead_fraction": self._update_time / wall if wall > 0 else 0.0,
        }

    # ------------------------------------------------------------------ internals
    def _draw(self, q: np.ndarray, t_start: float, final: bool = False) -> None:
        """Send the robot at ``q`` and the new trace points, pipelined (no waiting for the
        server); skipped while the server has not acknowledged the previous draw."""
        scene, window = self.scene, self.live.window
        try:
            if window.collect():
                if time.monotonic() - window.pending_since > self.send_timeout:
                    raise window._timeout("acknowledging the previous draw")
                if not final:
                    self._next_draw = t_start + 0.25 / self.rate_hz
                    return
                window.drain()
            samples, self._samples = self._samples, []
            samples.append(q)
            window.asynchronous = True
            try:
                if not self._framed:
                    scene.frame(scene.robot_points(q))
                    self._framed = True
                scene.display(q)
                if self._ee is not None:
                    self._ee.extend([scene.ee_position(s) for s in samples])
                    self._ee.flush()
                if self._base is not None:
                    self._base.extend([(s[0], s[1], 0.0) for s in samples])
                    self._base.flush()
            finally:
                window.asynchronous = False
            if final:
                window.drain()
        except self._conn_errors as exc:
            self._fail(exc)
            return
        d = time.perf_counter() - t_start
        self._n_draws += 1
        self._draw_time += d
        self._max_draw = max(self._max_draw, d)
        self._next_draw = t_start + max(1.0 / self.rate_hz, d / self.max_overhead)

    def _fail(self, exc: Exception) -> None:
        self.failure = exc
        warn_user(f"meshcat streaming stopped ({exc}); the simulation goes on without it", MmdynWarning)

    def __repr__(self) -> str:
        return f"MeshcatObserver({self.url!r}, rate_hz={self.rate_hz:g})"
