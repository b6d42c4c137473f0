r"""How fast sweeps run: runs per second in-process, with 1 Dask worker and with 2.

:func:`benchmark` times the same set of runs (a 1-D grid of ``runs`` values of k_p around
the paper's, so no two runs are the same) in one process: in-process (no Dask), then on
an embedded LocalCluster of 1 worker, then of 2 (or the ``workers`` given).  Each
cluster is warmed up first (one run per worker: imports, robot loading and compiled
kernels are not timed), then the timed runs are submitted at once and the wall time from
the first submission to the last result gives runs/s.  The ratio of the rates (2 workers
over 1) is the scaling; ``efficiency`` is the simulation time the workers reported over
(wall time × workers).  The metrics of every run are checked to be identical in every
mode.  Numbers depend on what else the machine is running: the load average before and
after is reported with them.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .execute import DaskExecutor, Executor, InProcessExecutor
from .run import run_point
from .space import SweepSpec

__all__ = ["benchmark", "machine", "format_benchmark"]

_VOLATILE = {"wall_s", "worker", "warnings"}


def machine() -> dict[str, Any]:
    """CPU model, logical cores, load average (1, 5, 15 min), Python, platform."""
    from ..perf.bench import machine_info

    return machine_info()


def _timed(executor: Executor, tasks: Sequence[tuple], keys: Sequence[str]
           ) -> tuple[float, list[dict]]:  # fmt: skip
    t0 = time.perf_counter()
    rows: list[Any] = [None] * len(tasks)
    for i, row in executor.imap_unordered(run_point, tasks, keys):
        if isinstance(row, BaseException):
            raise row
        rows[i] = row
    return time.perf_counter() - t0, rows


def _stats(elapsed: float, rows: list[dict], n_workers: int) -> dict[str, Any]:
    sim = float(sum(r["wall_s"] for r in rows))
    return {"workers": n_workers, "runs": len(rows), "wall_s": elapsed, "runs_per_s": len(rows) / elapsed,
            "mean_run_s": sim / len(rows), "efficiency": sim / (elapsed * n_workers),
            "processes": len({r["worker"] for r in rows})}  # fmt: skip


def benchmark(case: str = "omni", *, runs: int = 24, t_final: float = 20.0, band_after: float | None = None,
              workers: Sequence[int] = (1, 2), in_process: bool = True) -> dict[str, Any]:  # fmt: skip
    """Runs/s in-process and on LocalClusters of each size in ``workers`` (see the module docstring)."""
    from ..cases.gains import paper_values, parameters

    name = "kp"
    assert name in parameters(case)
    kp = paper_values(case, [name])[name]
    values = [float(v) for v in np.geomspace(kp / 1.5, kp * 1.5, runs)]
    spec = SweepSpec(case, grid={name: values}, t_final=t_final,
                     band_after=band_after if band_after is not None else t_final / 2)  # fmt: skip
    points = spec.points()
    d = spec.to_dict()
    tasks = [(d, p.as_dict()) for p in points]
    keys = [p.key for p in points]
    warm = SweepSpec(case, grid={name: [kp]}, t_final=min(t_final, 50 * spec.dt), band_after=0.0)
    warm_tasks = [(warm.to_dict(), warm.points()[0].as_dict())]
    out: dict[str, Any] = {"case": case, "runs": runs, "t_final_s": spec.t_final, "dt_s": spec.dt,
                           "steps_per_run": int(round(spec.t_final / spec.dt)), "machine_before": machine(),
                           "modes": {}}  # fmt: skip
    reference = None

    def check(rows: list[dict]) -> bool:
        nonlocal reference
        m = [{k: v for k, v in r.items() if k not in _VOLATILE} for r in rows]
        if reference is None:
            reference = m
            return True
        return m == reference

    if in_process:
        ex = InProcessExecutor()
        _timed(ex, warm_tasks, ["warm"])
        elapsed, rows = _timed(ex, tasks, keys)
        out["modes"]["in-process"] = dict(_stats(elapsed, rows, 1), identical=check(rows))
    for n in workers:
        with DaskExecutor(workers=int(n)) as ex:
            _timed(ex, warm_tasks * int(n), [f"warm{i}" for i in range(int(n))])
            elapsed, rows = _timed(ex, tasks, keys)
            out["modes"][f"dask-{n}"] = dict(_stats(elapsed, rows, int(n)), identical=check(rows),
                                             executor=ex.description)  # fmt: skip
    out["machine_after"] = machine()
    modes = out["modes"]
    if "dask-1" in modes and "dask-2" in modes:
        out["scaling_2_over_1"] = modes["dask-2"]["runs_per_s"] / modes["dask-1"]["runs_per_s"]
    out["identical_metrics"] = all(m["identical"] for m in modes.values())
    return out


def format_benchmark(b: dict[str, Any]) -> str:
    """A short text report of :func:`benchmark`'s result."""
    m = b["machine_before"]
    lines = [f"sweep benchmark: {b['case']}, {b['runs']} runs of {b['t_final_s']:g} s ({b['steps_per_run']} steps of "
             f"{b['dt_s']:g} s each)",
             f"machine: {m['cpu']}, {m['logical_cores']} logical cores, Python {m['python']}; load average "
             f"{_load(m)} before, {_load(b['machine_after'])} after"]  # fmt: skip
    lines.append(f"  {'mode':<12} {'runs/s':>8} {'wall s':>8} {'s/run':>8} {'efficiency':>10} {'processes':>9}")
    for k, s in b["modes"].items():
        lines.append(
            f"  {k:<12} {s['runs_per_s']:8.3f} {s['wall_s']:8.2f} {s['mean_run_s']:8.3f} "
            f"{s['efficiency']:10.2f} {s['processes']:9d}"
        )
    if "scaling_2_over_1" in b:
        lines.append(f"  scaling, 2 workers over 1: {b['scaling_2_over_1']:.2f}×")
    lines.append(f"  metrics identical in every mode: {'yes' if b['identical_metrics'] else 'NO'}")
    return "\n".join(lines)


def _load(m: dict[str, Any]) -> str:
    la = m.get("load_average")
    return "–" if not la else "/".join(f"{x:.2f}" for x in la)
