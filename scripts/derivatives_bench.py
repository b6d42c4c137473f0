#!/usr/bin/env python3
"""Benchmark the analytic derivatives against one evaluation of the reduced dynamics.

    python scripts/derivatives_bench.py [diff omni omni-body tiago ...] [--states 200] [--repeat 7] [--json out.json]

Prints, per robot, the cost of ``robot.eta_dot`` (f) and ``robot.eta_dot_derivatives``
(∂f), their ratio (target ≤ 4), Pinocchio's own ABA / ABA-derivatives on the tree for
context, and one ZOH RK4 step against its derivatives (medians of interleaved repetitions).
"""

import argparse
import json
import sys

from mmdyn.perf.derivatives import bench_derivatives, format_derivatives_table


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("robots", nargs="*", default=["diff", "omni", "omni-body", "tiago"])
    ap.add_argument("--states", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", default=None, help="also write the rows to this JSON file")
    args = ap.parse_args(argv)
    rows = bench_derivatives(args.robots, states=args.states, repeat=args.repeat)
    print(format_derivatives_table(rows))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
