"""``mmdyn bench``'s optimal-control part (mmdyn.perf.ocp): the report's structure only —
every number present, finite and positive, the call counts whole — never a timing."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("crocoddyl")

from mmdyn.perf.ocp import bench_ocp, format_ocp, native_tree  # noqa: E402


def test_the_ocp_bench_reports_node_and_solve_against_native(robots):
    res = bench_ocp(("diff",), repeat=1, calls=5, solves=1, plain=True)
    (r,) = res["robots"]
    for key in ("node_mmdyn_us", "node_native_us", "node_ratio", "solve_mmdyn_ms", "solve_native_ms", "solve_ratio",
                "node_plain_us", "node_plain_ratio", "node_native_base_arm_us", "node_ratio_base_arm"):  # fmt: skip
        assert np.isfinite(r[key]) and r[key] > 0, key
    for side in ("mmdyn", "native"):
        c = r["calls_per_solve"][side]
        assert c["calc"] >= r["horizon"] + 1 and c["calcDiff"] >= r["horizon"] + 1, (side, c)  # a rollout, a direction
    assert r["native_locked"] == ["wheel_left_joint", "wheel_right_joint"]  # massless: singular free dynamics
    table = format_ocp(res)
    assert "| diff (nv 7, nη 4; native nu 5, locked wheel_left_joint, wheel_right_joint) |" in table


def test_the_native_tree_keeps_every_massive_joint(robots):
    omni = robots["omni"]
    q, eta = omni.random_state(np.random.default_rng(0))
    model, x0, locked = native_tree(omni, q, omni.v(q, eta))
    assert locked == [] and model is omni.model and x0.size == omni.model.nq + omni.model.nv


def test_bench_command_has_the_ocp_switch():
    import argparse

    from mmdyn.perf.cli import add_parsers

    parser = argparse.ArgumentParser()
    add_parsers(parser.add_subparsers())
    assert parser.parse_args(["bench", "--no-ocp"]).no_ocp is True
    assert parser.parse_args(["bench", "diff"]).no_ocp is False


def test_the_base_and_arm_tree_locks_the_wheels(robots):
    omni = robots["omni"]
    q, eta = omni.random_state(np.random.default_rng(0))
    model, x0, locked = native_tree(omni, q, omni.v(q, eta), lock_wheels=True)
    assert locked == list(omni.wheel_joints) and model.nv == omni.model.nv - len(omni.wheel_joints)
    assert x0.size == model.nq + model.nv
