r"""From a log to regression samples ``(q, η, η̇, τ)``: filtering, differentiation, η from S.

**Filtering** (:class:`Filter`): encoder positions are smoothed and differentiated twice by
one zero-phase filter, and the torques go through **the same** filter, so every signal of
a sample refers to the same instant with the same attenuation (a filter that delays the
accelerations relative to τ biases the fit; ``tests/test_identification_log.py`` checks
there is no delay):

* ``"savgol"`` (default): a Savitzky–Golay fit of ``order`` over ``window`` s (odd number
  of samples), evaluated with its derivatives at the window's centre (a symmetric FIR:
  zero phase);
* ``"butter"``: a Butterworth low-pass of ``butter_order`` at ``cutoff`` Hz run forwards
  and backwards (``scipy.signal.filtfilt``: zero phase), then central differences.

The samples within the filter's reach of either end are dropped (the fit is extrapolated
there).  Samples are kept every ``stride`` (default: the Savitzky–Golay window, or the
Butterworth filter's period ``1/cutoff``): the filtered noise of samples that far apart is
(nearly) uncorrelated, which the parameter covariance (:mod:`.estimate`) assumes.

**Reduced velocities**: each logged joint's rate (and with ``base_pose``, the base's body
twist) is a row of ``v = S(q) η``; η is the least-squares solution of those rows, η̇ that
of ``v̇_m = S_m η̇ + (Ṡη)_m``.  The configuration follows the logged joints; the
unmeasured coordinates (the base pose without mocap, casters) are integrated along
``v = S η`` (odometry, :mod:`.log`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import IdentificationError, JointNotFoundError
from ..optional import require
from .log import MotionLog

__all__ = ["Filter", "Samples", "samples_from_log"]


@dataclass(frozen=True)
class Filter:
    """The zero-phase filter applied to positions (with their derivatives) and torques alike."""

    kind: str = "savgol"  #: "savgol" or "butter"
    window: float = 0.05  #: Savitzky–Golay window, s
    order: int = 3  #: Savitzky–Golay polynomial order (≥ 2: accelerations)
    cutoff: float = 15.0  #: Butterworth cut-off, Hz
    butter_order: int = 4  #: Butterworth order

    def _samples(self, dt: float) -> int:
        n = int(round(self.window / dt))
        n += 1 - n % 2  # odd: a symmetric window, zero phase
        least = self.order + 2 if self.order % 2 else self.order + 1  # the smallest odd window above the order
        return max(n, least)

    def reach(self, dt: float) -> int:
        """Samples at either end where the output is unreliable (dropped)."""
        if self.kind == "savgol":
            return self._samples(dt) // 2
        return int(np.ceil(3.0 / (self.cutoff * dt)))

    def default_stride(self, dt: float) -> int:
        """Samples between kept samples (see the module docstring)."""
        if self.kind == "savgol":
            return self._samples(dt)
        return max(1, int(round(1.0 / (self.cutoff * dt))))

    def check(self, dt: float, n: int) -> None:
        """An :class:`IdentificationError` unless the filter fits a log of ``n`` samples at ``dt``."""
        if self.kind not in ("savgol", "butter"):
            raise IdentificationError(
                f"filter kind {self.kind!r}: use 'savgol' (Savitzky–Golay) or 'butter' (Butterworth)"
            )
        if self.kind == "savgol" and not (2 <= self.order <= 6 and self.window > 0):
            raise IdentificationError(f"Savitzky–Golay: order {self.order} in [2, 6] and a window > 0 s are needed")
        if self.kind == "butter" and not (0 < self.cutoff < 0.5 / dt and 1 <= self.butter_order <= 8):
            raise IdentificationError(
                f"Butterworth: the cut-off {self.cutoff:g} Hz must lie below the Nyquist frequency {0.5 / dt:g} Hz "
                f"(order 1–8)"
            )
        if 2 * self.reach(dt) + 3 > n:
            raise IdentificationError(
                f"the log ({n} samples at {dt:g} s) is shorter than the filter's reach; log longer"
            )

    def positions(self, x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``x`` (N, k) smoothed, and its first and second time derivatives."""
        signal = require("scipy.signal", feature="identification (filters)", extra="identify")
        if self.kind == "savgol":
            w = self._samples(dt)
            out = [signal.savgol_filter(x, w, self.order, deriv=d, delta=dt, axis=0, mode="interp") for d in (0, 1, 2)]
            return out[0], out[1], out[2]
        b, a = signal.butter(self.butter_order, self.cutoff, fs=1.0 / dt)
        xf = signal.filtfilt(b, a, x, axis=0)
        xd = np.gradient(xf, dt, axis=0)
        return xf, xd, np.gradient(xd, dt, axis=0)

    def smooth(self, x: np.ndarray, dt: float) -> np.ndarray:
        """``x`` (N, k) through the same filter (torques)."""
        return self.positions(x, dt)[0] if self.kind == "savgol" else self._butter(x, dt)

    def _butter(self, x: np.ndarray, dt: float) -> np.ndarray:
        signal = require("scipy.signal", feature="identification (filters)", extra="identify")
        b, a = signal.butter(self.butter_order, self.cutoff, fs=1.0 / dt)
        return np.asarray(signal.filtfilt(b, a, x, axis=0))


@dataclass(frozen=True)
class Samples:
    """Regression samples: states with the torques at the same instants."""

    t: np.ndarray  #: (K,) s
    q: np.ndarray  #: (K, nq)
    eta: np.ndarray  #: (K, n_eta)
    eta_dot: np.ndarray  #: (K, n_eta)
    tau: np.ndarray  #: (K, nu), in ``robot.actuator_names`` order
    v_residual: float  #: rms of the measured rates minus S η (rad/s, m/s): wheel slip shows here


def _measured(robot: Any, log: MotionLog) -> tuple[list[int], list[tuple[int, int, bool]]]:
    model = robot.model
    rows: list[int] = []
    joints: list[tuple[int, int, bool]] = []  # (q index, v index, continuous)
    for name in log.joint_names:
        if not model.existJointName(name):
            raise JointNotFoundError(name, robot.joint_names, role="logged joint")
        j = model.getJointId(name)
        if model.nvs[j] != 1:
            raise IdentificationError(f"logged joint {name!r} has {model.nvs[j]} DOF; log 1-DOF joints' positions")
        rows.append(int(model.idx_vs[j]))
        joints.append((int(model.idx_qs[j]), int(model.idx_vs[j]), model.nqs[j] == 2))
    return rows, joints


def _tau_order(robot: Any, log: MotionLog) -> list[int]:
    missing = [a for a in robot.actuator_names if a not in log.actuator_names]
    unknown = [a for a in log.actuator_names if a not in robot.actuator_names]
    if missing or unknown:
        raise IdentificationError(
            f"log {log.source or ''}: the torque columns must be {robot.name}'s actuators {list(robot.actuator_names)}"
            + (f"; missing {missing}" if missing else "")
            + (f"; unknown {unknown}" if unknown else "")
        )
    return [log.actuator_names.index(a) for a in robot.actuator_names]


def samples_from_log(robot: Any, log: MotionLog, *, filter: Filter | None = None, stride: int | None = None) -> Samples:
    """The regression samples of ``log`` for ``robot`` (see the module docstring)."""
    import pinocchio as pin

    filt = filter or Filter()
    dt = log.dt
    n = log.t.size
    filt.check(dt, n)
    rows, joints = _measured(robot, log)
    tau_idx = _tau_order(robot, log)
    pose = log.base_pose
    if pose is not None:
        rows = [0, 1, 2, *rows]
    p, pd, pdd = filt.positions(np.asarray(log.q, dtype=float), dt)
    tau = filt.smooth(np.asarray(log.tau, dtype=float)[:, tau_idx], dt)
    if pose is not None:
        b, bd, bdd = filt.positions(np.asarray(pose, dtype=float), dt)
    q = robot.configuration()
    q0 = q.copy()

    def set_measured(q: np.ndarray, k: int) -> np.ndarray:
        for (iq, _, cont), x in zip(joints, p[k]):
            if cont:
                q[iq : iq + 2] = [np.cos(x), np.sin(x)]
            else:
                q[iq] = x
        if pose is not None:
            q[0:4] = [b[k, 0], b[k, 1], np.cos(b[k, 2]), np.sin(b[k, 2])]
        return robot.close(q)

    S = robot.S(set_measured(q0, 0))
    Sm = S[rows]
    if np.linalg.matrix_rank(Sm, tol=1e-9 * max(1.0, np.abs(Sm).max())) < robot.n_eta:
        raise IdentificationError(
            f"log {log.source or ''}: the logged joints {list(log.joint_names)}"
            + (" and base pose" if pose is not None else "")
            + f" do not determine {robot.name}'s reduced velocities {list(robot.eta_names)}; log the wheels' and "
            f"every independent joint's encoders"
            + ("" if pose is not None else ", or the base pose from motion capture (base_pose)")
        )
    lo, hi = filt.reach(dt), n - filt.reach(dt)
    step = stride if stride is not None else filt.default_stride(dt)
    if step < 1:
        raise IdentificationError(f"stride={stride}: give a whole number of samples ≥ 1")
    keep = set(range(lo, hi, step))
    out_q, out_eta, out_ed, out_t, out_tau = [], [], [], [], []
    resid = []

    def measured_rates(k: int) -> tuple[np.ndarray, np.ndarray]:
        vm, am = pd[k], pdd[k]
        if pose is not None:
            c, s_ = np.cos(b[k, 2]), np.sin(b[k, 2])
            xd, yd, th_d = bd[k]
            xdd, ydd, th_dd = bdd[k]
            vb = [c * xd + s_ * yd, -s_ * xd + c * yd, th_d]
            ab = [c * xdd + s_ * ydd + th_d * vb[1], -s_ * xdd + c * ydd - th_d * vb[0], th_dd]
            vm, am = np.concatenate([vb, vm]), np.concatenate([ab, am])
        return vm, am

    def solve_eta(q: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        S = robot.S(q)
        vm, am = measured_rates(k)
        return S, np.linalg.lstsq(S[rows], vm, rcond=None)[0], vm, am

    q = set_measured(q0, 0)
    for k in range(n):
        S, eta, vm, am = solve_eta(q, k)
        Sm = S[rows]
        if k in keep:
            sd = robot.Sdot_eta(q, eta)[rows]
            ed = np.linalg.lstsq(Sm, am - sd, rcond=None)[0]
            out_q.append(q.copy())
            out_eta.append(eta)
            out_ed.append(ed)
            out_t.append(log.t[k])
            out_tau.append(tau[k])
            resid.append(Sm @ eta - vm)
        if k + 1 < n:  # odometry: the trapezoidal rule along v = S η (a predictor, then the mean rate)
            v = S @ eta
            qp = set_measured(pin.integrate(robot.model, q, v * dt), k + 1)
            Sp, etap, _, _ = solve_eta(qp, k + 1)
            q = set_measured(pin.integrate(robot.model, q, 0.5 * (v + Sp @ etap) * dt), k + 1)
    if not out_q:
        raise IdentificationError(f"log {log.source or ''}: no sample left after the filter's edges; log longer")
    r = np.concatenate(resid)
    return Samples(
        t=np.array(out_t),
        q=np.array(out_q),
        eta=np.array(out_eta),
        eta_dot=np.array(out_ed),
        tau=np.array(out_tau),
        v_residual=float(np.sqrt(np.mean(r * r))),
    )
