"""The benchmark command: the live observer's slowdown and the derivatives' cost are benchmark numbers
(``mmdyn bench``), not test assertions."""

from __future__ import annotations

from mmdyn.perf.observer import format_observer


def test_observer_line_reports_the_measurement():
    res = {
        "steps": 1500,
        "step_s": 4e-4,
        "rate_hz": 30.0,
        "null_wall_s": [0.61, 0.6],
        "meshcat_wall_s": [0.64, 0.65],
        "slowdown": 0.64 / 0.6 - 1,
        "observer_stats": {
            "overhead_fraction": 0.061,
            "update_time_s": 0.04,
            "draw_time_s": 0.0385,
            "updates": 1500,
            "draws": 12,
        },
    }
    line = format_observer(res)
    assert line.startswith("live observer (meshcat, 30 Hz): 6.7 % slowdown of a 1500 × 400 µs loop (best of 2)")
    assert "overhead 6.1 % of the wall time, 1.0 µs bookkeeping per update, 12 draws" in line


def test_bench_command_has_the_observer_switch():
    import argparse

    from mmdyn.perf.cli import add_parsers

    parser = argparse.ArgumentParser()
    add_parsers(parser.add_subparsers())
    args = parser.parse_args(["bench", "diff", "--no-observer"])
    assert args.no_observer is True and args.cases == ["diff"]


def test_bench_command_has_the_derivatives_switch():
    import argparse

    from mmdyn.perf.cli import add_parsers

    parser = argparse.ArgumentParser()
    add_parsers(parser.add_subparsers())
    assert parser.parse_args(["bench", "diff", "--no-derivatives"]).no_derivatives is True
    assert parser.parse_args(["bench", "diff"]).no_derivatives is False
    assert parser.parse_args(["bench", "--no-robots"]).no_robots is True


def test_robot_step_table_covers_each_path():
    """The per-robot step benchmark runs (a handful of steps) and says which path each takes."""
    from mmdyn.perf.robots import bench_robot_steps, format_robot_steps

    rows = bench_robot_steps(("diff", "skid_arm"), steps=3, repeat=1)
    assert [r["robot"] for r in rows] == ["diff", "skid_arm"]
    assert all(r["path"] == "compiled" and r["us_per_step"] > 0 for r in rows)
    table = format_robot_steps(rows)
    assert "diff" in table and "skid_arm" in table and "µs/step" in table
