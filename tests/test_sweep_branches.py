"""The branches of mmdyn.sweep the main sweep tests do not take: every refusal of a bad
option (its message names the problem and the fix), the executors' failure paths (a task
that raises, a worker that never joins, a mismatched worker, use outside ``with``), torn and
unreadable tables, interrupted sweeps and tunings, the judging of infeasible evaluations,
the figures' variants (inspected on the Figure, not as pixels), the command lines' reports
and ``sweep.bench``'s modes.

Runs are tiny (omni 0.2 s at 5 ms, in-process); the Dask tests use a threaded cluster in
this process (no worker processes started).
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import mmdyn
from mmdyn.cli import main
from mmdyn.exceptions import (
    AddressError,
    ExecutorStateError,
    GainError,
    ResourceLimitError,
    SweepError,
    SweepResumeError,
    TableRowError,
    UnknownParameterError,
)
from mmdyn.sweep import InProcessExecutor, SweepSpec, read_rows, run_sweep, tune
from mmdyn.sweep.execute import DaskExecutor, make_executor, scheduler_address
from mmdyn.sweep.run import run_point
from mmdyn.sweep.space import RandomRange, grid_size, parse_grid, parse_random
from mmdyn.sweep.summary import fmt, summarise, summary_markdown
from mmdyn.sweep.table import ResultsTable, parse_value, read_sidecar
from mmdyn.sweep.tune import TuneResult, TuneSpec, _summary_row, _table_line, default_bounds

plots = importlib.import_module("mmdyn.sweep.plots")
tune_mod = importlib.import_module("mmdyn.sweep.tune")  # (mmdyn.sweep.tune is also the function)
sweep_bench = importlib.import_module("mmdyn.sweep.bench")
sweep_cli = importlib.import_module("mmdyn.sweep.cli")

OMNI = dict(t_final=0.2, band_after=0.1)
OMNI_ARGV = ["--t-final", "0.2", "--band-after", "0.1"]
QUIET = ["--in-process", "--no-progress", "--no-plots"]


# ============================================================================ executors
@pytest.mark.parametrize(("text", "address"), [
    ("tcp://10.0.0.5:8786/", "tcp://10.0.0.5:8786"),
    ("TLS://h:1", "TLS://h:1"),
    ("10.0.0.5:8786", "tcp://10.0.0.5:8786"),
    (" host:1 ", "tcp://host:1"),
])  # fmt: skip
def test_scheduler_addresses_dask_takes(text, address):
    assert scheduler_address(text) == address


@pytest.mark.parametrize(("text", "why"), [
    ("http://10.0.0.5:8787", "http:// is not a Dask scheduler protocol (that is a web address, e.g. the dashboard's"),
    ("foo://h:1", "foo:// is not a Dask scheduler protocol; give tcp://HOST:PORT"),
    ("tcp://", "no host; give"),
    ("tcp://:8786", "no host; give"),
    ("tcp://h:1/path", "no host; give"),
    ("h", "not a scheduler address; give"),
    (":8786", "not a scheduler address"),
    ("h:port", "not a scheduler address"),
    ("h:0", "not a scheduler address"),
    ("h:65536", "not a scheduler address"),
    ("a/b:1", "not a scheduler address"),
])  # fmt: skip
def test_scheduler_addresses_refused(text, why):
    with pytest.raises(AddressError, match="--scheduler") as e:
        scheduler_address(text)
    assert why in str(e.value) and "e.g. tcp://10.0.0.5:8786" in str(e.value)


def test_in_process_executor_yields_a_task_exception_and_goes_on():
    def fn(x):
        if x == 1:
            raise ValueError("bad task")
        return 10 * x

    out = list(InProcessExecutor().imap_unordered(fn, [(0,), (1,), (2,)]))
    assert [i for i, _ in out] == [0, 1, 2] and out[0][1] == 0 and out[2][1] == 20
    assert isinstance(out[1][1], ValueError) and str(out[1][1]) == "bad task"


def test_executor_options_that_exclude_each_other():
    with pytest.raises(SweepError, match=r"--workers 0: need at least 1 worker \(or --in-process"):
        DaskExecutor(workers=0)
    for kw in ({"workers": 2}, {"scheduler": "h:1"}):
        with pytest.raises(SweepError, match="--in-process runs without Dask: leave out --workers and --scheduler"):
            make_executor(in_process=True, **kw)
    assert isinstance(make_executor(in_process=True), InProcessExecutor)
    ex = make_executor(scheduler="h:1")  # not started: only checked and normalised
    assert isinstance(ex, DaskExecutor) and ex.scheduler == "tcp://h:1" and ex.client is None


def test_dask_executor_outside_its_with_block():
    ex = DaskExecutor(workers=1)  # never entered: no cluster was started
    with pytest.raises(ExecutorStateError, match="used outside its `with` block.*inside `with make_executor"):
        list(ex.imap_unordered(abs, [(1,)]))


class _FakeClient:
    def __init__(self, info=None, error=None):
        self.info, self.error, self.cancelled, self.closed, self.submitted = info, error, [], 0, 0

    def run(self, fn):
        if self.error:
            raise self.error
        return self.info

    def cancel(self, futures, force=False):
        self.cancelled.append((list(futures), force))
        raise RuntimeError("the scheduler is gone")  # suppressed by close()

    def close(self, timeout=None):
        self.closed += 1

    def submit(self, *a, **k):
        self.submitted += 1


def test_workers_that_cannot_run_mmdyn_are_refused():
    ex = DaskExecutor(scheduler="h:1")
    ex.client = _FakeClient(error=ImportError("No module named 'mmdyn'"))
    with pytest.raises(SweepError) as e:
        ex._check_workers("Dask scheduler tcp://h:1")
    assert "the workers cannot run mmdyn tasks (ImportError: No module named 'mmdyn'); install mmdyn" in str(e.value)
    ex.client = _FakeClient(info={"tcp://w:1": {"mmdyn": mmdyn.__version__}, "tcp://w:2": {"mmdyn": "0.0.1"}})
    with pytest.raises(SweepError, match=r"workers run another mmdyn version .*\{'tcp://w:2': '0.0.1'\}; install the"):
        ex._check_workers("Dask scheduler tcp://h:1")
    ex.client = _FakeClient(info={"tcp://w:1": {"mmdyn": mmdyn.__version__}})
    ex._check_workers("here")  # the same version: accepted


def test_close_cancels_what_is_pending_and_forgets_the_client():
    ex = DaskExecutor(scheduler="h:1")
    client, cluster = _FakeClient(), _FakeClient()
    ex.client, ex.cluster, ex._pending = client, cluster, ["f1", "f2"]
    ex.close()  # the cancel's error is swallowed: closing goes on
    assert client.cancelled == [(["f1", "f2"], True)] and client.closed == 1 and cluster.closed == 1
    assert ex.client is None and ex.cluster is None and ex._pending == []
    ex.close()  # idempotent


def test_no_tasks_submit_nothing():
    ex = DaskExecutor(scheduler="h:1")
    ex.client = _FakeClient()
    assert list(ex.imap_unordered(abs, [])) == [] and ex.client.submitted == 0


@pytest.fixture(scope="module")
def threaded_cluster():
    """A Dask cluster in this process (worker threads, no processes), on loopback tcp."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.CRITICAL) as cluster:  # fmt: skip
        yield cluster


def _ten_times(x):
    if x == 2:
        raise ValueError("task 2 fails")
    return 10 * x


def test_an_existing_scheduler_runs_the_tasks_and_shows_its_dashboard(threaded_cluster):
    addr = threaded_cluster.scheduler_address
    with DaskExecutor(scheduler=addr, dashboard=True) as ex:
        assert ex.description == f"Dask scheduler {addr}: 1 worker, 1 thread"
        assert ex.dashboard_link.startswith("http://127.0.0.1:")
        # 7 tasks, a window of 4: the rest are submitted as results come back; the failure is an outcome
        out = dict(ex.imap_unordered(_ten_times, [(i,) for i in range(7)], [f"k{i}" for i in range(7)]))
        assert ex._pending == []
    assert sorted(out) == list(range(7)) and {i: out[i] for i in (0, 1, 3, 6)} == {0: 0, 1: 10, 3: 30, 6: 60}
    assert isinstance(out[2], ValueError) and "task 2 fails" in str(out[2])
    assert ex.client is None
    with DaskExecutor(scheduler=addr) as ex:
        assert ex.dashboard_link is None  # not asked for


def test_a_scheduler_without_workers_is_a_clear_error():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                                  dashboard_address=None, silence_logs=logging.CRITICAL) as empty:  # fmt: skip
        ex = DaskExecutor(scheduler=empty.scheduler_address, timeout=0.5)
        with pytest.raises(SweepError) as e, ex:
            pass
        assert ex.client is None  # closed on the way out
    assert f"no worker joined within 0.5 s; start some with `dask worker {empty.scheduler_address}`" in str(e.value)


# ============================================================================ the space
@pytest.mark.parametrize(("spec", "why"), [
    ("kp=1:2", "a range is LO:HI:N or LO:HI:N:log, e.g. --grid kp=1:4:7"),
    ("kp=1:4:x", "N = 'x' must be a whole number of values"),
    ("kp=1:4:0", "N must be ≥ 1"),
    ("kp=0:4:3:log", "a log range needs LO, HI > 0"),
    ("kp=1,,2", "expected comma-separated numbers, e.g. --grid kp=1,2,4"),
    ("kp=1,inf", "'inf' is not a finite number"),
    ("kp=1,abc", "'abc' is not a number"),
    ("kp=", "expected NAME=VALUES"),
])  # fmt: skip
def test_grid_specs_refused(spec, why):
    with pytest.raises(SweepError, match="--grid") as e:
        parse_grid(spec)
    assert why in str(e.value)


def test_grid_ranges_and_their_sizes():
    assert parse_grid("kp=1:100:3:log") == ("kp", (1.0, 10.0, 100.0))
    assert parse_grid("kp=1:2:3") == ("kp", (1.0, 1.5, 2.0))
    with pytest.raises(ResourceLimitError, match="11 values, more than the cap of 10 runs; .* --max-runs 11"):
        parse_grid("kp=1:4:11", 10)
    assert [grid_size(s) for s in ("kp=1:4:7:log", "kp=1:4", "kp=1:4:x", "kp=1:4:-3", "kp=1,2,3", "kp=5")] == [
        7, 0, 0, 0, 3, 1]  # fmt: skip


def test_random_specs_and_log_draws():
    with pytest.raises(SweepError, match="expected NAME=LO:HI or NAME=LO:HI:log, e.g. --random kp=0.5:5"):
        parse_random("kp=1:2:3")
    with pytest.raises(SweepError, match="--bounds 'kp=2:1': LO must be < HI"):
        parse_random("kp=2:1", "--bounds")
    name, r = parse_random("kp=1:100:log")
    assert (name, r) == ("kp", RandomRange(1.0, 100.0, True))
    got = [r.draw(np.random.default_rng(4)) for _ in range(1)][0]
    want = math.exp(np.random.default_rng(4).uniform(0.0, math.log(100.0)))
    assert got == pytest.approx(want, rel=1e-12) and 1.0 <= got <= 100.0


@pytest.mark.parametrize(("kw", "exc", "why"), [
    (dict(grid={"kp": [1.0]}, random={"kp": (1.0, 2.0)}, samples=1), SweepError, "are both in the grid and random"),
    (dict(grid={"kp": []}), SweepError, "grid kp: no values"),
    (dict(grid={"kp": [1.0, 1.0]}), SweepError, "grid kp: duplicate values [1.0, 1.0]; give each value once"),
    (dict(random={"kp": RandomRange(2.0, 1.0)}, samples=1), SweepError, "random kp: need finite LO < HI, got 2.0:1.0"),
    (dict(random={"kp": (-1.0, 1.0)}, samples=1), GainError, "random range kp = -1 1/s²"),
    (dict(samples=3), SweepError, "--samples without --random NAME=LO:HI"),
    (dict(perturb=0.1), SweepError, "a perturbation needs a number of samples ≥ 1 (--perturb-samples N)"),
    (dict(perturb_samples=2), SweepError, "--perturb-samples without --perturb P"),
    (dict(perturb=0.1, perturb_samples=1, perturb_dist="gauss"), SweepError,
     "perturb_dist 'gauss': one of uniform, corners"),
    (dict(perturb_target="world"), SweepError, "perturb_target 'world': one of model, plant"),
    (dict(t_final=-1.0), SweepError, "t_final = -1.0 s must be > 0"),
    (dict(t_final=0.2, band_after=None), SweepError,
     "the error band is measured after t_conv = 20 s, but the run ends at t_final = 0.2 s"),
    (dict(t_final=0.2, band_after=0.3), SweepError, "band_after = 0.3 s must be in [0, t_final = 0.2 s)"),
    (dict(grid={"kp": [1.0, 2.0, 3.0]}, max_runs=2), ResourceLimitError,
     "the sweep has 3 runs, more than the cap of 2"),
])  # fmt: skip
def test_sweep_specs_refused(kw, exc, why):
    kw = {**OMNI, **kw}
    with pytest.raises(exc) as e:
        SweepSpec("omni", **kw)
    assert why in str(e.value)


def test_a_stored_spec_of_another_version_is_refused():
    with pytest.raises(SweepError, match="sweep spec version 99; this mmdyn reads version 1"):
        SweepSpec.from_dict({"version": 99, "case": "omni"})
    spec = SweepSpec("omni", grid={"kp": [1.0, 2.0]}, **OMNI)
    again = SweepSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert again.to_dict() == spec.to_dict() and again.max_runs == 2**62  # a stored spec is not re-capped


def test_describe_names_every_setting():
    spec = SweepSpec("omni", grid={"kp": [float(k) for k in range(1, 11)]}, random={"kd": (0.5, 5.0, True)},
                     samples=2, seed=7, perturb=0.1, perturb_samples=2, perturb_dist="corners",
                     perturb_target="plant", saturate=True, noise=True, **OMNI)  # fmt: skip
    text = spec.describe()
    assert "kp ∈ [1, 2, 3, …, 10 (10 values)]" in text and "kd ~ log-U[0.5, 5]" in text
    assert "2 draws (seed 7)" in text and "±10% corners masses/inertias of the plant × 2 samples + nominal" in text
    assert text.endswith("dt 0.005 s, saturated, noisy")
    pert = spec.perturbations()
    assert pert[0] == (None, None) and [i for i, _ in pert[1:]] == [0, 1]
    assert all(abs(abs(f - 1.0) - 0.1) < 1e-12 for _, fs in pert[1:] for f in fs.values())  # corners: 1 ± p


# ============================================================================ one run
def test_a_perturbed_plant_is_not_a_perturbed_model():
    kw = dict(grid={"kp": [1.0]}, perturb=0.1, perturb_samples=1, **OMNI)
    rows = {}
    for target in ("model", "plant"):
        spec = SweepSpec("omni", perturb_target=target, **kw)
        rows[target] = [run_point(spec.to_dict(), p.as_dict()) for p in spec.points()]
    (nm, pm), (npl, pp) = rows["model"], rows["plant"]
    assert nm["band"] == npl["band"] and nm["perturb_sample"] is None  # nominal: the same run
    assert pm["status"] == pp["status"] == "ok" and pm["key"] == pp["key"]
    assert abs(pm["band"] - pp["band"]) > 1e-4 and abs(pp["band"] - npl["band"]) > 1e-4


def test_a_point_that_cannot_run_is_a_failed_row():
    spec = SweepSpec("omni", **OMNI)
    point = dict(spec.points()[0].as_dict(), params={"kp": -1.0})  # past the spec's own checks
    row = run_point(spec.to_dict(), point)
    assert row["status"] == "failed" and row["diverged"] is False and row["kp"] == -1.0
    assert row["message"].startswith("GainError: gain kp = -1.0 1/s²: every gain must be finite and > 0")


# ============================================================================ the table
COLS = ["point", "key", "status", "message", "band", "diverged"]


def test_numpy_scalars_are_written_as_plain_numbers(tmp_path):
    path = tmp_path / "t.csv"
    with ResultsTable.create(path, COLS) as table:
        full = table.append({"point": np.int64(3), "key": "k", "status": "ok", "band": np.float64(0.25),
                             "diverged": np.bool_(False)})  # fmt: skip
        assert full["message"] == "" and set(full) == set(COLS)
        with pytest.raises(TableRowError, match=r"row has columns the table does not: \['extra'\]"):
            table.append({"point": 4, "key": "j", "status": "ok", "extra": 1.0})
    assert table._fh.closed
    table.close()  # idempotent
    header, rows, dropped = read_rows(path)
    assert header == COLS and dropped == 0
    assert rows == [{"point": 3, "key": "k", "status": "ok", "message": "", "band": 0.25, "diverged": False}]
    assert path.read_text().splitlines()[1] == "3,k,ok,,0.25,False"


def test_unreadable_lines_are_dropped(tmp_path):
    path = tmp_path / "t.csv"
    lines = [",".join(COLS), "0,a,ok,,0.5,False",
             "1,b,ok,,0.5",  # a cell short
             "2,c,exploded,,0.5,False",  # not a status
             ",d,ok,,0.5,False",  # no point id
             "3,e,ok,,0.5,yes",  # not a bool
             "4,f,ok,,wide,False",  # not a number
             "5,g,ok,,0.5,Fa"]  # torn: no newline at the end  # fmt: skip
    path.write_text("\n".join(lines))
    header, rows, dropped = read_rows(path)
    assert [r["key"] for r in rows] == ["a"] and dropped == 6
    with pytest.raises(TableRowError, match="column diverged: 'yes' is not True/False"):
        parse_value("diverged", "yes")


def test_empty_and_headerless_tables(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert read_rows(empty) == ([], [], 0)
    torn = tmp_path / "torn.csv"
    torn.write_text("poi")
    assert read_rows(torn) == ([], [], 1)
    with ResultsTable.resume(torn, COLS) as t:  # nothing readable: rewritten with the header
        assert t.rows == [] and t.dropped == 1
    assert torn.read_text() == ",".join(COLS) + "\n"
    new = tmp_path / "new.csv"
    with ResultsTable.resume(new, COLS) as t:  # no table yet: created
        assert t.rows == []
    assert new.read_text() == ",".join(COLS) + "\n"


def test_a_table_of_other_columns_is_not_resumed(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("point,key,status,message,other,diverged\n")
    with pytest.raises(SweepResumeError, match=r"missing \['band'\], extra \['other'\].*use a new --out folder"):
        ResultsTable.resume(path, COLS)


def test_an_unreadable_sidecar(tmp_path):
    (tmp_path / "sweep.json").write_text("{not json")
    for path in (tmp_path / "sweep.json", tmp_path / "absent.json"):
        with pytest.raises(SweepResumeError, match="cannot read the sweep's sidecar .*use a new --out folder"):
            read_sidecar(path)


# ============================================================================ the summary
def test_fmt():
    assert [fmt(x) for x in (None, float("nan"), True, np.bool_(False), np.int64(3), 0.123456, 2)] == [
        "–", "–", "yes", "no", "3", "0.1235", "2"]  # fmt: skip


def _row(point, kp, status="ok", sample=None, **metrics):
    return {"point": point, "key": f"k{point}", "status": status, "message": "" if status == "ok" else "boom",
            "kp": kp, "perturb_sample": sample, "wall_s": 0.5, **metrics}  # fmt: skip


def test_robustness_of_gain_points_whose_perturbed_runs_failed():
    spec = SweepSpec("omni", grid={"kp": [1.0, 2.0]}, perturb=0.1, perturb_samples=2, **OMNI)
    rows = [_row(0, 1.0, band=1.0, limit_ratio=0.5), _row(1, 1.0, sample=0, band=2.0, limit_ratio=None),
            _row(2, 1.0, "failed", sample=1), _row(3, 2.0, "failed"), _row(4, 2.0, "diverged", sample=0),
            _row(5, 2.0, "diverged", sample=1)]  # fmt: skip
    s = summarise(spec, rows)
    one, two = s["robustness"]
    assert one["gains"] == {"kp": 1.0} and (one["samples"], one["diverged"], one["failed"]) == (2, 0, 1)
    assert one["metrics"]["band"] == {"nominal": 1.0, "mean": 2.0, "std": 0.0, "p95": 2.0, "worst": 2.0,
                                      "worst_over_nominal": 2.0}  # fmt: skip
    assert "within_limits_fraction" not in one  # a perturbed run without its limit ratio: no fraction
    assert two["metrics"]["band"] == {"nominal": None, "mean": None, "std": None, "p95": None, "worst": None,
                                      "worst_over_nominal": None}  # fmt: skip
    assert s["best_within_limits"]["point"] == 0 and s["counts"] == {"ok": 2, "diverged": 2, "failed": 2, "total": 6}
    md = summary_markdown(s)
    section = md.split("## Robustness: kp = 2")[1].split("## Runs that did not finish")[0]
    assert "2 perturbed samples (2 diverged, 0 failed)." in section and "| band" not in section  # nothing to show
    assert "## Files" not in md and "- point 3 (failed): boom" in md


def test_a_summary_of_runs_that_all_failed():
    spec = SweepSpec("omni", grid={"kp": [1.0]}, **OMNI)
    md = summary_markdown(summarise(spec, [_row(0, 1.0, "failed")]), files=["results.csv"], executor="here",
                          command="mmdyn sweep omni")  # fmt: skip
    assert "## Statistics" not in md and "Best point" not in md
    assert "Command: `mmdyn sweep omni`" in md and "Runs: 1 (0 ok, 0 diverged, 1 failed); executed on here" in md
    assert md.rstrip().endswith("- `results.csv`")


# ============================================================================ figures
@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions make, by file name (not written: only their content is checked)."""
    made = {}

    def save(fig, path):
        made[path.name] = fig
        return path

    monkeypatch.setattr(plots, "_save", save)
    return made


def _labels(ax):
    return set(ax.get_legend_handles_labels()[1])


def _texts(ax):
    return {t.get_text() for t in ax.texts}


def test_a_heatmap_of_runs_that_did_not_finish(figures, tmp_path):
    rows = [_row(0, 1.0, "failed", kd=1.0), _row(1, 2.0, "diverged", kd=1.0), _row(2, 2.0, "failed", kd=2.0)]
    plots.heatmap(tmp_path / "h.png", "omni", rows, "kp", [1.0, 2.0], "kd", [1.0, 2.0], "band", log=True)
    ax = figures["h.png"].axes[0]
    assert sorted(t.get_text() for t in ax.texts) == ["div.", "fail", "fail", "–"]  # (1, 2) never ran
    assert np.ma.getmaskarray(ax.images[0].get_array()).all()  # no cell has a value
    assert ax.get_xlabel() == "kp (1/s²)" and ax.get_title() == "omni: error band (m / rad)"


def test_a_heatmap_marks_cells_beyond_the_limits(figures, tmp_path):
    rows = [_row(0, 1.0, band=0.5, limit_ratio=2.0, kd=1.0), _row(1, 1.0, "failed", sample=0, kd=1.0),
            _row(2, 2.0, band=0.0, limit_ratio=0.5, kd=1.0)]  # fmt: skip
    plots.heatmap(tmp_path / "h.png", "omni", rows, "kp", [1.0, 2.0], "kd", [1.0], "band", log=True)
    ax = figures["h.png"].axes[0]
    assert _texts(ax) == {"0.5!", "0"}  # worst of the runs that ran; "!" beyond the limits
    assert type(ax.images[0].norm).__name__ == "Normalize"  # a zero: no log colour scale


def test_a_line_plot_over_a_wide_range(figures, tmp_path):
    rows = [_row(0, 1.0, band=0.01, peak_tau_cmd=1.0), _row(1, 2.0, band=1.0, peak_tau_cmd=2.0),
            _row(2, 100.0, "diverged")]  # fmt: skip
    plots.line_plot(tmp_path / "l.png", "omni", rows, "kp", [1.0, 2.0, 100.0])
    ax1, ax2 = figures["l.png"].axes
    assert ax1.get_xscale() == "log" and ax1.get_yscale() == "log"  # kp over 100×, band over 100×
    assert _labels(ax1) == _labels(ax2) == {"diverged / failed"}  # no effort-limit line without limits
    assert ax1.get_title().startswith("omni: sweep over kp\n")


def test_scatter_plots_over_two_gains(figures, tmp_path):
    rows = [_row(0, 1.0, kd=1.0, band=0.1, limit_ratio=0.5), _row(1, 3.0, kd=5.0, band=0.4, limit_ratio=1.5),
            _row(2, 9.0, kd=2.0, status="failed")]  # fmt: skip
    plots.scatter_plot(tmp_path / "s.png", "omni", rows, "kp", "kd", "band", log=True, xlog=True, ylog=True)
    fig = figures["s.png"]
    ax = fig.axes[0]
    assert len(fig.axes) == 2 and _labels(ax) == {"beyond the effort limits", "diverged / failed"}
    assert ax.get_xscale() == ax.get_yscale() == "log" and type(ax.collections[0].norm).__name__ == "LogNorm"
    plots.scatter_plot(tmp_path / "bad.png", "omni", rows[2:], "kp", "kd", "band")
    fig = figures["bad.png"]
    assert len(fig.axes) == 1 and _labels(fig.axes[0]) == {"diverged / failed"}  # no colour bar without values


def test_a_scatter_plot_against_one_gain(figures, tmp_path):
    rows = [_row(0, 1.0, band=0.1), _row(1, 3.0, band=0.4), _row(2, 9.0, status="diverged")]
    plots.scatter_plot(tmp_path / "s.png", "omni", rows, "kp", None, "band", log=True)
    ax = figures["s.png"].axes[0]
    assert ax.get_yscale() == "log" and ax.get_xscale() == "linear" and _labels(ax) == {"diverged / failed"}
    assert ax.get_ylabel() == "error band (m / rad)"
    plots.scatter_plot(tmp_path / "lin.png", "omni", rows[:2], "kp", None, "band", log=False)
    ax = figures["lin.png"].axes[0]
    assert ax.get_yscale() == "linear" and ax.get_legend() is None  # all ran: no "diverged / failed" entry


def test_the_robustness_histograms(figures, tmp_path):
    rows = [_row(0, 1.0, band=0.1, peak_tau_cmd=1.0), _row(1, 1.0, sample=0, band=0.2, peak_tau_cmd=1.5),
            _row(2, 1.0, sample=1, band=0.3, peak_tau_cmd=2.5), _row(3, 1.0, "failed", sample=2)]  # fmt: skip
    plots.robustness_plot(tmp_path / "r.png", "omni", rows, limits=[3.0, 2.0])
    band, peak = figures["r.png"].axes
    assert _labels(band) == {"perturbed samples", "nominal"}
    assert _labels(peak) == {"perturbed samples", "nominal", "effort limit 2 N·m"}
    assert figures["r.png"]._suptitle.get_text() == "omni: distribution over 2 perturbed samples"
    plots.robustness_plot(tmp_path / "r2.png", "omni", rows[:1])
    assert _labels(figures["r2.png"].axes[1]) == {"nominal"}  # no samples, no limit given


def test_sweep_plots_pick_what_fits(figures, tmp_path):
    assert plots.sweep_plots(SweepSpec("omni", **OMNI), [], tmp_path) == []
    # random kp (log) with a 1:100 grid of kd: scatter plots, both axes logarithmic
    spec = SweepSpec("omni", grid={"kd": [1.0, 100.0]}, random={"kp": (0.5, 5.0, True)}, samples=2, **OMNI)
    rows = [_row(i, kp, kd=kd, band=0.1 * (i + 1), peak_tau_cmd=1.0, limit_ratio=0.3)
            for i, (kd, kp) in enumerate([(1.0, 0.7), (1.0, 2.0), (100.0, 0.7), (100.0, 2.0)])]  # fmt: skip
    files = plots.sweep_plots(spec, rows, tmp_path)
    assert [f.name for f in files] == ["scatter_band.png", "scatter_peak_tau.png"]
    ax = figures["scatter_band.png"].axes[0]
    assert ax.get_xlabel() == "kp (1/s²)" and ax.get_xscale() == ax.get_yscale() == "log"
    # a 3-D grid: heat maps over the first two, the third pooled
    spec = SweepSpec("omni", grid={"kp_base": [1.0, 2.0], "kd_base": [1.0, 2.0], "kp_arm": [1.0, 2.0]}, **OMNI)
    rows = [_row(0, None, kp_base=1.0, kd_base=1.0, kp_arm=1.0, band=0.1, peak_tau_cmd=1.0, limit_ratio=0.3)]
    files = plots.sweep_plots(spec, rows, tmp_path)
    assert [f.name for f in files] == ["heatmap_band.png", "heatmap_peak_tau.png"]
    assert "other swept names ['kp_arm'] pooled (worst)" in figures["heatmap_band.png"].axes[0].get_title()
    # perturbations of the paper's gains alone: the distribution
    spec = SweepSpec("omni", perturb=0.1, perturb_samples=2, **OMNI)
    rows = [_row(0, None, band=0.1, peak_tau_cmd=1.0), _row(1, None, sample=0, band=0.2, peak_tau_cmd=1.1)]
    assert [f.name for f in plots.sweep_plots(spec, rows, tmp_path)] == ["robustness.png"]
    assert "±10% masses/inertias (uniform, model), 2 samples" in figures["robustness.png"]._suptitle.get_text()


def _feasible(r):
    return r.get("peak_tau_cmd", 9.0) <= 1.0


def test_the_tuning_figure_over_two_gains(figures, tmp_path):
    evals = [_row(0, 1.0, kd=1.0, band=0.1, peak_tau_cmd=0.5), _row(1, 2.0, kd=3.0, band=0.2, peak_tau_cmd=0.8),
             _row(2, 5.0, kd=1.0, band=0.05, peak_tau_cmd=3.0), _row(3, 9.0, kd=9.0, status="diverged")]  # fmt: skip
    plots.tune_plot(tmp_path / "t.png", "omni", evals, ["kp", "kd"], objective="band", feasible=_feasible,
                    best=evals[0], paper={"kp": 1.5, "kd": 2.5})  # fmt: skip
    fig = figures["t.png"]
    ax = fig.axes[0]
    assert len(fig.axes) == 2 and _labels(ax) == {"beyond the limit / diverged", "paper", "best"}
    assert ax.get_xscale() == ax.get_yscale() == "log" and ax.get_title() == "omni: tuning evaluations"
    plots.tune_plot(tmp_path / "t2.png", "omni", evals[2:], ["kp", "kd"], objective="band", feasible=_feasible,
                    best=None, paper={"kp": 1.5, "kd": None})  # fmt: skip
    fig = figures["t2.png"]
    assert len(fig.axes) == 1 and _labels(fig.axes[0]) == {"beyond the limit / diverged"}
    plots.tune_plot(tmp_path / "t3.png", "omni", evals[:2], ["kp", "kd"], objective="band", feasible=_feasible,
                    best=evals[1], paper={"kp": 1.5, "kd": 2.5})  # fmt: skip
    assert _labels(figures["t3.png"].axes[0]) == {"paper", "best"}  # every evaluation feasible: no crosses


def test_the_tuning_figure_against_one_gain(figures, tmp_path):
    evals = [_row(0, 1.0, band=0.1, peak_tau_cmd=0.5), _row(1, 5.0, band=0.05, peak_tau_cmd=3.0)]
    plots.tune_plot(tmp_path / "t.png", "omni", evals, ["kp"], objective="band", feasible=_feasible,
                    best=evals[0], paper={"kp": 1.5})  # fmt: skip
    ax = figures["t.png"].axes[0]
    assert _labels(ax) == {"within the limit", "beyond the limit / diverged", "paper", "best"}
    assert ax.get_ylabel() == "band (m / rad)" and ax.get_yscale() == "log"
    red = [ln for ln in ax.lines if ln.get_label() == "beyond the limit / diverged"][0]
    assert list(red.get_ydata()) == [0.1]  # drawn at the smallest feasible band
    plots.tune_plot(tmp_path / "t2.png", "omni", evals[1:], ["kp"], objective="band", feasible=_feasible,
                    best=None, paper={"kp": None})  # fmt: skip
    ax = figures["t2.png"].axes[0]
    red = [ln for ln in ax.lines if ln.get_label() == "beyond the limit / diverged"][0]
    assert list(red.get_ydata()) == [1.0] and "paper" not in _labels(ax) and "best" not in _labels(ax)
    plots.tune_plot(tmp_path / "t3.png", "omni", evals[:1], ["kp"], objective="band", feasible=_feasible,
                    best=evals[0], paper={"kp": 1.5})  # fmt: skip
    assert _labels(figures["t3.png"].axes[0]) == {"within the limit", "paper", "best"}


# ============================================================================ running a sweep
class _DyingWorker(InProcessExecutor):
    """Runs the tasks here, but the worker of the second one dies."""

    def imap_unordered(self, fn, tasks, keys=None):
        for i, args in enumerate(tasks):
            yield i, (RuntimeError("worker tcp://w:1 died") if i == 1 else fn(*args))


class _Interrupted(InProcessExecutor):
    """Ctrl-C after the first run."""

    def imap_unordered(self, fn, tasks, keys=None):
        yield 0, fn(*tasks[0])
        raise KeyboardInterrupt


def test_a_task_whose_worker_died_is_a_failed_row(tmp_path):
    spec = SweepSpec("omni", perturb=0.1, perturb_samples=1, **OMNI)
    res = run_sweep(spec, tmp_path, executor=_DyingWorker(), progress=False, plots=False)
    nominal, sample = res.rows
    assert nominal["status"] == "ok" and res.counts == {"ok": 1, "diverged": 0, "failed": 1, "total": 2}
    assert sample["status"] == "failed" and sample["message"] == "RuntimeError: worker tcp://w:1 died"
    assert sample["perturb_sample"] == 0 and sample["factor.chassis"] == spec.points()[1].factors["chassis"]
    assert res.executor == "in-process (no Dask)"
    assert "- point 1 (failed): RuntimeError: worker tcp://w:1 died" in (tmp_path / "summary.md").read_text()
    assert json.loads((tmp_path / "sweep.json").read_text())["state"] == "complete"


def test_an_interrupted_sweep_keeps_its_rows_and_resumes(tmp_path, capsys):
    spec = SweepSpec("omni", grid={"kp": [1.0, 2.0]}, **OMNI)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec, tmp_path, executor=_Interrupted(), progress=False, plots=False)
    err = capsys.readouterr().err
    assert f"mmdyn sweep: interrupted; 1 of 2 runs are in {tmp_path / 'results.csv'}; continue with" in err
    assert [r["kp"] for r in read_rows(tmp_path / "results.csv")[1]] == [1.0]
    res = run_sweep(spec, tmp_path, resume=True, in_process=True, progress=True, plots=False)
    assert (res.n_skipped, res.n_run) == (1, 1) and [r["kp"] for r in res.rows] == [1.0, 2.0]
    err = capsys.readouterr().err
    assert f"mmdyn sweep: 1 runs on in-process (no Dask) (1 already in {tmp_path / 'results.csv'})" in err


def test_a_table_without_its_sidecar_is_not_resumed(tmp_path):
    spec = SweepSpec("omni", **OMNI)
    run_sweep(spec, tmp_path, in_process=True, progress=False, plots=False)
    (tmp_path / "sweep.json").unlink()
    with pytest.raises(SweepResumeError, match="results.csv has no sidecar sweep.json: cannot tell which sweep"):
        run_sweep(spec, tmp_path, resume=True, in_process=True, progress=False, plots=False)


# ============================================================================ tuning: the judge
DIFF_ACTS = ["wheel_right_joint", "wheel_left_joint", "phi1_joint", "phi2_joint"]


@pytest.fixture(scope="module")
def judge():
    return TuneSpec.build("diff-circle", params=["k2"], quick=True, t_final=0.2, band_after=0.1)


def _eval(status="ok", band=0.1, peaks=(1.0, 1.0, 1.0, 1.0), margin=5.0, c31=0.5, message=""):
    return {"status": status, "message": message, "band": band, "stability_margin": margin, "c31_max_ratio": c31,
            "k2": 50.0, **{f"peak_tau_cmd.{a}": p for a, p in zip(DIFF_ACTS, peaks)}}  # fmt: skip


def test_the_judge_of_an_evaluation(judge):
    assert judge.limit == [20.0, 20.0, 50.0, 50.0] and judge.actuators == DIFF_ACTS
    ok = _eval()
    assert judge.feasible(ok) and judge.score(ok) == pytest.approx(-1.0, abs=1e-12) and judge.why(ok) == "not feasible"
    over = _eval(peaks=(30.0, 1.0, 1.0, 1.0))
    assert judge.ratio(over) == 1.5 and judge.score(over) == 101.5
    assert judge.why(over) == ("peak |u| 30 N·m on wheel_right_joint is over the limit 20 N·m by 10 N·m "
                               "(1.5 × the limit)")  # fmt: skip
    nan = _eval(peaks=(1.0, float("nan"), 1.0, 1.0))
    assert judge.ratio(nan) is None and judge.score(nan) == 110.0 and judge.why(nan) == "no finite peak |u|"
    unstable = _eval(margin=-1.0, c31=1.5)
    assert not judge.feasible(unstable) and judge.score(unstable) == pytest.approx(100.05)
    assert judge.why(unstable) == ("stability condition (30) violated (margin -1 1/s, needs > 0); "
                                   "stability condition (31) violated (max ratio 1.5, needs ≤ 1)")  # fmt: skip
    assert judge.why(_eval(margin=None)).startswith("stability condition (30) violated (margin – 1/s")
    assert judge.why(_eval(c31=1.5)) == "stability condition (31) violated (max ratio 1.5, needs ≤ 1)"
    assert judge.score(_eval(band=None)) == 1000.0 and judge.why(_eval(band=None)) == "no finite positive band"
    diverged = _eval(status="diverged", band=None)
    assert judge.score(diverged) == 1000.0 and judge.why(diverged) == "the run diverged: non-finite metrics"
    assert judge.why(_eval(status="failed", message="GainError: x")) == "the run failed: GainError: x"


def test_without_the_stability_conditions_an_unstable_run_is_feasible():
    free = TuneSpec.build("diff-circle", params=["k2"], quick=True, t_final=0.2, band_after=0.1,
                          require_stability=False)  # fmt: skip
    unstable = _eval(margin=-1.0, c31=1.5)
    assert free.feasible(unstable) and free.why(unstable) == "not feasible"


@pytest.mark.parametrize(("kw", "exc", "why"), [
    (dict(params=["kp", "kp"]), SweepError, "--params kp,kp: a name is repeated"),
    (dict(objective="peak"), SweepError, "--objective 'peak': one of band, band_position_m, band_angles_rad"),
    (dict(popsize=0), SweepError, "popsize must be ≥ 1 and maxiter ≥ 0"),
    (dict(maxiter=-1), SweepError, "popsize must be ≥ 1 and maxiter ≥ 0"),
    (dict(limit=0.0), SweepError, "--limit must be > 0 N·m, got [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]"),
    (dict(params=["kp"], bounds={"kd": (1.0, 2.0)}), SweepError, "--bounds kd: kd is not tuned (--params kp)"),
    (dict(params=["kp"], bounds={"kx": (1.0, 2.0)}), UnknownParameterError, "no parameter 'kx'"),
    (dict(params=["kp"], bounds={"kp": (2.0, 1.0)}), SweepError, "--bounds kp=2:1: need 0 < LO < HI"),
])  # fmt: skip
def test_tuning_settings_refused(kw, exc, why):
    with pytest.raises(exc) as e:
        TuneSpec.build("omni", **{"quick": True, **kw})
    assert why in str(e.value)


def test_tuning_defaults_the_horizon_and_seeds_the_paper_gains():
    spec = TuneSpec.build("omni", params=["kp"])  # not quick: the tuning horizon, not the 150 s scenario
    assert (spec.space.t_final, spec.space.band_after) == (40.0, 20.0) and spec.bounds == {"kp": (0.15791, 15.791)}
    assert spec.x0() == pytest.approx([math.log10(1.5791)], rel=1e-12)
    later = TuneSpec.build("omni", params=["kp"], band_after=5.0)  # the horizon's default, the band start given
    assert (later.space.t_final, later.space.band_after) == (40.0, 5.0)
    outside = TuneSpec.build("omni", params=["kp"], bounds={"kp": (100.0, 1000.0)}, quick=True)
    assert outside.x0() is None  # the paper's gains outside the bounds are not in the first population


def test_default_bounds_need_one_paper_value_per_group(monkeypatch):
    monkeypatch.setattr(tune_mod, "paper_values", lambda case, names: {n: None for n in names})
    with pytest.raises(SweepError, match=r"kp: the paper's gains differ within this group; give its range with "
                                         r"--bounds kp=LO:HI"):  # fmt: skip
        default_bounds("omni", ["kp"])


def test_report_rows_of_missing_and_failed_evaluations(judge):
    assert _summary_row(None, ["k2"], judge.ratio, judge.feasible) is None
    s = _summary_row(_eval(peaks=(1.0, None, 1.0, 1.0)), ["k2"], judge.ratio, judge.feasible)
    assert s["peak_tau_actuator"] is None and s["peak_over_limit"] is None and s["feasible"] is False
    assert _table_line("x", None, ["k2"]) == "| x | – | – | – | – | – | – | – | – | – |"
    bad = _summary_row(_eval(status="diverged", message="simulation diverged at t = 0.1 s"), ["k2"], judge.ratio,
                       judge.feasible)  # fmt: skip
    assert _table_line("x", bad, ["k2"]) == "| x | 50 | diverged: simulation diverged at t = 0.1 s |" + " |" * 7


# ============================================================================ tuning: runs
TUNE = dict(params=["kp"], quick=True, t_final=0.2, band_after=0.1, popsize=2, maxiter=1, seed=3, plots=False)


def test_a_tuning_on_an_executor_not_entered_says_so(tmp_path):
    with pytest.raises(ExecutorStateError, match="used outside its `with` block"):
        tune("omni", tmp_path, executor=DaskExecutor(workers=1), progress=False, **TUNE)
    assert read_rows(tmp_path / "evaluations.csv")[1] == []  # nothing ran


def test_an_interrupted_tuning_keeps_its_evaluations(tmp_path, capsys):
    with pytest.raises(KeyboardInterrupt):
        tune("omni", tmp_path, executor=_Interrupted(), progress=False, **TUNE)
    err = capsys.readouterr().err
    assert f"mmdyn tune: interrupted; 1 evaluations are in {tmp_path / 'evaluations.csv'}; continue with" in err
    assert len(read_rows(tmp_path / "evaluations.csv")[1]) == 1


def test_tune_command_reports_the_verification(tmp_path, capsys):
    argv = ["tune", "omni", "--params", "kp", "--quick", *OMNI_ARGV, "--popsize", "2", "--maxiter", "1", "--seed",
            "3", "--in-process", "--no-plots", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert "mmdyn tune: omni, gains kp in [0.158, 15.8], peak |τ| ≤ 3 N·m, horizon 0.2 s (band after 0.1 s)" in err
    assert "mmdyn tune: generation 1: best band " in err
    lines = out.splitlines()
    assert lines[0].startswith("mmdyn tune omni: ") and "generations" in lines[0]
    assert [ln.split()[0] for ln in lines[1:5]] == ["paper", "tuned", "paper,", "tuned,"]
    assert lines[3].startswith("  paper, 6 s ") and lines[4].startswith("  tuned, 6 s ")  # the quick run's 6 s
    assert lines[-1] == f"  report {tmp_path / 'tune.md'}"
    md = (tmp_path / "tune.md").read_text()
    assert "Command: `mmdyn tune" in md and "## Over the scenario's full run (6 s, band after" in md
    assert "Tuned band per coordinate: " in md


def test_tune_command_when_nothing_is_feasible(tmp_path, capsys):
    argv = ["tune", "omni", "--params", "kp", "--quick", *OMNI_ARGV, "--popsize", "2", "--maxiter", "1", "--limit",
            "0.001", "--in-process", "--no-plots", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 1
    out, err = capsys.readouterr()
    assert "generation 1: best no feasible gains yet at kp = " in err
    assert "mmdyn tune omni: infeasible: no evaluated gains within --bounds meet the limit and the stability " in err
    assert "over the limit 0.001 N·m by" in err and "widen --bounds, raise --limit or add generations (exit" in err
    assert "  closest (infeasible) kp = " in out and "  tuned " not in out
    md = (tmp_path / "tune.md").read_text()
    assert "**Outcome: infeasible.** No evaluated gains within the bounds (kp ∈ [0.1579, 15.79])" in md
    assert "| closest (infeasible) |" in md and "No evaluated gains were feasible (torque within the limit" in md
    payload = json.loads((tmp_path / "result.json").read_text())
    assert payload["outcome"] == "infeasible" and payload["best"] is None
    assert payload["infeasible_reason"] == payload["closest_infeasible"]["why"]


def test_tune_command_without_any_candidate(tmp_path, monkeypatch, capsys):
    paper = {"kp": 1.5791, "band": 0.1, "peak_tau_cmd": 1.0, "stability_margin": 2.0, "status": "ok"}

    def fake_tune(case, out, **kw):
        assert kw["require_stability"] is False and kw["limit"] == [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
        return TuneResult(case, ["kp"], kw["limit"], "band", False, None, paper, {}, 0, 0, 0, "stopped", tmp_path,
                          "here", 0.0, outcome="infeasible", closest=None,
                          why="no gains within the bounds were evaluated")  # fmt: skip

    monkeypatch.setattr(tune_mod, "tune", fake_tune)
    argv = ["tune", "omni", "--no-require-stability", "--limit", "2,2,2,2,2,2", *QUIET, "--out", str(tmp_path)]
    assert main(argv) == 1
    out, err = capsys.readouterr()
    assert "  closest (infeasible) none within the limit" in out and "  paper            kp = 1.579:" in out
    assert "meet the limit; closest: no gains within the bounds were evaluated; widen --bounds" in err


def test_tune_command_refuses_a_limit_that_is_not_numbers(tmp_path, capsys):
    assert main(["tune", "omni", "--limit", "a,b", *QUIET, "--out", str(tmp_path / "x")]) == 2
    assert "--limit 'a,b': N·m, one number or one per actuator (a,b,…)" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


# ============================================================================ the sweep command
def test_sweep_lists_the_gain_parameters(capsys):
    assert main(["sweep", "omni", "--list-params"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("gain parameters of omni (the others keep the paper's values")
    assert len(lines) == 1 + 18 and lines[1].split()[:4] == ["kp", "1/s²", "paper", "1.5791"]


@pytest.mark.parametrize(("argv", "why"), [
    (["--max-runs", "0"], "--max-runs 0: must be ≥ 1"),
    (["--grid", "kp=1", "--grid", "kp=2"], "--grid kp given twice: give all its values in one --grid kp=a,b,c"),
    (["--random", "kp=1:2", "--random", "kp=2:3", "--samples", "1"], "--random kp given twice"),
    (["--retry-failed"], "--retry-failed goes with --resume"),
])  # fmt: skip
def test_sweep_command_refusals(tmp_path, capsys, argv, why):
    assert main(["sweep", "omni", *argv, *OMNI_ARGV, *QUIET, "--out", str(tmp_path / "x")]) == 2
    assert f"mmdyn sweep: error: {why}" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_the_scheduler_address_is_normalised_before_any_work(tmp_path):
    args = argparse.Namespace(scheduler="10.0.0.5:8786", out=str(tmp_path / "o"))
    sweep_cli._check_early(args, "unused")
    assert args.scheduler == "tcp://10.0.0.5:8786"
    with pytest.raises(AddressError, match="http:// is not a Dask scheduler protocol"):
        sweep_cli._check_early(argparse.Namespace(scheduler="http://h:8787", out=None), str(tmp_path / "o"))


def test_sweep_command_reports_the_robustness_of_each_gain_point(tmp_path, capsys):
    argv = ["sweep", "omni", "--grid", "kp=1:4:9", "--perturb", "0.1", "--perturb-samples", "1", *OMNI_ARGV, *QUIET,
            "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "  18 points: 18 run now, 0 already done; 18 ok, 0 diverged, 0 failed (" in out
    assert out.count(" over 1 perturbed samples (0 diverged, 0 failed):") == 8  # the first 8, then a count
    assert "  kp = 1 over 1 perturbed samples" in out and "    band: nominal " in out
    assert "    peak_tau_cmd: nominal " in out and "× nominal)" in out
    assert "  … 1 more gain points in summary.md" in out
    assert out.count("## Robustness: ") == 0 and (tmp_path / "summary.md").read_text().count("## Robustness: ") == 9


def test_sweep_command_without_a_point_within_the_limits(tmp_path, capsys):
    assert main(["sweep", "omni", "--grid", "kp=4,8", *OMNI_ARGV, *QUIET, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "2 ok, 0 diverged, 0 failed" in out and "best within the effort limits" not in out
    rows = read_rows(tmp_path / "results.csv")[1]
    assert all(r["limit_ratio"] > 1 for r in rows)  # the premise: every run beyond the effort limits


def test_sigterm_stops_a_command_like_ctrl_c():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("a SIGTERM handler can only be installed in the main thread")  # (else the kill ends pytest)
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt), sweep_cli._sigterm_as_interrupt():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # interrupted by the handler long before
    assert signal.getsignal(signal.SIGTERM) is before


def test_sigterm_is_left_alone_outside_the_main_thread():
    before, seen = signal.getsignal(signal.SIGTERM), []

    def body():
        with sweep_cli._sigterm_as_interrupt():
            seen.append(signal.getsignal(signal.SIGTERM))

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert seen == [before]  # signal.signal raised ValueError there: the command runs unchanged


# ============================================================================ sweep.bench
class _FakeCluster(InProcessExecutor):
    """Stands for a LocalCluster of ``workers`` (runs here); optionally corrupts or fails the runs."""

    made: list = []

    def __init__(self, workers=None, corrupt=False, fail=False):
        self.workers, self.corrupt, self.fail = workers, corrupt, fail
        self.description = f"fake cluster of {workers}"
        _FakeCluster.made.append(workers)

    def imap_unordered(self, fn, tasks, keys=None):
        for i, row in super().imap_unordered(fn, tasks, keys):
            if self.fail:
                row = RuntimeError("worker lost")
            elif self.corrupt and isinstance(row, dict):
                row = dict(row, band=row["band"] * 2)
            yield i, row


def test_sweep_benchmark_in_every_mode(monkeypatch):
    _FakeCluster.made = []
    monkeypatch.setattr(sweep_bench, "DaskExecutor", _FakeCluster)
    b = sweep_bench.benchmark("omni", runs=2, t_final=0.2, workers=(1, 2))
    assert _FakeCluster.made == [1, 2] and list(b["modes"]) == ["in-process", "dask-1", "dask-2"]
    assert (b["runs"], b["steps_per_run"], b["dt_s"]) == (2, 40, 0.005) and b["identical_metrics"] is True
    for n, mode in ((1, "in-process"), (1, "dask-1"), (2, "dask-2")):
        m = b["modes"][mode]
        assert (m["workers"], m["runs"], m["processes"], m["identical"]) == (n, 2, 1, True)
    assert b["modes"]["dask-2"]["executor"] == "fake cluster of 2"
    assert b["scaling_2_over_1"] == b["modes"]["dask-2"]["runs_per_s"] / b["modes"]["dask-1"]["runs_per_s"]
    text = sweep_bench.format_benchmark(b)
    assert text.startswith("sweep benchmark: omni, 2 runs of 0.2 s (40 steps of 0.005 s each)")
    assert "scaling, 2 workers over 1: " in text and text.endswith("metrics identical in every mode: yes")


def test_sweep_benchmark_flags_metrics_that_differ(monkeypatch):
    monkeypatch.setattr(sweep_bench, "DaskExecutor", lambda workers: _FakeCluster(workers, corrupt=True))
    b = sweep_bench.benchmark("omni", runs=2, t_final=0.2, workers=(1,), band_after=0.05)
    assert b["modes"]["in-process"]["identical"] is True and b["modes"]["dask-1"]["identical"] is False
    assert b["identical_metrics"] is False and "scaling_2_over_1" not in b
    assert sweep_bench.format_benchmark(b).endswith("metrics identical in every mode: NO")
    monkeypatch.setattr(sweep_bench, "DaskExecutor", lambda workers: _FakeCluster(workers, fail=True))
    with pytest.raises(RuntimeError, match="worker lost"):
        sweep_bench.benchmark("omni", runs=2, t_final=0.2, workers=(1,), in_process=False)


def test_sweep_benchmark_report_without_a_load_average():
    mode = {"runs_per_s": 2.0, "wall_s": 1.0, "mean_run_s": 0.5, "efficiency": 1.0, "processes": 1}
    m = {"cpu": "toy", "logical_cores": 2, "python": "3.11", "load_average": None}
    b = {"case": "omni", "runs": 2, "t_final_s": 0.2, "steps_per_run": 40, "dt_s": 0.005, "machine_before": m,
         "machine_after": dict(m, load_average=[0.5, 0.25, 0.125]), "modes": {"dask-1": mode},
         "identical_metrics": True}  # fmt: skip
    text = sweep_bench.format_benchmark(b)
    assert "load average – before, 0.50/0.25/0.12 after" in text and "scaling" not in text
    assert sweep_bench.machine()["logical_cores"] == os.cpu_count()
