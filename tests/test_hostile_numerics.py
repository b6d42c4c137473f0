"""Hostile numerics: each of these was a silent wrong result, a hang or an unclear error.

Heading singularities between the grid samples, overflow in the forward dynamics and in
simulation steps (blamed on the torque, the velocities or the plant's D̄, with time and
step), run sizes capped before allocating, bad trajectory and simulation arguments.
Every test asserts that the message names the problem.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import (
    DimensionError,
    NumericOverflowError,
    ResourceLimitError,
    SimulationDivergedError,
    SimulationSetupError,
    TrajectoryError,
    UndefinedHeadingError,
)
from mmdyn.papers.diff import ArmGeometry, DiffGains, DiffLeaderFollower, DiffReference, diff_paper_reference
from mmdyn.simulation import StateRate, ZOHStep, simulate, simulate_continuous
from mmdyn.trajectories import Harmonic, HarmonicPath, Lemniscate, circle, heading, lissajous
from mmdyn.trajectories.planar import grid_speed_minimum


def zero(t, q, eta):
    return np.zeros(4)


@pytest.fixture(scope="module")
def q0(diff):
    return diff.configuration(2.0, 1.5, 0.5, joints=[0.3, -0.2])


@pytest.fixture(scope="module")
def arm(diff):
    return ArmGeometry.from_robot(diff)


def line_back_and_forth(delta: float = 0.0):
    """x = 2 + sin t, y = 3 + sin(t + δ): with δ = 0 a segment run back and forth, stopping at
    t = π/2 + kπ — never a sample of a 1 ms grid, so no sample sees v_d ≈ 0."""
    return lissajous((2.0, 3.0), 1.0, 1.0, 1.0, 1.0, delta)


# ---------------------------------------------------------------- heading between samples
def test_a_stop_between_grid_samples_is_refused_at_its_time():
    t = np.arange(3001) * 1e-3
    hd_samples = np.hypot(*line_back_and_forth().derivatives(t, 1)[1].T)
    assert hd_samples.min() > 1e-4  # the samples alone would not notice
    with pytest.raises(UndefinedHeadingError) as err:
        heading(line_back_and_forth(), t)
    assert err.value.t == pytest.approx(np.pi / 2, abs=1e-6)
    assert err.value.speed < 1e-6
    msg = str(err.value)
    assert "between the time samples t = 1.57 s and 1.571 s" in msg and "t = 1.5708 s" in msg
    assert "flips by 3.14 rad" in msg and "shift or scale the path" in msg


def test_simulate_refuses_the_stopping_reference_before_running(diff, arm):
    ref = DiffReference(line_back_and_forth(), Harmonic.constant(0.35), Harmonic.constant(0.0), arm)
    start = ref(0.0).q
    ctl = DiffLeaderFollower(diff, ref, DiffGains.paper("circle"))
    with pytest.raises(UndefinedHeadingError, match=r"stops between the time samples .* t = 1\.5708 s"):
        simulate(diff, ctl, t_final=3.0, dt=1e-3, q0=diff.configuration(*start[:3], joints=start[3:]))


def test_a_near_stop_between_samples_warns():
    t = np.arange(3001) * 1e-3
    with pytest.warns(mmdyn.MmdynWarning, match=r"nearly stops between the time samples t = 1\.57 s"):
        hd = heading(line_back_and_forth(1e-4), t)  # min speed ≈ 7e-5 m/s > v_min: defined, but a flip
    assert np.isfinite(hd.theta_dot).all()


@pytest.mark.parametrize("name", ["circle", "lemniscate", "lissajous"])
def test_the_paper_references_pass_untouched(arm, name):
    ref = diff_paper_reference(name, arm)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for t in (np.arange(20001) * 1e-3, np.linspace(0, 20, 1500), np.arange(1001) * 1e-3):
            ref(t)


def test_grid_speed_minimum_is_the_exact_minimum_not_the_samples():
    path = HarmonicPath(Harmonic.sin(1.0, 1.0), Harmonic.constant(0.3))  # speed |cos t|, 0 at π/2
    tm, vm = grid_speed_minimum(path, 1.5, 1.6)
    assert tm == pytest.approx(np.pi / 2, abs=1e-9) and vm < 1e-9
    tm, vm = grid_speed_minimum(circle((0, 0), 1.5, 1.0), 0.0, 0.1)
    assert vm == pytest.approx(1.5, rel=1e-12)


# ---------------------------------------------------------------- overflow in the dynamics
def test_a_huge_torque_is_blamed_on_the_torque_not_on_D(diff, q0):
    with pytest.raises(NumericOverflowError) as err:
        diff.eta_dot(q0, np.zeros(4), [0.0, 0.0, 0.0, 1e308])
    assert err.value.quantity == "tau" and err.value.name == "phi2_joint" and err.value.value == 1e308
    msg = str(err.value)
    assert "torque phi2_joint = 1e+308 N·m is too large" in msg and "positive definite" not in msg


def test_a_huge_velocity_is_named_in_eta_dot_and_reduced(diff, q0):
    eta = np.array([0.1, 1e200, 0.0, 0.0])
    with pytest.raises(NumericOverflowError, match=r"reduced velocity omega = 1e\+200 rad/s is too large") as err:
        diff.eta_dot(q0, eta, np.zeros(4))
    assert err.value.quantity == "eta" and err.value.name == "omega"
    with pytest.raises(NumericOverflowError, match=r"reduced: the reduced velocity omega = 1e\+200"):
        diff.reduced(q0, eta)
    assert np.isfinite(diff.eta_dot(q0, np.zeros(4), np.full(4, 1e300))).all()  # huge but finite: a result


# ---------------------------------------------------------------- overflow in simulations
@pytest.mark.parametrize("generic", [False, True], ids=["compiled-step", "numpy-step"])
def test_a_torque_overflow_in_a_run_names_time_step_and_torque(diff, q0, generic):
    def ctl(t, q, eta):
        return np.full(4, 1e300 if t >= 0.005 else 0.0)

    step = ZOHStep(StateRate(diff), 1e-3) if generic else None
    with pytest.raises(SimulationDivergedError) as err:
        simulate(diff, ctl, t_final=0.02, dt=1e-3, q0=q0, step=step)
    e = err.value
    assert (e.t, e.step, e.what, e.value) == (0.005, 5, "torque overflow", 1e300)
    assert "t = 0.005 s (step 5)" in str(e) and "held torque wheel_right_joint = 1e+300 N·m" in str(e)
    assert "the torque is the cause" in str(e)


def test_the_compiled_loop_blames_runaway_gains_on_the_torque(diff, arm):
    ref = diff_paper_reference("circle", arm)
    g = DiffGains.paper("circle")
    ctl = DiffLeaderFollower(diff, ref, DiffGains(np.asarray(g.kp) * 1e300, np.asarray(g.k) * 1e300))
    start = ref(0.0).q + 0.1
    with pytest.raises(SimulationDivergedError, match=r"t = 0 s \(step 0\): the held torque") as err:
        simulate(diff, ctl, t_final=0.02, dt=1e-3, q0=diff.configuration(*start[:3], joints=start[3:]))
    assert err.value.what == "torque overflow"


@pytest.mark.parametrize("closed_loop", [None, False])
def test_runaway_velocities_are_named(diff, q0, closed_loop):
    eta0 = np.array([1e200, 0.0, 0.0, 0.0])
    with pytest.raises(SimulationDivergedError, match=r"step 0\): reduced velocity v = 1e\+200 m/s exceeds"):
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, eta0=eta0, closed_loop=closed_loop)
    with pytest.raises(SimulationDivergedError, match=r"the reduced velocity v = 1e\+200 m/s makes") as err:
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, eta0=eta0, max_speed=np.inf, closed_loop=closed_loop)
    assert err.value.what == "velocity overflow" and err.value.step == 0


@pytest.fixture(scope="module")
def singular_plant():
    """A diff robot whose second link has no mass and no inertia: φ̇2 moves nothing."""
    plant = mmdyn.load("diff")
    plant.model.inertias[plant.model.getJointId("phi2_joint")] = pin.Inertia.Zero()
    return plant


@pytest.mark.parametrize("as_dynamics", [False, True], ids=["robot-plant", "dynamics-plant"])
def test_a_plant_with_a_singular_inertia_is_named(diff, q0, singular_plant, as_dynamics):
    plant = singular_plant.dynamics if as_dynamics else singular_plant
    with pytest.raises(SimulationDivergedError) as err:
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, plant=plant)
    e = err.value
    assert e.what == "singular D̄" and e.step == 0
    assert "plant's reduced inertia D̄ is not positive definite" in str(e) and "phi2_joint" in str(e)


def test_a_controller_nan_on_the_last_row_is_not_recorded_silently(diff, q0):
    def ctl(t, q, eta):
        return np.full(4, np.nan) if t > 0.0195 else np.zeros(4)

    with pytest.raises(SimulationDivergedError, match=r"t = 0\.02 s \(step 20\): the controller returned non-finite"):
        simulate(diff, ctl, t_final=0.02, dt=1e-3, q0=q0)


# ---------------------------------------------------------------- sizes before allocating
def test_a_tiny_step_is_refused_with_the_estimate_not_a_memory_error(diff, q0):
    with pytest.raises(ResourceLimitError) as err:
        simulate(diff, zero, t_final=1.0, dt=1e-12, q0=q0)
    e = err.value
    assert e.cap == "max_steps" and e.steps == 10**12
    assert "1e+12 steps, over the cap max_steps = 1e+08" in str(e) and "max_steps=..." in str(e)
    assert "TiB" in str(e)


def test_result_arrays_over_the_byte_cap_are_refused_and_the_cap_can_be_raised(diff, q0):
    # the small cap first: with the check broken this fails at once instead of running 1e7 steps
    with pytest.raises(ResourceLimitError, match=r"over the cap max_bytes = 1000 B") as err:
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, max_bytes=1000)
    assert err.value.nbytes == 11 * 30 * 8  # 11 rows of t, x (7), q (10), η (4), τ, τ_cmd (4 + 4)
    with pytest.raises(ResourceLimitError, match=r"1e\+07 steps; .* about 2\.24 GiB .* max_bytes = 2 GiB"):
        simulate(diff, zero, t_final=100.0, dt=1e-5, q0=q0)
    res = simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, max_bytes=3000)
    assert res.n_steps == 10


@pytest.mark.parametrize("dt", [float("nan"), -1e-3, 0.0, float("inf"), "1ms", None])
def test_a_bad_step_is_a_clear_error(diff, q0, dt):
    with pytest.raises(SimulationSetupError, match=r"dt must be a positive number of seconds"):
        simulate(diff, zero, t_final=1.0, dt=dt, q0=q0)


def test_a_denormal_step_is_refused_not_an_overflow_error(diff, q0):
    with pytest.raises(ResourceLimitError, match=r"is inf steps, over the cap max_steps"):
        simulate(diff, zero, t_final=1.0, dt=5e-324, q0=q0)


def test_bad_durations_and_state_sizes(diff, q0):
    with pytest.raises(SimulationSetupError, match="t_final must be a positive number"):
        simulate(diff, zero, t_final=float("inf"), dt=1e-3, q0=q0)
    with pytest.raises(DimensionError, match=r"eta0 must have shape \(4,\), got \(3,\)"):
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0, eta0=np.zeros(3))
    with pytest.raises(DimensionError, match=r"q0 must have shape \(10,\), got \(9,\)"):
        simulate(diff, zero, t_final=0.01, dt=1e-3, q0=q0[:-1])


def test_the_adaptive_run_checks_its_output_grid_and_step_cap(diff, q0):
    with pytest.raises(SimulationSetupError, match=r"t_eval must be finite, strictly increasing times within"):
        simulate_continuous(diff, zero, t_final=0.1, q0=q0, t_eval=[0.0, 0.2])
    with pytest.raises(ResourceLimitError, match=r"max_step = 0\.001 s is 100 steps, over the cap max_steps = 10"):
        simulate_continuous(diff, zero, t_final=0.1, q0=q0, max_step=1e-3, max_steps=10)
    with pytest.raises(ResourceLimitError, match=r"max_step = 1e-12 s is 1e\+11 steps"):
        simulate_continuous(diff, zero, t_final=0.1, q0=q0, max_step=1e-12)


# ---------------------------------------------------------------- trajectory parameters
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda arm: circle((2, 3), -1.5), r"circle: the radius must be a finite number > 0 .* radius = -1\.5"),
        (lambda arm: circle((2, 3), float("nan")), r"radius = nan"),
        (lambda arm: circle((2, 3), 1.5, 0.0), r"omega a finite, non-zero rate .* omega = 0\.0"),
        (lambda arm: circle((float("inf"), 3), 1.5), r"circle: center must be finite"),
        (lambda arm: Lemniscate((2, 3), 0.0), r"Lemniscate: the size a must be a finite number > 0 .* a = 0\.0"),
        (lambda arm: Lemniscate((2, 3), 2.0, float("inf")), r"omega = inf"),
        (
            lambda arm: lissajous((2, 3), 2.0, 1.0, float("inf")),
            r"lissajous: parameters must be finite, got \{'wx': inf\}",
        ),
        (lambda arm: lissajous((2, 3), 0.0, 1.0, 2.0, 0.0), r"lissajous: the path does not move"),
        (lambda arm: Harmonic.sin(float("nan"), 1.0), r"Harmonic: offset and terms .* must be finite"),
        (lambda arm: ArmGeometry(R=0.1, h=0.2, L1=0.0, L2=0.3), r"first link length L1 must be > 0"),
        (lambda arm: ArmGeometry(R=0.1, h=float("nan"), L1=0.3, L2=0.3), r"lengths must be finite .*'h': nan"),
        (
            lambda arm: DiffReference(
                circle(), Harmonic.constant(0.35), Harmonic.constant(0.0), arm, v_min=float("nan")
            ),
            r"v_min must be a finite speed > 0",
        ),
    ],
    ids=[
        "circle-r<0",
        "circle-r-nan",
        "circle-omega-0",
        "circle-center-inf",
        "lemniscate-a-0",
        "lemniscate-omega-inf",
        "lissajous-inf",
        "lissajous-still",
        "harmonic-nan",
        "arm-L1-0",
        "arm-h-nan",
        "v_min-nan",
    ],
)
def test_bad_trajectory_parameters_are_named(arm, make, match):
    with pytest.raises(TrajectoryError, match=match):
        make(arm)


def test_a_nan_time_is_named_not_a_nan_heading():
    with pytest.raises(TrajectoryError, match=r"velocity is not finite at t = nan s"):
        heading(circle(), np.array([0.0, np.nan, 1.0]))
