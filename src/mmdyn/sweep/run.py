r"""One run of a sweep: a point (gains, perturbation) → one row of metrics.

:func:`run_point` is the task the executors ship (in-process or to Dask workers): it
takes the spec's JSON form and a point's (plain dicts: picklable, version-independent),
builds the case's scenario with those gains (:meth:`mmdyn.cases.Case.scenario`), simulates it
with the public :func:`mmdyn.simulation.simulate` and returns a flat dict (the table row,
columns :func:`row_columns`).  It never raises for a bad point: a divergence is a row
with ``status = "diverged"`` (``t_diverged``, the message), any other error a row with
``status = "failed"`` and its message; warnings raised during the run are recorded in
``warnings`` (captured per process: with several task threads per worker process, as
``dask worker --nthreads 4`` gives, a warning may land in another run's row — run workers
with ``--nthreads 1``).  Robots and perturbed models are cached per process.

Columns (SI units):

* ``point``, ``key``, ``status`` (ok | diverged | failed), ``message``;
* the swept names (their units: :mod:`mmdyn.cases.gains`), ``perturb_sample`` (empty:
  nominal) and ``factor.<body>`` (mass/inertia scale factors), ``gain.<name>`` (every
  individual gain used);
* ``band`` — max over the coordinates of max |e| on [band_after, t_final] (m for
  positions, rad for angles: omni e = ξ_d - ξ over x, y, θ, q1, q2, q3; diff e_x, e_y,
  e_θ (12) and e_φ1, e_φ2); ``band_position_m``, ``band_angles_rad``, ``band.<coord>``;
* ``peak_tau`` — max |τ| applied (N·m, whole run, every actuator); ``peak_tau_cmd`` and
  ``peak_tau_cmd.<actuator>`` — commanded before saturation; ``limit_ratio`` — max over
  actuators of peak |τ_cmd| / effort limit (≤ 1: within ``robot.effort_limits``);
  ``saturated_fraction`` (with saturation: fraction of steps clipped);
* ``stability_margin`` (1/s) — omni: the slowest decay rate of the closed loop (34),
  min over coordinates of -max Re λ([[0, 1], [-k_p, -k_d]]) (> 0 for any k > 0);
  diff: min over the run of k_p1 + k_p2 - k2 |v_d| (condition (30) holds throughout iff
  > 0); diff also ``c31_max_ratio`` (max ‖e_Γ‖ / bound (31) where defined; ≤ 1 holds)
  and ``c30_holds_fraction``;
* ``diverged`` (bool), ``t_diverged`` (s), ``wall_s`` (s, this run), ``worker``
  (host:pid), ``warnings``.
"""

from __future__ import annotations

import functools
import math
import os
import socket
import time
import warnings
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..cases.gains import check_case, gain_columns
from ..cases.registry import get
from ..exceptions import SimulationDivergedError
from .space import _robot

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..cases.scenarios import Scenario
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .space import SweepSpec

__all__ = ["run_point", "row_columns", "metric_columns", "perturbed_model"]


def metric_columns(case: str, actuators: Sequence[str]) -> list[str]:
    """The metric columns of a case (see the module docstring)."""
    c = get(check_case(case))
    cols = ["band", "band_position_m", "band_angles_rad", *[f"band.{x}" for x in c.band_coordinates],
            "peak_tau", "peak_tau_cmd", *[f"peak_tau_cmd.{a}" for a in actuators], "limit_ratio",
            "saturated_fraction", "stability_margin"]  # fmt: skip
    return cols + list(c.extra_columns)


def row_columns(spec: SweepSpec) -> list[str]:
    """Every column of a sweep's table, in order (``spec``: a :class:`~.space.SweepSpec`)."""
    from .space import body_names, scenario_defaults

    cols = ["point", "key", "status", "message", *spec.swept, "perturb_sample"]
    if spec.perturb > 0:
        cols += [f"factor.{b}" for b in body_names(spec.case)]
    cols += [f"gain.{g}" for g in gain_columns(spec.case)]
    cols += metric_columns(spec.case, scenario_defaults(spec.case, spec.quick)["actuators"])
    cols += ["diverged", "t_diverged", "wall_s", "worker", "warnings"]
    return cols


@functools.lru_cache(maxsize=4)
@functools.lru_cache(maxsize=4)
def _nominal_overrides(name: str) -> dict:
    from ..cases.perturb import perturbed_params

    return perturbed_params(_robot(name), 0.0, 0)[0]


def _scaled(node: Mapping[str, Any] | float, f: float) -> dict[str, Any] | float:
    if isinstance(node, Mapping):
        return {k: _scaled(v, f) for k, v in node.items()}
    return float(node) * f


def _overrides(name: str, factors: Mapping[str, float]) -> dict:
    """``mmdyn.load`` overrides with each body's mass and inertia scaled by its factor."""
    nominal = _nominal_overrides(name)
    out: dict = {}
    for body, f in factors.items():
        path = body.split(".")
        node, target = nominal, out
        for k in path[:-1]:
            node = node[k]
            target = target.setdefault(k, {})
        target[path[-1]] = _scaled(node[path[-1]], float(f))
    return out


@functools.lru_cache(maxsize=16)
def _perturbed(name: str, factors: tuple[tuple[str, float], ...]) -> MobileManipulator:
    import mmdyn

    return mmdyn.load(name, params=_overrides(name, dict(factors)))


def perturbed_model(name: str, factors: Mapping[str, float]) -> MobileManipulator:
    """The robot ``name`` with each body's mass and inertia scaled by ``factors[body]``
    (cached per process)."""
    return _perturbed(name, tuple(sorted((str(k), float(v)) for k, v in factors.items())))


def _message(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}" if not isinstance(exc, SimulationDivergedError) else str(exc)
    return " ".join(text.split())[:1000]


def _metrics(spec: Mapping[str, Any], scn: Scenario, res: SimulationResult, limits: ArrayLike | None
             ) -> dict[str, Any]:  # fmt: skip
    case = get(spec["case"])
    cmd = np.abs(res.tau_cmd)
    peak_cmd = cmd.max(axis=0)
    eff = np.asarray(scn.robot.effort_limits, dtype=float)
    out: dict[str, Any] = {
        "peak_tau": float(np.abs(res.tau).max()), "peak_tau_cmd": float(peak_cmd.max()),
        **{f"peak_tau_cmd.{a}": float(v) for a, v in zip(res.actuator_names, peak_cmd)},
        "limit_ratio": float(np.max(peak_cmd / eff)),
        "saturated_fraction": float(np.mean((cmd > limits).any(axis=1))) if limits is not None else None,
    }  # fmt: skip
    out.update(case.row_metrics(scn, res))
    return out


def run_point(spec: Mapping[str, Any], point: Mapping[str, Any]) -> dict[str, Any]:
    """Simulate one point of a sweep and return its row (never raises for a bad point).

    Args:
        spec: :meth:`SweepSpec.to_dict() <mmdyn.sweep.space.SweepSpec.to_dict>`.
        point: :meth:`Point.as_dict() <mmdyn.sweep.space.Point.as_dict>`.
    """
    from ..cases.perturb import noise as robustness_noise
    from ..simulation import simulate

    t0 = time.perf_counter()
    case = spec["case"]
    row: dict[str, Any] = {"point": int(point["id"]), "key": point["key"], **dict(point["params"]),
                           "perturb_sample": point.get("perturb_sample"),
                           "worker": f"{socket.gethostname()}:{os.getpid()}"}  # fmt: skip
    for body, f in (point.get("factors") or {}).items():
        row[f"factor.{body}"] = f
    caught: list[warnings.WarningMessage] = []
    try:
        with (
            warnings.catch_warnings(record=True) as caught,
            np.errstate(over="ignore", invalid="ignore", divide="ignore"),
        ):
            warnings.simplefilter("always")
            c = get(check_case(case))
            name = c.robot_name
            gains = c.gains(point["params"])
            row.update({f"gain.{k}": v for k, v in c.gain_values(gains).items()})
            robot = _robot(name)
            scn = c.scenario(
                robot,
                quick=bool(spec["quick"]),
                gains=gains,
                t_final=float(spec["t_final"]),
                t_conv=float(spec["band_after"]),
            )
            model = plant = None
            if point.get("factors"):
                perturbed = perturbed_model(name, point["factors"])
                if spec["perturb_target"] == "plant":
                    plant = perturbed
                else:
                    model = perturbed
            limits = robot.effort_limits if spec["saturate"] else None
            ctl = scn.controller(model=model, limits=limits)
            res = simulate(
                robot,
                ctl,
                t_final=scn.t_final,
                dt=scn.dt,
                q0=scn.q0,
                eta0=scn.eta0,
                plant=plant,
                noise=robustness_noise() if spec["noise"] else None,
                progress=False,
            )
            row.update(_metrics(spec, scn, res, limits))
        finite = math.isfinite(row["band"]) and math.isfinite(row["peak_tau"])
        row.update(
            status="ok" if finite else "diverged",
            diverged=not finite,
            message="" if finite else "non-finite metrics (the run blew up without tripping the monitor)",
        )
    except SimulationDivergedError as exc:
        row.update(status="diverged", diverged=True, t_diverged=exc.t, message=_message(exc))
    except Exception as exc:  # a bad point is a row, not a crashed sweep
        row.update(status="failed", diverged=False, message=_message(exc))
    msgs = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    row["warnings"] = " | ".join(" ".join(m.split()) for m in msgs[:5])[:500]
    row["wall_s"] = time.perf_counter() - t0
    return row
