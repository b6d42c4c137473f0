r"""The reduced regressor: ``W(q, η, η̇) π = P τ`` for a wheeled mobile manipulator.

The tree's inverse dynamics is linear in the bodies' standard parameters,
``M v̇ + C v + G = Y(q, v, v̇) π`` (:func:`pinocchio.computeJointTorqueRegressor`).  Along
the admissible motions ``v = S η``, ``v̇ = S η̇ + Ṡ η``, the constraint forces (the
wheel–floor forces, the closed loops' and casters') do no work on ``S`` (d'Alembert:
``Sᵀ Aᵀ λ = 0``), so projecting onto ``S`` eliminates them:

.. math::

    W(q, \eta, \dot\eta)\,\pi = S^T Y(q, S\eta, S\dot\eta + \dot S\eta)\,\pi
      = \bar D\dot\eta + \bar C\eta + \bar G = P\tau,

and the parameters can be identified from joint encoders and motor torques alone, with no
wheel force sensor.  Optional columns (:class:`ReducedRegressor`'s options) join the model
terms mmdyn's reduced dynamics has besides the rigid bodies, each linear in its parameter:

* ``armature``: ``Sᵀ e_j a_j`` (``a = S η̇ + Ṡ η``; the reflected rotor inertia of
  ``model.armature``);
* ``friction``: viscous ``Sᵀ e_j q̇_j`` and Coulomb ``Sᵀ e_j tanh(q̇_j/ε)`` (ε =
  :data:`mmdyn.actuation.COULOMB_SMOOTHING`, mmdyn's smoothed sign) for every actuated
  joint and every joint with ``<dynamics damping friction>``;
* ``offsets``: ``P e_k``, a constant bias of actuator k's measured torque
  (``τ_measured = τ + offset``);
* ``springs``: a passive suspension joint's (``suspension="passive"``)
  ``Sᵀ e_i (q_i − q_rest)``, ``Sᵀ e_i q̇_i`` and ``−Sᵀ e_i`` for its stiffness, damping and
  preload.

A model term that has no column is **known**: :meth:`ReducedRegressor.known` (the model's
armature, friction and springs where their columns are off) so that
``W π + known = P τ`` for the loaded model's π (:attr:`ReducedRegressor.nominal`).

Where it does not hold: a **skid-steered** base (``base="skid"``) turns by slipping its
tyres sideways; the friction force that does this does work, which the ICR model's
projection does not see, so ``Pτ = Wπ`` is not the robot's equation:
:class:`ReducedRegressor` refuses it (:class:`~mmdyn.exceptions.IdentificationError`;
:attr:`mmdyn.bases.BaseKind.workless_constraints`).  Every other base kind (differential,
omni, mecanum, Swedish, planar, steered, swerve), passive casters and ``<mimic>``
couplings are constraints without work and are covered.  Wheel slip on a real robot (hard
acceleration, a wet floor) breaks the equation likewise: identify from runs that do not slip.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ..dynamics import check_configuration, check_vector
from ..dynamics.threads import PerThread
from ..exceptions import IdentificationError
from .parameters import INERTIAL_SYMBOLS, INERTIAL_UNITS, ParameterLayout, body_links

__all__ = ["ReducedRegressor", "regressor_for"]


def _unit(model: pin.Model, iv: int, rotary: str, linear: str) -> str:
    for j in range(1, model.njoints):
        if model.idx_vs[j] <= iv < model.idx_vs[j] + model.nvs[j]:
            return linear if "Prismatic" in model.joints[j].shortname() else rotary
    return rotary


class ReducedRegressor:
    """``W(q, η, η̇)`` with ``W π + known = P τ`` (see the module docstring).

    Args:
        robot: a :class:`~mmdyn.MobileManipulator` (not skid-steered).
        friction: add viscous and Coulomb friction columns per actuated joint (and per joint
            with ``<dynamics damping friction>`` in the loaded model).
        armature: add an armature column per actuated joint (and per joint with a nonzero
            ``model.armature``).
        offsets: add a torque offset column per actuator.
        springs: add stiffness, damping and preload columns per passive suspension joint.

    Thread-safe (Pinocchio's ``Data`` is per thread).
    """

    def __init__(
        self,
        robot: Any,
        *,
        friction: bool = False,
        armature: bool = False,
        offsets: bool = False,
        springs: bool = False,
    ) -> None:
        if not getattr(robot.base_type, "workless_constraints", True):
            raise IdentificationError(
                f"reduced regressor: {robot.name}'s {robot.base_kind} base turns by slipping its tyres sideways; the "
                f"friction forces that make it turn do work, which the reduced model's projection P τ = Sᵀ Y π "
                f"leaves out, so its inertial parameters cannot be identified from joint torques this way. Identify "
                f"the arm with the base at rest (lock_joints or a planar base, base='planar', driven by measured base "
                f"forces), or a model with a tyre slip law"
            )
        self.robot = robot
        self.model: pin.Model = robot.model
        self.reduction = robot.reduction
        self.B = np.asarray(robot.B, dtype=float)
        self.options = dict(
            friction=bool(friction), armature=bool(armature), offsets=bool(offsets), springs=bool(springs)
        )
        self._data = PerThread(self.model.createData)
        model = self.model
        passive = robot.dynamics.passive
        suspension = robot.suspension
        spring_vi = [int(e.v_index) for e in suspension.elements] if suspension is not None else []
        frictional = robot.joint_friction
        fric_d = {int(e.v_index): float(e.damping) for e in frictional.elements} if frictional is not None else {}
        fric_c: dict[int, float] = {}
        if frictional is not None and frictional.coulomb is not None:
            fric_c = {int(e.v_index): float(c) for e, c in zip(frictional.elements, frictional.coulomb)}
        actuated = [int(i) for i in np.flatnonzero(np.any(self.B != 0.0, axis=1)) if i >= 3]  # not the planar root
        arm = np.asarray(model.armature, dtype=float)
        self.armature_v = sorted(set(actuated) | {int(i) for i in np.flatnonzero(arm)}) if armature else []
        self.friction_v = sorted(set(actuated) | set(fric_d)) if friction else []
        self.spring_v = spring_vi if springs else []
        self.spring_q = [int(e.q_index) for e in suspension.elements] if (springs and suspension is not None) else []
        self.spring_rest = (
            np.array([e.rest for e in suspension.elements]) if (springs and suspension is not None) else np.zeros(0)
        )
        self._smoothing = frictional.smoothing if frictional is not None else _default_smoothing()
        # the model terms without a column: armature and passive forces, on the tree's DOFs
        self._known_arm = arm.copy()
        self._known_arm[self.armature_v] = 0.0
        covered = set(self.friction_v) | set(self.spring_v)
        self._passive = passive
        self._passive_mask = np.ones(model.nv)
        self._passive_mask[sorted(covered)] = 0.0
        self._has_known = bool(np.any(self._known_arm)) or (
            passive is not None and bool(np.any(self._passive_mask[passive.vi]))
        )
        self.layout = self._layout(arm, fric_d, fric_c)

    # ------------------------------------------------------------------ layout
    def _dof_name(self, iv: int) -> str:
        model = self.model
        for j in range(1, model.njoints):
            if model.idx_vs[j] <= iv < model.idx_vs[j] + model.nvs[j]:
                return str(model.names[j]) if model.nvs[j] == 1 else f"{model.names[j]}[{iv - model.idx_vs[j]}]"
        return f"v[{iv}]"

    def _layout(self, arm: np.ndarray, fric_d: dict[int, float], fric_c: dict[int, float]) -> ParameterLayout:
        model = self.model
        links = body_links(model)
        names: list[str] = []
        units: list[str] = []
        kinds: list[str] = []
        nominal: list[float] = []
        for link, inertia in zip(links, model.inertias[1:]):
            names += [f"{s}_{link}" for s in INERTIAL_SYMBOLS]
            units += list(INERTIAL_UNITS)
            kinds += ["inertial"] * 10
            nominal += list(np.asarray(inertia.toDynamicParameters(), dtype=float))
        for iv in self.armature_v:
            names.append(f"armature_{self._dof_name(iv)}")
            units.append(_unit(model, iv, "kg·m²", "kg"))
            kinds.append("armature")
            nominal.append(float(arm[iv]))
        for iv in self.friction_v:
            names += [f"viscous_{self._dof_name(iv)}", f"coulomb_{self._dof_name(iv)}"]
            units += [_unit(model, iv, "N·m·s/rad", "N·s/m"), _unit(model, iv, "N·m", "N")]
            kinds += ["viscous", "coulomb"]
            nominal += [fric_d.get(iv, 0.0), fric_c.get(iv, 0.0)]
        if self.options["offsets"]:
            for name, lim_unit in zip(self.robot.actuator_names, self._actuator_units()):
                names.append(f"offset_{name}")
                units.append(lim_unit)
                kinds.append("offset")
                nominal.append(0.0)
        if self.spring_v:
            for e in self.robot.suspension.elements:
                names += [f"stiffness_{e.joint}", f"damping_{e.joint}", f"preload_{e.joint}"]
                units += ["N/m", "N·s/m", "N"]
                kinds += ["stiffness", "damping", "preload"]
                nominal += [float(e.stiffness), float(e.damping), float(e.preload)]
        return ParameterLayout(tuple(names), tuple(units), tuple(kinds), np.array(nominal), links)

    def _actuator_units(self) -> list[str]:
        out = []
        for k in range(self.B.shape[1]):
            rows = np.flatnonzero(self.B[:, k])
            out.append(_unit(self.model, int(rows[0]), "N·m", "N") if rows.size and rows[0] >= 3 else "N·m")
        return out

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters' names, in column order (:class:`~.parameters.ParameterLayout`)."""
        return self.layout.names

    @property
    def nominal(self) -> np.ndarray:
        """The loaded model's parameter vector π (a copy)."""
        return self.layout.nominal.copy()

    @property
    def n(self) -> int:
        """Number of columns."""
        return self.layout.n

    # ------------------------------------------------------------------ evaluation
    def _kinematics(
        self, q: ArrayLike, eta: ArrayLike, eta_dot: ArrayLike
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        q = check_configuration(self.model, q)
        n = self.reduction.n_eta
        eta = check_vector(eta, n, "eta", hint=f"reduced velocities {list(self.reduction.names)}")
        eta_dot = check_vector(eta_dot, n, "eta_dot", hint=f"reduced accelerations of {list(self.reduction.names)}")
        S = self.reduction.S(q)
        v = S @ eta
        a = S @ eta_dot + self.reduction.Sdot_eta(q, eta)
        return q, S, v, a

    def __call__(self, q: ArrayLike, eta: ArrayLike, eta_dot: ArrayLike) -> np.ndarray:
        """W at ``(q, η, η̇)``: shape ``(n_eta, n)``."""
        q, S, v, a = self._kinematics(q, eta, eta_dot)
        return self._W(q, S, v, a)

    def _W(self, q: np.ndarray, S: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        Y = pin.computeJointTorqueRegressor(self.model, self._data.value, q, v, a)
        cols = [S.T @ Y]
        if self.armature_v:
            cols.append(S[self.armature_v].T * a[self.armature_v])
        if self.friction_v:
            St = S[self.friction_v].T
            qd = v[self.friction_v]
            fr = np.empty((S.shape[1], 2 * len(self.friction_v)))
            fr[:, 0::2] = St * qd
            fr[:, 1::2] = St * np.tanh(qd / self._smoothing)
            cols.append(fr)
        if self.options["offsets"]:
            cols.append(S.T @ self.B)
        if self.spring_v:
            St = S[self.spring_v].T
            sp = np.empty((S.shape[1], 3 * len(self.spring_v)))
            sp[:, 0::3] = St * (q[self.spring_q] - self.spring_rest)
            sp[:, 1::3] = St * v[self.spring_v]
            sp[:, 2::3] = -St
            cols.append(sp)
        return np.hstack(cols) if len(cols) > 1 else cols[0]

    def known(self, q: ArrayLike, eta: ArrayLike, eta_dot: ArrayLike) -> np.ndarray:
        """The model terms without a column at ``(q, η, η̇)``, (n_eta,): ``Sᵀ(armature ⊙ a − f)``
        for the armature and passive forces f whose columns are off (zero when none)."""
        q, S, v, a = self._kinematics(q, eta, eta_dot)
        return self._known(q, S, v, a)

    def _known(self, q: np.ndarray, S: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        if not self._has_known:
            return np.zeros(S.shape[1])
        g = self._known_arm * a
        if self._passive is not None:
            g = g - self._passive_mask * self._passive.force(q, v)
        return S.T @ g

    def evaluate(
        self, q: ArrayLike, eta: ArrayLike, eta_dot: ArrayLike, tau: ArrayLike | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(W, y)`` at one sample: ``y = P τ − known`` (the regression's left side; ``−known``
        when ``tau`` is None), so that ``W π = y`` for the true π."""
        q, S, v, a = self._kinematics(q, eta, eta_dot)
        W = self._W(q, S, v, a)
        y = -self._known(q, S, v, a)
        if tau is not None:
            y = y + S.T @ (self.B @ check_vector(tau, self.B.shape[1], "tau"))
        return W, y

    def stack(
        self, qs: ArrayLike, etas: ArrayLike, eta_dots: ArrayLike, taus: ArrayLike | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The stacked ``(W, y)`` of many samples (rows sample after sample, η order within)."""
        qs, etas, eds = np.asarray(qs, dtype=float), np.asarray(etas, dtype=float), np.asarray(eta_dots, dtype=float)
        Ws, ys = [], []
        for k in range(qs.shape[0]):
            W, y = self.evaluate(qs[k], etas[k], eds[k], None if taus is None else np.asarray(taus)[k])
            Ws.append(W)
            ys.append(y)
        return np.vstack(Ws), np.concatenate(ys)


def _default_smoothing() -> float:
    from ..actuation import COULOMB_SMOOTHING

    return COULOMB_SMOOTHING


def regressor_for(robot: Any, **options: bool) -> ReducedRegressor:
    """The robot's :class:`ReducedRegressor` with these options, built once and kept on it."""
    key = tuple(sorted((k, bool(v)) for k, v in options.items()))
    cache = robot.__dict__.setdefault("_regressors", {})
    reg = cache.get(key)
    if reg is None:
        reg = cache[key] = ReducedRegressor(robot, **options)
    return reg
