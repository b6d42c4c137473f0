"""Analytic derivatives of the reduced dynamics and of one ZOH RK4 step, against central
finite differences on the configuration manifold.

Error measure (every Jacobian block separately): ``max|J - J_fd| / max(1, max|J_fd|)``,
tolerance 1e-6.  Finite differences: q along the tangent, ``pin.integrate(model, q,
k h e_j)`` for k = ±1, ±2, h = 1e-3, the fourth-order central stencil (a second-order one
needs h ~ 1e-5 and then loses ~1e-7 to round-off: TIAGo's light links reach |η̇| ~ 1e6
rad/s² at random states); η with 0.1 and τ with 1e-2, two-point — f is quadratic in η and
linear in τ, so a central difference is exact there up to round-off, which a larger step
shrinks.  For the step (nonlinear in τ through the stages) s uses 1e-5 and τ 1e-4.
"""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.dynamics import mass_matrix
from mmdyn.exceptions import DimensionError, InvalidStateError, MmdynError
from mmdyn.fast import FastZOHStep
from mmdyn.reduction import LinearCoupling, OmniDrive, ReducedDerivatives, ReducedDynamics, Reduction
from mmdyn.simulation import StateRate, TreeCoordinates, ZOHStep
from mmdyn.simulation.derivatives import StepDerivatives

TOL = 1e-6
EPS_Q, EPS_ETA, EPS_TAU = 1e-3, 1e-1, 1e-2
N_STATES = 100


def _rel(J, J_fd) -> float:
    return float(np.abs(J - J_fd).max() / max(1.0, np.abs(J_fd).max()))


def _fd_forward(robot, q, eta, tau, dynamics=None):
    """Central differences of robot.eta_dot (or ``dynamics.eta_dot``): (∂f/∂q tangent, ∂f/∂η, ∂f/∂τ)
    (see the module docstring for the steps).

    Through the compiled path without input checks (``robot.eta_dot`` minus its checks:
    tested equal elsewhere), to keep TIAGo's 100 states × 294 evaluations quick."""
    model = robot.model
    dyn = robot.dynamics if dynamics is None else dynamics
    f = dyn.eta_dot if dyn.fast is None else dyn.fast.eta_dot

    def col(fp, fm, h):
        return (fp - fm) / (2 * h)

    def dq(e):  # fourth-order central difference along the tangent direction e
        fq = [f(pin.integrate(model, q, k * EPS_Q * e), eta, tau) for k in (2, 1, -1, -2)]
        return (8.0 * (fq[1] - fq[2]) - (fq[0] - fq[3])) / (12.0 * EPS_Q)

    Jq = np.column_stack([dq(e) for e in np.eye(model.nv)])
    Je = np.column_stack(
        [col(f(q, eta + EPS_ETA * e, tau), f(q, eta - EPS_ETA * e, tau), EPS_ETA) for e in np.eye(robot.n_eta)]
    )
    Jt = np.column_stack(
        [col(f(q, eta, tau + EPS_TAU * e), f(q, eta, tau - EPS_TAU * e), EPS_TAU) for e in np.eye(robot.nu)]
    )
    return Jq, Je, Jt


def _worst(robot, deriv, n, seed):
    rng = np.random.default_rng(seed)
    worst = np.zeros(3)
    for _ in range(n):
        q, eta = robot.random_state(rng)
        tau = rng.uniform(-5, 5, robot.nu)
        d = deriv(q, eta, tau)
        for k, (J, J_fd) in enumerate(zip((d.dq, d.deta, d.dtau), _fd_forward(robot, q, eta, tau))):
            worst[k] = max(worst[k], _rel(J, J_fd))
    return worst


@pytest.fixture(scope="module")
def all_robots(robots):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return {**robots, "tiago_no_hand": mmdyn.load("tiago_no_hand")}


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body", "tiago", "tiago_no_hand"])
def test_forward_derivatives_equal_manifold_fd(all_robots, name):
    robot = all_robots[name]
    worst = _worst(robot, robot.eta_dot_derivatives, N_STATES, seed=1400 + len(name))
    assert worst.max() <= TOL, f"{name}: worst relative error (dq, deta, dtau) = {worst}"


def test_derivatives_shapes_value_and_generic_path(robots, rng):
    for name, robot in robots.items():
        q, eta = robot.random_state(rng)
        tau = rng.uniform(-5, 5, robot.nu)
        d = robot.eta_dot_derivatives(q, eta, tau)
        assert d.dq.shape == (robot.n_eta, robot.nv)
        assert d.deta.shape == (robot.n_eta, robot.n_eta)
        assert d.dtau.shape == (robot.n_eta, robot.nu)
        np.testing.assert_allclose(d.eta_dot, robot.eta_dot(q, eta, tau), rtol=0, atol=1e-12)
        # the numpy (non-compiled) reduced model, with S's derivatives from the velocity maps'
        # own methods (instead of the closed form for S = S₀ R_b(θ)), gives the same numbers
        generic = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True)
        g = ReducedDerivatives(generic, generic=True)(q, eta, tau)
        for a, b in zip((d.eta_dot, d.dq, d.deta, d.dtau), (g.eta_dot, g.dq, g.deta, g.dtau)):
            assert _rel(a, b) <= 1e-9, name


def test_dtau_is_Dinv_P_and_sdot_eta_term_matters(omni, rng):
    q, eta = omni.random_state(rng)
    tau = rng.uniform(-3, 3, omni.nu)
    d = omni.eta_dot_derivatives(q, eta, tau)
    t = omni.reduced(q, eta, coriolis_matrix=False)
    np.testing.assert_allclose(d.dtau, np.linalg.solve(t.D, t.P), rtol=1e-10, atol=1e-12)
    # the constraint force r = rnea - Bτ is not zero at the solution (only Sᵀr is), which is
    # why the (∂S/∂q)ᵀ r term is needed
    v = t.S @ eta
    a = t.S @ d.eta_dot + t.Sdot_eta
    r = pin.rnea(omni.model, omni.model.createData(), q, v, a) - omni.B @ tau
    assert np.abs(t.S.T @ r).max() < 1e-9 * max(1.0, np.abs(r).max())
    assert np.abs(r).max() > 1e-3


class _NoAnalytic(OmniDrive):
    """An omni base whose map does not provide analytic derivatives (finite-difference fallback)."""

    def dS_dq(self, q):
        return None

    def dSdot_eta(self, q, eta):
        return None


def test_finite_difference_fallback_for_maps_without_analytic_derivatives(omni, rng):
    base = copy.copy(omni.base_map)
    base.__class__ = _NoAnalytic
    maps = [base if m is omni.base_map else m for m in omni.reduction.maps]
    red = Reduction(omni.nv, maps, joint_order=omni.description.joint_order or omni.joint_names)
    assert red.names == omni.reduction.names
    fallback = ReducedDerivatives(ReducedDynamics(omni.model, red, omni.B), generic=True)
    for _ in range(10):
        q, eta = omni.random_state(rng)
        tau = rng.uniform(-3, 3, omni.nu)
        a, b = omni.eta_dot_derivatives(q, eta, tau), fallback(q, eta, tau)
        assert _rel(b.dq, a.dq) <= 1e-7
        assert _rel(b.deta, a.deta) <= 1e-7
        assert _rel(b.dtau, a.dtau) <= 1e-12


class _WavyCoupling(LinearCoupling):
    """A coupling whose gains depend on q (``G(q) = G₀ (1 + k sin q₁)``): S(q) and the
    constraint A(q) = [-G(q), I] both vary, so the constraint force r = Aᵀλ has a component
    along ∂S/∂q — the ``(∂S/∂q)ᵀ r`` term of the chain rule is not zero (for the built-in maps
    A is constant and ``A ∂S = -∂A S = 0`` makes it vanish).  No analytic ``dS_dq``: the
    finite-difference fallback supplies ∂S and ∂(Ṡη)."""

    k = 0.4
    constant = False

    def _gain(self, q):
        return 1.0 + self.k * np.sin(q[self.q_idx_independent[0]])

    def S(self, q):
        return np.vstack([np.eye(len(self.names)), self.G * self._gain(q)])

    def Sdot(self, q, eta):
        rate = self.k * np.cos(q[self.q_idx_independent[0]]) * eta[0]
        return np.vstack([np.zeros((len(self.names), len(self.names))), self.G * rate])

    def constraints(self, q):
        return np.hstack([-self.G * self._gain(q), np.eye(len(self.dependent))])


def test_chain_rule_through_q_dependent_constraints(omni):
    """Generic path (no S₀ R_b form) with a q-dependent coupling on the omni arm."""
    wavy = copy.copy(omni.coupling)
    wavy.__class__ = _WavyCoupling
    maps = [wavy if m is omni.coupling else m for m in omni.reduction.maps]
    red = Reduction(omni.nv, maps, joint_order=omni.description.joint_order or omni.joint_names)
    dyn = ReducedDynamics(omni.model, red, omni.B)
    assert dyn.fast is None
    deriv = ReducedDerivatives(dyn)
    rng = np.random.default_rng(31)
    worst, term = 0.0, 0.0
    for _ in range(20):
        q, eta = omni.random_state(rng)
        tau = rng.uniform(-3, 3, omni.nu)
        d = deriv(q, eta, tau)
        for J, J_fd in zip((d.dq, d.deta, d.dtau), _fd_forward(omni, q, eta, tau, dynamics=dyn)):
            worst = max(worst, _rel(J, J_fd))
        # the (∂S/∂q)ᵀ r term is large here: dropping it would fail the comparison above
        S = red.S(q)
        v, a = S @ eta, S @ d.eta_dot + red.Sdot_eta(q, eta)
        r = pin.rnea(omni.model, omni.model.createData(), q, v, a) - omni.B @ tau
        dS = deriv.S_derivatives(q, eta)[0]
        assert dS  # S depends on q₁
        Dinv_term = np.linalg.solve(
            S.T @ mass_matrix(omni.model, omni.model.createData(), q) @ S, np.column_stack([dS[j].T @ r for j in dS])
        )
        term = max(term, np.abs(Dinv_term).max() / max(1.0, np.abs(d.dq).max()))
    assert worst <= TOL, worst
    assert term > 1e3 * TOL, term


@pytest.mark.parametrize(
    "method, broken",
    [("dS_dq", lambda self, q: {}), ("dSdot_eta", lambda self, q, eta: ({}, np.zeros((len(self.v_idx), 3))))],
)
def test_negative_control_dropped_chain_rule_term_is_caught(omni, monkeypatch, method, broken):
    """Zero one analytic map derivative of the world-frame omni base: the FD check must fail
    (the map-based path; the closed form for S₀ R_b(θ) was broken by hand, see the report)."""
    monkeypatch.setattr(OmniDrive, method, broken)
    deriv = ReducedDerivatives(omni.dynamics, generic=True)
    worst = _worst(omni, deriv, 5, seed=7)
    assert worst.max() > 1e3 * TOL


def test_derivatives_bad_input(diff):
    q, eta, tau = diff.neutral(), diff.zero_velocity(), np.zeros(diff.nu)
    with pytest.raises(DimensionError, match="eta"):
        diff.eta_dot_derivatives(q, np.zeros(diff.n_eta + 1), tau)
    with pytest.raises(DimensionError, match="tau"):
        diff.eta_dot_derivatives(q, eta, np.zeros(diff.nu + 2))
    bad = q.copy()
    bad[2] = 2.0
    with pytest.raises(InvalidStateError, match="manifold"):
        diff.eta_dot_derivatives(bad, eta, tau)
    with pytest.raises(InvalidStateError, match="non-finite"):
        diff.eta_dot_derivatives(q, np.full(diff.n_eta, np.nan), tau)


# ---------------------------------------------------------------------------------- the step


def _fd_step(step, s, tau, eps_s=1e-5, eps_tau=1e-4):
    Js = np.column_stack([(step(s + eps_s * e, tau) - step(s - eps_s * e, tau)) / (2 * eps_s) for e in np.eye(s.size)])
    Jt = np.column_stack(
        [(step(s, tau + eps_tau * e) - step(s, tau - eps_tau * e)) / (2 * eps_tau) for e in np.eye(tau.size)]
    )
    return Js, Jt


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body"])
def test_step_derivatives_equal_fd_of_zoh_step(robots, name):
    robot = robots[name]
    step = ZOHStep(StateRate(robot), 0.005)
    deriv = StepDerivatives(step)
    coords = TreeCoordinates(robot)
    rng = np.random.default_rng(2026 + len(name))
    worst = np.zeros(2)
    for _ in range(20):
        q, eta = robot.random_state(rng)
        tau = rng.uniform(-5, 5, robot.nu)
        s = np.concatenate([coords.from_q(q), eta])
        J = deriv(s, tau)
        assert np.array_equal(J.s_next, step(s, tau))  # the step's own arithmetic
        Js, Jt = _fd_step(step, s, tau)
        worst = np.maximum(worst, [_rel(J.ds, Js), _rel(J.dtau, Jt)])
    assert worst.max() <= TOL, f"{name}: worst relative error (ds, dtau) = {worst}"


def test_step_rate_jacobian_includes_the_kinematics(omni, rng):
    """∂ẋ/∂θ of ẋ = W(θ) S(q) η is not zero: dropping it (or W) would fail the step test."""
    deriv = StepDerivatives(ZOHStep(StateRate(omni), 0.005))
    q, eta = omni.random_state(rng)
    s = np.concatenate([TreeCoordinates(omni).from_q(q), eta])
    tau = np.zeros(omni.nu)
    sdot, J, _ = deriv.rate_jacobians(s, tau)
    h = 1e-6
    e = np.zeros(s.size)
    e[2] = h
    col = (deriv.rate(s + e, tau) - deriv.rate(s - e, tau)) / (2 * h)
    assert np.abs(col[: omni.nv]).max() > 1e-3
    np.testing.assert_allclose(J[:, 2], col, rtol=0, atol=1e-6 * max(1.0, np.abs(col).max()))


def test_step_derivatives_of_the_fast_step_and_bad_plants(diff, rng):
    fast = FastZOHStep(diff, 0.005)
    ref = StepDerivatives(ZOHStep(StateRate(diff), 0.005))
    q, eta = diff.random_state(rng)
    s = np.concatenate([TreeCoordinates(diff).from_q(q), eta])
    tau = rng.uniform(-5, 5, diff.nu)
    a, b = StepDerivatives(fast)(s, tau), ref(s, tau)
    np.testing.assert_array_equal(a.ds, b.ds)
    np.testing.assert_allclose(a.s_next, fast(s, tau), rtol=0, atol=1e-12)

    class Printed:  # a plant with only eta_dot (e.g. a paper's printed model)
        def eta_dot(self, q, eta, tau):
            return diff.eta_dot(q, eta, tau)

    with pytest.raises(MmdynError, match="eta_dot_derivatives"):
        StepDerivatives(ZOHStep(StateRate(diff, plant=Printed()), 0.005))
    with pytest.raises(MmdynError, match="shape"):
        ref(s[:-1], tau)


@pytest.mark.parametrize("name", ["diff", "omni", "tiago"])
def test_dS_eta_dq_equals_manifold_fd(robots, name):
    """∂(S(q)η)/∂q of the step's kinematics, closed form and map-based, against FD."""
    robot = robots[name]
    rng = np.random.default_rng(77)
    closed, generic = ReducedDerivatives(robot.dynamics), ReducedDerivatives(robot.dynamics, generic=True)
    for _ in range(5):
        q, eta = robot.random_state(rng)
        h = 1e-6
        fd = np.column_stack(
            [
                (robot.S(robot.integrate(q, h * e)) @ eta - robot.S(robot.integrate(q, -h * e)) @ eta) / (2 * h)
                for e in np.eye(robot.nv)
            ]
        )
        a, b = closed.dS_eta_dq(q, eta), generic.dS_eta_dq(q, eta)
        assert _rel(a, fd) <= TOL and _rel(b, a) <= 1e-12
        assert (np.abs(a).max() > 0.1) == (name == "omni")  # only the world-frame omni S moves


def test_derivatives_benchmark_runs_and_formats():
    """The benchmark's plumbing (no timing is asserted)."""
    from mmdyn.perf.derivatives import TARGET_RATIO, bench_derivatives, format_derivatives_table

    rows = bench_derivatives(["diff"], states=3, repeat=1)
    assert rows[0]["robot"] == "diff" and rows[0]["nv"] == 7 and rows[0]["n_eta"] == 4
    for key in ("f_us", "df_us", "df_over_f", "cpu_df_over_f", "daba_over_aba", "dstep_over_step"):
        assert np.isfinite(rows[0][key]) and rows[0][key] > 0
    text = format_derivatives_table(rows)
    assert "diff" in text and f"{TARGET_RATIO:g}×" in text


def test_sparse_column_products_equal_dense(tiago):
    """The index-gather products used for large constant S (TIAGo's S and P = SᵀB)."""
    from mmdyn.reduction.derivatives import _SparseColumns

    rng = np.random.default_rng(5)
    S = tiago.reduction.S(tiago.neutral())
    for M in (S, S.T @ tiago.B, 3.0 * np.eye(5), rng.standard_normal((6, 4))):
        sp = _SparseColumns(M)
        X, Y = rng.standard_normal((M.shape[0], 7)), rng.standard_normal((7, M.shape[0]))
        np.testing.assert_allclose(sp.StX(X), M.T @ X, rtol=0, atol=1e-14)
        np.testing.assert_allclose(sp.XS(Y), Y @ M, rtol=0, atol=1e-14)
