"""``mmdyn track`` on the steered kinds (issue 23): the (1,1) tricycle's law
(:class:`~mmdyn.control.SteeredTracking`: flatness + Kanayama + computed torque) on the
lemniscate, whose curvature changes sign, and the (1,2) swerve's
(:class:`~mmdyn.control.SwerveTracking`) on the lissajous with its own heading (sideways
motion).  Runs of RUN_S = 8 s at dt = 0.01 s from track's offset start (5 cm, 0.05 rad, 0.02
rad per arm joint); over the last half the base must stay within 1 cm and 0.01 rad (measured:
1.1e-4 m / 2.0e-4 rad on the tricycle, 1.8e-5 m / 1.8e-6 rad on the swerve), and with the pose
feedback gains at 1e-9 (the feed-forward alone) it must not.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.apps.track.track import arm_references, base_path, track
from mmdyn.cli import main
from mmdyn.control import SteeredTracking, SwerveTracking, steered_reference, swerve_reference
from mmdyn.control.steered import steered_geometry, swerve_geometry
from mmdyn.exceptions import MmdynError

DATA = Path(__file__).parent / "data"
TRICYCLE = DATA / "tricycle_arm.urdf"
SWERVE = DATA / "swerve3.urdf"
RUN_S, DT = 8.0, 0.01
POS_TOL, HEADING_TOL = 0.01, 0.01  # m, rad: the band over the last half


@pytest.fixture(scope="module")
def tricycle():
    return mmdyn.load(TRICYCLE, base="steered")


@pytest.fixture(scope="module")
def swerve():
    return mmdyn.load(SWERVE, base="swerve")


def _bands(summary: dict) -> dict[str, float]:
    return {c["name"]: c["band"] for c in summary["coordinates"]}


def test_the_tricycle_reference_is_the_bicycles_flat_output(tricycle):
    """β_d = atan(L κ_d), u_d = v_d / cos β_d, and S(q_d) η_d is the path's own body twist."""
    path = base_path("lemniscate")
    ref = steered_reference(path, arm_references(tricycle), steered_geometry(tricycle))
    t = np.linspace(0.0, 15.7, 60)
    r = ref(t)
    v = np.hypot(r.qdot[:, 0], r.qdot[:, 1])
    kappa = r.qdot[:, 2] / v
    beta = ref.beta(t)
    L = tricycle.base_map.wheelbase
    assert np.ptp(np.sign(kappa)) == 2  # the curvature changes sign
    np.testing.assert_allclose(beta, np.arctan(L * kappa), atol=1e-12)
    np.testing.assert_allclose(r.eta[:, 0], v / np.cos(beta), rtol=1e-12)
    np.testing.assert_allclose(r.eta[:, 1], np.gradient(beta, t), atol=0.02)
    for k in range(0, len(t), 7):
        q = tricycle.configuration(*r.q[k, :3], r.q[k, 3:])
        q[tricycle.base_map.steered[0].steer_q] = beta[k]
        twist = tricycle.base_map.S(q)[0:3] @ r.eta[k, :2]
        np.testing.assert_allclose(twist, [v[k], 0.0, r.qdot[k, 2]], atol=1e-12)


def test_mmdyn_track_converges_on_the_tricycle_on_the_lemniscate(tmp_path, capsys):
    out = tmp_path / "tri"
    args = ["track", str(TRICYCLE), "--base", "steered", "--path", "lemniscate", "--t-final", str(RUN_S)]
    assert main([*args, "--dt", str(DT), "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    b = _bands(s)
    assert s["converged"] and s["law"].startswith("steered (1,1)")
    assert max(b["x"], b["y"]) <= POS_TOL and b["θ"] <= HEADING_TOL, b
    assert max(b["arm_pan_joint"], b["arm_lift_joint"]) <= 0.01, b


def test_the_tricycle_without_pose_feedback_does_not_converge(tricycle, tmp_path):
    s = track(tricycle, path="lemniscate", t_final=RUN_S, dt=DT, out=tmp_path / "neg",
              gains={"k1": 1e-9, "k2": 1e-9, "k3": 1e-9})  # fmt: skip
    b = _bands(s)
    assert not s["converged"]
    assert max(b["x"], b["y"]) > POS_TOL or b["θ"] > HEADING_TOL, b


def test_mmdyn_track_converges_on_the_swerve_moving_sideways(swerve, tmp_path, capsys):
    out = tmp_path / "sw"
    args = ["track", str(SWERVE), "--base", "swerve", "--path", "lissajous", "--t-final", str(RUN_S)]
    assert main([*args, "--dt", str(DT), "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    b = _bands(s)
    assert s["converged"] and s["law"].startswith("swerve (1,2)")
    assert max(b["x"], b["y"]) <= POS_TOL and b["θ"] <= HEADING_TOL, b
    run = np.load(out / "track.npz")
    body = np.array([swerve.base_map.S(q)[0:3] @ e[:3] for q, e in zip(run["q"][::20], run["eta"][::20])])
    assert np.abs(body[:, 1]).max() > 0.3  # sideways: the body-frame lateral velocity reaches > 0.3 m/s


def test_the_swerve_without_pose_feedback_does_not_converge(swerve, tmp_path):
    s = track(swerve, path="lissajous", t_final=RUN_S, dt=DT, out=tmp_path / "neg",
              gains={"k_pos": 1e-9, "k_theta": 1e-9})  # fmt: skip
    b = _bands(s)
    assert not s["converged"]
    assert max(b["x"], b["y"]) > POS_TOL or b["θ"] > HEADING_TOL, b


def test_the_laws_refuse_the_other_kinds(tricycle, swerve):
    path = base_path("circle")
    with pytest.raises(MmdynError, match=r"needs a \(1,1\) 'steered' base"):
        SteeredTracking(swerve, steered_reference(path, [], swerve_geometry(swerve)))
    with pytest.raises(MmdynError, match=r"needs a \(1,2\) 'swerve' base"):
        SwerveTracking(tricycle, swerve_reference(path, arm_references(tricycle), steered_geometry(tricycle)))
    with pytest.raises(MmdynError, match=r"needs a \(1,1\) 'steered' base"):
        steered_geometry(mmdyn.load("omni"))
