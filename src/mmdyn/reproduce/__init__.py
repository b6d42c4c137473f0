"""Reproduce both papers: ``mmdyn reproduce [CASE…] [--out DIR] [--quick]``.

* :mod:`mmdyn.cases` — what a case is and its registry, shared with :mod:`mmdyn.sweep`;
  each case is one class that also says how it runs, what it claims and which figures it
  draws (:meth:`mmdyn.cases.Case.run`); the papers' cases live in :mod:`mmdyn.papers`.
* this package runs the cases in order (:func:`reproduce`, :func:`run_case`; :data:`CASES`:
  name → case), :mod:`.report` writes the Markdown report, :mod:`.cli` the subcommand.

From Python::

    from mmdyn.reproduce import reproduce
    report = reproduce(["omni"], out="results", quick=True)
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from ..cases.registry import get, names, resolve
from .titles import CASE_TITLES

if TYPE_CHECKING:
    from ..cases import Case
    from ..cases.outcome import CaseOutcome
    from ..cases.runs import Context

lazy_exports(__name__, {"..cases.outcome": ("CaseOutcome", "Claim"), "..cases.runs": ("Context",)})

__all__ = ["CASES", "CASE_TITLES", "CaseOutcome", "Claim", "Context", "reproduce", "resolve_cases", "run_case"]

#: name → case, every case ``mmdyn reproduce`` runs (:func:`mmdyn.cases.names`), in order.
CASES: dict[str, Case] = {n: get(n) for n in names()}


def run_case(ctx: Context, name: str) -> CaseOutcome:
    """Run case ``name`` (:data:`CASES`) in ``ctx``: its :meth:`~mmdyn.cases.Case.run`;
    unknown → UnknownCaseError."""
    from ..exceptions import UnknownCaseError

    if name not in CASES:
        raise UnknownCaseError(name, CASES)
    return CASES[name].run(ctx)


def resolve_cases(names: Sequence[str] | None) -> list[str]:
    """Case names (groups expanded, order kept, duplicates dropped); unknown → UnknownCaseError."""
    return resolve(names)


def reproduce(
    cases: Sequence[str] | None = None,
    *,
    out: str | Path = "reproduction",
    quick: bool = False,
    meshcat: bool = False,
    progress: bool = True,
    command: str | None = None,
    force: bool = False,
    log: bool | None = None,
) -> Path:
    """Run ``cases`` (default: all), write ``out/`` and return the report's path.

    ``progress``: progress bars per run; ``log`` (default: as ``progress``): one line per
    case on stderr ("case 3 of 6: NAME …", "… done in X s"), also when stderr is no terminal.

    ``out`` is an :class:`mmdyn.io.OutputFolder`, checked before anything runs: one writer
    at a time (a second run into it fails at once, naming the first's pid), and a folder
    holding files mmdyn did not write there is refused unless ``force``.
    """
    from ..io import OutputFolder, check_output_dir

    names = resolve_cases(cases)
    check_output_dir(out)  # as given: a dangling link is refused, not resolved into a new folder
    with OutputFolder(Path(out).resolve(), force=force):
        return _reproduce(
            names, cases, Path(out).resolve(), quick, meshcat, progress, command, progress if log is None else log
        )


def _reproduce(
    names: list[str],
    cases: Sequence[str] | None,
    out: Path,
    quick: bool,
    meshcat: bool,
    progress: bool,
    command: str | None,
    log: bool,
) -> Path:
    from ..cases.plotting import DPI, resolution
    from ..cases.runs import Context
    from .report import write_report

    ctx = Context(out=out, quick=quick, progress=progress, meshcat=meshcat)
    t0 = time.perf_counter()
    outcomes: list[CaseOutcome] = []
    try:
        for k, name in enumerate(names, 1):
            t1 = time.perf_counter()
            ctx.position = f"case {k} of {len(names)}"
            if log:
                print(f"mmdyn reproduce: {ctx.position}: {name} …", file=sys.stderr, flush=True)
            with resolution(DPI):
                oc = run_case(ctx, name)
            oc.extra["runtime_s"] = time.perf_counter() - t1
            outcomes.append(oc)
            if log:
                print(
                    f"mmdyn reproduce: {ctx.position}: {name} done in {oc.extra['runtime_s']:.1f} s "
                    f"({time.perf_counter() - t0:.0f} s so far)",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        ctx.close()
    cmd = command or ("mmdyn reproduce " + " ".join(list(cases or []) + (["--quick"] if quick else []))).strip()
    return write_report(
        outcomes, out=out, quick=quick, notes=ctx.notes, runtime_s=time.perf_counter() - t0, command=cmd
    )
