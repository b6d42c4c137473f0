"""mmdyn's warnings point at the user's line: the file a warning reports is the caller's
(this test file), not a module inside mmdyn, whichever public entry point raised it."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

import mmdyn
from mmdyn.trajectories import heading, lissajous

DATA = Path(__file__).parent / "data"


def _caught(fn) -> list[warnings.WarningMessage]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    assert caught, "the call did not warn"
    return list(caught)


def _assert_here(caught: list[warnings.WarningMessage], match: str) -> None:
    ours = [w for w in caught if match in str(w.message)]
    assert ours, [str(w.message) for w in caught]
    for w in ours:
        assert Path(w.filename).resolve() == Path(__file__).resolve(), (w.filename, w.lineno, str(w.message))


def test_wheel_radius_warning_points_at_load():
    # mmdyn.load → description → reduction.wheels (several frames deep inside mmdyn)
    caught = _caught(lambda: mmdyn.load(DATA / "caster_mimic.urdf", lock_joints={"suspension_left_joint": -0.003}))
    _assert_here(caught, "differs from its height")


def test_near_stop_heading_warning_points_at_heading():
    t = np.arange(3001) * 1e-3
    path = lissajous((2.0, 3.0), 1.0, 1.0, 1.0, 1.0, 1e-4)  # nearly stops between two samples
    _assert_here(_caught(lambda: heading(path, t)), "nearly stops between the time samples")


def test_nonphysical_inertia_warning_points_at_load(tmp_path):
    text = mmdyn.load("diff").description.urdf
    path = tmp_path / "copy.urdf"
    path.write_text(text)  # no parameter file beside it: Table 1's waived inertias only warn
    _assert_here(_caught(lambda: mmdyn.load(path)), "triangle inequality")
