"""The reduction layer: S, Ṡη, A, D̄, C̄, Ḡ, P, energy, and the wheel-inertia coupling H.

Tolerances: rounding-level identities 1e-10 relative; central finite differences
(step 1e-6) 1e-6 relative; RK4 energy drift (dt = 1 ms) 1e-8 of the kinetic energy.
"""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn

from .helpers import along, energy_drift, random_states, rel_err

ROBOTS = ["diff", "omni", "omni_body", "tiago"]


@pytest.fixture(params=ROBOTS)
def robot(request, robots):
    return robots[request.param]


def test_constraints_annihilate_S(robot):
    for q, _ in random_states(robot, 10, seed=1):
        A, S = robot.A(q), robot.S(q)
        assert np.abs(A @ S).max() < 1e-12
        # S spans exactly the admissible velocities: rank A + n_eta = nv
        assert np.linalg.matrix_rank(A) + robot.n_eta == robot.nv
        assert np.linalg.matrix_rank(S) == robot.n_eta


def test_diff_no_side_slip_is_eq_7(diff):
    # eq. (7), ẋ sin θ - ẏ cos θ = 0, for every admissible motion (world-frame rates)
    for q, eta in random_states(diff, 10, seed=2):
        v = diff.v(q, eta)
        c, s = q[2], q[3]
        xdot, ydot = c * v[0] - s * v[1], s * v[0] + c * v[1]
        assert abs(xdot * s - ydot * c) < 1e-12
        assert np.hypot(xdot, ydot) == pytest.approx(abs(eta[0]))


def test_diff_S_in_world_coordinates_is_eq_9(diff):
    for q, _ in random_states(diff, 5, seed=3):
        c, s = q[2], q[3]
        S = diff.S(q)
        rows = [0, 1, 2] + [diff.model.idx_vs[diff.model.getJointId(n)] for n in ("phi1_joint", "phi2_joint")]
        Sb = S[rows]
        Sw = Sb.copy()
        Sw[0], Sw[1] = c * Sb[0] - s * Sb[1], s * Sb[0] + c * Sb[1]
        paper = np.array([[c, 0, 0, 0], [s, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        np.testing.assert_allclose(Sw, paper, atol=1e-15)


def test_diff_P_is_ST_B_of_eqs_9_10(diff):
    R, L = 0.040, 0.1125
    for q, eta in random_states(diff, 3, seed=4):
        c, s = q[2], q[3]
        S9 = np.array([[c, 0, 0, 0], [s, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        B10 = np.array([[c / R, c / R, 0, 0], [s / R, s / R, 0, 0], [L / R, -L / R, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        np.testing.assert_allclose(diff.reduced(q, eta).P, S9.T @ B10, atol=1e-12)


def test_omni_P_is_the_input_map_of_eq_23(omni, omni_body):
    A_bar, R_bar = omni.base_map.A_bar, omni.base_map.R_bar
    P_body = np.block([[A_bar @ np.linalg.inv(R_bar), np.zeros((3, 3))], [np.zeros((3, 3)), np.eye(3)]])
    for q, eta in random_states(omni, 3, seed=5):
        np.testing.assert_allclose(omni_body.reduced(q, eta).P, P_body, atol=1e-12)
        c, s = q[2], q[3]
        Rw = np.eye(6)
        Rw[:2, :2] = [[c, -s], [s, c]]
        np.testing.assert_allclose(omni.reduced(q, eta).P, Rw @ P_body, atol=1e-12)


def test_Sdot_eta_matches_finite_differences(robot):
    eps = 1e-6
    for q, eta in random_states(robot, 5, seed=6):
        v = robot.v(q, eta)
        fd = (robot.S(along(robot, q, v, eps)) - robot.S(along(robot, q, v, -eps))) @ eta / (2 * eps)
        assert rel_err(robot.Sdot_eta(q, eta), fd) < 1e-6
        assert rel_err(robot.Sdot(q, eta) @ eta, robot.Sdot_eta(q, eta)) < 1e-14


def test_reduced_inertia_symmetric_positive_definite(robot):
    for q, eta in random_states(robot, 10, seed=7):
        D = robot.reduced(q, eta).D
        np.testing.assert_allclose(D, D.T, rtol=0, atol=1e-13)
        assert np.linalg.eigvalsh(D).min() > 1e-6


def test_reduced_coriolis_paths_agree(robot):
    # C̄η from one rnea pass equals the matrix C̄ = SᵀMṠ + SᵀCS times η
    for q, eta in random_states(robot, 5, seed=8):
        t = robot.reduced(q, eta)
        assert rel_err(t.C @ eta, t.Ceta) < 1e-10
        assert rel_err(t.G, t.S.T @ robot.full(q, robot.v(q, eta)).G) < 1e-12


def test_Dbar_dot_minus_2Cbar_is_skew(robot):
    eps = 1e-6
    for q, eta in random_states(robot, 4, seed=9):
        v = robot.v(q, eta)
        Dp = robot.reduced(along(robot, q, v, eps), eta).D
        Dm = robot.reduced(along(robot, q, v, -eps), eta).D
        N = (Dp - Dm) / (2 * eps) - 2 * robot.reduced(q, eta).C
        assert np.abs(N + N.T).max() / max(1.0, np.abs(N).max()) < 1e-6


def test_forward_and_inverse_dynamics_agree(robot):
    rng = np.random.default_rng(10)
    for q, eta in random_states(robot, 5, seed=10):
        tau = rng.standard_normal(robot.nu)
        etadot = robot.eta_dot(q, eta, tau)
        Q = robot.dynamics.generalized_force(q, eta, etadot)
        assert rel_err(Q, robot.reduced(q, eta).P @ tau) < 1e-9


@pytest.mark.parametrize("name,t_end", [("diff", 2.0), ("omni", 2.0), ("tiago", 0.5)])
def test_unforced_reduced_motion_conserves_energy(robots, name, t_end):
    robot = robots[name]
    q0, eta0 = random_states(robot, 1, seed=12, velocity_scale=0.5)[0]
    assert energy_drift(robot, q0, eta0, t_end, 1e-3) < 1e-8


def test_energy_check_can_fail(diff):
    # a visibly wrong model (Coriolis terms dropped) must break energy conservation
    q0, eta0 = random_states(diff, 1, seed=12)[0]

    class NoCoriolis:
        def __getattr__(self, name):
            return getattr(diff, name)

        def eta_dot(self, q, eta, tau):
            t = diff.reduced(q, eta, coriolis_matrix=False)
            return np.linalg.solve(t.D, t.P @ tau - t.G)

    assert energy_drift(NoCoriolis(), q0, eta0, 1.0, 1e-3) > 1e-4


# ------------------------------------------------------------------ wheel inertia: H
def _paper_H(J):
    """H = Ā R̄⁻¹ J̄ R̄⁻¹ Āᵀ with Ā of eq. (20), r̄ = 0.0625, L̄ = 0.28698 (Table I)."""
    s3, L, r = np.sqrt(3) / 2, 0.28698, 0.0625
    A = np.array([[-0.5, -0.5, 1.0], [s3, -s3, 0.0], [L, L, L]])
    Rinv = np.eye(3) / r
    return A @ Rinv @ (J * np.eye(3)) @ Rinv @ A.T


@pytest.mark.parametrize("frame", ["body", "world"])
def test_omni_base_block_contains_the_papers_H(frame):
    J_default = 7.8125e-4
    robots = {
        J: mmdyn.load("omni", base_velocity=frame, params={"wheels": {"spin_inertia": J}})
        for J in (0.0, J_default, 5 * J_default)
    }
    for q, eta in random_states(robots[0.0], 5, seed=13):
        D0 = robots[0.0].reduced(q, eta).D
        for J, robot in robots.items():
            diffD = robot.reduced(q, eta).D - D0
            expected = np.zeros((6, 6))
            expected[:3, :3] = _paper_H(J)  # rotation-invariant in xy: same in world coordinates
            np.testing.assert_allclose(diffD, expected, rtol=0, atol=1e-13)


def test_omni_with_zero_wheel_inertia_has_no_wheel_term():
    robot = mmdyn.load("omni", base_velocity="body", params={"wheels": {"spin_inertia": 0.0}})
    m = robot.model
    wheels = [m.idx_vs[m.getJointId(n)] for n in robot.wheel_joints]
    others = [i for i in range(m.nv) if i not in wheels]
    for q, eta in random_states(robot, 3, seed=14):
        M = robot.full(q, robot.v(q, eta)).M
        assert np.abs(M[wheels]).max() == 0.0
        S = robot.S(q)
        np.testing.assert_allclose(
            robot.reduced(q, eta).D, S[others].T @ M[np.ix_(others, others)] @ S[others], rtol=1e-12, atol=1e-15
        )


def test_diff_wheel_inertia_enters_through_S():
    # paper default: no wheel inertia.  A user-set J adds S_wᵀ J S_w = (J/R²) diag(2, 2L²).
    J, R, L = 3e-3, 0.040, 0.1125
    r0 = mmdyn.load("diff")
    rJ = mmdyn.load("diff", params={"wheels": {"spin_inertia": J}})
    expected = np.zeros((4, 4))
    expected[0, 0], expected[1, 1] = 2 * J / R**2, 2 * J * L**2 / R**2
    for q, eta in random_states(r0, 5, seed=15):
        np.testing.assert_allclose(rJ.reduced(q, eta).D - r0.reduced(q, eta).D, expected, rtol=0, atol=1e-12)


def test_tiago_reduced_model(tiago):
    assert tiago.base_kind == "differential"
    assert set(tiago.wheel_joints) == {"wheel_left_joint", "wheel_right_joint"}
    assert tiago.eta_names[:2] == ("v", "omega")
    units = dict(zip(tiago.eta_names, tiago.eta_units))
    assert units["torso_lift_joint"] == "m/s" and units["arm_1_joint"] == "rad/s"  # prismatic vs revolute
    assert tiago.n_eta == tiago.nv - 3  # 3 base + 2 wheel velocities -> (v, ω)
    q, eta = random_states(tiago, 1, seed=16)[0]
    red = tiago.reduced(q, eta)
    # forward motion with (v, ω) = (1, 0): both wheels spin at v / r
    S = tiago.S(q)
    m = tiago.model
    for n in tiago.wheel_joints:
        assert S[m.idx_vs[m.getJointId(n)], 0] == pytest.approx(1 / 0.0985)
    assert red.D.shape == (tiago.n_eta, tiago.n_eta)


# ------------------------------------------------------------------ compiled path
@pytest.mark.parametrize("name", ["diff", "omni", "omni_body", "tiago"])
def test_compiled_path_equals_the_generic_numpy_path(robots, name):
    """The kernels of mmdyn.fast reproduce the plain numpy projection (≤ 1e-12)."""
    from mmdyn.reduction import ReducedDynamics

    robot = robots[name]
    assert robot.dynamics.fast is not None
    generic = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True)
    rng = np.random.default_rng(30)
    for q, eta in random_states(robot, 5, seed=31):
        tau = rng.standard_normal(robot.nu)
        a, b = robot.dynamics.terms(q, eta), generic.terms(q, eta)
        for field in ("D", "C", "Ceta", "G", "P", "S", "Sdot_eta"):
            assert rel_err(getattr(a, field), getattr(b, field)) < 1e-12, field
        assert rel_err(robot.eta_dot(q, eta, tau), generic.eta_dot(q, eta, tau)) < 1e-12
