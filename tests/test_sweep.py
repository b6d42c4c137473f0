"""Sweeps and tuning (mmdyn.sweep): Dask vs in-process, resume, bad inputs, tuning limit.

Runs are tiny (omni 1 s at 5 ms, diff 0.2 s at 1 ms) so the file takes seconds; two
tests start a Dask LocalCluster and two run the command line in a subprocess and stop it.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from mmdyn.cases.perturb import PERTURBATION_SEED, perturbed_params
from mmdyn.cli import build_parser, main
from mmdyn.exceptions import (
    FolderBusyError,
    GainError,
    SweepError,
    SweepResumeError,
    UnknownCaseError,
    UnknownParameterError,
)
from mmdyn.sweep import InProcessExecutor, SweepSpec, parse_grid, parse_random, read_rows, run_sweep, tune
from mmdyn.sweep.table import FolderLock, ResultsTable

#: Columns that depend on where/when a run executed, not on what it computed.
VOLATILE = {"wall_s", "worker", "warnings"}

OMNI = dict(t_final=1.0, band_after=0.5)
DIFF = dict(quick=True, t_final=0.2, band_after=0.1)


def _metrics(rows):
    return {r["key"]: {k: v for k, v in r.items() if k not in VOLATILE and v is not None} for r in rows}


def _children(parent: psutil.Process | None = None) -> set[int]:
    """Child processes, but multiprocessing's resource tracker (one per Python process, for
    its lifetime: not a Dask process)."""
    out = set()
    for p in (parent or psutil.Process()).children(recursive=True):
        with contextlib.suppress(psutil.Error):
            if "resource_tracker" not in " ".join(p.cmdline()):
                out.add(p.pid)
    return out


class RecordingExecutor(InProcessExecutor):
    """In-process, and remembers which points it was asked to run."""

    def __init__(self):
        self.ran: list[int] = []

    def imap_unordered(self, fn, tasks, keys=None):
        self.ran += [t[1]["id"] for t in tasks]
        yield from super().imap_unordered(fn, tasks, keys)


# ----------------------------------------------------------------------------- spec
def test_parsers_and_points():
    assert parse_grid("kp=1,2,4") == ("kp", (1.0, 2.0, 4.0))
    assert parse_grid("kd=1:3:3") == ("kd", (1.0, 2.0, 3.0))
    name, vals = parse_grid("kp=0.1:10:3:log")
    assert name == "kp" and np.allclose(vals, [0.1, 1.0, 10.0])
    assert parse_random("k1=10:200:log")[1].log
    spec = SweepSpec(
        "omni", grid={"kp": [1, 2], "kd": [2, 3, 4]}, random={"kp_q3": (1.0, 5.0)}, samples=2, seed=3, **OMNI
    )
    pts = spec.points()
    assert len(pts) == 12 and [p.id for p in pts] == list(range(12))
    assert len({p.key for p in pts}) == 12
    assert all(1.0 <= p.params["kp_q3"] <= 5.0 for p in pts)
    again = SweepSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert [p.key for p in again.points()] == [p.key for p in pts]  # the sidecar gives the same points back
    other = SweepSpec("omni", grid={"kp": [1, 2]}, random={"kp_q3": (1.0, 5.0)}, samples=2, seed=4, **OMNI)
    assert other.points()[0].key != pts[0].key


def test_perturbation_samples():
    spec = SweepSpec("diff-circle", perturb=0.1, perturb_samples=3, seed=5, **DIFF)
    pts = spec.points()
    assert [p.perturb_sample for p in pts] == [None, 0, 1, 2]
    for p in pts[1:]:
        assert set(p.factors) == {"chassis", "arm.link1", "arm.link2"}
        assert all(0.9 <= f <= 1.1 for f in p.factors.values())
    assert pts[1].factors != pts[2].factors
    # "corners" with the reproduction's seed is the report's `model ±10 %` perturbation
    corners = SweepSpec("omni", perturb=0.1, perturb_samples=1, perturb_dist="corners", perturb_seed=PERTURBATION_SEED,
                        **OMNI)  # fmt: skip
    import mmdyn

    assert corners.points()[1].factors == perturbed_params(mmdyn.load("omni"), 0.1, PERTURBATION_SEED)[1]


# ----------------------------------------------------------------------------- execution
def test_localcluster_matches_in_process(tmp_path):
    spec = SweepSpec("omni", grid={"kp": [1.0, 2.5], "kd": [2.0, 3.5]}, **OMNI)
    here = run_sweep(spec, tmp_path / "here", in_process=True, progress=False, plots=False)
    before = _children()
    dask = run_sweep(spec, tmp_path / "dask", workers=2, progress=False)
    assert dask.executor.startswith("embedded LocalCluster: 2 workers")
    assert here.counts == dask.counts == {"ok": 4, "diverged": 0, "failed": 0, "total": 4}
    assert _metrics(dask.rows) == _metrics(here.rows)  # bit-identical: same code, other processes
    assert {r["worker"] for r in dask.rows}.isdisjoint({r["worker"] for r in here.rows})
    # what was read back from the CSV equals what the runs returned
    _, rows, dropped = read_rows(tmp_path / "dask" / "results.csv")
    assert dropped == 0 and _metrics(rows) == _metrics(dask.rows)
    # the figures of a 2-D grid are there
    assert (tmp_path / "dask" / "heatmap_band.png").stat().st_size > 1000
    assert (tmp_path / "dask" / "heatmap_peak_tau.png").exists()
    # no worker process is left behind
    deadline = time.time() + 10
    while _children() - before and time.time() < deadline:
        time.sleep(0.2)
    assert not (_children() - before)


def test_existing_scheduler(tmp_path):
    from distributed import LocalCluster

    spec = SweepSpec("diff-circle", grid={"kp": [40.0, 60.0]}, perturb=0.1, perturb_samples=1, **DIFF)
    here = run_sweep(spec, tmp_path / "here", in_process=True, progress=False, plots=False)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        res = run_sweep(spec, tmp_path / "remote", scheduler=cluster.scheduler_address, progress=False)
        assert res.executor.startswith(f"Dask scheduler {cluster.scheduler_address}")
    assert _metrics(res.rows) == _metrics(here.rows)
    # the model error changes the run: perturbed rows differ from the nominal ones
    for kp in (40.0, 60.0):
        nom, pert = [r for r in res.rows if r["kp"] == kp]
        assert nom["perturb_sample"] is None and pert["perturb_sample"] == 0
        assert pert["band"] != nom["band"]
    assert (tmp_path / "remote" / "sweep_kp.png").exists()
    assert "robustness" in json.loads((tmp_path / "remote" / "summary.json").read_text())


def test_divergence_is_a_row(tmp_path):
    spec = SweepSpec("omni", grid={"kp": [1.5], "kd": [2.5, 1e3]}, **OMNI)  # k_d dt = 5: RK4 + ZOH blows up
    res = run_sweep(spec, tmp_path, in_process=True, progress=False)
    ok, bad = res.rows
    assert ok["status"] == "ok" and math.isfinite(ok["band"])
    assert bad["status"] == "diverged" and bad["diverged"] is True and "diverged" in bad["message"]
    assert bad["t_diverged"] > 0 and bad["band"] is None
    assert "point 1 (diverged)" in (tmp_path / "summary.md").read_text()


# ----------------------------------------------------------------------------- resume
def test_resume_after_torn_table_runs_only_missing(tmp_path):
    spec = SweepSpec("diff-circle", grid={"kp": [30.0, 50.0, 70.0], "k1": [40.0, 60.0]}, **DIFF)
    full = run_sweep(spec, tmp_path / "full", in_process=True, progress=False, plots=False)
    out = tmp_path / "cut"
    run_sweep(spec, out, in_process=True, progress=False, plots=False)
    table = out / "results.csv"
    lines = table.read_text().splitlines(keepends=True)
    assert len(lines) == 7
    # an interrupted sweep: two finished rows, the third torn in the middle of a write
    table.write_text("".join(lines[:3]) + lines[3][: len(lines[3]) // 2])
    ex = RecordingExecutor()
    res = run_sweep(spec, out, resume=True, executor=ex, progress=False, plots=False)
    assert sorted(ex.ran) == [2, 3, 4, 5]  # only the missing points ran
    assert (res.n_skipped, res.n_run, res.dropped) == (2, 4, 1)
    assert _metrics(res.rows) == _metrics(full.rows)
    _, rows, dropped = read_rows(table)
    assert dropped == 0 and sorted(r["point"] for r in rows) == list(range(6))
    # resuming a finished sweep runs nothing
    ex2 = RecordingExecutor()
    assert run_sweep(spec, out, resume=True, executor=ex2, progress=False, plots=False).n_run == 0 and not ex2.ran
    # --retry-failed runs the failed points again, and their new row replaces the failure
    lines = table.read_text().splitlines(keepends=True)
    lines[5] = lines[5].replace(",ok,,", ",failed,worker died,", 1)
    table.write_text("".join(lines))
    ex3 = RecordingExecutor()
    res = run_sweep(spec, out, resume=True, retry_failed=True, executor=ex3, progress=False, plots=False)
    assert ex3.ran == [4] and res.counts["ok"] == 6 and _metrics(res.rows) == _metrics(full.rows)


def test_resume_refuses_another_spec(tmp_path):
    spec = SweepSpec("diff-circle", grid={"kp": [30.0, 50.0]}, **DIFF)
    run_sweep(spec, tmp_path, in_process=True, progress=False, plots=False)
    with pytest.raises(SweepError, match="already holds a sweep.*--resume"):
        run_sweep(spec, tmp_path, in_process=True, progress=False)
    other = SweepSpec("diff-circle", grid={"kp": [30.0, 60.0]}, **DIFF)
    with pytest.raises(SweepResumeError, match=r"different sweep(.|\n)*grid: stored \{'kp': \[30.0, 50.0\]\}"):
        run_sweep(other, tmp_path, resume=True, in_process=True, progress=False)
    longer = SweepSpec("diff-circle", grid={"kp": [30.0, 50.0]}, quick=True, t_final=0.3, band_after=0.1)
    with pytest.raises(SweepResumeError, match="t_final"):
        run_sweep(longer, tmp_path, resume=True, in_process=True, progress=False)


def test_one_writer_per_folder(tmp_path):
    spec = SweepSpec("diff-circle", grid={"kp": [30.0]}, **DIFF)
    with FolderLock(tmp_path):  # another process writing this folder (a second open file description)
        with pytest.raises(FolderBusyError, match=f"being written by another mmdyn process \\(pid {os.getpid()}\\)"):
            run_sweep(spec, tmp_path, resume=True, in_process=True, progress=False)
    assert run_sweep(spec, tmp_path, resume=True, in_process=True, progress=False).counts["ok"] == 1


def test_table_appends_durable_rows(tmp_path):
    t = ResultsTable.create(tmp_path / "t.csv", ["point", "key", "status", "message", "band", "diverged"])
    t.append({"point": 0, "key": "a", "status": "ok", "message": "x,\ny", "band": 0.1 + 0.2, "diverged": False})
    _, rows, dropped = read_rows(tmp_path / "t.csv")  # readable while still open: flushed
    assert dropped == 0 and rows[0]["band"] == 0.1 + 0.2 and rows[0]["message"] == "x, y"
    t.close()


def _wait_rows(table: Path, n: int, proc, timeout: float = 60.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline:
        if table.exists() and len(read_rows(table)[1]) >= n:
            return
        if proc.poll() is not None:
            raise AssertionError(f"the sweep ended early: {proc.communicate()}")
        time.sleep(0.05)
    raise AssertionError("no rows appeared")


@pytest.mark.parametrize("where,sig", [(["--in-process"], signal.SIGINT), (["--workers", "2"], signal.SIGTERM)])
def test_killed_sweep_resumes(tmp_path, where, sig):
    out = tmp_path / "sweep"
    args = ["sweep", "diff-circle", "--grid", "kp=10:80:24", "--quick", "--t-final", "0.2", "--band-after", "0.1",
            "--out", str(out), "--no-plots"]  # fmt: skip
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "mmdyn", *args, *where], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)  # fmt: skip
    try:
        _wait_rows(out / "results.csv", 3, proc)
        family = _children(psutil.Process(proc.pid))
        assert len(family) >= (2 if "--workers" in where else 0)  # the LocalCluster's worker processes
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err
    _, rows, _ = read_rows(out / "results.csv")
    assert 3 <= len(rows) < 24
    deadline = time.time() + 10
    while any(psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in family):
        assert time.time() < deadline, "worker processes outlived the sweep"
        time.sleep(0.2)
    assert main([*args, "--resume", "--in-process", "--no-progress"]) == 0
    _, rows, dropped = read_rows(out / "results.csv")
    assert sorted(r["point"] for r in rows) == list(range(24)) and dropped == 0


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize("argv,exc,text", [
    (["sweep", "omnii"], UnknownCaseError, "unknown case 'omnii'. Did you mean 'omni'?"),
    (["sweep", "omni", "--grid", "kp=1;2"], SweepError, "--grid 'kp=1;2': '1;2' is not a number"),
    (["sweep", "omni", "--grid", "kp"], SweepError, "expected NAME=VALUES"),
    (["sweep", "omni", "--grid", "kp=0,1"], GainError, "kp = 0 1/s²: every gain must be finite and > 0"),
    (["sweep", "diff-circle", "--random", "k2=-1:3", "--samples", "2"], GainError, "k2 = -1"),
    (["sweep", "omni", "--grid", "kq=1,2"], UnknownParameterError, "Parameters of omni: kp, kp_base"),
    (["sweep", "diff-lemniscate", "--grid", "kd=1,2"], UnknownParameterError, "kp, kp1, kp2, kp3, kp4, k1"),
    (["sweep", "omni", "--t-final", "1.002"], SweepError, "not a whole number of steps"),
    (["sweep", "omni", "--random", "kp=1:2"], SweepError, "--samples N"),
    (["sweep", "omni", "--perturb", "1.5"], SweepError, "e.g. 0.1 for ±10 %"),
    (["tune", "omni", "--params", "kp,kx"], UnknownParameterError, "no parameter 'kx'"),
    (["tune", "omni", "--bounds", "kp=0:3"], SweepError, "need 0 < LO < HI"),
    (["tune", "omni", "--limit", "3,3"], SweepError, "one per actuator"),
])  # fmt: skip
def test_bad_inputs(tmp_path, capsys, argv, exc, text):
    assert main([*argv, "--out", str(tmp_path / "x"), "--in-process", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert text in err and err.startswith(f"mmdyn {argv[0]}: error:")
    assert not (tmp_path / "x").exists()  # nothing written
    args = build_parser().parse_args([*argv, "--out", str(tmp_path / "x"), "--in-process"])
    with pytest.raises(exc):  # the error's class, for API users
        args.func(args)


def test_scheduler_unreachable_is_clear(tmp_path):
    spec = SweepSpec("diff-circle", **DIFF)
    with pytest.raises(SweepError, match="cannot reach the Dask scheduler at tcp://127.0.0.1:9"):
        from mmdyn.sweep import DaskExecutor

        with DaskExecutor(scheduler="tcp://127.0.0.1:9", timeout=2):
            pass
    with pytest.raises(SweepError, match="give one of the two"):
        run_sweep(spec, tmp_path, workers=2, scheduler="tcp://127.0.0.1:9", progress=False)


# ----------------------------------------------------------------------------- tune
def test_tune_respects_the_limit_and_resumes(tmp_path):
    kw = dict(params=["kp", "kd"], limit=1.2, quick=True, t_final=1.0, band_after=0.5, popsize=3, maxiter=2, seed=1,
              progress=False)  # fmt: skip
    ex = RecordingExecutor()
    res = tune("omni", tmp_path, executor=ex, **kw)
    _, evals, _ = read_rows(tmp_path / "evaluations.csv")
    assert len(evals) == res.n_evaluations == len(set(ex.ran)) >= 7
    over = [r for r in evals if r["peak_tau_cmd"] > 1.2]
    assert over, "the test needs gains that break the limit, or it cannot fail"
    assert res.best is not None and res.best["peak_tau_cmd"] <= 1.2
    within = [r for r in evals if r["status"] == "ok" and r["peak_tau_cmd"] <= 1.2]
    assert res.best["band"] == min(r["band"] for r in within)
    assert res.paper["gain.kp_x"] == 1.5791 and res.paper["gain.kd_q3"] == 2.5133
    assert res.verification and res.verification["t_final"] == 6.0  # the quick scenario's full run
    text = (tmp_path / "tune.md").read_text()
    assert "paper (Table I)" in text and "tuned" in text
    assert (tmp_path / "tune.png").exists()
    payload = json.loads((tmp_path / "result.json").read_text())
    assert payload["best"]["feasible"] is True and payload["limit_N_m"] == [1.2] * 6
    # resume replays the optimiser from the table: nothing runs again, same answer
    ex2 = RecordingExecutor()
    again = tune("omni", tmp_path, executor=ex2, resume=True, **kw)
    assert ex2.ran == [] and again.n_new == 0 and again.best["key"] == res.best["key"]
    with pytest.raises(SweepResumeError, match="limit_N_m"):
        tune("omni", tmp_path, executor=RecordingExecutor(), resume=True, **dict(kw, limit=1.3))


def test_tune_keeps_the_stability_conditions(tmp_path):
    # k2 |v_d| > k_p1 + k_p2 (= 100 1/s, |v_d| = 1.5 m/s on the circle) breaks condition (30) for k2 > 66.7
    kw = dict(params=["k2"], bounds={"k2": (20.0, 2000.0)}, t_final=0.2, band_after=0.1, quick=True, popsize=4,
              maxiter=1, seed=2, verify=False, progress=False, plots=False)  # fmt: skip
    res = tune("diff-circle", tmp_path / "stable", executor=InProcessExecutor(), **kw)
    _, evals, _ = read_rows(tmp_path / "stable" / "evaluations.csv")
    assert any(r["stability_margin"] < 0 for r in evals)
    assert res.best["stability_margin"] > 0 and res.best["gain.k2"] < 100 / 1.5
    assert res.paper["gain.k2"] == 50.0 and res.limit == [20.0, 20.0, 50.0, 50.0]  # the robot's effort limits
    free = tune("diff-circle", tmp_path / "free", executor=InProcessExecutor(), require_stability=False, **kw)
    assert free.best["band"] <= res.best["band"]
