"""Issue 28: the branches of ``mmdyn.identification``, ``mmdyn.cases`` and ``mmdyn.papers``
that the rest of the suite leaves out — bad logs and options (one clear error each, naming
the problem and the fix), the SDP's solver fall-backs, the cases' defaults and the papers'
small helpers.  Tiny logs and no simulation longer than a few seconds: the file runs fast.
"""

from __future__ import annotations

import sys
import types

import numpy as np
import pytest

import mmdyn
from mmdyn.exceptions import (
    DimensionError,
    GainError,
    IdentificationError,
    MmdynError,
    ParameterError,
    TrajectoryError,
    UnsupportedOperationError,
)
from mmdyn.identification import MotionLog, read_log, write_log

DT = 0.01


@pytest.fixture(scope="module")
def diff():
    return mmdyn.load("diff")


@pytest.fixture(scope="module")
def omni():
    return mmdyn.load("omni")


def _tiny(n=5, **kw):
    t = np.arange(n) * DT
    args = dict(t=t, joint_names=("a",), q=np.zeros((n, 1)), actuator_names=("m",), tau=np.zeros((n, 1)))
    args.update(kw)
    return args


# ----------------------------------------------------------------------------- log.py
def test_motion_log_rejects_bad_samples():
    with pytest.raises(IdentificationError, match=r"t must be a vector of at least 3 samples, got shape \(2,\)"):
        MotionLog(**_tiny(2))
    q = np.zeros((5, 1))
    q[2, 0] = np.nan
    with pytest.raises(IdentificationError, match=r"q has a non-finite value at sample 2 \(t = 0.02 s\)"):
        MotionLog(**_tiny(q=q))
    t = np.arange(5) * DT
    t[3] = np.inf
    with pytest.raises(IdentificationError, match="t has non-finite values"):
        MotionLog(**_tiny(t=t))
    t = np.array([0.0, 0.01, 0.02, 0.015, 0.04])
    with pytest.raises(IdentificationError, match=r"t must increase strictly; sample 3 \(t = 0.015 s\) does not"):
        MotionLog(**_tiny(t=t))
    with pytest.raises(IdentificationError, match=r"joint_names has duplicates: \['a', 'a'\]"):
        MotionLog(**_tiny(joint_names=("a", "a"), q=np.zeros((5, 2))))
    named = MotionLog(**_tiny(), source="run.npz")
    assert named.dt == pytest.approx(DT, rel=1e-12)
    with pytest.raises(IdentificationError, match=r"log \(run.npz\): q must have shape \(5, 1\)"):
        MotionLog(**_tiny(q=np.zeros((5, 2))), source="run.npz")


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_logs_with_a_base_pose_round_trip(tmp_path, suffix):
    rng = np.random.default_rng(3)
    pose = rng.standard_normal((5, 3))
    log = MotionLog(**_tiny(q=rng.standard_normal((5, 1)), tau=rng.standard_normal((5, 1))), base_pose=pose)
    back = read_log(write_log(tmp_path / f"log{suffix}", log))
    assert np.array_equal(back.base_pose, pose)
    assert np.array_equal(back.q, log.q) and np.array_equal(back.tau, log.tau)
    # a window keeps its part of the pose
    assert np.array_equal(back.window(1, 4).base_pose, pose[1:4])


def test_write_log_wants_npz_or_csv(tmp_path):
    with pytest.raises(IdentificationError, match=r"log.txt: give a .npz or .csv path"):
        write_log(tmp_path / "log.txt", MotionLog(**_tiny()))


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,a,tau:m\n0,1,2\n0.01,1,2\n", "a header line and at least 3 samples are needed"),
        ("time,a,tau:m\n0,1,2\n0.01,1,2\n0.02,1,2\n", r"the first column must be 't' \(s\); the header is \['time'"),
        ("t,a,tau:m\n0,1\n0.01,1\n0.02,1\n", r"every row must have 3 values \(the header's columns\)"),
        # one short row among good ones: named by its line before any value is parsed
        ("t,a,tau:m\n0,1,0\n0.01,1\n0.02,1,0\n0.03,1,0\n", r"every row must have 3 values .*; line 3 has 2"),
        ("t,a,tau:m\n0,1,0\n\n\n\n", r"a header line and at least 3 samples are needed"),
        ("t,a,tau:m,base_y,base_x\n" + "".join(f"{k / 100},1,2,3,4\n" for k in range(3)), "give all of base_x"),
        ("t,a,b\n" + "".join(f"{k / 100},1,2\n" for k in range(3)), r"no torque column; name them tau:<actuator>"),
    ],
)
def test_bad_csv_logs_are_clear_errors(tmp_path, text, message):
    p = tmp_path / "log.csv"
    p.write_text(text)
    with pytest.raises(IdentificationError, match=message):
        read_log(p)


def test_an_unreadable_npz_is_a_clear_error(tmp_path):
    p = tmp_path / "log.npz"
    p.write_bytes(b"not a zip archive at all")
    with pytest.raises(IdentificationError, match=r"not a readable npz file .*give an .npz or .csv log"):
        read_log(p)


# ----------------------------------------------------------------------------- samples.py
@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(kind="kalman"), r"filter kind 'kalman': use 'savgol' \(Savitzky–Golay\) or 'butter'"),
        (dict(kind="savgol", order=9), r"Savitzky–Golay: order 9 in \[2, 6\]"),
        (dict(kind="butter", cutoff=80.0), r"the cut-off 80 Hz must lie below the Nyquist frequency 50 Hz"),
    ],
)
def test_bad_filter_options(kw, message):
    from mmdyn.identification import Filter

    with pytest.raises(IdentificationError, match=message):
        Filter(**kw).check(DT, 1000)


def test_filter_longer_than_the_log_and_bad_stride(diff):
    from mmdyn.identification import Filter, samples_from_log

    with pytest.raises(
        IdentificationError, match=r"the log \(5 samples at 0.01 s\) is shorter than the filter's reach"
    ):
        Filter().check(DT, 5)
    n = 200
    log = MotionLog(
        np.arange(n) * DT, tuple(diff.eta_names[:0]) + _diff_joints(diff), np.zeros((n, 4)),
        diff.actuator_names, np.zeros((n, diff.nu)),
    )  # fmt: skip
    with pytest.raises(IdentificationError, match=r"stride=0: give a whole number of samples ≥ 1"):
        samples_from_log(diff, log, stride=0)
    root = diff.model.names[1]  # the base's multi-DOF joint
    bad = MotionLog(log.t, (root,), np.zeros((n, 1)), log.actuator_names, log.tau)
    with pytest.raises(IdentificationError, match=rf"logged joint '{root}' has \d DOF; log 1-DOF joints' positions"):
        samples_from_log(diff, bad)


def _diff_joints(robot):
    m = robot.model
    return tuple(m.names[j] for j in range(1, m.njoints) if m.nvs[j] == 1)


# ----------------------------------------------------------------------------- base.py
def test_base_parameter_helpers(diff):
    from mmdyn.identification import base_parameters, regressor_for
    from mmdyn.identification.base import _coefficient, from_stack

    reg = regressor_for(diff)
    bp = base_parameters(reg, n_samples=25, seed=4)
    assert bp.rank == 30  # the structure's rank, whatever the (rich enough) sample
    beta = np.arange(1.0, bp.rank + 1)
    pi = bp.lift(beta)
    assert np.allclose(bp.beta(pi), beta, rtol=0, atol=1e-12)
    assert np.all(pi[bp.dependent] == 0)
    lines = bp.table().splitlines()
    assert lines[0] == "30 base parameters (of 50):" and "=" not in "".join(lines[1:])
    assert _coefficient(-1.0) == "-" and _coefficient(1.0) == "" and _coefficient(0.5) == "0.5 "
    with pytest.raises(IdentificationError, match=r"tol=1\.5: give a number in \(0, 1\)"):
        base_parameters(reg, tol=1.5)
    with pytest.raises(IdentificationError, match="the regressor is zero on the sample: nothing moves any parameter"):
        from_stack(np.zeros((6, 3)), ("a", "b", "c"))


# ----------------------------------------------------------------------------- excitation.py
def test_excitation_options_and_condition_number(diff):
    from mmdyn.identification import perturbed_parameters
    from mmdyn.identification.excitation import condition_number, excitation

    assert condition_number(np.array([[1.0, 0.0], [2.0, 0.0]])) == float("inf")
    assert condition_number(np.eye(3)) == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(IdentificationError, match=r"t_final=-1\.0: give a duration > 0 s"):
        excitation(diff, t_final=-1.0)
    with pytest.raises(IdentificationError, match=r"limits_fraction=1\.5: give a number in \(0, 1\]"):
        excitation(diff, limits_fraction=1.5)
    with pytest.raises(IdentificationError, match=r"spread=1\.0: give a fraction in \[0, 1\)"):
        perturbed_parameters(diff, np.random.default_rng(0), spread=1.0)


def test_excitation_centres_limited_joints():
    """A joint with finite limits less than a turn apart swings about their midpoint, within them."""
    from mmdyn.identification.excitation import excitation

    robot = mmdyn.load("tiago_no_hand")
    exc, _ = excitation(robot, t_final=2.0, candidates=1, n_eval=10)
    m = robot.model
    j = m.getJointId("torso_lift_joint")
    lo, hi = m.lowerPositionLimit[m.idx_qs[j]], m.upperPositionLimit[m.idx_qs[j]]
    k = exc.joints.index("torso_lift_joint")
    assert exc.centre[k] == pytest.approx(0.5 * (lo + hi), abs=1e-12)
    p = np.array([exc.joint_state(x)[0][k] for x in np.linspace(0, 2.0, 50)])
    assert lo <= p.min() and p.max() <= hi


# ----------------------------------------------------------------------------- estimate / identify
@pytest.fixture(scope="module")
def short(diff):
    """A 3 s noisy log of the diff robot with mocap, and one wheel slipping."""
    from mmdyn.identification import identify, perturbed_parameters, simulate_log
    from mmdyn.identification.excitation import excitation

    exc, _ = excitation(diff, t_final=4.0, seed=1, candidates=1, n_eval=10)
    truth = perturbed_parameters(diff, np.random.default_rng(7), spread=0.3)
    log = simulate_log(
        diff, exc, dt=DT, plant_pi=truth, torque_noise=0.2, rng=np.random.default_rng(4), mocap=True, t_final=3.0
    )
    q = log.q.copy()
    q[:, log.joint_names.index("wheel_left_joint")] += 0.05 * log.t  # slip: 0.05 rad/s the base does not show
    slipping = MotionLog(log.t, log.joint_names, q, log.actuator_names, log.tau, log.base_pose)
    return dict(exc=exc, truth=truth, log=slipping, res=identify(diff, slipping))


def test_identify_without_the_sdp_notes_slip_and_unphysical_least_squares(short):
    res = short["res"]
    assert res.consistent is None
    assert not res.ls_realisable and res.ls_distance > 1e-3
    text = res.report()
    assert "consistent estimate:" not in text
    assert "the URDF written back is not physically consistent (least squares): use --consistent" in text
    assert "the logged rates disagree with v = S η" in text and "wheel slip" in text
    # the π written back is the least change of the URDF's with E π = β
    assert np.allclose(res.base.E @ res.pi, res.fit.beta, rtol=1e-9, atol=1e-9)


def test_identify_and_fit_reject_bad_input(diff, short):
    from mmdyn.identification import Samples, base_parameters, fit, identify, regressor_for

    with pytest.raises(IdentificationError, match=r"holdout=1\.0: give the held-out fraction of the log, in \(0, 1\)"):
        identify(diff, short["log"], holdout=1.0)
    reg = regressor_for(diff)
    bp = base_parameters(reg)
    q0 = diff.configuration()

    def still(k):
        z = np.zeros((k, diff.n_eta))
        return Samples(np.arange(k) * DT, np.array([q0] * k), z, z.copy(), np.zeros((k, diff.nu)), 0.0)

    with pytest.raises(IdentificationError, match=r"4 equations for 30 base parameters; log longer or sample faster"):
        fit(reg, bp, still(1))
    with pytest.raises(
        IdentificationError,
        match=r"the log never excites \['mx_base_link.* …; move the joints and the base more \(mmdyn excite\)",
    ):
        fit(reg, bp, still(40))


# ----------------------------------------------------------------------------- consistent.py
def test_optional_parameters_get_scales_and_sign_constraints(diff):
    from mmdyn.identification import base_parameters, realisable, regressor_for
    from mmdyn.identification.consistent import parameter_scales

    reg = regressor_for(diff, friction=True, armature=True)
    lay = reg.layout
    s = parameter_scales(lay)
    nom = lay.nominal
    for i in range(lay.n_inertial, lay.n):
        floor = 1e-3 if lay.kinds[i] == "armature" else 1.0
        assert s[i] == max(abs(nom[i]), floor), (i, lay.kinds[i])
    bp = base_parameters(reg)
    ok, d = realisable(bp, lay, bp.beta(nom))
    assert ok and d <= 1e-6
    # a negative friction or armature is not physical: its β is out of reach
    bad = nom.copy()
    k = next(i for i in range(lay.n_inertial, lay.n) if lay.kinds[i] in ("viscous", "coulomb", "armature"))
    bad[k] = -5.0
    ok, d = realisable(bp, lay, bp.beta(bad))
    assert not ok and d > 1e-3


def _fake_solve(status, exc=None):
    def solve(self, *a, **kw):
        if exc is not None:
            raise exc("solver crashed")
        self._status = status

    return solve


def test_sdp_solver_fallbacks(monkeypatch, short):
    import cvxpy as cp

    from mmdyn.identification import consistent_estimate, realisable

    res = short["res"]
    fit, bp, lay = res.fit, res.base, res.regressor.layout
    with pytest.raises(IdentificationError, match=r"prior_std=0: give the prior's relative standard deviation, > 0"):
        consistent_estimate(fit, bp, lay, prior_std=0)
    # Clarabel missing and SCS crashing: the error names the extra to install
    monkeypatch.setattr(cp, "installed_solvers", lambda: ["SCS"])
    monkeypatch.setattr(cp.Problem, "solve", _fake_solve("", cp.error.SolverError))
    with pytest.raises(
        IdentificationError, match=r"SDP was not solved \(solver crashed\).*pip install 'mmdyn\[identify\]'"
    ):
        consistent_estimate(fit, bp, lay)
    monkeypatch.setattr(cp, "installed_solvers", lambda: ["CLARABEL", "SCS"])
    monkeypatch.setattr(cp.Problem, "solve", _fake_solve("unbounded"))
    with pytest.raises(IdentificationError, match=r"SDP was not solved \(unbounded\)"):
        consistent_estimate(fit, bp, lay)
    monkeypatch.setattr(cp.Problem, "solve", _fake_solve("infeasible"))
    with pytest.raises(IdentificationError, match=r"the consistent estimate's SDP: infeasible \(CLARABEL\)"):
        consistent_estimate(fit, bp, lay)
    monkeypatch.setattr(cp.Problem, "solve", _fake_solve("optimal"))  # "optimal" but no value
    with pytest.raises(IdentificationError, match=r"the physical feasibility check did not solve \(optimal\)"):
        realisable(bp, lay, fit.beta)


# ----------------------------------------------------------------------------- writeback / tracking
def test_a_massless_body_is_written_without_inertial(diff, tmp_path):
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    from mmdyn.identification import regressor_for
    from mmdyn.identification.writeback import write_urdf

    reg = regressor_for(diff)
    m = diff.model
    j = m.getJointId("phi2_joint")
    link = next(f.name for f in m.frames if f.type == pin.FrameType.BODY and f.parentJoint == j)
    pi = reg.nominal.copy()
    pi[10 * (j - 1) : 10 * j] = 0.0
    root = ET.parse(write_urdf(tmp_path / "massless.urdf", diff, reg.layout, pi)).getroot()
    links = {el.get("name"): el for el in root.findall("link")}
    assert links[link].find("inertial") is None
    assert (
        links[next(f.name for f in m.frames if f.type == pin.FrameType.BODY and f.parentJoint == j - 1)].find(
            "inertial"
        )
        is not None
    )


def test_tracking_comparison_needs_a_holonomic_base(diff):
    from mmdyn.identification.tracking import tracking_comparison

    pi = np.zeros(3)
    with pytest.raises(IdentificationError, match=r"diff's differential base; .* needs a\s+holonomic base"):
        tracking_comparison(diff, pi, pi)


# ----------------------------------------------------------------------------- cases
def test_a_bare_case_names_every_method_it_lacks():
    from mmdyn.cases.base import Case

    class Bare(Case):
        name = "bare"
        robot_name = "diff"

    c = Bare()
    assert repr(c) == "<Bare 'bare'>"
    calls = {
        "scenario": (),
        "parameters": (),
        "paper_vectors": (),
        "make_gains": ({},),
        "gain_columns": (),
        "gain_array": (None,),
        "metrics": (None, None),
        "row_metrics": (None, None),
        "stability_margin": (None, {}),
        "band_errors": ({},),
        "per_coordinate_band": ({},),
        "error_norms": ({},),
        "run": (None,),
        "printed_model": (None,),
    }
    for method, args in calls.items():
        with pytest.raises(
            UnsupportedOperationError, match=rf"case 'bare' \(Bare\) does not define {method}\(\); a Case"
        ):
            getattr(c, method)(*args)
    assert c.robustness_notes({}) == [] and c.default_limits([2.0, 3.0]) == [2.0, 3.0]


def test_a_gain_that_is_not_a_number():
    from mmdyn.cases import gains, registry

    with pytest.raises(GainError, match=r"gain kp = 'fast' is not a number"):
        registry.get("omni").gains({"kp": "fast"})
    cols = gains.gain_columns("omni")
    assert cols == registry.get("omni").gain_columns() and len(cols) == 12


def test_mpc_case_delegates_to_its_base():
    from mmdyn.cases.mpc import MPCCase

    class Base:
        robot_name, paper_torque_limit, gains_table = "omni", 3.0, "I"

        def scenario(self, robot, **kw):
            return ("scenario", robot, kw["quick"])

        def metrics(self, scn, result, errors):
            return ("metrics", scn, result, errors)

        def band_errors(self, errors):
            return ("band_errors", errors)

        def per_coordinate_band(self, metrics):
            return ("per_coordinate_band", metrics)

        def error_norms(self, errors):
            return ("error_norms", errors)

    c = MPCCase("mpc-x", "an MPC case", Base())
    assert c.robot_name == "omni" and c.default_limits([1.0, 1.0]) == [3.0, 3.0]
    assert c.scenario("r", quick=True) == ("scenario", "r", True)
    assert c.metrics("s", "r") == ("metrics", "s", "r", None)
    assert c.band_errors({"e": 1}) == ("band_errors", {"e": 1})
    assert c.per_coordinate_band({"m": 1}) == ("per_coordinate_band", {"m": 1})
    assert c.error_norms({"e": 2}) == ("error_norms", {"e": 2})
    assert c.verdict({}) == []
    for method, args in (("plan", ()), ("comparisons", (None, None)), ("figures", (None, [], None, None, 0.0))):
        with pytest.raises(UnsupportedOperationError, match=rf"case 'mpc-x' \(MPCCase\) does not define {method}\(\)"):
            getattr(c, method)(*args)


def test_robustness_case_defaults():
    from mmdyn.cases.robustness import RobustnessCase

    seen = {}

    class Base:
        robot_name, paper_torque_limit = "omni", None

        def scenario(self, robot, **kw):
            seen.update(kw)

        def robustness_notes(self, bands):
            return ["base note"]

    c = RobustnessCase(Base(), "robust", t_final=12.0)
    c.scenario(None)
    assert seen["t_final"] == 12.0
    c.scenario(None, quick=True)
    assert seen["t_final"] is None  # quick keeps the base's short run
    assert c.interpretation({"model": (1.0, 1.0, "q1", 0.0)}) == []  # nothing to compare with
    out = c.interpretation({"exact": (0.1, 0.2, "q1", 0.0), "noise": (0.2, 0.2, "q2", 0.0)})
    assert out == ["measurement noise: position band ×2 (0.2 m), angle band ×1 (0.2 rad, worst: q2)", "base note"]


def test_a_bare_scenario_names_what_it_lacks():
    from mmdyn.cases.scenarios import Scenario

    s = Scenario("s", None, None, 0.1, 1.0, 0.5, np.zeros(1), np.zeros(1))
    assert np.array_equal(s.times(3), [0.0, 0.5, 1.0])
    for method in ("controller", "errors", "desired_paths"):
        with pytest.raises(UnsupportedOperationError, match=rf"scenario 's' \(Scenario\) defines no {method}\(\)"):
            getattr(s, method)(*(() if method != "errors" else (None,)))


def test_run_records_and_execute(tmp_path):
    from mmdyn.cases.runs import RunRecord, execute, relative_path

    assert RunRecord("k", "label", skipped="no model").status() == "skipped: no model"
    rec = execute(RunRecord("k", "label"), lambda: 1 / 0, tolerate=True)
    assert rec.status().startswith("failed: ZeroDivisionError: division by zero (<lambda>)") and not rec.ok
    rec = execute(RunRecord("k", "label"), lambda: (_ for _ in ()).throw(MmdynError("diverged")), tolerate=True)
    assert rec.status() == "failed: diverged"
    with pytest.raises(MmdynError, match="diverged"):
        execute(RunRecord("k", "l"), lambda: (_ for _ in ()).throw(MmdynError("diverged")), tolerate=False)
    with pytest.raises(ValueError, match="bad"):
        execute(RunRecord("k", "l"), lambda: (_ for _ in ()).throw(ValueError("bad")), tolerate=False)
    inside, outside = tmp_path / "a" / "x.npz", tmp_path.parent / "y.npz"
    assert relative_path(inside, tmp_path) == "a/x.npz"
    assert relative_path(outside, tmp_path / "a") == str(outside)


def test_context_paper_models_and_observers(tmp_path, monkeypatch):
    import mmdyn.viz
    from mmdyn.cases.outcome import run_paper_models
    from mmdyn.cases.runs import Context

    ctx = Context(tmp_path, progress=False, meshcat=True)
    robot = types.SimpleNamespace(name="fake")

    def missing(r):
        raise ImportError("no casadi")

    assert ctx.paper_model(robot, missing) == (None, "paper model not available (no casadi)")
    robot2 = types.SimpleNamespace(name="fake2")

    def unsupported(r):
        raise NotImplementedError("not printed")

    runs = {}
    scn = types.SimpleNamespace(robot=robot2, name="s")
    assert run_paper_models(ctx, unsupported, scn, runs, make=None) is None
    assert (
        runs["paper"].status() == runs["paper_controller"].status() == "skipped: paper model not available: not printed"
    )
    ctx.note("fake2: paper model not available: not printed")  # a note is kept once
    assert ctx.notes == ["fake: paper model not available (no casadi)", "fake2: paper model not available: not printed"]

    class Down:
        def __init__(self, *a, **kw):
            raise OSError("port in use")

    monkeypatch.setattr(mmdyn.viz, "MeshcatObserver", Down)
    assert ctx.observers() == [] and ctx.observers() == []
    assert ctx.notes[-1] == "--meshcat: no live viewer (OSError: port in use)"
    shut = []

    class Up:
        def __init__(self, robot, open, rate_hz):
            self.args = (robot, open, rate_hz)

        def shutdown(self):
            shut.append(True)

    monkeypatch.setattr(mmdyn.viz, "MeshcatObserver", Up)
    live = Context(tmp_path, meshcat=True)
    first = live.observers()
    assert len(first) == 1 and first[0].args == (None, False, 30.0) and live.observers() == first
    live.close()
    assert shut == [True] and live._observer is None
    assert Context(tmp_path).observers() == []


def test_outcome_helpers(tmp_path, monkeypatch):
    from mmdyn.cases.outcome import g, replay, run_text, save_run, verdict
    from mmdyn.cases.runs import RunRecord

    assert g(None) == "–" and g(True) == "yes" and g(0.0) == "0" and g(2.5e5) == "2.5e+05"
    assert verdict(None) == "n/a" and verdict(False, partly=True) == "partly" and verdict(True) == "agrees"
    failed = RunRecord("k", "l", error="diverged")
    save_run(failed, tmp_path)
    assert failed.files == [] and list(tmp_path.iterdir()) == []
    assert run_text({}, "k", str) == "–" and run_text({"k": failed}, "k", str) == "failed: diverged"
    outcome = types.SimpleNamespace(notes=[], directory=tmp_path, name="n", title="t", extra={})
    result = types.SimpleNamespace(t=np.zeros(2), q=np.zeros((2, 1)))
    monkeypatch.setitem(sys.modules, "mmdyn.viz", None)
    replay(None, outcome, None, result, {})
    assert outcome.notes[-1].startswith("no replay.html: mmdyn.viz is not available")
    monkeypatch.undo()
    import mmdyn.viz

    def no_three(*a, **kw):
        raise ImportError("three.js bundle missing")

    monkeypatch.setattr(mmdyn.viz, "save_replay", no_three)
    replay(None, outcome, None, result, {})
    assert outcome.notes[-1] == "no replay.html: three.js bundle missing" and "replay" not in outcome.extra


def test_resolve_keeps_each_case_once():
    from mmdyn.cases import registry

    assert registry.resolve(["omni", "omni", "diff"]) == ["omni", "diff-circle", "diff-lemniscate", "diff-lissajous"]


# ----------------------------------------------------------------------------- papers
@pytest.mark.parametrize("package", ["mmdyn.papers", "mmdyn.papers.diff", "mmdyn.papers.omni"])
def test_paper_packages_load_lazily(package, monkeypatch):
    import importlib

    mod = importlib.import_module(package)
    with pytest.raises(AttributeError, match=rf"module '{package}' has no attribute 'nope'"):
        mod.nope  # noqa: B018
    assert set(mod._EXPORTS) <= set(dir(mod))
    sub = "omni" if package == "mmdyn.papers" else "reference"
    monkeypatch.delattr(mod, sub, raising=False)
    assert getattr(mod, sub) is sys.modules[f"{package}.{sub}"]


def test_diff_paper_helpers(diff, omni):
    from mmdyn.papers.diff.case import DiffCase
    from mmdyn.papers.diff.control import DiffLeaderFollower, StabilityConditions
    from mmdyn.papers.diff.model import A, PaperDiffModel
    from mmdyn.papers.diff.reference import ArmGeometry, diff_paper_reference
    from mmdyn.papers.omni.control import OmniGains

    with pytest.raises(MmdynError, match=r"no diff paper run 'square': the trajectories are circle, lemniscate"):
        DiffCase("square")
    ref = diff_paper_reference("circle", ArmGeometry.from_robot(diff))
    with pytest.raises(GainError, match=r"gains must be a DiffGains .*got OmniGains"):
        DiffLeaderFollower(diff, ref, OmniGains())
    th = 0.3
    assert np.allclose(A([0, 0, th, 0, 0]), [[np.sin(th), -np.cos(th), 0, 0, 0]], rtol=0, atol=1e-15)
    q, eta = diff.random_state(np.random.default_rng(0))
    assert np.array_equal(PaperDiffModel(diff).v(q, eta), diff.v(q, eta))
    with pytest.raises(ParameterError, match=r"omni: the diff references need the diff paper's parameters"):
        ArmGeometry.from_robot(omni)
    t = np.array([0.0, 1.0])
    assert np.allclose(ref.heading(t).theta, ref(t).q[:, 2], rtol=0, atol=1e-12)
    ee = ref.end_effector(t)
    assert ee.shape == (2, 3) and np.allclose(ee[:, 2], 0.35, atol=1e-9)  # z_ef,d of the circle
    sc = StabilityConditions(
        c30=np.array([-1.0, -1.0, 1.0]), bound31=np.ones(3), norm_e_gamma=np.zeros(3),
        bound31_caption=np.array([1.0, 0.5, 1.0]), norm_e_r=np.array([0.5, 0.8, 0.0]),
    )  # fmt: skip
    assert sc.holds31_caption.tolist() == [True, False, False]


def test_omni_paper_helpers(omni):
    from mmdyn.papers.omni.case import OmniCase
    from mmdyn.papers.omni.control import OmniComputedTorque, OmniGains
    from mmdyn.papers.omni.model import PaperOmniModel
    from mmdyn.papers.omni.reference import JointSpaceReference, omni_paper_reference
    from mmdyn.papers.omni.stability import linear_closed_loop, omni_lyapunov
    from mmdyn.trajectories import Harmonic

    ref = omni_paper_reference()
    assert ref.n == 6
    with pytest.raises(DimensionError, match=r"gains are for 3 coordinates, the robot has 6: give OmniGains"):
        OmniComputedTorque(omni, ref, gains=OmniGains(np.ones(3), np.ones(3), n=3))
    q, eta = omni.random_state(np.random.default_rng(0))
    assert np.array_equal(PaperOmniModel(omni).v(q, eta), omni.v(q, eta))
    with pytest.raises(TrajectoryError, match=r"2 signals for 1 names: give one name per signal"):
        JointSpaceReference([Harmonic.constant(0.0)] * 2, ["x"])
    with pytest.raises(TrajectoryError, match=r"eta_frame must be 'world' or 'body', got 'base'"):
        JointSpaceReference([Harmonic.constant(0.0)], ["x"], eta_frame="base")
    gains = OmniGains.paper()
    with pytest.raises(MmdynError, match=r"the Lyapunov equation \(38\) gave a P that is not positive definite"):
        omni_lyapunov(gains, Q=-np.eye(12))
    A, _, _ = omni_lyapunov(gains)
    z0 = np.linspace(-1, 1, 12)
    t = np.array([0.0, 0.3, 1.1])  # not uniform: one expm per time
    from scipy.linalg import expm

    assert np.allclose(linear_closed_loop(A, z0, t)[2], expm(A * 1.1) @ z0, rtol=1e-12, atol=1e-12)
    assert OmniCase().robustness_notes({"model": (0.1, 0.4, "q1", 0.0)}) == []
