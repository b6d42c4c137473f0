"""The closed-loop runner: RK4 with a zero-order hold, plants, noise, observers,
divergence detection, atomic results, the solve_ivp cross-check."""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.exceptions import SimulationDivergedError
from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
from mmdyn.simulation import (
    MeasurementNoise,
    SimulationResult,
    StateRate,
    TreeCoordinates,
    ZOHStep,
    rk4_step,
    simulate,
    simulate_continuous,
)


class Recorder:
    def __init__(self):
        self.calls = []

    def start(self, robot, info):
        self.calls.append(("start", info.get("dt")))

    def update(self, t, q, eta, tau):
        self.calls.append(("update", t))

    def close(self):
        self.calls.append(("close",))


def constant(tau):
    return lambda t, q, eta: np.array(tau, dtype=float)


@pytest.fixture(scope="module")
def omni_start(omni):
    return omni.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])


def test_zoh_step_is_rk4_with_the_torque_held(diff):
    rate = StateRate(diff)
    q0 = diff.configuration(1.0, 2.0, 0.3, joints=[0.4, -0.2])
    s0 = np.concatenate([rate.coords.from_q(q0), [0.2, 0.1, 0.0, 0.3]])
    tau = np.array([0.5, 0.4, 3.0, 1.0])
    expect = rk4_step(lambda s: rate(s, tau), s0, 1e-3)
    assert np.array_equal(ZOHStep(rate, 1e-3)(s0, tau), expect)
    res = simulate(diff, constant(tau), t_final=2e-3, dt=1e-3, q0=q0, eta0=s0[7:])
    assert np.allclose(np.concatenate([res.x[1], res.eta[1]]), expect, atol=1e-15)
    assert res.t.tolist() == [0.0, 1e-3, 2e-3] and res.q.shape == (3, diff.nq)
    assert np.allclose(res.tau, tau)


def test_zoh_is_first_order_and_continuous_control_agrees(omni, omni_start):
    ctl = OmniComputedTorque(omni, omni_paper_reference())
    ref = simulate_continuous(omni, ctl, t_final=1.0, q0=omni_start, t_eval=[0.0, 0.5, 1.0])
    errs = []
    for dt in (0.01, 0.005):
        res = simulate(omni, ctl, t_final=1.0, dt=dt, q0=omni_start)
        errs.append(np.abs(res.x[-1] - ref.x[-1]).max())
    assert errs[1] < errs[0] and 1.6 < errs[0] / errs[1] < 2.6  # the hold makes it O(dt)
    assert errs[1] < 0.1  # rad: the light last link q3 carries most of it (see the report)


def test_observers_are_told_and_closed_even_on_failure(diff):
    q0 = diff.neutral()
    rec = Recorder()
    simulate(diff, constant(np.zeros(4)), t_final=0.003, dt=0.001, q0=q0, observers=[rec])
    assert rec.calls == [("start", 0.001), ("update", 0.001), ("update", 0.002), ("update", 0.003), ("close",)]

    def failing(t, q, eta):
        if t > 0.0015:
            raise mmdyn.MmdynError("controller broke")
        return np.zeros(4)

    rec = Recorder()
    with pytest.raises(mmdyn.MmdynError, match="controller broke"):
        simulate(diff, failing, t_final=0.01, dt=0.001, q0=q0, observers=[rec])
    assert rec.calls[-1] == ("close",) and rec.calls[0][0] == "start"


def test_nan_torque_stops_with_when_and_what(diff):
    def ctl(t, q, eta):
        return np.array([0.0, np.nan if t >= 0.002 else 0.0, 0.0, 0.0])

    with pytest.raises(SimulationDivergedError) as err:
        simulate(diff, ctl, t_final=0.01, dt=0.001, q0=diff.neutral())
    assert err.value.t == pytest.approx(0.002) and err.value.step == 2
    assert "non-finite torques for ['wheel_left_joint']" in str(err.value)


def test_runaway_velocity_is_divergence(diff):
    with pytest.raises(SimulationDivergedError) as err:
        simulate(diff, constant([0.0, 0.0, 1e6, 0.0]), t_final=0.1, dt=0.001, q0=diff.neutral(), max_speed=100.0)
    e = err.value
    assert e.what in ("|phi1_joint| too large", "|phi2_joint| too large") and e.value > 100.0
    assert f"t = {e.t:.6g} s" in str(e) and "exceeds the bound 100" in str(e)


def test_loop_closure_drift_is_divergence(omni, omni_start):
    rate = StateRate(omni)
    j = int(omni.model.idx_vs[omni.model.getJointId("link3_joint")])
    good = ZOHStep(rate, 0.001)

    def leaky(s, tau):  # a broken integrator: the passive joint creeps
        s = good(s, tau)
        s[j] += 1e-5
        return s

    ctl = OmniComputedTorque(omni, omni_paper_reference())
    with pytest.raises(SimulationDivergedError) as err:
        simulate(omni, ctl, t_final=0.05, dt=0.001, q0=omni_start, step=leaky, drift_tol=1e-4)
    e = err.value
    assert e.what == "loop-closure drift" and e.step == 10  # 10 × 1e-5 > 1e-4
    assert "link3_joint" in str(e) and "above the tolerance 0.0001 rad" in str(e)


def test_closed_chain_stays_closed_over_a_run(omni, omni_start):
    ctl = OmniComputedTorque(omni, omni_paper_reference())
    res = simulate(omni, ctl, t_final=0.5, dt=0.005, q0=omni_start)
    from mmdyn.simulation import DivergenceMonitor

    mon = DivergenceMonitor(omni, TreeCoordinates(omni))
    assert max(mon.coupling_drift(x) for x in res.x) < 1e-12
    assert mon.closure_gap(res.q[-1])[0] < 1e-9


def test_a_different_plant_is_integrated(diff):
    class Frictionless:  # plant = the robot with extra viscous damping on every η
        def eta_dot(self, q, eta, tau):
            return diff.eta_dot(q, eta, tau) - 5.0 * eta

    eta0 = [0.5, 0.2, 0.1, 0.1]
    a = simulate(diff, constant(np.zeros(4)), t_final=0.2, dt=0.002, q0=diff.neutral(), eta0=eta0)
    b = simulate(diff, constant(np.zeros(4)), t_final=0.2, dt=0.002, q0=diff.neutral(), eta0=eta0, plant=Frictionless())
    assert np.abs(b.eta[-1]).max() < np.abs(a.eta[-1]).max()
    assert b.meta["plant"] == "Frictionless"
    with pytest.raises(mmdyn.SimulationSetupError, match="eta_dot"):
        simulate(diff, constant(np.zeros(4)), t_final=0.01, dt=0.001, q0=diff.neutral(), plant=object())


def test_noise_is_seeded_and_keeps_loops_closed(omni, omni_start):
    seen = []

    def ctl(t, q, eta):
        seen.append(q.copy())
        return np.zeros(6)

    def run(seed):
        seen.clear()
        noise = MeasurementNoise(position=1e-3, angle=1e-3, linear_velocity=1e-2, angular_velocity=1e-2, seed=seed)
        simulate(omni, ctl, t_final=0.01, dt=0.005, q0=omni_start, noise=noise)
        return [s.copy() for s in seen]

    a, b, c = run(1), run(1), run(2)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.allclose(a[0], c[0])
    x = TreeCoordinates(omni).from_q(a[0])
    from mmdyn.simulation import DivergenceMonitor

    assert DivergenceMonitor(omni, TreeCoordinates(omni)).coupling_drift(x) < 1e-12  # re-closed
    assert 0 < np.abs(a[0][:2] - omni_start[:2]).max() < 1e-2
    with pytest.raises(ValueError, match="standard deviation"):
        MeasurementNoise(position=-1.0)


def test_result_round_trip_is_atomic(tmp_path, diff):
    res = simulate(diff, constant([0.1, 0.1, 0.0, 0.0]), t_final=0.01, dt=0.001, q0=diff.neutral())
    p = res.save(tmp_path / "run.npz", metrics={"band": 1e-3})
    back = SimulationResult.load(p)
    assert np.array_equal(back.q, res.q) and back.actuator_names == res.actuator_names
    assert back.meta["method"] == "rk4-zoh"
    import json

    assert json.loads((tmp_path / "run.json").read_text())["metrics"]["band"] == 1e-3
    assert sorted(x.name for x in tmp_path.iterdir()) == ["run.json", "run.npz"]  # no temporary files left


def test_bad_run_settings(diff):
    with pytest.raises(ValueError, match="whole number of steps"):
        simulate(diff, constant(np.zeros(4)), t_final=0.0105, dt=0.001, q0=diff.neutral())
    with pytest.raises(ValueError, match="dt must be a positive"):
        simulate(diff, constant(np.zeros(4)), t_final=1.0, dt=0.0, q0=diff.neutral())
    with pytest.raises(mmdyn.DimensionError):
        simulate(diff, constant(np.zeros(4)), t_final=0.01, dt=0.001, q0=np.zeros(3))
    with pytest.raises(mmdyn.DimensionError, match="shape"):
        simulate(diff, constant(np.zeros(3)), t_final=0.01, dt=0.001, q0=diff.neutral())


def test_progress_bar_can_be_shown(diff, capsys):
    simulate(diff, constant(np.zeros(4)), t_final=0.4, dt=0.001, q0=diff.neutral(), progress=True, desc="unit")
    assert "unit" in capsys.readouterr().err


def test_the_fast_step_runs_the_monitors_checks(omni, omni_start):
    """The step's last kernel reads the monitor's packed checks: drift and speed are caught there."""
    from mmdyn.fast import FastZOHStep
    from mmdyn.simulation import DivergenceMonitor

    coords = TreeCoordinates(omni)
    mon = DivergenceMonitor(omni, coords, drift_tol=1e-4, max_speed=50.0)
    step = FastZOHStep(omni, 0.001)
    step.watch(mon)
    j = int(omni.model.idx_vs[omni.model.getJointId("link3_joint")])
    s = np.concatenate([coords.from_q(omni_start), np.zeros(omni.n_eta)])
    step(s, np.zeros(omni.nu))
    assert step.problem == 0
    s[j] += 1e-3  # off the closed chain's constraint
    out = step(s, np.zeros(omni.nu))
    assert step.problem == 3
    with pytest.raises(SimulationDivergedError, match="loop-closure drift"):
        mon.check_after(0.001, 1, out, step.problem)
    s[j] -= 1e-3
    s[coords.nx] = 60.0  # a reduced velocity above the bound
    step(s, np.zeros(omni.nu))
    assert step.problem == 2
    step.watch(None)  # finiteness only
    step(s, np.zeros(omni.nu))
    assert step.problem == 0


def test_the_fast_step_names_wrong_sizes(diff):
    from mmdyn.fast import FastZOHStep

    step = FastZOHStep(diff, 0.001)
    n = step.nx + diff.n_eta
    with pytest.raises(ValueError, match=rf"the state must have {n} entries .* got shape \({n - 1},\)"):
        step(np.zeros(n - 1), np.zeros(diff.nu))
    with pytest.raises(ValueError, match=r"the torque must have 4 entries \['wheel_right_joint', 'wheel_left_joint'"):
        step(np.zeros(n), np.zeros(diff.nu + 1))
