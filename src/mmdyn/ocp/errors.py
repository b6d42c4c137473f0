"""The optimal-control errors (subclasses of :class:`~mmdyn.exceptions.MmdynError`), and the
lazy crocoddyl import."""

from __future__ import annotations

from types import ModuleType
from typing import TYPE_CHECKING

from ..exceptions import MmdynError

if TYPE_CHECKING:
    import numpy as np

__all__ = ["OCPError", "InfeasibleBoxError", "OCPDependencyError", "crocoddyl"]


class OCPError(MmdynError, ValueError):
    """A bad optimal-control / MPC setup (horizon, weights, references)."""


class InfeasibleBoxError(OCPError):
    """Torque limits that cannot hold the robot still at the start (below gravity compensation)."""

    def __init__(self, message: str, *, needed: np.ndarray | None = None, limits: np.ndarray | None = None) -> None:
        super().__init__(message)
        self.needed = needed
        self.limits = limits


class OCPDependencyError(MmdynError, ImportError):
    """crocoddyl is not installed."""


def crocoddyl() -> ModuleType:
    """The crocoddyl module, or :class:`OCPDependencyError` saying how to install it."""
    try:
        import crocoddyl as croc
    except ImportError as exc:
        raise OCPDependencyError(
            f"optimal control and MPC need crocoddyl, which is not installed ({exc}); "
            f'install it with: pip install "mmdyn[ocp]"'
        ) from None
    return croc
