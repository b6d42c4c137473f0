r"""Passive spring–damper joints: unactuated reduced coordinates with a generalized force.

A joint kept passive (``mmdyn.load(..., suspension="passive")``: erd's ``tiago_dual``
hangs each drive wheel from a prismatic z suspension joint, ±5 mm) stays a joint of the
Pinocchio tree and becomes one reduced coordinate η_i = q̇_i (an identity column of S;
its column of B is zero: no actuator).  The joint carries the generalized force

.. math::

    f_i(q, \dot q) = -k_i\,(q_i - q_{i,\mathrm{rest}}) - d_i\,\dot q_i + f_{i,\mathrm{pre}},

(N for a prismatic joint, N·m for a revolute one) with stiffness :math:`k_i` (N/m or
N·m/rad), damping :math:`d_i` (N·s/m or N·m·s/rad), rest position :math:`q_{i,\mathrm{rest}}`
(the lock position ``suspension="lock"`` uses: 0 clipped into the limits) and the preload
:math:`f_{i,\mathrm{pre}} = G_i(q_0)`, the joint's gravity term at the neutral configuration
(suspension at rest), so the robot at rest sits at :math:`q_\mathrm{rest}` (the spring
carries the weight hanging from it).  The reduced dynamics become

.. math::

    \bar D\,\dot\eta + \bar C\,\eta + \bar G = P\,\tau + S^T f(q, v),

:class:`~.reduced.ReducedDynamics` evaluates the right-hand side in its numpy path
(``ReducedTerms.F = Sᵀf``; the compiled kernels of :mod:`mmdyn.fast` do not apply:
:func:`~.form.fast_form` returns None when a model has passive forces).  The spring's
potential energy ``½ k (q − q_rest)² − f_pre (q − q_rest)`` is part of
:meth:`~.reduced.ReducedDynamics.potential_energy`; the damper dissipates
``d q̇²``.  :mod:`.derivatives` includes the terms (``∂f/∂q = −k``, ``∂f/∂q̇ = −d``, diagonal).

Defaults (:func:`suspension_springs`): stiffness ``k = m g₀ / δ`` with ``m`` the mass
hanging from the joint (its subtree), ``g₀ = 9.81 m/s²`` and ``δ = 1 mm``: the spring would
deflect by 1 mm under the weight it carries (natural frequency √(g₀/δ) ≈ 99 rad/s ≈ 16 Hz
on that mass); damping: the URDF's ``<dynamics damping>`` when Pinocchio read it into
``model.damping`` (tiago_dual: 100 N·s/m), else damping ratio ζ = 0.7 on that mass,
``d = 2 ζ √(k m)``.

Scope: only joints that translate along the base's vertical (prismatic, axis ∥ z of the
base frame) can be kept passive: the wheel's centre then moves vertically only, so the
horizontal rolling and no-slip constraints of the wheel it carries are those of the locked
model (its contact point's horizontal velocity stays zero).  The planar base keeps its
height: a wheel's vertical motion is an internal oscillation against the chassis; **the
ground's vertical contact is not modelled** (the wheel may lift off or sink by the spring's
deflection; the vertical load on the wheels is not computed).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..exceptions import MmdynError

__all__ = ["SpringDamper", "PassiveForces", "suspension_springs", "G0", "STATIC_DEFLECTION", "DAMPING_RATIO"]

#: standard gravity for the default stiffness (m/s²)
G0 = 9.81
#: the default stiffness' static deflection under the carried weight (m)
STATIC_DEFLECTION = 1e-3
#: the default damping ratio when the URDF gives no ``<dynamics damping>``
DAMPING_RATIO = 0.7
#: Largest suspension stiffness (N/m) or damping (N·s/m) accepted (a steel spring of a few
#: tonnes is about 1e7 N/m; beyond 1e9 the simulation's steps cannot follow it).
MAX_SUSPENSION_COEFFICIENT = 1e9


@dataclass(frozen=True)
class SpringDamper:
    """One passive joint's spring–damper: ``f = −k (q − rest) − d q̇ + preload``."""

    joint: str  #: the joint's name
    q_index: int  #: its index in q
    v_index: int  #: its index in v (and its tangent coordinate)
    stiffness: float  #: k (N/m or N·m/rad)
    damping: float  #: d (N·s/m or N·m·s/rad)
    rest: float  #: q_rest (m or rad)
    preload: float  #: f_pre (N or N·m): the joint's gravity term at the neutral configuration
    how: str = ""  #: where k and d came from (for ``mmdyn info``)


class PassiveForces:
    """The generalized force ``f(q, v)`` (nv,) of a set of :class:`SpringDamper` joints.

    Args:
        nv: the tree's velocity dimension.
        elements: the spring–dampers (distinct joints).
        coulomb: per element, a Coulomb friction ``f`` (N or N·m) adding ``−f tanh(q̇/ε)``
            (joints' ``<dynamics friction>``, :mod:`mmdyn.actuation`); None: none.
        smoothing: ε (rad/s or m/s).
    """

    def __init__(
        self,
        nv: int,
        elements: Sequence[SpringDamper],
        *,
        coulomb: Sequence[float] | np.ndarray | None = None,
        smoothing: float = 1e-2,
    ) -> None:
        self.nv = int(nv)
        self.elements = tuple(elements)
        c = np.zeros(len(self.elements)) if coulomb is None else np.asarray(coulomb, dtype=float)
        #: Coulomb friction per element, or None when there is none (the springs' exact formula)
        self.coulomb = c if np.any(c) else None
        self.smoothing = float(smoothing)
        self.qi = np.array([e.q_index for e in self.elements], dtype=int)
        self.vi = np.array([e.v_index for e in self.elements], dtype=int)
        self.k = np.array([e.stiffness for e in self.elements], dtype=float)
        self.d = np.array([e.damping for e in self.elements], dtype=float)
        self.rest = np.array([e.rest for e in self.elements], dtype=float)
        self.preload = np.array([e.preload for e in self.elements], dtype=float)

    def __len__(self) -> int:
        return len(self.elements)

    def force(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``f(q, v)``: the passive joints' generalized force in tree coordinates, (nv,)."""
        out = np.zeros(self.nv)
        out[self.vi] = -self.k * (q[self.qi] - self.rest) - self.d * v[self.vi] + self.preload
        if self.coulomb is not None:
            out[self.vi] -= self.coulomb * np.tanh(v[self.vi] / self.smoothing)
        return out

    def damping(self, v: np.ndarray) -> np.ndarray:
        """``−∂f_i/∂q̇_i`` per element at ``v``: ``d`` (plus the smoothed Coulomb term's slope)."""
        if self.coulomb is None:
            return self.d
        t = np.tanh(v[self.vi] / self.smoothing)
        return self.d + self.coulomb * (1.0 - t * t) / self.smoothing

    def joined(self, other: PassiveForces | None) -> PassiveForces:
        """These elements and ``other``'s (distinct joints) as one :class:`PassiveForces`."""
        if other is None or not len(other):
            return self
        mine = self.coulomb if self.coulomb is not None else np.zeros(len(self))
        theirs = other.coulomb if other.coulomb is not None else np.zeros(len(other))
        return PassiveForces(
            self.nv,
            (*self.elements, *other.elements),
            coulomb=np.concatenate([mine, theirs]),
            smoothing=other.smoothing if other.coulomb is not None else self.smoothing,
        )

    def potential(self, q: np.ndarray) -> float:
        """``Σ ½ k (q − rest)² − f_pre (q − rest)`` (J): the springs' and preloads' potential."""
        dq = q[self.qi] - self.rest
        return float(np.sum(0.5 * self.k * dq * dq - self.preload * dq))

    def set_rest(self, q: np.ndarray) -> np.ndarray:
        """``q`` with every passive joint at its rest position (in place; returned)."""
        q[self.qi] = self.rest
        return q


def _check_parameter(value: float | Mapping[str, float] | None, joint: str, what: str) -> float | None:
    if isinstance(value, Mapping):
        value = value.get(joint)
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = float("nan")
    if not (np.isfinite(x) and 0 <= x <= MAX_SUSPENSION_COEFFICIENT):
        unit = "N/m" if what == "suspension_stiffness" else "N·s/m"
        raise MmdynError(
            f"{what}={value!r} for suspension joint {joint!r}: give a number in [0, "
            f"{MAX_SUSPENSION_COEFFICIENT:g}] ({unit}), one for all joints or {{joint: value}}"
        )
    return x


def _subtree_mass(model: pin.Model, j: int) -> float:
    return float(sum(model.inertias[k].mass for k in model.subtrees[j]))


def suspension_springs(
    model: pin.Model,
    rest: Mapping[str, float],
    *,
    stiffness: float | Mapping[str, float] | None = None,
    damping: float | Mapping[str, float] | None = None,
) -> PassiveForces:
    """Spring–dampers for the passive suspension joints ``rest`` names (``{joint: q_rest}``).

    Each must be a prismatic joint along the base's vertical (see the module docstring);
    ``stiffness``/``damping``: one value for all joints, ``{joint: value}``, or None for the
    documented defaults.  The preload is each joint's gravity term at the neutral
    configuration with every passive joint at rest.  Raises :class:`MmdynError` naming the
    joint for another joint kind or axis, and naming the parameter for a negative or
    non-finite stiffness or damping.
    """
    for what, value in (("suspension_stiffness", stiffness), ("suspension_damping", damping)):
        if isinstance(value, Mapping):
            unknown = [n for n in value if n not in rest]
            if unknown:
                raise MmdynError(f"{what}: {unknown} are not passive suspension joints; these are {list(rest)}")
    data = model.createData()
    q0 = pin.neutral(model)
    js = []
    for name, r in rest.items():
        if not model.existJointName(name):
            raise MmdynError(f"passive suspension joint {name!r} is not a joint of the model")
        j = model.getJointId(name)
        js.append((name, j, float(r)))
        q0[model.idx_qs[j]] = float(r)
    pin.forwardKinematics(model, data, q0)
    G = pin.computeGeneralizedGravity(model, data, q0)
    base_inv = data.oMi[1].inverse()
    elements = []
    for name, j, r in js:
        motion = np.asarray(data.joints[j].S).reshape(6, -1)
        axis = (base_inv * data.oMi[j]).rotation @ motion[:3, 0] if motion.shape[1] == 1 else np.zeros(3)
        if (
            model.nqs[j] != 1
            or model.nvs[j] != 1
            or np.linalg.norm(motion[3:, 0]) > 1e-12
            or abs(abs(axis[2]) - 1.0) > 1e-9
        ):
            raise MmdynError(
                f"suspension joint {name!r} ({model.joints[j].shortname()}) does not translate along the base's "
                f"vertical; suspension='passive' keeps only vertical prismatic suspension joints passive (the "
                f"wheel's rolling constraint is then unchanged). Lock it: suspension='lock' (or "
                f"lock_joints={{{name!r}: position}})"
            )
        iv, iq = int(model.idx_vs[j]), int(model.idx_qs[j])
        m = _subtree_mass(model, j)
        k = _check_parameter(stiffness, name, "suspension_stiffness")
        how_k = "given"
        if k is None:
            k = m * G0 / STATIC_DEFLECTION
            how_k = f"default m g₀/δ (m = {m:.4g} kg hanging from it, δ = {STATIC_DEFLECTION:g} m)"
        d = _check_parameter(damping, name, "suspension_damping")
        how_d = "given"
        if d is None:
            d = float(model.damping[iv])
            how_d = "from the URDF's <dynamics damping>"
            if not d > 0:
                d = 2.0 * DAMPING_RATIO * float(np.sqrt(k * m))
                how_d = f"default damping ratio ζ = {DAMPING_RATIO:g} on m = {m:.4g} kg"
        elements.append(
            SpringDamper(name, iq, iv, float(k), float(d), r, float(G[iv]), f"stiffness {how_k}; damping {how_d}")
        )
    return PassiveForces(model.nv, elements)
