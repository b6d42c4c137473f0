"""The compiled twin of the derivatives for S = S₀ R_b(θ) (:class:`mmdyn.fast.CompiledDerivatives`)
against the numpy reference paths (``ReducedDerivatives(dynamics, compiled=False)``:
``_constant`` for a constant S₀, ``_rotating`` for the world-frame omni base).

Error measure: ``max|X - X_np| / max(1, max|X_np|)`` per block (η̇, ∂f/∂q, ∂f/∂η, ∂f/∂τ),
tolerance 1e-12 (the two paths differ only in rounding: sparse against dense products,
triangular solves with eta_dot's Cholesky factor against LAPACK or an explicit inverse), at
50 seeded random states per robot (worst seen: 1.6e-13 TIAGo, 4.7e-13 TIAGo Pro, both ∂f/∂η,
whose D₀ is the worst conditioned; ≤ 1.2e-15 for the small robots).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.reduction import ReducedDerivatives

TOL = 1e-12
N_STATES = 50
SKID = Path(__file__).parent / "data" / "skid_arm.urdf"


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(1.0, np.abs(b).max()))


def _blocks(d) -> tuple[np.ndarray, ...]:
    return d.eta_dot, d.dq, d.deta, d.dtau


def _tiago_pro(**kw):
    from example_robot_data.robots_loader import getModelPath

    sub = "tiago_pro_description"
    path = Path(getModelPath(sub)).resolve() / sub / "robots/tiago_pro.urdf"
    return mmdyn.load(path, base="mecanum", joint_damping=False, joint_friction=False, **kw)  # as the built-in


CASES = {
    "diff": lambda: mmdyn.load("diff"),
    "omni": lambda: mmdyn.load("omni"),  # world-frame η: the rotation after the solve
    "omni-body": lambda: mmdyn.load("omni", base_velocity="body"),
    "tiago": lambda: mmdyn.load("tiago"),
    "skid": lambda: mmdyn.load(SKID, base="skid"),
    "tiago_pro-mecanum-body": lambda: _tiago_pro(base_velocity="body"),
    "tiago_pro-mecanum": _tiago_pro,  # world-frame: the rotation after the solve
}


@pytest.fixture(params=list(CASES), scope="module")
def robot(request):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)  # TIAGo's antenna inertias
        return CASES[request.param]()


def test_compiled_equals_numpy(robot):
    fast = ReducedDerivatives(robot.dynamics)
    ref = ReducedDerivatives(robot.dynamics, compiled=False)
    assert fast._kernel is not None and ref._kernel is None  # the two paths under test
    rng = np.random.default_rng(20261217)
    worst = np.zeros(4)
    for _ in range(N_STATES):
        q, eta = robot.random_state(rng)
        tau = rng.uniform(-5, 5, robot.nu)
        a, b = fast(q, eta, tau), ref(q, eta, tau)
        for k, (x, y) in enumerate(zip(_blocks(a), _blocks(b))):
            assert x.shape == y.shape
            worst[k] = max(worst[k], _rel(x, y))
    assert worst.max() < TOL, worst


def test_public_call_takes_the_kernel(robot):
    """``robot.eta_dot_derivatives`` — with inputs the compiled check refuses (lists: the full
    checks convert, then the unchecked compiled eta_dot factorises D₀) and after an evaluation
    at another state — gives the reference numbers."""
    ref = ReducedDerivatives(robot.dynamics, compiled=False)
    rng = np.random.default_rng(5)
    q, eta = robot.random_state(rng)
    tau = rng.uniform(-5, 5, robot.nu)
    q2, eta2 = robot.random_state(rng)
    want = ref(q, eta, tau)
    robot.eta_dot(q2, eta2, tau)  # another state's factor in the work buffer: must be replaced
    for args in ((q, eta, tau), (q.tolist(), eta.tolist(), tau.tolist())):
        got = robot.eta_dot_derivatives(*args)
        for x, y in zip(_blocks(got), _blocks(want)):
            assert _rel(x, y) < TOL
        robot.eta_dot(q2, eta2, tau)


def test_strided_and_readonly_inputs(robot):
    """Inputs the compiled check refuses but the full checks accept (a strided view, read-only
    arrays) give the reference numbers too (the kernel reads no user array)."""
    ref = ReducedDerivatives(robot.dynamics, compiled=False)
    rng = np.random.default_rng(11)
    q, eta = robot.random_state(rng)
    tau = rng.uniform(-5, 5, robot.nu)
    robot.eta_dot_derivatives(q, eta, tau)  # the entry point resolved on contiguous vectors
    qs = np.repeat(q, 2)[::2]
    es = np.repeat(eta, 2)[::2]
    ts = tau.copy()
    ts.flags.writeable = False
    got, want = robot.eta_dot_derivatives(qs, es, ts), ref(q, eta, tau)
    for x, y in zip(_blocks(got), _blocks(want)):
        assert _rel(x, y) < TOL


def test_theta_index_exactly_with_a_rotation(omni, diff):
    """The heading's tangent direction is required for S₀ R_b(θ) and refused without R_b."""
    from mmdyn.exceptions import MmdynError
    from mmdyn.fast import CompiledDerivatives

    with pytest.raises(MmdynError, match="theta_index"):
        CompiledDerivatives(omni.dynamics.fast)
    with pytest.raises(MmdynError, match="theta_index"):
        CompiledDerivatives(diff.dynamics.fast, 2)
