"""Every safety net reached by a test that triggers it (issue 16).

* the parallelogram's closure-gap check (frames that must coincide drift apart, while the
  passive-joint coupling check is loosened so only the gap check can fire);
* the divergence checks of the monitor and of the compiled step, one by one;
* every input of the memo of the compiled reduced model (q, η, changed in place or not)
  and of the compiled step's prepared state;
* the metrics' "band after t_conv" window (boundary included, nothing before it).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from mmdyn.cases.metrics import torque_metrics
from mmdyn.exceptions import SimulationDivergedError
from mmdyn.fast import FastZOHStep
from mmdyn.papers.diff import DiffGains, diff_metrics
from mmdyn.papers.omni import OmniComputedTorque, OmniGains, omni_metrics, omni_paper_reference
from mmdyn.reduction import ReducedDynamics
from mmdyn.simulation import DivergenceMonitor, StateRate, TreeCoordinates, ZOHStep, simulate


@pytest.fixture(scope="module")
def omni_start(omni):
    return omni.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])


# ----------------------------------------------------------------------------- closure gap
def _passive_index(robot):
    return int(robot.model.idx_vs[robot.model.getJointId(robot.coupling.dependent[0])])


def test_closure_gap_stops_a_run_whose_chain_opens(omni, omni_start):
    rate = StateRate(omni)
    j = _passive_index(omni)
    good = ZOHStep(rate, 0.001)

    def leaky(s, tau):  # the passive joint creeps: the parallelogram opens
        s = good(s, tau)
        s[j] += 2e-5
        return s

    ctl = OmniComputedTorque(omni, omni_paper_reference())
    with pytest.raises(SimulationDivergedError) as err:  # drift check loosened: only the gap check can fire
        simulate(omni, ctl, t_final=0.2, dt=0.001, q0=omni_start, step=leaky, drift_tol=1.0)
    e = err.value
    assert e.what == "closure gap" and e.step == 50  # checked every 50 steps; 50 × 2e-5 rad opens it
    assert "link3_tip–link4_closure" in str(e) and e.value > e.tolerance == 1e-6


def test_closure_gap_check_in_the_monitor(omni, omni_start):
    coords = TreeCoordinates(omni)
    mon = DivergenceMonitor(omni, coords, drift_tol=1.0, closure_tol=1e-6, closure_every=5)
    x = coords.from_q(omni_start)
    s = np.concatenate([x, np.zeros(omni.n_eta)])
    mon.check(0.0, 5, s)  # closed: fine
    s[_passive_index(omni)] += 1e-3
    assert mon.closure_gap(coords.to_q(s[: coords.nx]))[0] > 1e-5
    mon.check(0.0, 4, s)  # not a checking step
    with pytest.raises(SimulationDivergedError, match="the closed chain opened, frames link3_tip–link4_closure"):
        mon.check(0.0, 10, s)
    tight = DivergenceMonitor(omni, coords)  # default drift_tol 1e-6: the coupling check fires first
    with pytest.raises(SimulationDivergedError) as err:
        tight.check(0.0, 1, s)
    assert err.value.what == "loop-closure drift"


# ----------------------------------------------------------------------------- divergence checks
@pytest.mark.parametrize("compiled", [False, True])
def test_each_divergence_check_fires(omni, omni_start, compiled):
    """non-finite state, |η| bound, coupling drift: through the monitor and the compiled step."""
    coords = TreeCoordinates(omni)
    mon = DivergenceMonitor(omni, coords, drift_tol=1e-6, max_speed=50.0)
    s0 = np.concatenate([coords.from_q(omni_start), np.zeros(omni.n_eta)])
    cases = []
    bad = s0.copy()
    bad[coords.nx + 1] = np.nan
    cases.append((bad, "non-finite state"))
    fast = s0.copy()
    fast[coords.nx + 4] = 60.0
    cases.append((fast, f"|{omni.eta_names[4]}| too large"))
    drift = s0.copy()
    drift[_passive_index(omni)] += 1e-5
    cases.append((drift, "loop-closure drift"))
    for s, what in cases:
        if compiled:
            from mmdyn.fast import problem

            code = problem(s, coords.nx, mon.packed)
            assert code == {"non-finite state": 1, "loop-closure drift": 3}.get(what, 2)
            with pytest.raises(SimulationDivergedError) as err:
                mon.check_after(1.0, 3, s, code)
        else:
            with pytest.raises(SimulationDivergedError) as err:
                mon.check(1.0, 3, s)
        assert err.value.what == what and err.value.t == 1.0 and err.value.step == 3
    mon.check(1.0, 3, s0)  # and a good state passes
    s_ok = s0.copy()
    s_ok[coords.nx + 4] = 49.0
    mon.check(1.0, 3, s_ok)


def test_compiled_loop_stops_on_runaway_speed(omni, omni_start):
    ctl = OmniComputedTorque(omni, omni_paper_reference(), gains=OmniGains(kp=1e6, kd=1e3))
    with pytest.raises(SimulationDivergedError) as err:  # dt far too large for these gains
        simulate(omni, ctl, t_final=0.2, dt=0.01, q0=omni_start, max_speed=20.0)
    assert err.value.what == "|q3_joint| too large" and err.value.step == 1 and err.value.value > 20.0


# ----------------------------------------------------------------------------- the memo of the compiled model
@pytest.mark.parametrize("name", ["diff", "omni", "omni_body"])
def test_compiled_memo_follows_every_input(robots, name):
    robot = robots[name]
    generic = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True)
    rng = np.random.default_rng(21)
    q, eta = robot.random_state(rng)
    tau = rng.standard_normal(robot.nu)
    a = rng.standard_normal(robot.n_eta)

    def check(q, eta):
        want = generic.eta_dot(q, eta, tau)
        assert np.abs(robot.eta_dot(q, eta, tau) - want).max() < 1e-9 * max(1.0, np.abs(want).max())
        t = generic.terms(q, eta, coriolis_matrix=False)
        tau_ct = robot.dynamics.fast.computed_torque(q, eta, a)
        assert np.abs(t.P @ tau_ct - (t.D @ a + t.h)).max() < 1e-9 * max(1.0, np.abs(t.h).max())
        r = robot.reduced(q, eta, coriolis_matrix=False)
        assert np.abs(r.Ceta - t.Ceta).max() < 1e-9 * max(1.0, np.abs(t.Ceta).max())

    check(q, eta)
    eta2 = eta + np.linspace(0.3, -0.4, robot.n_eta)  # only η changes
    check(q, eta2)
    q2, _ = robot.random_state(rng)  # only q changes
    check(q2, eta2)
    eta2 *= -0.5  # the same array, changed in place
    check(q2, eta2)
    q2[0] += 0.3  # q changed in place (x: the dynamics do not depend on it, but must still be right)
    check(q2, eta2)
    q3, _ = robot.random_state(rng)
    q2[:] = q3  # every entry of the same array
    check(q2, eta2)


def test_fast_step_does_not_reuse_a_stale_evaluation(diff):
    """A memoised evaluation at (q, η) must not serve a step from (q, η')."""
    rate = StateRate(diff)
    q0 = diff.configuration(1.0, 2.0, 0.3, joints=[0.4, -0.2])
    s = np.concatenate([rate.coords.from_q(q0), [0.2, 0.1, -0.3, 0.3]])
    tau = np.array([0.5, 0.4, 3.0, 1.0])
    step = FastZOHStep(diff, 1e-3)
    for eta in ([0.2, 0.1, -0.3, 0.3], [-0.5, 0.7, 0.2, 0.0]):
        s2 = s.copy()
        s2[7:] = eta
        diff.dynamics.fast.evaluate(step.q_of(s2), np.array([9.0, -9.0, 9.0, 9.0]))  # memo at another η
        assert np.abs(step(s2, tau) - ZOHStep(rate, 1e-3)(s2, tau)).max() < 1e-12


def test_fast_step_follows_a_returned_state_changed_in_place(diff):
    rate = StateRate(diff)
    q0 = diff.configuration(1.0, 2.0, 0.3, joints=[0.4, -0.2])
    s = np.concatenate([rate.coords.from_q(q0), [0.2, 0.1, -0.3, 0.3]])
    tau = np.array([0.5, 0.4, 3.0, 1.0])
    step = FastZOHStep(diff, 1e-3)
    out = step(s, tau)
    out[-1] += 0.5
    assert np.abs(step(out, tau) - ZOHStep(rate, 1e-3)(out.copy(), tau)).max() < 1e-12


# ----------------------------------------------------------------------------- the band window
def _fake_result(t, nu=6):
    tau = np.zeros((t.size, nu))
    tau[t < 4.0] = 9.0  # a large torque only before the window
    tau[t == 4.0, 0] = 0.25
    return SimpleNamespace(t=t, tau=tau, tau_cmd=tau, actuator_names=tuple(f"a{i}" for i in range(nu)))


def test_omni_band_is_taken_from_t_conv_on():
    t = np.linspace(0.0, 10.0, 101)
    e = np.zeros((t.size, 6))
    e[t < 4.0] = 5.0  # the transient: must not count
    e[t == 4.0, 0] = 0.3  # the window's first sample: counts
    e[t == 7.0, 0] = -0.1
    e[t == 9.0, 3] = 0.02
    z = np.hstack([e, np.zeros_like(e)])
    scn = SimpleNamespace(t_conv=4.0, gains=OmniGains(kp=[2.1, 3.7, 1.3, 5.3, 0.9, 7.1],
                                                       kd=[2.9, 1.1, 3.3, 4.7, 2.3, 6.1]))  # fmt: skip
    m = omni_metrics(scn, _fake_result(t), errors={"e": e, "z": z})
    assert m["after_s"] == 4.0
    assert m["band"] == {"x": 0.3, "y": 0.0, "theta": 0.0, "q1": 0.02, "q2": 0.0, "q3": 0.0}
    assert m["band_position_m"] == 0.3 and m["band_angles_rad"] == 0.02
    assert m["initial_error"]["x"] == 5.0


def test_diff_band_is_taken_from_t_conv_on():
    t = np.linspace(0.0, 10.0, 101)
    n = t.size
    e = np.zeros((n, 3))
    e[t < 4.0] = 2.0
    e[t == 4.0, 1] = -0.4
    e[t == 8.0, 0] = 0.05
    e_phi = np.zeros((n, 2))
    e_phi[t < 4.0] = 1.0
    e_phi[t == 6.0, 1] = 0.07
    e_eta = np.zeros((n, 4))
    e_eta[t < 4.0] = 3.0
    e_eta[t == 4.0, 2] = 0.11
    errors = {"e": e, "e_phi": e_phi, "e_eta": e_eta, "e_gamma": np.zeros((n, 9)), "e_r": np.zeros((n, 3))}
    eta_d = np.tile([1.5, 1.0, 0.0, 0.0], (n, 1))
    scn = SimpleNamespace(t_conv=4.0, gains=DiffGains([43.7, 38.3, 51.1, 47.9], [29.3, 17.9, 123.7, 311.3, 271.9]),
                          reference=lambda tt: SimpleNamespace(eta=eta_d))  # fmt: skip
    m = diff_metrics(scn, _fake_result(t, 4), errors=errors)
    assert m["band_e"] == {"e_x": 0.05, "e_y": 0.4, "e_theta": 0.0}
    assert m["band_e_phi"] == {"e_phi1": 0.0, "e_phi2": 0.07}
    assert m["band_e_eta"] == {"e_v": 0.0, "e_omega": 0.0, "e_phi1dot": 0.11, "e_phi2dot": 0.0}
    assert m["band_position_m"] == 0.4


def test_torque_metrics_window():
    t = np.linspace(0.0, 10.0, 101)
    m = torque_metrics(_fake_result(t), after=4.0)
    assert m["peak_abs_tau_max"] == 9.0
    assert m["peak_abs_tau_after_4s_max"] == 0.25 and m["peak_abs_tau_after_4s"][0] == 0.25
