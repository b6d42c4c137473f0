"""Self-contained HTML replays of recorded trajectories: :func:`save_replay`.

The replay is a meshcat ``Animation`` (the robot's visual objects keyed at ``fps``) in the
page that ``meshcat.Visualizer.static_html()`` produces: meshcat's viewer script inlined,
the scene and the animation embedded.  It is built without a server
(:class:`~mmdyn.viz.recorder.RecordingWindow`), needs no network and opens from a file in
any browser with WebGL.  The reference paths are drawn as lines; the actual end-effector
and base traces grow as the animation plays (chunks whose ``visible`` property is keyed).
meshcat's "Open Controls → Animations" panel plays, pauses, scrubs and changes the speed.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..exceptions import DimensionError, InvalidStateError, MmdynError
from ..io import write_text
from .deps import require_meshcat
from .recorder import RecordingWindow
from .scene import ROOT, RobotScene, as_points, path_color

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["save_replay", "resample", "replay_html", "focus_points", "LINE_LABELS", "legend_entries"]

_MAX_TRACE_CHUNKS = 200

#: What the replay's lines show (legend text), by path name.
LINE_LABELS = {
    "base_desired": "base, desired",
    "ee_desired": "end effector, desired",
    "ee_actual": "end effector, actual",
    "base_actual": "base, actual",
}


def legend_entries(
    paths: Mapping[str, np.ndarray], traces: tuple[str, ...] = ("ee_actual", "base_actual")
) -> list[tuple[str, str]]:
    """(label, CSS colour) of each line a replay draws: the ``paths`` of two points or more
    (coloured as :meth:`RobotScene.draw_paths` does), then the actual ``traces``."""
    out = [
        (LINE_LABELS.get(n, n.replace("_", " ")), f"#{path_color(n, k):06x}")
        for k, (n, pts) in enumerate(paths.items())
        if len(pts) >= 2
    ]
    return out + [(LINE_LABELS.get(n, n.replace("_", " ")), f"#{path_color(n):06x}") for n in traces]


def resample(robot: MobileManipulator, times: ArrayLike, qs: ArrayLike, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """Frames at ``t0 + k/fps`` (the last clamped to the final time), interpolated on the
    configuration manifold (``pinocchio.interpolate``).  Returns ``(frame_times, frame_qs)``."""
    if not (isinstance(fps, numbers.Real) and math.isfinite(fps) and fps > 0):
        raise MmdynError(f"fps must be a positive number of frames per second, got {fps!r}")
    t = np.asarray(times, dtype=float).ravel()
    Q = np.asarray(qs, dtype=float)
    nq = robot.model.nq
    if Q.ndim != 2 or Q.shape[1] != nq:
        raise DimensionError(f"qs: expected shape (N, nq={nq}) of Pinocchio configurations, got {Q.shape}")
    if len(t) != len(Q) or len(t) == 0:
        raise DimensionError(f"times ({len(t)}) and qs ({len(Q)}) must have the same, non-zero length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(Q))):
        raise InvalidStateError("times and qs must be finite")
    if np.any(np.diff(t) < 0):
        raise MmdynError("times must be non-decreasing")
    span = float(t[-1] - t[0])
    n = int(math.floor(span * fps + 1e-9)) + 1
    frame_t = t[0] + np.arange(n) / fps
    if frame_t[-1] < t[-1] - 1e-9:
        frame_t = np.append(frame_t, t[-1])
    frame_t = np.minimum(frame_t, t[-1])
    if len(t) == 1:
        return frame_t[:1], Q[:1].copy()
    i = np.clip(np.searchsorted(t, frame_t, side="right") - 1, 0, len(t) - 2)
    dt = t[i + 1] - t[i]
    alpha = np.clip(np.divide(frame_t - t[i], dt, out=np.zeros_like(dt), where=dt > 0), 0.0, 1.0)
    model = robot.model
    frames = np.array([pin.interpolate(model, Q[a], Q[a + 1], float(s)) for a, s in zip(i, alpha)])
    return frame_t, frames


def replay_html(
    robot: MobileManipulator,
    times: ArrayLike,
    qs: ArrayLike,
    *,
    paths: Mapping[str, np.ndarray] | None = None,
    fps: float = 30,
    title: str | None = None,
) -> str:
    """The replay page of :func:`save_replay`, as a string."""
    mc = require_meshcat()
    frame_t, frames = resample(robot, times, qs, fps)
    window = RecordingWindow()
    vis = mc.meshcat.Visualizer(window=window)
    scene = RobotScene(robot, vis)
    drawn = scene.draw_paths(paths)
    scene.frame(focus_points(scene, frames, drawn))
    scene.display(frames[0])

    anim = mc.animation.Animation(default_framerate=fps)
    for k, q in enumerate(frames):
        with anim.at_frame(vis, k) as frame:
            for node, T in scene.placements(q):
                frame[node].set_transform(T)
    base = np.column_stack([frames[:, 0], frames[:, 1], np.zeros(len(frames))])
    ee = np.array([scene.ee_position(q) for q in frames]) if scene.ee_frame is not None else None
    traces = {"base_actual": base}
    if ee is not None:
        traces["ee_actual"] = ee
    for name, pts in traces.items():
        _animated_trace(scene, anim, vis, name, pts)
    vis.set_animation(anim, play=True, repetitions=1)

    duration = float(frame_t[-1] - frame_t[0])
    what = title or robot.name
    caption = (
        f"mmdyn replay: {what} (robot {robot.name}), {duration:.3g} s at {fps:g} fps. Drag to orbit, scroll to "
        f"zoom; Open Controls > Animations to play, pause, scrub or change the speed."
    )
    legend = legend_entries(drawn, [n for n in ("ee_actual", "base_actual") if n in traces and len(traces[n]) >= 2])
    embedded = [a.line() for a in scene.meshes.assets]
    return window.static_html(title=f"mmdyn replay: {what}", caption=caption, legend=legend, embedded=embedded)


def focus_points(scene: RobotScene, frames: np.ndarray, paths: Mapping[str, np.ndarray] | None) -> np.ndarray:
    """What a replay's camera frames: the robot at the first and last frames, the base
    and end-effector traces, and the paths."""
    pts = [scene.robot_points(frames[0]), scene.robot_points(frames[-1])]
    pts.append(np.column_stack([frames[:, 0], frames[:, 1], np.zeros(len(frames))]))
    if scene.ee_frame is not None:
        pts.append(np.array([scene.ee_position(q) for q in frames]))
    pts += [as_points(name, p) for name, p in (paths or {}).items()]
    return np.vstack([p for p in pts if len(p)])


def _animated_trace(scene: RobotScene, anim: Any, vis: Any, name: str, points: np.ndarray) -> None:
    """``points`` (one per frame) as up to _MAX_TRACE_CHUNKS line chunks, each made visible
    at the frame where the robot reaches its end."""
    n = len(points)
    if n < 2:
        return
    chunks = min(_MAX_TRACE_CHUNKS, n - 1)
    bounds = np.unique(np.round(np.linspace(0, n - 1, chunks + 1)).astype(int))
    color = path_color(name)
    for j, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        node = f"{ROOT}/traces/{name}/{j}"
        vis[node].set_object(scene.line_object(points[a : b + 1], color))
        with anim.at_frame(vis, 0) as frame:
            frame[node].set_property("visible", "boolean", False)
        with anim.at_frame(vis, int(b)) as frame:
            frame[node].set_property("visible", "boolean", True)


def save_replay(
    robot: MobileManipulator,
    times: ArrayLike,
    qs: ArrayLike,
    path: str | Path,
    *,
    paths: Mapping[str, np.ndarray] | None = None,
    fps: float = 30,
    title: str | None = None,
) -> Path:
    """Write a self-contained, offline-playable HTML replay of a recorded trajectory.

    Args:
        robot: the :class:`~mmdyn.MobileManipulator`.
        times: (N,) sample times (s), non-decreasing.
        qs: (N, nq) Pinocchio configurations at those times.
        path: the ``.html`` file to write (atomically: a reader never sees half a file).
        paths: named (N_i, 3) world points drawn as lines (e.g. ``"base_desired"``,
            ``"ee_desired"``).
        fps: frames per second of the animation (the trajectory is resampled to it).
        title: what the replay shows (e.g. the case, ``"diff-circle: …"``), in the page's
            title and caption (default: the robot's name).

    The page has a legend of its line colours (desired paths, actual traces) and lists the
    robot's files it carries (package, path, bytes): only meshes and textures from inside the
    robot's own package or folder and its packages, rebuilt (:mod:`mmdyn.viz.assets`).
    Returns the path written.
    """
    return write_text(Path(path), replay_html(robot, times, qs, paths=paths, fps=fps, title=title))
