"""The fast simulation path gives the reference path's results (benchmarks are not tests:
nothing here asserts a time; `mmdyn bench` measures)."""

from __future__ import annotations

import numpy as np
import pytest

from mmdyn.cases.registry import scenario
from mmdyn.fast import FastZOHStep
from mmdyn.perf import StraightModel, reference_run
from mmdyn.simulation import TreeCoordinates, simulate
from mmdyn.simulation.step import StateRate, ZOHStep

from .helpers import random_states


@pytest.mark.parametrize("case,t_final", [("omni", 2.0), ("diff-circle", 0.5)])
def test_simulation_path_equals_the_straightforward_reference(case, t_final):
    scn = scenario(case)
    fast = simulate(scn.robot, scn.controller(), t_final=t_final, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)
    ref = reference_run(
        scn.robot, scn.controller(model=StraightModel(scn.robot)), t_final=t_final, dt=scn.dt, q0=scn.q0, eta0=scn.eta0
    )
    for mine, theirs in ((fast.x, ref["x"]), (fast.eta, ref["eta"]), (fast.tau, ref["tau"])):
        assert mine.shape == theirs.shape
        assert np.abs(mine - theirs).max() <= 1e-12 * max(1.0, np.abs(theirs).max())
    # and the run really moved: the comparison is not between two resting robots
    assert np.abs(fast.x[-1] - fast.x[0]).max() > 1e-2


@pytest.mark.parametrize("name", ["diff", "omni", "omni_body", "tiago"])
def test_fast_step_equals_the_reference_step(robots, name):
    robot = robots[name]
    _assert_steps_agree(robot, ZOHStep(StateRate(robot), 1e-3), FastZOHStep(robot, 1e-3), seed=8, steps=20)


def _assert_steps_agree(robot, ref, fast, seed: int, steps: int) -> None:
    """From 3 random states with random held torques, ``steps`` steps of each agree to 1e-12."""
    coords = TreeCoordinates(robot)
    rng = np.random.default_rng(seed)
    for q, eta in random_states(robot, 3, seed=seed + 1, velocity_scale=0.2):
        tau = 0.05 * rng.standard_normal(robot.nu)
        a = b = np.concatenate([coords.from_q(q), eta])
        for _ in range(steps):
            a, b = ref(a, tau), fast(b, tau)
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_the_controller_and_the_first_stage_share_one_evaluation(omni):
    """Computed torque and RK4's first stage at the same state: one crba + rnea, not two."""
    scn = scenario("omni")
    robot = scn.robot
    step = FastZOHStep(robot, scn.dt)
    ctl = scn.controller()
    s = np.concatenate([TreeCoordinates(robot).from_q(scn.q0), scn.eta0])
    q = step.q_of(s)
    tau = ctl(0.0, q, s[step.nx :])
    key = robot.dynamics.fast.scratch().key
    assert key == (q.tobytes(), s[step.nx :].tobytes())
    calls = []
    import pinocchio as pin

    original = pin.crba
    try:
        pin.crba = lambda *a: (calls.append(1), original(*a))[1]
        step(s, tau)
    finally:
        pin.crba = original
    assert len(calls) == 3  # stages 2-4 only


@pytest.mark.parametrize("case,t_final,limits", [("omni", 2.0, None), ("omni", 2.0, 0.5), ("diff-circle", 0.5, 5.0)])
def test_compiled_closed_loop_equals_the_general_loop(case, t_final, limits):
    scn = scenario(case)
    lim = None if limits is None else [limits] * scn.robot.nu

    def run(closed_loop):
        return simulate(
            scn.robot,
            scn.controller(limits=lim),
            t_final=t_final,
            dt=scn.dt,
            q0=scn.q0,
            eta0=scn.eta0,
            closed_loop=closed_loop,
        )

    fast, general = run(None), run(False)
    assert fast.meta.get("loop") == "compiled" and general.meta.get("loop") is None
    for f in ("x", "q", "eta", "tau", "tau_cmd"):
        a, b = getattr(fast, f), getattr(general, f)
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(b).max()), f
    if limits is not None:  # saturation really acted
        assert np.abs(fast.tau).max() == pytest.approx(limits) and np.abs(fast.tau_cmd).max() > limits


def test_compiled_closed_loop_reports_divergence():
    import mmdyn
    from mmdyn.papers.omni import OmniComputedTorque, OmniGains, omni_paper_reference

    scn = scenario("omni")
    ctl = OmniComputedTorque(scn.robot, omni_paper_reference(), gains=OmniGains(kp=1e7, kd=1e4))
    with pytest.raises(mmdyn.SimulationDivergedError, match=r"diverged at t = "):
        simulate(scn.robot, ctl, t_final=1.0, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)


def test_kernel_cache_modules_are_listed_and_refreshed(tmp_path):
    """Every module with kernels is hashed, and a changed one drops the cached kernels."""
    import re
    from pathlib import Path

    import mmdyn
    from mmdyn.fast.cache import KERNEL_MODULES, refresh

    root = Path(mmdyn.__file__).parent / "fast"  # the only package with kernels (tests/test_fast_boundary.py)
    decorated = re.compile(r"^@kernel\b", re.MULTILINE)
    using = {p.relative_to(root).as_posix() for p in root.rglob("*.py") if decorated.search(p.read_text("utf-8"))}
    assert using == set(KERNEL_MODULES)
    # a toy package: two kernel modules with cached files, and an unrelated cache file
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "k.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 1\n")
    for d, name in (
        (tmp_path / "a", "k._f-3.py311.nbi"),
        (tmp_path / "a", "k._f-3.py311.1.nbc"),
        (tmp_path, "b._g-1.py311.nbi"),
        (tmp_path, "other._h-1.py311.nbi"),
    ):
        (d / "__pycache__").mkdir(exist_ok=True)
        (d / "__pycache__" / name).write_text("")
    mods = ("a/k.py", "b.py")
    assert refresh(tmp_path, mods)  # first look: records the sources (and clears)
    assert not list((tmp_path / "a" / "__pycache__").glob("*.nb?"))
    (tmp_path / "a" / "__pycache__" / "k._f-3.py311.nbi").write_text("")
    assert not refresh(tmp_path, mods)  # unchanged sources: the cache stays
    assert (tmp_path / "a" / "__pycache__" / "k._f-3.py311.nbi").exists()
    (tmp_path / "b.py").write_text("y = 2\n")  # a callee changes
    assert refresh(tmp_path, mods)
    assert not (tmp_path / "a" / "__pycache__" / "k._f-3.py311.nbi").exists()
    assert (tmp_path / "__pycache__" / "other._h-1.py311.nbi").exists()  # not ours: kept


def test_benchmark_runs_and_reports_against_the_targets():
    """A smoke run of one case (no timing asserted: only that every number is there and sane)."""
    from mmdyn.perf.bench import bench_case, format_table, format_targets

    c = bench_case("diff-5ms", repeat=1)
    for key in (
        "a_reference_step_us",
        "b_mmdyn_step_us",
        "c_bare_pinocchio_step_us",
        "b_over_a",
        "b_over_c",
        "b_full_run_s",
        "real_time_factor",
        "bare_calls_real_time_factor",
    ):
        assert np.isfinite(c[key]) and c[key] > 0, key
    assert c["steps"] == 4000  # (no comparison of two timings: the machine is shared)
    # the marks follow the numbers
    fake = dict(c, b_full_run_s=1.5, real_time_factor=40.0, bare_calls_real_time_factor=120.0, b_over_c=1.5)
    line = format_targets({"cases": [fake]}).splitlines()[1]
    assert line == "  diff-5ms: 1.50 s ✗, 40× ✗ (the bare calls alone allow 120×), b/c 1.50 ✓"
    assert "| diff-5ms (20 s at 5 ms) | 4000 |" in format_table({"machine": "m", "cases": [c]})


@pytest.fixture(scope="module")
def omni_perturbed():
    """The omni robot with every body's mass and inertia 10 % off (signs seeded)."""
    import mmdyn
    from mmdyn.cases.perturb import perturbed_params

    robot = scenario("omni").robot
    return mmdyn.load("omni", params=perturbed_params(robot)[0])


def test_a_perturbed_copy_has_the_same_structure_and_a_fast_step(omni, diff, omni_perturbed):
    from mmdyn.fast import same_structure
    from mmdyn.fast import step_for as fast_step_for

    assert same_structure(omni, omni_perturbed) and not same_structure(omni, diff)
    import pinocchio as pin

    q = omni.neutral()
    assert not np.allclose(pin.crba(omni.model, omni.model.createData(), q),
                           pin.crba(omni_perturbed.model, omni_perturbed.model.createData(), q))  # fmt: skip
    step = fast_step_for(omni, omni_perturbed, 1e-3)
    assert isinstance(step, FastZOHStep) and step.robot is omni_perturbed
    assert fast_step_for(omni, diff, 1e-3) is None  # another robot: the general step
    # it integrates the plant's dynamics, with the robot's kinematics: as the reference step does
    _assert_steps_agree(omni, ZOHStep(StateRate(omni, omni_perturbed), 1e-3), step, seed=3, steps=10)


@pytest.mark.parametrize("which", ["model", "plant"])
def test_compiled_closed_loop_with_a_model_error_equals_the_general_loop(omni_perturbed, which):
    """Model-error studies (a perturbed controller model, or a perturbed plant) take the compiled loop too."""
    scn = scenario("omni")
    kw = {"plant": omni_perturbed} if which == "plant" else {}
    ctl_model = omni_perturbed if which == "model" else None

    def run(closed_loop):
        return simulate(scn.robot, scn.controller(model=ctl_model), t_final=2.0, dt=scn.dt, q0=scn.q0,
                        eta0=scn.eta0, closed_loop=closed_loop, **kw)  # fmt: skip

    fast, general = run(None), run(False)
    nominal = simulate(scn.robot, scn.controller(), t_final=2.0, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)
    assert fast.meta.get("loop") == "compiled" and general.meta.get("loop") is None
    for f in ("x", "eta", "tau", "tau_cmd"):
        a, b = getattr(fast, f), getattr(general, f)
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(b).max()), f
    assert np.abs(fast.tau - nominal.tau).max() > 1e-3  # the model error really acted


def test_kernel_cache_follows_numba_cache_dir(tmp_path, monkeypatch):
    """With NUMBA_CACHE_DIR set numba caches elsewhere: the stale-kernel refresh and the
    first-use check look there too (numba's folder name: dir name + sha1 of its path)."""
    import hashlib
    import os

    from mmdyn.fast.cache import cache_dirs, compiled_on_disk, refresh

    pkg = tmp_path / "fast"  # a kernel folder like mmdyn/fast
    pkg.mkdir()
    (pkg / "step.py").write_text("x = 1\n")
    user = tmp_path / "numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(user))
    folder = os.path.abspath(pkg)
    where = user / f"fast_{hashlib.sha1(folder.encode()).hexdigest()}"
    assert cache_dirs(pkg / "step.py")[-1] == where
    assert not compiled_on_disk(pkg)
    where.mkdir(parents=True)
    (where / "step._stage-1.py311.nbi").write_text("")
    assert compiled_on_disk(pkg)
    refresh(pkg, ("step.py",))  # first look records the sources (and clears)
    assert not compiled_on_disk(pkg)
    (where / "step._stage-1.py311.nbi").write_text("")
    assert not refresh(pkg, ("step.py",))
    (pkg / "step.py").write_text("x = 2\n")
    assert refresh(pkg, ("step.py",)) and not (where / "step._stage-1.py311.nbi").exists()
