"""What a case's run produces and the helpers every case's :meth:`~mmdyn.cases.Case.run` uses.

* :class:`Claim` — a row of the report's claims table; :class:`CaseOutcome` — a case's runs,
  figures, claims, notes, tables; :func:`g` — a number as the report prints it;
* :func:`save_run`, :func:`replay`, :func:`run_continuous` (the adaptive cross-check),
  :func:`run_paper_models` (the ``paper`` and ``paper_controller`` runs on a case's printed
  model), :func:`run_text`, :func:`verdict`.

Files go to ``DIR/<case>/``: ``<run>.npz`` + ``<run>.json`` (atomic), the figures (PNG),
``replay.html`` (if :mod:`mmdyn.viz` is available).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, SupportsFloat

import numpy as np

from ..simulation import simulate_continuous
from .runs import Context, RunRecord, execute, relative_path

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .scenarios import Scenario

__all__ = [
    "Claim", "CaseOutcome", "g", "save_run", "replay", "run_continuous", "run_paper_models", "run_text", "verdict",
]  # fmt: skip


@dataclass
class Claim:
    """One row of the report's claims table: the paper's ``claim`` and value (``paper``), the
    ``measured`` number, what the paper's own model gives (``paper_model``), the ``verdict``
    (agrees, partly, differs, n/a) and ``why``."""

    claim: str
    paper: str
    measured: str
    paper_model: str
    verdict: str
    why: str = ""


@dataclass
class CaseOutcome:
    """What a case produced: its ``runs`` (:class:`~.runs.RunRecord` by key), settings, figures
    (caption, path), claims, notes, tables (caption, header, rows) and ``extra`` data, all under
    ``directory``."""

    name: str
    title: str
    directory: Path
    settings: dict
    runs: dict[str, RunRecord]
    figures: list[tuple[str, Path]] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def summary(self, root: Path | None = None) -> dict:
        """The outcome as JSON-ready data; file paths relative to ``root`` (the result folder)."""
        extra = {k: relative_path(v, root) if k == "replay" else v for k, v in self.extra.items()}
        return {
            "name": self.name, "title": self.title, "settings": self.settings,
            "runs": {k: r.summary(root) for k, r in self.runs.items()},
            "claims": [c.__dict__ for c in self.claims], "notes": self.notes, "extra": extra,
            "figures": {cap: relative_path(p, root) for cap, p in self.figures},
        }  # fmt: skip


def g(x: SupportsFloat | None, p: int = 2) -> str:
    """A number for the report (None → "–")."""
    if x is None:
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    x = float(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e4:
        return f"{x:.{max(p, 1) + (0 if abs(x) >= 1 else 1)}g}"
    return f"{x:.{p}g}"


def save_run(rec: RunRecord, directory: Path) -> None:
    """Save a successful run as ``directory/<key>.npz`` (+ its metrics) and list the file."""
    if rec.ok:
        rec.files.append(rec.result.save(directory / f"{rec.key}.npz", metrics=rec.metrics))


def replay(
    ctx: Context,
    outcome: CaseOutcome,
    robot: MobileManipulator,
    result: SimulationResult,
    paths: Mapping[str, np.ndarray],
    title: str | None = None,
) -> None:
    """Write ``outcome.directory/replay.html`` of ``result`` (a note instead without mmdyn.viz);
    ``title``: the case's (default: the outcome's)."""
    try:
        from ..viz import save_replay
    except ImportError as exc:
        outcome.notes.append(f"no replay.html: mmdyn.viz is not available ({exc})")
        return
    try:
        p = save_replay(
            robot,
            result.t,
            result.q,
            outcome.directory / "replay.html",
            paths=paths,
            fps=30,
            title=f"{outcome.name}: {title or outcome.title}",
        )
        outcome.extra["replay"] = str(p)
    except ImportError as exc:
        outcome.notes.append(f"no replay.html: {exc}")


def run_continuous(ctx: Context, robot: MobileManipulator, scn: Scenario, label: str, *, sample_dt: float) -> RunRecord:
    """The ``continuous`` run: the adaptive cross-check (solve_ivp, control evaluated
    continuously), sampled every ``sample_dt`` s."""
    rec = RunRecord(
        "continuous",
        "adaptive cross-check, continuous control",
        integrator="solve_ivp DOP853, rtol 1e-10, continuous control",
    )
    return execute(
        rec,
        lambda: simulate_continuous(
            robot,
            scn.controller(),
            t_final=scn.t_final,
            q0=scn.q0,
            eta0=scn.eta0,
            t_eval=np.arange(0.0, scn.t_final + 1e-9, sample_dt),
            progress=ctx.progress,
            desc=ctx.desc(label),
        ),
        tolerate=False,
    )


def run_paper_models(
    ctx: Context,
    printed_model: Callable[[MobileManipulator], Any],
    scn: Scenario,
    runs: dict[str, RunRecord],
    make: Callable[..., SimulationResult],
) -> Any:
    """The ``paper`` and ``paper_controller`` runs on the printed model ``printed_model(robot)``
    (a case's :meth:`~mmdyn.cases.Case.printed_model`; skipped, with the reason, if it fails)."""
    pm, why = ctx.paper_model(scn.robot, printed_model)
    for key, label, plant_label, model_label in (
        (
            "paper",
            "paper's printed model as plant and controller model",
            "paper's printed model",
            "paper's printed model",
        ),
        (
            "paper_controller",
            "controller on the paper's model, true plant",
            "true dynamics (Pinocchio)",
            "paper's printed model",
        ),
    ):
        rec = RunRecord(key, label, plant=plant_label, model=model_label)
        if pm is None:
            rec.skipped = why
        else:
            plant = pm if key == "paper" else None
            execute(
                rec,
                lambda plant=plant, key=key: make(model=pm, plant=plant, desc=ctx.desc(f"{scn.name}:{key}")),
                tolerate=True,
            )
        runs[key] = rec
    return pm


def run_text(runs: Mapping[str, RunRecord], key: str, fn: Callable[[Mapping[str, Any]], str]) -> str:
    """``fn(metrics)`` of run ``key``, its failure status, or "–" if it was not run."""
    r = runs.get(key)
    if r is None:
        return "–"
    if not r.ok:
        return r.status()
    return fn(r.metrics)


def verdict(ok: bool | None, partly: bool = False) -> str:
    """The claims table's verdict: "agrees", "partly", "differs", or "n/a" (``ok`` None)."""
    if ok is None:
        return "n/a"
    return "agrees" if ok else ("partly" if partly else "differs")
