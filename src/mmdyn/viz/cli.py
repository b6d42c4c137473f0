"""``mmdyn view ROBOT``: show a robot in meshcat (registered by :mod:`mmdyn.cli`).

Imports meshcat only when the command runs, so ``mmdyn --help`` stays fast and works
without it.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

__all__ = ["add_parsers", "cmd_view"]


def _seconds(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"--seconds must be a non-negative number, got {text!r}")
    return value


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``view`` command to the CLI's sub-parsers."""
    from ..cli import add_robot_options

    p = subparsers.add_parser(
        "view",
        help="show a robot in meshcat (browser) at the papers' start pose",
        description=(
            "Start a meshcat server, draw the robot's visual geometry at the papers' start pose "
            "(other robots: the neutral pose), print the URL and serve until Ctrl-C. The page is "
            "served on 127.0.0.1 unless --host says otherwise."
        ),
    )
    add_robot_options(p)
    p.add_argument("--open", action="store_true", help="open the page in a browser (needs a display)")
    p.add_argument(
        "--host",
        default=None,
        help="address the web server binds (default 127.0.0.1, or $MMDYN_MESHCAT_HOST; 0.0.0.0: every interface)",
    )
    p.add_argument(
        "--seconds",
        type=_seconds,
        default=None,
        metavar="N",
        help="serve for N seconds, then exit (default: until Ctrl-C)",
    )
    p.set_defaults(func=cmd_view)


def cmd_view(args: argparse.Namespace) -> int:
    """``mmdyn view``: show the robot in meshcat until Ctrl-C (exit status 0)."""
    from ..cli import load_robot
    from ..exceptions import MmdynError
    from .view import show

    if args.host is not None:
        from .server import check_host

        check_host(args.host)  # one clear error before anything starts
    robot = load_robot(args)
    live, _ = show(robot, open=args.open, host=args.host)
    try:
        print(live.url, flush=True)
        if args.seconds is None:
            print("mmdyn view: serving; press Ctrl-C to stop", file=sys.stderr, flush=True)
        deadline = math.inf if args.seconds is None else time.monotonic() + args.seconds
        while time.monotonic() < deadline:
            if not live.alive():
                raise MmdynError("the meshcat server exited")
            time.sleep(min(0.25, max(0.0, deadline - time.monotonic())))
    except KeyboardInterrupt:
        print("mmdyn view: stopped", file=sys.stderr)
    finally:
        live.close()
    return 0
