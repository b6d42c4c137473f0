r"""The actuators of a robot: the map B, effort limits, armature, joint friction, undriven η.

:func:`actuator_map` builds B (nv × nu, tree generalized force = ``B τ``) from

* ``actuators=`` (joint names, 1:1; ``"all"``: every joint that moves — the wheels and the
  independent joints, passive suspension springs aside), else
* the description's transmissions and ``<ros2_control>`` command interfaces
  (:mod:`mmdyn.description.transmissions`: one column per actuator, one entry per joint it
  drives, the reductions as written, signs kept), else
* (no actuator declared) the wheels and every independent joint, 1:1.

Declared actuators are taken as they are: a robot whose description declares some joints
only (Ridgeback: the wheels) keeps the others **undriven** — :func:`undriven_directions`
names them in η's coordinates (``mmdyn info``), and trackers, controllers and the MPC refuse
such a robot (:func:`require_actuated`) unless it was loaded with
``allow_underactuated=True``; ``actuators="all"`` drives every joint instead.

An actuator's effort limit is on the actuator side, where it is compared with τ: for an
actuator driving joints j with reductions n_j, ``min_j effort_j / |n_j|`` (N for prismatic
joints, N·m for revolute ones, before the reduction).

Where an actuator drives a ``<mimic>`` joint and its primary, the velocities the reductions
imply (``q̇_j = θ̇ / n_j``) must follow the mimic: ``multiplier = n_primary / n_mimic``
(:class:`~mmdyn.exceptions.TransmissionError` naming both otherwise).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .description import Description
from .exceptions import JointNotFoundError, MmdynError, TransmissionError, UnderactuatedError
from .reduction.passive import PassiveForces, SpringDamper

__all__ = [
    "ActuatorMap",
    "actuator_map",
    "undriven_directions",
    "require_actuated",
    "armature_values",
    "joint_friction",
    "COULOMB_SMOOTHING",
]

#: the velocity (rad/s or m/s) over which a joint's Coulomb friction ``−f tanh(q̇/ε)`` rises
COULOMB_SMOOTHING = 1e-2


@dataclass(frozen=True)
class ActuatorMap:
    """B with its actuators: names (τ order: the joint for an actuator driving one joint, else
    the actuator's own name), the joints each drives ``(joint, n)``, limits."""

    B: np.ndarray
    names: tuple[str, ...]
    drives: tuple[tuple[tuple[str, float], ...], ...]
    effort_limits: np.ndarray
    how: str
    #: the description's name of each actuator (its transmission's ``<actuator name>``)
    motors: tuple[str, ...] = ()


def actuator_map(
    model: pin.Model,
    description: Description,
    *,
    actuators: Sequence[str] | str | None,
    base_actuators: Sequence[str],
    default_joints: Sequence[str],
    all_joints: Sequence[str],
    mimic: Mapping[str, tuple[str, float, float]],
    joint_names: Sequence[str],
) -> tuple[ActuatorMap, tuple[str, ...]]:
    """B and the actuators (see the module docstring), and the transmissions' joints that the
    URDF makes fixed (ignored: they drive nothing)."""
    ignored: list[str] = []
    columns: dict[str, list[tuple[str, float]]] = {}
    if isinstance(actuators, str):
        if actuators != "all":
            raise MmdynError(f"actuators={actuators!r}: give joint names, or 'all' (every joint that moves)")
        actuators = list(all_joints)
        how = "actuators='all': every joint that moves, 1:1"
    elif actuators is not None and list(actuators) == ["all"]:
        actuators = list(all_joints)
        how = "actuators='all': every joint that moves, 1:1"
    else:
        how = "actuators= (joint names, 1:1)"
    if actuators is not None:
        for n in actuators:
            columns.setdefault(n, []).append((n, 1.0))
    else:
        for a in description.actuators:
            if not model.existJointName(a.joint) and description.joint_types.get(a.joint) == "fixed":
                ignored.append(a.joint)
                continue
            columns.setdefault(a.name, []).append((a.joint, a.reduction))
        how = "the description's transmissions / <ros2_control> command interfaces"
        if not columns:
            columns = {n: [(n, 1.0)] for n in default_joints}
            how = "none declared: the wheels and every independent joint, 1:1"
    # an actuator driving one joint is named by its joint (as the joints it drives were named
    # before transmissions were read as Jacobians); one driving several, by its own name
    renamed: dict[str, list[tuple[str, float]]] = {}
    motors: dict[str, str] = {}
    for motor, entries in columns.items():
        label = entries[0][0] if len(entries) == 1 and entries[0][0] not in columns else motor
        if label in renamed:
            label = motor
        renamed[label] = entries
        motors[label] = motor
    columns = renamed
    own = list(base_actuators)
    names = [*own, *(n for n in columns if n not in own)]
    B = np.zeros((model.nv, len(names)))
    drives: list[tuple[tuple[str, float], ...]] = []
    limits = np.full(len(names), np.inf)
    for k, name in enumerate(names):
        if name in own and name not in columns:
            B[own.index(name), k] = 1.0  # the planar joint's body-frame force/torque
            drives.append(())
            continue
        for joint, n in columns[name]:
            if not model.existJointName(joint):
                raise JointNotFoundError(joint, tuple(joint_names), role="actuated joint")
            j = model.getJointId(joint)
            if model.nvs[j] != 1:
                raise MmdynError(f"actuated joint {joint!r} has {model.nvs[j]} DOF; actuators drive 1-DOF joints")
            B[model.idx_vs[j], k] += n
            effort = description.effort_limits.get(joint)
            if effort is not None and np.isfinite(effort):
                limits[k] = min(limits[k], effort / abs(n))
        drives.append(tuple(columns[name]))
        _check_mimic(name, columns[name], mimic)
    return ActuatorMap(B, tuple(names), tuple(drives), limits, how, tuple(motors.get(n, n) for n in names)), tuple(
        ignored
    )


def _check_mimic(
    name: str, entries: Sequence[tuple[str, float]], mimic: Mapping[str, tuple[str, float, float]]
) -> None:
    gains = dict(entries)
    for joint, n in entries:
        if joint not in mimic:
            continue
        primary, multiplier, _ = mimic[joint]
        if primary not in gains:
            continue
        implied = gains[primary] / n  # q̇_j = θ̇ / n_j: q̇_joint / q̇_primary = n_primary / n_joint
        if not np.isclose(implied, multiplier, rtol=1e-6, atol=0.0):
            raise TransmissionError(
                f"actuator {name!r} drives {joint!r} (reduction {n:g}) and its <mimic> primary {primary!r} "
                f"(reduction {gains[primary]:g}): the reductions imply q_{joint} = {implied:g}·q_{primary}, the "
                f"mimic says {multiplier:g}; make n_{primary}/n_{joint} equal the multiplier, or drop one transmission"
            )


def undriven_directions(
    P: np.ndarray, eta_names: Sequence[str], passive: Sequence[int] = (), tol: float = 1e-9
) -> tuple[tuple[str, ...], np.ndarray]:
    """The reduced velocities no actuator moves: an orthonormal basis (columns, n_η × k) of
    the null space of Pᵀ restricted to the non-passive η entries, and a name for each
    (an η name, or a combination ``0.707·a − 0.707·b``)."""
    keep = [i for i in range(P.shape[0]) if i not in set(passive)]
    Pk = P[keep]
    if Pk.shape[0] == 0:
        return (), np.zeros((P.shape[0], 0))
    U, s, _ = np.linalg.svd(Pk, full_matrices=True)
    scale = max(float(s[0]) if s.size else 0.0, 1.0)
    rank = int(np.sum(s > tol * scale))
    null = U[:, rank:]
    if null.shape[1] == 0:
        return (), np.zeros((P.shape[0], 0))
    # a readable basis: reduced row echelon form of the null space (unit vectors where it can)
    basis = _echelon(null.T).T
    full = np.zeros((P.shape[0], basis.shape[1]))
    full[keep] = basis
    names = []
    for c in range(full.shape[1]):
        col = full[:, c]
        nz = np.flatnonzero(np.abs(col) > 1e-9)
        if nz.size == 1:
            names.append(str(eta_names[nz[0]]))
        else:
            col = col / np.linalg.norm(col)
            names.append(" + ".join(f"{col[i]:.3g}·{eta_names[i]}" for i in nz).replace("+ -", "− "))
    return tuple(names), full


def _echelon(A: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """The reduced row echelon form of A (k × n, full row rank)."""
    A = A.copy()
    row = 0
    for col in range(A.shape[1]):
        if row >= A.shape[0]:
            break
        pivot = row + int(np.argmax(np.abs(A[row:, col])))
        if abs(A[pivot, col]) < tol:
            continue
        A[[row, pivot]] = A[[pivot, row]]
        A[row] /= A[row, col]
        for r in range(A.shape[0]):
            if r != row:
                A[r] -= A[r, col] * A[row]
        row += 1
    A[np.abs(A) < 1e-12] = 0.0
    return A


def require_actuated(robot: Any, what: str) -> None:
    """Raise :class:`UnderactuatedError` if ``robot`` has undriven reduced velocities (and
    was not loaded with ``allow_underactuated=True``); ``what`` names the caller."""
    undriven = tuple(getattr(robot, "undriven", ()))
    if undriven and not getattr(robot, "allow_underactuated", False):
        shown = ", ".join(undriven[:8]) + (f" and {len(undriven) - 8} more" if len(undriven) > 8 else "")
        raise UnderactuatedError(
            f"{what}: {robot.name} has {len(undriven)} reduced velocit{'y' if len(undriven) == 1 else 'ies'} no "
            f"actuator moves ({shown}; `mmdyn info` lists them); drive them with actuators=[joints] or "
            f"actuators='all' (--actuators all), or accept it with allow_underactuated=True (--allow-underactuated)"
        )


def armature_values(
    model: pin.Model,
    drives: Sequence[tuple[tuple[str, float], ...]],
    names: Sequence[str],
    description: Description,
    option: bool | float | Mapping[str, float] | None,
) -> tuple[np.ndarray, dict[str, str]]:
    """The armature (nv,) to put in ``model.armature`` and, per joint, where it came from.

    ``option``: None/True — the reflected rotor inertia ``n² J`` of the transmissions that
    state ``J`` (an actuator driving one joint; one driving several is noted and skipped: its
    reflected inertia couples them); False — none; a number — that armature (kg·m² or kg) on
    every actuated joint; ``{joint: value}`` — those."""
    arm = np.zeros(model.nv)
    how: dict[str, str] = {}
    if option is False:
        return arm, how
    if option is None or option is True:
        inertia: dict[str, float] = {}
        for a in description.actuators:
            if a.motor_inertia is not None:
                inertia[a.name] = a.motor_inertia
        for name, entries in zip(names, drives):
            J = inertia.get(name)
            if J is None or not entries:
                continue
            if len(entries) > 1:
                for joint, _ in entries:
                    how[joint] = f"rotor inertia of {name!r} not applied: it drives {len(entries)} joints"
                continue
            joint, n = entries[0]
            iv = model.idx_vs[model.getJointId(joint)]
            arm[iv] += n * n * J
            how[joint] = f"n²·J = {n:g}²·{J:g} from {name!r}"
        return arm, how
    values: Mapping[str, float]
    if isinstance(option, Mapping):
        values = option
    else:
        values = {j: option for e in drives for j, _ in e}
    for joint, value in values.items():
        try:
            x = float(value)
        except (TypeError, ValueError):
            x = float("nan")
        if not (np.isfinite(x) and x >= 0):
            raise MmdynError(f"armature={value!r} for joint {joint!r}: give a finite number ≥ 0 (kg·m², kg)")
        if not model.existJointName(joint) or model.nvs[model.getJointId(joint)] != 1:
            raise JointNotFoundError(joint, tuple(model.names[2:]), role="armature joint")
        arm[model.idx_vs[model.getJointId(joint)]] = x
        how[joint] = "armature="
    return arm, how


def joint_friction(model: pin.Model, joints: Sequence[str], *, damping: bool, friction: bool) -> PassiveForces | None:
    """The joints' ``<dynamics damping friction>`` (Pinocchio's ``model.damping``/``friction``)
    as generalized forces ``−d q̇ − f tanh(q̇/ε)`` (ε = :data:`COULOMB_SMOOTHING`), or None."""
    elements = []
    coulomb = []
    for name in joints:
        j = model.getJointId(name)
        if model.nvs[j] != 1:
            continue
        iv, iq = int(model.idx_vs[j]), int(model.idx_qs[j])
        d = float(model.damping[iv]) if damping else 0.0
        f = float(model.friction[iv]) if friction else 0.0
        if d == 0.0 and f == 0.0:
            continue
        elements.append(SpringDamper(name, iq, iv, 0.0, d, 0.0, 0.0, "the URDF's <dynamics damping friction>"))
        coulomb.append(f)
    if not elements:
        return None
    return PassiveForces(model.nv, elements, coulomb=coulomb, smoothing=COULOMB_SMOOTHING)
