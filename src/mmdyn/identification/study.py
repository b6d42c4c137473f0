r"""The done-when study of issue 26: identification over many noise seeds on a perturbed plant.

:func:`noise_study`: one excitation (and a different, held-out one) is played by inverse
dynamics on a plant whose bodies are scaled ±``spread`` (:func:`~.excitation.perturbed_parameters`:
mass, first moment and inertia together — physically consistent, known), logged with
``encoder_counts`` per revolution; then for every noise seed the torque noise
(``torque_noise`` N·m, Gaussian, per actuator) is drawn on both logs, and the base
parameters are identified from the first (:mod:`.estimate`).  It returns, per base
parameter, the coverage of the 95 % intervals (``|β̂ − β| ≤ 1.96 σ̂``, nominal 0.95) and
the median relative standard deviation ``σ̂/|β|``; per seed, the held-out torque error of
the estimate over that of the true model (the noise floor: 1 is perfect).

The encoders and the motion are the same for every seed (only the torque noise changes),
so the samples' q, η, η̇ are computed once; each seed filters its own noisy τ with the
same filter.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..inertial.regressor import regressor_for
from .base import base_parameters
from .consistent import consistent_estimate, realisable
from .estimate import fit, torque_error
from .excitation import excitation, perturbed_parameters, simulate_log
from .log import MotionLog
from .samples import Filter, Samples, samples_from_log

__all__ = ["StudyResult", "noise_study", "ZERO"]

#: a base parameter below this fraction of the largest is zero (its relative std is undefined)
ZERO = 1e-12


@dataclass(frozen=True)
class StudyResult:
    """What :func:`noise_study` measured."""

    robot: str
    names: tuple[str, ...]  #: the base parameters
    truth: np.ndarray  #: their true values (the plant's)
    urdf: np.ndarray  #: the URDF's
    coverage: np.ndarray  #: per base parameter, the fraction of seeds whose 95 % interval covers the truth
    rel_std: np.ndarray  #: per base parameter, the median σ̂/|β| (inf where β = 0)
    ratio: np.ndarray  #: per seed, held-out rms error / the true model's
    ratio_urdf: float  #: the URDF model's held-out error / the true model's (first seed)
    consistent_ratio: np.ndarray  #: per SDP seed, the consistent estimate's held-out ratio
    ls_unphysical: int  #: seeds whose least-squares β no physical π gives (of the SDP seeds)
    condition: float  #: the excitation's condition number
    settings: dict[str, Any]  #: the study's settings

    def summary(self) -> dict[str, Any]:
        """JSON-able numbers."""
        finite = np.isfinite(self.rel_std)
        return {
            "robot": self.robot,
            "settings": self.settings,
            "rank": len(self.names),
            "condition_number": self.condition,
            "coverage_mean": float(self.coverage.mean()),
            "coverage_min": float(self.coverage.min()),
            "rel_std_le_5pct": [n for n, r in zip(self.names, self.rel_std) if r <= 0.05],
            "rel_std": {n: float(r) for n, r, f in zip(self.names, self.rel_std, finite) if f},
            "held_out_ratio_median": float(np.median(self.ratio)),
            "held_out_ratio_max": float(self.ratio.max()),
            "held_out_ratio_urdf": self.ratio_urdf,
            "consistent_ratio_median": float(np.median(self.consistent_ratio)) if self.consistent_ratio.size else None,
            "least_squares_unphysical": f"{self.ls_unphysical} of {self.consistent_ratio.size}",
        }


def _with_tau(robot: Any, base: Samples, log: MotionLog, tau: np.ndarray, filt: Filter) -> Samples:
    idx = np.rint((base.t - log.t[0]) / log.dt).astype(int)
    order = [list(log.actuator_names).index(a) for a in robot.actuator_names]
    return replace(base, tau=filt.smooth(tau[:, order], log.dt)[idx])


def noise_study(
    robot: Any,
    *,
    seeds: int = 50,
    sdp_seeds: int = 5,
    t_final: float = 20.0,
    dt: float = 0.005,
    spread: float = 0.3,
    encoder_counts: float = 2**16,
    torque_noise: float = 0.05,
    plant_seed: int = 7,
    excitation_seed: int = 0,
    candidates: int = 12,
    filter: Filter | None = None,
) -> StudyResult:
    """Run the study (see the module docstring)."""
    filt = filter or Filter()
    reg = regressor_for(robot)
    bp = base_parameters(reg)
    truth_pi = perturbed_parameters(robot, np.random.default_rng(plant_seed), spread=spread)
    truth = bp.beta(truth_pi)
    exc, cond = excitation(robot, t_final=t_final, seed=excitation_seed, candidates=candidates)
    held_exc, _ = excitation(robot, t_final=t_final, seed=excitation_seed + 1000, candidates=1)
    clean = simulate_log(robot, exc, dt=dt, plant_pi=truth_pi, encoder_counts=encoder_counts)
    held = simulate_log(robot, held_exc, dt=dt, plant_pi=truth_pi, encoder_counts=encoder_counts)
    s_train = samples_from_log(robot, clean, filter=filt)
    s_held = samples_from_log(robot, held, filter=filt)
    cover = np.zeros(bp.rank)
    rel = []
    ratios = []
    cons = []
    unphysical = 0
    ratio_urdf = float("nan")
    for seed in range(seeds):
        rng = np.random.default_rng(10_000 + seed)
        tr = _with_tau(robot, s_train, clean, clean.tau + torque_noise * rng.standard_normal(clean.tau.shape), filt)
        hv = _with_tau(robot, s_held, held, held.tau + torque_noise * rng.standard_normal(held.tau.shape), filt)
        f = fit(reg, bp, tr)
        cover += np.abs(f.beta - truth) <= 1.96 * f.std
        with np.errstate(divide="ignore"):  # a β that is zero (to rounding) has no relative std
            rel.append(np.where(np.abs(truth) > ZERO * np.abs(truth).max(), f.std / np.abs(truth), np.inf))
        floor, _ = torque_error(reg, bp, truth, hv)
        err, _ = torque_error(reg, bp, f.beta, hv)
        ratios.append(err / floor)
        if seed == 0:
            ratio_urdf = torque_error(reg, bp, bp.beta(reg.nominal), hv)[0] / floor
        if seed < sdp_seeds:
            ok, _ = realisable(bp, reg.layout, f.beta, f.std)
            unphysical += not ok
            ce = consistent_estimate(f, bp, reg.layout)
            cons.append(torque_error(reg, bp, ce.beta, hv)[0] / floor)
    settings = dict(
        seeds=seeds,
        t_final=t_final,
        dt=dt,
        spread=spread,
        encoder_counts=encoder_counts,
        torque_noise=torque_noise,
        plant_seed=plant_seed,
        excitation_seed=excitation_seed,
        filter=filt.__dict__,
        samples=int(s_train.t.size),
    )
    return StudyResult(
        robot=robot.name,
        names=bp.names,
        truth=truth,
        urdf=bp.beta(reg.nominal),
        coverage=cover / seeds,
        rel_std=np.median(np.array(rel), axis=0),
        ratio=np.array(ratios),
        ratio_urdf=float(ratio_urdf),
        consistent_ratio=np.array(cons),
        ls_unphysical=int(unphysical),
        condition=float(cond),
        settings=settings,
    )
