"""``mmdyn reproduce [CASE…] [--out DIR] [--quick] [--meshcat] [--no-progress]``."""

from __future__ import annotations

import argparse
import sys

__all__ = ["add_parsers", "cmd_reproduce"]


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` command to the CLI's sub-parsers."""
    from .titles import CASE_TITLES

    cases = "\n".join(f"  {k:<17} {v}" for k, v in CASE_TITLES.items())
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce both papers' results: simulations, figures and a report of claims vs measurements",
        description="Run the papers' cases and write DIR/ with data (npz + JSON), figures (PNG), "
        "replays (HTML) and report.md.\n\ncases:\n" + cases + "\n  groups: all (default), paper, diff, robustness",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("cases", nargs="*", metavar="CASE", help="cases to run (default: all)")
    p.add_argument("--out", default="reproduction", metavar="DIR", help="output folder (default: ./reproduction)")
    p.add_argument("--quick", action="store_true", help="short runs for CI (seconds); numbers are not the papers'")
    p.add_argument("--meshcat", action="store_true", help="stream the runs live to a meshcat viewer")
    p.add_argument(
        "--no-progress", action="store_true", help="no progress: neither the bars (on a terminal) nor the line per case"
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into an --out folder that holds files mmdyn did not write there (same names replaced)",
    )
    p.set_defaults(func=cmd_reproduce)


def cmd_reproduce(args: argparse.Namespace) -> int:
    """``mmdyn reproduce``: run the cases, write the report, print its path (exit status 0)."""
    from . import reproduce, resolve_cases

    resolve_cases(args.cases)  # unknown names fail before anything runs
    cmd = "mmdyn reproduce" + "".join(f" {c}" for c in args.cases) + (" --quick" if args.quick else "")
    report = reproduce(
        args.cases,
        out=args.out,
        quick=args.quick,
        meshcat=args.meshcat,
        progress=not args.no_progress and sys.stderr.isatty(),
        command=cmd,
        force=args.force,
        log=not args.no_progress,
    )
    print(f"mmdyn reproduce: report written to {report}")
    return 0
