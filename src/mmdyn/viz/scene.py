"""A robot, its paths and its traces in a meshcat scene (live server or recording).

:class:`RobotScene` draws into any ``meshcat.Visualizer``: one connected to a server
(:mod:`mmdyn.viz.live`) or one recording for a static page (:mod:`mmdyn.viz.recorder`).

* The robot is loaded by Pinocchio's ``MeshcatVisualizer`` from the URDF's **visual**
  geometry (:func:`mmdyn.description.build_geometry`), under ``/meshcat/mmdyn/robot``;
  its mesh files are checked and rebuilt first (:mod:`mmdyn.viz.assets`: only files inside
  the robot's own package or folder and its packages, textures re-encoded).
* Named paths (``(N, 3)`` world points, e.g. ``"base_desired"``, ``"ee_desired"``) are
  lines under ``/meshcat/mmdyn/paths/<name>``; traces of the actual motion
  (``"ee_actual"``, ``"base_actual"``) under ``/meshcat/mmdyn/traces/<name>/<chunk>``.
* meshcat 0.3.2's camera always orbits the world origin, so the scene is *framed* by
  drawing everything of mmdyn's relative to the centre of what is to be seen: the node
  ``/meshcat/mmdyn`` is translated by minus that centre, and meshcat's grid (0.5 m cells)
  and world axes are moved with it, so grid lines stay on world multiples of 0.5 m and the
  axes on the world origin.  The camera (a 40° perspective camera replacing meshcat's
  75° one, which distorts long trajectories) is then placed to see the whole extent.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..description import build_geometry
from ..exceptions import DimensionError
from .assets import MeshAssets
from .deps import require_meshcat

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["RobotScene", "Trace", "PATH_COLORS", "FIELD_OF_VIEW", "ROOT", "as_points", "path_color"]

#: meshcat path (under ``/meshcat``) of everything mmdyn draws.
ROOT = "mmdyn"

#: Line colours (0xRRGGBB) of the usual path names; other names cycle through _PALETTE.
PATH_COLORS = {
    "base_desired": 0x00C853,  # green
    "ee_desired": 0xFF1744,  # red
    "base_actual": 0xFFFFFF,  # white
    "ee_actual": 0xFFD600,  # yellow
}
_PALETTE = (0xFF9100, 0x00E5FF, 0xD500F9, 0x76FF03, 0xFF4081, 0x18FFFF)

_GRID_CELL = 0.5  # meshcat's default GridHelper(20, 40)
_VIEW_DIRECTION = np.array([1.0, -1.25, 1.45])  # from the scene centre to the camera (world)
#: Vertical field of view (degrees) of the camera mmdyn puts in the scene (meshcat's is 75°:
#: a narrower one seen from further away distorts long trajectories less).
FIELD_OF_VIEW = 40.0


def as_points(name: str, points: ArrayLike) -> np.ndarray:
    """``points`` as a finite float array of shape (N, 3) (an (N, 2) array gets z = 0)."""
    arr = np.asarray(points, dtype=float)
    if arr.ndim == 2 and arr.shape[1] == 2:
        arr = np.column_stack([arr, np.zeros(len(arr))])
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise DimensionError(f"path {name!r}: expected an (N, 3) array of world points, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise DimensionError(f"path {name!r}: points must be finite (NaN or inf found)")
    return arr


def path_color(name: str, index: int = 0) -> int:
    """The colour (0xRRGGBB) of the named path, else the ``index``-th of the palette."""
    return PATH_COLORS.get(name, _PALETTE[index % len(_PALETTE)])


class RobotScene:
    """The robot (Pinocchio visual geometry), lines and traces in one meshcat visualizer."""

    def __init__(self, robot: MobileManipulator, visualizer: Any) -> None:
        self._mc = mc = require_meshcat()
        self.robot = robot
        self.vis = visualizer
        self.vis[ROOT].delete()  # a server may still show an earlier scene
        self.geometry = build_geometry(robot.description, robot.model, "visual")
        #: the checked, rebuilt mesh files (:mod:`.assets`): checked here, before meshcat sees any
        self.meshes = MeshAssets(robot.description, self.geometry)
        self.viz = _checked_visualizer(mc, self.meshes)(robot.model, None, self.geometry)
        self.viz.initViewer(viewer=visualizer)
        self.viz.loadViewerModel(rootNodeName=f"{ROOT}/robot")
        model = robot.model
        self._data = model.createData()
        ee = getattr(robot, "ee_frame", "end_effector")  # the robot's (ee_frame=, else its guess)
        self.ee_frame = model.getFrameId(ee) if ee is not None and model.existFrame(ee) else None
        self.centre = np.zeros(3)  # world point drawn at the origin of the display
        self.eye = np.array([3.0, 0.0, 1.0])  # camera position relative to it (world axes)
        self.fov = 75.0  # the camera's vertical field of view (degrees)
        self._node_names = [
            self.viz.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in self.geometry.geometryObjects
        ]
        self._corners = [_local_box(g) for g in self.geometry.geometryObjects]

    # ------------------------------------------------------------------ robot
    def display(self, q: np.ndarray) -> None:
        """Place the robot's visual geometry at configuration ``q``."""
        self.viz.display(np.asarray(q, dtype=float))

    def placements(self, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """(meshcat node path, world 4×4 transform) of every visual object at ``q``."""
        model, viz = self.robot.model, self.viz
        pin.forwardKinematics(model, viz.data, np.asarray(q, dtype=float))
        pin.updateGeometryPlacements(model, viz.data, self.geometry, viz.visual_data)
        return [(name, viz.visual_data.oMg[i].homogeneous) for i, name in enumerate(self._node_names)]

    def ee_position(self, q: np.ndarray) -> np.ndarray | None:
        """World position of the robot's end-effector frame (``robot.ee_frame``; None if none)."""
        if self.ee_frame is None:
            return None
        model, data = self.robot.model, self._data
        pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
        pin.updateFramePlacement(model, data, self.ee_frame)
        return data.oMf[self.ee_frame].translation.copy()

    def robot_points(self, q: np.ndarray) -> np.ndarray:
        """Corners of the visual objects' bounding boxes (and the end effector) at ``q``,
        world frame: the robot's extent."""
        pts = [T[:3, :3] @ c.T + T[:3, 3:4] for (_, T), c in zip(self.placements(q), self._corners)]
        pts = [p.T for p in pts]
        ee = self.ee_position(q)
        if ee is not None:
            pts.append(ee)
        pts.append(np.array([q[0], q[1], 0.0]))
        return np.vstack([np.reshape(p, (-1, 3)) for p in pts])

    # ------------------------------------------------------------------ lines
    def line_object(self, points: np.ndarray, color: int) -> Any:
        """A meshcat line through the (N, 3) ``points`` in ``color`` (0xRRGGBB)."""
        mg = self._mc.geometry
        pts = np.ascontiguousarray(points, dtype=np.float32).T  # (3, N)
        return mg.Line(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=color, linewidth=2))

    def draw_paths(self, paths: Mapping[str, np.ndarray] | None) -> dict[str, np.ndarray]:
        """Draw named (N, 3) world paths as lines; returns them as checked arrays."""
        checked = {}
        for k, (name, pts) in enumerate((paths or {}).items()):
            arr = as_points(name, pts)
            checked[name] = arr
            if len(arr) >= 2:
                self.vis[f"{ROOT}/paths/{name}"].set_object(self.line_object(arr, path_color(name, k)))
        return checked

    # ------------------------------------------------------------------ camera
    def frame(self, points: ArrayLike) -> None:
        """Centre the view on ``points`` (world, (M, 3)) and put the camera where it sees them."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts) == 0:
            pts = np.zeros((1, 3))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = 0.5 * (lo + hi)
        centre[2] = float(np.clip(centre[2], 0.0, 1.0))
        self.centre = centre
        radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.4)
        shift = np.eye(4)
        shift[:3, 3] = -centre
        self.vis[ROOT].set_transform(shift)
        grid = np.eye(4)  # the node's child is the (rotated) GridHelper
        grid[:2, 3] = -np.mod(centre[:2], _GRID_CELL)
        grid[2, 3] = -centre[2]
        self.vis["/Grid"].set_transform(grid)
        self.vis["/Axes"].set_transform(shift)
        mg = self._mc.geometry
        self.vis["/Cameras/default/rotated"].set_object(
            mg.PerspectiveCamera(fov=FIELD_OF_VIEW, aspect=1.0, near=0.01, far=500.0)
        )
        self.fov = FIELD_OF_VIEW
        u = _VIEW_DIRECTION / np.linalg.norm(_VIEW_DIRECTION)
        eye = 1.1 * radius / np.sin(np.radians(FIELD_OF_VIEW / 2)) * u  # a sphere of that radius fits
        self.eye = eye
        # the camera lives in meshcat's y-up frame: (x, y, z)_world -> (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(eye[0]), float(eye[2]), float(-eye[1])]
        )


def _checked_visualizer(mc: Any, meshes: MeshAssets) -> type:
    """Pinocchio's ``MeshcatVisualizer`` whose mesh files come from ``meshes`` (checked and
    rebuilt), never from the files themselves."""

    class CheckedMeshcatVisualizer(mc.MeshcatVisualizer):  # type: ignore[misc,name-defined]
        def loadMeshFromFile(self, geometry_object: Any) -> Any:  # noqa: N802 - Pinocchio's name
            return meshes.meshcat_object(geometry_object)

    return CheckedMeshcatVisualizer


def _local_box(geometry_object: Any) -> np.ndarray:
    """The 8 corners of a visual object's bounding box in its own frame ((1, 3) zeros if
    the geometry has none or an unbounded one)."""
    try:
        geom = geometry_object.geometry
        geom.computeLocalAABB()
        lo, hi = np.array(geom.aabb_local.min_), np.array(geom.aabb_local.max_)
    except (AttributeError, RuntimeError, TypeError):
        return np.zeros((1, 3))
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.max(np.abs([lo, hi])) > 50:
        return np.zeros((1, 3))
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


class Trace:
    """A growing line (the actual end-effector or base path) in chunks of bounded size.

    Each :meth:`flush` re-sends only the current chunk (at most ``chunk`` points), so the
    cost of drawing does not grow with the length of the run.
    """

    def __init__(self, scene: RobotScene, name: str, *, chunk: int = 1000) -> None:
        self.scene = scene
        self.name = name
        self.color = path_color(name)
        self.chunk = int(chunk)
        self._done = 0  # number of frozen chunks
        self._points: list[np.ndarray] = []
        self._dirty = False
        self.n_points = 0

    def extend(self, points: Iterable[ArrayLike]) -> None:
        """Append ``points`` (world, each (3,)) to the trace, sending each full chunk."""
        for p in points:
            self._points.append(np.asarray(p, dtype=float))
            self.n_points += 1
            self._dirty = True
            if len(self._points) >= self.chunk:
                self._send()
                self._done += 1
                self._points = [self._points[-1]]  # the next chunk starts where this one ends

    def flush(self) -> None:
        """Send the points not sent yet."""
        if self._dirty:
            self._send()

    def _send(self) -> None:
        self._dirty = False
        if len(self._points) < 2:
            return
        line = self.scene.line_object(np.array(self._points), self.color)
        self.scene.vis[f"{ROOT}/traces/{self.name}/{self._done}"].set_object(line)
