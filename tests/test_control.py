"""Controllers: computed torque makes η̇ = a on an exact model; the omni law gives the
closed loop (34); the diff law's errors (12)-(13), u1, u2; gains, saturation, models."""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.control import computed_torque, leader_follower_errors
from mmdyn.exceptions import GainError
from mmdyn.papers.diff import (
    PAPER_DIFF_GAINS,
    ArmGeometry,
    DiffGains,
    DiffLeaderFollower,
    diff_paper_reference,
    stability_conditions,
)
from mmdyn.papers.omni import OmniComputedTorque, OmniGains, closed_loop_matrix, omni_paper_reference

from .helpers import random_states


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body"])
def test_computed_torque_realises_the_acceleration(robots, name):
    robot = robots[name]
    rng = np.random.default_rng(3)
    for q, eta in random_states(robot, 4, seed=3):
        a = rng.standard_normal(robot.n_eta)
        tau = computed_torque(robot, q, eta, a)
        assert np.abs(robot.eta_dot(q, eta, tau) - a).max() < 1e-9 * max(1.0, np.abs(a).max())


@pytest.mark.parametrize("name", ["omni", "omni_body"])
def test_omni_law_gives_the_linear_closed_loop_34(robots, name):
    robot = robots[name]
    ref = omni_paper_reference(eta_frame=robot.base_map.frame)
    gains = OmniGains.paper()
    ctl = OmniComputedTorque(robot, ref, gains=gains)
    for q, eta in random_states(robot, 3, seed=4, velocity_scale=0.3):
        t = 2.5
        etadot = robot.eta_dot(q, eta, ctl(t, q, eta))
        xi = robot.coordinates(q)
        th, w = xi[2], ctl.world_rates(xi, eta)[2]
        if ctl.body:  # ξ̈ = d/dt(R(θ) η_b) = R η̇_b + θ̇ R' η_b
            c, s = np.cos(th), np.sin(th)
            xidd = etadot.copy()
            xidd[0] = c * etadot[0] - s * etadot[1] + w * (-s * eta[0] - c * eta[1])
            xidd[1] = s * etadot[0] + c * etadot[1] + w * (c * eta[0] - s * eta[1])
        else:
            xidd = etadot
        err = ctl.errors(t, q, eta)
        z = np.concatenate([err["e"], err["edot"]])
        # (34): d/dt ė = ξ̈_d - ξ̈ = -k_p e - k_d ė
        zdot_expected = closed_loop_matrix(gains) @ z
        assert np.abs((ref(t).qddot - xidd) - zdot_expected[6:]).max() < 1e-8


def test_paper_gains_are_table_I_and_critically_damped():
    g = OmniGains.paper()
    assert np.all(g.kp == 1.5791) and np.all(g.kd == 2.5133)
    w = np.linalg.eigvals(closed_loop_matrix(g))
    assert np.sqrt(1.5791) == pytest.approx(2 * np.pi / 5, rel=1e-4)  # ω_n
    assert 2.5133 / (2 * np.sqrt(1.5791)) == pytest.approx(1.0, abs=1e-4)  # ζ
    assert np.abs(w.imag).max() == 0 and np.all((w.real > -1.27) & (w.real < -1.24))  # poles -1.248, -1.265


def test_diff_tables_2_3_4():
    assert PAPER_DIFF_GAINS["circle"].kp.tolist() == [50] * 4
    assert PAPER_DIFF_GAINS["circle"].k.tolist() == [50, 50, 200, 400, 400]
    assert PAPER_DIFF_GAINS["lemniscate"].k.tolist() == [50, 50, 200, 700, 700]
    assert PAPER_DIFF_GAINS["lissajous"].kp.tolist() == [70] * 4
    assert PAPER_DIFF_GAINS["lissajous"].k.tolist() == [50, 50, 200, 50, 50]
    with pytest.raises(ValueError, match="circle, lemniscate, lissajous"):
        DiffGains.paper("square")


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_gains_are_refused(bad):
    with pytest.raises(GainError, match="finite and > 0"):
        OmniGains(kp=bad)
    with pytest.raises(GainError, match=r"entries \[3\]"):
        DiffGains([50, 50, 50, bad], [50, 50, 200, 400, 400])
    with pytest.raises(GainError, match="k1..k5"):
        DiffGains([50] * 4, [50, bad, 200, 400, 400])


def test_gains_with_the_wrong_shape_are_refused():
    with pytest.raises(GainError, match="need 4 gains"):
        DiffGains([50, 50, 50], [50, 50, 200, 400, 400])


@pytest.fixture(scope="module")
def circle_ctl(diff):
    ref = diff_paper_reference("circle", ArmGeometry.from_robot(diff))
    return DiffLeaderFollower(diff, ref, DiffGains.paper("circle"))


def test_leader_follower_errors_12_13(diff, circle_ctl):
    ref = circle_ctl.reference
    s = ref(0.0)  # x_d = 3.5, y_d = 3, θ_d = π/2
    # robot 0.4 m behind the leader along its heading and 0.1 m to its right (−x world)
    q = diff.configuration(3.5 + 0.1, 3.0 - 0.4, np.pi / 2, joints=s.q[3:])
    err = circle_ctl.errors(0.0, q, np.zeros(4))
    assert np.allclose(err["e"], [-0.1, 0.4, 0.0], atol=1e-12)
    assert np.allclose(err["e_r"], [0.4, 0.1, 0.0], atol=1e-12)  # ahead, to the left
    # u1 = k1 e_rx > 0 accelerates forward; u2 = k2 v_d e_ry > 0 turns left
    a = circle_ctl.acceleration(0.0, q, s.eta)
    k = circle_ctl.gains.k
    assert a[0] - s.eta_dot[0] == pytest.approx(k[0] * 0.4)
    assert a[1] - s.eta_dot[1] == pytest.approx(k[1] * 1.5 * 0.1)


def test_diff_closed_loop_19(diff, circle_ctl):
    for q, eta in random_states(diff, 3, seed=5, velocity_scale=0.5):
        t = 1.1
        etadot = diff.eta_dot(q, eta, circle_ctl(t, q, eta))
        err = circle_ctl.errors(t, q, eta)
        ref = circle_ctl.reference(t)
        k, kp = circle_ctl.gains.k, circle_ctl.gains.kp
        er, e_phi = err["e_r"], err["e_phi"]
        u = [
            k[0] * er[0],
            k[1] * ref.eta[0] * np.sinc(er[2] / np.pi) * er[1] + k[2] * er[2],
            k[3] * e_phi[0],
            k[4] * e_phi[1],
        ]
        assert np.abs((ref.eta_dot - etadot) + kp * err["e_eta"] + u).max() < 1e-8  # (19)


def test_vectorised_errors_match_single_states(diff, circle_ctl):
    ref = circle_ctl.reference
    rng = np.random.default_rng(2)
    t = np.array([0.0, 0.7, 2.0])
    xi = ref(t).q + 0.1 * rng.standard_normal((3, 5))
    eta = rng.standard_normal((3, 4))
    many = leader_follower_errors(xi, eta, ref(t))
    for i in range(3):
        one = leader_follower_errors(xi[i], eta[i], ref(t[i]))
        for key in one:
            assert np.allclose(many[key][i], one[key], atol=1e-14)


def test_stability_conditions_30_31():
    g = DiffGains.paper("circle")
    eta_d = np.array([[1.5, 1.0, 0.0, 0.0], [3.0, 1.0, 0.0, 0.0]])
    sc = stability_conditions(g, eta_d, np.ones((2, 9)) * 0.1, np.ones((2, 3)) * 0.1)
    assert sc.c30.tolist() == [-25.0, 50.0]
    assert sc.bound31[0] == pytest.approx(3 * 50 * 1.5 / 25)  # 9
    assert np.isnan(sc.bound31[1])  # undefined where (30) fails
    assert sc.holds31.tolist() == [True, False]


def test_saturation_clips_and_reports_the_command(omni):
    ctl = OmniComputedTorque(omni, omni_paper_reference(), limits=omni.effort_limits)
    q = omni.configuration(0, 0, 0, joints=[np.pi / 2, np.pi, 0])
    big = OmniComputedTorque(omni, omni_paper_reference(), gains=OmniGains(kp=100.0, kd=20.0), limits=3.0)
    tau, cmd = big.control(0.0, q, np.zeros(6))
    assert np.abs(cmd).max() > 3.0 and np.abs(tau).max() <= 3.0
    assert np.array_equal(tau, np.clip(cmd, -3, 3))
    assert np.array_equal(ctl(0.0, q, np.zeros(6)), ctl.control(0.0, q, np.zeros(6))[0])
    with pytest.raises(mmdyn.DimensionError, match="need 6 values"):
        OmniComputedTorque(omni, omni_paper_reference(), limits=[1.0, 2.0])


def test_the_controller_uses_its_model(diff, circle_ctl):
    heavy = mmdyn.load("diff", params={"chassis": {"mass": 8.971 * 1.1}})
    other = DiffLeaderFollower(diff, circle_ctl.reference, circle_ctl.gains, model=heavy)
    q, eta = random_states(diff, 1, seed=6)[0]
    a = circle_ctl.acceleration(1.0, q, eta)
    t_exact, t_heavy = circle_ctl(1.0, q, eta), other(1.0, q, eta)
    assert np.abs(t_exact - t_heavy).max() > 1e-3
    assert np.allclose(heavy.eta_dot(q, eta, t_heavy), a, atol=1e-9)  # exact for its own model
    assert not np.allclose(diff.eta_dot(q, eta, t_heavy), a, atol=1e-3)


def test_controllers_refuse_the_wrong_robot(diff, omni):
    with pytest.raises(ValueError, match="needs an omni base"):
        OmniComputedTorque(diff, omni_paper_reference())
    with pytest.raises(ValueError, match="differential base"):
        DiffLeaderFollower(omni, None, DiffGains.paper("circle"))


def test_diff_scalar_acceleration_matches_the_vectorised_errors():
    """DiffLeaderFollower.acceleration (scalar fast path) = the law written with leader_follower_errors."""
    from mmdyn.cases.registry import scenario
    from mmdyn.control import leader_follower_errors
    from mmdyn.papers.diff.control import _sinc

    scn = scenario("diff-circle")
    ctl = scn.controller()
    rng = np.random.default_rng(4)
    for _ in range(20):
        q, eta = scn.robot.random_state(rng)
        t = float(rng.uniform(0, 10))
        ref = scn.reference(t)
        err = leader_follower_errors(scn.robot.coordinates(q), eta, ref)
        k, er, ep = ctl.gains.k, err["e_r"], err["e_phi"]
        u = np.array(
            [k[0] * er[0], k[1] * ref.eta[0] * _sinc(er[2]) * er[1] + k[2] * er[2], k[3] * ep[0], k[4] * ep[1]]
        )
        expected = ref.eta_dot + ctl.gains.kp * err["e_eta"] + u
        np.testing.assert_allclose(ctl.acceleration(t, q, eta), expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("frame", ["world", "body"])
def test_omni_compiled_law_matches_the_formula(frame):
    """OmniComputedTorque.acceleration (compiled) = ξ̈_d + K_p e + K_d ė, converted for body η."""
    import mmdyn
    from mmdyn.papers.omni import OmniComputedTorque, OmniGains, omni_paper_reference
    from mmdyn.trajectories.sample import wrap_angle

    robot = mmdyn.load("omni", base_velocity=frame)
    gains = OmniGains(kp=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], kd=[0.5, 1.5, 2.5, 3.5, 4.5, 5.5])
    ctl = OmniComputedTorque(robot, omni_paper_reference(), gains=gains)
    rng = np.random.default_rng(6)
    for _ in range(20):
        q, eta = robot.random_state(rng)
        t = float(rng.uniform(0, 50))
        xi = robot.coordinates(q)
        ref = ctl.reference(t)
        xid = ctl.world_rates(xi, eta)
        e = ref.q - xi
        e[2] = wrap_angle(e[2])
        v = ref.qddot + gains.kp * e + gains.kd * (ref.qdot - xid)
        if frame == "body":
            c, s, w = np.cos(xi[2]), np.sin(xi[2]), xid[2]
            v0, v1 = v[0], v[1]
            v[0] = c * v0 + s * v1 + w * (-s * xid[0] + c * xid[1])
            v[1] = -s * v0 + c * v1 - w * (c * xid[0] + s * xid[1])
        np.testing.assert_allclose(ctl.acceleration(t, q, eta), v, rtol=1e-12, atol=1e-12)
