"""Running the simulations of a case, recording results, failures and files.

A :class:`RunRecord` is one simulation of a case (nominal, continuous cross-check, paper
model, robustness variant ...): its result, its metrics, or why it failed or was skipped.
:class:`Context` carries what every case needs: output folder, quick/progress/meshcat
flags, robots loaded once, the paper models (or why they are missing), notes.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import MmdynError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["RunRecord", "Context", "execute", "ee_positions", "relative_path"]


@dataclass
class RunRecord:
    """One simulation of a case: ``key`` and ``label``, what ran (plant, controller model,
    integrator), its ``result`` and ``metrics``, or the ``error`` / ``skipped`` reason, its
    runtime and the files written for it."""

    key: str
    label: str
    plant: str = "true dynamics (Pinocchio)"
    model: str = "exact (the plant)"
    integrator: str = "RK4 + ZOH"
    result: Any = None
    metrics: dict | None = None
    error: str | None = None
    skipped: str | None = None
    runtime_s: float = 0.0
    files: list[Path] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """The run gave a result."""
        return self.result is not None

    def status(self) -> str:
        """``"ok"``, ``"skipped: why"`` or ``"failed: error"``."""
        if self.skipped:
            return f"skipped: {self.skipped}"
        if self.error:
            return f"failed: {self.error}"
        return "ok"

    def summary(self, root: Path | None = None) -> dict:
        """The record as JSON-ready data; file paths relative to ``root`` (the result folder)."""
        return {
            "key": self.key,
            "label": self.label,
            "plant": self.plant,
            "controller_model": self.model,
            "integrator": self.integrator,
            "status": self.status(),
            "runtime_s": self.runtime_s,
            "metrics": self.metrics,
            "files": [relative_path(p, root) for p in self.files],
        }


def relative_path(path: str | Path, root: Path | None) -> str:
    """``path`` relative to ``root`` (POSIX separators) when it lies inside it, so that a
    moved result folder keeps its links; else as given."""
    p = Path(path)
    if root is not None:
        try:
            return p.resolve().relative_to(Path(root).resolve()).as_posix()
        except ValueError:
            pass
    return str(p)


def execute(record: RunRecord, fn: Callable[[], Any], *, tolerate: bool) -> RunRecord:
    """Run ``fn`` into ``record``; with ``tolerate``, an mmdyn error (divergence, a paper
    model that cannot be evaluated ...) is recorded instead of raised."""
    t0 = time.perf_counter()
    try:
        record.result = fn()
    except MmdynError as exc:
        if not tolerate:
            raise
        record.error = str(exc)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        if not tolerate:
            raise
        record.error = f"{type(exc).__name__}: {exc} ({traceback.extract_tb(exc.__traceback__)[-1].name})"
    record.runtime_s = time.perf_counter() - t0
    return record


@dataclass
class Context:
    """What every case of a reproduction shares: the output folder ``out``, the ``quick``,
    ``progress`` and ``meshcat`` flags, the robots (loaded once), the paper models, the
    live viewer and the ``notes`` of the report."""

    out: Path
    quick: bool = False
    progress: bool = True
    meshcat: bool = False
    notes: list[str] = field(default_factory=list)
    #: where the running case stands in the whole reproduction, e.g. "case 3 of 6"
    position: str = ""
    _robots: dict = field(default_factory=dict)
    _paper: dict = field(default_factory=dict)
    _observer: Any = None
    _observer_failed: bool = False

    def robot(self, name: str) -> MobileManipulator:
        """The built-in robot ``name``, loaded once per reproduction."""
        if name not in self._robots:
            import mmdyn

            self._robots[name] = mmdyn.load(name)
        return self._robots[name]

    def paper_model(self, robot: MobileManipulator, make: Callable[[MobileManipulator], Any]) -> tuple[Any, str | None]:
        """(``make(robot)``: a case's printed model of ``robot``, made once per robot, None) or
        (None, why it is not available: ``make`` raised an MmdynError or ImportError)."""
        if robot.name not in self._paper:
            try:
                self._paper[robot.name] = (make(robot), None)
            except ImportError as exc:
                self._paper[robot.name] = (None, f"paper model not available ({exc})")
            except (MmdynError, NotImplementedError) as exc:
                self._paper[robot.name] = (None, f"paper model not available: {exc}")
            why = self._paper[robot.name][1]
            if why:
                self.note(f"{robot.name}: {why}")
        return self._paper[robot.name]

    def observers(self) -> list:
        """[MeshcatObserver] with ``--meshcat`` (made once), else []."""
        if not self.meshcat or self._observer_failed:
            return []
        if self._observer is None:
            try:
                from ..viz import MeshcatObserver

                robot = next(iter(self._robots.values()), None)
                self._observer = MeshcatObserver(robot, open=False, rate_hz=30.0)
            except (ImportError, MmdynError, OSError) as exc:
                self._observer_failed = True
                self.note(f"--meshcat: no live viewer ({type(exc).__name__}: {exc})")
                return []
        return [self._observer]

    def close(self) -> None:
        """Stop the meshcat server, if one was started (the replays stay)."""
        if self._observer is not None and hasattr(self._observer, "shutdown"):
            self._observer.shutdown()
        self._observer = None

    def desc(self, run: str) -> str:
        """A progress bar's label: ``run`` prefixed with the case's place ("case 3 of 6")."""
        return f"{self.position} {run}" if self.position else run

    def note(self, text: str) -> None:
        """Add ``text`` to the report's notes (once)."""
        if text not in self.notes:
            self.notes.append(text)


def ee_positions(
    robot: MobileManipulator, qs: np.ndarray, frame: str | None = None, max_points: int = 3000
) -> tuple[np.ndarray, np.ndarray]:
    """(row indices, world positions (m)) of ``frame`` (default: the robot's end effector,
    ``robot.ee_frame``) along configurations ``qs`` (thinned)."""
    import pinocchio as pin

    if frame is None:
        frame = getattr(robot, "ee_frame", None) or "end_effector"

    k = max(1, int(np.ceil(len(qs) / max_points)))
    idx = np.arange(0, len(qs), k)
    model = robot.model
    data = model.createData()
    fid = robot.frame_id(frame)
    out = np.empty((len(idx), 3))
    for j, i in enumerate(idx):
        pin.framesForwardKinematics(model, data, qs[i])
        out[j] = data.oMf[fid].translation
    return idx, out
