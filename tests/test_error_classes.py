"""Public code raises mmdyn exceptions (issue 13): each former bare ``ValueError`` /
``NotImplementedError`` is now a subclass of :class:`MmdynError` that is still the built-in it
was, so ``except ValueError`` callers keep working; the messages name the fix."""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.exceptions import (
    InvalidArgumentError,
    MmdynError,
    RobotMismatchError,
    TrajectoryError,
    UnsupportedOperationError,
)


def test_trajectory_requests():
    from mmdyn.papers.diff.reference import ArmGeometry, diff_paper_reference
    from mmdyn.trajectories import Harmonic, Lemniscate

    with pytest.raises(TrajectoryError, match="order=0"):
        Harmonic.sin(1.0, 1.0)(0.0, order=-1)
    with pytest.raises(ValueError, match="order <= 3"):
        Lemniscate().derivatives(np.zeros(3), order=4)
    with pytest.raises(TrajectoryError, match="give one of the paper's: circle"):
        diff_paper_reference("square", ArmGeometry(R=0.1, h=0.2, L1=0.3, L2=0.3))


def test_base_frame_argument():
    from mmdyn.reduction.wheels import PlanarBase

    with pytest.raises(InvalidArgumentError, match="frame must be 'world' or 'body', got 'robot'") as err:
        PlanarBase(frame="robot")
    assert isinstance(err.value, ValueError) and isinstance(err.value, MmdynError)


def test_paper_model_of_the_wrong_robot():
    from mmdyn.papers.diff import PaperDiffModel

    omni = mmdyn.load("omni")
    with pytest.raises(RobotMismatchError, match=r"mmdyn.load\('diff'\)") as err:
        PaperDiffModel(omni)
    assert isinstance(err.value, ValueError)


def test_cost_without_residual():
    from mmdyn.ocp.costs import Cost, NodeReference

    with pytest.raises(UnsupportedOperationError, match="must") as err:
        Cost(np.ones(1)).value(np.zeros(1), None, NodeReference())
    assert isinstance(err.value, NotImplementedError)


def test_error_classes_of_the_subpackages_are_mmdyn_errors():
    from mmdyn.description.sandbox import RestrictedError
    from mmdyn.ocp.errors import InfeasibleBoxError, OCPDependencyError, OCPError

    for cls in (RestrictedError, OCPError, InfeasibleBoxError, OCPDependencyError):
        assert issubclass(cls, MmdynError), cls
