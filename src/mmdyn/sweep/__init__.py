r"""Gain tuning and Monte Carlo sweeps, on one core or a Dask cluster.

* :mod:`.params` — the gains a case can vary (names, units, the papers' values);
* :mod:`.space` — :class:`SweepSpec`: grids, seeded random draws, ±x % mass/inertia
  perturbations, run horizon; the command-line parsers;
* :mod:`.run` — :func:`run_point`: one point → one row of metrics (band, peak ``|τ|``,
  stability margin, diverged, wall time); a bad point is a row, not an exception;
* :mod:`.table` — the results CSV, appended and fsync'ed row by row, and its JSON sidecar;
* :mod:`.execute` — in-process or Dask distributed (embedded LocalCluster or an existing
  scheduler) executors;
* :mod:`.sweep` — :func:`run_sweep`: the whole sweep into a folder, resumable;
* :mod:`.summary` — statistics and the robustness table; :mod:`.plots` — the figures;
* :mod:`.tune` — :func:`tune`: differential evolution over sweep evaluations;
* :mod:`.bench` — :func:`benchmark`: runs per second with 1 and 2 workers.

Example::

    from mmdyn.sweep import SweepSpec, run_sweep, tune
    spec = SweepSpec("omni", grid={"kp": [1, 2, 4], "kd": [2, 3]}, t_final=40.0)
    res = run_sweep(spec, "sweeps/omni-grid")              # all cores (Dask LocalCluster)
    rob = run_sweep(SweepSpec("omni", perturb=0.1, perturb_samples=50, t_final=60.0),
                    "sweeps/omni-robust", scheduler="tcp://10.0.0.5:8786")
    best = tune("omni", "tuning/omni", limit=3.0)          # k_p, k_d for 3 N·m
"""

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".execute": ("DaskExecutor", "InProcessExecutor", "make_executor"),
    "..cases.gains": ("CASES", "GainParameter", "gains_for", "parameters"),
    ".run": ("row_columns", "run_point"),
    ".space": ("Point", "RandomRange", "SweepSpec", "parse_grid", "parse_random"),
    ".summary": ("summarise",),
    ".sweep": ("SweepResult", "run_sweep"),
    ".table": ("ResultsTable", "read_rows"),
    ".tune": ("TuneResult", "tune"),
})  # fmt: skip

__all__ = [
    "CASES",
    "DaskExecutor",
    "GainParameter",
    "InProcessExecutor",
    "Point",
    "RandomRange",
    "ResultsTable",
    "SweepResult",
    "SweepSpec",
    "TuneResult",
    "gains_for",
    "make_executor",
    "parameters",
    "parse_grid",
    "parse_random",
    "read_rows",
    "row_columns",
    "run_point",
    "run_sweep",
    "summarise",
    "tune",
]
