r"""Excitation trajectories, and the log a simulated plant records along one.

:class:`Excitation`: every independent joint follows a finite Fourier series about its
range's centre, ``p_j(t) = c_j + Σ_k a_jk sin(k ω t) + b_jk (cos(k ω t) − 1)`` (ω = 2π/T,
periodic, at rest at ``t = 0`` in position ``c_j``), and each base velocity η_b a series
``Σ_k a_k sin(k ω t)``; the amplitudes are scaled so every joint stays within
``limits_fraction`` of its position range and of its velocity limit (and the base within
``base_speed``).  :func:`excitation` draws ``candidates`` such trajectories (seeded) and
keeps the one whose stacked base regressor ``W₁`` (:mod:`.base`) has the smallest
condition number (after scaling its columns to unit norm): the data then pin every base
parameter down about equally well.  The torque limits are checked on the nominal model
(:func:`check_torques`).

:func:`simulate_log` plays an excitation on a **plant** — the robot with its parameters
replaced by ``plant_pi`` (e.g. :func:`perturbed_parameters`) — by inverse dynamics (the
plant follows the trajectory exactly: ``τ = P⁺ (Sᵀ rnea_plant(q, Sη, Sη̇ + Ṡη) − Sᵀ f)``,
Pinocchio's RNEA on the plant's model) and records what a real robot's log holds:
encoder positions quantised to ``encoder_counts`` per revolution (or per metre), torques
with Gaussian noise of ``torque_noise`` (N·m) per actuator, in :mod:`.log`'s layout.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import IdentificationError
from ..inertial.parameters import inertia_from_parameters
from .log import MotionLog

__all__ = ["Excitation", "excitation", "perturbed_parameters", "simulate_log", "check_torques", "condition_number"]


@dataclass(frozen=True)
class Excitation:
    """A periodic excitation trajectory (see the module docstring)."""

    t_final: float  #: s (one period)
    joints: tuple[str, ...]  #: the independent joints it moves
    centre: np.ndarray  #: (J,) c_j
    a: np.ndarray  #: (J, K) sine amplitudes
    b: np.ndarray  #: (J, K) cosine amplitudes
    base: np.ndarray  #: (n_b, K) the base velocities' sine amplitudes
    base_index: tuple[int, ...]  #: η entries of the base
    joint_index: tuple[int, ...]  #: η entries of the joints

    def _basis(self, t: float) -> tuple[np.ndarray, ...]:
        K = self.a.shape[1]
        w = 2 * np.pi / self.t_final * np.arange(1, K + 1)
        s, c = np.sin(w * t), np.cos(w * t)
        return w, s, c

    def joint_state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The joints' positions, rates and accelerations at ``t``."""
        w, s, c = self._basis(t)
        p = self.centre + self.a @ s + self.b @ (c - 1.0)
        pd = self.a @ (w * c) - self.b @ (w * s)
        pdd = -self.a @ (w * w * s) - self.b @ (w * w * c)
        return p, pd, pdd

    def base_state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The base's reduced velocities and their rates at ``t``."""
        w, s, c = self._basis(t)
        return self.base @ s, self.base @ (w * c)

    def eta(self, n_eta: int, t: float) -> tuple[np.ndarray, np.ndarray]:
        """η and η̇ at ``t`` (the robot's ``n_eta``; entries the trajectory does not move stay 0)."""
        eta, ed = np.zeros(n_eta), np.zeros(n_eta)
        _, pd, pdd = self.joint_state(t)
        vb, ab = self.base_state(t)
        eta[list(self.joint_index)], ed[list(self.joint_index)] = pd, pdd
        eta[list(self.base_index)], ed[list(self.base_index)] = vb, ab
        return eta, ed


def _draw(
    robot: Any, rng: np.random.Generator, t_final: float, harmonics: int, fraction: float, base_speed: float
) -> Excitation:
    model = robot.model
    names = robot.eta_names
    joints = [n for n in robot.independent_joints if n in names and model.nvs[model.getJointId(n)] == 1]
    if robot.suspension is not None:
        joints = [n for n in joints if n not in {e.joint for e in robot.suspension.elements}]
    joint_index = tuple(names.index(n) for n in joints)
    base_index = tuple(k for k, n in enumerate(names) if k not in joint_index and n not in robot.independent_joints)
    w = 2 * np.pi / t_final * np.arange(1, harmonics + 1)
    J = len(joints)
    centre, half, vmax = np.zeros(J), np.zeros(J), np.zeros(J)
    for i, n in enumerate(joints):
        j = model.getJointId(n)
        iq, iv = model.idx_qs[j], model.idx_vs[j]
        lo, hi = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
        if model.nqs[j] == 2 or not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 2 * np.pi:
            lo, hi = -np.pi, np.pi
        centre[i], half[i] = 0.5 * (lo + hi), 0.5 * (hi - lo)
        vl = model.velocityLimit[iv]
        vmax[i] = vl if np.isfinite(vl) and vl > 0 else 2.0
    a = rng.standard_normal((J, harmonics)) / np.arange(1, harmonics + 1)
    b = rng.standard_normal((J, harmonics)) / np.arange(1, harmonics + 1)
    # scale: |p − c| ≤ Σ|a| + 2Σ|b| within fraction·half; |ṗ| ≤ Σ k ω (|a| + |b|) within fraction·vmax
    pos = np.abs(a).sum(axis=1) + 2 * np.abs(b).sum(axis=1)
    vel = (np.abs(a) + np.abs(b)) @ w
    scale = np.minimum(fraction * half / np.maximum(pos, 1e-12), fraction * vmax / np.maximum(vel, 1e-12))
    a, b = a * scale[:, None], b * scale[:, None]
    base = rng.standard_normal((len(base_index), harmonics)) / np.arange(1, harmonics + 1)
    base *= base_speed / np.maximum(np.abs(base).sum(axis=1, keepdims=True), 1e-12)
    return Excitation(float(t_final), tuple(joints), centre, a, b, base, base_index, joint_index)


def condition_number(W1: np.ndarray) -> float:
    """The condition number of ``W1`` with its columns scaled to unit norm (∞ if rank-deficient)."""
    norms = np.linalg.norm(W1, axis=0)
    if np.any(norms == 0):
        return float("inf")
    s = np.linalg.svd(W1 / norms, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


def excitation(
    robot: Any,
    *,
    t_final: float = 20.0,
    harmonics: int = 5,
    seed: int = 0,
    candidates: int = 12,
    limits_fraction: float = 0.8,
    base_speed: float = 0.5,
    n_eval: int = 60,
    **options: bool,
) -> tuple[Excitation, float]:
    """The best of ``candidates`` random excitations (smallest condition number of the base
    regressor stacked at ``n_eval`` instants), and that condition number."""
    from ..inertial.regressor import regressor_for
    from .base import base_parameters

    if not (t_final > 0 and np.isfinite(t_final)):
        raise IdentificationError(f"excitation: t_final={t_final!r}: give a duration > 0 s")
    if not (0 < limits_fraction <= 1):
        raise IdentificationError(f"excitation: limits_fraction={limits_fraction!r}: give a number in (0, 1]")
    reg = regressor_for(robot, **options)
    bp = base_parameters(reg)
    rng = np.random.default_rng(seed)
    best, best_cond = None, float("inf")
    times = np.linspace(0.0, t_final, n_eval, endpoint=False)
    for _ in range(max(1, int(candidates))):
        exc = _draw(robot, rng, t_final, harmonics, limits_fraction, base_speed)
        qs, etas, eds = trajectory_states(robot, exc, times)
        W, _ = reg.stack(qs, etas, eds)
        cond = condition_number(bp.reduce(W))
        if cond < best_cond:
            best, best_cond = exc, cond
    assert best is not None
    return best, best_cond


def trajectory_states(
    robot: Any,
    exc: Excitation,
    times: np.ndarray,
    *,
    substeps: int = 10,
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q, η, η̇)`` along ``exc`` at ``times`` (increasing, from 0): joints analytic, the base
    and the wheels integrated along ``v = S η`` (midpoint rule, ``substeps`` per interval)."""
    q = robot.configuration(*pose)
    idx = [
        (robot.model.idx_qs[robot.model.getJointId(n)], robot.model.nqs[robot.model.getJointId(n)] == 2)
        for n in exc.joints
    ]

    def put(q: np.ndarray, t: float) -> np.ndarray:
        p = exc.joint_state(t)[0]
        for (iq, cont), x in zip(idx, p):
            if cont:
                q[iq : iq + 2] = [np.cos(x), np.sin(x)]
            else:
                q[iq] = x
        return robot.close(q)

    n_eta = robot.n_eta
    t_prev = 0.0
    q = put(q, 0.0)
    qs, etas, eds = [], [], []
    for t in times:
        h = (t - t_prev) / substeps
        for m in range(substeps if t > t_prev else 0):
            t0 = t_prev + m * h
            eta0 = exc.eta(n_eta, t0)[0]
            qm = put(pin.integrate(robot.model, q, robot.S(q) @ eta0 * (h / 2)), t0 + h / 2)
            etam = exc.eta(n_eta, t0 + h / 2)[0]
            q = put(pin.integrate(robot.model, q, robot.S(qm) @ etam * h), t0 + h)
        t_prev = t
        eta, ed = exc.eta(n_eta, t)
        qs.append(q.copy())
        etas.append(eta)
        eds.append(ed)
    return np.array(qs), np.array(etas), np.array(eds)


def perturbed_parameters(robot: Any, rng: np.random.Generator, spread: float = 0.3, **options: bool) -> np.ndarray:
    """The regressor's nominal π with each body's mass, first moment and rotational inertia
    scaled together by one factor drawn uniformly in ``[1 − spread, 1 + spread]`` (the same
    mass distribution, heavier or lighter: physically consistent); optional parameters kept."""
    from ..inertial.regressor import regressor_for

    if not (0 <= spread < 1):
        raise IdentificationError(f"perturbed_parameters: spread={spread!r}: give a fraction in [0, 1)")
    reg = regressor_for(robot, **options)
    pi = reg.nominal
    nb = len(reg.layout.bodies)
    factors = rng.uniform(1 - spread, 1 + spread, nb)
    pi[: 10 * nb] *= np.repeat(factors, 10)
    return pi


def plant_model(robot: Any, pi: np.ndarray) -> pin.Model:
    """A copy of ``robot.model`` with the bodies' inertias from ``pi``'s inertial part."""
    model = pin.Model(robot.model)
    for k in range(model.njoints - 1):
        model.inertias[k + 1] = inertia_from_parameters(pi[10 * k : 10 * k + 10])
    return model


def plant_torques(robot: Any, model: pin.Model, q: np.ndarray, eta: np.ndarray, eta_dot: np.ndarray) -> np.ndarray:
    """The actuator torques that make the plant ``model`` move with ``(q, η, η̇)``."""
    data = model.createData()
    S = robot.S(q)
    v = S @ eta
    a = S @ eta_dot + robot.Sdot_eta(q, eta)
    h = S.T @ pin.rnea(model, data, q, v, a)
    if robot.dynamics.passive is not None:
        h = h - S.T @ robot.dynamics.passive.force(q, v)
    P = S.T @ robot.B
    tau, *_ = np.linalg.lstsq(P, h, rcond=None)
    if np.abs(P @ tau - h).max() > 1e-8 * max(1.0, np.abs(h).max()):
        raise IdentificationError(
            f"simulate_log: {robot.name}'s actuators cannot produce the excitation's motion (P τ = D̄η̇ + h has no "
            f"solution: undriven reduced velocities {list(robot.undriven)}); excite driven directions only"
        )
    return np.asarray(tau)


def check_torques(robot: Any, taus: np.ndarray) -> list[str]:
    """The actuators whose effort limit ``taus`` (K, nu) exceeds, with the peak (empty if none)."""
    peaks = np.abs(taus).max(axis=0)
    lim = np.asarray(robot.effort_limits, dtype=float)
    return [f"{n}: {p:.3g} > {lim[k]:.3g}" for k, (n, p) in enumerate(zip(robot.actuator_names, peaks)) if p > lim[k]]


def simulate_log(
    robot: Any,
    exc: Excitation,
    *,
    dt: float = 0.005,
    plant_pi: np.ndarray | None = None,
    encoder_counts: float = 2**16,
    torque_noise: float | np.ndarray = 0.0,
    rng: np.random.Generator | None = None,
    mocap: bool = False,
    t_final: float | None = None,
) -> MotionLog:
    """The log of ``exc`` run on a plant (see the module docstring).

    Args:
        dt: sampling period, s.
        plant_pi: the plant's parameters (the regressor's layout without options); None:
            the robot's own (``regressor_for(robot).nominal``).
        encoder_counts: counts per revolution (revolute) or per metre (prismatic); 0 or inf:
            no quantisation.
        torque_noise: the torque noise's standard deviation, N·m (one, or per actuator).
        rng: the noise's generator (default seed 0).
        mocap: also log the base pose (exact).
        t_final: the log's length (default: one period of ``exc``).
    """
    from ..inertial.regressor import regressor_for

    rng = rng if rng is not None else np.random.default_rng(0)
    pi = regressor_for(robot).nominal if plant_pi is None else np.asarray(plant_pi, dtype=float)
    model = plant_model(robot, pi)
    T = exc.t_final if t_final is None else float(t_final)
    times = np.arange(0.0, T + 0.5 * dt, dt)
    qs, etas, eds = trajectory_states(robot, exc, times)
    taus = np.array([plant_torques(robot, model, q, e, ed) for q, e, ed in zip(qs, etas, eds)])
    taus = taus + rng.standard_normal(taus.shape) * np.asarray(torque_noise, dtype=float)
    logged = [*robot.wheel_joints, *exc.joints]
    m = robot.model
    cols = []
    for n in logged:
        j = m.getJointId(n)
        iq = m.idx_qs[j]
        if m.nqs[j] == 2:
            ang = np.unwrap(np.arctan2(qs[:, iq + 1], qs[:, iq]))
            res = 2 * np.pi / encoder_counts if np.isfinite(encoder_counts) and encoder_counts > 0 else 0.0
        else:
            ang = qs[:, iq].copy()
            rotary = "Prismatic" not in m.joints[j].shortname()
            res = (
                (2 * np.pi if rotary else 1.0) / encoder_counts
                if np.isfinite(encoder_counts) and encoder_counts > 0
                else 0.0
            )
        cols.append(np.round(ang / res) * res if res > 0 else ang)
    pose = None
    if mocap:
        pose = np.column_stack([qs[:, 0], qs[:, 1], np.unwrap(np.arctan2(qs[:, 3], qs[:, 2]))])
    return MotionLog(times, tuple(logged), np.column_stack(cols), tuple(robot.actuator_names), taus, pose, "simulated")
