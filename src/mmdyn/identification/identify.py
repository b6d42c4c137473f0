r"""Identification of a robot from a log, end to end: :func:`identify`.

1. The log (:mod:`.log`) is split: the first ``1 − holdout`` of it for the estimate, the
   rest held out (or a second log, ``validate``) for validation.
2. Both become samples (:mod:`.samples`: the same zero-phase filter on positions and
   torques, η from S).
3. The base parameters (:mod:`.base`) and their weighted least-squares estimate with
   standard deviations (:mod:`.estimate`).
4. Optionally the physically consistent estimate (:mod:`.consistent`, an SDP with the URDF
   as a prior); and in any case whether the least-squares β is physically realisable.
5. The validation: rms of measured − predicted torque on the held-out samples, for the
   estimate and for the URDF's model.
6. A full π for the URDF written back (:mod:`.writeback`): the consistent estimate, or
   without it the least change from the URDF's π that gives the estimated β
   (``π₀ + E⁺(β − E π₀)`` in the prior's scaled coordinates; it may be non-physical: the
   report says so).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..exceptions import IdentificationError
from ..inertial.regressor import ReducedRegressor, regressor_for
from .base import BaseParameters, base_parameters
from .consistent import ConsistentEstimate, consistent_estimate, parameter_scales, realisable
from .estimate import Fit, fit, torque_error
from .log import MotionLog
from .samples import Filter, Samples, samples_from_log

__all__ = ["Identification", "identify", "least_change"]


@dataclass(frozen=True)
class Identification:
    """What :func:`identify` found (see the module docstring)."""

    robot: str
    regressor: ReducedRegressor
    base: BaseParameters
    fit: Fit
    consistent: ConsistentEstimate | None
    pi: np.ndarray  #: the full π written back
    ls_realisable: bool  #: whether some physical π gives the least-squares β
    ls_distance: float  #: the nearest physical β, in standard deviations (max over β)
    validation_rms: float  #: held-out torque error of the estimate (N·m)
    validation_rms_urdf: float  #: … of the URDF's model
    validation_per_actuator: np.ndarray  #: per actuator (N·m)
    train: Samples
    validation: Samples
    filter: Filter
    notes: tuple[str, ...] = field(default=())

    @property
    def beta(self) -> np.ndarray:
        """The reported base parameters: the consistent estimate's if computed, else least squares'."""
        return self.consistent.beta if self.consistent is not None else self.fit.beta

    @property
    def beta_urdf(self) -> np.ndarray:
        """The URDF's base parameters."""
        return self.base.beta(self.regressor.nominal)

    def summary(self) -> dict[str, Any]:
        """A JSON-able summary (numbers and names)."""
        return {
            "robot": self.robot,
            "rank": self.base.rank,
            "n_parameters": self.regressor.n,
            "options": self.regressor.options,
            "filter": self.filter.__dict__,
            "samples": {"train": int(self.train.t.size), "validation": int(self.validation.t.size)},
            "condition_number": self.fit.condition,
            "sigma_tau": dict(zip(self.regressor.robot.actuator_names, self.fit.sigma_tau.tolist())),
            "validation_rms": self.validation_rms,
            "validation_rms_urdf": self.validation_rms_urdf,
            "validation_rms_per_actuator": dict(
                zip(self.regressor.robot.actuator_names, self.validation_per_actuator.tolist())
            ),
            "least_squares_realisable": self.ls_realisable,
            "least_squares_distance_sigma": self.ls_distance,
            "consistent": None
            if self.consistent is None
            else {
                "status": self.consistent.status,
                "solver": self.consistent.solver,
                "prior_std": self.consistent.prior_std,
            },
            "base_parameters": [
                {"name": n, "urdf": float(u), "least_squares": float(b), "std": float(s), "reported": float(r)}
                for n, u, b, s, r in zip(self.base.names, self.beta_urdf, self.fit.beta, self.fit.std, self.beta)
            ],
            "encoder_rate_residual": self.train.v_residual,
            "notes": list(self.notes),
        }

    def report(self) -> str:
        """The report as Markdown."""
        s = self.summary()
        lines = [
            f"# Identification of {self.robot}",
            "",
            f"- base parameters: **{self.base.rank}** of {self.regressor.n} parameters "
            f"(options: {', '.join(k for k, v in self.regressor.options.items() if v) or 'none'})",
            f"- samples: {s['samples']['train']} for the estimate, {s['samples']['validation']} held out; filter "
            f"{self.filter.kind}",
            f"- condition number of the whitened, column-scaled regressor: {self.fit.condition:.3g}",
            "- torque noise (estimated, after the filter): "
            + ", ".join(f"{k} {v:.3g}" for k, v in s["sigma_tau"].items()),
            f"- held-out torque error (rms): **{self.validation_rms:.4g}** "
            f"(URDF model: {self.validation_rms_urdf:.4g})",
            f"- least-squares β physically realisable: {'yes' if self.ls_realisable else 'no'} "
            f"(nearest physical β {self.ls_distance:.3g} σ away)",
        ]
        if self.consistent is not None:
            lines.append(
                f"- consistent estimate: {self.consistent.status} ({self.consistent.solver}), prior σ = "
                f"{self.consistent.prior_std:g} × the URDF's scales; smallest pseudo-inertia eigenvalue "
                f"{self.consistent.min_eigenvalue.min():.3g}"
            )
        lines += [f"- {n}" for n in self.notes]
        lines += ["", "| β | URDF | least squares | ± std | reported |", "|---|---:|---:|---:|---:|"]
        for row in s["base_parameters"]:
            lines.append(
                f"| {row['name']} | {row['urdf']:.6g} | {row['least_squares']:.6g} | {row['std']:.2g} "
                f"| {row['reported']:.6g} |"
            )
        return "\n".join(lines) + "\n"


def least_change(bp: BaseParameters, pi0: np.ndarray, scales: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """The π closest to ``pi0`` (in ``scales``' units) with ``E π = β``."""
    Es = bp.E * scales[None, :]
    d = np.linalg.lstsq(Es, beta - bp.E @ pi0, rcond=None)[0]
    return pi0 + scales * d


def identify(
    robot: Any,
    log: MotionLog,
    *,
    validate: MotionLog | None = None,
    holdout: float = 0.25,
    friction: bool = False,
    armature: bool = False,
    offsets: bool = False,
    consistent: bool = False,
    prior_std: float = 1.0,
    filter: Filter | None = None,
    stride: int | None = None,
) -> Identification:
    """Identify ``robot``'s base parameters from ``log`` (see the module docstring)."""
    filt = filter or Filter()
    if validate is None:
        if not (0 < holdout < 1):
            raise IdentificationError(f"holdout={holdout!r}: give the held-out fraction of the log, in (0, 1)")
        n = log.t.size
        cut = int(round(n * (1 - holdout)))
        train_log, val_log = log.window(0, cut), log.window(cut, n)
    else:
        train_log, val_log = log, validate
    reg = regressor_for(robot, friction=friction, armature=armature, offsets=offsets)
    bp = base_parameters(reg)
    train = samples_from_log(robot, train_log, filter=filt, stride=stride)
    val = samples_from_log(robot, val_log, filter=filt, stride=stride)
    f = fit(reg, bp, train)
    ok, dist = realisable(bp, reg.layout, f.beta, f.std)
    notes: list[str] = []
    ce = None
    scales = parameter_scales(reg.layout)
    if consistent:
        ce = consistent_estimate(f, bp, reg.layout, prior_std=prior_std)
        pi = ce.pi
        beta = ce.beta
    else:
        beta = f.beta
        pi = least_change(bp, reg.nominal, scales, beta)
        if not ok:
            notes.append("the URDF written back is not physically consistent (least squares): use --consistent")
    rms, per = torque_error(reg, bp, beta, val)
    rms0, _ = torque_error(reg, bp, bp.beta(reg.nominal), val)
    if train.v_residual > 1e-3:
        notes.append(
            f"the logged rates disagree with v = S η by {train.v_residual:.3g} rms: wheel slip, or a joint "
            f"logged wrongly"
        )
    return Identification(
        robot=robot.name,
        regressor=reg,
        base=bp,
        fit=f,
        consistent=ce,
        pi=pi,
        ls_realisable=ok,
        ls_distance=dist,
        validation_rms=rms,
        validation_rms_urdf=rms0,
        validation_per_actuator=per,
        train=train,
        validation=val,
        filter=filt,
        notes=tuple(notes),
    )
