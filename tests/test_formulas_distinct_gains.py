"""Formula tests with all-distinct, non-round gains (issue 16).

Tables 2-4 all have k1 = k2 = 50 and k_p1 = k_p2, and Table I one k_p and one k_d for every
coordinate, so a swapped pair of gains passes any test run with the papers' gains.  Here
each formula is written independently in the test and compared with mmdyn's, with gains
that are all different.
"""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.papers.diff import ArmGeometry, DiffGains, DiffLeaderFollower, diff_paper_reference, stability_conditions
from mmdyn.papers.omni import OmniGains, closed_loop_matrix
from mmdyn.papers.omni.stability import lyapunov_values, omni_lyapunov

KP = [43.7, 38.3, 51.1, 47.9]
K = [29.3, 17.9, 123.7, 311.3, 271.9]


def test_stability_conditions_30_31_with_distinct_gains():
    g = DiffGains(KP, K)
    rng = np.random.default_rng(31)
    eta_d = rng.uniform(-3, 3, (7, 4))
    eta_d[0, 0], eta_d[1, 0] = 6.0, -5.1  # (30) fails beyond (k_p1 + k_p2) / k2 = 4.58 m/s
    e_gamma = rng.standard_normal((7, 9))
    e_r = rng.standard_normal((7, 3))
    sc = stability_conditions(g, eta_d, e_gamma, e_r)
    vd = np.abs(eta_d[:, 0])
    c30 = 17.9 * vd - 38.3 - 43.7  # k2 |v_d| - k_p2 - k_p1
    np.testing.assert_allclose(sc.c30, c30, rtol=1e-15)
    ok = c30 < 0
    assert ok.any() and (~ok).any()
    np.testing.assert_allclose(sc.bound31[ok], 3 * 29.3 * vd[ok] / -c30[ok], rtol=1e-14)
    norm_d = np.linalg.norm(eta_d, axis=1)
    np.testing.assert_allclose(sc.bound31_caption[ok], 3 * 29.3 * norm_d[ok] / -c30[ok], rtol=1e-14)
    assert np.isnan(sc.bound31[~ok]).all()
    np.testing.assert_allclose(sc.norm_e_gamma, np.sqrt((e_gamma**2).sum(axis=1)), rtol=1e-15)


def test_diff_law_with_distinct_gains_term_by_term():
    """Each gain moves exactly its own term: a law with two gains swapped fails here."""
    robot = mmdyn.load("diff")
    ref = diff_paper_reference("lissajous", ArmGeometry.from_robot(robot))
    ctl = DiffLeaderFollower(robot, ref, DiffGains(KP, K))
    rng = np.random.default_rng(32)
    for _ in range(6):
        q, eta = robot.random_state(rng)
        t = float(rng.uniform(0, 10))
        r = ref(t)
        xi = robot.coordinates(q)
        ex, ey = r.q[0] - xi[0], r.q[1] - xi[1]
        eth = np.angle(np.exp(1j * (r.q[2] - xi[2])))
        c, s = np.cos(xi[2]), np.sin(xi[2])
        erx, ery = c * ex + s * ey, -s * ex + c * ey
        e_eta = r.eta - eta
        want = np.array([
            r.eta_dot[0] + 43.7 * e_eta[0] + 29.3 * erx,
            r.eta_dot[1] + 38.3 * e_eta[1] + 17.9 * r.eta[0] * (np.sin(eth) / eth) * ery + 123.7 * eth,
            r.eta_dot[2] + 51.1 * e_eta[2] + 311.3 * (r.q[3] - xi[3]),
            r.eta_dot[3] + 47.9 * e_eta[3] + 271.9 * (r.q[4] - xi[4]),
        ])  # fmt: skip
        np.testing.assert_allclose(ctl.acceleration(t, q, eta), want, rtol=1e-12, atol=1e-10)


def test_omni_closed_loop_matrix_and_lyapunov_with_distinct_gains():
    kp = np.array([2.1, 3.7, 1.3, 5.3, 0.9, 7.1])
    kd = np.array([2.9, 1.1, 3.3, 4.7, 2.3, 6.1])
    g = OmniGains(kp=kp, kd=kd)
    A = closed_loop_matrix(g)
    for i in range(6):  # row 6+i: ë_i = -k_p,i e_i - k_d,i ė_i, nothing else
        row = np.zeros(12)
        row[i], row[6 + i] = -kp[i], -kd[i]
        assert np.array_equal(A[6 + i], row)
        assert np.array_equal(A[i], np.eye(12)[6 + i])
    A2, P, Q = omni_lyapunov(g)
    np.testing.assert_allclose(A.T @ P + P @ A, -Q, atol=1e-12)
    z = np.random.default_rng(3).standard_normal((4, 12))
    np.testing.assert_allclose(lyapunov_values(P, z), [0.5 * zi @ P @ zi for zi in z], rtol=1e-14)
    # eigenvalues of each 2×2 block: the roots of s² + k_d s + k_p
    w = np.sort_complex(np.linalg.eigvals(A))
    roots = np.sort_complex(np.concatenate([np.roots([1.0, kd[i], kp[i]]) for i in range(6)]))
    np.testing.assert_allclose(w, roots, rtol=1e-10)


@pytest.mark.parametrize("field", ["kp", "k"])
def test_diff_gains_keep_their_order(field):
    g = DiffGains(KP, K)
    assert getattr(g, field).tolist() == {"kp": KP, "k": K}[field]
