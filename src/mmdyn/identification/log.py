r"""Logged motion for identification: the file layout, reading and writing it.

**npz layout** (``numpy.savez``; :func:`write_log` / :func:`read_log`):

==================  ==========  ==============================================================
key                 shape       meaning
==================  ==========  ==============================================================
``t``               (N,)        time, s, strictly increasing, uniform (the filters need it)
``joint_names``     (J,)        the measured joints' names (the robot's joint names)
``q``               (N, J)      their encoder positions: rad (revolute, continuous — unwrapped,
                                not modulo 2π) or m (prismatic)
``actuator_names``  (nu,)       the robot's actuators (``robot.actuator_names``; any order)
``tau``             (N, nu)     each actuator's torque (N·m) or force (N) on the **actuator
                                side**: mmdyn's τ, ``P τ = Sᵀ B τ`` (B carries the
                                transmissions' reductions; 1:1 joints: joint side = actuator side)
``base_pose``       (N, 3)      optional: x, y (m), θ (rad, unwrapped) of the base in the world
                                frame, from motion capture
==================  ==========  ==============================================================

**CSV layout** (one header line, comma-separated, one row per sample): ``t``, then one
column per measured joint named as the joint, then ``tau:<actuator>`` per actuator, then
optionally ``base_x, base_y, base_theta``.

**The base**: the reduced regressor needs η (the base's velocities) and, for world-frame
holonomic bases, the heading θ.  Two sources:

* **odometry through S** (no ``base_pose``): the wheels' encoder rates are rows of
  ``v = S η``, which determine η_b on every wheeled base (:mod:`.samples` solves
  ``S_measured η = v_measured``); the pose is integrated from η.  It costs nothing as long
  as the wheels roll without slipping — the model's own assumption: a heading drift
  rotates η and W together (the floor is level and the same everywhere), so the regression
  does not see it.  Slip does not show: it biases the estimate.
* **motion capture** (``base_pose``): the base's twist is measured directly and stacked
  with the wheel rates (a least-squares η).  It costs the mocap's noise and latency
  (synchronise its clock with the encoders' to well under the filter's window) but exposes
  slip: a wheel-rate residual well above the encoder noise.  A ``planar`` base (no wheels)
  needs it.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..exceptions import IdentificationError

__all__ = ["MotionLog", "read_log", "write_log"]


@dataclass(frozen=True)
class MotionLog:
    """A logged run (see the module docstring for the units and sides)."""

    t: np.ndarray  #: (N,) s
    joint_names: tuple[str, ...]  #: the measured joints
    q: np.ndarray  #: (N, J) encoder positions, rad or m (continuous joints unwrapped)
    actuator_names: tuple[str, ...]  #: τ's columns
    tau: np.ndarray  #: (N, nu) actuator-side torques, N·m or N
    base_pose: np.ndarray | None = None  #: (N, 3) x, y, θ (world frame, mocap), or None: odometry
    source: str = field(default="", compare=False)  #: where it was read from

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        where = f" ({self.source})" if self.source else ""
        if t.ndim != 1 or t.size < 3:
            raise IdentificationError(f"log{where}: t must be a vector of at least 3 samples, got shape {t.shape}")
        n = t.size
        for name, arr, cols in (
            ("q", self.q, len(self.joint_names)),
            ("tau", self.tau, len(self.actuator_names)),
            ("base_pose", self.base_pose, 3),
        ):
            if arr is None:
                continue
            a = np.asarray(arr)
            if a.shape != (n, cols):
                raise IdentificationError(
                    f"log{where}: {name} must have shape ({n}, {cols}) (one row per sample of t, one column per "
                    f"{'joint' if name == 'q' else 'actuator' if name == 'tau' else 'x, y, θ'}), got {a.shape}"
                )
            if not np.all(np.isfinite(a)):
                k = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
                raise IdentificationError(f"log{where}: {name} has a non-finite value at sample {k} (t = {t[k]:.6g} s)")
        if not np.all(np.isfinite(t)):
            raise IdentificationError(f"log{where}: t has non-finite values")
        dt = np.diff(t)
        if np.any(dt <= 0):
            k = int(np.flatnonzero(dt <= 0)[0])
            raise IdentificationError(
                f"log{where}: t must increase strictly; sample {k + 1} (t = {t[k + 1]:.6g} s) does not"
            )
        if np.max(np.abs(dt - dt.mean())) > 1e-6 * dt.mean() + 1e-9:
            raise IdentificationError(
                f"log{where}: the samples must be uniform in time (the filters assume it): steps from {dt.min():.6g} "
                f"to {dt.max():.6g} s; resample the log onto a uniform grid first"
            )
        for what, names in (("joint_names", self.joint_names), ("actuator_names", self.actuator_names)):
            if len(set(names)) != len(names):
                raise IdentificationError(f"log{where}: {what} has duplicates: {list(names)}")

    @property
    def dt(self) -> float:
        """The sampling period (s)."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    def window(self, start: int, stop: int) -> MotionLog:
        """The samples ``start:stop`` as a log of their own (e.g. a held-out part)."""
        pose = None if self.base_pose is None else self.base_pose[start:stop]
        return MotionLog(
            self.t[start:stop],
            self.joint_names,
            self.q[start:stop],
            self.actuator_names,
            self.tau[start:stop],
            pose,
            self.source,
        )


def write_log(path: str | Path, log: MotionLog) -> Path:
    """Write ``log`` to ``path``: the npz layout for ``.npz``, the CSV layout for ``.csv``."""
    from ..io import write_npz, write_text

    p = Path(path)
    if p.suffix == ".csv":
        header = ["t", *log.joint_names, *(f"tau:{a}" for a in log.actuator_names)]
        cols = [log.t[:, None], log.q, log.tau]
        if log.base_pose is not None:
            header += ["base_x", "base_y", "base_theta"]
            cols.append(log.base_pose)
        table = np.hstack(cols)
        lines = [",".join(header)] + [",".join(repr(float(x)) for x in row) for row in table]
        return write_text(p, "\n".join(lines) + "\n")
    if p.suffix != ".npz":
        raise IdentificationError(f"write_log: {p}: give a .npz or .csv path")
    arrays = dict(
        t=log.t,
        joint_names=np.array(log.joint_names),
        q=log.q,
        actuator_names=np.array(log.actuator_names),
        tau=log.tau,
    )
    if log.base_pose is not None:
        arrays["base_pose"] = log.base_pose
    return write_npz(p, **arrays)


def read_log(path: str | Path) -> MotionLog:
    """Read a log in the npz or CSV layout (module docstring); a clear
    :class:`~mmdyn.exceptions.IdentificationError` for a missing file, key or column."""
    p = Path(path)
    if not p.is_file():
        raise IdentificationError(f"log {p}: no such file; give an .npz or .csv log (docs/identification.md)")
    if p.suffix == ".csv":
        return _read_csv(p)
    try:
        with np.load(p, allow_pickle=False) as z:
            missing = [k for k in ("t", "joint_names", "q", "actuator_names", "tau") if k not in z.files]
            if missing:
                raise IdentificationError(
                    f"log {p}: missing {missing}; an identification log has t, joint_names, q, actuator_names, tau "
                    f"(and optionally base_pose): docs/identification.md"
                )
            pose = np.asarray(z["base_pose"], dtype=float) if "base_pose" in z.files else None
            return MotionLog(
                np.asarray(z["t"], dtype=float),
                tuple(str(s) for s in z["joint_names"]),
                np.asarray(z["q"], dtype=float),
                tuple(str(s) for s in z["actuator_names"]),
                np.asarray(z["tau"], dtype=float),
                pose,
                str(p),
            )
    except (OSError, ValueError) as exc:
        raise IdentificationError(f"log {p}: not a readable npz file ({exc}); give an .npz or .csv log") from None


def _read_csv(p: Path) -> MotionLog:
    with p.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 4:
        raise IdentificationError(f"log {p}: a header line and at least 3 samples are needed")
    header = [h.strip() for h in rows[0]]
    if not header or header[0] != "t":
        raise IdentificationError(f"log {p}: the first column must be 't' (s); the header is {header[:4]}…")
    body = [(line, r) for line, r in enumerate(rows[1:], start=2) if r]
    if len(body) < 3:
        raise IdentificationError(f"log {p}: a header line and at least 3 samples are needed")
    for line, r in body:  # a short or long row is named before any value is parsed
        if len(r) != len(header):
            raise IdentificationError(
                f"log {p}: every row must have {len(header)} values (the header's columns); line {line} has {len(r)}"
            )
    try:
        table = np.array([[float(x) for x in r] for _, r in body], dtype=float)
    except ValueError as exc:
        raise IdentificationError(f"log {p}: a value is not a number ({exc})") from None
    base = [h for h in header if h in ("base_x", "base_y", "base_theta")]
    if base and base != ["base_x", "base_y", "base_theta"]:
        raise IdentificationError(f"log {p}: give all of base_x, base_y, base_theta (in this order) or none")
    tau_cols = [k for k, h in enumerate(header) if h.startswith("tau:")]
    joint_cols = [k for k, h in enumerate(header) if k > 0 and not h.startswith("tau:") and h not in base]
    if not tau_cols:
        raise IdentificationError(f"log {p}: no torque column; name them tau:<actuator>")
    pose = table[:, [header.index(b) for b in base]] if base else None
    return MotionLog(
        table[:, 0],
        tuple(header[k] for k in joint_cols),
        table[:, joint_cols],
        tuple(header[k][4:] for k in tau_cols),
        table[:, tau_cols],
        pose,
        str(p),
    )
