r"""Planar base paths with exact derivatives, and the heading a differential base needs.

A :class:`PlanarPath` gives ``p(t) = (x_d, y_d)`` (world frame, m) and its first three
time derivatives.  A (2,0) differential base can only move along its heading, so the
reference heading, speed and yaw rate follow from the path (diff paper, eqs. (2), (4),
(32)):

.. math::

    \theta_d = \operatorname{atan2}(\dot y_d, \dot x_d), \qquad
    v_d = \sqrt{\dot x_d^2 + \dot y_d^2}, \qquad
    \dot\theta_d = \frac{\dot x_d \ddot y_d - \ddot x_d \dot y_d}{v_d^2},

    \dot v_d = \frac{\dot x_d \ddot x_d + \dot y_d \ddot y_d}{v_d}, \qquad
    \ddot\theta_d = \frac{\dot x_d \dddot y_d - \dddot x_d \dot y_d}{v_d^2}
      - 2\,\dot\theta_d\,\frac{\dot v_d}{v_d}.

The paper prints the heading rate (32) as ``(ẋ_d ẏ_d - ẍ_d ẏ_d)/v_d²``, which is not the
derivative of atan2(ẏ_d, ẋ_d) (a misprint: on a straight line at constant speed it gives
ẋ_d ẏ_d / v_d² = ½ sin 2θ_d instead of 0); mmdyn uses the true derivative above, tested
against finite differences of atan2.
All of it is undefined where the path stops (v_d = 0): :func:`heading` refuses with
:class:`~mmdyn.exceptions.UndefinedHeadingError`, naming the time and the speed.  On an
increasing grid of times (a simulation's, a plot's) it also looks *between* the samples
(:func:`grid_speed_minimum`): a path whose speed passes through zero between two grid
times would flip θ_d by π from one sample to the next with no sample near v_d = 0; that
is refused the same way, at the time where the speed vanishes.  A heading that turns by
more than π/2 between two samples at a speed above ``v_min`` gives a
:class:`~mmdyn.description.MmdynWarning` (the law is defined, but the grid cannot follow it).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..description.robots import warn_user
from ..exceptions import TrajectoryError, UndefinedHeadingError
from .harmonic import Harmonic

__all__ = [
    "PlanarPath",
    "HarmonicPath",
    "Lemniscate",
    "circle",
    "lissajous",
    "Heading",
    "heading",
    "grid_speed_minimum",
]


class PlanarPath(ABC):
    """A base path p(t) = (x_d, y_d) in the world frame (m), t in s."""

    @abstractmethod
    def derivatives(self, t: ArrayLike, order: int = 3) -> list[np.ndarray]:
        """``[p, ṗ, p̈, p⃛][:order+1]``, each of shape ``t.shape + (2,)`` (m/sᵏ)."""

    def __call__(self, t: ArrayLike) -> np.ndarray:
        return self.derivatives(t, 0)[0]


class HarmonicPath(PlanarPath):
    """x_d(t), y_d(t) as :class:`~.harmonic.Harmonic` signals (circle, Lissajous)."""

    def __init__(self, x: Harmonic, y: Harmonic, name: str = "path") -> None:
        self.x, self.y, self.name = x, y, name

    def derivatives(self, t: ArrayLike, order: int = 3) -> list[np.ndarray]:
        """``[p, ṗ, p̈, p⃛][:order+1]`` (see :meth:`PlanarPath.derivatives`)."""
        t = np.asarray(t, dtype=float)
        return [np.stack([self.x(t, k), self.y(t, k)], axis=-1) for k in range(order + 1)]


def circle(center: tuple[float, float] = (2.0, 3.0), radius: float = 1.5, omega: float = 1.0) -> HarmonicPath:
    """Diff paper (33): x_d = x_c + r cos(ωt), y_d = y_c + r sin(ωt) (ω = 1 rad/s in the paper)."""
    if not (math.isfinite(radius) and radius > 0) or not (math.isfinite(omega) and omega != 0):
        raise TrajectoryError(
            f"circle: the radius must be a finite number > 0 (m) and omega a finite, non-zero "
            f"rate (rad/s), got radius = {radius!r}, omega = {omega!r}"
        )
    xc, yc = _center("circle", center)
    return HarmonicPath(Harmonic.cos(radius, omega, offset=xc), Harmonic.sin(radius, omega, offset=yc), "circle")


def lissajous(
    center: tuple[float, float] = (2.0, 3.0),
    ax: float = 2.0,
    ay: float = 1.0,
    wx: float = 2.0,
    wy: float = 3.0,
    delta: float = 0.0,
) -> HarmonicPath:
    """Diff paper (35): x_d = x_c + A_x sin(ω_x t), y_d = y_c + A_y sin(ω_y t + δ)."""
    vals = {"ax": ax, "ay": ay, "wx": wx, "wy": wy, "delta": delta}
    bad = {k: v for k, v in vals.items() if not math.isfinite(float(v))}
    if bad:
        raise TrajectoryError(f"lissajous: parameters must be finite, got {bad}")
    if (ax == 0 or wx == 0) and (ay == 0 or wy == 0):
        raise TrajectoryError(
            f"lissajous: the path does not move (ax·wx = {ax * wx:g}, ay·wy = {ay * wy:g}); "
            f"give a non-zero amplitude and frequency on at least one axis"
        )
    xc, yc = _center("lissajous", center)
    return HarmonicPath(Harmonic.sin(ax, wx, offset=xc), Harmonic.sin(ay, wy, delta, offset=yc), "lissajous")


@dataclass(frozen=True)
class Lemniscate(PlanarPath):
    r"""Lemniscate of Bernoulli, diff paper (34), with s = ωt (ω = 1 rad/s in the paper):

    x_d = x_c + a sin s / (1 + cos² s),   y_d = y_c + a sin s cos s / (1 + cos² s).

    Derivatives of the quotients N/Δ by Leibniz' rule on N = f Δ, with
    Δ = 1 + cos² s = 3/2 + cos(2s)/2.
    """

    center: tuple[float, float] = (2.0, 3.0)
    a: float = 2.0
    omega: float = 1.0
    name: str = "lemniscate"

    def __post_init__(self) -> None:
        _center("Lemniscate", self.center)
        if not (math.isfinite(self.a) and self.a > 0) or not (math.isfinite(self.omega) and self.omega != 0):
            raise TrajectoryError(
                f"Lemniscate: the size a must be a finite number > 0 (m) and omega a finite, "
                f"non-zero rate (rad/s), got a = {self.a!r}, omega = {self.omega!r}"
            )

    def derivatives(self, t: ArrayLike, order: int = 3) -> list[np.ndarray]:
        """``[p, ṗ, p̈, p⃛][:order+1]`` (see :meth:`PlanarPath.derivatives`)."""
        if order > 3:
            raise TrajectoryError(f"Lemniscate gives derivatives up to order 3, got order={order}; pass order <= 3")
        s = self.omega * np.asarray(t, dtype=float)
        a = self.a
        den = [1.5 + 0.5 * np.cos(2 * s), -np.sin(2 * s), -2 * np.cos(2 * s), 4 * np.sin(2 * s)]
        num_x = [a * np.sin(s), a * np.cos(s), -a * np.sin(s), -a * np.cos(s)]
        num_y = [0.5 * a * np.sin(2 * s), a * np.cos(2 * s), -2 * a * np.sin(2 * s), -4 * a * np.cos(2 * s)]
        out = []
        for num, c in ((num_x, self.center[0]), (num_y, self.center[1])):
            f = [num[0] / den[0]]
            f.append((num[1] - f[0] * den[1]) / den[0])
            f.append((num[2] - 2 * f[1] * den[1] - f[0] * den[2]) / den[0])
            f.append((num[3] - 3 * f[2] * den[1] - 3 * f[1] * den[2] - f[0] * den[3]) / den[0])
            f = [f[k] * self.omega**k for k in range(4)]
            f[0] = f[0] + c
            out.append(f)
        return [np.stack([out[0][k], out[1][k]], axis=-1) for k in range(order + 1)]


def _center(what: str, center: tuple[float, float]) -> tuple[float, float]:
    try:
        xc, yc = (float(c) for c in center)
    except (TypeError, ValueError):
        raise TrajectoryError(f"{what}: center must be two numbers (x, y) in m, got {center!r}") from None
    if not (math.isfinite(xc) and math.isfinite(yc)):
        raise TrajectoryError(f"{what}: center must be finite, got {center!r}")
    return xc, yc


@dataclass(frozen=True)
class Heading:
    """θ_d (rad, wrapped to (-π, π]), θ̇_d (rad/s), θ̈_d (rad/s²), v_d (m/s), v̇_d (m/s²)."""

    theta: np.ndarray
    theta_dot: np.ndarray
    theta_ddot: np.ndarray
    v: np.ndarray
    v_dot: np.ndarray


def heading(path: PlanarPath, t: ArrayLike, *, v_min: float = 1e-6) -> Heading:
    """The heading, speed and yaw rate a differential base needs to follow ``path``.

    Raises :class:`UndefinedHeadingError` if the path's speed falls below ``v_min`` (m/s)
    at some time in ``t`` (θ_d and θ̇_d are undefined where v_d = 0).
    """
    t = np.asarray(t, dtype=float)
    if not (math.isfinite(v_min) and v_min > 0):
        raise TrajectoryError(f"v_min must be a finite speed > 0 (m/s), got {v_min!r}")
    _, d1, d2, d3 = path.derivatives(t, 3)
    xd, yd = d1[..., 0], d1[..., 1]
    xdd, ydd = d2[..., 0], d2[..., 1]
    xddd, yddd = d3[..., 0], d3[..., 1]
    v = np.hypot(xd, yd)
    if not np.isfinite(v).all():
        k = int(np.flatnonzero(~np.isfinite(np.ravel(v)))[0])
        tk = float(np.ravel(np.broadcast_to(t, v.shape))[k])
        raise TrajectoryError(
            f"the base reference's velocity is not finite at t = {tk:.6g} s (v_d = {float(np.ravel(v)[k])}); "
            f"check the time (it must be finite) and the path's parameters"
        )
    if np.any(v < v_min):
        flat = np.ravel(v)
        k = int(np.argmin(flat))
        tk = float(np.ravel(np.broadcast_to(t, v.shape))[k])
        raise UndefinedHeadingError(
            f"the base reference stops at t = {tk:.6g} s: its speed v_d = {flat[k]:.3g} m/s is below "
            f"{v_min:g} m/s (by {v_min - flat[k]:.3g} m/s), so the heading θ_d = atan2(ẏ_d, ẋ_d) and its "
            f"rate θ̇_d = (ẋ_d ÿ_d - ẍ_d ẏ_d)/v_d² are undefined there; a differential base needs a path "
            f"with v_d > 0 at all times (reparametrise it, or shift its time window)",
            t=tk,
            speed=float(flat[k]),
        )
    theta = np.arctan2(yd, xd)
    if t.ndim == 1 and t.shape[0] >= 2:
        _check_between_samples(path, t, v, d2, d3, theta, v_min)
    v2 = v * v
    cross = xd * ydd - xdd * yd
    dot = xd * xdd + yd * ydd
    theta_dot = cross / v2
    v_dot = dot / v
    theta_ddot = (xd * yddd - xddd * yd) / v2 - 2.0 * theta_dot * v_dot / v
    return Heading(theta, theta_dot, theta_ddot, v, v_dot)


def _speed2(path: PlanarPath, t: float) -> float:
    d1 = path.derivatives(np.asarray(t, dtype=float), 1)[1]
    return float(d1[0] * d1[0] + d1[1] * d1[1])


def grid_speed_minimum(path: PlanarPath, t0: float, t1: float, *, samples: int = 16) -> tuple[float, float]:
    """The path's smallest speed on ``[t0, t1]`` and when: ``(t_min, v_min)`` (s, m/s).

    Dense sampling (``samples`` points), then on the sub-interval around the best sample the
    root of the exact derivative ``d|ṗ|²/dt = 2 ṗ·p̈`` where it changes sign (Brent), else a
    bounded scalar minimisation of ``|ṗ|²``; the minimum of the path's own derivatives, not
    of the samples.
    """
    from ..optional import require

    optimize = require("scipy.optimize", feature="the minimum base speed of a path", extra="sim")
    brentq, minimize_scalar = optimize.brentq, optimize.minimize_scalar

    ts = np.linspace(t0, t1, samples + 1)
    d1 = path.derivatives(ts, 1)[1]
    s2 = (d1 * d1).sum(axis=-1)
    j = int(np.argmin(s2))
    lo, hi = float(ts[max(j - 1, 0)]), float(ts[min(j + 1, samples)])
    best_t, best = float(ts[j]), float(s2[j])
    if hi > lo:

        def slope(tt: float) -> float:
            _, p1, p2 = path.derivatives(np.asarray(tt, dtype=float), 2)
            return float(p1[0] * p2[0] + p1[1] * p2[1])

        if slope(lo) < 0 < slope(hi):
            tt = brentq(slope, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps)
            cand = _speed2(path, tt)
        else:
            res = minimize_scalar(
                lambda tt: _speed2(path, tt),
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-12 * max(1.0, abs(hi))},
            )
            tt, cand = float(res.x), float(res.fun)
        if cand < best:
            best_t, best = float(tt), cand
    return best_t, math.sqrt(max(best, 0.0))


def _check_between_samples(
    path: PlanarPath, t: np.ndarray, v: np.ndarray, d2: np.ndarray, d3: np.ndarray, theta: np.ndarray, v_min: float
) -> None:
    """Refuse a speed that vanishes between consecutive grid times, warn on a heading that turns
    by more than π/2 from one sample to the next (an increasing 1-D ``t``; else nothing)."""
    h = np.diff(t)
    if not (h > 0).all():
        return  # not a grid: the samples are all there is
    # |ṗ(τ)| ≥ min(v_k, v_k+1) - (h/2) max|p̈| on the interval (to first order; the second-order
    # term with p⃛ and a factor 2 of margin cover the rest): only intervals that could dip below
    # v_min are refined.
    acc = np.hypot(d2[:, 0], d2[:, 1])
    jerk = np.hypot(d3[:, 0], d3[:, 1])
    reach = 0.5 * h * np.maximum(acc[:-1], acc[1:]) + 0.125 * h * h * np.maximum(jerk[:-1], jerk[1:])
    near = np.flatnonzero(np.minimum(v[:-1], v[1:]) <= 2.0 * reach + v_min)
    worst = None
    for k in near:
        tm, vm = grid_speed_minimum(path, float(t[k]), float(t[k + 1]))
        if vm < v_min:
            worst = (tm, vm, k)
            break  # the first stop is the one to report
    if worst is not None:
        tm, vm, k = worst
        raise UndefinedHeadingError(
            f"the base reference stops between the time samples t = {t[k]:.6g} s and {t[k + 1]:.6g} s: its speed "
            f"v_d falls to {vm:.3g} m/s (below v_min = {v_min:g} m/s) at t = {tm:.6g} s, where the heading "
            f"θ_d = atan2(ẏ_d, ẋ_d) is undefined — it flips by {abs(_wrap(theta[k + 1] - theta[k])):.3g} rad from "
            f"one sample to the next and the torque needed to follow it is unbounded. A differential base needs a "
            f"path that never stops: shift or scale the path (a phase, a different amplitude or frequency), start "
            f"at a different time, or split the motion at t = {tm:.6g} s",
            t=tm,
            speed=vm,
        )
    turn = np.abs(_wrap(np.diff(theta)))
    for k in np.flatnonzero(turn > np.pi / 2):
        tm, vm = grid_speed_minimum(path, float(t[k]), float(t[k + 1]))
        if vm < 0.5 * min(v[k], v[k + 1]):  # a near-stop between the samples, not only a coarse grid
            warn_user(
                f"the base reference nearly stops between the time samples t = {t[k]:.6g} s and {t[k + 1]:.6g} s: its "
                f"speed dips to {vm:.3g} m/s at t = {tm:.6g} s and the heading θ_d turns by {turn[k]:.3g} rad from one "
                f"sample to the next, so expect a torque spike there; shift or scale the path so its speed stays "
                f"further from 0, or use a smaller step",
            )
            break


def _wrap(a: ArrayLike) -> np.ndarray:
    return np.pi - np.mod(np.pi - np.asarray(a, dtype=float), 2 * np.pi)
