r"""``mmdyn track``: the kind's controller on any robot — a base path plus harmonic arm references.

:func:`track` builds, for a loaded robot:

* a base path (``circle``, ``lemniscate`` or ``lissajous``, :data:`PATHS`, about the origin,
  ≈ 0.4-0.6 m/s) and, per independent arm joint, a sinusoid about its neutral (0, moved
  inside the joint's limits) of small amplitude (0.15 rad or 0.03 m, at most 40 % of the
  room to the nearer limit), each joint its own frequency;
* the kind's law (:mod:`mmdyn.control.generic`): holonomic bases — the omni paper's
  computed torque (33), k_p = 25 1/s², k_d = 10 1/s (critically damped, ω_n = 5 rad/s);
  differential and skid bases — the diff paper's leader-follower (14)-(18), base
  k_p = [50, 50], k1 = 200, k3 = 200, k2 = 2 k3 / v̄_d² (the lateral error's slow pole at
  ≈ 2 1/s for the path's mean speed v̄_d), arm position/rate gains 100 / 20 per joint;
  steered bases (:mod:`mmdyn.control.steered`, the general Python loop) — ``steered``
  (Campion (1,1)): a flat reference (β_d = atan(L κ_d), u_d = v_d / cos β_d), a Kanayama loop
  through the wheel map, PD inner loops; ``swerve`` (Campion (1,2)): a holonomic pose loop
  turned into the reference wheel's (β_a, u, κ), with sideways motion; computed torque;
* a run (RK4; by default no saturation: the commanded torques are compared with the effort
  limits; ``saturate=True`` / ``--saturate`` clips them at the limits first) from an offset
  start (5 cm, 0.05 rad on the base, 0.02 on each joint), on the compiled
  closed loop where it applies (the laws' kernels, :mod:`mmdyn.fast.laws`, on a
  compiled reduction whose P₀ has full row rank: TIAGo, TIAGo Pro, the skid URDF), else the
  general Python loop (rolling casters: TIAGo Dual); ``summary["loop"]`` says which,
* the end effector's trace — the robot's ``ee_frame`` (``--ee-frame``, else the guess of
  :mod:`mmdyn.description.end_effector`) — actual and at ξ_d(t) (thinned to 3000 points);
* and writes, through :class:`~mmdyn.io.OutputFolder`: ``track.npz`` (t, q, η, τ as
  commanded — saturated: ``tau_applied`` too —, errors, the end-effector traces
  ``ee_rows``, ``ee``, ``ee_d``), ``errors.png``, ``torques.png``,
  ``path.png`` (base and end effector from above), ``replay.html`` (if meshcat is installed),
  ``summary.json`` and ``report.md`` (band after convergence per coordinate, peak |τ| vs
  limits, wall time, µs/step).

"Converged" (:func:`convergence`): over the last half of the run (:data:`LATE_FRACTION`) every
base position error |x_d − x|, |y_d − y| ≤ :data:`POSITION_TOL` (1 cm), the heading error
≤ :data:`HEADING_TOL` (0.01 rad) and every driven joint's error ≤ :data:`JOINT_TOL` (0.01 rad,
or 0.01 m for a prismatic joint); a passive spring–damper joint (``suspension="passive"``) is
not tracked and not in the criterion.  A run that does not converge while its errors still
decay is "too short to converge": the report gives the length it would take (the decay over
the last half extrapolated, :func:`convergence`).  ``mmdyn track`` exits with status 1 when a
run does not converge (the folder is written all the same).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import io
from ...control.generic import (
    HOLONOMIC_KINDS,
    LEADER_FOLLOWER_KINDS,
    ArmLeaderFollower,
    HolonomicComputedTorque,
    holonomic_reference,
    leader_follower_reference,
)
from ...control.steered import (
    SteeredTracking,
    SwerveTracking,
    steered_geometry,
    steered_reference,
    swerve_geometry,
    swerve_reference,
)
from ...exceptions import GainError, MmdynError
from ...trajectories import Harmonic
from ...trajectories.planar import Lemniscate, circle, heading, lissajous
from ...trajectories.sample import wrap_angle

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from ...control import Controller
    from ...robot import MobileManipulator
    from ...trajectories.planar import PlanarPath

__all__ = [
    "GAINS",
    "PATHS",
    "POSITION_TOL",
    "HEADING_TOL",
    "JOINT_TOL",
    "LATE_FRACTION",
    "track",
    "base_path",
    "arm_references",
    "law_gains",
    "convergence",
]

#: "converged": the base position errors (x, y) over the last half of the run at most this (m)
POSITION_TOL = 0.01
#: "converged": the heading error over the last half of the run at most this (rad)
HEADING_TOL = 0.01
#: "converged": each driven joint's error over the last half of the run at most this (rad, or m if prismatic)
JOINT_TOL = 0.01
#: the end of the run the bands and the convergence criterion look at (a fraction of its length)
LATE_FRACTION = 0.5

#: each law's gains in ``mmdyn track`` and their defaults (``--gain NAME=VALUE`` overrides):
#: the holonomic computed torque's k_p (1/s²), k_d (1/s) per coordinate; the leader-follower's
#: base k_p1, k_p2, k1, k2, k3 and the arm joints' position/rate gains (None: k2 = 2 k3 / v̄_d²)
GAINS: dict[str, dict[str, float | None]] = {
    "holonomic": {"kp": 25.0, "kd": 10.0},
    "leader-follower": {
        "kp1": 50.0,
        "kp2": 50.0,
        "k1": 200.0,
        "k2": None,
        "k3": 200.0,
        "arm_kp": 100.0,
        "arm_kd": 20.0,
    },
    "steered": {
        "k1": 3.0,
        "k2": 16.0,
        "k3": 8.0,
        "ku": 20.0,
        "kp_beta": 400.0,
        "kd_beta": 40.0,
        "arm_kp": 100.0,
        "arm_kd": 20.0,
    },
    "swerve": {
        "k_pos": 2.0,
        "k_theta": 2.0,
        "ku": 20.0,
        "kp_beta": 400.0,
        "kd_beta": 40.0,
        "kp_kappa": 400.0,
        "kd_kappa": 40.0,
        "arm_kp": 100.0,
        "arm_kd": 20.0,
    },
}

#: Largest gain ``--gain`` accepts (a k_p of 1e6 1/s² is a 160 Hz loop: beyond what any step here resolves).
MAX_GAIN = 1e6

#: the base paths of ``--path``
PATHS = ("circle", "lemniscate", "lissajous")


def base_path(name: str) -> PlanarPath:
    """The planar base path ``name`` (:data:`PATHS`), about the origin, ≈ 0.4-0.6 m/s."""
    if name == "circle":
        return circle((0.0, 0.0), 1.0, 0.5)
    if name == "lemniscate":
        return Lemniscate((0.0, 0.0), 1.5, 0.4)
    if name == "lissajous":
        return lissajous((0.0, 0.0), 1.0, 0.5, 0.4, 0.6, 0.0)
    raise MmdynError(f"unknown path {name!r}: choose one of {', '.join(PATHS)} (--path)")


def _passive_rest(robot: MobileManipulator) -> dict[str, float]:
    """``{joint: rest position}`` of the passive spring–damper joints (none unless suspension='passive')."""
    springs = getattr(robot, "suspension", None)
    return {e.joint: e.rest for e in springs.elements} if springs is not None else {}


def arm_references(robot: MobileManipulator) -> list[Harmonic]:
    """One small sinusoid per independent joint, about its neutral and inside its limits
    (a passive joint kept as a spring–damper, ``suspension="passive"``: its rest position)."""
    model = robot.model
    out = []
    rest = _passive_rest(robot)
    for j, name in enumerate(robot.independent_joints):
        if name in rest:  # unactuated: not tracked (computed torque leaves it to the dynamics)
            out.append(Harmonic.sin(0.0, 0.6, 0.0, offset=rest[name]))
            continue
        jid = model.getJointId(name)
        iq = model.idx_qs[jid]
        prismatic = "P" in model.joints[jid].shortname() and "Planar" not in model.joints[jid].shortname()
        amp = 0.03 if prismatic else 0.15
        if model.nqs[jid] == 2:  # continuous: no limits
            center = 0.0
        else:
            lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
            if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo) or (hi - lo) > 1e6:
                center = 0.0
            else:
                margin = 0.1 * (hi - lo)
                center = min(max(0.0, lo + margin), hi - margin)
                amp = min(amp, 0.4 * min(center - lo, hi - center))
        out.append(Harmonic.sin(amp, 0.6 + 0.07 * (j % 10), 0.3 * j, offset=center))
    return out


def tolerances(robot: MobileManipulator) -> np.ndarray:
    """Per coordinate ξ = [x, y, θ, independent joints…] the convergence tolerance: :data:`POSITION_TOL`,
    :data:`HEADING_TOL`, :data:`JOINT_TOL` per joint (inf for a passive spring–damper joint: not tracked)."""
    rest = _passive_rest(robot)
    joints = [math.inf if n in rest else JOINT_TOL for n in robot.independent_joints]
    return np.array([POSITION_TOL, POSITION_TOL, HEADING_TOL, *joints])


def convergence(t: np.ndarray, e: np.ndarray, tol: np.ndarray) -> dict[str, Any]:
    """Whether the errors ``e`` (rows at times ``t``, columns the coordinates) converged, by the tolerances ``tol``.

    Returns ``{"verdict", "converged", "worst_ratio", "needs_s"}``: ``verdict`` is ``"converged"`` (over
    the last :data:`LATE_FRACTION` of the run every |e_i| ≤ tol_i), ``"too short"`` (not yet, but the
    errors decay: ``needs_s`` is the run length, whole seconds, at which they would — the worst
    ratio |e_i| / tol_i over the two halves of that last part extrapolated as an exponential),
    ``"not converged"`` (they do not decay) or ``"diverged"`` (not finite); ``worst_ratio`` is
    the largest |e_i| / tol_i over the last part (≤ 1: converged).
    """
    t, e, tol = np.asarray(t, dtype=float), np.abs(np.asarray(e, dtype=float)), np.asarray(tol, dtype=float)
    if not np.isfinite(e).all():
        return {"verdict": "diverged", "converged": False, "worst_ratio": math.inf, "needs_s": None}
    tracked = np.isfinite(tol)
    ratio = (e[:, tracked] / tol[tracked]).max(axis=1) if tracked.any() else np.zeros(len(t))
    t_end = float(t[-1])
    t_late = t[0] + (1.0 - LATE_FRACTION) * (t_end - t[0])
    late = t >= t_late
    worst = float(ratio[late].max())
    out: dict[str, Any] = {"verdict": "converged", "converged": True, "worst_ratio": worst, "needs_s": None}
    if worst <= 1.0:
        return out
    out.update(verdict="not converged", converged=False)
    t_mid = 0.5 * (t_late + t_end)
    first, second = late & (t < t_mid), t >= t_mid
    if not (first.any() and second.any()):
        return out
    b1, b2 = float(ratio[first].max()), float(ratio[second].max())
    if not b2 < b1:  # not decaying over the last part
        return out
    rate = math.log(b1 / b2) / (t_mid - t_late)  # 1/s
    t_in = t_late + math.log(max(b1, 1.0)) / rate  # the worst ratio reaches 1 (b1 > 1 here)
    out.update(verdict="too short", needs_s=float(max(math.ceil(t_in / LATE_FRACTION), math.floor(t_end) + 1)))
    return out


def _law_kind(robot: MobileManipulator) -> str:
    """``"holonomic"`` or ``"leader-follower"`` (the keys of :data:`GAINS`) for ``robot``'s base."""
    law = robot.base_type.law  # each base kind's law family (mmdyn.bases)
    if law == "steered" and getattr(robot.base_map, "mode", None) == "1,2":
        law = "swerve"
    if law in GAINS:
        return law
    kinds = ", ".join((*HOLONOMIC_KINDS, *LEADER_FOLLOWER_KINDS, "steered", "swerve"))
    raise MmdynError(f"mmdyn track has no law for a {robot.base_kind} base; kinds with a law: {kinds}")


def law_gains(
    robot: MobileManipulator, path: PlanarPath, overrides: Mapping[str, float] | None = None
) -> dict[str, float]:
    """The gains ``mmdyn track`` runs ``robot``'s law with on ``path``: :data:`GAINS`' defaults
    for its kind, ``overrides`` on top.  Raises :class:`~mmdyn.exceptions.GainError` for a
    name the law does not have (listing those it has) or a value that is not finite and > 0."""
    law = _law_kind(robot)
    defaults = GAINS[law]
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(defaults))
    if unknown:
        raise GainError(
            f"--gain: the {law} law ({robot.base_kind} base) has no gain {', '.join(map(repr, unknown))}; "
            f"its gains: {', '.join(defaults)}"
        )
    for name, value in overrides.items():
        if not (isinstance(value, (int, float)) and math.isfinite(value) and 0 < value <= MAX_GAIN):
            raise GainError(f"--gain {name}={value!r}: a gain must be a number in (0, {MAX_GAIN:g}]")
    gains = {k: v for k, v in defaults.items() if v is not None} | {k: float(v) for k, v in overrides.items()}
    if law == "leader-follower" and "k2" not in gains:  # the lateral error's slow pole at ≈ 2 1/s
        v = float(np.mean(heading(path, np.linspace(0.0, 20.0, 401)).v))
        gains["k2"] = 2.0 * gains["k3"] / v**2
    return gains


def _controller(
    robot: MobileManipulator,
    path: PlanarPath,
    arm: Sequence[Harmonic],
    gains: Mapping[str, float] | None = None,
    limits: np.ndarray | None = None,
) -> tuple[Controller, holonomic_reference | leader_follower_reference | steered_reference | swerve_reference, str]:
    """The kind's law with ``gains`` (:func:`law_gains`: the defaults if None), saturated at
    ``limits`` if given."""
    gains = law_gains(robot, path) if gains is None else gains
    if _law_kind(robot) == "holonomic":
        frame = getattr(robot.base_map, "frame", "world")
        ref = holonomic_reference(path, arm, theta=Harmonic.sin(0.2, 0.3), eta_frame=frame)
        law = HolonomicComputedTorque(robot, ref, kp=gains["kp"], kd=gains["kd"], limits=limits)
        return law, ref, "holonomic computed torque (omni paper (33))"
    if _law_kind(robot) == "steered":
        sref = steered_reference(path, arm, steered_geometry(robot))
        st = SteeredTracking(
            robot,
            sref,
            base_k=(gains["k1"], gains["k2"], gains["k3"]),
            ku=gains["ku"],
            kp_beta=gains["kp_beta"],
            kd_beta=gains["kd_beta"],
            arm_kp=gains["arm_kp"],
            arm_kd=gains["arm_kd"],
            limits=limits,
        )
        return st, sref, "steered (1,1): flatness + Kanayama kinematic loop + computed torque"
    if _law_kind(robot) == "swerve":
        wref = swerve_reference(path, arm, swerve_geometry(robot), theta=Harmonic.sin(0.2, 0.3))
        sw = SwerveTracking(
            robot,
            wref,
            **{k: gains[k] for k in ("k_pos", "k_theta", "ku", "kp_beta", "kd_beta", "kp_kappa", "kd_kappa")},
            arm_kp=gains["arm_kp"],
            arm_kd=gains["arm_kd"],
            limits=limits,
        )
        return sw, wref, "swerve (1,2): pose loop + reference wheel (u, β, κ) + computed torque"
    ref = leader_follower_reference(path, arm)
    lf = ArmLeaderFollower(
        robot,
        ref,
        base_kp=(gains["kp1"], gains["kp2"]),
        base_k=(gains["k1"], gains["k2"], gains["k3"]),
        arm_kp=gains["arm_kp"],
        arm_kd=gains["arm_kd"],
        limits=limits,
    )
    return lf, ref, "leader-follower (diff paper (14)-(18))"


#: a figure draws each curve of up to this many actuators / arm joints with its own legend entry;
#: beyond it, the :data:`WORST_SHOWN` worst on their own and the rest as one curve per :data:`JOINT_GROUPS` group
MAX_SEPARATE_CURVES = 8
#: how many of the worst actuators (peak |τ| / limit) or arm joints (band / tolerance) keep their own curve
WORST_SHOWN = 5
#: the groups of a robot with many joints, by joint-name prefix (a "_"-separated word of the name
#: starting with one of them; the first group that matches; none: "other")
JOINT_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("hand", ("hand", "gripper", "finger", "thumb")),
    ("head", ("head", "neck")),
    ("torso", ("torso",)),
    ("base", ("wheel", "caster", "base", "steer", "suspension")),
    ("arm", ("arm", "shoulder", "elbow", "wrist", "forearm")),
)


def joint_group(name: str) -> str:
    """The :data:`JOINT_GROUPS` group of the joint or actuator ``name`` (``"other"`` if none)."""
    words = name.lower().split("_")
    for group, prefixes in JOINT_GROUPS:
        if any(w.startswith(p) for w in words for p in prefixes):
            return group
    return "other"


def _worst_and_groups(names: Sequence[str], score: np.ndarray) -> tuple[list[int], dict[str, list[int]]]:
    """(indices of the :data:`WORST_SHOWN` highest ``score``, highest first; {group: the other indices})."""
    order = np.argsort(-np.nan_to_num(np.asarray(score, dtype=float), nan=-np.inf), kind="stable")
    worst = [int(i) for i in order[:WORST_SHOWN]]
    groups: dict[str, list[int]] = {}
    for i in range(len(names)):
        if i not in worst:
            groups.setdefault(joint_group(names[i]), []).append(i)
    return worst, groups


def _figures(
    folder: Path,
    t: np.ndarray,
    e: np.ndarray,
    names: Sequence[str],
    tau: np.ndarray,
    act: Sequence[str],
    limits: np.ndarray,
    xy: np.ndarray,
    xy_d: np.ndarray,
    title: str,
    ee: np.ndarray | None = None,
    ee_d: np.ndarray | None = None,
    ee_name: str | None = None,
    tol: np.ndarray | None = None,
) -> None:
    """errors.png, torques.png, path.png.  With more than :data:`MAX_SEPARATE_CURVES` arm joints
    (actuators) the :data:`WORST_SHOWN` worst by band / tolerance over the last half (peak |τ| /
    limit) keep their own curve, the others one curve per :func:`joint_group`: the group's max |e|
    (max |τ| / limit) at each time."""
    from ...cases.figures import COLORS, figure, legend, save, thin

    fig = figure(11, 7)
    ax = fig.subplots(2, 1)
    tt, abs_e = thin(t, np.abs(e))  # (not ``ee``: that is the end effector's trace, drawn in path.png)
    floor = 1e-12
    for i in range(3):
        ax[0].semilogy(tt, np.maximum(abs_e[:, i], floor), color=COLORS[i], lw=0.9, label=f"|e_{names[i]}|")
    arm = abs_e[:, 3:]
    if arm.shape[1] <= MAX_SEPARATE_CURVES:
        for i in range(arm.shape[1]):
            ax[1].semilogy(tt, np.maximum(arm[:, i], floor), color=COLORS[i], lw=0.9, label=f"|e| {names[3 + i]}")
    else:
        late = t >= (1.0 - LATE_FRACTION) * t[-1]
        arm_tol = np.full(arm.shape[1], JOINT_TOL) if tol is None else np.asarray(tol, dtype=float)[3:]
        band = np.abs(e[late, 3:]).max(axis=0)
        score = np.where(np.isfinite(arm_tol), band / arm_tol, -np.inf)  # passive joints: last
        worst, groups = _worst_and_groups(names[3:], score)
        for k, i in enumerate(worst):
            why = f"band / tolerance {score[i]:.2g}" if np.isfinite(score[i]) else "passive"
            ax[1].semilogy(
                tt, np.maximum(arm[:, i], floor), color=COLORS[k], lw=0.9, label=f"|e| {names[3 + i]} ({why})"
            )
        for k, (group, idx) in enumerate(groups.items()):
            ax[1].semilogy(
                tt,
                np.maximum(arm[:, idx].max(axis=1), floor),
                color=COLORS[(WORST_SHOWN + k) % len(COLORS)],
                lw=0.8,
                ls=":",
                label=f"{group}: max |e| over the other {len(idx)}",
            )
    ax[0].set_title("(a) base: x, y (m), θ (rad)", fontsize=9)
    ax[1].set_title("(b) arm joints (rad or m)", fontsize=9)
    for a, unit in zip(ax, ("m or rad", "rad or m")):
        a.set_xlabel("time t (s)")
        a.set_ylabel(f"|ξ_d - ξ| ({unit})")
        a.grid(True, alpha=0.3)
        if a.lines:
            _mark_coinciding(a)
            legend(a, outside=True)
    fig.suptitle(f"{title}: tracking errors per coordinate", fontsize=11)
    save(fig, folder / "errors.png")

    fig = figure(11, 5)
    a = fig.subplots(1, 1)
    # actuators without an effort limit: τ over their own peak, dotted (else they would show as 0)
    free = ~np.isfinite(limits)
    scale = np.where(free, np.maximum(np.abs(tau).max(axis=0), 1e-300), limits)
    tt, uu = thin(t, tau / scale)
    if uu.shape[1] <= MAX_SEPARATE_CURVES:
        for i in range(uu.shape[1]):
            label = f"{act[i]} (no limit: τ / peak)" if free[i] else act[i]
            a.plot(tt, uu[:, i], lw=0.8, ls=":" if free[i] else "-", color=COLORS[i % len(COLORS)], label=label)
    else:  # the worst by peak / limit on their own (signed), the others as each group's max |τ| / limit
        ratio = np.where(free, -np.inf, np.abs(tau).max(axis=0) / scale)  # no limit: ranked last
        worst, groups = _worst_and_groups(act, ratio)
        for k, i in enumerate(worst):
            label = f"{act[i]} (no limit: τ / peak)" if free[i] else f"{act[i]} (peak / limit {ratio[i]:.2f})"
            a.plot(tt, uu[:, i], lw=0.9, ls=":" if free[i] else "-", color=COLORS[k], label=label)
        for k, (group, idx) in enumerate(groups.items()):
            a.plot(
                tt,
                np.abs(uu[:, idx]).max(axis=1),
                lw=0.8,
                ls="-.",
                color=COLORS[(WORST_SHOWN + k) % len(COLORS)],
                label=f"{group}: max |τ| / limit over the other {len(idx)}",
            )
    a.axhline(1.0, color="k", ls="--", lw=0.7, label="± effort limit")
    a.axhline(-1.0, color="k", ls="--", lw=0.7)
    a.set_xlabel("time t (s)")
    a.set_ylabel("τ / effort limit (ratio; dotted: τ / peak)" if free.any() else "τ / effort limit (ratio)")
    a.grid(True, alpha=0.3)
    legend(a, outside=True)
    fig.suptitle(f"{title}: commanded torques relative to the effort limits ({uu.shape[1]} actuators)", fontsize=11)
    save(fig, folder / "torques.png")

    fig = figure(6, 6)
    a = fig.subplots(1, 1)
    a.plot(xy_d[:, 0], xy_d[:, 1], "k--", lw=0.9, label="desired")
    a.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=0.9, label="actual")
    a.plot(xy[0, 0], xy[0, 1], "o", color="tab:blue", ms=4, label="start")
    if ee is not None and ee_d is not None:  # the end effector's world positions seen from above
        a.plot(ee_d[:, 0], ee_d[:, 1], ls="--", color="tab:red", lw=0.8, label=f"end effector {ee_name}, desired")
        a.plot(ee[:, 0], ee[:, 1], color="tab:orange", lw=0.8, label=f"end effector {ee_name}, actual")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_aspect("equal")
    a.grid(True, alpha=0.3)
    legend(a)
    what = "base and end-effector paths" if ee is not None else "base path"
    fig.suptitle(f"{title}: {what} (world frame, from above)", fontsize=11)
    save(fig, folder / "path.png")


def _mark_coinciding(ax: Any) -> None:
    """Curves of ``ax`` a reader could not tell apart (:func:`~mmdyn.cases.figures.coinciding`,
    e.g. the base errors of equal gains from equal offsets): drawn dashed or dotted, and the
    legend says which curve each lies on."""
    from ...cases.figures import coinciding, percent

    lines = {ln.get_label(): ln for ln in ax.lines if not ln.get_label().startswith("_")}
    same = coinciding({k: (np.asarray(ln.get_xdata()), np.asarray(ln.get_ydata())) for k, ln in lines.items()})
    for k, (label, (other, rel)) in enumerate(same.items()):
        lines[label].set_linestyle(("--", ":", "-.")[k % 3])
        lines[label].set_linewidth(0.9 + 0.5 * (k // 3 + 1))  # wider than the solid curves, and per round of 3
        lines[label].set_label(f"{label} — on top of {other} (≤ {percent(rel)} apart)")


def track(
    robot: MobileManipulator,
    *,
    path: str = "circle",
    t_final: float = 20.0,
    dt: float = 0.001,
    out: str | Path = "track",
    progress: bool = False,
    quick: bool = False,
    force: bool = False,
    command: str | None = None,
    saturate: bool = False,
    gains: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """Run the kind's law on ``robot`` along ``path`` and write the folder ``out``.

    ``saturate``: clip the commanded torques at the robot's effort limits (``robot.effort_limits``;
    an actuator without one in the URDF is left unclipped) before they reach the robot — the
    summary then gives, per actuator, the fraction of steps it was clipped.  Without it the
    commanded torques are applied as they are and only compared with the limits.
    ``gains``: overrides of the law's gains (:data:`GAINS`, :func:`law_gains`; checked before
    anything is written); the summary's ``gains`` are those the run used.
    ``quick``: the run is ``--quick``'s (only the report's advice for a run too short to
    converge changes: "run without --quick").

    The timed run follows a 2-step warm-up of the same loop (numba compiles the kernels on first
    use): ``us_per_step`` leaves the compile out, ``warmup_s`` gives it.

    Returns the summary (also ``out/summary.json``): per coordinate the initial error and
    the band after convergence, per actuator the peak |τ| and its limit, wall time,
    µs/step (the warm-up's ``warmup_s`` apart), ``converged`` (:func:`convergence`;
    ``convergence`` the verdict, ``needs_s``).  Raises :class:`~mmdyn.exceptions.MmdynError`
    for an unknown path or a base kind without a law, before anything is written.
    """
    from ...actuation import require_actuated
    from ...optional import available
    from ...simulation import simulate

    require_actuated(robot, "tracking")  # before anything is written
    base = base_path(path)
    used = law_gains(robot, base, gains)
    arm = arm_references(robot)
    limits = np.asarray(robot.effort_limits, dtype=float)
    limits = np.where(np.isfinite(limits) & (limits > 0), limits, np.inf)
    if saturate and not np.isfinite(limits).any():
        raise MmdynError(
            f"--saturate: the description gives {robot.name}'s actuators no effort limit (URDF <limit effort=...>), "
            f"so there is nothing to clip at; add the limits to the URDF or run without --saturate"
        )
    law, ref, law_name = _controller(robot, base, arm, used, limits if saturate else None)
    s0 = ref(0.0)
    rest = _passive_rest(robot)
    offset = np.array([0.0 if n in rest else 0.02 for n in robot.independent_joints])
    q0 = robot.configuration(s0.q[0] + 0.05, s0.q[1] - 0.05, s0.q[2] + 0.05, s0.q[3:] + offset)
    folder = io.OutputFolder(out, force=force)
    with folder:
        t0 = time.perf_counter()  # warm-up: a fresh law (laws may keep state), 2 steps, same loop
        warm_law = _controller(robot, base, arm, used, limits if saturate else None)[0]
        simulate(robot, warm_law, t_final=2 * dt, dt=dt, q0=q0, eta0=s0.eta)
        warmup = time.perf_counter() - t0
        t0 = time.perf_counter()
        res = simulate(
            robot, law, t_final=t_final, dt=dt, q0=q0, eta0=s0.eta, progress=progress, desc=f"mmdyn track {robot.name}"
        )
        wall = time.perf_counter() - t0
        n_steps = int(res.n_steps)
        t = np.asarray(res.t)
        xi = res.coordinates(robot)
        r = ref(t)
        e = r.q - xi
        e[:, 2] = wrap_angle(e[:, 2])
        names = ["x", "y", "θ", *robot.independent_joints]
        late = t >= (1.0 - LATE_FRACTION) * t[-1]
        e_init = np.abs(e[0])
        band = np.abs(e[late]).max(axis=0)
        tau = np.asarray(res.tau_cmd if getattr(res, "tau_cmd", None) is not None else res.tau)
        clipped = (np.abs(tau) > limits).mean(axis=0) if saturate else None
        peak = np.abs(tau).max(axis=0)
        peak_late = np.abs(tau[late]).max(axis=0)
        tol = tolerances(robot)
        verdict = convergence(t, e, tol)
        P_shape, P_rank, P_unactuated = _p_info(robot, q0)
        summary = {
            "robot": robot.name,
            "base_kind": robot.base_kind,
            "law": law_name,
            "path": path,
            "t_final_s": t_final,
            "dt_s": dt,
            "steps": n_steps,
            "wall_s": wall,
            "loop": "compiled" if res.meta.get("loop") == "compiled" else "python",
            "us_per_step": 1e6 * wall / max(n_steps, 1),
            "warmup_s": warmup,
            "quick": quick,
            "converged": verdict["converged"],
            "convergence": verdict["verdict"],
            "needs_s": verdict["needs_s"],
            "worst_ratio": verdict["worst_ratio"],
            "criterion": {
                "position_m": POSITION_TOL,
                "heading_rad": HEADING_TOL,
                "joint_rad_or_m": JOINT_TOL,
                "over_last_fraction": LATE_FRACTION,
            },
            "max_initial_error": float(e_init.max()),
            "max_band": float(band.max()),
            "worst_coordinate": names[int(np.argmax(band))],
            "coordinates": [
                {
                    "name": n,
                    "initial": float(a),
                    "band": float(b),
                    "tolerance": float(tl) if math.isfinite(tl) else None,
                }
                for n, a, b, tl in zip(names, e_init, band, tol)
            ],
            "saturated": saturate,
            "gains": used,
            "actuators": [
                {"name": n, "peak_abs_tau": float(p), "peak_abs_tau_late": float(pl), "limit": float(lim)}
                | {"unit": u}
                | ({} if clipped is None else {"clipped_fraction": float(clipped[i])})
                for i, (n, p, pl, lim, u) in enumerate(
                    zip(robot.actuator_names, peak, peak_late, limits, _units(robot))
                )
            ],
            "over_limit": [n for n, p, lim in zip(robot.actuator_names, peak, limits) if p > lim],
            "over_limit_late": [n for n, p, lim in zip(robot.actuator_names, peak_late, limits) if p > lim],
            "P_shape": list(P_shape),
            "P_rank": P_rank,
            "P_unactuated_rows": P_unactuated,
            "command": command,
        }
        ee_rows, ee, ee_d = _ee_trace(robot, np.asarray(res.q), r.q)
        summary["ee_frame"], summary["ee_frame_how"] = robot.ee_frame, robot.ee_frame_how
        if ee is not None:
            late_rows = ee_rows >= np.flatnonzero(late)[0]
            summary["ee_error_late_m"] = float(np.linalg.norm(ee[late_rows] - ee_d[late_rows], axis=1).max())
        extra = {} if ee is None else {"ee_rows": ee_rows, "ee": ee, "ee_d": ee_d}
        if saturate:  # what reached the robot, beside the commanded tau
            extra["tau_applied"] = np.asarray(res.tau)
        io.write_npz(folder.path / "track.npz", t=t, q=res.q, eta=res.eta, tau=tau, e=e, xi=xi, xi_d=r.q, **extra)
        title = f"{robot.name} ({robot.base_kind}), {path}"
        _figures(
            folder.path,
            t,
            e,
            names,
            tau,
            list(robot.actuator_names),
            limits,
            xi[:, :2],
            r.q[:, :2],
            title,
            ee,
            ee_d,
            robot.ee_frame,
            tol,
        )
        if available("meshcat"):
            from ...viz import save_replay

            z = np.zeros((len(t), 1))
            paths = {"base_desired": np.hstack([r.q[:, :2], z])}
            if ee is not None:
                paths["ee_desired"] = ee_d
            try:
                save_replay(robot, t, res.q, folder.path / "replay.html", paths=paths, title=title)
                summary["replay"] = "replay.html"
            except MmdynError as exc:  # e.g. meshes not on disk: the run's results still stand
                summary["replay_skipped"] = str(exc)
        else:
            summary["replay_skipped"] = "meshcat is not installed (pip install 'mmdyn[viz]')"
        io.write_json(folder.path / "summary.json", summary)
        io.write_text(folder.path / "report.md", _report(summary))
    return summary


def _units(robot: MobileManipulator) -> list[str]:
    """Each actuator's unit, by the type of the joints it drives (``mmdyn info``'s): N, N·m."""
    return [a["effort_limit_unit"].split(" (")[0] for a in robot.info()["actuators"]]


def _ee_trace(robot: MobileManipulator, qs: np.ndarray, xi_d: np.ndarray, max_points: int = 3000
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | tuple[None, None, None]:  # fmt: skip
    """(rows, actual, desired) world positions (m) of ``robot.ee_frame`` along the run, thinned to
    ``max_points``; the desired one is the frame at ξ_d(t) (dependent joints closed); all None
    without an end-effector frame."""
    from ...cases.runs import ee_positions

    if robot.ee_frame is None:
        return None, None, None
    rows, ee = ee_positions(robot, qs, robot.ee_frame, max_points=max_points)
    qd = np.array([robot.configuration(*xi_d[k, :3], xi_d[k, 3:]) for k in rows])
    return rows, ee, ee_positions(robot, qd, robot.ee_frame, max_points=len(rows))[1]


def _p_info(robot: MobileManipulator, q: np.ndarray) -> tuple[tuple[int, int], int, int]:
    """(shape of P = SᵀB, its rank, its zero rows: passive joints kept as reduced velocities) at ``q``."""
    from ...control.generic import input_map_rank
    from ...control.underactuated import unactuated_rows

    shape, rank = input_map_rank(robot, q)
    P = np.asarray(robot.reduced(q, robot.zero_velocity(), coriolis_matrix=False).P, dtype=float)
    return shape, rank, int(np.count_nonzero(unactuated_rows(P)))


def _report(s: dict[str, Any]) -> str:
    lines = [f"# mmdyn track: {s['robot']} ({s['base_kind']} base), path {s['path']}", ""]
    if s.get("command"):
        lines += [f"Command: `{s['command']}`", ""]
    act = _actuation_sentence(s["P_shape"][0], s["P_shape"][1], s["P_rank"], s.get("P_unactuated_rows", 0))
    gains = ", ".join(f"{k} = {v:.4g}" for k, v in s.get("gains", {}).items())
    lines += [
        f"Law: {s['law']}; {act}.",
        *([f"Gains: {gains} (`--gain NAME=VALUE` changes one)."] if gains else []),
        f"Run: {s['t_final_s']:g} s at dt = {s['dt_s']:g} s ({s['steps']} RK4 steps, "
        f"{'compiled closed loop' if s.get('loop') == 'compiled' else 'general (Python) loop'}), "
        f"wall {s['wall_s']:.2f} s = {s['us_per_step']:.0f} µs/step (timed after the warm-up).",
        f"Warm-up before the timed run (2 steps; numba compiles the kernels on first use, cached "
        f"afterwards): {s['warmup_s']:.2f} s, not in the µs/step.",
        "",
        *(
            [
                f"End effector: frame `{s['ee_frame']}` ({s['ee_frame_how']}; `--ee-frame` to choose); its position "
                f"error over the last half ≤ {s['ee_error_late_m']:.3g} m (path.png: seen from above)."
            ]
            if s.get("ee_error_late_m") is not None
            else []
        ),
        "",
        _verdict_sentence(s),
        "",
        "| coordinate | initial abs(e) | band after convergence | tolerance |",
        "|---|---|---|---|",
    ]
    lines += [
        f"| {c['name']} | {c['initial']:.3g} | {c['band']:.3g} | "
        f"{'not tracked (passive)' if c.get('tolerance') is None else format(c['tolerance'], 'g')} |"
        for c in s["coordinates"]
    ]
    sat = bool(s.get("saturated"))
    lines += [
        "",
        (
            "Commanded torques vs the effort limits — **saturated** (`--saturate`): clipped at the limits before "
            "they reach the robot (track.npz: `tau` commanded, `tau_applied` applied):"
            if sat
            else "Commanded torques (no saturation applied; `--saturate` clips them) vs the effort limits:"
        ),
        "",
        "| actuator | peak abs(τ) | limit | peak / limit | peak / limit, last half |"
        + (" steps clipped |" if sat else ""),
        "|---|---|---|---|---|" + ("---|" if sat else ""),
    ]
    for a in s["actuators"]:
        tail = f" {100 * a['clipped_fraction']:.1f} % |" if sat else ""
        unit = a.get("unit", "N·m or N")  # by joint type: N for a prismatic joint, N·m for a revolute one
        if math.isfinite(a["limit"]):
            lim = a["limit"]
            lines.append(
                f"| {a['name']} | {a['peak_abs_tau']:.3g} {unit} | {lim:.3g} {unit} | {a['peak_abs_tau'] / lim:.2f} | "
                f"{a['peak_abs_tau_late'] / lim:.2f} |{tail}"
            )
        else:  # the URDF gives no effort limit
            lines.append(f"| {a['name']} | {a['peak_abs_tau']:.3g} {unit} | none in the URDF | – | – |{tail}")
    over, late = s["over_limit"], s["over_limit_late"]
    lines += [
        "",
        f"Over their limit: {', '.join(over)}." if over else "Every actuator stays within its limit.",
        (
            f"Over their limit in the last half: {', '.join(late)}."
            if late
            else "In the last half (after the start's transient) every actuator stays within its limit."
        ),
        "",
        "Figures: errors.png, torques.png, path.png" + ("; replay: replay.html." if s.get("replay") else "."),
        "",
    ]
    if s.get("replay_skipped"):
        lines += [f"Replay skipped: {s['replay_skipped']}", ""]
    lines += [_last_line(s), ""]
    return "\n".join(lines)


def _actuation_sentence(ne: int, nu: int, rank: int, unactuated: int = 0) -> str:
    """How the law's torque comes out of P (``ne`` reduced velocities × ``nu`` actuators, ``rank``,
    ``unactuated`` zero rows), in the report's words."""
    if nu == ne:
        return f"P square ({ne}×{nu}, as many actuators as reduced velocities): τ solves P τ = D̄ a + C̄η + Ḡ"
    if nu > ne:
        return (
            f"P is {ne}×{nu} (rank {rank}): more actuators ({nu}) than reduced velocities ({ne}), the "
            f"minimum-norm torque (null space of dimension {nu - rank} left at zero)"
        )
    return (
        f"P is {ne}×{nu} (rank {rank}): fewer actuators ({nu}) than reduced velocities ({ne}); "
        f"the {unactuated} reduced velocit{'y' if unactuated == 1 else 'ies'} no actuator reaches "
        f"(passive joints) follow their own dynamics, τ prescribes the others' accelerations"
    )


def _criterion_text() -> str:
    return (
        f"every base position error ≤ {POSITION_TOL:g} m, heading ≤ {HEADING_TOL:g} rad and every driven joint "
        f"≤ {JOINT_TOL:g} rad (or m, prismatic) over the last {LATE_FRACTION:.0%} of the run"
    )


def _verdict_sentence(s: dict[str, Any]) -> str:
    worst = f"largest band {s['max_band']:.3g} ({s['worst_coordinate']}), worst band / tolerance {s['worst_ratio']:.3g}"
    verdict = s.get("convergence", "converged" if s["converged"] else "not converged")
    if verdict == "converged":
        return f"**Converged** ({_criterion_text()}): {worst}."
    if verdict == "too short":
        advice = "run without --quick" if s.get("quick") else f"run with --t-final {s['needs_s']:g} or longer"
        return (
            f"**Too short to converge** ({s['t_final_s']:g} s; converging takes about {s['needs_s']:g} s for these "
            f"gains: {advice}): the errors still decay, {worst} (criterion: {_criterion_text()})."
        )
    if verdict == "diverged":
        why = "errors not finite"
    else:  # a steady error: with an exact model, the zero-order hold of the step (it shrinks with dt) or the gains
        finer = f"; at dt = {s['dt_s']:g} s the held torque may cause it: a finer --dt (e.g. {s['dt_s'] / 5:g}) shows"
        why = f"the errors do not decay over the last half{finer if s['dt_s'] > 0.002 else ''}"
    return f"**Did not converge** ({why}): {worst} (criterion: {_criterion_text()})."


def _last_line(s: dict[str, Any]) -> str:
    """The report's last line: the verdict and the exit status ``mmdyn track`` ends with."""
    if s["converged"]:
        return "Result: converged (exit status 0)."
    what = "too short to converge" if s.get("convergence") == "too short" else "did not converge"
    return f"Result: {what} (exit status 1)."
