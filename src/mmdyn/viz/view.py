"""Show a robot in a live meshcat viewer: ``mmdyn view ROBOT`` and :func:`view`.

:func:`view` starts a server (web page on 127.0.0.1), draws the robot's visual geometry at
``q`` (default: :func:`~mmdyn.viz.poses.start_configuration`, the papers' start pose) and
returns the URL.  The server keeps running until :func:`close_views` or the end of the
Python process.  :func:`show` does the same and hands back the viewer and the scene.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..dynamics import check_configuration
from .live import LiveViewer
from .poses import start_configuration
from .scene import RobotScene

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["view", "show", "close_views"]

_VIEWS: list[LiveViewer] = []


def show(
    robot: MobileManipulator,
    q: ArrayLike | None = None,
    *,
    open: bool = False,
    host: str | None = None,
    zmq_url: str | None = None,
) -> tuple[LiveViewer, RobotScene]:
    """Draw ``robot`` at ``q`` in a new live viewer; returns ``(LiveViewer, RobotScene)``."""
    q = start_configuration(robot) if q is None else check_configuration(robot.model, np.asarray(q, dtype=float))
    live = LiveViewer(host=host, zmq_url=zmq_url)
    try:
        scene = RobotScene(robot, live.visualizer)
        scene.frame(scene.robot_points(q))
        scene.display(q)
    except BaseException:
        live.close()
        raise
    if open:
        live.open()
    return live, scene


def view(robot: MobileManipulator, q: ArrayLike | None = None, *, open: bool = False) -> str:
    """Show ``robot`` at ``q`` (default: the papers' start pose) in meshcat; returns the URL.

    The URL is also printed (stderr).  The server stays up until :func:`close_views` or
    the end of the process.
    """
    live, _ = show(robot, q, open=open)
    _VIEWS.append(live)
    print(f"mmdyn: {robot.name} in meshcat at {live.url}", file=sys.stderr)
    return live.url


def close_views() -> None:
    """Stop the servers started by :func:`view`."""
    while _VIEWS:
        _VIEWS.pop().close()
