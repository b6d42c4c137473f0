"""Reference trajectories: exact derivatives (vs finite differences), the heading rate,
the IK (5), and clear errors for unreachable targets and stopping paths."""

from __future__ import annotations

import numpy as np
import pytest

from mmdyn.exceptions import UndefinedHeadingError, UnreachableTargetError
from mmdyn.papers.diff import DIFF_TRAJECTORIES, ArmGeometry, diff_paper_reference
from mmdyn.papers.omni import omni_paper_reference
from mmdyn.trajectories import Harmonic, HarmonicPath, Lemniscate, circle, heading, lissajous, wrap_angle

H = 1e-5  # central differences: error ~ H² f''' ~ 1e-10 · O(10)
T = np.linspace(0.1, 9.0, 37)


def fd(f, t, h=H):
    return (f(t + h) - f(t - h)) / (2 * h)


def test_harmonic_derivatives_match_finite_differences():
    s = Harmonic.sin(0.5, 2 * np.pi / 5, 0.3, offset=1.0) + Harmonic.cos(-1.0, np.pi / 20)
    for k in range(4):
        num = fd(lambda t, k=k: s(t, k), T)
        assert np.abs(num - s(T, k + 1)).max() < 1e-8 * max(1.0, np.abs(s(T, k + 1)).max())
    assert s(0.0) == pytest.approx(1.0 + 0.5 * np.sin(0.3) - 1.0)


def test_omni_reference_is_39_to_44():
    ref = omni_paper_reference()
    t = 3.7
    w1, w2 = 2 * np.pi / 5, np.pi / 20
    expect = [
        0.5 * np.sin(w1 * t) + np.sin(w2 * t),
        -0.5 * np.cos(w1 * t) - np.cos(w2 * t),
        np.pi * np.sin(w2 * t),
        np.pi / 4 * np.sin(w2 * t),
        np.pi / 3 * np.sin(w2 * t),
        np.pi / 2 * np.sin(w2 * t),
    ]
    s = ref(t)
    assert np.allclose(s.q, expect, atol=1e-15)
    assert np.allclose(ref(0.0).q, [0, -1.5, 0, 0, 0, 0], atol=1e-15)
    S = ref(T)
    assert S.q.shape == (len(T), 6)
    assert np.abs(fd(lambda t: ref(t).q, T) - S.qdot).max() < 1e-8
    assert np.abs(fd(lambda t: ref(t).qdot, T) - S.qddot).max() < 1e-8
    assert np.array_equal(S.eta, S.qdot)  # world-frame η


def test_omni_reference_body_frame_eta_is_consistent():
    ref = omni_paper_reference(eta_frame="body")
    S = ref(T)
    c, s = np.cos(S.q[:, 2]), np.sin(S.q[:, 2])
    assert np.allclose(S.eta[:, 0], c * S.qdot[:, 0] + s * S.qdot[:, 1], atol=1e-14)
    assert np.abs(fd(lambda t: ref(t).eta, T) - S.eta_dot).max() < 1e-8


@pytest.mark.parametrize(
    "path",
    [circle(), Lemniscate(), lissajous(), Lemniscate((0, 0), 1.5, omega=0.7)],
    ids=["circle", "lemniscate", "lissajous", "lemniscate-scaled"],
)
def test_path_derivatives_match_finite_differences(path):
    d = path.derivatives(T, 3)
    for k in range(3):
        num = fd(lambda t, k=k: path.derivatives(t, k)[k], T)
        assert np.abs(num - d[k + 1]).max() < 1e-7 * max(1.0, np.abs(d[k + 1]).max()), k


def test_paths_are_the_papers():
    t = 1.234
    assert np.allclose(circle()(t), [2 + 1.5 * np.cos(t), 3 + 1.5 * np.sin(t)])
    den = 1 + np.cos(t) ** 2
    assert np.allclose(Lemniscate()(t), [2 + 2 * np.sin(t) / den, 3 + 2 * np.sin(t) * np.cos(t) / den])
    assert np.allclose(lissajous()(t), [2 + 2 * np.sin(2 * t), 3 + np.sin(3 * t)])


@pytest.mark.parametrize("path", [circle(), Lemniscate(), lissajous()], ids=["circle", "lemniscate", "lissajous"])
def test_heading_rate_is_the_derivative_of_atan2(path):
    t = np.linspace(0.05, 6.2, 400)
    hd = heading(path, t)

    def theta(tt):
        d1 = path.derivatives(tt, 1)[1]
        return np.arctan2(d1[..., 1], d1[..., 0])

    num = wrap_angle(theta(t + H) - theta(t - H)) / (2 * H)
    assert np.abs(num - hd.theta_dot).max() < 1e-6 * max(1.0, np.abs(hd.theta_dot).max())
    num2 = (heading(path, t + H).theta_dot - heading(path, t - H).theta_dot) / (2 * H)
    assert np.abs(num2 - hd.theta_ddot).max() < 1e-5 * max(1.0, np.abs(hd.theta_ddot).max())
    num_v = (heading(path, t + H).v - heading(path, t - H).v) / (2 * H)
    assert np.abs(num_v - hd.v_dot).max() < 1e-6 * max(1.0, np.abs(hd.v_dot).max())


def test_the_printed_heading_rate_32_is_wrong():
    # (32) as printed: (ẋ ẏ - ẍ ẏ)/v².  On the circle (33) the true rate is 1 rad/s.
    path = circle()
    t = np.linspace(0, 6, 50)
    _, d1, d2, _ = path.derivatives(t, 3)
    v2 = (d1**2).sum(-1)
    printed = (d1[:, 0] * d1[:, 1] - d2[:, 0] * d1[:, 1]) / v2
    assert np.allclose(heading(path, t).theta_dot, 1.0, atol=1e-12)
    assert np.abs(printed - 1.0).max() > 0.5


def test_stopping_path_is_rejected_with_time_and_speed():
    path = HarmonicPath(Harmonic.sin(1.0, 1.0), Harmonic.constant(0.0))  # ẋ = cos t = 0 at t = π/2
    t = np.linspace(0, 3, 301)
    t[157] = np.pi / 2
    with pytest.raises(UndefinedHeadingError) as err:
        heading(path, t)
    assert err.value.t == pytest.approx(np.pi / 2)
    assert err.value.speed < 1e-6
    msg = str(err.value)
    assert "t = 1.5708 s" in msg and "v_d" in msg and "undefined" in msg
    heading(path, [0.0, 1.0])  # fine away from the stop


@pytest.fixture(scope="module")
def arm(diff):
    return ArmGeometry.from_robot(diff)


@pytest.mark.parametrize("name", DIFF_TRAJECTORIES)
def test_diff_reference_derivatives_and_nonholonomy(name, arm):
    ref = diff_paper_reference(name, arm)
    t = np.linspace(0.1, 6.0, 60)
    s = ref(t)
    # η_d = Sᵀ(q_d) q̇_d with S of (9): ẋ = v cos θ, ẏ = v sin θ
    assert np.allclose(s.qdot[:, 0], s.eta[:, 0] * np.cos(s.q[:, 2]), atol=1e-12)
    assert np.allclose(s.qdot[:, 1], s.eta[:, 0] * np.sin(s.q[:, 2]), atol=1e-12)
    qn = fd(lambda tt: ref(tt).q, t)
    qn[:, 2] = wrap_angle(ref(t + H).q[:, 2] - ref(t - H).q[:, 2]) / (2 * H)
    assert np.abs(qn - s.qdot).max() < 1e-6 * max(1.0, np.abs(s.qdot).max())
    assert np.abs(fd(lambda tt: ref(tt).eta, t) - s.eta_dot).max() < 1e-5 * max(1.0, np.abs(s.eta_dot).max())


@pytest.mark.parametrize("name", DIFF_TRAJECTORIES)
def test_ik_5_reaches_the_targets(name, arm, diff):
    ref = diff_paper_reference(name, arm)
    for t in (0.0, 1.3, 4.4):
        s = ref(t)
        q = diff.configuration(*s.q[:3], joints=s.q[3:])
        p = diff.frame_placement(q, "end_effector").translation
        assert p[2] == pytest.approx(float(ref.z(t)), abs=1e-12)  # z_ef,d
        assert s.q[3] + s.q[4] == pytest.approx(float(ref.psi(t)), abs=1e-12)  # (3)
        assert np.allclose(p, arm.end_effector(s.q), atol=1e-12)  # (1) is the URDF's FK


def test_unreachable_target_names_time_and_excess(arm):
    from mmdyn.papers.diff import DiffReference

    # z_ef,d rising through the top of the reach: R + h/2 + L1 + L2 sin 0 = 0.465 m
    ref = DiffReference(circle(), Harmonic.sin(0.2, 1.0, offset=0.4), Harmonic.constant(0.0), arm)
    ref([0.0, 0.1])  # reachable at first
    t = np.linspace(0, 3, 301)
    with pytest.raises(UnreachableTargetError) as err:
        ref(t)
    e = err.value
    assert e.t == pytest.approx(np.pi / 2, abs=0.01)  # worst where z peaks (0.6 m)
    assert e.excess == pytest.approx(0.6 - 0.465, abs=1e-4)
    msg = str(e)
    assert "out of reach" in msg and "above the highest reachable height 0.465 m" in msg
    assert "from t = 0.34 s" in msg  # first grid time out of reach: z > 0.465 m from t = asin(0.325) = 0.331 s
    with pytest.raises(UnreachableTargetError, match="below the lowest"):
        DiffReference(circle(), Harmonic.constant(-0.5), Harmonic.constant(0.0), arm)(1.0)
