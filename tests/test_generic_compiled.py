"""The generic laws' compiled kernels (mmdyn.fast.laws) and the compiled closed loop.

(a) kernel law = numpy law (≤ 1e-12) at seeded random states; (b) the compiled closed loop
gives the general (Python) loop's run (≤ 1e-12); (c) the run took the compiled path
(``result.meta["loop"]``); the papers' controllers run the same two kernels (ids 0, 1).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.apps.track.track import _controller, arm_references, base_path
from mmdyn.control import Controller
from mmdyn.control.generic import ArmLeaderFollower, HolonomicComputedTorque
from mmdyn.fast.laws import LAWS, holonomic_law, leader_follower_law
from mmdyn.papers.diff import DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.papers.diff.reference import ArmGeometry
from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
from mmdyn.simulation import simulate

SKID = Path(__file__).parent / "data" / "skid_arm.urdf"


def _load(name: str):
    where = {
        "tiago": ("tiago", {"actuators": "all"}),  # every moving joint driven (its hand: 15 motors for 48 joints)
        "tiago_pro": ("tiago_pro", {"base": "mecanum"}),
        "tiago_pro_body": ("tiago_pro", {"base": "mecanum", "base_velocity": "body"}),
        "skid": (SKID, {"base": "skid"}),
        "diff": ("diff", {}),
        "omni": ("omni", {}),
        "omni_body": ("omni", {"base_velocity": "body"}),
    }[name]
    path = where[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return mmdyn.load(path, **where[1])


_ROBOTS: dict[str, object] = {}


def robot_named(name):
    if name not in _ROBOTS:
        _ROBOTS[name] = _load(name)
    return _ROBOTS[name]


def _track_law(robot):
    """The controller ``mmdyn track`` runs, its reference tabulated on a 0.2 s grid."""
    law, ref, _ = _controller(robot, base_path("lemniscate"), arm_references(robot))
    return law, ref


@pytest.mark.parametrize("name", ["tiago", "tiago_pro", "tiago_pro_body", "skid", "diff", "omni", "omni_body"])
def test_kernel_law_equals_the_numpy_law_at_random_states(name):
    robot = robot_named(name)
    law, _ = _track_law(robot)
    times = np.arange(201) * 1e-3
    law.prepare(times)
    assert law.law_kernel in (holonomic_law, leader_follower_law)
    rng = np.random.default_rng(1100 + len(name))
    worst = 0.0
    for _ in range(20):
        q, eta = robot.random_state(rng)
        t = float(times[rng.integers(0, times.size)])
        numpy_a = law.acceleration(t, q, eta)  # the readable reference (the class's own method)
        kernel_a = Controller.acceleration(law, t, q, eta)  # the compiled law on the same inputs
        assert numpy_a.shape == kernel_a.shape == (robot.n_eta,)
        worst = max(worst, float(np.max(np.abs(kernel_a - numpy_a) / np.maximum(1.0, np.abs(numpy_a)))))
    assert worst <= 1e-12, worst


def test_the_papers_gains_on_the_generic_controllers_give_the_papers_controllers_exactly():
    omni = robot_named("omni")
    ref = omni_paper_reference()
    g, p = HolonomicComputedTorque(omni, ref), OmniComputedTorque(omni, ref)
    diff = robot_named("diff")
    gains = DiffGains.paper("circle")
    dref = diff_paper_reference("circle", ArmGeometry.from_robot(diff))
    lf = ArmLeaderFollower(
        diff, dref, base_kp=gains.kp[:2], base_k=gains.k[:3], arm_kp=gains.k[3:], arm_kd=gains.kp[2:]
    )
    dl = DiffLeaderFollower(diff, dref, gains)
    rng = np.random.default_rng(7)
    for robot, a, b in ((omni, g, p), (diff, lf, dl)):
        assert a.law_kernel is b.law_kernel  # one kernel per law kind, one gain layout
        for x, y in zip(a.law_params, b.law_params):
            np.testing.assert_array_equal(x, y)
        for _ in range(5):
            q, eta = robot.random_state(rng)
            t = float(rng.uniform(0, 10))
            np.testing.assert_array_equal(Controller.acceleration(a, t, q, eta), b.acceleration(t, q, eta))


@pytest.mark.parametrize("name", ["tiago", "tiago_pro", "skid"])
def test_compiled_closed_loop_equals_the_general_loop(name):
    robot = robot_named(name)
    law, ref = _track_law(robot)
    s0 = ref(0.0)
    q0 = robot.configuration(s0.q[0] + 0.05, s0.q[1] - 0.05, s0.q[2] + 0.05, s0.q[3:] + 0.02)
    kw = dict(t_final=0.15, dt=1e-3, q0=q0, eta0=s0.eta)
    fast = simulate(robot, law, **kw)
    slow = simulate(robot, law, closed_loop=False, **kw)
    assert fast.meta.get("loop") == "compiled"  # (c) the run took the compiled closed loop
    assert "loop" not in slow.meta
    compiled = law.compiled()
    assert compiled is not None and LAWS.index(compiled[0]) == (0 if robot.base_kind == "mecanum" else 1)
    for field in ("x", "q", "eta", "tau", "tau_cmd"):
        a, b = np.asarray(getattr(fast, field)), np.asarray(getattr(slow, field))
        scale = np.maximum(1.0, np.abs(b))
        assert np.max(np.abs(a - b) / scale) <= 1e-12, (field, float(np.max(np.abs(a - b) / scale)))
    # the run moved: the comparison is not of two resting states
    assert float(np.abs(np.asarray(fast.eta)[-1] - np.asarray(fast.eta)[0]).max()) > 1e-3


def test_the_papers_controllers_run_the_generic_kernels():
    omni, diff = robot_named("omni"), robot_named("diff")
    p = OmniComputedTorque(omni, omni_paper_reference())
    dref = diff_paper_reference("circle", ArmGeometry.from_robot(diff))
    d = DiffLeaderFollower(diff, dref, DiffGains.paper("circle"))
    for law in (p, d):
        law.prepare(np.arange(11) * 1e-3)
    assert p.compiled()[0] is holonomic_law and d.compiled()[0] is leader_follower_law
    assert LAWS.index(p.compiled()[0]) == 0 and LAWS.index(d.compiled()[0]) == 1


def test_casters_stay_on_the_general_loop():
    """TIAGo Dual (rolling casters) has no compiled reduction: its run is the Python loop."""
    robot = _load_dual()
    law, ref = _track_law(robot)
    law.prepare(np.arange(3) * 1e-3)
    assert robot.compiled is None  # no compiled reduction: fast.closed_loop refuses the law
    s0 = ref(0.0)
    res = simulate(robot, law, t_final=2e-3, dt=1e-3, q0=robot.configuration(*s0.q[:3], s0.q[3:]), eta0=s0.eta)
    assert "loop" not in res.meta


def _load_dual():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return mmdyn.load("tiago_dual", actuators="all")
