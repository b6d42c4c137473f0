"""Real robots as shipped (issue 24, the trials of docs/real-robots.md), with mmdyn's own small
test packages in ``tests/data/real_robots/`` that have what the real files have:

* ``stiff_wrist.urdf``: a wrist roll with little inertia behind a large Gazebo-style damping
  (Fetch's: ``d = 5`` on about 1e-3 kg·m²) decays at 5000 /s, and RK4 at 1 ms diverges:
  ``mmdyn track`` divides its step (:func:`mmdyn.simulation.stiffness.stable_step`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.simulation.stiffness import RK4_REAL_LIMIT, STEP_MARGIN, passive_rate, stable_step

DATA = Path(__file__).parent / "data" / "real_robots"


def test_passive_rate_is_the_damped_wrists_decay_and_the_step_is_divided():
    r = mmdyn.load(DATA / "stiff_wrist.urdf")
    rate, name = passive_rate(r)
    # the wrist roll about its own principal axis: decoupled, λ = −d / I_xx = −5 / 0.001
    assert rate == pytest.approx(5.0 / 0.001, rel=1e-9) and name == "wrist_roll_joint"
    step, rate2, _ = stable_step(r, 1e-3)
    assert rate2 == rate and step == pytest.approx(1e-3 / 3, rel=1e-15)  # 5 / (0.8·2.785) → 3 sub-steps
    assert rate * step <= STEP_MARGIN * RK4_REAL_LIMIT < rate * 1e-3 / 2
    assert stable_step(r, 1e-4)[0] == 1e-4  # slow enough: unchanged
    calm = mmdyn.load(DATA / "stiff_wrist.urdf", joint_damping=False)
    assert passive_rate(calm) == (0.0, "") and stable_step(calm, 1e-3)[0] == 1e-3


def test_builtin_robots_keep_their_step():
    for name in ("diff", "omni"):
        assert stable_step(mmdyn.load(name), 1e-3)[0] == 1e-3


def test_track_takes_a_stable_step_where_1ms_diverges(tmp_path, capsys):
    from mmdyn import cli

    urdf = str(DATA / "stiff_wrist.urdf")
    common = ["track", urdf, "--t-final", "0.3", "--no-progress"]
    code = cli.main([*common, "--dt", "0.001", "--out", str(tmp_path / "fixed")])
    err = capsys.readouterr().err
    assert code != 0 and "likely unstable" in err and "--dt 0.0003333" in err
    assert "diverged" in err  # the negative control: RK4 at 1 ms blows up on the damped wrist
    cli.main([*common, "--out", str(tmp_path / "auto")])  # 0.3 s: too short to converge, exit 1
    err = capsys.readouterr().err
    assert "step 0.0003333 s instead of 0.001 s" in err and "wrist_roll_joint" in err
    s = json.loads((tmp_path / "auto" / "summary.json").read_text())
    assert s["dt_s"] == pytest.approx(1e-3 / 3, rel=1e-15)
    bands = {c["name"]: c["band"] for c in s["coordinates"]}
    assert np.isfinite(s["max_band"]) and bands["wrist_roll_joint"] < 0.02  # started 0.02 off, no blow-up
