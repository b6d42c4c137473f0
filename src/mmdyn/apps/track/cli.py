"""``mmdyn track ROBOT_OR_PATH [--base KIND] [--path P] [--t-final S] [--dt S] [--out DIR] [--saturate]
[--gain NAME=VALUE] [--quick]``."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

__all__ = ["add_parsers", "cmd_track"]

_PATHS = ("circle", "lemniscate", "lissajous")  # = track.PATHS (kept light for --help)

#: ``--quick``'s run: long enough for the default gains to converge (track's criterion) on the
#: differential (``diff``), skid and omni robots — they take about 2.5 s, 2.5 s and 1.5 s — at a
#: coarse step (400 RK4 steps: well under a second of CPU on the compiled loop)
QUICK_T_FINAL = 4.0
QUICK_DT = 0.01


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``track`` command to the CLI's sub-parsers."""
    from ...cli import add_robot_options

    p = subparsers.add_parser(
        "track",
        help="track a base path + harmonic arm references on any robot with its kind's law; figures, replay, report",
        description="Run the papers' law for the robot's base kind (holonomic: computed torque (33); differential/"
        "skid: leader-follower (14)-(18)) on a base path plus small sinusoids on every arm joint, and write DIR/ "
        "with track.npz, errors.png, torques.png, path.png, replay.html (with meshcat), summary.json, report.md.",
    )
    add_robot_options(p)
    p.add_argument("--path", choices=_PATHS, default="circle", help="the base path (default: circle)")
    p.add_argument("--t-final", type=float, metavar="S", help=f"duration (s; default 20, --quick {QUICK_T_FINAL:g})")
    p.add_argument("--dt", type=float, metavar="S", help=f"step (s; default 0.001, --quick {QUICK_DT:g})")
    p.add_argument("--out", default="track", metavar="DIR", help="output folder (default: ./track)")
    p.add_argument(
        "--saturate",
        action="store_true",
        help="clip the commanded torques at the URDF's effort limits before they reach the robot (default: "
        "apply them as commanded and only compare them with the limits)",
    )
    p.add_argument(
        "--gain",
        action="append",
        type=_gain,
        metavar="NAME=VALUE",
        help="override one of the law's gains (repeatable): holonomic kp, kd (defaults 25, 10); leader-follower "
        "kp1, kp2, k1, k2, k3, arm_kp, arm_kd (50, 50, 200, 2 k3/v̄², 200, 100, 20)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"a short, coarse run ({QUICK_T_FINAL:g} s at {QUICK_DT:g} s: seconds of CPU; enough to converge with "
        "the default gains on the built-in robots)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it shows on a terminal only)")
    p.add_argument(
        "--force", action="store_true", help="write into an --out folder that holds files mmdyn did not write there"
    )
    p.set_defaults(func=cmd_track)


def _gain(text: str) -> tuple[str, float]:
    """``NAME=VALUE`` → ``(NAME, VALUE)`` (argparse reports a malformed one in one line)."""
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = None
    if not sep or not name.strip() or number is None:
        raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=VALUE, e.g. kp=25")
    return name.strip(), number


def _reference_velocities(robot: Any, path: str, gains: dict[str, float], t_final: float) -> np.ndarray:
    """Tree velocities v = S(q_d) η_d at 401 times of the run's reference (k × nv)."""
    import numpy as np

    from .track import _controller, arm_references, base_path, law_gains

    base = base_path(path)
    ref = _controller(robot, base, arm_references(robot), law_gains(robot, base, gains), None)[1]
    s = ref(np.linspace(0.0, t_final, 401))
    return np.array([robot.S(robot.configuration(*q[:3], q[3:])) @ eta for q, eta in zip(s.q, s.eta)])


def _step(robot: Any, given: float | None, default: float, velocities: np.ndarray | None = None) -> float:
    """The step: ``--dt`` as given (a note if the joints' damping and friction make it unstable
    for RK4), else ``default`` divided as :func:`mmdyn.simulation.stiffness.stable_step` says
    at the reference's ``velocities`` (a note)."""
    from ...simulation.stiffness import RK4_REAL_LIMIT, stable_step

    step, rate, name = stable_step(robot, default if given is None else given, velocities=velocities)
    why = f"the joints' <dynamics damping friction> act at up to {rate:.4g} /s (mostly {name})"
    if given is None and step < default:
        print(
            f"mmdyn track: step {step:.4g} s instead of {default:g} s: {why}; RK4 needs |λ| dt ≤ {RK4_REAL_LIMIT}",
            file=sys.stderr,
        )
        return step
    if given is not None and step < given:
        print(
            f"mmdyn track: warning: --dt {given:g} is likely unstable: {why}, |λ| dt = {rate * given:.3g} > "
            f"{RK4_REAL_LIMIT} (RK4); use --dt {step:.4g} or less, or --no-joint-damping",
            file=sys.stderr,
        )
    return step if given is None else given


def cmd_track(args: argparse.Namespace) -> int:
    """``mmdyn track``: track a path on the robot, write the report, print a one-line summary.

    Returns 0 if the run converged (:func:`mmdyn.apps.track.track.convergence`), else 1 (the
    folder and its report are written all the same)."""
    from ...cli import load_robot
    from .track import track

    t_final = args.t_final if args.t_final is not None else (QUICK_T_FINAL if args.quick else 20.0)
    cmd = " ".join(["mmdyn", "track", *sys.argv[2:]]) if len(sys.argv) > 2 else None
    robot = load_robot(args)
    driven = not robot.undriven or robot.allow_underactuated  # else track refuses it, with its own error
    passive = getattr(robot.dynamics, "passive", None) is not None and driven
    v_ref = _reference_velocities(robot, args.path, dict(args.gain or ()), t_final) if passive else None
    dt = _step(robot, args.dt, QUICK_DT if args.quick else 0.001, v_ref)
    s = track(
        robot,
        path=args.path,
        t_final=t_final,
        dt=dt,
        out=args.out,
        force=args.force,
        command=cmd,
        progress=not args.no_progress and sys.stderr.isatty(),
        quick=args.quick,
        saturate=args.saturate,
        gains=dict(args.gain or ()),
    )
    if s["convergence"] == "too short":
        verdict = f"too short to converge (about {s['needs_s']:g} s needed)"
    else:
        verdict = "converged" if s["converged"] else "NOT converged"
    print(
        f"mmdyn track: {s['robot']} ({s['base_kind']}, {s['law']}): "
        f"{verdict}, band {s['max_band']:.3g} "
        f"({s['worst_coordinate']}), {s['us_per_step']:.0f} µs/step (compile {s['warmup_s']:.2f} s apart); "
        f"report written to {args.out}/report.md"
    )
    if not s["converged"]:
        print(f"mmdyn track: not converged (see {args.out}/report.md): exit status 1")
        return 1
    return 0
