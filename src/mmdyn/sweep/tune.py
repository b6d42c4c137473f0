r"""Gain tuning: the smallest tracking-error band with the torque within a limit.

:func:`tune` minimises ``objective`` (default ``band``: max |e| after convergence, m/rad;
or ``band_position_m``, ``band_angles_rad``) over the chosen gains subject to
``peak |τ_cmd,i| ≤ limit_i`` for every actuator over the whole run (unsaturated control:
the omni paper tuned "so the control did not exceed 3 N·m"), and — by default — subject
to the papers' stability conditions: diff (30) throughout the run (``stability_margin >
0``) and (31) wherever it is defined (``c31_max_ratio ≤ 1``), as the diff paper tuned its
gains per trajectory "to ensure their fulfilment"; omni's (34) is stable for any k > 0.
``require_stability=False`` drops them (the diff band can then be made far smaller, with
conditions that no longer certify the run).

The optimiser is :func:`scipy.optimize.differential_evolution` (seeded, ``updating=
"deferred"``, no gradient polish: the band is a max over time, not smooth), searching the
**log10** of the gains within ``bounds`` (default: the paper's value ÷ 10 … × 10), with
the paper's gains in the initial population when they are within the bounds.  Its
``workers`` argument is a map that evaluates each generation as a batch of sweep points
on the executor — Dask (all cores, or a cluster) or in-process — so a generation runs in
parallel.  The objective is ``log10(band)`` for a feasible run, ``100 + peak/limit`` for
one beyond the limit (or outside the stability conditions) and ``1000`` for a run that
diverged or failed, so every feasible point beats every infeasible one.

Every evaluation is a row of ``DIR/evaluations.csv`` (the sweep table, appended as runs
finish) with ``DIR/tune.json`` as its sidecar.  Differential evolution is deterministic
for a seed, so ``resume=True`` replays it and takes the evaluations already in the table
instead of running them: an interrupted tuning continues where it stopped.

The result: the best feasible gains *within the bounds* and the paper's (Table I; Tables
2-4) with their metrics at the tuning horizon, and — when the tuning horizon is shorter than the
scenario's — both re-run over the scenario's full horizon (``verification.csv``).
Written to ``DIR/result.json``, ``DIR/tune.md`` and ``DIR/tune.png``.  The paper's gains
are evaluated for comparison only: they are never the tuned result when they lie outside
the bounds.  When no evaluated gains within the bounds are feasible, the outcome is
``"infeasible"`` (``TuneResult.best`` is None; ``mmdyn tune`` exits with status 1): the
report gives the in-bounds candidate closest to feasible and why it fails (peak |u| over
the limit and by how much, the stability condition violated, or the divergence).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import io
from ..cases.gains import CASES, check_case, check_names, paper_values, parameters
from ..cases.registry import get
from ..exceptions import MmdynError, SweepError
from .execute import Executor, make_executor
from .plots import tune_plot
from .run import row_columns
from .space import Point, RandomRange, SweepSpec, scenario_defaults
from .summary import fmt
from .sweep import _open_table, evaluate
from .table import ResultsTable, latest, read_rows, read_sidecar, write_sidecar

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
    from scipy.optimize import OptimizeResult

__all__ = [
    "tune",
    "TuneSpec",
    "TuneResult",
    "DEFAULT_PARAMS",
    "TUNE_HORIZON",
    "default_bounds",
    "default_limit",
    "OBJECTIVES",
]

#: Gains tuned by default per robot (the paper's structure: omni one k_p and one k_d for all).
DEFAULT_PARAMS = {get(n).robot_name: get(n).default_tuned for n in CASES}
#: Default tuning horizon (s) and band start (s); the final check uses the scenario's full run.
TUNE_HORIZON = {get(n).robot_name: get(n).tune_horizon for n in CASES}
OBJECTIVES = ("band", "band_position_m", "band_angles_rad")
_INFEASIBLE = 100.0
_FAILED = 1000.0
TABLE = "evaluations.csv"
SIDECAR = "tune.json"
VERIFY = "verification.csv"


def default_bounds(case: str, names: Sequence[str]) -> dict[str, tuple[float, float]]:
    """The paper's value ÷ 10 … × 10 for each name."""
    pv = paper_values(case, names)
    out = {}
    for n in names:
        if pv[n] is None:
            raise SweepError(f"{n}: the paper's gains differ within this group; give its range with --bounds {n}=LO:HI")
        out[n] = (pv[n] / 10.0, pv[n] * 10.0)
    return out


def default_limit(case: str) -> list[float]:
    """The paper's printed limit on every actuator (omni: 3 N·m), else ``robot.effort_limits`` (N·m)."""
    return get(check_case(case)).default_limits(scenario_defaults(case)["effort_limits"])


class _Abort(BaseException):
    """Carries an mmdyn error out of differential_evolution (which rewraps ValueErrors)."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


@dataclass
class TuneResult:
    """What :func:`tune` found (rows are sweep-table rows, see :mod:`.run`)."""

    case: str
    params: list[str]
    limit: list[float]
    objective: str
    require_stability: bool
    best: dict[str, Any] | None
    paper: dict[str, Any] | None
    verification: dict[str, dict[str, Any]]
    n_evaluations: int
    n_new: int
    generations: int
    message: str
    out: Path
    executor: str
    wall_s: float
    files: list[Path] = field(default_factory=list)
    #: ``"tuned"`` (``best`` is feasible and within the bounds) or ``"infeasible"``.
    outcome: str = "tuned"
    #: When infeasible: the in-bounds evaluation closest to feasible, and why it fails.
    closest: dict[str, Any] | None = None
    why: str | None = None


class _Evaluator:
    """Rows for parameter sets: from the table if there, else run as a batch (and appended)."""

    def __init__(self, space: SweepSpec, table: ResultsTable, executor: Executor, progress: bool, desc: str) -> None:
        self.space, self.table, self.executor, self.progress, self.desc = space, table, executor, progress, desc
        rows = latest(table.rows)
        self.cache = {r["key"]: r for r in rows}
        self.next_id = 1 + max((r["point"] for r in rows), default=-1)
        self.n_new = 0
        self.order: list[str] = []

    def rows(self, params_list: Sequence[Mapping[str, float]]) -> list[dict[str, Any]]:
        pts = [Point(-1, {k: float(v) for k, v in p.items()}) for p in params_list]
        todo: dict[str, Point] = {}
        for p in pts:
            if p.key not in self.cache and p.key not in todo:
                todo[p.key] = Point(self.next_id, p.params)
                self.next_id += 1
        if todo:
            new = evaluate(self.space, list(todo.values()), self.table, self.executor, progress=self.progress,
                           desc=self.desc)  # fmt: skip
            for r in new:
                self.cache[r["key"]] = r
            self.n_new += len(new)
        for p in pts:
            if p.key not in self.order:
                self.order.append(p.key)
        return [self.cache[p.key] for p in pts]


def _limit_vector(limit: float | Sequence[float], actuators: Sequence[str]) -> list[float]:
    n = len(actuators)
    lim = np.atleast_1d(np.asarray(limit, dtype=float))
    if lim.size == 1:
        lim = np.full(n, float(lim[0]))
    if lim.shape != (n,):
        raise SweepError(
            f"--limit {','.join(f'{v:g}' for v in lim)}: give one value (N·m) for all actuators or one "
            f"per actuator ({n}: {', '.join(actuators)})"
        )
    if not np.all(np.isfinite(lim) & (lim > 0)):
        raise SweepError(f"--limit must be > 0 N·m, got {lim.tolist()}")
    return lim.tolist()


def _check_bounds(
    case: str, params: list[str], bounds: Mapping[str, tuple[float, float]] | None
) -> dict[str, tuple[float, float]]:
    """The search range of each tuned name: ``bounds`` where given (0 < LO < HI), else the default."""
    b = default_bounds(case, [p for p in params if p not in (bounds or {})]) if params else {}
    for k, v in dict(bounds or {}).items():
        if k not in params:
            check_names(case, [k])
            raise SweepError(f"--bounds {k}: {k} is not tuned (--params {','.join(params)})")
        lo, hi = float(v[0]), float(v[1])
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise SweepError(f"--bounds {k}={lo:g}:{hi:g}: need 0 < LO < HI (gains must be > 0)")
        b[k] = (lo, hi)
    return {k: b[k] for k in params}


@dataclass
class TuneSpec:
    """What a tuning runs: the settings of :func:`tune`, checked, with the defaults filled in
    (:meth:`build`), and the rules that judge an evaluation (feasible, score, why not)."""

    case: str
    params: list[str]
    bounds: dict[str, tuple[float, float]]
    limit: list[float]
    objective: str
    require_stability: bool
    seed: int
    popsize: int
    maxiter: int
    tol: float
    verify: bool
    quick: bool
    #: The sweep space of one evaluation (its horizon is the tuning horizon).
    space: SweepSpec
    #: The scenario's defaults (:func:`~.space.scenario_defaults`).
    defaults: dict[str, Any]

    @classmethod
    def build(
        cls,
        case: str,
        *,
        params: Sequence[str] | None = None,
        bounds: Mapping[str, tuple[float, float]] | None = None,
        limit: float | Sequence[float] | None = None,
        objective: str = "band",
        require_stability: bool = True,
        t_final: float | None = None,
        band_after: float | None = None,
        quick: bool = False,
        seed: int = 0,
        popsize: int = 8,
        maxiter: int = 12,
        tol: float = 0.01,
        verify: bool = True,
    ) -> TuneSpec:
        """Check the settings of :func:`tune` (mmdyn errors naming the option) and fill the defaults."""
        c = get(check_case(case))
        params = list(c.default_tuned if not params else params)
        check_names(case, params)
        if len(set(params)) != len(params):
            raise SweepError(f"--params {','.join(params)}: a name is repeated")
        if objective not in OBJECTIVES:
            raise SweepError(f"--objective {objective!r}: one of {', '.join(OBJECTIVES)}")
        b = _check_bounds(case, params, bounds)
        if popsize < 1 or maxiter < 0:
            raise SweepError("popsize must be ≥ 1 and maxiter ≥ 0")
        defaults = scenario_defaults(case, quick)
        lim = _limit_vector(default_limit(case) if limit is None else limit, defaults["actuators"])
        if t_final is None and not quick:
            t_final, default_after = c.tune_horizon
            t_final = min(t_final, defaults["t_final"])
            if band_after is None:
                band_after = default_after
        space = SweepSpec(case, random={k: RandomRange(lo, hi, True) for k, (lo, hi) in b.items()}, samples=1,
                          seed=seed, quick=quick, t_final=t_final, band_after=band_after)  # fmt: skip
        return cls(
            case,
            params,
            b,
            lim,
            objective,
            bool(require_stability),
            int(seed),
            int(popsize),
            int(maxiter),
            float(tol),
            bool(verify),
            bool(quick),
            space,
            defaults,
        )

    def options(self) -> dict[str, Any]:
        """The tuning's settings as stored in the sidecar (``--resume`` must match them)."""
        return {"tune": {"params": self.params, "limit_N_m": self.limit, "objective": self.objective,
                         "require_stability": self.require_stability, "seed": self.seed, "popsize": self.popsize,
                         "maxiter": self.maxiter, "tol": self.tol, "verify": self.verify}}  # fmt: skip

    @property
    def actuators(self) -> list[str]:
        """The case's actuator names, in the limit's order."""
        return self.defaults["actuators"]

    def paper_values(self) -> dict[str, float | None]:
        """The paper's value of each tuned gain (None for a group whose entries differ)."""
        return paper_values(self.case, self.params)

    def x0(self) -> np.ndarray | None:
        """log10 of the paper's gains when they are within the bounds (in the first population)."""
        pv, b = self.paper_values(), self.bounds
        if all(pv[k] is not None and b[k][0] <= pv[k] <= b[k][1] for k in self.params):
            return np.log10([pv[k] for k in self.params])
        return None

    def to_params(self, x: ArrayLike) -> dict[str, float]:
        """The gains of a point ``x`` of the search space (log10 of the gains)."""
        return {k: float(10.0**xi) for k, xi in zip(self.params, np.asarray(x, dtype=float))}

    def ratio(self, row: Mapping[str, Any]) -> float | None:
        """max over actuators of peak |τ_cmd| / limit (None if not finite)."""
        vals = [row.get(f"peak_tau_cmd.{a}") for a in self.actuators]
        if any(v is None or not math.isfinite(v) for v in vals):
            return None
        return float(max(v / lim_a for v, lim_a in zip(vals, self.limit)))

    @staticmethod
    def stable(row: Mapping[str, Any]) -> bool:
        """The stability conditions hold in ``row``: margin > 0 and, where defined, (31)'s ratio ≤ 1."""
        margin, c31 = row.get("stability_margin"), row.get("c31_max_ratio")
        return margin is not None and margin > 0 and (c31 is None or c31 <= 1.0)

    def feasible(self, row: Mapping[str, Any]) -> bool:
        """``row`` ran, its peak |u| is within the limit and (if required) it is :meth:`stable`."""
        r = self.ratio(row)
        return (row["status"] == "ok" and r is not None and r <= 1.0
                and (not self.require_stability or self.stable(row)))  # fmt: skip

    def in_bounds(self, row: Mapping[str, Any]) -> bool:
        """Every tuned gain of ``row`` is within its bounds (to 1e-9 relative)."""
        b = self.bounds
        vals = [row.get(k) for k in self.params]
        return all(v is not None and b[k][0] * (1 - 1e-9) <= v <= b[k][1] * (1 + 1e-9)
                   for k, v in zip(self.params, vals))  # fmt: skip

    def score(self, row: Mapping[str, Any]) -> float:
        """log10(objective) if feasible, ``100 + peak/limit`` if not, ``1000`` if the run failed."""
        v = row.get(self.objective)
        if row["status"] != "ok" or v is None or not math.isfinite(v) or v <= 0:
            return _FAILED
        if not self.feasible(row):
            r = self.ratio(row)
            return _INFEASIBLE + (r if r is not None else 10.0)
        return float(np.log10(v))

    def why(self, row: Mapping[str, Any]) -> str:
        """Why evaluation ``row`` is not feasible (a sentence)."""
        if row["status"] != "ok":
            return f"the run {row['status']}: {row.get('message') or 'non-finite metrics'}"
        reasons = []
        r = self.ratio(row)
        if r is None:
            reasons.append("no finite peak |u|")
        elif r > 1.0:
            over = max(((row[f"peak_tau_cmd.{a}"] / lim_a, a, row[f"peak_tau_cmd.{a}"], lim_a)
                        for a, lim_a in zip(self.actuators, self.limit)))  # fmt: skip
            reasons.append(
                f"peak |u| {over[2]:.4g} N·m on {over[1]} is over the limit {over[3]:g} N·m by "
                f"{over[2] - over[3]:.4g} N·m ({over[0]:.3g} × the limit)"
            )
        if self.require_stability and not self.stable(row):
            margin, c31 = row.get("stability_margin"), row.get("c31_max_ratio")
            if margin is None or not margin > 0:
                cond = get(self.case).stability_condition
                reasons.append(f"stability condition {cond} violated (margin {fmt(margin)} 1/s, needs > 0)")
            if c31 is not None and c31 > 1.0:
                reasons.append(f"stability condition (31) violated (max ratio {c31:.4g}, needs ≤ 1)")
        v = row.get(self.objective)
        if v is None or not math.isfinite(v) or v <= 0:
            reasons.append(f"no finite positive {self.objective}")
        return "; ".join(reasons) or "not feasible"


def tune(
    case: str,
    out: str | Path,
    *,
    params: Sequence[str] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    limit: float | Sequence[float] | None = None,
    objective: str = "band",
    require_stability: bool = True,
    t_final: float | None = None,
    band_after: float | None = None,
    quick: bool = False,
    seed: int = 0,
    popsize: int = 8,
    maxiter: int = 12,
    tol: float = 0.01,
    verify: bool = True,
    resume: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    in_process: bool = False,
    executor: Executor | None = None,
    progress: bool = True,
    plots: bool = True,
    command: str | None = None,
    force: bool = False,
) -> TuneResult:
    """Tune ``case``'s gains (see the module docstring).

    Args:
        case: ``omni``, ``diff-circle``, ``diff-lemniscate`` or ``diff-lissajous``.
        out: output folder.
        params: gain names to tune (default :data:`DEFAULT_PARAMS`; names:
            :mod:`mmdyn.cases.gains`); the other gains keep the paper's values.
        bounds: ``{name: (lo, hi)}`` search ranges (> 0; default :func:`default_bounds`).
        limit: torque limit, N·m: one for all actuators or one per actuator (default
            :func:`default_limit`).
        objective: the band to minimise (:data:`OBJECTIVES`).
        require_stability: require the stability conditions (see the module docstring).
        t_final, band_after: tuning horizon and band start, s (default
            :data:`TUNE_HORIZON`, or the scenario's with ``quick``).
        seed, popsize, maxiter, tol: differential evolution's (population = popsize ×
            number of gains; at most (maxiter + 1) × population evaluations).
        verify: re-run the paper's and the best gains over the scenario's full horizon
            when the tuning horizon is shorter.
        resume: continue the tuning in ``out`` (same options).
        workers / scheduler / in_process / executor: where to run (as :func:`run_sweep`).
        progress, plots, command: progress output, figure, the command line for the report.
        force: write into ``out`` even if it holds files mmdyn did not write there.

    Returns:
        a :class:`TuneResult`; ``outcome == "infeasible"`` (and ``best`` None) when no
        evaluated gains within ``bounds`` meet the limit (and stability conditions).
    """
    from ..optional import require

    require("scipy.optimize", feature="mmdyn tune", extra="cluster")
    t0 = time.perf_counter()
    spec = TuneSpec.build(case, params=params, bounds=bounds, limit=limit, objective=objective,
                          require_stability=require_stability, t_final=t_final, band_after=band_after, quick=quick,
                          seed=seed, popsize=popsize, maxiter=maxiter, tol=tol, verify=verify)  # fmt: skip
    out = Path(out)
    with io.OutputFolder(out, force=force):  # one writer per folder; nobody else's files overwritten
        table = _open_table(spec.space, out, row_columns(spec.space), 0, resume=resume, extra=spec.options(),
                            table_name=TABLE, sidecar_name=SIDECAR, what="tuning")  # fmt: skip
        run = _TuneRun()
        try:
            with (make_executor(workers=workers, scheduler=scheduler, in_process=in_process) if executor is None
                  else _Entered(executor)) as ex:  # fmt: skip
                _search(spec, run, table, ex, out, resume, progress)
        except KeyboardInterrupt:
            print(
                f"mmdyn tune: interrupted; {len(latest(table.rows))} evaluations are in {table.path}; continue with "
                f"the same command and --resume",
                file=sys.stderr,
            )
            raise
        finally:
            table.close()
        return _finish(spec, run, out, plots, command, t0)


@dataclass
class _TuneRun:
    """What a tuning found so far (filled by :func:`_search`)."""

    desc: str = "in-process"
    generations: int = 0
    message: str = ""
    paper_row: dict[str, Any] | None = None
    best: dict[str, Any] | None = None
    closest: dict[str, Any] | None = None
    verification: dict[str, Any] = field(default_factory=dict)
    ev: _Evaluator | None = None


class _BatchMap:
    """differential_evolution's ``workers``: evaluates a generation as one batch of sweep points."""

    def __init__(self, spec: TuneSpec, ev: _Evaluator) -> None:
        self.spec, self.ev = spec, ev

    def __call__(self, func: Callable[[np.ndarray], float], iterable: Iterable[ArrayLike]) -> list[float]:
        xs = [np.array(x, dtype=float) for x in iterable]
        try:
            self.ev.rows([self.spec.to_params(x) for x in xs])
        except MmdynError as exc:
            raise _Abort(exc) from exc
        return [func(x) for x in xs]


def _search(
    spec: TuneSpec, run: _TuneRun, table: ResultsTable, ex: Executor, out: Path, resume: bool, progress: bool
) -> None:
    """Differential evolution on ``ex``, then the best, the paper's and the verification rows into ``run``."""
    b, case = spec.bounds, spec.case
    run.desc = getattr(ex, "description", "")
    if progress:
        print(
            f"mmdyn tune: {case}, gains {', '.join(spec.params)} in "
            + ", ".join(f"[{b[k][0]:.3g}, {b[k][1]:.3g}]" for k in spec.params)
            + f", peak |τ| ≤ {_limits_text(spec.limit)} N·m, horizon {spec.space.t_final:g} s (band after "
            f"{spec.space.band_after:g} s); on {run.desc}",
            file=sys.stderr,
        )
    run.ev = ev = _Evaluator(spec.space, table, ex, progress, f"tune {case}")
    res = _differential_evolution(spec, run, ev, progress)
    run.message = str(res.message).rstrip(".")
    pv = spec.paper_values()
    run.paper_row = ev.rows([{k: pv[k] for k in spec.params if pv[k] is not None}])[0]
    # the paper's gains are a comparison, not a candidate, when outside the bounds
    evals = [r for r in (ev.cache[k] for k in ev.order) if spec.in_bounds(r)]
    good = [r for r in evals if spec.feasible(r) and spec.score(r) < _INFEASIBLE]
    run.best = min(good, key=spec.score) if good else None
    if run.best is None and evals:
        run.closest = min(evals, key=spec.score)
    if spec.verify and run.best is not None and spec.space.t_final < spec.defaults["t_final"] - 1e-9:
        run.verification = _verify(spec, run, ex, out, resume, progress)


def _differential_evolution(spec: TuneSpec, run: _TuneRun, ev: _Evaluator, progress: bool) -> OptimizeResult:
    """scipy's differential evolution over log10 of the gains (seeded, deferred, no polish)."""
    from ..optional import require

    differential_evolution = require("scipy.optimize", feature="mmdyn tune", extra="cluster").differential_evolution
    lo = np.log10([spec.bounds[k][0] for k in spec.params])
    hi = np.log10([spec.bounds[k][1] for k in spec.params])

    def objective_fn(x: np.ndarray) -> float:
        return spec.score(ev.cache[Point(-1, spec.to_params(x)).key])

    def callback(intermediate_result: OptimizeResult) -> None:
        run.generations += 1
        if progress:
            f = float(intermediate_result.fun)
            text = f"{spec.objective} {10**f:.4g}" if f < _INFEASIBLE else "no feasible gains yet"
            print(
                f"mmdyn tune: generation {run.generations}: best {text} at "
                + ", ".join(f"{k} = {v:.4g}" for k, v in spec.to_params(intermediate_result.x).items())
                + f" ({len(ev.cache)} evaluations)",
                file=sys.stderr,
            )

    try:
        return differential_evolution(
            objective_fn, list(zip(lo, hi)), strategy="best1bin", maxiter=spec.maxiter, popsize=spec.popsize,
            tol=spec.tol, mutation=(0.5, 1.0), recombination=0.7, rng=np.random.default_rng(spec.seed),
            callback=callback, polish=False, init="latinhypercube", updating="deferred", workers=_BatchMap(spec, ev),
            x0=spec.x0(),
        )  # fmt: skip
    except _Abort as a:
        raise a.exc from None


def _verify(spec: TuneSpec, run: _TuneRun, ex: Executor, out: Path, resume: bool, progress: bool) -> dict[str, Any]:
    """The paper's and the best gains re-run over the scenario's full horizon (``verification.csv``)."""
    vspace = SweepSpec(spec.case, random=spec.space.random, samples=1, seed=spec.seed, quick=spec.quick)
    vtable = _verify_table(vspace, out, resume)
    try:
        vev = _Evaluator(vspace, vtable, ex, progress, f"verify {spec.case} ({vspace.t_final:g} s)")
        vp, vb = vev.rows([_params_of(run.paper_row, spec.params), _params_of(run.best, spec.params)])
    finally:
        vtable.close()
    return {"paper": vp, "best": vb, "t_final": vspace.t_final, "band_after": vspace.band_after}


def _finish(spec: TuneSpec, run: _TuneRun, out: Path, plots: bool, command: str | None, t0: float) -> TuneResult:
    """The :class:`TuneResult` and its files: ``result.json``, ``tune.png``, ``tune.md``, the sidecar."""
    evals = latest(read_rows(out / TABLE)[1])
    best, closest = run.best, run.closest
    files: list[Path] = []
    result = TuneResult(
        spec.case,
        spec.params,
        spec.limit,
        spec.objective,
        spec.require_stability,
        best,
        run.paper_row,
        run.verification,
        len(evals),
        run.ev.n_new if run.ev is not None else 0,
        run.generations,
        run.message,
        out,
        run.desc,
        time.perf_counter() - t0,
        outcome="tuned" if best is not None else "infeasible",
        closest=closest,
        why=spec.why(closest)
        if closest is not None
        else (None if best is not None else "no gains within the bounds were evaluated"),
    )
    pv = spec.paper_values()
    payload = _payload(result, spec.space, spec.bounds, spec.ratio, spec.feasible, pv)
    io.write_json(out / "result.json", payload)
    if plots:
        files.append(tune_plot(out / "tune.png", spec.case, evals, spec.params, objective=spec.objective,
                               feasible=spec.feasible, best=best, paper=pv,
                               title=f"{spec.case}: {spec.objective} over the evaluations (peak |τ| ≤ "
                               f"{_limits_text(spec.limit)} N·m; {len(evals)} runs)"))  # fmt: skip
    io.write_text(
        out / "tune.md",
        _markdown(
            result,
            payload,
            command,
            [TABLE, SIDECAR, "result.json", "tune.md"]
            + ([VERIFY] if run.verification else [])
            + [f.name for f in files],
        ),
    )
    sidecar = read_sidecar(out / SIDECAR)
    sidecar.update(state="complete", evaluations=len(evals), finished=time.strftime("%Y-%m-%dT%H:%M:%S"))
    write_sidecar(out / SIDECAR, sidecar)
    result.files = files
    result.wall_s = time.perf_counter() - t0
    return result


def _params_of(row: Mapping[str, Any], params: Sequence[str]) -> dict[str, float]:
    return {k: row[k] for k in params if row.get(k) is not None}


def _verify_table(vspace: SweepSpec, out: Path, resume: bool) -> ResultsTable:
    cols = row_columns(vspace)
    path = out / VERIFY
    if path.exists():
        return ResultsTable.resume(path, cols)
    return ResultsTable.create(path, cols)


class _Entered:
    """An executor the caller has already entered (not closed here)."""

    def __init__(self, ex: Executor) -> None:
        self.ex = ex

    def __enter__(self) -> Executor:
        return self.ex

    def __exit__(self, *exc: object) -> None:
        return None


def _limits_text(lim: Sequence[float]) -> str:
    return f"{lim[0]:g}" if len(set(lim)) == 1 else "[" + ", ".join(f"{v:g}" for v in lim) + "]"


def _summary_row(
    row: Mapping[str, Any] | None,
    params: Sequence[str],
    ratio: Callable[[Mapping[str, Any]], float | None],
    feasible: Callable[[Mapping[str, Any]], bool],
) -> dict[str, Any] | None:
    if row is None:
        return None
    worst = None
    acts = [k for k in row if k.startswith("peak_tau_cmd.")]
    if acts and all(row[k] is not None for k in acts):
        worst = max(acts, key=lambda k: row[k])[len("peak_tau_cmd.") :]
    keep = ["status", "message", "band", "band_position_m", "band_angles_rad", "peak_tau_cmd", "stability_margin",
            "c31_max_ratio", "wall_s"]  # fmt: skip
    return {"gains": {k: row.get(k) for k in params},
            "all_gains": {k.removeprefix("gain."): v for k, v in row.items() if k.startswith("gain.")},
            **{k: row.get(k) for k in keep if k in row}, "peak_tau_actuator": worst, "peak_over_limit": ratio(row),
            "feasible": feasible(row), "band_per_coordinate": {k.removeprefix("band."): v for k, v in row.items()
                                                                   if k.startswith("band.")}}  # fmt: skip


def _payload(
    result: TuneResult,
    space: SweepSpec,
    bounds: Mapping[str, tuple[float, float]],
    ratio: Callable[[Mapping[str, Any]], float | None],
    feasible: Callable[[Mapping[str, Any]], bool],
    pv: Mapping[str, float | None],
) -> dict[str, Any]:
    v = result.verification
    return {
        "case": result.case, "outcome": result.outcome, "objective": result.objective, "tuned": result.params,
        "bounds": {k: list(b) for k, b in bounds.items()}, "limit_N_m": result.limit,
        "require_stability": result.require_stability,
        "horizon": {"t_final_s": space.t_final, "band_after_s": space.band_after, "dt_s": space.dt},
        "paper_values": pv,
        "paper": _summary_row(result.paper, result.params, ratio, feasible),
        "best": _summary_row(result.best, result.params, ratio, feasible),
        "closest_infeasible": (dict(_summary_row(result.closest, result.params, ratio, feasible), why=result.why)
                               if result.closest is not None else None),
        "infeasible_reason": result.why if result.outcome == "infeasible" else None,
        "verification": ({"t_final_s": v["t_final"], "band_after_s": v["band_after"],
                          "paper": _summary_row(v["paper"], result.params, ratio, feasible),
                          "best": _summary_row(v["best"], result.params, ratio, feasible)} if v else None),
        "optimiser": {"method": "scipy.optimize.differential_evolution (log10 gains, best1bin, deferred)",
                      "generations": result.generations, "evaluations": result.n_evaluations,
                      "new_evaluations": result.n_new, "message": result.message},
        "executor": result.executor,
    }  # fmt: skip


def _table_line(label: str, s: Mapping[str, Any] | None, params: Sequence[str]) -> str:
    """One row of the tuning report's gains table (``s``: a judged evaluation, or None)."""
    if s is None:
        return f"| {label} | " + " | ".join("–" for _ in params) + " | " + " | ".join("–" for _ in range(8)) + " |"
    if s["status"] != "ok":
        return (
            f"| {label} | " + " | ".join(fmt(s["gains"][k]) for k in params) + f" | {s['status']}: "
            f"{s['message'][:80]} |" + " |" * 7
        )
    return (
        f"| {label} | "
        + " | ".join(fmt(s["gains"][k]) for k in params)
        + f" | {fmt(s['band'])} | {fmt(s['band_position_m'])} | {fmt(s['band_angles_rad'])} | "
        f"{fmt(s['peak_tau_cmd'])} | {s['peak_tau_actuator'] or '–'} | {fmt(s['peak_over_limit'])} | "
        f"{fmt(s['stability_margin'])} | {fmt(s['feasible'])} |"
    )


def _markdown(result: TuneResult, p: Mapping[str, Any], command: str | None, files: Sequence[str]) -> str:
    case = result.case
    ref = get(case).gains_table
    units = parameters(case)
    line = _table_line
    lines = [f"# Tuning {case}", ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    if result.outcome == "infeasible":
        c = p["closest_infeasible"]
        lines += [
            "**Outcome: infeasible.** No evaluated gains within the bounds ("
            + ", ".join(f"{k} ∈ [{fmt(lo)}, {fmt(hi)}]" for k, (lo, hi) in p["bounds"].items())
            + ") meet the constraints; nothing here is tuned."
            + (
                " Closest to feasible: "
                + ", ".join(f"{k} = {fmt(v)}" for k, v in c["gains"].items())
                + f" — {c['why']}."
                if c
                else f" {result.why}."
            ),
            "",
        ]
    else:
        lines += ["**Outcome: tuned** (feasible gains within the bounds).", ""]
    h = p["horizon"]
    lines += [f"Minimise the {result.objective} (max |e| over the coordinates after {h['band_after_s']:g} s; m for "
              f"positions, rad for angles) over {', '.join(f'{k} ({units[k].unit})' for k in result.params)}, "
              f"subject to peak |τ| ≤ {_limits_text(result.limit)} N·m on every actuator (unsaturated control, whole "
              f"run)" + (get(case).stability_text if result.require_stability else "")
              + f"; runs of {h['t_final_s']:g} s at dt = {h['dt_s']:g} s.", "",
              f"Optimiser: {p['optimiser']['method']}; {p['optimiser']['generations']} generations, "
              f"{p['optimiser']['evaluations']} evaluations ({p['optimiser']['new_evaluations']} run now); "
              f"{p['optimiser']['message']}. Executed on {result.executor}.", ""]  # fmt: skip
    head = (
        "| gains | " + " | ".join(result.params) + " | band (m/rad) | position band (m) | angle band (rad) | "
        "peak \\|τ\\| (N·m) | at | peak / limit | stability margin (1/s) | feasible |"
    )
    sep = "|" + "---|" * (len(result.params) + 9)

    lines += [
        f"## At the tuning horizon ({h['t_final_s']:g} s)",
        "",
        head,
        sep,
        line(f"paper ({ref})", p["paper"], result.params),
        line("tuned", p["best"], result.params)
        if p["best"] is not None or p["closest_infeasible"] is None
        else line("closest (infeasible)", p["closest_infeasible"], result.params),
        "",
    ]
    v = p["verification"]
    if v:
        lines += [
            f"## Over the scenario's full run ({v['t_final_s']:g} s, band after {v['band_after_s']:g} s)",
            "",
            head,
            sep,
            line(f"paper ({ref})", v["paper"], result.params),
            line("tuned", v["best"], result.params),
            "",
        ]
    if p["best"] is None:
        lines += [
            "No evaluated gains were feasible (torque within the limit"
            + (", stability conditions" if result.require_stability else "")
            + "): widen --bounds, raise --limit or add generations.",
            "",
        ]
    else:
        bb = p["best"]
        pc = bb["band_per_coordinate"]
        lines += ["Tuned band per coordinate: " + ", ".join(f"{k} {fmt(x)}" for k, x in pc.items()), ""]
    lines += ["## Files", ""] + [f"- `{f}`" for f in files] + [""]
    return "\n".join(lines)
