r"""Statistics of a finished table, and its Markdown summary (the robustness table).

:func:`summarise` gives, over the rows that ran (``status == "ok"``): the counts; for
each headline metric (``band`` m/rad, ``band_position_m`` m, ``band_angles_rad`` rad,
``peak_tau`` N·m, ``limit_ratio``, ``stability_margin`` 1/s …) min, mean, std, 5 %,
median, 95 % and max; the best point (smallest band within the effort limits); and, for
a sweep with perturbations, per gain point the nominal value next to the perturbed
samples' mean, 95 % and worst, with worst/nominal.  :func:`summary_markdown` renders it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .space import SweepSpec

__all__ = ["summarise", "summary_markdown", "HEADLINE", "fmt"]

#: (column, label with unit)
HEADLINE = (
    ("band", "band (max |e| after convergence, m/rad)"),
    ("band_position_m", "position band (m)"),
    ("band_angles_rad", "angle band (rad)"),
    ("peak_tau", "peak |τ| applied (N·m)"),
    ("peak_tau_cmd", "peak |τ| commanded (N·m)"),
    ("limit_ratio", "peak |τ_cmd| / effort limit"),
    ("stability_margin", "stability margin (1/s)"),
    ("c31_max_ratio", "max ‖e_Γ‖ / bound (31)"),
)


def fmt(x: Any, digits: int = 4) -> str:
    """A number for a table (None/NaN → "–")."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    return f"{x:.{digits}g}"


def _stats(values: Sequence[float]) -> dict[str, float] | None:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return None
    return {"n": int(v.size), "min": float(v.min()), "mean": float(v.mean()), "std": float(v.std()),
            "p5": float(np.percentile(v, 5)), "median": float(np.median(v)), "p95": float(np.percentile(v, 95)),
            "max": float(v.max())}  # fmt: skip


def _gain_key(row: Mapping[str, Any], names: Sequence[str]) -> tuple:
    return tuple(row.get(n) for n in names)


def summarise(spec: SweepSpec, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Statistics of a sweep's rows (``spec``: its :class:`~.space.SweepSpec`)."""
    ok = [r for r in rows if r["status"] == "ok"]
    counts = {s: sum(r["status"] == s for r in rows) for s in ("ok", "diverged", "failed")}
    counts["total"] = len(rows)
    cols = [c for c, _ in HEADLINE if any(c in r for r in rows)]
    stats = {c: _stats([r.get(c) for r in ok]) for c in cols}
    feasible = [r for r in ok if r.get("limit_ratio") is not None and r["limit_ratio"] <= 1.0]
    best = min(feasible, key=lambda r: r["band"]) if feasible else None
    out: dict[str, Any] = {
        "spec": spec.to_dict(), "description": spec.describe(), "counts": counts, "statistics": stats,
        "best_within_limits": {k: best.get(k) for k in ["point", *spec.swept, "band", "peak_tau", "limit_ratio",
                                                         "stability_margin"]} if best else None,
        "failures": [{"point": r["point"], "status": r["status"], "message": r["message"]}
                     for r in rows if r["status"] != "ok"][:20],
        "wall_s_total": float(sum(r.get("wall_s") or 0.0 for r in rows)),
    }  # fmt: skip
    if spec.perturb > 0:
        groups: dict[tuple, list] = {}
        for r in rows:
            groups.setdefault(_gain_key(r, spec.swept), []).append(r)
        rob = []
        for key, rs in groups.items():
            nominal = next((r for r in rs if r.get("perturb_sample") is None), None)
            pert = [r for r in rs if r.get("perturb_sample") is not None]
            pok = [r for r in pert if r["status"] == "ok"]
            entry: dict[str, Any] = {"gains": dict(zip(spec.swept, key)), "samples": len(pert),
                                     "diverged": sum(r["status"] == "diverged" for r in pert),
                                     "failed": sum(r["status"] == "failed" for r in pert), "metrics": {}}  # fmt: skip
            for c in cols:
                nom = nominal.get(c) if nominal is not None and nominal["status"] == "ok" else None
                s = _stats([r.get(c) for r in pok])
                worst = None
                if s is not None:
                    worst = s["min"] if c == "stability_margin" else s["max"]
                entry["metrics"][c] = {
                    "nominal": nom, "mean": s["mean"] if s else None, "std": s["std"] if s else None,
                    "p95": s["p95"] if s else None, "worst": worst,
                    "worst_over_nominal": (worst / nom) if (worst is not None and nom not in (None, 0.0)) else None,
                }  # fmt: skip
            if pok and all(r.get("limit_ratio") is not None for r in pok):
                entry["within_limits_fraction"] = float(np.mean([r["limit_ratio"] <= 1.0 for r in pok]))
            rob.append(entry)
        out["robustness"] = rob
    return out


def summary_markdown(summary: Mapping[str, Any], *, files: Sequence[str] = (), executor: str = "",
                     command: str | None = None) -> str:  # fmt: skip
    """The summary as Markdown (statistics table; robustness table per gain point)."""
    c = summary["counts"]
    lines = [f"# Sweep {summary['spec']['case']}", "", summary["description"], ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    lines += [f"Runs: {c['total']} ({c['ok']} ok, {c['diverged']} diverged, {c['failed']} failed)"
              + (f"; executed on {executor}" if executor else "")
              + f"; {summary['wall_s_total']:.1f} s of simulation in total.", ""]  # fmt: skip
    label = {k: v.replace("|", "\\|") for k, v in HEADLINE}
    stats = {k: v for k, v in summary["statistics"].items() if v}
    if stats:
        lines += [
            "## Statistics over the runs that finished",
            "",
            "| metric | min | mean | std | 5 % | median | 95 % | max |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for k, s in stats.items():
            lines.append(
                f"| {label[k]} | "
                + " | ".join(fmt(s[q]) for q in ("min", "mean", "std", "p5", "median", "p95", "max"))
                + " |"
            )
        lines.append("")
    best = summary.get("best_within_limits")
    if best:
        lines += [
            "Best point within the effort limits (smallest band): "
            + ", ".join(f"{k} = {fmt(v)}" for k, v in best.items()),
            "",
        ]
    for entry in summary.get("robustness", []):
        gains = ", ".join(f"{k} = {fmt(v)}" for k, v in entry["gains"].items()) or "the paper's gains"
        lines += [
            f"## Robustness: {gains}",
            "",
            f"{entry['samples']} perturbed samples ({entry['diverged']} diverged, {entry['failed']} failed)"
            + (
                f"; within the effort limits in {entry['within_limits_fraction']:.0%} of them"
                if "within_limits_fraction" in entry
                else ""
            )
            + ".",
            "",
            "| metric | nominal | mean | std | 95 % | worst | worst / nominal |",
            "|---|---|---|---|---|---|---|",
        ]
        for k, m in entry["metrics"].items():
            if m["nominal"] is None and m["mean"] is None:
                continue
            lines.append(
                f"| {label[k]} | "
                + " | ".join(fmt(m[q]) for q in ("nominal", "mean", "std", "p95", "worst", "worst_over_nominal"))
                + " |"
            )
        lines.append("")
    if summary["failures"]:
        lines += ["## Runs that did not finish", ""]
        lines += [f"- point {f['point']} ({f['status']}): {f['message']}" for f in summary["failures"]]
        lines.append("")
    if files:
        lines += ["## Files", ""] + [f"- `{f}`" for f in files] + [""]
    return "\n".join(lines)
