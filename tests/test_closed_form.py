"""Closed loops against expectations computed independently of mmdyn's model (issue 16).

The older closed-loop tests compare the plant with the controller's model; a bug shared by
both (they use the same reduction code) cancels there.  Here:

* **errors in closed form** — omni: with an exact model and continuous control the errors
  obey the linear (34), ë + K_d ė + K_p e = 0, so e(t) = [I 0] exp(A t) z(0); diff: the
  closed loop (19) is a kinematic ODE (ξ̇ = S(ξ) η of (9), η̇ = η̇_d + K_p e_η + u) written
  and integrated here, and the arm errors obey the linear (24)-(25) in closed form;
* **torques from Pinocchio's RNEA** — the torque the law must give for its acceleration a is
  τ = P⁻¹ Sᵀ rnea(q, Sη, S a + Ṡη), with Ṡη by a central difference of ``robot.S`` along the
  motion: a drift term flipped inside the reduction (shared by plant and controller, so the
  errors above cannot see it) changes the torques.

Gains are all distinct and non-round (the papers' equal gains hide swapped gains).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp

import mmdyn
from mmdyn.papers.diff import ArmGeometry, DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.papers.omni import OmniComputedTorque, OmniGains, omni_paper_reference
from mmdyn.simulation import simulate, simulate_continuous

OMNI_KP = np.array([2.1, 3.7, 1.3, 5.3, 0.9, 7.1])
OMNI_KD = np.array([2.9, 1.1, 3.3, 4.7, 2.3, 6.1])  # under- and over-damped coordinates
DIFF_KP = np.array([43.7, 38.3, 51.1, 47.9])
DIFF_K = np.array([29.3, 17.9, 123.7, 311.3, 271.9])


def _wrap(a):
    return np.pi - (np.pi - a) % (2 * np.pi)


def expected_torque(robot, q, eta, a):
    """τ with P τ = Sᵀ rnea(q, S η, S a + Ṡη): Pinocchio's inverse dynamics, Ṡη by differences."""
    model, data = robot.model, robot.model.createData()
    S = robot.S(q)
    v = S @ eta
    h = 1e-6
    Sp, Sm = robot.S(pin.integrate(model, q, h * v)), robot.S(pin.integrate(model, q, -h * v))
    sdot_eta = (Sp - Sm) @ eta / (2 * h)
    P = S.T @ robot.B
    return np.linalg.solve(P, S.T @ pin.rnea(model, data, q, v, S @ a + sdot_eta))


# ----------------------------------------------------------------------------- omni
def _omni_xi_rates(robot, q, eta):
    """ξ = [x, y, θ, q1, q2, q3] and ξ̇ (world-frame base rates), written here."""
    xi = np.array(robot.coordinates(q), dtype=float)
    xid = np.array(eta, dtype=float)
    if robot.base_map.frame == "body":
        c, s = np.cos(xi[2]), np.sin(xi[2])
        xid[0], xid[1] = c * eta[0] - s * eta[1], s * eta[0] + c * eta[1]
    return xi, xid


def _omni_errors(robot, ref, t, q, eta):
    r = ref(t)
    xi, xid = _omni_xi_rates(robot, q, eta)
    e = r.q - xi
    e[2] = _wrap(e[2])
    return e, r.qdot - xid


def _omni_setup(frame):
    robot = mmdyn.load("omni", base_velocity=frame)
    ref = omni_paper_reference(eta_frame=frame)
    ctl = OmniComputedTorque(robot, ref, gains=OmniGains(kp=OMNI_KP, kd=OMNI_KD))
    r0 = ref(0.0)
    off = np.array([0.05, -0.03, 0.1, 0.05, -0.04, 0.06])
    q0 = robot.configuration(*(r0.q[:3] + off[:3]), joints=r0.q[3:] + off[3:])
    eta0 = r0.eta + np.array([0.1, -0.2, 0.05, 0.1, -0.1, 0.2])
    return robot, ref, ctl, q0, eta0


def _closed_form_34(z0, t):
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.diag(OMNI_KP), -np.diag(OMNI_KD)]])
    return np.array([scipy.linalg.expm(A * tk) @ z0 for tk in t])


@pytest.mark.parametrize("frame", ["world", "body"])
def test_omni_errors_follow_34_in_closed_form(frame):
    robot, ref, ctl, q0, eta0 = _omni_setup(frame)
    t = np.linspace(0.0, 2.0, 9)
    res = simulate_continuous(robot, ctl, t_final=2.0, q0=q0, eta0=eta0, t_eval=t)
    z = np.array([np.concatenate(_omni_errors(robot, ref, tk, q, e)) for tk, q, e in zip(t, res.q, res.eta)])
    expect = _closed_form_34(z[0], t)
    assert np.abs(z[0]).max() > 0.05  # the run starts off the reference
    assert np.abs(expect[-1] - expect[0]).max() > 0.05  # and the errors really move
    assert np.abs(z - expect).max() < 1e-7, np.abs(z - expect).max()


@pytest.mark.parametrize("frame", ["world", "body"])
def test_omni_torques_are_pinocchios_inverse_dynamics(frame):
    robot, ref, ctl, q0, eta0 = _omni_setup(frame)
    rng = np.random.default_rng(8)
    for _ in range(4):
        q, eta = robot.random_state(rng)
        t = float(rng.uniform(0, 20))
        e, ed = _omni_errors(robot, ref, t, q, eta)
        a_xi = ref(t).qddot + OMNI_KP * e + OMNI_KD * ed
        a = a_xi.copy()
        if frame == "body":  # η_b = R(θ)ᵀ ξ̇_b: η̇_b = R(θ)ᵀ ξ̈_b + θ̇ dR(θ)ᵀ/dθ ξ̇_b
            xi, xid = _omni_xi_rates(robot, q, eta)
            c, s, w = np.cos(xi[2]), np.sin(xi[2]), xid[2]
            a[0] = c * a_xi[0] + s * a_xi[1] + w * (-s * xid[0] + c * xid[1])
            a[1] = -s * a_xi[0] + c * a_xi[1] - w * (c * xid[0] + s * xid[1])
        want = expected_torque(robot, q, eta, a)
        got = ctl(t, q, eta)
        assert np.abs(got - want).max() < 1e-7 * max(1.0, np.abs(want).max()), (got, want)


def test_omni_zoh_follows_34_to_first_order_in_dt():
    """The zero-order hold: errors within 2e-3 of (34) at dt = 1 ms (measured 1.0e-3), and the
    deviation halves with dt (ratio 1.8-2.2; measured 1.98): the hold is O(dt)."""
    robot, ref, ctl, q0, eta0 = _omni_setup("world")
    devs = []
    for dt in (2e-3, 1e-3):
        n = int(round(1.0 / dt))
        res = simulate(robot, ctl, t_final=1.0, dt=dt, q0=q0, eta0=eta0)
        idx = np.arange(0, n + 1, n // 8)
        t = res.t[idx]
        z = np.array([np.concatenate(_omni_errors(robot, ref, tk, res.q[k], res.eta[k])) for tk, k in zip(t, idx)])
        devs.append(np.abs(z - _closed_form_34(z[0], t)).max())
    assert devs[1] < 2e-3, devs
    assert 1.8 < devs[0] / devs[1] < 2.2, devs


# ----------------------------------------------------------------------------- diff
def _diff_setup():
    robot = mmdyn.load("diff")
    ref = diff_paper_reference("circle", ArmGeometry.from_robot(robot))
    ctl = DiffLeaderFollower(robot, ref, DiffGains(DIFF_KP, DIFF_K))
    r0 = ref(0.0)
    q0 = robot.configuration(r0.q[0] + 0.04, r0.q[1] - 0.05, r0.q[2] + 0.08, joints=r0.q[3:] + [0.05, -0.07])
    eta0 = r0.eta + np.array([0.1, -0.1, 0.2, -0.15])
    return robot, ref, ctl, q0, eta0


def _diff_law(ref, t, xi, eta):
    """(12)-(18) written here: a = η̇_d + K_p (η_d - η) + (u1, u2, k4 e_φ1, k5 e_φ2)."""
    r = ref(t)
    ex, ey, eth = r.q[0] - xi[0], r.q[1] - xi[1], _wrap(r.q[2] - xi[2])
    c, s = np.cos(xi[2]), np.sin(xi[2])
    erx, ery = c * ex + s * ey, -s * ex + c * ey
    sinc = np.sin(eth) / eth if eth != 0 else 1.0
    u = np.array([
        DIFF_K[0] * erx,
        DIFF_K[1] * r.eta[0] * sinc * ery + DIFF_K[2] * eth,
        DIFF_K[3] * (r.q[3] - xi[3]),
        DIFF_K[4] * (r.q[4] - xi[4]),
    ])  # fmt: skip
    return r.eta_dot + DIFF_KP * (r.eta - eta) + u


def _diff_closed_loop_19(ref, xi0, eta0, t):
    """The closed loop (19) with the kinematics (9), integrated here (no dynamics at all)."""

    def f(tk, s):
        xi, eta = s[:5], s[5:]
        xidot = np.array([eta[0] * np.cos(xi[2]), eta[0] * np.sin(xi[2]), eta[1], eta[2], eta[3]])
        return np.concatenate([xidot, _diff_law(ref, tk, xi, eta)])

    sol = solve_ivp(f, (t[0], t[-1]), np.concatenate([xi0, eta0]), t_eval=t, method="DOP853", rtol=1e-11, atol=1e-12)
    return sol.y.T


def test_diff_run_follows_the_closed_loop_19_and_arm_errors_24_25():
    robot, ref, ctl, q0, eta0 = _diff_setup()
    t = np.linspace(0.0, 0.6, 7)
    res = simulate_continuous(robot, ctl, t_final=0.6, q0=q0, eta0=eta0, t_eval=t)
    xi = np.array([robot.coordinates(q) for q in res.q])
    expect = _diff_closed_loop_19(ref, xi[0], res.eta[0], t)
    xi_e, eta_e = expect[:, :5], expect[:, 5:]
    xi_e[:, 2] = xi[:, 2] + _wrap(xi_e[:, 2] - xi[:, 2])
    assert np.abs(xi - xi_e).max() < 1e-7 and np.abs(res.eta - eta_e).max() < 1e-6
    # the arm: ë_φ + k_p,i ė_φ + k_i e_φ = 0, (24)-(25), in closed form
    for j, (kp, k) in enumerate([(DIFF_KP[2], DIFF_K[3]), (DIFF_KP[3], DIFF_K[4])]):
        A = np.array([[0.0, 1.0], [-k, -kp]])
        r = ref(t)
        e = np.stack([r.q[:, 3 + j] - xi[:, 3 + j], r.eta[:, 2 + j] - res.eta[:, 2 + j]], axis=1)
        closed = np.array([scipy.linalg.expm(A * tk) @ e[0] for tk in t])
        assert abs(e[0, 0]) > 0.04 and np.abs(e - closed).max() < 1e-6


def test_diff_torques_are_pinocchios_inverse_dynamics():
    robot, ref, ctl, _, _ = _diff_setup()
    rng = np.random.default_rng(9)
    for _ in range(4):
        q, eta = robot.random_state(rng)
        t = float(rng.uniform(0, 10))
        a = _diff_law(ref, t, robot.coordinates(q), eta)
        want = expected_torque(robot, q, eta, a)
        got = ctl(t, q, eta)
        assert np.abs(got - want).max() < 1e-7 * max(1.0, np.abs(want).max()), (got, want)
        np.testing.assert_allclose(ctl.acceleration(t, q, eta), a, rtol=1e-12, atol=1e-10)


def test_diff_compiled_run_torques_are_inverse_dynamics():
    """The compiled closed loop's recorded torques, at a few steps, against RNEA."""
    robot, ref, ctl, q0, eta0 = _diff_setup()
    res = simulate(robot, ctl, t_final=0.05, dt=1e-3, q0=q0, eta0=eta0)
    assert res.meta.get("loop") == "compiled"
    for k in (0, 17, 50):
        q, eta = res.q[k], res.eta[k]
        want = expected_torque(robot, q, eta, _diff_law(ref, res.t[k], robot.coordinates(q), eta))
        assert np.abs(res.tau[k] - want).max() < 1e-7 * np.abs(want).max()


def test_omni_compiled_run_torques_are_inverse_dynamics():
    robot, ref, ctl, q0, eta0 = _omni_setup("world")
    res = simulate(robot, ctl, t_final=0.05, dt=1e-3, q0=q0, eta0=eta0)
    assert res.meta.get("loop") == "compiled"
    for k in (0, 23, 50):
        q, eta, t = res.q[k], res.eta[k], res.t[k]
        e, ed = _omni_errors(robot, ref, t, q, eta)
        want = expected_torque(robot, q, eta, ref(t).qddot + OMNI_KP * e + OMNI_KD * ed)
        assert np.abs(res.tau[k] - want).max() < 1e-7 * max(1.0, np.abs(want).max())


def test_computed_torque_on_a_numpy_model_is_inverse_dynamics():
    """computed_torque on a model without the compiled form (the diff paper's printed model,
    which agrees with Pinocchio): the same torque as Pinocchio's RNEA, gravity included."""
    from mmdyn.control import computed_torque
    from mmdyn.papers.diff import PaperDiffModel

    robot = mmdyn.load("diff")
    paper = PaperDiffModel(robot)
    rng = np.random.default_rng(10)
    for _ in range(4):
        q, eta = robot.random_state(rng)
        a = rng.standard_normal(robot.n_eta)
        want = expected_torque(robot, q, eta, a)
        got = computed_torque(paper, q, eta, a)
        assert np.abs(got - want).max() < 1e-7 * max(1.0, np.abs(want).max()), (got, want)
