r"""The controller interface, and the computed-torque step both papers' laws end with.

A controller is a callable ``controller(t, q, eta) -> tau``: time (s), the measured
Pinocchio configuration ``q`` and reduced velocity ``η`` (the robot's coordinates, see
:mod:`mmdyn.conventions`), and it returns actuator torques ``τ`` (N·m, in
``robot.actuator_names`` order).  :class:`Controller` adds:

* ``command(t, q, eta)``: the unsaturated torque (what the law asks for);
* ``control(t, q, eta) -> (tau_applied, tau_commanded)``; ``__call__`` returns the first;
* optional saturation ``limits`` (N·m per actuator; ``robot.effort_limits``): the applied
  torque is ``clip(τ_cmd, -limits, limits)``;
* ``errors(t, q, eta)``: the law's tracking errors, as a dict of named arrays;
* ``acceleration(t, q, eta)``: the reduced acceleration the law asks for, and
  ``reference_acceleration``: the same from the law's plain numpy reference (:mod:`.laws`),
  the readable twin of the compiled ``law_kernel`` (tested equal ≤ 1e-12).

The dynamics a controller uses come from its **model**: any object with
``reduced(q, eta, coriolis_matrix=False)`` returning ``.D`` (D̄), ``.h`` (C̄η + Ḡ) and ``.P``
(P = SᵀB), in the robot's η coordinates — the robot itself, a perturbed robot
(``mmdyn.load("diff", params={...})``) or a paper's printed model
(``mmdyn.papers.paper_model(robot)``).  Both papers' laws are computed torque: with a
desired reduced acceleration ``a``,

.. math:: \tau = P^{-1}\,(\bar D\, a + \bar C\eta + \bar G),

which makes the closed loop ``η̇ = a`` exactly when the model is the plant
(:func:`computed_torque`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import DimensionError, GainError, MmdynError, UnsupportedOperationError
from ..fast import compiled_of

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..trajectories.sample import ReferenceSample

__all__ = ["Model", "Controller", "computed_torque", "check_gains", "coordinate_indices"]


class Model(Protocol):
    """What a controller needs from a dynamic model (see the module docstring)."""

    def reduced(self, q: np.ndarray, eta: np.ndarray, *, coriolis_matrix: bool = False) -> Any:
        """D̄ (``.D``), C̄η + Ḡ (``.h``) and P (``.P``) at ``(q, η)``."""
        ...


def computed_torque(model: Model, q: np.ndarray, eta: np.ndarray, a: np.ndarray) -> np.ndarray:
    """τ with P τ = D̄ a + C̄η + Ḡ (least squares / minimum norm if P is not square).

    Raises :class:`MmdynError` if P cannot realise every reduced acceleration (rank < n_η:
    an under-actuated robot, for which computed torque is undefined).  η entries whose rows of P are zero (passive
    joints kept as reduced coordinates) are left to the dynamics
    (:func:`~.underactuated.collocated_torque`): their entries of ``a`` are ignored.
    """
    fast = compiled_of(model)
    if fast is not None and fast.square:  # the robot itself: compiled, memoised
        tau = fast.computed_torque(q, eta, np.asarray(a, dtype=float))
        if tau is not None:  # (always, for a square P)
            return tau
    red = model.reduced(q, eta, coriolis_matrix=False)
    rhs = red.D @ a + red.h
    P = np.asarray(red.P, dtype=float)
    if P.shape[0] == P.shape[1]:
        try:
            return np.linalg.solve(P, rhs)
        except np.linalg.LinAlgError:
            pass
    from .underactuated import collocated_torque, unactuated_rows

    unact = unactuated_rows(P)  # passive joints kept as η entries: prescribe the actuated ones only
    if unact.any() and not unact.all():
        return collocated_torque(red, a, unact)
    tau, _, rank, _ = np.linalg.lstsq(P, rhs, rcond=None)
    if rank < P.shape[0]:
        raise MmdynError(
            f"computed torque needs P = SᵀB of full row rank {P.shape[0]} (every reduced velocity "
            f"actuated); this model's P {P.shape} has rank {rank}: the robot is under-actuated"
        )
    return tau


def check_gains(values: ArrayLike, n: int | None, what: str) -> np.ndarray:
    """Gains as a float array; every entry must be finite and > 0 (:class:`GainError`)."""
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if n is not None:
        if arr.size == 1:
            arr = np.full(n, float(arr[0]))
        if arr.shape != (n,):
            raise GainError(f"{what}: need {n} gains (or one for all), got shape {arr.shape}")
    bad = ~(np.isfinite(arr) & (arr > 0))
    if np.any(bad):
        idx = np.flatnonzero(bad).tolist()
        raise GainError(
            f"{what}: every gain must be finite and > 0 (the stability analysis needs k > 0); "
            f"entries {idx} are {arr[idx].tolist()}"
        )
    return arr


def coordinate_indices(robot: MobileManipulator) -> np.ndarray:
    """Indices, in tree coordinates x (:class:`~mmdyn.simulation.TreeCoordinates`), of the
    minimal coordinates ``[x, y, θ, independent joints]`` (``robot.coordinates`` order)."""
    model = robot.model
    return np.array([0, 1, 2] + [int(model.idx_vs[model.getJointId(n)]) for n in robot.independent_joints])


class Controller(ABC):
    """Base class: saturation, ``control``/``__call__``; subclasses implement ``command``.

    Args:
        robot: the robot whose q and η the controller reads (kinematics, coordinates).
        model: the controller's dynamic model (default: ``robot``).
        limits: saturation levels (N·m), one per actuator or one for all; None: no saturation.
    """

    #: the law's reference: ``reference(t) -> ReferenceSample`` (None: a law without one)
    reference: Any = None
    _table: tuple[ReferenceSample, np.ndarray]  # set by prepare()
    _rows: dict[float, int] | None

    def __init__(
        self, robot: MobileManipulator, *, model: Model | None = None, limits: Sequence[float] | float | None = None
    ) -> None:
        from ..actuation import require_actuated

        require_actuated(robot, type(self).__name__)  # undriven η: refused unless allow_underactuated
        self.robot = robot
        self.model = robot if model is None else model
        self.nu = robot.nu
        if limits is None:
            self.limits = None
        else:
            lim = np.atleast_1d(np.asarray(limits, dtype=float))
            if lim.size == 1:
                lim = np.full(self.nu, float(lim[0]))
            if lim.shape != (self.nu,):
                raise DimensionError(f"limits: need {self.nu} values ({list(robot.actuator_names)}), got {lim.shape}")
            if np.any(~(lim > 0)):
                raise GainError(f"torque limits must be > 0 (N·m), got {lim.tolist()}")
            self.limits = lim

    @abstractmethod
    def command(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The unsaturated torque τ_cmd (N·m)."""

    def prepare(self, times: np.ndarray) -> None:
        """Evaluate the reference once on a simulation's time grid (s), vectorised.

        The runner calls this before a fixed-step run; :meth:`ref` then returns the sample
        of a grid time from the table, and evaluates any other time directly.  An
        unreachable or undefined reference fails here, before the run, with its worst time.
        """
        reference = getattr(self, "reference", None)
        if reference is None:
            return
        times = np.asarray(times, dtype=float)
        table = reference(times)
        self._table = (table, times)
        self._rows = None  # grid time -> row, built on the first lookup (the compiled loop needs none)

    def ref_index(self, t: float) -> int | None:
        """The row of ``t`` in the table of :meth:`prepare`, or None."""
        table = getattr(self, "_table", None)
        if table is None:
            return None
        if self._rows is None:
            self._rows = dict(zip(table[1].tolist(), range(table[1].shape[0])))
        return self._rows.get(float(t))

    def ref_fields(self, t: float, names: Sequence[str]) -> tuple[np.ndarray, ...]:
        """The fields ``names`` of the reference sample at ``t`` (table rows when prepared)."""
        k = self.ref_index(t)
        if k is None:
            sample = self.reference(t)
            return tuple(getattr(sample, n) for n in names)
        table = self._table[0]
        return tuple(getattr(table, n)[k] for n in names)

    @property
    def coordinate_layout(self) -> tuple[np.ndarray, np.ndarray]:
        """(q index of each minimal coordinate, 1 for the continuous ones), for compiled laws."""
        idx, cont = self.robot._coord_idx
        mask = np.zeros(len(idx), dtype=np.int64)
        mask[cont] = 1
        return idx, mask

    #: A compiled law ``law(q, eta, r0, r1, r2, pf, pi, out)`` writing the reduced acceleration
    #: the law asks for, with ``r0..r2`` the reference fields ``law_fields`` at the time and
    #: ``(pf, pi) = self.law_params`` (float and int parameters).  None: no compiled law.
    law_kernel: Any = None
    law_fields: tuple[str, ...] = ()
    law_params: tuple[np.ndarray, np.ndarray]

    def acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The reduced acceleration ``a`` the law asks for (robot's η coordinates): here the
        compiled ``law_kernel`` on ``law_params``; a subclass may run its plain reference instead."""
        if self.law_kernel is None:
            raise UnsupportedOperationError(f"{type(self).__name__} has no compiled acceleration law")
        r0, r1, r2 = self.ref_fields(t, self.law_fields)
        out = np.empty(self.robot.n_eta)
        pf, pi = self.law_params
        self.law_kernel(np.asarray(q, dtype=float), np.asarray(eta, dtype=float), r0, r1, r2, pf, pi, out)
        return out

    def reference_acceleration(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The reduced acceleration ``a`` from the law's plain numpy reference (:mod:`.laws`):
        what a reader reads; the compiled ``law_kernel`` is its twin (``tests/test_references.py``)."""
        raise UnsupportedOperationError(f"{type(self).__name__} has no plain reference law")

    def compiled(self) -> tuple | None:
        """``(law, reference tables, pf, pi, lo, hi, model)`` for the compiled closed loop, or None.

        Available when the law is compiled and :meth:`prepare` has tabulated the reference;
        ``model`` is the controller's model.  Whether the loop then runs compiled (the law known
        to it, the model compiled with an input map of full row rank — square, or wide through
        P₀⁺ — and fitting the plant) is decided by :func:`mmdyn.fast.closed_loop`.
        ``lo``/``hi``: saturation bounds (±inf without limits).
        """
        table = getattr(self, "_table", None)
        if self.law_kernel is None or table is None:
            return None
        lim = np.full(self.nu, np.inf) if self.limits is None else self.limits
        tables = tuple(np.ascontiguousarray(getattr(table[0], f)) for f in self.law_fields)
        return (self.law_kernel, tables, *self.law_params, -lim, lim, self.model)

    def ref(self, t: float) -> ReferenceSample:
        """The reference sample at ``t`` (from the table of :meth:`prepare` when it has ``t``)."""
        k = self.ref_index(t)
        if k is not None:
            return self._table[0].row(k)
        return self.reference(t)

    def errors(self, t: float, q: np.ndarray, eta: np.ndarray) -> dict[str, np.ndarray]:
        """Named tracking errors at (t, q, η) (empty by default)."""
        return {}

    def saturate(self, tau: np.ndarray) -> np.ndarray:
        """τ clipped to ``±limits`` (τ itself without limits)."""
        return tau if self.limits is None else np.clip(tau, -self.limits, self.limits)

    def control(self, t: float, q: np.ndarray, eta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(applied τ, commanded τ)."""
        cmd = self.command(t, q, eta)
        if not isinstance(cmd, np.ndarray) or cmd.dtype != np.float64:
            cmd = np.asarray(cmd, dtype=float)
        return (cmd if self.limits is None else np.clip(cmd, -self.limits, self.limits)), cmd

    def __call__(self, t: float, q: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """The applied (saturated) torque τ (N·m)."""
        return self.control(t, q, eta)[0]
