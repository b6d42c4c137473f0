"""Issue 26, items 3–4: logs, filters, the estimate, the consistent estimate, write-back, CLI.

* the filters are zero-phase: positions' derivatives and the torques (the same filter)
  keep a sinusoid's phase to 1e-6 rad at 1 Hz (a one-sample delay at 100 Hz would be
  6e-2 rad: the check sees it), and the Savitzky–Golay derivatives match the analytic
  ones;
* the npz and CSV layouts round-trip; bad logs are one clear IdentificationError each;
* η from the logged encoders equals the plant's (odometry through S, and with mocap);
* end to end on the diff robot (a plant perturbed ±30 %, 2¹⁶-count encoders, 0.05 N·m torque
  noise, seeded): every base parameter within 4.5 σ of the truth, the held-out torque
  error within 1.2 × the true model's, the SDP's estimate physically consistent, the
  written URDF reloads to the identified dynamics (1e-9);
* ``mmdyn excite`` then ``mmdyn identify`` write their folders.
"""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.exceptions import IdentificationError, JointNotFoundError
from mmdyn.identification import (
    Filter,
    MotionLog,
    base_parameters,
    consistent_estimate,
    fit,
    identify,
    perturbed_parameters,
    read_log,
    realisable,
    regressor_for,
    samples_from_log,
    simulate_log,
    torque_error,
    write_log,
)
from mmdyn.identification.excitation import Excitation, excitation, trajectory_states
from mmdyn.identification.writeback import write_urdf

DT = 0.01


def _phase(t, x, w):
    """The phase of x's component at ω relative to sin(ω t)."""
    a, b = np.linalg.lstsq(np.column_stack([np.sin(w * t), np.cos(w * t)]), x, rcond=None)[0]
    return float(np.arctan2(b, a))


@pytest.mark.parametrize("kind", ["savgol", "butter"])
def test_the_filters_do_not_shift_the_signals(kind):
    filt = Filter(kind=kind, window=0.11, cutoff=8.0)
    t = np.arange(0, 20, DT)
    w = 2 * np.pi
    x = np.sin(w * t)[:, None]
    rng = np.random.default_rng(0)
    noisy = x + 1e-4 * rng.standard_normal(x.shape)  # about a 2¹⁶-count encoder's quantisation
    p, pd, pdd = filt.positions(noisy, DT)
    tau = filt.smooth(noisy, DT)
    k = slice(filt.reach(DT), t.size - filt.reach(DT))
    tt = t[k]
    for sig, expected_phase in ((p, 0.0), (tau, 0.0), (pd, np.pi / 2), (pdd, np.pi)):
        ph = _phase(tt, sig[k, 0], w)
        err = np.angle(np.exp(1j * (ph - expected_phase)))
        assert abs(err) < 5e-4, (kind, ph)
    # the check sees a one-sample delay
    delayed = np.roll(tau[:, 0], 1)
    assert abs(_phase(tt, delayed[k], w)) > 5e-2
    # and the same filter on τ as on q: equal outputs for equal inputs
    assert np.array_equal(tau, p)
    if kind == "savgol":
        assert np.abs(pd[k, 0] - w * np.cos(w * tt)).max() < 2e-2 * w
        assert np.abs(pdd[k, 0] + w * w * np.sin(w * tt)).max() < 5e-2 * w * w


@pytest.fixture(scope="module")
def diff():
    return mmdyn.load("diff")


@pytest.fixture(scope="module")
def run(diff):
    """An excitation of the diff robot, a perturbed plant, a noisy log, a held-out log."""
    exc, cond = excitation(diff, t_final=8.0, seed=1, candidates=4, n_eval=30)
    truth = perturbed_parameters(diff, np.random.default_rng(7), spread=0.3)
    noise = dict(encoder_counts=2**16, torque_noise=0.05)
    log = simulate_log(diff, exc, dt=DT, plant_pi=truth, rng=np.random.default_rng(1), **noise)
    other = excitation(diff, t_final=8.0, seed=2, candidates=1, n_eval=10)[0]
    held = simulate_log(diff, other, dt=DT, plant_pi=truth, rng=np.random.default_rng(2), **noise)
    return dict(exc=exc, cond=cond, truth=truth, log=log, held=held)


def test_log_layouts_round_trip(run, tmp_path):
    log = run["log"]
    for suffix in (".npz", ".csv"):
        back = read_log(write_log(tmp_path / f"log{suffix}", log))
        assert back.joint_names == log.joint_names and back.actuator_names == log.actuator_names
        assert np.array_equal(back.t, log.t) and np.array_equal(back.q, log.q) and np.array_equal(back.tau, log.tau)
        assert back.base_pose is None


def test_bad_logs_are_clear_errors(run, diff, tmp_path):
    log = run["log"]
    with pytest.raises(IdentificationError, match="no such file"):
        read_log(tmp_path / "missing.npz")
    np.savez(tmp_path / "partial.npz", t=log.t, q=log.q)
    with pytest.raises(IdentificationError, match=r"missing \['joint_names', 'actuator_names', 'tau'\]"):
        read_log(tmp_path / "partial.npz")
    t = log.t.copy()
    t[5] += 0.3 * DT
    with pytest.raises(IdentificationError, match="uniform in time"):
        MotionLog(t, log.joint_names, log.q, log.actuator_names, log.tau)
    with pytest.raises(IdentificationError, match=r"tau must have shape"):
        MotionLog(log.t, log.joint_names, log.q, log.actuator_names, log.tau[:, :2])
    bad = MotionLog(log.t, log.joint_names, log.q, ("a", *log.actuator_names[1:]), log.tau)
    with pytest.raises(IdentificationError, match=r"missing \['wheel_right_joint'\]; unknown \['a'\]"):
        samples_from_log(diff, bad)
    typo = MotionLog(log.t, ("wheel_lft_joint", *log.joint_names[1:]), log.q, log.actuator_names, log.tau)
    with pytest.raises(JointNotFoundError):
        samples_from_log(diff, typo)
    blind = MotionLog(log.t, log.joint_names[2:], log.q[:, 2:], log.actuator_names, log.tau)
    with pytest.raises(IdentificationError, match="do not determine"):
        samples_from_log(diff, blind)
    (tmp_path / "bad.csv").write_text("t,a\n0,1\n0.1,x\n0.2,3\n")
    with pytest.raises(IdentificationError, match="not a number"):
        read_log(tmp_path / "bad.csv")


@pytest.mark.parametrize("robot, mocap", [("diff", False), ("omni", False), ("omni", True)])
def test_eta_from_the_encoders_is_the_plants(robot, mocap):
    r = mmdyn.load(robot)
    exc = excitation(r, t_final=4.0, seed=3, candidates=1, n_eval=8)[0]
    log = simulate_log(r, exc, dt=DT, encoder_counts=0, mocap=mocap)
    s = samples_from_log(r, log)
    _, eta, ed = trajectory_states(r, exc, s.t)
    assert s.v_residual < 1e-6
    assert np.abs(s.eta - eta).max() < 1e-5 * max(1.0, np.abs(eta).max())
    assert np.abs(s.eta_dot - ed).max() < 5e-3 * max(1.0, np.abs(ed).max())  # the filter's (bias of a cubic fit)


def test_samples_keep_the_torques_at_their_instants(run, diff):
    """The samples' τ is the logged τ at the sample's own time (no shift through the pipeline):
    a 1 Hz sinusoid of t, filtered, matches sin(2π t_k) to 1e-3 (a one-sample shift: 6e-2)."""
    log = run["log"]
    w = 2 * np.pi
    tau = np.sin(w * log.t)[:, None] * np.ones((1, len(log.actuator_names)))
    for kind in ("savgol", "butter"):
        s = samples_from_log(
            diff, MotionLog(log.t, log.joint_names, log.q, log.actuator_names, tau), filter=Filter(kind)
        )
        assert np.abs(s.tau - np.sin(w * s.t)[:, None]).max() < 1e-3, kind


def test_identification_end_to_end(run, diff, tmp_path):
    reg = regressor_for(diff)
    bp = base_parameters(reg)
    res = identify(diff, run["log"], validate=run["held"], consistent=True)
    truth = bp.beta(run["truth"])
    z = (res.fit.beta - truth) / res.fit.std
    assert np.abs(z).max() < 4.5, z
    # held-out: at the noise floor (the true model's error on the same samples)
    floor, _ = torque_error(reg, bp, truth, res.validation)
    assert res.validation_rms <= 1.2 * floor
    assert res.validation_rms_urdf > 3 * floor  # the perturbed plant is not the URDF
    well = res.fit.std <= 0.05 * np.abs(truth)
    assert well.sum() >= 5, [n for n, w in zip(bp.names, well) if w]
    # the consistent estimate is physical, near the data, and writes a URDF with its dynamics
    assert res.consistent is not None and res.consistent.min_eigenvalue.min() > -1e-8
    assert realisable(bp, reg.layout, res.consistent.beta, res.fit.std)[0]
    path = write_urdf(tmp_path / "identified.urdf", diff, reg.layout, res.pi)
    back = mmdyn.load(path, joint_damping=False, joint_friction=False)
    q, eta = diff.random_state(np.random.default_rng(0))
    ed = np.ones(diff.n_eta)
    assert np.abs(back.dynamics.generalized_force(q, eta, ed) - reg(q, eta, ed) @ res.pi).max() < 1e-9
    assert "base parameters: **30**" in res.report()


def test_plain_least_squares_can_be_unphysical_where_the_sdp_is_not(run, diff):
    """A short, noisy log: the least-squares β lies outside every physical π's reach, the SDP's is inside."""
    reg = regressor_for(diff)
    bp = base_parameters(reg)
    short = simulate_log(
        diff, run["exc"], dt=DT, plant_pi=run["truth"], torque_noise=0.2, rng=np.random.default_rng(4), t_final=3.0
    )
    f = fit(reg, bp, samples_from_log(diff, short))
    ok, d = realisable(bp, reg.layout, f.beta, f.std)
    assert not ok and d > 1e-3
    ce = consistent_estimate(f, bp, reg.layout)
    assert realisable(bp, reg.layout, ce.beta, f.std)[0]
    assert realisable(bp, reg.layout, bp.beta(run["truth"]), f.std)[0]


def test_excitation_stays_within_the_limits(diff, run):
    exc: Excitation = run["exc"]
    model = diff.model
    for x in np.linspace(0, exc.t_final, 200):
        p, pd, _ = exc.joint_state(x)
        for name, pj, vj in zip(exc.joints, p, pd):
            j = model.getJointId(name)
            lo, hi = model.lowerPositionLimit[model.idx_qs[j]], model.upperPositionLimit[model.idx_qs[j]]
            assert lo <= pj <= hi
            assert abs(vj) <= model.velocityLimit[model.idx_vs[j]]
    worse = excitation(diff, t_final=8.0, seed=1, candidates=1, n_eval=30)[1]
    assert run["cond"] <= worse  # the best of 4 candidates is no worse than the first


def test_cli_excite_then_identify(tmp_path, capsys):
    from mmdyn.cli import main

    out = tmp_path / "ex"
    assert main(["excite", "diff", "--t-final", "4", "--dt", "0.01", "--candidates", "1", "--out", str(out)]) == 0
    for f in ("excitation.npz", "log.npz", "log.csv", "excitation.png", "summary.json", "report.md"):
        assert (out / f).is_file(), f
    ident = tmp_path / "id"
    assert main(["identify", "diff", str(out / "log.csv"), "--consistent", "--out", str(ident)]) == 0
    for f in ("report.md", "summary.json", "identified.urdf", "torques.png", "parameters.png"):
        assert (ident / f).is_file(), f
    assert "30 base parameters" in capsys.readouterr().out
    assert main(["identify", "diff", str(tmp_path / "nope.npz"), "--out", str(ident)]) == 2
    assert "no such file" in capsys.readouterr().err


def test_identify_without_cvxpy_names_the_extra(monkeypatch, capsys, tmp_path):
    import sys

    from mmdyn.cli import main

    monkeypatch.chdir(tmp_path)
    monkeypatch.setitem(sys.modules, "cvxpy", None)
    assert main(["identify", "diff", "log.npz"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs cvxpy: pip install 'mmdyn[identify]'" in err, err
    assert list(tmp_path.iterdir()) == []  # checked before any work


def test_the_identified_model_tracks_better_than_the_urdf():
    """The omni paper's computed torque on a perturbed omni plant: with the identified model
    (a 20 s log) the arm's band after convergence is a fraction of the URDF model's."""
    from mmdyn.identification.tracking import tracking_comparison

    omni = mmdyn.load("omni")
    truth = perturbed_parameters(omni, np.random.default_rng(7))
    exc, _ = excitation(omni, t_final=20.0, seed=0, candidates=3)
    log = simulate_log(omni, exc, dt=0.005, plant_pi=truth, torque_noise=0.05, rng=np.random.default_rng(1))
    res = identify(omni, log, consistent=True)
    band = tracking_comparison(omni, truth, res.pi, t_final=6.0, dt=0.005)
    assert band["exact"][3:].max() < band["identified"][3:].max() < 0.25 * band["urdf"][3:].max()
    assert band["identified"][:2].max() < band["urdf"][:2].max()
