"""``mmdyn mpc [CASE…] [--out DIR] [--quick] [--limit NM]``: MPC vs computed torque."""

from __future__ import annotations

import argparse
import sys

from ...cases.registry import names

__all__ = ["add_parsers", "cmd_mpc"]


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``mpc`` command to the CLI's sub-parsers."""
    p = subparsers.add_parser(
        "mpc",
        help="receding-horizon optimal control (crocoddyl Box-FDDP) on the papers' tasks, beside computed torque",
        description='Run MPC on the reduced dynamics (needs crocoddyl: pip install "mmdyn[ocp]") and the '
        "computed-torque runs it is compared with; write DIR/ with data, figures, replays and mpc.md.\n\n"
        "cases: " + ", ".join(names(kind="mpc")) + " (default: all; a few minutes in all)",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("cases", nargs="*", metavar="CASE", help="cases to run (default: all)")
    p.add_argument("--out", default="mpc", metavar="DIR", help="output folder (default: ./mpc)")
    p.add_argument("--quick", action="store_true", help="short runs for CI (seconds); numbers are not the comparison's")
    p.add_argument(
        "--limit",
        type=float,
        metavar="NM",
        help="torque box |u| ≤ NM on every actuator (default: 3 N·m omni, the effort limits diff)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars (they show on a terminal only)")
    p.add_argument(
        "--force", action="store_true", help="write into an --out folder that holds files mmdyn did not write there"
    )
    p.set_defaults(func=cmd_mpc)


def cmd_mpc(args: argparse.Namespace) -> int:
    """``mmdyn mpc``: run MPC beside computed torque, write the report, print its path (exit status 0)."""
    from .mpc import run_mpc

    cmd = (
        "mmdyn mpc"
        + "".join(f" {c}" for c in args.cases)
        + (" --quick" if args.quick else "")
        + (f" --limit {args.limit:g}" if args.limit is not None else "")
    )
    report = run_mpc(
        args.cases,
        out=args.out,
        quick=args.quick,
        progress=not args.no_progress and sys.stderr.isatty(),
        command=cmd,
        force=args.force,
        limit=args.limit,
    )
    print(f"mmdyn mpc: report written to {report}")
    return 0
