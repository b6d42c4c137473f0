"""The papers' laws for any robot of their kind (mmdyn.control.generic) and ``mmdyn track``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.control.generic import (
    ArmLeaderFollower,
    HolonomicComputedTorque,
    holonomic_reference,
    leader_follower_reference,
)
from mmdyn.exceptions import MmdynError
from mmdyn.papers.diff import DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.papers.diff.reference import ArmGeometry
from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
from mmdyn.simulation import simulate
from mmdyn.trajectories import Harmonic, circle

SKID = Path(__file__).parent / "data" / "skid_arm.urdf"


def test_holonomic_law_matches_the_omni_papers_controller_and_gives_its_acceleration():
    robot = mmdyn.load("omni")
    ref = omni_paper_reference()
    rng = np.random.default_rng(11)
    generic, paper = HolonomicComputedTorque(robot, ref), OmniComputedTorque(robot, ref)
    for _ in range(3):
        q, eta = robot.random_state(rng)
        t = float(rng.uniform(0, 10))
        np.testing.assert_allclose(generic.acceleration(t, q, eta), paper.acceleration(t, q, eta), atol=1e-12)
        tau = generic.command(t, q, eta)
        # independent check: the forward dynamics give back the law's v = ξ̈_d + k_d ė + k_p e
        xi = robot.coordinates(q)
        s = ref(t)
        e = s.q - xi
        e[2] = np.angle(np.exp(1j * e[2]))
        v = s.qddot + 1.5791 * e + 2.5133 * (s.qdot - eta)
        np.testing.assert_allclose(robot.eta_dot(q, eta, tau), v, atol=1e-8)


def test_leader_follower_matches_the_diff_papers_law_with_per_joint_gains():
    robot = mmdyn.load("diff")
    g = DiffGains.paper("circle")
    ref = diff_paper_reference("circle", ArmGeometry.from_robot(robot))
    generic = ArmLeaderFollower(robot, ref, base_kp=g.kp[:2], base_k=g.k[:3], arm_kp=g.k[3:], arm_kd=g.kp[2:])
    paper = DiffLeaderFollower(robot, ref, g)
    rng = np.random.default_rng(12)
    for _ in range(3):
        q, eta = robot.random_state(rng)
        np.testing.assert_allclose(generic.acceleration(1.3, q, eta), paper.acceleration(1.3, q, eta), atol=1e-10)
        np.testing.assert_allclose(generic.command(1.3, q, eta), paper.command(1.3, q, eta), rtol=1e-9, atol=1e-9)


def test_wrong_kind_is_refused():
    skid = mmdyn.load(SKID, base="skid")
    with pytest.raises(MmdynError, match="holonomic"):
        HolonomicComputedTorque(skid, None)
    with pytest.raises(MmdynError, match="differential or skid"):
        ArmLeaderFollower(mmdyn.load("omni"), None)


def _converges(robot, controller, ref, t_final, dt):
    s0 = ref(0.0)
    q0 = robot.configuration(s0.q[0] - 0.1, s0.q[1] + 0.1, s0.q[2] + 0.1, s0.q[3:] + 0.1)
    res = simulate(robot, controller, t_final=t_final, dt=dt, q0=q0, eta0=s0.eta)

    def err(k):
        e = controller.errors(float(res.t[k]), res.q[k], res.eta[k])
        return max(np.abs(e["e"]).max(), np.abs(e.get("e_phi", np.zeros(1))).max())

    return err(0), err(-1)


def test_holonomic_closed_loop_converges():
    robot = mmdyn.load("omni")
    arm = [Harmonic.sin(0.2, 1.0, 0.0, 0.3) for _ in robot.independent_joints]
    ref = holonomic_reference(circle((0.0, 0.0), 1.0, 0.5), arm)
    e0, e1 = _converges(robot, HolonomicComputedTorque(robot, ref, kp=25.0, kd=10.0), ref, 3.0, 0.01)
    assert e0 == pytest.approx(0.1) and e1 < e0 / 10


def test_skid_leader_follower_closed_loop_converges():
    robot = mmdyn.load(SKID, base="skid")  # P is 5×7 (4 wheels): minimum-norm torque
    arm = [Harmonic.sin(0.2, 1.0, 0.0, 0.3) for _ in robot.independent_joints]
    ref = leader_follower_reference(circle((0.0, 0.0), 1.0, 1.0), arm)  # v_d = 1 m/s
    # the lateral error's slow pole is ≈ k2 v_d² / k3: k2 = 2 k3 gives ≈ 2 1/s
    c = ArmLeaderFollower(robot, ref, base_k=(200.0, 400.0, 200.0))
    e0, e1 = _converges(robot, c, ref, 3.0, 0.01)
    assert e0 == pytest.approx(0.1) and e1 < e0 / 10


def test_mmdyn_track_end_to_end_quick(tmp_path, capsys):
    import json

    from mmdyn.cli import main

    out = tmp_path / "trk"
    assert main(["track", str(SKID), "--base", "skid", "--quick", "--no-progress", "--out", str(out)]) == 0
    assert "mmdyn track: skid_arm" in capsys.readouterr().out
    for name in ("track.npz", "errors.png", "torques.png", "path.png", "summary.json", "report.md"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    assert s["steps"] == 400 and s["P_shape"] == [5, 7] and s["P_rank"] == 5
    coords = {c["name"]: c for c in s["coordinates"]}
    assert coords["x"]["initial"] == pytest.approx(0.05) and coords["elbow_joint"]["initial"] == pytest.approx(0.02)
    # the arm joints' linear loops (ω_n = 10 rad/s) settle within the 4 s quick run
    assert all(coords[j]["band"] < 2e-3 for j in ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"))
    data = np.load(out / "track.npz")
    assert data["e"].shape == (401, 6) and np.isfinite(data["tau"]).all()
    assert "band after convergence" in (out / "report.md").read_text()
    # the skid URDF (wide P, full row rank) runs the compiled closed loop, and the report says so
    assert s["loop"] == "compiled" and "compiled closed loop" in (out / "report.md").read_text()


def test_mmdyn_track_bad_path_writes_nothing(tmp_path, capsys):
    from mmdyn.apps.track.track import track
    from mmdyn.cli import main

    with pytest.raises(MmdynError, match="unknown path 'spiral'"):
        track(mmdyn.load("omni"), path="spiral", out=tmp_path / "x")
    assert not (tmp_path / "x").exists()
    with pytest.raises(SystemExit) as exc:  # argparse's choices: one line, status 2
        main(["track", "omni", "--path", "spiral", "--out", str(tmp_path / "y")])
    assert exc.value.code == 2 and "invalid choice: 'spiral'" in capsys.readouterr().err
    assert not (tmp_path / "y").exists()


def test_mmdyn_track_without_meshcat_says_why_there_is_no_replay(tmp_path, monkeypatch):
    import sys

    from mmdyn.apps.track.track import track

    monkeypatch.setitem(sys.modules, "meshcat", None)
    s = track(mmdyn.load("omni"), path="lissajous", t_final=0.5, dt=0.01, out=tmp_path / "o")
    assert "replay" not in s and "meshcat is not installed" in s["replay_skipped"]
    assert not (tmp_path / "o" / "replay.html").exists()
    assert "Replay skipped: meshcat is not installed" in (tmp_path / "o" / "report.md").read_text()
    assert s["law"].startswith("holonomic") and s["P_shape"] == [6, 6] and s["steps"] == 50


def test_leader_follower_on_a_skid_base_with_3_arm_joints_against_the_formula():
    """(14)-(18) written out by hand, per-joint arm gains; the forward dynamics of the wide
    P (5×7, minimum-norm τ) give back that acceleration."""
    robot = mmdyn.load(SKID, base="skid")
    arm = [Harmonic.sin(0.1 * (j + 1), 0.7, 0.2 * j, 0.1) for j in range(3)]
    ref = leader_follower_reference(circle((0.5, -0.2), 1.2, 0.8), arm)
    kp, kd = np.array([90.0, 110.0, 130.0]), np.array([15.0, 21.0, 27.0])
    c = ArmLeaderFollower(robot, ref, base_kp=(40.0, 60.0), base_k=(30.0, 70.0, 150.0), arm_kp=kp, arm_kd=kd)
    rng = np.random.default_rng(13)
    for _ in range(3):
        q, eta = robot.random_state(rng, velocity_scale=0.5)
        t = float(rng.uniform(0, 8))
        s = ref(t)
        x, y, th = robot.coordinates(q)[:3]
        phi = robot.coordinates(q)[3:]
        ex, ey = s.q[0] - x, s.q[1] - y
        eth = np.angle(np.exp(1j * (s.q[2] - th)))
        erx = np.cos(th) * ex + np.sin(th) * ey
        ery = -np.sin(th) * ex + np.cos(th) * ey
        a = np.empty(5)
        a[0] = s.eta_dot[0] + 40.0 * (s.eta[0] - eta[0]) + 30.0 * erx
        a[1] = s.eta_dot[1] + 60.0 * (s.eta[1] - eta[1]) + 70.0 * s.eta[0] * np.sin(eth) / eth * ery + 150.0 * eth
        a[2:] = s.eta_dot[2:] + kd * (s.eta[2:] - eta[2:]) + kp * (s.q[3:] - phi)
        np.testing.assert_allclose(c.acceleration(t, q, eta), a, rtol=1e-12, atol=1e-10)
        np.testing.assert_allclose(robot.eta_dot(q, eta, c.command(t, q, eta)), a, rtol=1e-8, atol=1e-7)
        # the reference: η_d = [v_d, θ̇_d, φ̇_d] consistent with q_d's derivative
        h = 1e-6
        dq = (ref(t + h).q - ref(t - h).q) / (2 * h)
        np.testing.assert_allclose(dq[3:], s.eta[2:], atol=1e-7)
        np.testing.assert_allclose([np.hypot(dq[0], dq[1]), dq[2]], s.eta[:2], atol=1e-6)


def test_holonomic_law_with_body_frame_velocities_matches_the_omni_papers_controller():
    robot = mmdyn.load("omni", base_velocity="body")
    ref = omni_paper_reference(eta_frame="body")
    generic, paper = HolonomicComputedTorque(robot, ref), OmniComputedTorque(robot, ref)
    assert generic.body
    rng = np.random.default_rng(14)
    for _ in range(3):
        q, eta = robot.random_state(rng)
        np.testing.assert_allclose(generic.acceleration(2.1, q, eta), paper.acceleration(2.1, q, eta), atol=1e-12)
    # the track reference in body frame: η_d,b = R(θ_d)ᵀ ξ̇_d,b and η̇_d,b its derivative
    arm = [Harmonic.sin(0.2, 1.0, 0.0, 0.3) for _ in robot.independent_joints]
    hr = holonomic_reference(circle((0.0, 0.0), 1.0, 0.5), arm, theta=Harmonic.sin(0.4, 0.9), eta_frame="body")
    s, h = hr(1.7), 1e-6
    np.testing.assert_allclose((hr(1.7 + h).eta - hr(1.7 - h).eta) / (2 * h), s.eta_dot, atol=1e-7)
    c, sn = np.cos(s.q[2]), np.sin(s.q[2])
    np.testing.assert_allclose(s.eta[:2], [c * s.qdot[0] + sn * s.qdot[1], -sn * s.qdot[0] + c * s.qdot[1]])


def test_mmdyn_track_saturate_clips_at_the_effort_limits(tmp_path, capsys):
    """--saturate: the applied torques stay within the effort limits while the commanded ones
    may not; the summary counts the clipped steps per actuator and the report says the run was
    saturated.  Without it (the default) the torques are applied as commanded."""
    import json

    from mmdyn.apps.track.track import track
    from mmdyn.cli import main

    robot = mmdyn.load("omni")
    robot.effort_limits = 0.05 * np.asarray(robot.effort_limits, dtype=float)  # the offset start asks for more
    limits = robot.effort_limits
    runs = {sat: track(robot, t_final=0.5, dt=0.01, out=tmp_path / f"s{sat}", saturate=sat) for sat in (False, True)}
    plain, sat = runs[False], runs[True]
    assert plain["saturated"] is False and sat["saturated"] is True
    assert "clipped_fraction" not in plain["actuators"][0] and plain["over_limit"]
    data = np.load(tmp_path / "sTrue" / "track.npz")
    applied, commanded = data["tau_applied"], data["tau"]
    assert np.all(np.abs(applied) <= limits) and np.abs(commanded).max(axis=0).max() > limits.max()
    assert np.array_equal(applied, np.clip(commanded, -limits, limits))
    fractions = {a["name"]: a["clipped_fraction"] for a in sat["actuators"]}
    for i, name in enumerate(robot.actuator_names):
        assert fractions[name] == pytest.approx(float(np.mean(np.abs(commanded[:, i]) > limits[i])))
    assert max(fractions.values()) > 0
    assert json.loads((tmp_path / "sTrue" / "summary.json").read_text())["saturated"] is True
    report = (tmp_path / "sTrue" / "report.md").read_text()
    assert "**saturated**" in report and "steps clipped" in report
    assert "`--saturate` clips them" in (tmp_path / "sFalse" / "report.md").read_text()
    assert "tau_applied" not in np.load(tmp_path / "sFalse" / "track.npz").files
    # the command line passes the flag through
    out = tmp_path / "cli"
    assert main(["track", "omni", "--quick", "--no-progress", "--saturate", "--out", str(out)]) == 0
    capsys.readouterr()
    assert json.loads((out / "summary.json").read_text())["saturated"] is True


def test_track_saturate_without_any_effort_limit_is_refused_before_writing(tmp_path):
    from mmdyn.apps.track.track import track

    robot = mmdyn.load("omni")
    robot.effort_limits = np.full(robot.nu, np.inf)
    with pytest.raises(MmdynError, match="no effort limit"):
        track(robot, t_final=0.1, dt=0.01, out=tmp_path / "x", saturate=True)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    ("name", "gains", "coords"),
    [
        ("omni", {}, ("x", "y", "θ", "q1_joint")),  # the defaults: k_p = 25, k_d = 10 (ω = 5)
        ("omni", {"kp": 4.0, "kd": 4.0}, ("x", "y", "θ", "q1_joint")),  # ω = 2
        ("diff", {"arm_kp": 4.0, "arm_kd": 4.0}, ("phi1_joint", "phi2_joint")),  # the arm's loops
    ],
)
def test_track_gains_reach_the_law_closed_form(tmp_path, name, gains, coords):
    """With k_d² = 4 k_p (critically damped, ω = √k_p) an exact model makes each coordinate's
    error e'' + k_d e' + k_p e = 0 from e(0) = -offset, e'(0) = 0: e(t) = e(0) (1 + ωt) e^(-ωt).
    The run's errors follow it (zero-order hold at 1 ms: within 1 % of e(0)) — so the gains
    of --gain are the ones the law runs with."""
    from mmdyn.apps.track.track import track

    robot = mmdyn.load(name)
    s = track(robot, t_final=1.0, dt=0.001, out=tmp_path / "g", gains=gains)
    kp = s["gains"].get("kp", s["gains"].get("arm_kp"))
    kd = s["gains"].get("kd", s["gains"].get("arm_kd"))
    assert kd**2 == pytest.approx(4 * kp)
    for k, v in gains.items():
        assert s["gains"][k] == v
    w = np.sqrt(kp)
    data = np.load(tmp_path / "g" / "track.npz")
    names = [c["name"] for c in s["coordinates"]]
    t = data["t"]
    for c in coords:
        e = data["e"][:, names.index(c)]
        want = e[0] * (1 + w * t) * np.exp(-w * t)
        assert abs(e[0]) > 0.01, c
        assert np.abs(e - want).max() < 0.01 * abs(e[0]), (c, np.abs(e - want).max())


def test_track_gain_overrides_are_checked_before_anything_is_written(tmp_path, capsys):
    from mmdyn.apps.track.track import GAINS, law_gains, track
    from mmdyn.cli import main
    from mmdyn.exceptions import GainError

    omni, diff = mmdyn.load("omni"), mmdyn.load("diff")
    with pytest.raises(GainError, match=r"holonomic law \(omni base\) has no gain 'k1'; its gains: kp, kd"):
        track(omni, t_final=0.1, dt=0.01, out=tmp_path / "a", gains={"k1": 3.0})
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(GainError, match=r"a number in \(0, 1e\+06\]"):
            track(diff, t_final=0.1, dt=0.01, out=tmp_path / "a", gains={"arm_kp": bad})
    assert not (tmp_path / "a").exists()
    path = mmdyn.apps.track.track.base_path("circle")
    lf = law_gains(diff, path)
    assert set(lf) == set(GAINS["leader-follower"]) and lf["k2"] > 0  # k2 = 2 k3 / v̄²
    assert law_gains(diff, path, {"k3": 100.0})["k2"] == pytest.approx(lf["k2"] / 2)
    assert law_gains(diff, path, {"k2": 7.0})["k2"] == 7.0
    assert main(["track", "omni", "--gain", "bogus=1", "--quick", "--no-progress", "--out", str(tmp_path / "b")]) == 2
    assert "has no gain 'bogus'; its gains: kp, kd" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
    with pytest.raises(SystemExit) as exc:
        main(["track", "omni", "--gain", "kp", "--out", str(tmp_path / "c")])
    assert exc.value.code == 2 and "expected NAME=VALUE" in capsys.readouterr().err
    out = tmp_path / "d"
    argv = ["track", "omni", "--gain", "kp=9", "--gain", "kd=6", "--quick", "--no-progress", "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    import json

    s = json.loads((out / "summary.json").read_text())
    assert s["gains"] == {"kp": 9.0, "kd": 6.0}
    assert "Gains: kp = 9, kd = 6" in (out / "report.md").read_text()


def test_converged_is_defined_by_tolerances_and_a_run_that_does_not_exits_1(tmp_path, capsys):
    """Converged means: over the last half every base position error ≤ 1 cm, heading ≤ 0.01 rad,
    every joint ≤ 0.01 — stated in summary.json and the report; a run that does not converge
    still writes its folder, its report's last line says so, and the CLI returns 1."""
    import json

    from mmdyn.apps.track import track as tr
    from mmdyn.cli import main

    assert (tr.POSITION_TOL, tr.HEADING_TOL, tr.JOINT_TOL, tr.LATE_FRACTION) == (0.01, 0.01, 0.01, 0.5)
    t = np.linspace(0.0, 4.0, 401)
    tol = np.array([0.01, 0.01, 0.01, 0.01])
    e = np.zeros((401, 4))
    e[:, 2] = 0.05 * np.exp(-2.0 * t)  # 0.05 e^(-2t): ≤ 0.01 from t = ln 5 / 2 ≈ 0.80 s on
    assert tr.convergence(t, e, tol)["verdict"] == "converged"
    e[t >= 3.5, 1] = 0.0101  # one coordinate just over its tolerance, late: not converged (not decaying)
    v = tr.convergence(t, e, tol)
    assert v["converged"] is False and v["verdict"] == "not converged" and v["worst_ratio"] == pytest.approx(1.01)
    short = tr.convergence(t[:101], np.c_[0.05 * np.exp(-2.0 * t[:101]), np.zeros((101, 3))], tol)
    assert short["verdict"] == "too short" and short["needs_s"] == 2.0  # 2 × 0.80 s, rounded up
    e[:, 3] = np.inf
    assert tr.convergence(t, e, tol)["verdict"] == "diverged"
    # a run the criterion refuses (a joint gain this low leaves 2 cm … after 1 s): status 1, report written
    out = tmp_path / "slow"
    argv = ["track", "diff", "--quick", "--t-final", "1", "--gain", "arm_kp=1", "--gain", "arm_kd=2", "--no-progress"]
    assert main([*argv, "--out", str(out)]) == 1
    printed = capsys.readouterr().out
    assert printed.strip().splitlines()[-1] == f"mmdyn track: not converged (see {out}/report.md): exit status 1"
    s = json.loads((out / "summary.json").read_text())
    assert s["converged"] is False and s["convergence"] in ("too short", "not converged")
    assert s["criterion"] == {
        "position_m": 0.01,
        "heading_rad": 0.01,
        "joint_rad_or_m": 0.01,
        "over_last_fraction": 0.5,
    }
    report = (out / "report.md").read_text()
    assert report.rstrip().splitlines()[-1].endswith("(exit status 1).")
    assert "every base position error ≤ 0.01 m, heading ≤ 0.01 rad and every driven joint ≤ 0.01 rad" in report
    # the same robot over the quick run: converged, status 0, the criterion's numbers in the summary
    ok = tmp_path / "ok"
    assert main(["track", "diff", "--quick", "--no-progress", "--out", str(ok)]) == 0
    capsys.readouterr()
    s = json.loads((ok / "summary.json").read_text())
    assert s["converged"] is True and s["convergence"] == "converged" and s["worst_ratio"] <= 1.0
    assert all(c["band"] <= c["tolerance"] for c in s["coordinates"])
    assert (ok / "report.md").read_text().rstrip().splitlines()[-1] == "Result: converged (exit status 0)."


@pytest.mark.parametrize(
    ("robot", "extra"), [("diff", []), ("omni", []), (str(SKID), ["--base", "skid"])], ids=["diff", "omni", "skid"]
)
def test_quick_run_converges_on_differential_skid_and_omni(tmp_path, capsys, robot, extra):
    """--quick (4 s at 10 ms: well under a second of stepping) is long enough for the default
    gains to converge by the criterion on each kind; a run too short by construction says so
    and gives the length it takes."""
    import json

    from mmdyn.cli import main

    out = tmp_path / "q"
    assert main(["track", robot, *extra, "--quick", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    capsys.readouterr()
    assert s["t_final_s"] == 4.0 and s["dt_s"] == 0.01 and s["converged"] and s["worst_ratio"] < 0.6
    assert "**Converged**" in (out / "report.md").read_text()
    short = tmp_path / "short"
    assert main(["track", robot, *extra, "--quick", "--t-final", "1", "--no-progress", "--out", str(short)]) == 1
    assert "too short to converge (about" in capsys.readouterr().out
    s = json.loads((short / "summary.json").read_text())
    assert s["convergence"] == "too short" and 1.0 < s["needs_s"] <= 4.0
    report = (short / "report.md").read_text()
    want = f"(1 s; converging takes about {s['needs_s']:g} s for these gains: run without --quick)"
    assert f"**Too short to converge** {want}" in report
    assert "Did not converge" not in report


def test_the_actuator_sentence_says_fewer_more_or_as_many():
    from mmdyn.apps.track.track import _actuation_sentence

    assert "as many actuators as reduced velocities" in _actuation_sentence(6, 6, 6)
    assert "more actuators (7) than reduced velocities (5)" in _actuation_sentence(5, 7, 5)
    few = _actuation_sentence(8, 6, 6, 2)
    assert "fewer actuators (6) than reduced velocities (8)" in few and "more" not in few
    assert "the 2 reduced velocities no actuator reaches" in few


def test_report_of_an_underactuated_robot_says_fewer_actuators(tmp_path):
    """A passive suspension (η entries no actuator reaches): P has fewer columns than rows, and
    the report says so (it used to say "more actuators than reduced velocities")."""
    from mmdyn.apps.track.track import track

    from .test_passive_joints import SMALL

    robot = mmdyn.load(SMALL, suspension="passive")
    s = track(robot, t_final=0.1, dt=0.01, out=tmp_path / "p")
    ne, nu = s["P_shape"]
    report = (tmp_path / "p" / "report.md").read_text()
    assert nu < ne and "more actuators" not in report
    assert f"fewer actuators ({nu}) than reduced velocities ({ne})" in report
    assert s["P_unactuated_rows"] == ne - nu


def test_us_per_step_leaves_the_compile_out(tmp_path, monkeypatch):
    """The timed run follows a 2-step warm-up: a compile on the first call (here a 0.3 s sleep
    in the first simulate call) shows in warmup_s and on its own report line, not in µs/step."""
    import time

    import mmdyn.simulation as sim
    from mmdyn.apps.track.track import track

    real, calls = sim.simulate, []

    def slow_first(*args, **kwargs):
        calls.append(kwargs.get("t_final"))
        if len(calls) == 1:
            time.sleep(0.3)  # the "compile"
        return real(*args, **kwargs)

    monkeypatch.setattr(sim, "simulate", slow_first)
    s = track(mmdyn.load("omni"), t_final=0.5, dt=0.01, out=tmp_path / "w")
    assert calls == [0.02, 0.5]  # warm-up (2 steps), then the run
    assert s["warmup_s"] >= 0.3 and s["wall_s"] < 0.3 and s["us_per_step"] == pytest.approx(1e6 * s["wall_s"] / 50)
    lines = (tmp_path / "w" / "report.md").read_text().splitlines()
    assert any(ln.startswith("Warm-up before the timed run") and "not in the µs/step" in ln for ln in lines)
