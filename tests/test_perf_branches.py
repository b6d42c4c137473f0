"""The branches of ``mmdyn bench`` (mmdyn.perf) the smoke runs do not take: the command's
parts switched on and off, a part that cannot run, the machine description without
``/proc/cpuinfo`` or a load average, robots without a compiled path, the formatting of
targets met and missed.  Structure and values only — no timing is asserted (the machine
is shared); the timed parts are stubbed where only their plumbing is under test.
"""

from __future__ import annotations

import io as _io
import json
import os
from pathlib import Path

import numpy as np
import pytest

import mmdyn
import mmdyn.optional
import mmdyn.perf.bench as bench
import mmdyn.perf.derivatives as derivatives
import mmdyn.perf.observer as observer
import mmdyn.perf.overhead as overhead
import mmdyn.perf.robots as robots
import mmdyn.viz
from mmdyn.cli import build_parser, main
from mmdyn.exceptions import InvalidArgumentError, MmdynError, OutputPathError

CASTER = str(Path(__file__).parent / "data" / "caster_mimic.urdf")


@pytest.fixture(scope="module")
def caster():
    """A robot with rolling casters: no compiled reduction, so the numpy path everywhere."""
    robot = mmdyn.load(CASTER)
    assert robot.compiled is None and robot.dynamics.fast is None
    return robot


# ----------------------------------------------------------------------------- mmdyn bench (the command)
def _bench_args(*argv: str):
    return build_parser().parse_args(["bench", *argv])


@pytest.mark.parametrize("repeat", ["0", "1001"])
def test_bench_refuses_a_repeat_count_out_of_range(capsys, repeat, monkeypatch):
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: pytest.fail("the benchmark ran"))
    assert main(["bench", "--repeat", repeat]) == 2
    err = capsys.readouterr().err
    assert f"--repeat must be a count in [1, 1000], got {repeat}; pass a positive count (default 3)" in err
    with pytest.raises(InvalidArgumentError):
        _bench_args("--repeat", repeat).func(_bench_args("--repeat", repeat))


def test_bench_checks_the_json_path_before_measuring(tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "run_bench", lambda *a, **k: pytest.fail("the benchmark ran before the check"))
    args = _bench_args("--json", str(tmp_path))  # a folder, not a file
    with pytest.raises(OutputPathError, match="is a folder; give a file name"):
        args.func(args)


class _Parts:
    """Stand-ins for the timed parts of ``mmdyn bench``, recording how each was called."""

    def __init__(self, monkeypatch, *, observer_error=None, crocoddyl=False):
        self.calls: dict[str, object] = {}
        res = {"machine": "test machine", "cases": []}

        def run_bench(cases, repeat=3, **kw):
            self.calls["run_bench"] = (cases, repeat)
            return dict(res)

        def observer_slowdown():
            if observer_error is not None:
                raise observer_error
            self.calls["observer"] = True
            return {"fake": "observer"}

        def bench_derivatives(repeat):
            self.calls["derivatives"] = repeat
            return [{"fake": "derivatives"}]

        def bench_robot_steps(repeat):
            self.calls["robots"] = repeat
            return [{"fake": "robots"}]

        def bench_ocp(repeat):
            self.calls["ocp"] = repeat
            return {"fake": "ocp"}

        monkeypatch.setattr(bench, "run_bench", run_bench)
        monkeypatch.setattr(bench, "format_table", lambda r: "TABLE")
        monkeypatch.setattr(observer, "observer_slowdown", observer_slowdown)
        monkeypatch.setattr(observer, "format_observer", lambda r: "OBSERVER LINE")
        monkeypatch.setattr(derivatives, "bench_derivatives", bench_derivatives)
        monkeypatch.setattr(derivatives, "format_derivatives_table", lambda r: "DERIVATIVES TABLE")
        monkeypatch.setattr(robots, "bench_robot_steps", bench_robot_steps)
        monkeypatch.setattr(robots, "format_robot_steps", lambda r: "ROBOTS TABLE")
        import mmdyn.perf.ocp as ocp

        monkeypatch.setattr(ocp, "bench_ocp", bench_ocp)
        monkeypatch.setattr(ocp, "format_ocp", lambda r: "OCP TABLE")
        real = mmdyn.optional.available
        monkeypatch.setattr(mmdyn.optional, "available", lambda name: crocoddyl if name == "crocoddyl" else real(name))


def test_bench_runs_every_part_and_writes_them_to_json(tmp_path, monkeypatch, capsys):
    parts = _Parts(monkeypatch, crocoddyl=True)
    out = tmp_path / "bench.json"
    assert main(["bench", "diff", "--repeat", "1", "--json", str(out)]) == 0
    assert parts.calls == {"run_bench": (("diff",), 1), "observer": True, "derivatives": 3, "robots": 3, "ocp": 3}
    text = capsys.readouterr().out
    assert text.split("\n")[:5] == ["TABLE", "OBSERVER LINE", "DERIVATIVES TABLE", "ROBOTS TABLE", "OCP TABLE"]
    written = json.loads(out.read_text())
    assert written == {"machine": "test machine", "cases": [], "observer": {"fake": "observer"},
                       "derivatives": [{"fake": "derivatives"}], "robots": [{"fake": "robots"}],
                       "ocp": {"fake": "ocp"}}  # fmt: skip


def test_bench_says_why_a_part_was_not_measured(monkeypatch, capsys):
    parts = _Parts(monkeypatch, observer_error=MmdynError("meshcat is not installed"), crocoddyl=False)
    assert main(["bench", "--repeat", "5", "--no-derivatives", "--no-robots"]) == 0
    assert parts.calls == {"run_bench": (("omni", "diff", "diff-5ms"), 5)}  # the default cases; nothing else ran
    text = capsys.readouterr().out
    assert "live observer: not measured (meshcat is not installed)" in text
    assert 'optimal control: not measured (crocoddyl is not installed: pip install "mmdyn[ocp]")' in text
    assert "DERIVATIVES" not in text and "ROBOTS" not in text


def test_bench_switches_leave_out_their_parts(tmp_path, monkeypatch, capsys):
    parts = _Parts(monkeypatch, crocoddyl=True)
    out = tmp_path / "only.json"
    argv = ["bench", "omni", "--no-observer", "--no-derivatives", "--no-robots", "--no-ocp", "--json", str(out)]
    assert main(argv) == 0
    assert parts.calls == {"run_bench": (("omni",), 3)}
    assert capsys.readouterr().out.strip() == "TABLE"
    assert json.loads(out.read_text()) == {"machine": "test machine", "cases": []}


# ----------------------------------------------------------------------------- machine, run_bench, targets
def test_machine_info_without_cpuinfo_or_load_average(monkeypatch):
    def no_file(*a, **k):
        raise OSError("no /proc here")

    monkeypatch.setattr(bench, "open", no_file, raising=False)
    monkeypatch.setattr(bench.platform, "processor", lambda: "fallback cpu")
    monkeypatch.delattr(os, "getloadavg")
    m = bench.machine_info()
    assert m["cpu"] == "fallback cpu" and m["load_average"] is None
    assert bench.machine().startswith("fallback cpu, ") and "load n/a;" in bench.machine()


def test_machine_info_when_cpuinfo_names_no_model(monkeypatch):
    monkeypatch.setattr(bench, "open", lambda *a, **k: _io.StringIO("processor\t: 0\nflags\t: fpu\n"), raising=False)
    monkeypatch.setattr(bench.platform, "processor", lambda: "")
    monkeypatch.setattr(bench.platform, "machine", lambda: "toy64")
    assert bench.machine_info()["cpu"] == "toy64"  # no "model name" line: the platform's name


def test_run_bench_adds_the_overhead_unless_told_not_to(monkeypatch):
    seen = []
    monkeypatch.setattr(bench, "bench_case", lambda name, repeat: seen.append((name, repeat)) or {"case": name})
    monkeypatch.setattr(overhead, "overhead", lambda: [{"robot": "stub", "compiled": False}])
    res = bench.run_bench(("omni", "diff"), repeat=2)
    assert seen == [("omni", 2), ("diff", 2)] and res["cases"] == [{"case": "omni"}, {"case": "diff"}]
    assert res["overhead"] == [{"robot": "stub", "compiled": False}] and isinstance(res["machine"], str)
    assert "overhead" not in bench.run_bench(("omni",), repeat=1, overhead=False)


def test_targets_met_need_no_cap_note():
    case = {"case": "omni", "b_full_run_s": 0.5, "real_time_factor": 300.0, "bare_calls_real_time_factor": 900.0,
            "b_over_c": 2.5}  # fmt: skip
    line = bench.format_targets({"cases": [case]}).splitlines()[1]
    assert line == "  omni: 0.50 s ✓, 300× ✓, b/c 2.50 ✗"  # no "(the bare calls alone allow …)" when met


# ----------------------------------------------------------------------------- the live observer's cost
class _Recorder:
    def __init__(self):
        self.started, self.updates, self.closed = None, [], 0

    def start(self, robot, info):
        self.started = info

    def update(self, t, q, eta, tau):
        self.updates.append((t, q, eta, tau))

    def close(self):
        self.closed += 1


def test_the_stand_in_loop_tells_the_observer_of_every_step(diff):
    ts = np.array([0.0, 1.0, 2.0])
    qs = np.tile(diff.neutral(), (3, 1))
    rec = _Recorder()
    wall = observer._fake_run(diff, rec, qs, ts, 7, 2e-5)
    assert wall >= 0.0 and rec.closed == 1
    assert np.array_equal(rec.started["paths"]["base_desired"], qs[:, :2]) and rec.started["dt"] == 0.01
    # past the end of ts the times continue by whole periods of ts[-1]: 0, 1, 2, 2, 3, 4, 4
    assert [u[0] for u in rec.updates] == [0.0, 1.0, 2.0, 2.0, 3.0, 4.0, 4.0]
    assert all(u[2].shape == (diff.n_eta,) and not u[3].any() for u in rec.updates)
    null = observer._Null()  # the no-op observer takes the same calls
    null.start(diff, {})
    null.update(0.0, qs[0], None, None)
    null.close()


class _FakeMeshcat(_Recorder):
    made: list = []

    def __init__(self, robot, rate_hz):
        super().__init__()
        self.rate_hz, self.shut = rate_hz, 0
        self.stats = {"updates": 0, "draws": 3}
        _FakeMeshcat.made.append(self)

    def update(self, t, q, eta, tau):
        super().update(t, q, eta, tau)
        self.stats["updates"] += 1

    def shutdown(self):
        self.shut += 1


def test_observer_slowdown_reports_the_observer_and_shuts_it_down(monkeypatch):
    _FakeMeshcat.made = []
    monkeypatch.setattr(mmdyn.viz, "MeshcatObserver", _FakeMeshcat, raising=False)
    res = observer.observer_slowdown(steps=4, step_s=0.0, repeat=2, rate_hz=12.0)
    (obs,) = _FakeMeshcat.made
    assert obs.rate_hz == 12.0 and obs.shut == 1 and obs.closed == 2
    assert res["observer_stats"] == {"updates": 8, "draws": 3}  # two timed runs of 4 steps; the warm-up is a no-op
    assert len(res["null_wall_s"]) == len(res["meshcat_wall_s"]) == 2 and res["steps"] == 4
    assert res["slowdown"] == min(res["meshcat_wall_s"]) / min(res["null_wall_s"]) - 1.0
    assert "draws" in observer.format_observer(res) and "(best of 2)" in observer.format_observer(res)


def test_observer_slowdown_shuts_the_server_down_when_a_run_fails(monkeypatch):
    class Broken(_FakeMeshcat):
        def update(self, t, q, eta, tau):
            raise RuntimeError("the stream broke")

    _FakeMeshcat.made = []
    monkeypatch.setattr(mmdyn.viz, "MeshcatObserver", Broken, raising=False)
    with pytest.raises(RuntimeError, match="the stream broke"):
        observer.observer_slowdown(steps=2, step_s=0.0, repeat=1)
    assert _FakeMeshcat.made[0].shut == 1  # the finally: no meshcat server left running


# ----------------------------------------------------------------------------- boundary overhead
def test_robot_without_a_compiled_path_has_no_overhead_row(caster):
    assert overhead.robot_overhead(caster) == {"robot": caster.name, "compiled": False}
    with pytest.raises(MmdynError, match="no compiled path, so no unprotected twin to time the thread safety"):
        overhead.unprotected(caster)


def test_paired_rounds_alternate_their_order(monkeypatch):
    order = []
    cost = {"public": 10.0, "compiled": 4.0}
    monkeypatch.setattr(overhead, "_time", lambda fn, states: order.append(fn.__name__) or cost[fn.__name__])

    def public():
        pass

    def compiled():
        pass

    best_p, best_c, over = overhead._paired(public, compiled, [()], 3)
    assert order == ["public", "compiled", "compiled", "public", "public", "compiled"]
    assert (best_p, best_c, over) == (10.0, 4.0, 6.0)


def test_overhead_of_named_robots():
    (row,) = overhead.overhead(("diff",), number=2, rounds=2, new_states=2)
    assert row["robot"] == "diff" and row["compiled"] is True
    assert {"new_eta_dot_over_us", "threads_over_us", "new_threads_over_us"} <= set(row)
    assert all(np.isfinite(row[k]) for k in row if k.endswith("_us"))


def test_format_overhead_leaves_out_what_a_row_lacks():
    same = {"eta_dot_us": 2.0, "eta_dot_compiled_us": 1.5, "eta_dot_over_us": 0.5, "reduced_us": 3.0,
            "reduced_compiled_us": 2.0, "reduced_over_us": 1.0}  # fmt: skip
    text = overhead.format_overhead([{"robot": "r", "compiled": True, **same}])
    assert "r (same state): eta_dot 2.00 µs vs 1.50 µs (+0.50 µs); reduced 3.00 µs vs 2.00 µs (+1.00 µs)" in text
    assert "new states" not in text and "thread safety" not in text


# ----------------------------------------------------------------------------- per-robot step cost
def test_robot_steps_take_the_numpy_path_without_a_compiled_form(monkeypatch):
    monkeypatch.setitem(robots.ROBOTS, "caster", (CASTER, {}))
    (row,) = robots.bench_robot_steps(("caster",), steps=3, repeat=1)
    assert row["path"] == "numpy" and row["loop"] == "python"
    assert row["steps"] == 5 and row["loop_steps"] == 5  # the numpy path: max(5, steps // 20) steps
    assert "caster" in robots.format_robot_steps([row]) and "numpy" in robots.format_robot_steps([row])


def test_robot_steps_leave_out_robots_that_cannot_be_loaded(monkeypatch):
    monkeypatch.setitem(robots.ROBOTS, "gone", ("tests/data/no_such_robot.urdf", {}))
    assert robots._load("gone") is None
    real = mmdyn.optional.available
    monkeypatch.setattr(mmdyn.optional, "available", lambda n: False if n == "example_robot_data" else real(n))
    monkeypatch.setattr(robots, "_load", lambda name: pytest.fail(f"{name} was loaded") if name != "gone" else None)
    assert robots.bench_robot_steps(("gone", "tiago", "tiago_pro"), steps=3, repeat=1) == []
    assert robots.format_robot_steps([]).endswith("median of 0 repetitions (wall; numpy-path robots over fewer steps)")


def test_robots_from_example_robot_data_load_by_package_path():
    pytest.importorskip("example_robot_data")
    robot = robots._load("tiago_pro")
    assert type(robot.base_type).__name__ == "Mecanum" and robot.compiled is not None
    (row,) = robots.bench_robot_steps(("tiago_pro",), steps=3, repeat=1)
    assert (row["robot"], row["nv"], row["path"]) == ("tiago_pro", robot.nv, "compiled") and row["steps"] == 3


def test_the_kind_law_of_a_holonomic_base(omni, diff):
    from mmdyn.control.generic import ArmLeaderFollower, HolonomicComputedTorque

    law, ref = robots._kind_law(omni)
    assert isinstance(law, HolonomicComputedTorque) and law.kp.tolist() == [25.0] * len(law.kp)
    assert isinstance(robots._kind_law(diff)[0], ArmLeaderFollower)


def test_the_general_loop_on_a_compiled_robot_times_steps_steps(diff):
    loop, us, n = robots._closed_loop_cost(diff, 1e-3, 4, 1, closed_loop=False)
    assert loop == "python" and n == 4 and us > 0  # (the compiled loop would time 5 × 4)


# ----------------------------------------------------------------------------- derivatives, ocp
def test_derivatives_bench_of_the_body_frame_omni():
    body, diff = derivatives.bench_derivatives(["omni-body", "diff"], states=2, repeat=1)
    assert body["robot"] == "omni-body" and body["states"] == 2 and body["repeat"] == 1
    assert (body["nv"], body["n_eta"]) == (mmdyn.load("omni").nv, mmdyn.load("omni").n_eta)
    assert (diff["robot"], diff["nv"], diff["n_eta"]) == ("diff", 7, 4)


def test_derivatives_table_names_the_robots_that_miss_the_target():
    base = {"nv": 7, "n_eta": 4, "f_cpu_us": 1.0, "df_cpu_us": 2.0, "df_over_f": 2.0, "aba_us": 1.0,
            "daba_us": 2.0, "cpu_daba_over_aba": 2.0, "step_us": 1.0, "dstep_us": 2.0, "cpu_dstep_over_step": 2.0,
            "repeat": 3}  # fmt: skip
    rows = [dict(base, robot="fast", cpu_df_over_f=2.0), dict(base, robot="slow", cpu_df_over_f=5.5)]
    last = derivatives.format_derivatives_table(rows).splitlines()[-1]
    assert last == "target ∂f ≤ 4× f: met by fast; missed by slow (5.50×)"
    assert derivatives.format_derivatives_table([]).splitlines()[-1] == "target ∂f ≤ 4× f: met by none"


def test_ocp_bench_without_the_plain_node():
    pytest.importorskip("crocoddyl")
    from mmdyn.perf.ocp import bench_robot_ocp, format_ocp

    r = bench_robot_ocp("diff", repeat=1, calls=2, solves=1, plain=False)
    assert "node_plain_us" not in r and "node_plain_ratio" not in r
    assert all("node_plain" not in rep for rep in r["repetitions"])
    assert np.isfinite(r["node_ratio"]) and r["node_ratio"] > 0
    row = format_ocp({"robots": [r]}).splitlines()[-1]
    assert " | – | " in row  # the plain node's column
