r"""Running a sweep: points → executor → table, summary and plots in one folder.

:func:`run_sweep` writes, in ``out``:

* ``sweep.json`` — the sidecar: the spec (:meth:`SweepSpec.to_dict`), the table's
  columns, the number of points, mmdyn's version, and the state (``running`` /
  ``complete``), written atomically at the start and the end;
* ``results.csv`` — one row per finished run, appended and fsync'ed as each finishes
  (:mod:`.table`; columns: :mod:`.run`);
* at the end: ``summary.json``, ``summary.md`` (statistics, robustness table) and the
  PNG figures (:mod:`.plots`).

With ``resume=True`` an existing folder is continued: the stored spec must equal this
one (else :class:`~mmdyn.exceptions.SweepResumeError` lists the differences), torn or
unreadable rows are dropped and only the points not in the table run.  Without it, a
folder that already holds a sweep is refused (nothing is overwritten).  The folder is an
:class:`mmdyn.io.OutputFolder`: locked (one writer), and refused if it holds files mmdyn
did not write there unless ``force=True``.  Ctrl-C stops
the sweep cleanly: finished rows stay, the executor shuts down, and the message says how
to resume.

:func:`evaluate` is the loop underneath (also used by :mod:`.tune`): run points on an
executor and append each row as it arrives.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import io
from ..exceptions import SweepError, SweepResumeError
from .execute import Executor, make_executor
from .plots import sweep_plots
from .run import row_columns, run_point
from .space import Point, SweepSpec
from .summary import summarise, summary_markdown
from .table import ResultsTable, latest, read_sidecar, write_sidecar

__all__ = ["SweepResult", "run_sweep", "evaluate", "failure_row", "TABLE", "SIDECAR"]

TABLE = "results.csv"
SIDECAR = "sweep.json"


@dataclass
class SweepResult:
    """What :func:`run_sweep` did: the rows (one per point), counts, files."""

    spec: SweepSpec
    out: Path
    rows: list[dict[str, Any]]
    n_points: int
    n_skipped: int
    n_run: int
    dropped: int
    summary: dict[str, Any]
    executor: str
    wall_s: float
    files: list[Path] = field(default_factory=list)

    @property
    def table(self) -> Path:
        """The results table, ``out/results.csv``."""
        return self.out / TABLE

    @property
    def counts(self) -> dict[str, int]:
        """Rows by status: ``ok``, ``diverged``, ``failed`` and the ``total``."""
        return self.summary["counts"]


def failure_row(point: Point, exc: BaseException) -> dict[str, Any]:
    """The row of a point whose task failed outside :func:`~.run.run_point` (e.g. its worker died)."""
    row = {"point": point.id, "key": point.key, **point.params, "perturb_sample": point.perturb_sample,
           "status": "failed", "diverged": False,
           "message": " ".join(f"{type(exc).__name__}: {exc}".split())[:1000]}  # fmt: skip
    for body, f in (point.factors or {}).items():
        row[f"factor.{body}"] = f
    return row


def evaluate(spec: SweepSpec, points: Sequence[Point], table: ResultsTable, executor: Executor, *,
             progress: bool = True, desc: str = "sweep") -> list[dict[str, Any]]:  # fmt: skip
    """Run ``points`` on ``executor`` (entered), appending each row to ``table`` as it finishes."""
    from tqdm.auto import tqdm

    spec_d = spec.to_dict()
    tasks = [(spec_d, p.as_dict()) for p in points]
    new: list[dict[str, Any]] = []
    counts = {"ok": 0, "diverged": 0, "failed": 0}
    with tqdm(total=len(points), desc=desc, unit="run", disable=not progress, file=sys.stderr, leave=False,
              dynamic_ncols=True) as bar:  # fmt: skip
        for i, outcome in executor.imap_unordered(run_point, tasks, [p.key for p in points]):
            row = failure_row(points[i], outcome) if isinstance(outcome, BaseException) else outcome
            row = table.append(row)
            new.append(row)
            counts[row["status"]] += 1
            bar.set_postfix(counts, refresh=False)
            bar.update(1)
    return new


def _open_table(spec: SweepSpec, out: Path, columns: list[str], n_points: int, *, resume: bool,
                extra: dict | None = None, table_name: str = TABLE, sidecar_name: str = SIDECAR,
                what: str = "sweep") -> ResultsTable:  # fmt: skip
    """The folder's table: created, or resumed if the stored spec matches (call with the
    folder open as an :class:`mmdyn.io.OutputFolder`)."""
    import mmdyn

    table_path, sidecar = out / table_name, out / sidecar_name
    if sidecar.exists() or table_path.exists():
        if not resume:
            raise SweepError(
                f"{out} already holds a {what} ({table_path.name}); pass --resume to continue it, or "
                f"choose another --out folder (nothing was overwritten)"
            )
        if not sidecar.exists():
            raise SweepResumeError(
                f"{table_path} has no sidecar {sidecar.name}: cannot tell which {what} wrote it; use a new --out folder"
            )
        stored = read_sidecar(sidecar)
        diffs = spec.differences(stored.get("spec", {}))
        if extra is not None:
            diffs += [f"{k}: stored {stored.get(k)!r}, given {v!r}" for k, v in extra.items() if stored.get(k) != v]
        if diffs:
            raise SweepResumeError(
                f"{out} holds a different {what} than the one asked for, so it cannot be resumed:\n  "
                + "\n  ".join(diffs)
                + "\nRerun with the stored options to resume it, or use a new --out folder."
            )
        return ResultsTable.resume(table_path, columns)
    out.mkdir(parents=True, exist_ok=True)
    write_sidecar(sidecar, {"kind": what, "mmdyn_version": mmdyn.__version__, "spec": spec.to_dict(),
                            "description": spec.describe(), "columns": columns, "n_points": n_points,
                            "table": table_name, "state": "running", "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
                            **(extra or {})})  # fmt: skip
    return ResultsTable.create(table_path, columns)


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    resume: bool = False,
    retry_failed: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    in_process: bool = False,
    executor: Executor | None = None,
    progress: bool = True,
    plots: bool = True,
    command: str | None = None,
    force: bool = False,
) -> SweepResult:
    """Run every point of ``spec`` not yet in ``out`` (see the module docstring).

    Args:
        spec: the sweep.
        out: output folder.
        resume: continue the sweep in ``out`` (same spec) instead of refusing the folder.
        retry_failed: with ``resume``, run again the points whose row says ``failed``.
        workers / scheduler / in_process: where to run (:func:`~.execute.make_executor`);
            or pass an entered ``executor``.
        progress: progress bar on stderr; plots: write the PNG figures.
        command: the command line, for the summary.
        force: write into ``out`` even if it holds files mmdyn did not write there.
    """
    with io.OutputFolder(out, force=force):  # one writer per folder; nobody else's files overwritten
        return _run_sweep(
            spec,
            out,
            resume=resume,
            retry_failed=retry_failed,
            workers=workers,
            scheduler=scheduler,
            in_process=in_process,
            executor=executor,
            progress=progress,
            plots=plots,
            command=command,
        )


def _run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    resume: bool = False,
    retry_failed: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    in_process: bool = False,
    executor: Executor | None = None,
    progress: bool = True,
    plots: bool = True,
    command: str | None = None,
) -> SweepResult:
    import mmdyn

    t0 = time.perf_counter()
    out = Path(out)
    columns = row_columns(spec)
    points = spec.points()
    table = _open_table(spec, out, columns, len(points), resume=resume)
    try:
        done = table.done_keys(retry_failed=retry_failed)
        todo = [p for p in points if p.key not in done]
        skipped = len(points) - len(todo)
        desc = "nothing to run"
        try:
            if todo:
                if executor is None:
                    with make_executor(workers=workers, scheduler=scheduler, in_process=in_process) as ex:
                        desc = ex.description
                        _note(
                            progress,
                            f"mmdyn sweep: {len(todo)} runs on {desc}"
                            + (f" ({skipped} already in {table.path})" if skipped else ""),
                        )
                        evaluate(spec, todo, table, ex, progress=progress, desc=f"sweep {spec.case}")
                else:
                    desc = getattr(executor, "description", type(executor).__name__)
                    evaluate(spec, todo, table, executor, progress=progress, desc=f"sweep {spec.case}")
        except KeyboardInterrupt:
            n = len(latest(table.rows))
            print(
                f"mmdyn sweep: interrupted; {n} of {len(points)} runs are in {table.path}; continue with the same "
                f"command and --resume",
                file=sys.stderr,
            )
            raise
        rows = latest(table.rows)
    finally:
        table.close()
    keys = {p.key for p in points}
    rows = [r for r in rows if r["key"] in keys]
    summary = summarise(spec, rows)
    files: list[Path] = []
    if plots:
        files = sweep_plots(spec, rows, out)
    names = [TABLE, SIDECAR, "summary.json", "summary.md"] + [p.name for p in files]
    io.write_json(out / "summary.json", dict(summary, executor=desc, files=names))
    io.write_text(out / "summary.md", summary_markdown(summary, files=names, executor=desc, command=command))
    sidecar = read_sidecar(out / SIDECAR)
    sidecar.update(
        state="complete" if len(rows) == len(points) else "incomplete",
        counts=summary["counts"],
        finished=time.strftime("%Y-%m-%dT%H:%M:%S"),
        mmdyn_version=mmdyn.__version__,
    )
    write_sidecar(out / SIDECAR, sidecar)
    return SweepResult(spec, out, rows, len(points), skipped, len(todo), table.dropped,
                       summary, desc, time.perf_counter() - t0, files)  # fmt: skip


def _note(progress: bool, text: str) -> None:
    if progress:
        print(text, file=sys.stderr)
