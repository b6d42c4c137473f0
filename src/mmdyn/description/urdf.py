"""Reading robot descriptions: xacro expansion, URDF parsing, mmdyn's URDF extensions.

mmdyn reads standard URDF plus three optional elements in the ``urn:mmdyn:urdf`` XML
namespace, which other URDF readers ignore::

    <robot xmlns:mmdyn="urn:mmdyn:urdf" ...>
      <mmdyn:base type="differential|skid|omni|mecanum|mecanum_o|swedish|planar"
                  wheels="joint_a joint_b [joint_c ...]"
                  [roller_angles_deg="γ_a γ_b ..."] [icr_offset="metres"]/>
      <mmdyn:coupling joint="dependent_joint" offset="0">      <!-- θ_dep = Σ gain·θ_k + offset -->
        <mmdyn:term joint="independent_joint" gain="1"/> ...
      </mmdyn:coupling>
      <mmdyn:closure frame_a="tip_on_one_side" frame_b="tip_on_the_other"/>
    </robot>

Actuators come from standard ``<transmission>`` elements (ROS 1) and ``<ros2_control>``
blocks (ROS 2): :mod:`mmdyn.description.transmissions` reads them into B's entries.

One truth about the model: Pinocchio builds the model with urdfdom, which silently drops
an ``<inertial>`` it cannot parse and ignores XML namespaces.  mmdyn's own parse is
therefore as strict as urdfdom, or stricter, wherever it reads a number:

* a number is a plain ASCII decimal (``1.308``, ``-2``, ``.5``, ``1e-3``; ``nan``/``inf``
  are read so that the physical-validity check can name them) — no surrounding spaces,
  underscores, non-ASCII digits, hexadecimal or thousands separators, which Python's
  ``float()`` accepts and urdfdom does not (:class:`~mmdyn.exceptions.DescriptionError`
  naming the attribute and the fix);
* a vector is such numbers separated by spaces;
* an ``<inertial>`` needs ``<mass value>`` and ``<inertia>`` with its six attributes (urdfdom
  drops it otherwise);
* an XML namespace on a URDF element (``<inertial xmlns="urn:x">``, ``<x:link>``) is
  refused: urdfdom ignores namespaces and would read the element, mmdyn would not;
* a joint axis must be a finite non-zero vector; it is normalised, as Pinocchio does;
* a description over :data:`MAX_LINKS` links, :data:`MAX_JOINTS` joints,
  :data:`MAX_MOVABLE_JOINTS` movable joints or a tree deeper than :data:`MAX_DEPTH` is
  refused before Pinocchio sees it (:class:`~mmdyn.exceptions.DescriptionTooLargeError`).

After the build, :func:`mmdyn.description.consistency.check_model` compares the model
Pinocchio built with this parse (masses, inertias, axes, limits, tree).
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import (
    DescriptionError,
    DescriptionFileNotFoundError,
    DescriptionTooLargeError,
    UntrustedXacroError,
    XacroSubstitutionError,
)
from .inertia import InertiaViolation, check_inertia

__all__ = [
    "MMDYN_NS",
    "BaseSpec",
    "CouplingSpec",
    "ClosureSpec",
    "ActuatorSpec",
    "LinkInertial",
    "JointLimit",
    "Description",
    "MAX_LINKS",
    "MAX_JOINTS",
    "MAX_MOVABLE_JOINTS",
    "MAX_DEPTH",
    "parse_number",
    "render_xacro",
    "read_description_file",
    "parse_description",
    "captured_stderr",
]

MMDYN_NS = "urn:mmdyn:urdf"
_NS = {"mmdyn": MMDYN_NS}

#: Most links a description may have.  Pinocchio's URDF reader looks frames up by name
#: (quadratic: 2000 links build in 0.08 s, 20 000 in 4 s, 100 000 in more than 2 min).
MAX_LINKS = 2000
#: Most joints (fixed ones included) a description may have.
MAX_JOINTS = 2000
#: Most movable (non-fixed) joints.  ``pin.Data`` takes about 70·n³ bytes for n joints
#: (measured with Pinocchio 4.1: 100 joints 75 MB, 200: 0.54 GB, 300: 1.8 GB, 500: 8 GB).
MAX_MOVABLE_JOINTS = 200
#: Deepest kinematic tree (links from the root to the farthest leaf).  urdfdom and
#: Pinocchio recurse along the tree: a chain of 4000 links crashes them (SIGSEGV with
#: an 8 MB stack; 2000 build), and a thread has less stack than the main one.
MAX_DEPTH = 500

#: A plain decimal number as urdfdom reads it (C++ ``istream >> double``, whole string),
#: or ``nan``/``inf`` (refused later by the physical-validity checks, naming the link).
_PLAIN_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|[+-]?(?:nan|inf|infinity)", re.I)
#: URDF elements urdfdom reads (by their name alone: it ignores XML namespaces).
_URDF_TAGS = frozenset(
    "robot link joint inertial mass inertia origin visual collision geometry box cylinder sphere mesh "
    "capsule material color texture parent child axis limit dynamics mimic safety_controller calibration "
    "transmission actuator mechanicalReduction type hardwareInterface motorInertia".split()
)
_FIX_NUMBER = "write a plain decimal number such as 1.308 (ASCII digits, no spaces, underscores or hexadecimal)"


def _number_problem(text: str) -> str:
    """Why ``text`` is not a plain number, in a few words."""
    if text != text.strip():
        return "it has surrounding spaces, which urdfdom does not accept"
    if not text:
        return "it is empty"
    if "_" in text:
        return "it has underscores, which urdfdom does not accept"
    if not text.isascii():
        return "it has non-ASCII characters (e.g. full-width digits), which urdfdom does not accept"
    if text.lower().lstrip("+-").startswith("0x"):
        return "it is hexadecimal, which urdfdom does not accept"
    return "it is not a number"


def parse_number(text: str, what: str) -> float:
    """``text`` as a float if it is a plain number as urdfdom reads it (see the module
    docstring); else a one-line :class:`DescriptionError` naming ``what`` (e.g.
    ``"file: link 'arm': <mass value=' 1.308 '>"``), why, and the fix.

    Python's ``float()`` accepts ``" 1.308 "``, ``"1_308"`` and full-width digits; urdfdom
    does not, and drops the element holding them — mmdyn would check one number and
    Pinocchio simulate another.
    """
    if _PLAIN_NUMBER.fullmatch(text) is None:
        raise DescriptionError(f"{what}: not a plain number ({_number_problem(text)}); {_FIX_NUMBER}")
    return float(text)


@dataclass(frozen=True)
class BaseSpec:
    """The wheeled base: ``kind`` is one of ``BASE_KIND_NAMES``; ``wheels`` are joint names.

    ``roller_angles_deg``: Swedish wheels' roller angles (one for all, or one per wheel);
    ``icr_offset``: a skid-steered base's x_ICR (m).  None: not given.
    """

    kind: str
    wheels: tuple[str, ...]
    roller_angles_deg: tuple[float, ...] | None = None
    icr_offset: float | None = None


#: the ``type`` values of ``<mmdyn:base>`` (see :data:`mmdyn.robot.BASE_KINDS`)
BASE_KIND_NAMES = ("differential", "skid", "omni", "mecanum", "mecanum_o", "swedish", "planar", "steered", "swerve")


@dataclass(frozen=True)
class CouplingSpec:
    """A dependent joint of a closed loop: θ_joint = Σ gain_k θ_k + offset (constant)."""

    joint: str
    terms: tuple[tuple[str, float], ...]
    offset: float = 0.0


@dataclass(frozen=True)
class ClosureSpec:
    """Two frames that coincide when a kinematic loop is closed (checked in tests)."""

    frame_a: str
    frame_b: str


@dataclass(frozen=True)
class ActuatorSpec:
    """One entry of the actuator map B: actuator ``name`` drives ``joint`` with
    joint torque = ``reduction`` × actuator torque (an actuator that drives several joints
    has several entries of the same name; see :mod:`.transmissions`)."""

    name: str
    joint: str
    reduction: float = 1.0
    #: the joint's ``<limit effort>`` (joint side, N or N·m), or None
    effort_limit: float | None = None
    #: the transmission's name ("" for an actuator not from a transmission)
    transmission: str = ""
    #: "simple", "differential", "four-bar", "differential wrist", "command interface"
    kind: str = "simple"
    #: the rotor inertia J (kg·m², actuator side) the transmission states, or None
    motor_inertia: float | None = None
    #: ROS 2 command interfaces of the joint ("velocity", "position,velocity,effort"), or ""
    command: str = ""


@dataclass(frozen=True)
class LinkInertial:
    """A URDF link's inertial element: mass (kg), CoM (m, link frame), tensor (kg·m², CoM)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class JointLimit:
    """A joint's ``<limit>`` as written: each value None where the file does not give it."""

    lower: float | None = None
    upper: float | None = None
    effort: float | None = None
    velocity: float | None = None


@dataclass(frozen=True)
class Description:
    """A robot description ready for Pinocchio, with what mmdyn needs on top of the URDF."""

    name: str
    urdf: str
    source: str
    joint_order: tuple[str, ...]
    joint_types: Mapping[str, str]
    joint_parents: Mapping[str, str]
    joint_children: Mapping[str, str]
    effort_limits: Mapping[str, float]
    links: Mapping[str, LinkInertial]
    cylinder_radii: Mapping[str, float]
    actuators: tuple[ActuatorSpec, ...]
    base: BaseSpec | None = None
    couplings: tuple[CouplingSpec, ...] = ()
    closures: tuple[ClosureSpec, ...] = ()
    package_dirs: tuple[str, ...] = ()
    param_file: Path | None = None
    params: Mapping[str, Any] | None = None
    waived: tuple[InertiaViolation, ...] = field(default=())
    #: every ``<link>`` name, in document order
    link_names: tuple[str, ...] = ()
    #: movable joints' unit axes (``<axis xyz>``, default x), in the joint frame
    joint_axes: Mapping[str, np.ndarray] = field(default_factory=dict)
    #: joints' ``<limit>`` values as written
    joint_limits: Mapping[str, JointLimit] = field(default_factory=dict)
    #: ``(transmission, type)`` of nonlinear transmissions mmdyn does not model (PR2's gripper)
    unsupported_transmissions: tuple[tuple[str, str], ...] = ()

    def inertia_violations(self) -> list[InertiaViolation]:
        """Every link inertia that is not physically valid (see :mod:`.inertia`)."""
        out: list[InertiaViolation] = []
        for name, inertial in self.links.items():
            if not np.all(np.isfinite(inertial.com)):
                out.append(
                    InertiaViolation(name, "finiteness", f"centre of mass = {inertial.com.tolist()!r} m is not finite")
                )
            out.extend(check_inertia(name, inertial.mass, inertial.inertia))
        return out


@contextlib.contextmanager
def captured_stderr() -> Iterator[dict[str, str]]:
    """Capture what C++ code (urdfdom, console_bridge) writes to file descriptor 2."""
    sys.stderr.flush()
    saved = os.dup(2)
    out: dict[str, str] = {"text": ""}
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out["text"] = tmp.read().decode("utf-8", errors="replace")


#: Default bounds of an untrusted xacro expansion (child process CPU seconds, address space).
XACRO_MAX_SECONDS = 20
XACRO_MAX_MB = 1024


def _is_builtin_file(path: Path) -> bool:
    """Whether ``path`` lies in mmdyn's own ``urdf/`` folder (our files: trusted)."""
    from .notices import urdf_dir

    try:
        folder = urdf_dir().resolve()
    except DescriptionError:
        return False
    return path.resolve().is_relative_to(folder)


@contextlib.contextmanager
def _yaml_safe_loader_restored() -> Iterator[None]:
    """Undo what xacro does to ``yaml.SafeLoader`` (it adds evaluating unit tags such as
    ``!degrees`` for the whole process) once the rendering is over."""
    import yaml

    had_own = "yaml_constructors" in yaml.SafeLoader.__dict__
    saved = dict(yaml.SafeLoader.yaml_constructors) if had_own else None
    try:
        yield
    finally:
        if had_own:
            yaml.SafeLoader.yaml_constructors = saved
        elif "yaml_constructors" in yaml.SafeLoader.__dict__:
            del yaml.SafeLoader.yaml_constructors  # back to SafeConstructor's table


def _find_hint(path: Path, msg: str) -> str:
    if "substitution args not supported" in msg or "ament_index" in msg or "rospkg" in msg:
        return (
            " Hint: mmdyn resolves $(find pkg) from its own package index: pass the folder holding the "
            "package with --package-dir (package_dirs=[...])."
        )
    return ""


def _substitution_context(
    path: Path,
    package_dirs: Sequence[str | Path],
    xacro_env: Mapping[str, str] | None,
    stub_packages: Sequence[str],
) -> tuple[Any, dict[str, Any]]:
    """(the package index of ``path``, the ``substitutions`` of
    :func:`.sandbox.resolve_substitution`) — one index for trusted and sandboxed expansions,
    for ``$(find)`` and (:func:`.model.build_geometry`) ``package://`` alike."""
    from .packages import PackageIndex, environment_dirs

    index = PackageIndex.build(path, [*(Path(d).expanduser() for d in package_dirs), *environment_dirs()])
    if index.duplicates:
        from .notices import warn_user

        listing = "; ".join(f"{name}: {first} (used), {other} (ignored)" for name, first, other in index.duplicates)
        warn_user(f"{path}: packages found twice in the package folders, the first wins: {listing}")
    env = {str(k): str(v) for k, v in (xacro_env or {}).items()}
    stubs = tuple(str(n) for n in stub_packages)
    packages = {name: str(folder) for name, folder in index.packages.items()}
    if index.own is not None:
        from .packages import package_name

        own_name = package_name(index.own)
        if own_name is not None:
            packages.setdefault(own_name, str(index.own))
    return index, {"packages": packages, "stubs": stubs, "env": env}


@contextlib.contextmanager
def _ros_substitutions(substitutions: Mapping[str, Any]) -> Iterator[None]:
    """xacro's ``$(find)``, ``$(env)``, ``$(optenv)`` (and their ``$(eval)`` names) resolved by
    :func:`.sandbox.resolve_substitution` for the ``with`` block (a trusted expansion in this
    process), includes below a stub package skipped; xacro as it was afterwards."""
    import xacro
    import xacro.substitution_args as sa

    from .sandbox import resolve_substitution, under_stub

    def value(inner: str) -> str:
        current = xacro.filestack[-1] if getattr(xacro, "filestack", None) else ""
        out = resolve_substitution(
            inner,
            packages=dict(substitutions["packages"]),
            stubs=tuple(substitutions["stubs"]),
            env=dict(substitutions["env"]),
            current_file=str(current or ""),
            read_environment=True,  # a trusted xacro runs as the program it is
        )
        assert out is not None
        return out

    def command(name: str) -> Any:
        def resolve(resolved: str, a: str, args: list[str], context: Any) -> str:
            return resolved.replace(f"$({a})", value(" ".join([name, *args])))

        return resolve

    saved = (sa._find, sa._env, sa._optenv, dict(sa._eval_dict), xacro.get_include_files)
    original_includes = xacro.get_include_files

    def get_include_files(filename_spec: str, symbols: Any) -> Iterator[str]:
        spec = xacro.abs_filename_spec(xacro.eval_text(filename_spec, symbols))
        if under_stub(spec):
            return iter(())
        return original_includes(filename_spec, symbols)

    sa._find, sa._env, sa._optenv = command("find"), command("env"), command("optenv")
    sa._eval_dict["find"] = lambda pkg: value(f"find {pkg}")
    sa._eval_dict["env"] = lambda name: value(f"env {name}")
    sa._eval_dict["optenv"] = lambda name, default="": value(f"optenv {name} {default}".rstrip())
    xacro.get_include_files = get_include_files
    try:
        yield
    finally:
        sa._find, sa._env, sa._optenv = saved[0], saved[1], saved[2]
        sa._eval_dict.clear()
        sa._eval_dict.update(saved[3])
        xacro.get_include_files = saved[4]


def _substitution_failure(path: Path, exc: BaseException) -> XacroSubstitutionError | None:
    """The :class:`XacroSubstitutionError` of the ``SubstitutionError`` that xacro wrapped, if any."""
    from .sandbox import SubstitutionError, _cause

    inner = _cause(exc)
    return XacroSubstitutionError(f"{path}: {inner}") if isinstance(inner, SubstitutionError) else None


def _xacro_failure(path: Path, exc_type: str, message: str, stubs: Sequence[str] = ()) -> DescriptionError:
    msg = " ".join(message.split())
    hint = _find_hint(path, msg)
    if stubs and "unknown macro" in msg:
        hint += (
            f" Hint: the stub package(s) {', '.join(stubs)} leave their includes out, so their macros are not "
            f"defined: switch off the accessory that uses it (a xacro argument, --xacro-arg NAME:=false), or "
            f"give its real package with --package-dir"
        )
    return DescriptionError(f"{path}: xacro could not expand the file: {exc_type}: {msg}.{hint}")


def render_xacro(
    path: str | Path,
    mappings: Mapping[str, str] | None = None,
    *,
    trusted: bool | None = None,
    max_seconds: float = XACRO_MAX_SECONDS,
    max_mb: int = XACRO_MAX_MB,
    package_dirs: Sequence[str | Path] = (),
    xacro_env: Mapping[str, str] | None = None,
    stub_packages: Sequence[str] = (),
) -> str:
    """Expand a xacro file with the ``xacro`` package; errors name the file and the cause.

    ROS substitutions, the same in trusted and sandboxed expansions
    (:func:`.sandbox.resolve_substitution`): ``$(find PKG)`` from the robot's package index
    (:class:`~.packages.PackageIndex`: its own package, the packages under ``package_dirs``,
    ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH``); ``$(env X)``/``$(optenv X d)`` from
    ``xacro_env`` (a sandboxed expansion never reads the real environment; a trusted one
    falls back on it); ``stub_packages``: names whose
    ``$(find)`` is a stub whose includes are left out (an optional accessory the robot does
    not use); ``mappings``: the xacro arguments.  A package or variable mmdyn cannot
    resolve is an :class:`~mmdyn.exceptions.XacroSubstitutionError` naming it and the fix.

    A xacro is a program (its ``${...}`` are Python expressions).  ``trusted`` (default:
    True for mmdyn's own ``urdf/`` files, False for any other file) runs xacro as it is,
    in this process.  An untrusted file is expanded in a child process by
    :mod:`mmdyn.description.sandbox`'s restricted rules — no Python builtins or
    attributes beyond a whitelist, no ``$(env)``/``$(optenv)``/``$(eval)``, no file outside
    the robot's allowed roots (:class:`~.packages.PackageIndex` of the file and
    ``package_dirs``: its own package or folder and its packages, never a home folder, ``/``
    or the temporary folder, no dot-files), held by an audit hook in the child — within
    ``max_seconds`` of CPU (and 2 × that of wall time) and ``max_mb`` MB of address space,
    its output read with a bound; whatever breaks a rule or a bound is a
    :class:`DescriptionError` (:class:`UntrustedXacroError`) that says which and how to
    opt in (``trusted=True``, ``--trust-xacro``).
    """
    path = Path(path)
    if not path.is_file():
        raise DescriptionFileNotFoundError(path, "xacro file")
    if trusted is None:
        trusted = _is_builtin_file(path)
    index, substitutions = _substitution_context(path, package_dirs, xacro_env, stub_packages)
    if not trusted:
        return _render_untrusted(
            path, mappings, max_seconds=max_seconds, max_mb=max_mb, index=index, substitutions=substitutions
        )
    import xacro  # heavy-ish import, only needed here

    try:
        with captured_stderr(), _yaml_safe_loader_restored(), _ros_substitutions(substitutions):
            doc = xacro.process_file(str(path), mappings=dict(mappings or {}))
    except Exception as exc:  # xacro raises XacroException, ExpatError, NameError ...
        failure = _substitution_failure(path, exc)
        if failure is not None:
            raise failure from None
        raise _xacro_failure(path, type(exc).__name__, str(exc), stub_packages) from None
    return doc.toprettyxml(indent="  ")


_OPT_IN = "if you trust this file, load it with mmdyn.load(path, trusted=True) or --trust-xacro"
#: Most bytes of the child's stderr the parent keeps (the rest is read and dropped).
MAX_CHILD_STDERR = 64 * 1024
#: Set to 1 (the test suite does) to check every sandboxed expansion's audit list: each file
#: the child's audit hook let it read must lie inside the allowed roots, else an error.
AUDIT_ENV = "MMDYN_SANDBOX_AUDIT"


@dataclass
class _ChildRun:
    returncode: int | None
    stdout: bytes
    stderr: bytes
    overflow: bool
    timed_out: bool


def _run_bounded(cmd: list[str], data: bytes, *, max_stdout: int, max_stderr: int, wall: float) -> _ChildRun:
    """Run ``cmd`` with ``data`` on its stdin; read its stdout (killing it past
    ``max_stdout`` bytes) and its stderr (keeping ``max_stderr`` bytes, dropping the rest)
    on two threads, so that neither a flood nor a silent hang grows this process."""
    import subprocess
    import threading

    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = bytearray(), bytearray()
    overflow = threading.Event()

    def read_stdout() -> None:
        assert proc.stdout is not None
        fd = proc.stdout.fileno()
        while chunk := os.read(fd, 1 << 16):
            if len(out) + len(chunk) > max_stdout:
                overflow.set()
                proc.kill()
                break
            out.extend(chunk)

    def read_stderr() -> None:
        assert proc.stderr is not None
        fd = proc.stderr.fileno()
        while chunk := os.read(fd, 1 << 16):
            if len(err) < max_stderr:
                err.extend(chunk[: max_stderr - len(err)])

    readers = [threading.Thread(target=f, daemon=True) for f in (read_stdout, read_stderr)]
    for t in readers:
        t.start()
    timed_out = False
    try:
        assert proc.stdin is not None
        try:
            proc.stdin.write(data)
            proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        try:
            proc.wait(timeout=wall)
        except subprocess.TimeoutExpired:
            timed_out = True
            proc.kill()
            proc.wait()
    finally:
        if proc.poll() is None:  # interrupted (KeyboardInterrupt ...): never leave it running
            proc.kill()
            proc.wait()
        for t in readers:
            t.join(timeout=10)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
    return _ChildRun(proc.returncode, bytes(out), bytes(err), overflow.is_set(), timed_out)


def _audit(path: Path, answer: dict[str, Any], index: Any, top: str) -> None:
    """The invariant of every sandboxed expansion (checked when :data:`AUDIT_ENV` is 1): what
    the child's audit hook let it read lies inside the allowed roots (or is the xacro)."""
    opened = answer.get("opened")
    if not isinstance(opened, list) or answer.get("opened_complete") is not True:
        raise UntrustedXacroError(f"{path}: sandbox audit: the child's answer has no complete list of what it read")
    for p in opened:
        if p != top and index.root_of(p) is None:
            raise UntrustedXacroError(
                f"{path}: sandbox audit: the expansion read {p}, outside the allowed roots "
                f"({', '.join(map(str, index.roots())) or 'none'})"
            )


def _render_untrusted(
    path: Path,
    mappings: Mapping[str, str] | None,
    *,
    max_seconds: float,
    max_mb: int,
    index: Any,
    substitutions: Mapping[str, Any],
) -> str:
    import json

    from . import sandbox

    top = os.path.realpath(path)
    request: dict[str, Any] = {
        "path": os.path.abspath(path),
        "mappings": dict(mappings or {}),
        "max_seconds": max(1, int(math.ceil(max_seconds))),
        "max_mb": int(max_mb),
        "roots": [str(r) for r in index.roots()],
        "files": [top],
        "own": index.own is not None,
        "substitutions": {k: (list(v) if isinstance(v, tuple) else v) for k, v in substitutions.items()},
    }
    limits = f"{request['max_seconds']} s / {max_mb} MB"
    wall = 2 * request["max_seconds"] + 5
    max_stdout = sandbox.MAX_URDF_CHARS + 8 * 2**20  # the URDF and the answer's line
    run = _run_bounded(
        [sys.executable, "-I", sandbox.__file__],
        json.dumps(request).encode("utf-8"),
        max_stdout=max_stdout,
        max_stderr=MAX_CHILD_STDERR,
        wall=wall,
    )
    if run.timed_out:
        raise UntrustedXacroError(
            f"{path}: xacro expansion exceeded {limits} (no result after {wall} s of wall time); "
            f"simplify the file, or {_OPT_IN}"
        )
    if run.overflow:
        raise UntrustedXacroError(
            f"{path}: xacro expansion wrote more than {max_stdout} bytes (the expanded URDF may have at most "
            f"{sandbox.MAX_URDF_CHARS}); the expanding process was stopped; simplify the file, or {_OPT_IN}"
        )
    head, _, body = run.stdout.partition(b"\n")
    try:
        answer = json.loads(head) if head.strip() else None
    except ValueError:
        answer = None
    if not isinstance(answer, dict):  # killed by RLIMIT_CPU (SIGXCPU/SIGKILL) or out of memory outside Python
        how = {-24: "stopped at the CPU-time limit", -9: "killed at the hard limit"}.get(
            run.returncode or 0, f"the expanding process ended with status {run.returncode}"
        )
        raise UntrustedXacroError(f"{path}: xacro expansion exceeded {limits} ({how}); simplify the file, or {_OPT_IN}")
    if os.environ.get(AUDIT_ENV) == "1":
        _audit(path, answer, index, top)
    if answer["ok"]:
        if len(body) != answer.get("urdf_bytes"):
            raise UntrustedXacroError(f"{path}: the expanding process's answer is incomplete; {_OPT_IN}")
        return body.decode("utf-8")
    if answer["kind"] == "memory":
        raise UntrustedXacroError(
            f"{path}: xacro expansion exceeded {limits} (out of memory); simplify the file, or {_OPT_IN}"
        )
    if answer["kind"] == "substitution":
        raise XacroSubstitutionError(f"{path}: {answer['message']}")
    if answer["kind"] == "refused":
        raise UntrustedXacroError(
            f"{path}: untrusted xacro refused: {answer['message']}. {_OPT_IN[0].upper()}{_OPT_IN[1:]}."
            + _find_hint(path, answer["message"])
        )
    raise _xacro_failure(path, answer.get("type", "Error"), answer["message"], tuple(substitutions["stubs"]))


def read_description_file(
    path: str | Path,
    mappings: Mapping[str, str] | None = None,
    *,
    trusted: bool | None = None,
    package_dirs: Sequence[str | Path] = (),
    xacro_env: Mapping[str, str] | None = None,
    stub_packages: Sequence[str] = (),
) -> str:
    """The URDF text of a ``.urdf`` file, or of a ``.xacro`` file after expansion
    (``trusted``, ``package_dirs``, ``xacro_env``, ``stub_packages``: see :func:`render_xacro`)."""
    path = Path(path)
    if path.suffix == ".xacro" or path.name.endswith(".urdf.xacro"):
        return render_xacro(
            path, mappings, trusted=trusted, package_dirs=package_dirs, xacro_env=xacro_env, stub_packages=stub_packages
        )
    if not path.is_file():
        raise DescriptionFileNotFoundError(path, "URDF file")
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DescriptionError(f"cannot read URDF file {path}: {exc}") from None


def _tag(el: ET.Element) -> str:
    tag = str(el.tag)
    return "mmdyn:" + tag.split("}", 1)[1] if tag.startswith("{" + MMDYN_NS + "}") else tag


def _where(el: ET.Element, attr: str, source: str, owner: str) -> str:
    return f"{source}: {owner}<{_tag(el)} {attr}={el.get(attr)!r}>"


def _float(el: ET.Element, attr: str, source: str, default: float | None = None, owner: str = "") -> float:
    """The attribute ``attr`` of ``el`` as a strict number (:func:`parse_number`)."""
    text = el.get(attr)
    if text is None:
        if default is not None:
            return default
        raise DescriptionError(f"{source}: {owner}<{_tag(el)}> needs the attribute {attr!r}")
    return parse_number(text, _where(el, attr, source, owner))


def split_vector(text: str, n: int, where: str) -> np.ndarray:
    """``n`` strict numbers separated by spaces (urdfdom splits on the space character)."""
    tokens = [t for t in text.split(" ") if t]
    if len(tokens) != n:
        raise DescriptionError(f"{where}{text!r} is not {n} numbers")
    for t in tokens:
        if _PLAIN_NUMBER.fullmatch(t) is None:
            raise DescriptionError(
                f"{where}{text!r} is not {n} numbers: {t!r} is not a plain number ({_number_problem(t)}); "
                f"{_FIX_NUMBER}, separated by spaces"
            )
    return np.array([float(t) for t in tokens], dtype=float)


def _vec(text: str | None, n: int = 3, where: str = "") -> np.ndarray:
    if text is None or not text.strip(" "):
        return np.zeros(n)
    return split_vector(text, n, where)


def _check_namespaces(root: ET.Element, source: str) -> None:
    """Refuse URDF elements in an XML namespace (see the module docstring)."""
    stack: list[tuple[ET.Element, str]] = [(root, "")]
    while stack:  # iterative: a deep document must not exhaust Python's recursion limit
        el, owner = stack.pop()
        tag = el.tag if isinstance(el.tag, str) else ""
        if tag.startswith("{"):
            uri, _, local = tag[1:].partition("}")
            if uri == MMDYN_NS or local == "gazebo":
                continue  # mmdyn's extensions; other readers' extensions
            if local in _URDF_TAGS:
                raise DescriptionError(
                    f"{source}: {owner}<{local}> is in the XML namespace {uri!r} (xmlns={uri!r} or a prefix): "
                    f"urdfdom, which builds the model, ignores namespaces and reads it as <{local}>, while mmdyn "
                    f"would skip it, so the model would not be the one mmdyn checks; remove the xmlns "
                    f"attribute (or the prefix) from the URDF elements"
                )
            continue
        if tag == "gazebo":
            continue
        name = el.get("name")
        here = f"{tag} {name!r}: " if tag in ("link", "joint", "transmission") and name else owner
        stack.extend((child, here) for child in el)


def _check_size(source: str, n_links: int, n_joints: int, n_movable: int) -> None:
    for count, limit, what in (
        (n_links, MAX_LINKS, "links"),
        (n_joints, MAX_JOINTS, "joints"),
        (n_movable, MAX_MOVABLE_JOINTS, "movable (non-fixed) joints"),
    ):
        if count > limit:
            raise DescriptionTooLargeError(
                f"{source}: the description has {count} {what}, more than mmdyn's limit of {limit} "
                f"(mmdyn.description.urdf.MAX_{'MOVABLE_JOINTS' if 'movable' in what else what.upper()}): "
                f"Pinocchio could not build or simulate it in reasonable time and memory; split or simplify "
                f"the robot (merge links with fixed joints, remove unused ones)"
            )


def _check_depth(source: str, link_names: set[str], parent_of: Mapping[str, str]) -> None:
    """Refuse a tree deeper than :data:`MAX_DEPTH` (iterative, linear in the links)."""
    depth: dict[str, int] = {}
    for start in link_names:  # each link walked once: linear
        path: list[str] = []
        on_path: set[str] = set()
        link = start
        while link not in depth and link in parent_of:
            if link in on_path:  # a loop: urdfdom refuses it with its own message
                break
            on_path.add(link)
            path.append(link)
            link = parent_of[link]
        base = depth.get(link, 1)
        for k, name in enumerate(reversed(path), start=1):
            depth[name] = base + k
        depth.setdefault(link, base)
    deepest = max(depth, key=depth.__getitem__, default="")
    if deepest and depth[deepest] > MAX_DEPTH:
        raise DescriptionTooLargeError(
            f"{source}: the kinematic tree is {depth[deepest]} links deep (link {deepest!r}), more than "
            f"mmdyn's limit of {MAX_DEPTH} (mmdyn.description.urdf.MAX_DEPTH): urdfdom and Pinocchio "
            f"recurse along the tree and crash on deep chains; shorten the chain (merge links with fixed "
            f"joints)"
        )


def parse_description(
    urdf: str,
    *,
    source: str,
    name: str | None = None,
    package_dirs: tuple[str, ...] = (),
    param_file: Path | None = None,
    params: Mapping[str, Any] | None = None,
) -> Description:
    """Parse URDF text into a :class:`Description` (links, joints, actuators, extensions)."""
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as exc:
        raise DescriptionError(f"{source}: not well-formed XML: {exc}") from None
    if root.tag != "robot":
        if isinstance(root.tag, str) and root.tag.endswith("}robot"):
            _check_namespaces(root, source)
        raise DescriptionError(f"{source}: the root element is <{root.tag}>, a URDF needs <robot>")
    _check_namespaces(root, source)
    link_els = root.findall("link")
    joint_els = root.findall("joint")
    n_movable = sum(1 for j in joint_els if j.get("type") != "fixed")
    _check_size(source, len(link_els), len(joint_els), n_movable)

    links: dict[str, LinkInertial] = {}
    radii: dict[str, float] = {}
    link_names: dict[str, None] = {}
    for link in link_els:
        lname = link.get("name")
        if not lname:
            raise DescriptionError(f"{source}: a <link> has no name")
        link_names[lname] = None
        owner = f"link {lname!r}: <inertial>"
        inertial = link.find("inertial")
        if inertial is not None:
            mass_el = inertial.find("mass")
            inertia_el = inertial.find("inertia")
            origin = inertial.find("origin")
            # urdfdom drops an <inertial> without <mass value> or without all six inertia entries
            if mass_el is None or mass_el.get("value") is None:
                raise DescriptionError(
                    f"{source}: {owner} has no <mass value=...>; urdfdom, which builds the model, would "
                    f'drop the whole <inertial>; add <mass value="..."/> (kg), or remove the <inertial>'
                )
            mass = _float(mass_el, "value", source, owner=owner)
            keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            missing = [k for k in keys if inertia_el is None or inertia_el.get(k) is None]
            if missing:
                what = "has no <inertia>" if inertia_el is None else f"<inertia> lacks {', '.join(missing)}"
                raise DescriptionError(
                    f"{source}: {owner} {what}; urdfdom, which builds the model, would drop the whole "
                    f"<inertial>; give <inertia ixx=.. ixy=.. ixz=.. iyy=.. iyz=.. izz=../> (kg·m², 0 where zero)"
                )
            assert inertia_el is not None
            vals = [_float(inertia_el, k, source, owner=owner) for k in keys]
            ixx, iyy, izz, ixy, ixz, iyz = vals
            tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            where = f"{source}: link {lname!r}: <inertial><origin> "
            com = _vec(origin.get("xyz") if origin is not None else None, where=where + "xyz=")
            rpy = _vec(origin.get("rpy") if origin is not None else None, where=where + "rpy=")
            if not np.all(np.isfinite(rpy)):
                raise DescriptionError(f"{where}rpy={origin.get('rpy')!r} is not finite")  # type: ignore[union-attr]
            if np.any(rpy):
                import pinocchio as pin  # URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), as scipy's "xyz"

                rot = pin.rpy.rpyToMatrix(*(float(a) for a in rpy))
                tensor = rot @ tensor @ rot.T
            links[lname] = LinkInertial(mass, com, tensor)
        for tag in ("collision", "visual"):
            for geo in link.findall(f"{tag}/geometry/cylinder"):
                radius = _float(geo, "radius", source, owner=f"link {lname!r}: <{tag}>")
                if not (math.isfinite(radius) and radius > 0):
                    raise DescriptionError(
                        f"{source}: link {lname!r}: <{tag}><cylinder radius={geo.get('radius')!r}>: a "
                        f"cylinder's radius must be a finite length > 0 m (a wheel's radius is read "
                        f"from it); fix the geometry, or pass wheel_radius= for a wheel"
                    )
                radii.setdefault(lname, radius)

    joint_order: list[str] = []
    types: dict[str, str] = {}
    parents: dict[str, str] = {}
    children: dict[str, str] = {}
    efforts: dict[str, float] = {}
    axes: dict[str, np.ndarray] = {}
    limits: dict[str, JointLimit] = {}
    for joint in joint_els:
        jname = joint.get("name")
        jtype = joint.get("type")
        if not jname or not jtype:
            raise DescriptionError(f"{source}: a <joint> lacks its name or type")
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            raise DescriptionError(f"{source}: joint {jname!r} needs <parent> and <child>")
        for role, el in (("parent", parent), ("child", child)):
            if el.get("link") not in link_names:
                raise DescriptionError(
                    f"{source}: joint {jname!r} names {role} link {el.get('link')!r}, which is not a <link> of the file"
                )
        types[jname] = jtype
        parents[jname] = parent.get("link", "")  # checked above: a <link> of the file
        children[jname] = child.get("link", "")
        owner = f"joint {jname!r}: "
        origin = joint.find("origin")
        for attr in ("xyz", "rpy") if origin is not None else ():
            _vec(origin.get(attr), where=f"{source}: {owner}<origin> {attr}=")  # type: ignore[union-attr]
        limit = joint.find("limit")
        if limit is not None:
            lim = {
                k: (_float(limit, k, source, owner=owner) if limit.get(k) is not None else None)
                for k in ("lower", "upper", "effort", "velocity")
            }
            limits[jname] = JointLimit(**lim)
            if lim["effort"] is not None:
                efforts[jname] = lim["effort"]
        if jtype != "fixed":
            joint_order.append(jname)
        if jtype in ("revolute", "continuous", "prismatic"):
            axes[jname] = _axis(joint, source, jname)

    _check_depth(source, set(link_names), {c: parents[j] for j, c in children.items()})

    from .transmissions import read_actuation

    actuation = read_actuation(
        root, source=source, joint_types=types, efforts=efforts, parse=parse_number, make=ActuatorSpec
    )

    base = None
    base_el = root.find("mmdyn:base", _NS)
    if base_el is not None:
        kind = base_el.get("type", "")
        if kind not in BASE_KIND_NAMES:
            raise DescriptionError(
                f"{source}: <mmdyn:base type={kind!r}>: type must be one of {', '.join(BASE_KIND_NAMES)}"
            )
        wheels_attr = tuple(base_el.get("wheels", "").split())
        gammas = None
        if base_el.get("roller_angles_deg") is not None:
            text = base_el.get("roller_angles_deg", "")
            what = f"{source}: <mmdyn:base roller_angles_deg={text!r}>"
            gammas = tuple(parse_number(g, what) for g in text.split(" ") if g)
            if not gammas or len(gammas) not in (1, len(wheels_attr)) or not all(np.isfinite(gammas)):
                raise DescriptionError(
                    f"{source}: <mmdyn:base roller_angles_deg={base_el.get('roller_angles_deg')!r}>: give one "
                    f"finite angle in degrees, or one per wheel of wheels={' '.join(wheels_attr)!r}"
                )
        icr = _float(base_el, "icr_offset", source) if base_el.get("icr_offset") is not None else None
        base = BaseSpec(kind, wheels_attr, gammas, icr)
    couplings = []
    for cel in root.findall("mmdyn:coupling", _NS):
        terms = tuple((t.get("joint", ""), _float(t, "gain", source)) for t in cel.findall("mmdyn:term", _NS))
        couplings.append(CouplingSpec(cel.get("joint", ""), terms, _float(cel, "offset", source, 0.0)))
    closures = tuple(
        ClosureSpec(c.get("frame_a", ""), c.get("frame_b", "")) for c in root.findall("mmdyn:closure", _NS)
    )
    return Description(
        name=name or root.get("name") or "robot",
        urdf=urdf,
        source=source,
        joint_order=tuple(joint_order),
        joint_types=types,
        joint_parents=parents,
        joint_children=children,
        effort_limits=efforts,
        links=links,
        cylinder_radii=radii,
        actuators=tuple(actuation.entries),  # type: ignore[arg-type]  # ActuatorSpec, built by make=
        unsupported_transmissions=actuation.unsupported,
        base=base,
        couplings=tuple(couplings),
        closures=closures,
        package_dirs=package_dirs,
        param_file=param_file,
        params=params,
        link_names=tuple(link_names),
        joint_axes=axes,
        joint_limits=limits,
    )


def _axis(joint: ET.Element, source: str, jname: str) -> np.ndarray:
    """A movable joint's unit axis: ``<axis xyz>`` normalised (as Pinocchio does), default x."""
    el = joint.find("axis")
    text = el.get("xyz") if el is not None else None
    if text is None:
        return np.array([1.0, 0.0, 0.0])  # urdfdom's default
    axis = split_vector(text, 3, f"{source}: joint {jname!r}: <axis xyz=")
    norm = float(np.linalg.norm(axis))
    if not (np.all(np.isfinite(axis)) and norm > 0):
        raise DescriptionError(
            f"{source}: joint {jname!r}: <axis xyz={text!r}>: a joint axis must be a finite non-zero vector "
            f'(Pinocchio would build a joint that does not move, or NaN); give its direction, e.g. xyz="0 0 1"'
        )
    return axis / norm
