"""Branches of ``mmdyn.reduction``, ``mmdyn.control`` and ``mmdyn.simulation`` the rest of the
suite leaves untaken (issue 28): the refusals (each message must name the problem and the fix),
the degenerate cases (a constant velocity map, a rank-deficient input map, a failed RK4 stage)
and the small conveniences, each checked against a value: an identity, numpy's own solve, the
plain numpy path or the exact error text."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.control import Controller, SteeredTracking, SwerveTracking, check_gains, computed_torque
from mmdyn.control.generic import _HarmonicArm
from mmdyn.control.steered import (
    SteeredGeometry,
    steered_geometry,
    steered_reference,
    swerve_geometry,
    swerve_reference,
)
from mmdyn.exceptions import (
    BaseDetectionError,
    DimensionError,
    GainError,
    InvalidArgumentError,
    MmdynError,
    RobotMismatchError,
    SimulationDivergedError,
    SimulationSetupError,
    UnsupportedOperationError,
)
from mmdyn.reduction.derivatives import _spd_solve
from mmdyn.reduction.maps import JointIdentity, LinearCoupling, Reduction
from mmdyn.reduction.passive import _check_parameter, suspension_springs
from mmdyn.reduction.reduced import ReducedDynamics
from mmdyn.reduction.wheels import OmniDrive, SwedishDrive, mecanum_roller_angles
from mmdyn.simulation import TreeCoordinates, simulate, simulate_continuous
from mmdyn.simulation.derivatives import StepDerivatives
from mmdyn.simulation.failure import step_failure
from mmdyn.simulation.monitor import DivergenceMonitor
from mmdyn.simulation.result import SimulationResult
from mmdyn.simulation.step import StateRate, ZOHStep

DATA = Path(__file__).parent / "data"


def _zero(robot):
    return lambda t, q, eta: np.zeros(robot.nu)


# ================================================================ reduction
def test_body_frame_omni_map_is_constant_and_its_derivatives_vanish(omni_body):
    """η_b = [v_x, v_y, ω]: S_b = I, so S(q) does not depend on θ, and Ṡ, ∂S/∂q, ∂(Ṡη) are zero."""
    bm = omni_body.base_map
    assert bm.frame == "body" and bm.constant
    rng = np.random.default_rng(7)
    q1, e1 = omni_body.random_state(rng)
    q2, _ = omni_body.random_state(rng)
    np.testing.assert_array_equal(bm.base_S(q1), np.eye(3))
    np.testing.assert_array_equal(bm.S(q1), bm.S(q2))
    eta_b = e1[:3]
    np.testing.assert_array_equal(bm.Sdot(q1, eta_b), np.zeros((len(bm.v_idx), 3)))
    assert bm.dS_dq(q1) == {}
    dq, deta = bm.dSdot_eta(q1, eta_b)
    assert dq == {} and deta.shape == (len(bm.v_idx), 3) and not deta.any()


def test_omni_and_swedish_drive_refusals_and_the_per_wheel_angle_list(omni):
    wheels = omni.base_map.wheels
    with pytest.raises(InvalidArgumentError, match=r"frame must be 'world' or 'body', got 'map'"):
        OmniDrive(wheels, frame="map")
    names = [w.joint for w in wheels]
    with pytest.raises(BaseDetectionError, match=r"no roller angle for wheel\(s\) \['wheel3_joint'\]"):
        SwedishDrive(wheels, {names[0]: 90.0, names[1]: 90.0})
    with pytest.raises(BaseDetectionError, match=r"2 roller angles for 3 wheels"):
        SwedishDrive(wheels, [90.0, 90.0])
    with pytest.raises(BaseDetectionError, match=r"mecanum arrangement must be 'X' or 'O', got 'H'"):
        mecanum_roller_angles(wheels, "H")
    # γ = 90° per wheel, given as a list: exactly the omniwheel map
    q = omni.random_state(np.random.default_rng(3))[0]
    sw = SwedishDrive(wheels, [90.0, 90.0, 90.0], base_v_idx=omni.base_map.v_idx[:3])
    assert sw.roller_angles_deg == (90.0, 90.0, 90.0)
    np.testing.assert_allclose(sw.S(q), omni.base_map.S(q), atol=1e-12)


def test_velocity_map_constructors_refuse_inconsistent_sizes(diff):
    with pytest.raises(DimensionError, match="names, v_idx and units must have the same length"):
        JointIdentity(["a", "b"], [3], ["rad/s", "rad/s"])
    with pytest.raises(DimensionError, match=r"gains must have shape \(1, 2\), got \(2, 2\)"):
        LinearCoupling(["a", "b"], ["c"], np.eye(2), [3, 4], [5])
    cp = LinearCoupling(["a"], ["c"], [[2.0]], [3], [4], offsets=[0.5])
    np.testing.assert_array_equal(cp.constraints(None) @ cp.S(None), [[0.0]])  # A S = 0
    with pytest.raises(MmdynError, match="close needs the joints' configuration indices"):
        cp.close(np.zeros(6))
    cp = LinearCoupling(["a"], ["c"], [[2.0]], [3], [4], offsets=[0.5], q_idx_independent=[1], q_idx_dependent=[2])
    np.testing.assert_array_equal(cp.close(np.array([0.0, 0.25, 9.0])), [0.0, 0.25, 1.0])
    with pytest.raises(MmdynError, match=r"undriven indices \[1, 2\], driven twice \[0\]"):
        Reduction(3, [JointIdentity(["a", "b"], [0, 0], ["rad/s", "rad/s"])])


def test_reduced_dynamics_refuses_an_input_map_of_the_wrong_height(diff):
    with pytest.raises(MmdynError, match=rf"B must have {diff.nv} rows \(model.nv\), got \(3, 4\)"):
        ReducedDynamics(diff.model, diff.reduction, np.zeros((3, 4)))


def test_spd_solve_falls_back_to_the_inverse_for_an_indefinite_matrix():
    """LAPACK's Cholesky refuses an indefinite D (info > 0): the inverse still solves D x = b."""
    D = np.array([[1.0, 2.0], [2.0, 1.0]])
    rhs = np.array([[1.0], [3.0]])
    np.testing.assert_allclose(_spd_solve(D, rhs), np.linalg.solve(D, rhs), rtol=1e-14)


def test_suspension_parameters_and_joints_are_checked(diff):
    with pytest.raises(MmdynError, match=r"suspension_stiffness='stiff' for suspension joint 'j': give a number"):
        _check_parameter("stiff", "j", "suspension_stiffness")
    assert _check_parameter({"j": 2.5}, "j", "suspension_damping") == 2.5
    with pytest.raises(MmdynError, match=r"passive suspension joint 'no_such_joint' is not a joint of the model"):
        suspension_springs(diff.model, {"no_such_joint": 0.0})


# ================================================================ control
class _Constant(Controller):
    """τ_cmd = a list of ones (not an array: ``control`` must convert it)."""

    def command(self, t, q, eta):
        return [1.0] * self.nu


def test_controller_base_saturation_defaults_and_refusals(diff):
    q, eta = diff.neutral(), np.zeros(diff.n_eta)
    c = _Constant(diff, limits=0.25)
    tau, cmd = c.control(0.0, q, eta)
    assert cmd.dtype == np.float64
    np.testing.assert_array_equal(cmd, np.ones(diff.nu))
    np.testing.assert_array_equal(tau, np.full(diff.nu, 0.25))
    np.testing.assert_array_equal(c.saturate(np.full(diff.nu, -3.0)), np.full(diff.nu, -0.25))
    free = _Constant(diff)
    t3 = np.full(diff.nu, 3.0)
    assert free.saturate(t3) is t3
    assert c.errors(0.0, q, eta) == {}
    free.prepare(np.linspace(0.0, 1.0, 11))  # no reference: nothing tabulated
    assert free.compiled() is None and free.ref_index(0.5) is None
    with pytest.raises(UnsupportedOperationError, match="_Constant has no compiled acceleration law"):
        c.acceleration(0.0, q, eta)
    with pytest.raises(UnsupportedOperationError, match="_Constant has no plain reference law"):
        c.reference_acceleration(0.0, q, eta)
    with pytest.raises(GainError, match=r"torque limits must be > 0 \(N·m\), got \[1.0, 0.0, 1.0, 1.0\]"):
        _Constant(diff, limits=[1.0, 0.0, 1.0, 1.0])


def test_check_gains_without_a_size():
    np.testing.assert_array_equal(check_gains([1.0, 2.0], None, "k"), [1.0, 2.0])
    with pytest.raises(GainError, match=r"k: every gain must be finite and > 0 .* entries \[1\] are \[-1.0\]"):
        check_gains([1.0, -1.0], None, "k")


def _model(D, h, P):
    terms = SimpleNamespace(D=np.asarray(D, float), h=np.asarray(h, float), P=np.asarray(P, float))
    return SimpleNamespace(reduced=lambda q, eta, coriolis_matrix=False: terms)


def test_computed_torque_on_a_singular_square_input_map_is_refused():
    m = _model(np.eye(2), [0.0, 1.0], [[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(MmdynError, match=r"full row rank 2 .* P \(2, 2\) has rank 1: the robot is under-actuated"):
        computed_torque(m, None, None, np.zeros(2))


def test_computed_torque_with_a_passive_row_and_a_deficient_actuated_block_is_refused():
    m = _model(np.eye(3), [0.0, 0.0, 1.0], [[1.0, 1.0], [2.0, 2.0], [0.0, 0.0]])
    with pytest.raises(MmdynError, match=r"the 2 actuated reduced velocities .* rank 1 \(besides the 1 unactuated"):
        computed_torque(m, None, None, np.zeros(3))


def test_computed_torque_with_a_passive_row_solves_the_actuated_rows():
    """The unactuated η follows its own dynamics: a_u = -D_uu⁻¹ (h_u + D_ua a_a)."""
    D = np.array([[2.0, 0.0, 0.5], [0.0, 3.0, 0.0], [0.5, 0.0, 1.0]])
    h = np.array([0.1, -0.2, 0.3])
    P = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    a = np.array([1.0, -1.0, 99.0])
    tau = computed_torque(_model(D, h, P), None, None, a)
    a_u = -(h[2] + D[2, :2] @ a[:2]) / D[2, 2]
    full = D @ np.array([a[0], a[1], a_u]) + h
    np.testing.assert_allclose(P[:2] @ tau, full[:2], rtol=1e-13)


def test_arm_references_need_one_harmonic_per_joint():
    with pytest.raises(MmdynError, match=r"need one Harmonic per independent joint \(2\), got 0"):
        _HarmonicArm([], 2)


def test_steered_geometry_wheel_values_and_the_zero_velocity_refusal(diff):
    g = SteeredGeometry(L=0.5, b=0.0, d0=[1.0, 0.0], sigma=1.0)
    # pure forward speed 1 m/s: the wheel points ahead (β = 0) and rolls at 1 m/s
    u, beta, u_dot, beta_dot = g.wheel(1.0, 0.0, 0.0, 0.0)
    assert (float(u), float(beta), float(u_dot), float(beta_dot)) == (1.0, 0.0, 0.0, 0.0)
    # turning: β = atan(L ω / v), |g| = u
    u, beta, _, _ = g.wheel(1.0, 1.0, 0.0, 0.0)
    assert math.isclose(float(beta), math.atan(0.5), rel_tol=1e-14)
    assert math.isclose(float(u), math.hypot(1.0, 0.5), rel_tol=1e-14)
    with pytest.raises(MmdynError, match="steered wheel's commanded velocity is zero, its steering angle undefined"):
        g.wheel(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(MmdynError, match=r"the swerve law needs a \(1,2\) 'swerve' base; diff has a"):
        swerve_geometry(diff)


@pytest.fixture(scope="module")
def tricycle():
    return mmdyn.load(DATA / "tricycle_arm.urdf", base="steered")


@pytest.fixture(scope="module")
def swerve():
    return mmdyn.load(DATA / "swerve3.urdf", base="swerve")


def _arm(robot):
    from mmdyn.apps.track.track import arm_references

    return arm_references(robot)


def test_steered_tracking_errors_are_the_body_frame_pose_error(tricycle):
    from mmdyn.apps.track.track import base_path

    ref = steered_reference(base_path("lemniscate"), _arm(tricycle), steered_geometry(tricycle))
    law = SteeredTracking(tricycle, ref)
    t = 1.3
    r = ref(t)
    q = tricycle.configuration(*r.q[:3], r.q[3:])
    e = law.errors(t, q, np.zeros(tricycle.n_eta))
    np.testing.assert_allclose(e["e_r"], 0.0, atol=1e-12)
    np.testing.assert_allclose(e["e_phi"], 0.0, atol=1e-12)
    # the base 0.1 m behind in x (world): e = R(θ)ᵀ [0.1, 0] in the body frame, arm 0.02 rad low
    q2 = tricycle.configuration(r.q[0] - 0.1, r.q[1], r.q[2], r.q[3:] - 0.02)
    e = law.errors(t, q2, np.zeros(tricycle.n_eta))
    c, s = math.cos(r.q[2]), math.sin(r.q[2])
    np.testing.assert_allclose(e["e_r"], [0.1 * c, -0.1 * s, 0.0], atol=1e-12)
    np.testing.assert_allclose(e["e_phi"], 0.02, atol=1e-12)


def test_swerve_tracking_errors_are_the_world_frame_pose_error(swerve):
    from mmdyn.apps.track.track import base_path

    ref = swerve_reference(base_path("lissajous"), _arm(swerve), swerve_geometry(swerve))
    law = SwerveTracking(swerve, ref)
    t = 0.7
    r = ref(t)
    q = swerve.configuration(r.q[0] + 0.05, r.q[1] - 0.03, r.q[2] + 2 * math.pi - 0.01, r.q[3:])
    e = law.errors(t, q, np.zeros(swerve.n_eta))
    np.testing.assert_allclose(e["e_r"], [-0.05, 0.03, 0.01], atol=1e-12)  # θ error wrapped
    np.testing.assert_allclose(e["e_phi"], 0.0, atol=1e-12)


# ================================================================ simulation
def test_tree_coordinates_refuse_a_multi_dof_joint():
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "root_joint")
    model.addJoint(j1, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(
        RobotMismatchError, match=r"joint 'ball' has 3 DOF; .*\(a spherical joint as three revolute ones\)"
    ):
        TreeCoordinates(SimpleNamespace(model=model))


def test_step_helpers_split_and_refuse(diff):
    rate = StateRate(diff)
    s = np.arange(rate.nx + rate.n_eta, dtype=float)
    x, eta = rate.split(s)
    np.testing.assert_array_equal(np.concatenate([x, eta]), s)
    assert x.shape == (diff.nv,) and eta.shape == (diff.n_eta,)
    with pytest.raises(InvalidArgumentError, match=r"the step dt must be a positive number of seconds, got 0.0"):
        ZOHStep(rate, 0.0)
    with pytest.raises(InvalidArgumentError, match=r"StepDerivatives needs a ZOHStep .* got object"):
        StepDerivatives(object())


def test_monitor_without_couplings_or_closures(diff):
    coords = TreeCoordinates(diff)
    mon = DivergenceMonitor(diff, coords)
    s = np.concatenate([coords.from_q(diff.neutral()), np.full(diff.n_eta, 0.5)])
    assert mon.coupling_drift(s[: coords.nx]) == 0.0
    assert mon.closure_gap(diff.neutral()) == (0.0, "")
    assert not mon.has_closures
    mon.check_after(0.1, 1, s, problem=1)  # the detailed checks find nothing wrong: no error
    s[coords.nx + 1] = 2e3
    with pytest.raises(SimulationDivergedError, match=r"t = 0.1 s \(step 1\): reduced velocity .* exceeds the bound"):
        mon.check_after(0.1, 1, s, problem=1)


def test_result_save_appends_npz_and_round_trips(diff, tmp_path):
    res = simulate(diff, _zero(diff), t_final=0.02, dt=0.01, q0=diff.neutral(), closed_loop=False)
    path = res.save(tmp_path / "run.txt")
    assert path == tmp_path / "run.npz" and path.exists() and not (tmp_path / "run.json").exists()
    back = SimulationResult.load(path)
    np.testing.assert_array_equal(back.x, res.x)
    np.testing.assert_array_equal(back.tau, res.tau)


# ---------------------------------------------------------------- step_failure
class _Plant:
    """``terms`` scripted per call: call k uses ``script[min(k, len-1)]`` = (D, Cη) or an exception."""

    def __init__(self, n, script):
        self.n, self.script, self.calls = n, script, 0

    def terms(self, q, eta, coriolis_matrix=False):
        item = self.script[min(self.calls, len(self.script) - 1)]
        self.calls += 1
        if isinstance(item, Exception):
            raise item
        D, ceta = item
        return SimpleNamespace(D=D, P=np.eye(self.n), Ceta=ceta)


@pytest.fixture
def fail_setup(diff):
    coords = TreeCoordinates(diff)
    s = np.concatenate([coords.from_q(diff.neutral()), np.zeros(diff.n_eta)])
    return diff, coords, s, diff.n_eta


def _fail(setup, plant, dt=0.01, tau=None, s=None):
    robot, coords, s0, n = setup
    tau = np.zeros(robot.nu) if tau is None else tau
    return step_failure(robot, plant, coords, s0 if s is None else s, tau, dt, 0.5, 50)


def test_step_failure_finds_nothing_to_blame(fail_setup):
    robot, _, s, n = fail_setup
    good = (np.eye(n), np.zeros(n))
    assert _fail(fail_setup, _Plant(n, [good])) is None  # all four stages fine
    assert _fail(fail_setup, object()) is None  # no terms(): nothing to re-run
    bad = s.copy()
    bad[0] = np.nan
    assert _fail(fail_setup, _Plant(n, [good]), s=bad) is None  # a non-finite start state
    assert _fail(fail_setup, _Plant(n, [RuntimeError("boom")])) is None  # the diagnosis itself fails
    assert _fail(fail_setup, _Plant(n, [(np.full((n, n), np.nan), np.zeros(n))])) is None  # D̄ NaN at the start
    assert _fail(fail_setup, None) is None  # the robot itself, at rest


def test_step_failure_a_stage_state_overflows_from_the_velocity_terms(fail_setup):
    """η̇ = -Cη = 1e308 is finite, the stage state s + dt/2·η̇ (dt = 4) is not: stage 2."""
    _, _, _, n = fail_setup
    err = _fail(fail_setup, _Plant(n, [(np.eye(n), np.full(n, -1e308))]), dt=4.0)
    assert (err.what, err.t, err.step) == ("velocity overflow", 0.5, 50)
    assert "RK4 stage 2 of this step leaves the floating-point range" in str(err)
    assert "use a smaller step dt or lower the gains" in str(err)


def test_step_failure_a_stage_whose_terms_raise_is_the_torque(fail_setup):
    robot, _, _, n = fail_setup
    plant = _Plant(n, [(np.eye(n), np.zeros(n)), FloatingPointError("overflow")])
    tau = np.full(robot.nu, 5.0)
    err = _fail(fail_setup, plant, tau=tau)
    assert err.what == "torque overflow" and err.value == 5.0
    assert "RK4 stage 2" in str(err) and "saturate the controller (limits=...)" in str(err)


def test_step_failure_a_singular_stage_inertia_is_named(fail_setup):
    robot, _, _, n = fail_setup
    D1 = np.diag([1.0, 1.0, 0.0, 1.0])
    err = _fail(fail_setup, _Plant(n, [(np.eye(n), np.zeros(n)), (D1, np.zeros(n))]))
    assert err.what == "singular D̄" and err.value == 0.0
    assert f"at the RK4 stage 2 state (t + 0.005 s) (smallest eigenvalue 0, along the reduced velocity " \
        f"{robot.eta_names[2]})" in str(err)  # fmt: skip


def test_step_failure_a_non_finite_stage_inertia_and_a_last_stage_overflow(fail_setup):
    _, _, _, n = fail_setup
    good = (np.eye(n), np.zeros(n))
    err = _fail(fail_setup, _Plant(n, [good, (np.full((n, n), np.inf), np.zeros(n))]), tau=np.ones(n))
    assert err.what == "torque overflow" and "RK4 stage 2" in str(err)
    err = _fail(fail_setup, _Plant(n, [good, good, good, (np.eye(n), np.full(n, -np.inf))]), tau=np.ones(n))
    assert err.what == "torque overflow" and "RK4 stage 4" in str(err)


# ---------------------------------------------------------------- the runners
def test_a_step_error_the_diagnosis_cannot_explain_is_reported_with_time_and_step(diff):
    def step(s, tau):
        raise MmdynError("the step refuses")

    with pytest.raises(SimulationDivergedError, match=r"simulation failed at t = 0 s \(step 0\): the step refuses"):
        simulate(diff, _zero(diff), t_final=0.02, dt=0.01, q0=diff.neutral(), step=step)

    def diverged(s, tau):
        raise SimulationDivergedError("already named", t=0.0, step=0, what="x")

    with pytest.raises(SimulationDivergedError, match=r"^already named$"):
        simulate(diff, _zero(diff), t_final=0.02, dt=0.01, q0=diff.neutral(), step=diverged)


class _RatePlant:
    def __init__(self, f):
        self.eta_dot = f


def test_simulate_continuous_refusals_and_plant_failures(diff):
    q0 = diff.neutral()
    with pytest.raises(SimulationSetupError, match=r"max_step must be a positive number of seconds \(or inf\), got 0"):
        simulate_continuous(diff, _zero(diff), t_final=0.1, q0=q0, max_step=0)

    def dim(q, eta, tau):
        raise DimensionError("tau has the wrong size")

    with pytest.raises(DimensionError, match="^tau has the wrong size$"):
        simulate_continuous(diff, _zero(diff), t_final=0.1, q0=q0, plant=_RatePlant(dim))

    def mm(q, eta, tau):
        raise MmdynError("D̄ not positive definite")

    with pytest.raises(SimulationDivergedError, match=r"diverged at t = 0 s: D̄ not positive definite") as e:
        simulate_continuous(diff, _zero(diff), t_final=0.1, q0=q0, plant=_RatePlant(mm))
    assert e.value.what == "MmdynError"

    with pytest.raises(SimulationDivergedError, match=r"non-finite state"), np.errstate(all="ignore"):
        simulate_continuous(diff, _zero(diff), t_final=0.1, q0=q0, plant=_RatePlant(lambda q, eta, tau: eta + np.inf))


def test_simulate_continuous_reports_an_integrator_that_gives_up(diff):
    """η̇ = η² from η = 1 blows up at t = 1: the adaptive steps shrink until DOP853 stops."""
    with pytest.raises(SimulationDivergedError, match=r"\(DOP853\) stopped at t = 1 s of 2 s: Required step size") as e:
        simulate_continuous(diff, _zero(diff), t_final=2.0, q0=diff.neutral(), eta0=np.ones(diff.n_eta) * [1, 0, 0, 0],
                            plant=_RatePlant(lambda q, eta, tau: eta**2))  # fmt: skip
    assert e.value.what == "integrator failure" and abs(e.value.t - 1.0) < 1e-3
