r"""Figures of a sweep and of a tuning (matplotlib, Agg canvas, PNG, written atomically).

Built on :class:`matplotlib.figure.Figure` with the Agg canvas, never pyplot (nothing
global is touched).  Axes are labelled with the parameters' names and units.

* :func:`sweep_plots` picks what fits the sweep: **heat maps** of the band and of the
  peak |τ| over a 2-D grid (``heatmap_band.png``, ``heatmap_peak_tau.png``; each cell
  annotated, cells beyond the effort limits marked ``!``, runs that diverged or failed
  grey), a **line plot** over a 1-D grid (``sweep_<name>.png``), **scatter plots** over
  random samples (``scatter_band.png``, ``scatter_peak_tau.png``), and, with
  perturbations, the **distribution** over the samples (``robustness.png``).  With
  perturbation samples, heat maps, lines and scatter plots show each gain point's worst
  run over its samples and the nominal.
* :func:`tune_plot` — the optimiser's evaluations over the first two tuned gains,
  coloured by band, infeasible ones crossed, the paper's and the best gains starred.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..cases.gains import parameters
from ..cases.plotting import new_figure as _figure  # one figure/atomic-PNG helper for all plots
from ..cases.plotting import save_png as _save

if TYPE_CHECKING:
    from matplotlib.colors import Colormap

    from .space import SweepSpec

#: Rows of a results table (:func:`mmdyn.sweep.table.read_rows`).
Rows = Sequence[Mapping[str, Any]]

__all__ = ["sweep_plots", "heatmap", "line_plot", "scatter_plot", "robustness_plot", "tune_plot"]

_LABELS = {
    "band": "error band (m / rad)",
    "peak_tau": "peak |τ| applied (N·m)",
    "peak_tau_cmd": "peak |τ| commanded (N·m)",
}
_TITLES = {
    "band": "error band, max |e| over the coordinates after convergence",
    "peak_tau_cmd": "peak |τ| commanded",
}


def _axis_label(case: str, name: str) -> str:
    p = parameters(case).get(name)
    return f"{name} ({p.unit})" if p else name


def _finite(x: object) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def _worst(rows: Sequence[Mapping[str, Any]], metric: str) -> tuple[float | None, str, float | None]:
    """(worst value over the rows that ran, status, worst limit ratio) of one gain point."""
    ok = [r for r in rows if r["status"] == "ok" and _finite(r.get(metric))]
    if not ok:
        return None, (rows[0]["status"] if rows else "missing"), None
    status = "ok" if len(ok) == len(rows) else "partly"
    lr = [r["limit_ratio"] for r in ok if _finite(r.get("limit_ratio"))]
    return max(r[metric] for r in ok), status, (max(lr) if lr else None)


def _group(rows: Rows, names: Sequence[str]) -> dict[tuple, list]:
    out: dict[tuple, list] = {}
    for r in rows:
        out.setdefault(tuple(r.get(n) for n in names), []).append(r)
    return out


def heatmap(path: str | Path, case: str, rows: Rows, xname: str, xs: Sequence[float], yname: str,
            ys: Sequence[float], metric: str, *, title: str = "", log: bool = False) -> Path:  # fmt: skip
    """``metric`` over the grid ``xs`` × ``ys`` (worst over perturbation samples)."""
    from matplotlib.colors import LogNorm, Normalize

    groups = _group(rows, [xname, yname])
    Z = np.full((len(ys), len(xs)), np.nan)
    marks = {}
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            v, status, lr = _worst(groups.get((x, y), []), metric)
            if v is not None:
                Z[i, j] = v
            marks[(i, j)] = (v, status, lr)
    fig = _figure(max(6.0, 1.6 + 0.75 * len(xs)), 1.6 + 0.55 * max(4, len(ys)))  # wide enough for the title
    ax = fig.add_subplot()
    good = Z[np.isfinite(Z)]
    norm = None
    if good.size:
        if log and np.all(good > 0):
            norm = LogNorm(vmin=good.min(), vmax=max(good.max(), good.min() * 1.0001))
        else:
            norm = Normalize(vmin=good.min(), vmax=good.max() if good.max() > good.min() else good.min() + 1)
    cmap = _cmap()
    im = ax.imshow(np.ma.masked_invalid(Z), origin="lower", aspect="auto", cmap=cmap, norm=norm)
    for (i, j), (v, status, lr) in marks.items():
        if v is None:
            ax.text(
                j,
                i,
                {"diverged": "div.", "failed": "fail", "missing": "–"}.get(status, status),
                ha="center",
                va="center",
                fontsize=8,
                color="0.3",
            )
        else:
            ax.text(
                j,
                i,
                f"{v:.3g}" + ("!" if lr is not None and lr > 1 else ""),
                ha="center",
                va="center",
                fontsize=8,
                color="black",
                bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.6),
            )
    ax.set_xticks(range(len(xs)), [f"{x:.3g}" for x in xs])
    ax.set_yticks(range(len(ys)), [f"{y:.3g}" for y in ys])
    ax.set_xlabel(_axis_label(case, xname))
    ax.set_ylabel(_axis_label(case, yname))
    fig.colorbar(im, ax=ax, label=_LABELS.get(metric, metric))
    ax.set_title(title or f"{case}: {_LABELS.get(metric, metric)}", fontsize=9)
    return _save(fig, Path(path))


def _cmap() -> Colormap:
    import matplotlib

    return matplotlib.colormaps["viridis"].with_extremes(bad="0.85")


def line_plot(path: str | Path, case: str, rows: Rows, xname: str, xs: Sequence[float], *, title: str = "",
              limits: Sequence[float] | None = None) -> Path:  # fmt: skip
    """Band and peak |τ| against one grid parameter (worst over perturbation samples)."""
    groups = _group(rows, [xname])
    fig = _figure(6.4, 4.8)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for ax, metric in ((ax1, "band"), (ax2, "peak_tau_cmd")):
        vals = [_worst(groups.get((x,), []), metric)[0] for x in xs]
        xv = [x for x, v in zip(xs, vals) if v is not None]
        yv = [v for v in vals if v is not None]
        ax.plot(xv, yv, "o-", color="tab:blue")
        bad = [x for x, v in zip(xs, vals) if v is None]
        if bad:
            ax.plot(bad, [min(yv) if yv else 0.0] * len(bad), "x", color="tab:red", label="diverged / failed")
            ax.legend(fontsize=8)
        ax.set_ylabel(_LABELS[metric])
        ax.grid(alpha=0.3)
    if all(x > 0 for x in xs) and max(xs) / min(xs) > 20:
        ax1.set_xscale("log")
    if _wide_positive_band(groups, xs):
        ax1.set_yscale("log")
    if limits is not None:
        ax2.axhline(min(limits), color="tab:red", ls="--", lw=1, label=f"smallest effort limit {min(limits):g} N·m")
        ax2.legend(fontsize=8)
    ax2.set_xlabel(_axis_label(case, xname))
    ax1.set_title(
        (title or f"{case}: sweep over {xname}") + "\nerror band: max |e| over the coordinates after convergence",
        fontsize=9,
    )
    return _save(fig, Path(path))


def _wide_positive_band(groups: Mapping[tuple, list], xs: Sequence[float]) -> bool:
    vals = [_worst(groups.get((x,), []), "band")[0] for x in xs]
    vals = [v for v in vals if v is not None]
    return bool(vals) and all(v > 0 for v in vals) and max(vals) / min(vals) > 10


def scatter_plot(path: str | Path, case: str, rows: Rows, xname: str, yname: str | None, metric: str, *,
                 title: str = "", log: bool = False, xlog: bool = False, ylog: bool = False) -> Path:  # fmt: skip
    """``metric`` over random samples: colour over (x, y), or against x if ``yname`` is None."""
    from matplotlib.colors import LogNorm

    names = [xname] + ([yname] if yname else [])
    groups = _group(rows, names)
    pts = []
    bad = []
    for key, rs in groups.items():
        v, status, lr = _worst(rs, metric)
        (bad if v is None else pts).append((key, v, lr))
    fig = _figure(6.0, 4.6)
    ax = fig.add_subplot()
    if yname:
        if pts:
            x = [p[0][0] for p in pts]
            y = [p[0][1] for p in pts]
            c = np.array([p[1] for p in pts])
            norm = LogNorm() if log and np.all(c > 0) else None
            sc = ax.scatter(x, y, c=c, cmap="viridis", norm=norm, s=28, edgecolors="k", linewidths=0.3)
            fig.colorbar(sc, ax=ax, label=_LABELS.get(metric, metric))
            over = [(p[0][0], p[0][1]) for p in pts if p[2] is not None and p[2] > 1]
            if over:
                ax.scatter(
                    *zip(*over),
                    s=70,
                    facecolors="none",
                    edgecolors="tab:red",
                    linewidths=0.8,
                    label="beyond the effort limits",
                )
        if bad:
            ax.scatter(
                [b[0][0] for b in bad], [b[0][1] for b in bad], marker="x", color="tab:red", label="diverged / failed"
            )
        ax.set_ylabel(_axis_label(case, yname))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    else:
        ax.plot([p[0][0] for p in pts], [p[1] for p in pts], "o", color="tab:blue", ms=4)
        if bad:
            ax.plot([b[0][0] for b in bad], [0.0] * len(bad), "x", color="tab:red", label="diverged / failed")
            ax.legend(fontsize=8)
        ax.set_ylabel(_LABELS.get(metric, metric))
        if log and pts and all(p[1] > 0 for p in pts):
            ax.set_yscale("log")
    if xlog:
        ax.set_xscale("log")
    if ylog and yname:
        ax.set_yscale("log")
    ax.set_xlabel(_axis_label(case, xname))
    ax.grid(alpha=0.3, which="both")
    ax.set_title(title or f"{case}: {_LABELS.get(metric, metric)}", fontsize=9)
    return _save(fig, Path(path))


def robustness_plot(
    path: str | Path, case: str, rows: Rows, *, title: str = "", limits: Sequence[float] | None = None
) -> Path:
    """Histograms of band and peak |τ| over the perturbation samples (nominal marked)."""
    fig = _figure(8.0, 3.4)
    axes = fig.subplots(1, 2)
    nominal = [r for r in rows if r.get("perturb_sample") is None and r["status"] == "ok"]
    pert = [r for r in rows if r.get("perturb_sample") is not None and r["status"] == "ok"]
    for ax, metric in zip(axes, ("band", "peak_tau_cmd")):
        v = [r[metric] for r in pert if _finite(r.get(metric))]
        if v:
            ax.hist(v, bins=max(5, min(30, len(v) // 2)), color="tab:blue", alpha=0.75, label="perturbed samples")
        for r in nominal[:1]:
            ax.axvline(r[metric], color="k", lw=1.5, label="nominal")
        if metric == "peak_tau_cmd" and limits is not None:
            ax.axvline(min(limits), color="tab:red", ls="--", lw=1, label=f"effort limit {min(limits):g} N·m")
        ax.set_xlabel(_LABELS[metric])
        ax.set_ylabel("runs")
        ax.legend(fontsize=8)
    fig.suptitle(title or f"{case}: distribution over {len(pert)} perturbed samples", fontsize=9)
    return _save(fig, Path(path))


def sweep_plots(spec: SweepSpec, rows: Rows, out: str | Path) -> list[Path]:
    """The figures that fit ``spec`` (see the module docstring); returns their paths."""
    out = Path(out)
    files: list[Path] = []
    if not rows:
        return files
    limits = None
    from .space import scenario_defaults

    limits = scenario_defaults(spec.case, spec.quick)["effort_limits"]
    tag = f" (worst over {spec.perturb_samples} ±{spec.perturb:.0%} samples + nominal)" if spec.perturb else ""
    dims = [n for n, v in spec.grid.items() if len(v) > 1]
    if spec.random:
        names = list(spec.random) + dims
        x, y = names[0], (names[1] if len(names) > 1 else None)

        def is_log(n: str) -> bool:
            if n in spec.random:
                return spec.random[n].log
            vals = spec.grid.get(n, ())
            return bool(vals) and min(vals) > 0 and max(vals) / min(vals) > 20

        for metric, log in (("band", True), ("peak_tau_cmd", False)):
            files.append(scatter_plot(out / f"scatter_{'band' if metric == 'band' else 'peak_tau'}.png", spec.case,
                                      rows, x, y, metric, log=log, xlog=is_log(x), ylog=bool(y) and is_log(y),
                                      title=f"{spec.case}: {_LABELS[metric]}{tag}"))  # fmt: skip
    elif len(dims) >= 2:
        x, y = dims[0], dims[1]
        extra = "" if len(dims) == 2 else f"; other swept names {dims[2:]} pooled (worst)"
        for metric, log, fname in (("band", True, "heatmap_band.png"), ("peak_tau_cmd", False, "heatmap_peak_tau.png")):
            files.append(
                heatmap(
                    out / fname,
                    spec.case,
                    rows,
                    x,
                    spec.grid[x],
                    y,
                    spec.grid[y],
                    metric,
                    log=log,
                    title=f"{spec.case}: {_TITLES[metric]}{tag}{extra}\n'!': beyond the effort limits",
                )
            )
    elif len(dims) == 1:
        files.append(
            line_plot(
                out / f"sweep_{dims[0]}.png",
                spec.case,
                rows,
                dims[0],
                spec.grid[dims[0]],
                limits=limits,
                title=f"{spec.case}: sweep over {dims[0]}{tag}",
            )
        )
    if spec.perturb > 0 and not dims and not spec.random:
        files.append(robustness_plot(out / "robustness.png", spec.case, rows, limits=limits,
                                     title=f"{spec.case}: ±{spec.perturb:.0%} masses/inertias ({spec.perturb_dist}, "
                                           f"{spec.perturb_target}), {spec.perturb_samples} samples"))  # fmt: skip
    return files


def tune_plot(
    path: str | Path,
    case: str,
    evals: Sequence[Mapping[str, Any]],
    names: Sequence[str],
    *,
    objective: str,
    feasible: Callable[[Mapping[str, Any]], bool],
    best: Mapping[str, Any] | None,
    paper: Mapping[str, float | None],
    title: str = "",
) -> Path:
    """Evaluations of a tuning over its first two gains (or against the only one)."""
    from matplotlib.colors import LogNorm

    fig = _figure(6.4, 4.8)
    ax = fig.add_subplot()
    good = [r for r in evals if r["status"] == "ok" and feasible(r) and _finite(r.get(objective))]
    infeas = [r for r in evals if not (r["status"] == "ok" and feasible(r))]
    x = names[0]
    if len(names) >= 2:
        y = names[1]
        if good:
            c = np.array([r[objective] for r in good])
            sc = ax.scatter(
                [r[x] for r in good],
                [r[y] for r in good],
                c=c,
                cmap="viridis",
                norm=LogNorm() if np.all(c > 0) else None,
                s=22,
                edgecolors="k",
                linewidths=0.3,
            )
            fig.colorbar(sc, ax=ax, label=f"{objective} (m / rad)")
        if infeas:
            ax.scatter(
                [r[x] for r in infeas],
                [r[y] for r in infeas],
                marker="x",
                color="tab:red",
                s=18,
                label="beyond the limit / diverged",
            )
        if paper.get(x) is not None and paper.get(y) is not None:
            ax.plot(paper[x], paper[y], "*", color="white", mec="k", ms=15, label="paper")
        if best:
            ax.plot(best[x], best[y], "*", color="gold", mec="k", ms=17, label="best")
        ax.set_ylabel(_axis_label(case, y))
        ax.set_yscale("log")
    else:
        ax.plot(
            [r[x] for r in good], [r[objective] for r in good], "o", color="tab:blue", ms=4, label="within the limit"
        )
        if infeas:
            ax.plot(
                [r[x] for r in infeas],
                [min([r[objective] for r in good] or [1.0])] * len(infeas),
                "x",
                color="tab:red",
                label="beyond the limit / diverged",
            )
        if paper.get(x) is not None:
            ax.axvline(paper[x], color="k", ls=":", label="paper")
        if best:
            ax.axvline(best[x], color="gold", label="best")
        ax.set_ylabel(f"{objective} (m / rad)")
        ax.set_yscale("log")
    ax.set_xscale("log")
    ax.set_xlabel(_axis_label(case, x))
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title(title or f"{case}: tuning evaluations", fontsize=9)
    return _save(fig, Path(path))
