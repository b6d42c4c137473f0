r"""Forward and inverse kinematics of a frame (by default the end effector) on any mmdyn robot.

    import mmdyn
    from mmdyn.kinematics import forward_kinematics, inverse_kinematics

    robot = mmdyn.load("tiago")                           # or your URDF, ee_frame="tool0"
    res = inverse_kinematics(robot, [0.7, 0.1, 0.9])      # robot.ee_frame, arm joints only
    p, R = forward_kinematics(robot, res.q)                # p ≈ the target

:func:`inverse_kinematics` is the closed-loop inverse kinematics (CLIK) of Pinocchio's own
example: damped least squares on the frame Jacobian (``pinocchio.computeFrameJacobian``,
``LOCAL_WORLD_ALIGNED``), steps applied with ``pinocchio.integrate`` (so continuous joints and
the planar base stay on their manifold), plus a backtracking line search (a step, at most
``max_step`` per coordinate, is halved until it lowers the residual).  The residual is the
frame's world-position error (m), and with an ``orientation=`` target also the rotation error
``log₃(R*ᵀ R)`` (rad, frame axes).

What moves
    Only the robot's **independent** joints (``robot.independent_joints``: the reduced
    coordinates; wheels, casters, locked joints and ``<mimic>``/closed-loop dependent joints
    never move on their own).  A coupled joint's column carries its dependents (the
    reduction's ``S`` column), and after each step ``robot.close`` resets every dependent
    joint from its primaries.  ``joints="arm"`` (default): the independent joints that move
    the frame (those on its chain from the base, torso included), the base fixed at ``q0``'s
    pose; ``joints="all"``: also the planar base ``(x, y, θ)`` (a position-level pose, so a
    differential drive's non-holonomy does not restrict it; the wheel angles stay at ``q0``'s).
    Joints off the frame's chain keep their ``q0`` values.

Joint limits
    Each moving joint with one coordinate (revolute with limits, prismatic) is clipped to
    ``[lowerPositionLimit, upperPositionLimit]`` after every step, and a joint that sits on a
    limit and would be pushed past it is taken out of that step's least squares (an active
    set), so the others keep converging.  Continuous joints and the base have no limits.
    Dependent joints follow their primaries and are not clipped.

Failure
    A target the solver does not reach within ``tol`` in ``max_iter`` iterations from ``q0``
    nor from ``restarts`` (default 3) seeded random positions of the moving joints (out of
    reach, behind a limit, or a local minimum) raises :class:`~mmdyn.exceptions.IKError`
    naming the frame, the residual reached and the fixes; ``raise_on_failure=False`` returns
    the :class:`IKResult` with ``converged=False`` instead.  Inverse kinematics has many
    solutions for a redundant arm: the one returned is the one reached from ``q0``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .description.end_effector import choose_end_effector
from .dynamics import check_configuration
from .exceptions import DimensionError, IKError, InvalidArgumentError, InvalidStateError
from .robot import MobileManipulator

__all__ = ["IKResult", "forward_kinematics", "inverse_kinematics"]

#: ``joints=`` values of :func:`inverse_kinematics`
JOINT_SETS = ("arm", "all")
#: backtracking halvings per iteration before the step is declared stalled
_MAX_HALVINGS = 30
#: steps over which a solve must lower the residual by 0.1 % (when far from the target) to go on
_WINDOW = 20


@dataclass(frozen=True)
class IKResult:
    """What :func:`inverse_kinematics` found.

    Attributes:
        q: the configuration reached (Pinocchio layout, ``robot.nq``), loops closed.
        frame: the frame aimed.
        residual: norm of the final residual (position error in m, stacked with the rotation
            error in rad when an orientation was asked).
        position_error: ``‖p(q) - target‖`` (m).
        orientation_error: ``‖log₃(R*ᵀ R(q))‖`` (rad), or None without an orientation target.
        iterations: Jacobian steps taken.
        converged: ``residual <= tol``.
        joints: the joints the solver moved (``"base"`` for the planar base with ``joints="all"``).
    """

    q: np.ndarray
    frame: str
    residual: float
    position_error: float
    orientation_error: float | None
    iterations: int
    converged: bool
    joints: tuple[str, ...]


def _frame_id(robot: MobileManipulator, frame: str | None) -> tuple[str, int]:
    if frame is None:
        frame = robot.ee_frame
        if frame is None:
            raise InvalidArgumentError(
                f"{robot.name}: the model has no link frame to aim (robot.ee_frame is None); pass frame=NAME"
            )
    name, _ = choose_end_effector(robot.model, frame)  # an unknown name: FrameNotFoundError
    assert name is not None
    return name, int(robot.model.getFrameId(name))


def _configuration(robot: MobileManipulator, q: ArrayLike | None, what: str) -> np.ndarray:
    if q is None:
        return robot.neutral()
    return robot.close(check_configuration(robot.model, q, what))


def forward_kinematics(
    robot: MobileManipulator, q: ArrayLike, frame: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """World position (3,) and rotation (3, 3) of ``frame`` (default ``robot.ee_frame``) at ``q``.

    ``q`` is checked (shape, finite, unit cos/sin pairs); an unknown frame raises
    :class:`~mmdyn.exceptions.FrameNotFoundError` with close candidates.
    """
    name, fid = _frame_id(robot, frame)
    qa = check_configuration(robot.model, q)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, qa)
    M = data.oMf[fid]
    return np.array(M.translation, dtype=float), np.array(M.rotation, dtype=float)


def _target(target: ArrayLike) -> np.ndarray:
    try:
        arr = np.asarray(target, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"target must be a world position [x, y, z] in m, got {target!r}") from exc
    if arr.shape != (3,):
        raise DimensionError(f"target must be a world position [x, y, z] (shape (3,), m), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidStateError(f"target has non-finite entries: {arr.tolist()}; give a finite [x, y, z] in m")
    return arr


def _rotation(orientation: ArrayLike) -> np.ndarray:
    try:
        R = np.asarray(orientation, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DimensionError(f"orientation must be a 3×3 rotation matrix, got {orientation!r}") from exc
    if R.shape != (3, 3):
        raise DimensionError(f"orientation must be a 3×3 rotation matrix (world frame), got shape {R.shape}")
    if not np.all(np.isfinite(R)):
        raise InvalidStateError("orientation has non-finite entries; give a finite 3×3 rotation matrix")
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > 1e-6 or np.linalg.det(R) < 0:
        raise InvalidStateError(
            f"orientation is not a rotation matrix (|RᵀR - I| = {err:.2g}, det = {np.linalg.det(R):.3g}); "
            f"give an orthonormal 3×3 matrix with det +1 (e.g. pinocchio.rpy.rpyToMatrix(r, p, y))"
        )
    return R


def _basis(robot: MobileManipulator, fid: int, joints: str, q: np.ndarray) -> tuple[np.ndarray, list[str], list]:
    """Tangent directions that move (nv, k), their names, and the limits ``(column, q index, lo, hi)``."""
    model = robot.model
    chain_v: set[int] = set()
    for j in model.supports[model.frames[fid].parentJoint]:
        if j > 0:
            chain_v.update(range(model.idx_vs[j], model.idx_vs[j] + model.nvs[j]))
    S = robot.S(q)
    red = robot.reduction
    cols: list[np.ndarray] = []
    names: list[str] = []
    if joints == "all":
        if model.joints[1].shortname() != "JointModelPlanar":
            raise InvalidArgumentError(
                f"joints='all' moves the planar base, but {robot.name}'s root joint is a "
                f"{model.joints[1].shortname()}; use joints='arm'"
            )
        for k in range(3):
            col = np.zeros(model.nv)
            col[model.idx_vs[1] + k] = 1.0
            cols.append(col)
        names.append("base")
    limits = []
    for vmap in red.maps:
        for c, e in enumerate(red.eta_slice(vmap)):
            joint = vmap.joints[c]
            if joint is None:
                continue
            col = S[:, e]
            if not chain_v.intersection(np.flatnonzero(col).tolist()):
                continue  # moves nothing on the frame's chain
            jid = model.getJointId(joint.split("[")[0])
            if model.nqs[jid] == 1:
                iq = model.idx_qs[jid]
                lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
                if np.isfinite(lo) or np.isfinite(hi):
                    limits.append((len(cols), iq, lo, hi))
            cols.append(np.array(col, dtype=float))
            names.append(joint)
    if not cols:
        raise InvalidArgumentError(
            f"no independent joint moves frame {model.frames[fid].name!r} with joints={joints!r} "
            f"(it hangs on the base or on dependent joints only); use joints='all' to move the base"
        )
    return np.column_stack(cols), names, limits


def inverse_kinematics(
    robot: MobileManipulator,
    target: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    frame: str | None = None,
    joints: str = "arm",
    orientation: ArrayLike | None = None,
    tol: float = 1e-6,
    max_iter: int = 200,
    damping: float = 1e-4,
    max_step: float = 1.0,
    restarts: int = 3,
    raise_on_failure: bool = True,
) -> IKResult:
    """A configuration that puts ``frame`` at the world position ``target`` (see the module docstring).

    Args:
        robot: the robot (``mmdyn.load(...)``).
        target: the frame's world position ``[x, y, z]`` (m).
        q0: the start (Pinocchio layout; default ``robot.neutral()``); its base pose is kept
            with ``joints="arm"``, and joints off the frame's chain keep its values.
        frame: the frame to aim (default ``robot.ee_frame``); an unknown name raises
            :class:`~mmdyn.exceptions.FrameNotFoundError`.
        joints: ``"arm"`` (the independent joints on the frame's chain; the base stays put)
            or ``"all"`` (those and the planar base).
        orientation: optional world rotation (3×3) of the frame; default position only.
            Needs enough joints (6 for a full pose).
        tol: convergence threshold on the residual norm (m, and rad with an orientation).
        max_iter: maximum number of Jacobian steps.
        damping: λ of the damped least squares ``Δ = -Jᵀ (J Jᵀ + λ I)⁻¹ e`` (m²): larger is
            steadier near singularities, slower to converge.
        max_step: the largest change of one coordinate in one step (rad, or m for prismatic
            joints and the base): a step is scaled down to it, so that a start near a
            singularity (a stretched arm) does not jump onto a joint limit.
        restarts: if the start does not converge, try again up to this many times from random
            positions of the moving joints (within their limits, ±π; drawn from a generator
            seeded with 0, so the answer is reproducible; the base keeps ``q0``'s pose) and keep
            the best; ``iterations`` counts them all.
        raise_on_failure: raise :class:`~mmdyn.exceptions.IKError` when not converged (default),
            else return the result with ``converged=False``.

    Returns:
        An :class:`IKResult`.
    """
    model = robot.model
    name, fid = _frame_id(robot, frame)
    p_star = _target(target)
    R_star = None if orientation is None else _rotation(orientation)
    if joints not in JOINT_SETS:
        raise InvalidArgumentError(f"joints must be one of {list(JOINT_SETS)}, got {joints!r}")
    for what, val, zero_ok in (("tol", tol, False), ("damping", damping, True), ("max_step", max_step, False)):
        if not (np.isfinite(val) and (val >= 0.0 if zero_ok else val > 0.0)):
            raise InvalidArgumentError(f"{what} must be a finite number {'>= 0' if zero_ok else '> 0'}, got {val!r}")
    if int(max_iter) < 0:
        raise InvalidArgumentError(f"max_iter must be >= 0, got {max_iter!r}")
    q = _configuration(robot, q0, "q0")
    T, moved, limits = _basis(robot, fid, joints, q)
    moved_joint_ids = [model.getJointId(n.split("[")[0]) for n in moved if n != "base"]
    data = model.createData()
    m = 3 if R_star is None else 6

    def residual(qq: np.ndarray) -> tuple[np.ndarray, pin.SE3]:
        pin.framesForwardKinematics(model, data, qq)
        M = data.oMf[fid]
        e = np.empty(m)
        e[:3] = M.translation - p_star
        if R_star is not None:
            e[3:] = pin.log3(R_star.T @ M.rotation)
        return e, M

    def step(qq: np.ndarray, d: np.ndarray) -> np.ndarray:
        out = pin.integrate(model, qq, T @ d)
        for _, iq, lo, hi in limits:
            out[iq] = min(max(out[iq], lo), hi)
        return robot.close(out)

    def solve(q: np.ndarray, budget: int) -> tuple[np.ndarray, np.ndarray, float, int]:
        e, M = residual(q)
        norm = float(np.linalg.norm(e))
        it, history = 0, [norm]
        while norm > tol and it < budget:
            J6 = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
            J = np.empty((m, model.nv))
            J[:3] = J6[:3]
            if R_star is not None:  # d log₃(R*ᵀR) = Jlog₃ · ω_local, ω_local = Rᵀ ω_world
                J[3:] = pin.Jlog3(R_star.T @ M.rotation) @ M.rotation.T @ J6[3:]
            Jt = J @ T
            free = np.ones(T.shape[1], dtype=bool)
            for _ in range(len(limits) + 1):  # active set: drop joints pushed past a limit they sit on
                Jf = Jt[:, free]
                d = np.zeros(T.shape[1])
                d[free] = -Jf.T @ np.linalg.solve(Jf @ Jf.T + damping * np.eye(m), e)
                blocked = [c for c, iq, lo, hi in limits
                           if free[c] and ((q[iq] <= lo and d[c] < 0) or (q[iq] >= hi and d[c] > 0))]  # fmt: skip
                if not blocked or free.sum() == len(blocked):
                    break
                free[blocked] = False
            big = float(np.max(np.abs(d), initial=0.0))
            alpha, accepted = (1.0 if big <= max_step else max_step / big), False
            for _ in range(_MAX_HALVINGS):
                q_new = step(q, alpha * d)
                e_new, M_new = residual(q_new)
                n_new = float(np.linalg.norm(e_new))
                if n_new < norm:
                    accepted = True
                    break
                alpha *= 0.5
            it += 1
            if not accepted:
                break  # stalled: a local minimum or a limit
            q, e, M, norm = q_new, e_new, M_new, n_new
            history.append(norm)
            if len(history) > _WINDOW and norm > 100 * tol and norm > (1 - 1e-3) * history[-1 - _WINDOW]:
                break  # crawling: less than 0.1 % progress in _WINDOW steps, far from the target
        return q, e, norm, it

    q, e, norm, it = solve(q, int(max_iter))
    if norm > tol and restarts:
        rng = np.random.default_rng(0)
        for _ in range(int(restarts)):
            qr = _configuration(robot, q0, "q0")
            for j in moved_joint_ids:
                i = model.idx_qs[j]
                if model.nqs[j] == 1:
                    lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
                    qr[i] = rng.uniform(max(lo, -np.pi), min(hi, np.pi))
                elif model.nqs[j] == 2:
                    a = rng.uniform(-np.pi, np.pi)
                    qr[i : i + 2] = [np.cos(a), np.sin(a)]
            qr = robot.close(qr)
            q2, e2, n2, it2 = solve(qr, int(max_iter))
            it += it2
            if n2 < norm:
                q, e, norm = q2, e2, n2
            if norm <= tol:
                break
    pos_err = float(np.linalg.norm(e[:3]))
    rot_err = None if R_star is None else float(np.linalg.norm(e[3:]))
    result = IKResult(q=q, frame=name, residual=norm, position_error=pos_err, orientation_error=rot_err,
                      iterations=it, converged=norm <= tol, joints=tuple(moved))  # fmt: skip
    if not result.converged and raise_on_failure:
        raise IKError(result, p_star, joints, tol)
    return result
