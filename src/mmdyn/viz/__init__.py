"""Seeing it move: meshcat viewers, live streaming of simulations, HTML replays.

* :func:`view` / ``mmdyn view ROBOT``: a robot at the papers' start pose in a browser.
* :class:`MeshcatObserver`: a simulation observer that streams the run live (reference
  paths as lines, the actual end-effector trace growing), throttled.
* :func:`save_replay`: a self-contained, offline HTML replay of a recorded trajectory.
* :func:`start_configuration`: the papers' start poses.

meshcat is imported only when a viewer is made; without it these raise a
:class:`MissingDependencyError` that says ``pip install meshcat==0.3.2``.  Servers started
here bind 127.0.0.1 unless asked otherwise.
"""

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".deps": ("MESHCAT_REQUIREMENT", "MissingDependencyError", "require_meshcat"),
    ".live": ("LiveViewer",),
    ".observer": ("MeshcatObserver",),
    ".poses": ("start_configuration",),
    ".recorder": ("RecordingWindow",),
    ".replay": ("replay_html", "resample", "save_replay"),
    ".scene": ("PATH_COLORS", "RobotScene"),
    ".server": ("MeshcatServer", "ServerTimeout", "ServerWindow"),
    ".view": ("close_views", "show", "view"),
})  # fmt: skip

__all__ = [
    "MESHCAT_REQUIREMENT",
    "PATH_COLORS",
    "LiveViewer",
    "MeshcatObserver",
    "MeshcatServer",
    "MissingDependencyError",
    "RecordingWindow",
    "RobotScene",
    "ServerTimeout",
    "ServerWindow",
    "close_views",
    "replay_html",
    "require_meshcat",
    "resample",
    "save_replay",
    "show",
    "start_configuration",
    "view",
]
