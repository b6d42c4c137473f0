"""``mmdyn bench [CASE ...] [--repeat N] [--json FILE] [--no-observer] [--no-derivatives] [--no-robots] [--no-ocp]``."""

from __future__ import annotations

import argparse

__all__ = ["add_parsers", "cmd_bench"]


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add the ``bench`` command to the CLI's sub-parsers."""
    p = sub.add_parser(
        "bench",
        help="benchmark the simulation path against a straightforward numpy loop and bare Pinocchio",
        description="Per-step costs of (a) a straightforward reference loop, (b) mmdyn's simulation "
        "path and (c) the bare Pinocchio calls a step needs, with the ratios b/a and b/c, measured in one run.",
    )
    p.add_argument("cases", nargs="*", choices=["omni", "diff", "diff-5ms", []], metavar="CASE",
                   help="omni, diff (1 ms) and/or diff-5ms (default: all three)")  # fmt: skip
    p.add_argument("--repeat", type=int, default=3, help="repetitions; medians are reported (default 3)")
    p.add_argument("--json", metavar="FILE", help="also write the numbers as JSON (atomically)")
    p.add_argument(
        "--no-observer",
        action="store_true",
        help="skip the live observer's slowdown (a meshcat server streaming a stand-in loop)",
    )
    p.add_argument(
        "--no-derivatives",
        action="store_true",
        help="skip the cost of the reduced dynamics' derivatives against one forward-dynamics call",
    )
    p.add_argument(
        "--no-robots",
        action="store_true",
        help="skip the µs per simulation step of each robot (papers', TIAGo family, skid-steer)",
    )
    p.add_argument(
        "--no-ocp",
        action="store_true",
        help="skip the optimal-control node and Box-FDDP solve against crocoddyl's native model built on the spot",
    )
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    """``mmdyn bench``: run the benchmarks, print the tables (and write ``--json``); exit status 0."""
    from .. import io
    from ..exceptions import InvalidArgumentError, MmdynError
    from .bench import format_table, run_bench

    if not 1 <= args.repeat <= 1000:
        raise InvalidArgumentError(
            f"--repeat must be a count in [1, 1000], got {args.repeat}; pass a positive count (default 3)"
        )
    if args.json:
        io.check_output_file(args.json)  # before the benchmark, not after it
    res = run_bench(tuple(args.cases) or ("omni", "diff", "diff-5ms"), repeat=args.repeat)
    print(format_table(res))
    if not args.no_observer:
        from .observer import format_observer, observer_slowdown

        try:
            res["observer"] = observer_slowdown()
            print(format_observer(res["observer"]))
        except MmdynError as exc:  # meshcat missing or its server cannot start: say so, keep the rest
            print(f"live observer: not measured ({exc})")
    if not args.no_derivatives:
        from .derivatives import bench_derivatives, format_derivatives_table

        res["derivatives"] = bench_derivatives(repeat=max(3, args.repeat))
        print(format_derivatives_table(res["derivatives"]))
    if not args.no_robots:
        from .robots import bench_robot_steps, format_robot_steps

        res["robots"] = bench_robot_steps(repeat=max(3, args.repeat))
        print(format_robot_steps(res["robots"]))
    if not args.no_ocp:
        from ..optional import available

        if available("crocoddyl"):
            from .ocp import bench_ocp, format_ocp

            res["ocp"] = bench_ocp(repeat=max(3, args.repeat))
            print(format_ocp(res["ocp"]))
        else:
            print('optimal control: not measured (crocoddyl is not installed: pip install "mmdyn[ocp]")')
    if args.json:
        io.write_json(args.json, res)
    return 0
