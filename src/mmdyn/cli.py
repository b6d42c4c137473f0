"""The ``mmdyn`` command line: ``mmdyn info ROBOT [--json]`` and friends.

Every subcommand is a function ``cmd_<name>(args) -> int`` set as the parser's default
``func``.  Subcommands that live with their layer (validate, reproduce, view, bench,
sweep, tune) are registered by the modules in :data:`PLUGINS`, each exposing
``add_parsers(subparsers)``; they import their heavy dependencies inside the command
function, so ``mmdyn --help`` stays fast.  :func:`main` parses ``argv`` (default:
``sys.argv[1:]``) and turns :class:`~mmdyn.MmdynError` — and an :class:`OSError`
(permission denied, disk full …, naming the path) — into a one-line message on stderr and
exit status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import json
import sys
import warnings
from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, TextIO

from .exceptions import MmdynError

if TYPE_CHECKING:
    from .robot import MobileManipulator

__all__ = ["main", "build_parser", "PLUGINS", "add_robot_options", "load_robot"]

#: Modules that add subcommands (``add_parsers(subparsers)``); absent ones are skipped.
PLUGINS = (
    "mmdyn.validation.cli",
    "mmdyn.reproduce.cli",
    "mmdyn.viz.cli",
    "mmdyn.perf.cli",
    "mmdyn.sweep.cli",
    "mmdyn.apps.mpc.cli",
    "mmdyn.apps.track.cli",
)


def add_robot_options(p: argparse.ArgumentParser) -> None:
    """The ROBOT argument and the options of :func:`mmdyn.load`."""
    p.add_argument(
        "robot",
        help="built-in robot name (diff, omni, tiago, tiago_pro, ...: `mmdyn robots`) or a .urdf/.xacro path",
    )
    p.add_argument("--params", help="built-in robots: a parameter file to use instead of the default")
    p.add_argument(
        "--base",
        choices=_base_choices(),
        help="base kind (found if omitted; needed for 4 or more wheels): "
        + ", ".join(_base_names())
        + "; swedish needs --roller-angle-deg, skid takes --icr-offset (docs/base-kinds.md)",
    )
    p.add_argument(
        "--roller-angle-deg",
        metavar="DEG|JOINT=DEG,...",
        type=_roller_angles,
        help="Swedish wheels' roller angle in degrees: one number, or JOINT=DEG,... per wheel",
    )
    p.add_argument(
        "--icr-offset",
        type=float,
        metavar="M",
        help="skid-steer bases: the instantaneous centre of rotation's offset x_ICR (m, default 0)",
    )
    p.add_argument(
        "--casters",
        choices=["rolling", "lock"],
        help="passive caster joints: follow the base by rolling (default) or lock them (compiled path, "
        "neglects their motion)",
    )
    p.add_argument(
        "--suspension",
        choices=["lock", "passive"],
        help="passive suspension joints: lock them at their zero (default), or keep them passive: "
        "unactuated spring-damper coordinates (numpy path; the ground's vertical contact is not "
        "modelled)",
    )
    p.add_argument(
        "--suspension-stiffness",
        type=float,
        metavar="K",
        help="--suspension passive: spring stiffness k (N/m; default: the carried weight deflects it 1 mm)",
    )
    p.add_argument(
        "--suspension-damping",
        type=float,
        metavar="D",
        help="--suspension passive: damping d (N·s/m; default: the URDF's <dynamics damping>, else damping ratio 0.7)",
    )
    p.add_argument(
        "--lock-joint",
        action="append",
        metavar="JOINT=VALUE",
        type=_lock_joint,
        help="make a joint fixed at VALUE (m or rad), e.g. a passive suspension (repeatable)",
    )
    p.add_argument("--wheel-joints", nargs="+", metavar="JOINT", help="wheel joint names (found if omitted)")
    p.add_argument("--wheel-radius", type=float, metavar="M", help="wheel radius in m (read from the URDF if omitted)")
    p.add_argument(
        "--base-velocity",
        choices=["world", "body"],
        help="holonomic bases (omni, mecanum, swedish, planar): frame of the base velocities η_b",
    )
    p.add_argument(
        "--trust-xacro",
        action="store_true",
        help="run a .xacro from outside mmdyn's urdf/ as the program it is (full Python, "
        "environment, any file); by default it is expanded under restricted, bounded rules",
    )
    p.add_argument(
        "--package-dir",
        action="append",
        metavar="DIR",
        help="a folder whose sub-folders are ROS packages (a workspace's src/, a share/ folder): $(find PKG) in a "
        "xacro and package:// meshes resolve from it (repeatable; ROS_PACKAGE_PATH and AMENT_PREFIX_PATH join)",
    )
    p.add_argument(
        "--xacro-arg",
        action="append",
        metavar="NAME:=VALUE",
        type=_xacro_arg,
        help="a xacro argument, as for the xacro command ($(arg NAME); repeatable)",
    )
    p.add_argument(
        "--xacro-env",
        action="append",
        metavar="NAME=VALUE",
        type=_xacro_env,
        help="the value $(env NAME) / $(optenv NAME) see in a xacro (the real environment is never read; repeatable)",
    )
    p.add_argument(
        "--stub-package",
        action="append",
        metavar="NAME",
        help="stand an empty package in for NAME, an optional accessory (a sensor) the robot includes but you do "
        "not use: $(find NAME) resolves, its includes are left out (repeatable)",
    )
    p.add_argument(
        "--actuators",
        nargs="+",
        metavar="JOINT",
        help="actuated joints (1:1), in tau order, or 'all' (every joint that moves); default: the "
        "description's transmissions and <ros2_control> command interfaces",
    )
    p.add_argument(
        "--allow-underactuated",
        action="store_true",
        help="let track/controllers/mpc take a robot with undriven reduced velocities (`mmdyn info` lists them)",
    )
    p.add_argument(
        "--no-armature", action="store_true", help="leave out the transmissions' reflected rotor inertia n²·J"
    )
    p.add_argument("--no-joint-damping", action="store_true", help="leave out the joints' <dynamics damping> (viscous)")
    p.add_argument(
        "--no-joint-friction", action="store_true", help="leave out the joints' <dynamics friction> (Coulomb)"
    )
    p.add_argument(
        "--ee-frame",
        metavar="FRAME",
        help="the end-effector frame traced and drawn (default: a guess — 'end_effector', else a "
        "frame named like tcp/grasp/ee/tool/gripper/flange/hand, else the last frame of the "
        "longest chain; `mmdyn info` says which)",
    )


def _base_choices() -> list[str]:
    """``--base`` choices: every registered kind's name and aliases (:mod:`mmdyn.bases`)."""
    from . import bases

    return [n for k in bases.kinds() for n in (k.name, *k.aliases)]


def _base_names() -> tuple[str, ...]:
    from . import bases

    return bases.names()


def _xacro_arg(text: str) -> tuple[str, str]:
    """``--xacro-arg``: "NAME:=VALUE" (the xacro command's form)."""
    name, sep, value = text.partition(":=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: give NAME:=VALUE, e.g. arm:=true")
    return name.strip(), value


def _xacro_env(text: str) -> tuple[str, str]:
    """``--xacro-env``: "NAME=VALUE"."""
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"{text!r}: give NAME=VALUE, e.g. ROBOT_MODEL=mobile_base")
    return name.strip(), value


def _lock_joint(text: str) -> tuple[str, float]:
    """``--lock-joint``: "JOINT=VALUE"."""
    name, sep, value = text.partition("=")
    number: float | None = None
    if sep and name.strip():
        try:
            number = float(value)
        except ValueError:
            pass
    if number is None:
        raise argparse.ArgumentTypeError(f"{text!r}: give JOINT=VALUE (m or rad), e.g. suspension_left_joint=0")
    return name.strip(), number


def _roller_angles(text: str) -> float | dict[str, float]:
    """``--roller-angle-deg``: "45" or "joint_a=45,joint_b=-45"."""
    try:
        if "=" not in text:
            return float(text)
        out: dict[str, float] = {}
        for item in text.split(","):
            name, _, value = item.partition("=")
            out[name.strip()] = float(value)
        return out
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give degrees (45) or JOINT=DEG,JOINT=DEG ...") from None


def load_robot(args: argparse.Namespace) -> MobileManipulator:
    """:func:`mmdyn.load` with the options of :func:`add_robot_options`."""
    from . import load

    return load(
        args.robot,
        params=args.params,
        base=args.base,
        wheel_joints=args.wheel_joints,
        wheel_radius=args.wheel_radius,
        base_velocity=args.base_velocity,
        roller_angle_deg=getattr(args, "roller_angle_deg", None),
        icr_offset=getattr(args, "icr_offset", None),
        casters=getattr(args, "casters", None) or "rolling",
        suspension=getattr(args, "suspension", None) or "lock",
        suspension_stiffness=getattr(args, "suspension_stiffness", None),
        suspension_damping=getattr(args, "suspension_damping", None),
        lock_joints=dict(getattr(args, "lock_joint", None) or []) or None,
        trusted=bool(getattr(args, "trust_xacro", False)),
        package_dirs=getattr(args, "package_dir", None),
        xacro_args=dict(getattr(args, "xacro_arg", None) or []) or None,
        xacro_env=dict(getattr(args, "xacro_env", None) or []) or None,
        stub_packages=getattr(args, "stub_package", None),
        ee_frame=getattr(args, "ee_frame", None),
        actuators=_actuators_arg(getattr(args, "actuators", None)),
        allow_underactuated=bool(getattr(args, "allow_underactuated", False)),
        armature=False if getattr(args, "no_armature", False) else None,
        joint_damping=False if getattr(args, "no_joint_damping", False) else None,
        joint_friction=False if getattr(args, "no_joint_friction", False) else None,
    )


def _actuators_arg(names: list[str] | None) -> list[str] | str | None:
    """``--actuators``: joint names, or ``all``."""
    return "all" if names == ["all"] else names


def cmd_info(args: argparse.Namespace) -> int:
    """``mmdyn info ROBOT [--json]``: the robot's sizes, joints, base, actuators and mass."""
    robot = load_robot(args)
    info = robot.info()
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f"{info['name']}  ({info['source']})")
    print(
        f"  nq = {info['nq']}   nv = {info['nv']}   reduced dimension n_eta = {info['n_eta']}   "
        f"actuators nu = {info['nu']}"
    )
    print(f"  total mass = {info['total_mass_kg']:.6g} kg")
    print(f"  root joint: {info['root_joint']}")
    base = info["base"]
    extra = (
        f", half track {base['half_track_m']:.6g} m"
        if "half_track_m" in base
        else f", base velocities in the {base['velocity_frame']} frame"
        if "velocity_frame" in base
        else f", Campion {base['campion_type']}, steer joints {', '.join(base['steer_joints'])}; singular: "
        f"{base['singular']}"
        if "campion_type" in base
        else ""
    )
    if "arrangement" in base:
        extra += f", {base['arrangement']} arrangement"
    print(f"  base: {base['kind']}{extra}")
    print(f"    found: {base['found']}")
    for key in ("model", "actuation"):
        if key in base:
            print(f"    {key}: {base[key]}")
    gammas = base.get("roller_angles_deg") or [None] * len(base["wheels"])
    for w, g in zip(base["wheels"], gammas):
        roller = f"  roller {g:g}°" if g is not None else ""
        print(f"    {w['joint']:<24} radius {w['radius_m']:.6g} m at {w['position_m']}  axle {w['axis']}{roller}")
    for c in info.get("casters", []):
        print(
            f"    caster {c['swivel']} + {c['wheel']}: passive, follows the base (trail {c['trail_m']} m, "
            f"radius {c['radius_m']:.6g} m)"
        )
    for sp in info.get("passive_joints", []):
        print(
            f"    kept passive: {sp['joint']}: spring k={sp['stiffness']:.6g}, damping d={sp['damping']:.6g}, "
            f"rest {sp['rest']:g}, preload {sp['preload']:.6g} ({sp['how']})"
        )
    for lk in info.get("locked_joints", []):
        print(f"    locked: {lk['joint']} at {lk['position']:g} ({lk['reason']})")
    for m in info.get("mimic_joints", []):
        print(f"    mimic: {m['joint']} = {m['multiplier']:g}·{m['primary']} + {m['offset']:g}")
    ee = info["end_effector"]
    print(f"  end effector: {ee['frame']} ({ee['how']})")
    print("  joints (Pinocchio order):")
    for j in info["joints"]:
        print(f"    {j['name']:<28} {j['type']:<22} nq={j['nq']} nv={j['nv']}  {j['role']}")
    print("  independent coordinates: " + ", ".join(info["independent_coordinates"]))
    print("  reduced velocities eta: " + ", ".join(f"{e['name']} [{e['unit']}]" for e in info["eta"]))
    print(
        "  actuators (tau order): "
        + ", ".join(
            a["joint"]
            + (
                f" (|tau| <= {a['effort_limit']:g} {a['effort_limit_unit'].split(' (')[0]})"
                if a["effort_limit"] is not None
                else ""
            )
            + (
                " -> " + " + ".join(f"{d['reduction']:g}·{d['joint']}" for d in a["drives"])
                if len(a["drives"]) > 1 or (a["drives"] and (a["drives"][0]["reduction"] != 1.0
                                                             or a["drives"][0]["joint"] != a["joint"]))
                else ""
            )
            for a in info["actuators"]
        )
    )  # fmt: skip
    act = info["actuation"]
    print(f"  actuators from: {act['how']}; {act['inputs']}")
    if act["undriven"]:
        print(
            f"  undriven reduced velocities ({len(act['undriven'])}; track/controllers/mpc refuse them unless "
            f"--allow-underactuated, or drive them with --actuators all): " + "; ".join(act["undriven"])
        )
    for a in act["armature"]:
        print(f"  armature {a['joint']}: {a['value']:g} ({a['how']})")
    if act["joint_friction"]:
        print(
            "  joint friction (<dynamics>, switch off with --no-joint-damping/--no-joint-friction): "
            + ", ".join(f"{f['joint']} d={f['damping']:g} f={f['coulomb']:g}" for f in act["joint_friction"])
        )
    for t in act["unsupported_transmissions"]:
        print(f"  transmission {t['transmission']} ({t['type']}): {t['reason']}")
    if info.get("unused_wheel_like_joints"):
        print(
            "  note: joints that look like wheels but are independent (not the base's): "
            + ", ".join(info["unused_wheel_like_joints"])
        )
    if info.get("ignored_transmissions"):
        print(
            "  transmissions ignored (their joints are fixed in the URDF): "
            + ", ".join(t["joint"] for t in info["ignored_transmissions"])
        )
    for w in info["waived_inertia_checks"]:
        print(
            f"  note: link {w['link']!r} violates the {w['condition']} ({w['detail']}); "
            f"kept deliberately (waived by the parameter file's waive_physicality or by allow_nonphysical)"
        )
    print("joint table (robot.joint_table(); docs/pinocchio.md):")
    print("\n".join("  " + line for line in robot.joint_table().text().splitlines()))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``mmdyn`` parser: ``info``, ``robots`` and the subcommands of every :data:`PLUGINS` module present."""
    parser = argparse.ArgumentParser(
        prog="mmdyn", description="Dynamics and control of wheeled mobile manipulators (Pinocchio)."
    )
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    p = sub.add_parser(
        "info", help="print a robot's sizes, joints, reduced coordinates, actuators, mass",
        description="Load ROBOT (a built-in name or a URDF/xacro path) and print nq, nv, every joint and its "
        "role, the base and its wheels, the reduced dimension and independent coordinates, the actuators "
        "(with their effort limits) and the total mass; --json prints the same as JSON.",
    )  # fmt: skip
    add_robot_options(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser(
        "robots", help="list the built-in robots",
        description="List the built-in robots (names for `mmdyn info`, `mmdyn view` and mmdyn.load) with a "
        "one-line summary of each; any other .urdf/.xacro path works too.",
    )  # fmt: skip
    p.set_defaults(func=cmd_robots)

    for name in PLUGINS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name and name.startswith(exc.name):
                continue  # that layer is not there (yet)
            raise
        module.add_parsers(sub)
    return parser


def cmd_robots(args: argparse.Namespace) -> int:
    """``mmdyn robots``: one line per built-in robot."""
    from .description import known_robots

    for name, summary in known_robots().items():
        print(f"{name:<14} {summary}")
    return 0


def _version() -> str:
    from . import __version__

    return f"mmdyn {__version__}"


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: TextIO | None = None,
    line: str | None = None,
) -> None:
    print(f"mmdyn: warning: {message}", file=sys.stderr)


#: How long the first compile takes: `mmdyn reproduce --quick` with an empty numba cache
#: minus the same with a warm one, on a 2-vCPU VM: 20 s of wall time with the machine
#: otherwise idle, 20.5-21.3 s of CPU time in two runs under load (wall 35-63 s then).
COMPILE_SECONDS = "20 s, longer on a busy machine"

#: The subcommands that simulate (and so may first compile the kernels).
_SIMULATING = ("reproduce", "bench", "sweep", "tune", "view")


def first_use_note(command: str, compiled: bool | None = None) -> str | None:
    """The line to print when a simulating ``command`` starts compiling the kernels while they
    are not yet compiled (the first simulation after an install pauses for that), else None.
    :func:`main` prints it through :func:`note_at_first_compile`: only once numba actually
    starts compiling, so a command that fails at once on bad input shows only its error."""
    if command not in _SIMULATING:
        return None
    from .optional import available

    if not available("numba"):  # without mmdyn[fast] nothing compiles (the numpy path runs)
        return None
    if compiled is None:
        from .fast import compiled_on_disk

        compiled = compiled_on_disk()
    return (
        None
        if compiled
        else (f"mmdyn: compiling the simulation kernels first (numba; once per install, about {COMPILE_SECONDS})")
    )


@contextlib.contextmanager
def note_at_first_compile(note: str | None, file: TextIO | None = None) -> Iterator[None]:
    """Print ``note`` (if any) on ``file`` (default: stderr) when numba starts its first
    compilation inside the ``with`` block, at most once; nothing if nothing compiles.

    Printing the note lazily, rather than before the command runs, keeps it off the screen
    of a command that fails on its arguments first (an unknown case or robot, a bad output
    folder): every check a command makes before simulating runs before any kernel compiles.
    It listens to numba's ``numba:compile`` event (:func:`mmdyn.fast.kernel.on_first_compile`),
    which numba raises only when it compiles (a kernel loaded from the on-disk cache raises none)."""
    if not note:
        yield
        return
    from .fast import on_first_compile

    with on_first_compile(lambda: print(note, file=sys.stderr if file is None else file, flush=True)):
        yield


def _os_error_text(exc: OSError) -> str:
    """One line for an OSError: the path(s), what went wrong, what to do."""
    what = exc.strerror or str(exc) or type(exc).__name__
    paths = " -> ".join(str(p) for p in (exc.filename, exc.filename2) if p is not None)
    where = f"{paths}: " if paths else ""
    fix = "check the path, its permissions and the free disk space, or give another path"
    return " ".join(f"{where}{what}; {fix}".split())


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``mmdyn`` on ``argv`` (default ``sys.argv[1:]``); the exit status: 0, 2 for an mmdyn
    error or an OSError (one line on stderr), 130 when interrupted."""
    parser = build_parser()
    args = parser.parse_args(argv)
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        from .optional import check_command

        check_command(args.command, args)  # a missing extra: one line before any work
        with note_at_first_compile(first_use_note(args.command)):  # printed only if it compiles
            return int(args.func(args) or 0)
    except MmdynError as exc:
        print(f"mmdyn {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"mmdyn {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `mmdyn info tiago | head`
        sys.stderr.close()
        return 0
    except OSError as exc:  # permission denied, disk full, is a directory …: one line naming the path
        print(f"mmdyn {args.command}: error: {_os_error_text(exc)}", file=sys.stderr)
        return 2
    finally:
        warnings.showwarning = previous


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
