"""Small, fast tests of the compiled kernels' branches (``mmdyn.fast``) that the other tests
do not reach: the divergence checks' codes, the kernel decorator without numba, the laws'
less common branches, short compiled closed loops (against the general loop, ≤ 1e-12), the
OCP node's buffer checks and the entry points' errors.

They pass with the JIT and without it: ``.ci/run`` runs this file again with
``NUMBA_DISABLE_JIT=1`` (the kernels then run as Python, where coverage sees them).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

import numpy as np
import pytest

import mmdyn
from mmdyn.cases.registry import scenario
from mmdyn.exceptions import DimensionError, MmdynError, ParameterError, SimulationSetupError
from mmdyn.fast import FastZOHStep, same_structure
from mmdyn.fast.checks import NO_CHECKS, all_finite, problem
from mmdyn.fast.laws import LAWS, apply_law, holonomic_law
from mmdyn.fast.loop import closed_loop
from mmdyn.fast.node import _holds, node_for, pack_cost
from mmdyn.fast.omni_paper import OmniPaperTwin
from mmdyn.simulation import simulate

EXACT = 1e-12


# ---- the divergence checks (checks.py)


def _mon(max_speed: float, drift_tol: float) -> np.ndarray:
    """Packed checks with one closure: s[0] = 0.25 + 0.5 s[1]."""
    return np.array([max_speed, drift_tol, 1.0, 1.0, 0.0, 1.0, 0.25, 0.5])


def test_problem_gives_each_code():
    mon = _mon(2.0, 1e-9)
    fine = np.array([1.25, 2.0, 1.5])  # x = s[:2], η = s[2:]
    assert problem(fine, 2, mon) == 0
    assert problem(np.array([1.25, np.nan, 1.5]), 2, mon) == 1
    assert problem(np.array([1.25, 2.0, np.inf]), 2, mon) == 1
    assert problem(np.array([1.25, 2.0, -2.5]), 2, mon) == 2  # |η| above max_speed
    assert problem(np.array([1.25 + 1e-6, 2.0, 1.5]), 2, mon) == 3  # the closure drifted
    assert problem(np.array([1.25 + 1e-6, 2.0, 1.5]), 2, _mon(2.0, 1e-5)) == 0  # within its tolerance
    assert problem(np.array([1e9, -1e9, 1e9]), 3, NO_CHECKS) == 0  # finiteness only
    assert problem(np.array([1e9, -np.inf, 1e9]), 3, NO_CHECKS) == 1


def test_all_finite_for_float_and_other_arrays():
    assert all_finite(np.zeros((2, 3))) and all_finite(np.arange(4))  # an int array: numpy's test
    assert not all_finite(np.array([[0.0, 1.0], [np.nan, 2.0]]))
    assert not all_finite(np.array([1.0, -np.inf], dtype=np.float32))


# ---- the kernel decorator without numba (kernel.py)


def test_the_kernel_decorator_without_numba_leaves_plain_functions(monkeypatch):
    """kernel.py loaded where numba does not import: HAVE_NUMBA False, every helper a no-op."""
    path = importlib.import_module("mmdyn.fast.kernel").__file__
    monkeypatch.setitem(sys.modules, "numba", None)  # `import numba` raises ImportError
    spec = importlib.util.spec_from_file_location("mmdyn.fast._kernel_without_numba", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.HAVE_NUMBA is False

    def f(x):
        return x + 1

    assert mod.kernel(f) is f and mod.kernel(inline=True)(f) is f
    assert mod.njit(f) is f and mod.njit(cache=True)(f) is f
    assert mod.entry(f, 1.0) is f
    calls: list[int] = []
    with mod.on_first_compile(lambda: calls.append(1)):
        assert f(1) == 2
    assert calls == []


# ---- the laws (laws.py)


def _holonomic_args(continuous: bool, body: bool):
    """A holonomic law on [x, y, θ, φ] with φ a continuous (cos, sin) or a bounded joint."""
    th, phi = 0.7, -2.1
    base = [0.3, -0.4, np.cos(th), np.sin(th)]
    q = np.array(base + ([np.cos(phi), np.sin(phi)] if continuous else [phi]))
    eta = np.array([0.2, -0.1, 0.5, 0.8])
    rq, rqd, rqdd = np.array([0.5, 0.1, -3.0, 2.9]), np.array([0.1, 0.2, 0.3, -0.4]), np.array([1.0, -1.0, 0.5, 2.0])
    pf = np.array([1.5, 2.0, 2.5, 3.0, 0.5, 0.6, 0.7, 0.8])
    pi = np.array([int(body), 0, 1, 2, 4, 0, 0, 0, int(continuous)], dtype=np.int64)
    return q, eta, rq, rqd, rqdd, pf, pi, (th, phi)


@pytest.mark.parametrize("body", [False, True])
def test_holonomic_law_reads_a_continuous_joint_as_its_angle(body):
    outs = []
    for continuous in (True, False):
        q, eta, rq, rqd, rqdd, pf, pi, (th, phi) = _holonomic_args(continuous, body)
        out = np.zeros(4)
        holonomic_law(q, eta, rq, rqd, rqdd, pf, pi, out)
        outs.append(out)
    np.testing.assert_allclose(outs[0], outs[1], rtol=EXACT, atol=EXACT)
    # the joint's row: φ̈_d + k_p (φ_d - φ) + k_d (φ̇_d - φ̇)
    assert outs[0][3] == pytest.approx(rqdd[3] + pf[3] * (rq[3] - phi) + pf[7] * (rqd[3] - eta[3]), rel=EXACT)
    # the heading error is wrapped: θ_d - θ = -3.7 rad → 2π - 3.7
    e = -3.0 - th + 2.0 * np.pi
    assert outs[0][2] == pytest.approx(rqdd[2] + pf[2] * e + pf[6] * (rqd[2] - eta[2]), rel=EXACT)


def test_apply_law_dispatches_by_index_and_ignores_an_unknown_one():
    q, eta, rq, rqd, rqdd, pf, pi, _ = _holonomic_args(True, False)
    want, got, untouched = np.zeros(4), np.zeros(4), np.full(4, 7.0)
    holonomic_law(q, eta, rq, rqd, rqdd, pf, pi, want)
    apply_law(0, q, eta, rq, rqd, rqdd, pf, pi, got)
    assert np.array_equal(got, want)
    apply_law(len(LAWS), q, eta, rq, rqd, rqdd, pf, pi, untouched)
    assert np.array_equal(untouched, np.full(4, 7.0))


# ---- the compiled closed loop (loop.py), a few steps against the general loop


@pytest.fixture(scope="module")
def omni_scn():
    return scenario("omni")


@pytest.fixture(scope="module")
def omni_perturbed(omni_scn):
    from mmdyn.cases.perturb import perturbed_params

    return mmdyn.load("omni", params=perturbed_params(omni_scn.robot)[0])


def _agree(scn, steps: int, **kw):
    def run(loop):
        return simulate(scn.robot, scn.controller(**kw.get("ctl", {})), t_final=steps * scn.dt, dt=scn.dt, q0=scn.q0,
                        eta0=scn.eta0, closed_loop=loop, **kw.get("sim", {}))  # fmt: skip

    fast, general = run(None), run(False)
    assert fast.meta.get("loop") == "compiled" and general.meta.get("loop") is None
    assert len(fast.t) == steps + 1
    for f in ("x", "q", "eta", "tau", "tau_cmd"):
        a, b = getattr(fast, f), getattr(general, f)
        assert np.abs(a - b).max() <= EXACT * max(1.0, np.abs(b).max()), f
    return fast


@pytest.mark.parametrize("case,limits", [("omni", 0.5), ("diff-circle", None)])
def test_a_short_compiled_closed_loop_equals_the_general_loop(case, limits):
    scn = scenario(case)
    lim = None if limits is None else [limits] * scn.robot.nu
    fast = _agree(scn, 6, ctl={"limits": lim})
    if limits is not None:  # saturation acted
        assert np.abs(fast.tau).max() == pytest.approx(limits) and np.abs(fast.tau_cmd).max() > limits


@pytest.mark.parametrize("which", ["model", "plant"])
def test_a_short_compiled_closed_loop_with_a_model_error_equals_the_general_loop(omni_scn, omni_perturbed, which):
    kw = {"ctl": {"model": omni_perturbed}} if which == "model" else {"sim": {"plant": omni_perturbed}}
    fast = _agree(omni_scn, 4, **kw)
    nominal = simulate(omni_scn.robot, omni_scn.controller(), t_final=4 * omni_scn.dt, dt=omni_scn.dt,
                       q0=omni_scn.q0, eta0=omni_scn.eta0)  # fmt: skip
    assert np.abs(fast.tau - nominal.tau).max() > 1e-6  # the model error acted


def test_the_compiled_closed_loop_reports_non_finite_torques(omni_scn):
    from mmdyn.papers.omni import OmniComputedTorque, OmniGains, omni_paper_reference

    ctl = OmniComputedTorque(omni_scn.robot, omni_paper_reference(), gains=OmniGains(kp=1e308, kd=1e308))
    with np.errstate(all="ignore"), pytest.raises(mmdyn.SimulationDivergedError, match=r"non-finite torques for \["):
        simulate(omni_scn.robot, ctl, t_final=3 * omni_scn.dt, dt=omni_scn.dt, q0=omni_scn.q0,
                 eta0=omni_scn.eta0 + 0.1)  # fmt: skip


def test_closed_loop_declines_another_structure(omni, diff):
    """A law whose model is another robot (not a perturbed copy) takes the general loop."""
    step = FastZOHStep(omni, 1e-3)
    n = omni.n_eta
    law = (LAWS[0], (np.zeros((2, n)),) * 3, np.ones(2 * n), np.zeros(1 + 2 * n, dtype=np.int64),
           -np.ones(omni.nu), np.ones(omni.nu))  # fmt: skip
    assert closed_loop(step, (*law, omni)) is not None
    assert closed_loop(step, (*law, diff)) is None
    assert closed_loop(step, None) is None and closed_loop(object(), (*law, omni)) is None
    assert same_structure(diff, diff) and not same_structure(omni, diff)


# ---- the compiled step's and the OCP node's entry points (step.py, node.py, omni_paper.py)


def test_the_fast_step_rejects_a_bad_robot_or_dt(omni):
    with pytest.raises(MmdynError, match="no compiled form"):
        FastZOHStep(object(), 1e-3)
    for dt in (0.0, -1e-3, float("nan")):
        with pytest.raises(SimulationSetupError, match="positive number of seconds"):
            FastZOHStep(omni, dt)


def test_node_buffers_hold_exactly_their_state_and_torques(omni):
    node = node_for(omni, 0.01)
    assert node is not None and node_for(object(), 0.01) is None
    ci, cf = pack_cost([], 1.0)
    assert ci.shape == (0, 3) and cf.shape == (2, 0)
    b = node.buffers(0)
    rng = np.random.default_rng(3)
    s, tau = rng.normal(size=node.n) * 0.1, rng.normal(size=node.nu)
    s[node.nx :] *= 0.0  # (η small: a finite step)
    out = np.zeros(node.n)
    assert node.value(b, s, tau, out, ci, cf) == 0.0 and b.ok and np.isfinite(out).all()
    ints, W = node.ints, b.W
    assert _holds(s, tau, ints, W)
    assert not _holds(s[:-1], tau, ints, W)  # another size
    other = s.copy()
    other[-1] += 1e-9
    assert not _holds(other, tau, ints, W)
    other = tau.copy()
    other[-1] += 1e-9
    assert not _holds(s, other, ints, W)
    with pytest.raises(DimensionError, match=f"state of {node.n} entries"):
        node.value(b, s[:-1], tau, out, ci, cf)
    with pytest.raises(DimensionError, match=f"state of {node.n} entries"):
        node.terminal(s[:-1], ci, cf, np.zeros(node.n), np.zeros((node.n, node.n)), False)


def test_the_omni_twin_needs_every_symbol():
    with pytest.raises(ParameterError, match=r"no value for the symbols \['m0'"):
        OmniPaperTwin({"m1": 1.0})
