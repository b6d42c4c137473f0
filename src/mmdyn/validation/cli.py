"""``mmdyn validate [ROBOT ...] [--samples N] [--out DIR]``."""

from __future__ import annotations

import argparse
import time
from collections.abc import Iterable
from typing import Any

__all__ = ["add_parsers", "cmd_validate"]


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Add the ``validate`` command to the CLI's sub-parsers."""
    p = sub.add_parser(
        "validate",
        help="cross-check the papers' closed-form appendices against mmdyn (Pinocchio) and MuJoCo",
        description="Evaluate every entry of the papers' printed models next to mmdyn's Pinocchio model, "
        "over random parameters and states, diagnose each mismatch, and write validation.md/.json.",
    )
    p.add_argument("robots", nargs="*", choices=["diff", "omni", []], metavar="ROBOT",
                   help="diff and/or omni (default: both)")  # fmt: skip
    p.add_argument("--samples", type=int, default=1000, metavar="N", help="(q, q̇) samples per robot (default 1000)")
    p.add_argument("--out", default="validation", metavar="DIR", help="report folder (default: ./validation)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--no-symbolic", action="store_true", help="skip the exact sympy derivations (faster)")
    p.add_argument("--no-engine", action="store_true", help="skip the MuJoCo cross-check")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into an --out folder that holds files mmdyn did not write there (same names replaced)",
    )
    p.set_defaults(func=cmd_validate)


def cmd_validate(args: argparse.Namespace) -> int:
    """``mmdyn validate``: run the cross-checks and write the report (exit status 1 if a mismatch is undiagnosed)."""
    from ..exceptions import MmdynError
    from ..io import OutputFolder

    if args.samples < 1:
        raise MmdynError(f"--samples must be >= 1, got {args.samples}")
    # the folder is checked, locked and kept for the whole run: no work is lost to a bad --out
    with OutputFolder(args.out, force=args.force):
        return _validate(args)


def _validate(args: argparse.Namespace) -> int:
    from .report import ROBOTS, run_validation, write_report

    progress = None
    if not args.no_progress:
        from tqdm import tqdm

        def progress(it: Iterable[Any], desc: str) -> Iterable[Any]:
            return tqdm(it, desc=f"validate {desc} (parameter sets)", unit="set", leave=False, disable=None)

    t0 = time.perf_counter()
    rep = run_validation(
        tuple(args.robots) or ROBOTS, args.samples, args.seed,
        symbolic=not args.no_symbolic, engine=not args.no_engine, progress=progress,
    )  # fmt: skip
    md, js = write_report(rep, args.out)
    for name, sec in rep["robots"].items():
        n_bad = len(sec["mismatches"])
        print(f"{name}: {sec['samples']} samples, {sum(c['match'] for c in sec['summary'].values())} entries match, "
              f"{n_bad} mismatch{'es' if n_bad != 1 else ''}")  # fmt: skip
    print(f"{rep['verdict']} ({time.perf_counter() - t0:.1f} s)")
    print(f"report: {md}\n        {js}")
    return 0 if not rep["undiagnosed"] else 1
