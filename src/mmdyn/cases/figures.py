"""The figure toolkit every case, ``mmdyn track`` and ``mmdyn mpc`` draw with (matplotlib,
Agg canvas, PNG, written atomically).

Every figure function takes arrays (SI units), writes one PNG and returns its path.  Figures
are built on :class:`matplotlib.figure.Figure` with the Agg canvas, never pyplot, so nothing
global is touched (safe in a library, in threads and without a display).  Axes carry labels
with units; panels are lettered.

Helpers: :func:`figure`, :func:`save`, :func:`legend`, :func:`suptitle`, :func:`thin`,
:func:`envelope`, :func:`log_floor`, :func:`coinciding`, :func:`numbered_labels`,
:func:`percent`, :data:`COLORS`, :data:`STYLES`, the font sizes.  Figures: :func:`end_effector_paths`,
:func:`errors_with_zoom`, :func:`torques_plot` (with :func:`torque_panels`,
:func:`torque_symbols`), :func:`error_norms` (runs compared).  A paper's own figures live in
its package (:mod:`mmdyn.papers.omni.figures`, :mod:`mmdyn.papers.diff.figures`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .plotting import DPI, new_figure, resolution, save_png

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from numpy.typing import ArrayLike

__all__ = [
    "resolution",
    "end_effector_paths",
    "errors_with_zoom",
    "torques_plot",
    "error_norms",
    "torque_symbols",
    "torque_panels",
    "log_floor",
    "coinciding",
    "numbered_labels",
    "percent",
    "figure",
    "save",
    "legend",
    "suptitle",
    "thin",
    "envelope",
    "comparison_plot",
    "COLORS",
    "STYLES",
    "DPI",
    "LEGEND_PT",
    "PANEL_PT",
    "TITLE_PT",
]

MAX_POINTS = 4000
#: Font sizes (pt) at the written size: legends, panel titles, figure titles.
LEGEND_PT, PANEL_PT, TITLE_PT = 8, 9, 11
COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]


figure, save = new_figure, save_png  # the shared helpers (mmdyn.cases.plotting), by short names


def thin(*arrays: ArrayLike, n: int = MAX_POINTS) -> list[np.ndarray]:
    """Every k-th row so that at most ``n`` are drawn (the last row always kept)."""
    m = len(arrays[0])
    k = max(1, int(np.ceil(m / n)))
    idx = np.r_[np.arange(0, m, k), m - 1] if (m - 1) % k else np.arange(0, m, k)
    return [np.asarray(a)[idx] for a in arrays]


def envelope(t: np.ndarray, y: np.ndarray, n: int = 1500) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, min, max) of |y| per bin: a faithful picture of a band at any resolution."""
    m = len(t)
    if m <= 2 * n:
        return t, y, y
    edges = np.linspace(0, m, n + 1).astype(int)
    tc = np.array([t[a] for a in edges[:-1]])
    lo = np.array([y[a:b].min() for a, b in zip(edges[:-1], edges[1:])])
    hi = np.array([y[a:b].max() for a, b in zip(edges[:-1], edges[1:])])
    return tc, lo, hi


def suptitle(fig: Figure, title: str | None) -> None:
    """The figure's title at :data:`TITLE_PT` (none if ``title`` is empty)."""
    if title:
        fig.suptitle(title, fontsize=TITLE_PT)


def legend(ax: Axes, *, outside: bool = False, **kw: Any) -> Legend:
    """A legend at the readable size; ``outside``: right of the axes, so that it hides no curve."""
    if outside:
        kw = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "borderaxespad": 0.0, **kw}
    return ax.legend(fontsize=LEGEND_PT, **kw)


def log_floor(t: np.ndarray, values: np.ndarray, *, at_most: float | None = None) -> float:
    """Lower limit of a log axis: the decade below the 1st percentile of the positive values
    after the first sample (an error that is exactly zero at t = 0, or a zero crossing, would
    otherwise stretch the axis to the 1e-16 clip), at most ``at_most`` (a line to keep in view)."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float).reshape(len(t), -1)[t > t[0]]
    v = v[np.isfinite(v) & (v > 0)]
    lo = float(np.percentile(v, 1)) if v.size else 1e-16
    floor = 10.0 ** np.floor(np.log10(lo))
    if at_most is not None and at_most > 0:
        floor = min(floor, 10.0 ** (np.floor(np.log10(at_most)) - 1))
    return float(max(floor, 1e-16))


#: Styles that tell overlapping curves apart (line style, width, alpha), in turn.
STYLES = [
    dict(ls="-", lw=2.6, alpha=0.45),
    dict(ls="-", lw=1.0),
    dict(ls="--", lw=1.2),
    dict(ls=":", lw=1.6),
    dict(ls="-.", lw=1.2),
    dict(ls=(0, (5, 1, 1, 1)), lw=1.0),
]


def coinciding(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]], *, height: float = 0.02, floor: float = 1e-300
) -> dict[str, tuple[str, float]]:
    """label → (the earlier label whose curve it follows, their largest relative difference)
    for curves a reader could not tell apart on a log axis: wherever both are defined, they
    are less than ``height`` (2 %) of the axis' height apart (the axis spans all curves,
    values clipped at ``floor``)."""
    logs = {
        k: (np.asarray(t, dtype=float), np.log10(np.maximum(np.asarray(y, dtype=float), floor)))
        for k, (t, y) in curves.items()
    }
    allv = np.concatenate([v[np.isfinite(v)] for _, v in logs.values()]) if logs else np.zeros(1)
    tol = height * max(float(allv.max() - allv.min()), 1e-12) if allv.size else 0.0
    out: dict[str, tuple[str, float]] = {}
    items = list(logs.items())
    for j, (lj, (tj, yj)) in enumerate(items):
        for li, (ti, yi) in items[:j]:
            lo, hi = max(ti[0], tj[0]), min(ti[-1], tj[-1])
            w = (tj >= lo) & (tj <= hi)
            if hi <= lo or w.sum() < 2:
                continue
            d = np.abs(np.interp(tj[w], ti, yi) - yj[w])
            if np.all(d <= tol):
                out[lj] = (li, float(10.0 ** d.max() - 1.0))
                break
    return out


def numbered_labels(
    labels: Sequence[str], panels: Sequence[Mapping[str, tuple[str, float]]], names: Sequence[str] = ("",)
) -> list[str]:
    """Legend texts "[k] label", with "— on top of [j] in (a) (≤ 3 % apart)" for a curve
    that coincides with an earlier one (``panels``: one :func:`coinciding` result per
    panel, ``names`` theirs)."""
    num = {lab: i + 1 for i, lab in enumerate(labels)}
    out = []
    for lab in labels:
        notes: dict[int, list[tuple[str, float]]] = {}
        for same, name in zip(panels, names):
            if lab in same:
                notes.setdefault(num[same[lab][0]], []).append((name, same[lab][1]))
        text = f"[{num[lab]}] {lab}"
        for j, hits in notes.items():
            where = [w for w, _ in hits if w]
            text += f" — on top of [{j}]" + (f" in {' and '.join(where)}" if where and len(where) < len(names) else "")
            text += f" (≤ {percent(max(r for _, r in hits))} apart)"
        out.append(text)
    return out


def percent(r: float) -> str:
    """A relative difference ``r`` as a reader takes it: "2.5 %" below 1, else "×3.1"."""
    return f"{100 * r:.2g} %" if r < 1 else f"×{1 + r:.2g}"


def torque_symbols(names: Sequence[str], numbered: bool = False) -> list[str]:
    """The papers' symbols of the actuators ``names`` (wheels first, then the arm):
    ``numbered`` (the omni paper's style) wheels τ4..τ6 and arm τ1..τ3; else (the diff
    paper's) wheels τ_d (right), τ_i (left) and arm τ_1, τ_2."""
    nw = sum("wheel" in n for n in names)
    out = []
    for i, n in enumerate(names):
        if i >= nw:
            out.append(f"τ{i - nw + 1}" if numbered else f"τ_{i - nw + 1}")
        elif numbered:
            out.append(f"τ{len(names) - nw + i + 1}")
        else:
            out.append("τ_d" if "right" in n else "τ_i" if "left" in n else f"τ_w{i + 1}")
    return out


def torque_panels(t: np.ndarray, tau: np.ndarray, names: Sequence[str], numbered: bool = False
                  ) -> tuple[Figure, Any, int, list[str]]:  # fmt: skip
    """A figure with wheel torques (top) and arm torques (bottom) plotted, labelled with the
    paper's symbol (:func:`torque_symbols`) and the joint; (fig, axes, n_wheels, symbols)."""
    fig = figure(11, 6.5)
    ax = fig.subplots(2, 1, sharex=True)
    tt, uu = thin(t, tau)
    nw = sum("wheel" in n for n in names)
    sym = torque_symbols(names, numbered)
    for i, n in enumerate(names):
        a = ax[0] if i < nw else ax[1]
        a.plot(tt, uu[:, i], color=COLORS[i], lw=0.9, label=f"{sym[i]} ({n})")
    return fig, ax, nw, sym


def end_effector_paths(
    path: str | Path,
    actual: np.ndarray,
    desired: np.ndarray,
    *,
    base: np.ndarray | None = None,
    base_desired: np.ndarray | None = None,
    title: str | None = None,
) -> Path:
    """Fig. 5: end-effector path (m, world frame), (a) isometric 3D view, (b) from above."""
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    fig = figure(12, 5.5)
    a3 = fig.add_subplot(1, 2, 1, projection="3d")
    a2 = fig.add_subplot(1, 2, 2)
    (act,) = thin(actual)
    (des,) = thin(desired)
    # simulated first, wide; desired dashed on top: a path tracked closely keeps both visible
    a3.plot(act[:, 0], act[:, 1], act[:, 2], color="tab:blue", lw=2.0, alpha=0.7, label="simulated")
    a3.plot(des[:, 0], des[:, 1], des[:, 2], "k--", lw=0.8, label="desired (FK at the reference)")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_zlabel("z (m)")
    a3.view_init(elev=30, azim=-60)
    a3.set_title("(a) isometric view", fontsize=PANEL_PT)
    legend(a3)
    a2.plot(act[:, 0], act[:, 1], color="tab:blue", lw=2.0, alpha=0.7, label="end effector, simulated")
    a2.plot(des[:, 0], des[:, 1], "k--", lw=0.8, zorder=3, label="end effector, desired")
    if base is not None:
        (b,) = thin(base)
        a2.plot(b[:, 0], b[:, 1], color="tab:orange", lw=2.0, alpha=0.6, label="base, simulated")
    if base_desired is not None:
        (bd,) = thin(base_desired)
        a2.plot(bd[:, 0], bd[:, 1], ":", color="saddlebrown", lw=1.2, zorder=3, label="base, desired")
    a2.set_xlabel("x (m)")
    a2.set_ylabel("y (m)")
    a2.set_aspect("equal", adjustable="datalim")
    a2.grid(True, alpha=0.3)
    legend(a2)
    a2.set_title("(b) from above", fontsize=PANEL_PT)
    suptitle(fig, title or "End-effector trajectory in Cartesian space (omni paper, Fig. 5)")
    return save(fig, Path(path))


def errors_with_zoom(
    path: str | Path,
    t: np.ndarray,
    err: np.ndarray,
    labels: Sequence[str],
    *,
    ylabel: str,
    t_zoom: float,
    title: str | None = None,
) -> Path:
    """Figs. 8/9 (15/16, 22/23): (a) errors over the run, (b) zoom on t ≥ t_zoom."""
    fig = figure(11, 7)
    ax = fig.subplots(2, 1)
    tt, ee = thin(t, err)
    late = tt >= t_zoom
    for i, lab in enumerate(labels):
        ax[0].plot(tt, ee[:, i], color=COLORS[i], lw=0.9, label=lab)
        ax[1].plot(tt[late], ee[late, i], color=COLORS[i], lw=0.9, label=lab)
    ax[0].set_title("(a) whole run", fontsize=PANEL_PT)
    ax[1].set_title(f"(b) zoom: t ≥ {t_zoom:g} s", fontsize=PANEL_PT)
    for a in ax:
        a.set_xlabel("time t (s)")
        a.set_ylabel(ylabel)
        a.grid(True, alpha=0.3)
        legend(a, outside=True)
    suptitle(fig, title)
    return save(fig, Path(path))


def torques_plot(
    path: str | Path,
    t: np.ndarray,
    tau: np.ndarray,
    names: Sequence[str],
    *,
    limits: ArrayLike | None = None,
    title: str | None = None,
) -> Path:
    """Figs. 10/17/24: τ_red(t) (N·m), with the actuators' effort limits if given."""
    fig, ax, nw, sym = torque_panels(t, tau, names)
    for a, what, idx in zip(ax, ("(a) wheel", "(b) arm"), (range(nw), range(nw, len(names)))):
        if limits is not None and len(idx):
            lim = float(np.max(np.asarray(limits)[list(idx)]))
            a.axhline(lim, color="k", ls="--", lw=0.7, label=f"±{lim:g} N·m (effort limit, chosen)")
            a.axhline(-lim, color="k", ls="--", lw=0.7)
        a.set_ylabel(f"{what} torques {', '.join(sym[i] for i in idx)} (N·m)")
        a.grid(True, alpha=0.3)
        legend(a, outside=True)
    ax[1].set_xlabel("time t (s)")
    suptitle(fig, title)
    return save(fig, Path(path))


# ---------------------------------------------------------------------------- both
def error_norms(path: str | Path, runs: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]], *,
                title: str | None = None,
                labels: Sequence[str] = ("position error ‖(e_x, e_y)‖ (m)", "angle errors ‖(e_θ, joints)‖ (rad)")
                ) -> Path:  # fmt: skip
    """Runs compared: label → (t, position error norm, angle error norm), log scale.  Each
    run has its own line style (the first, the reference one, wide and pale) so that runs
    that coincide stay visible; the legends say which ones coincide."""
    fig = figure(11, 8)
    ax = fig.subplots(2, 1, sharex=True)
    same = [
        coinciding({lab: (np.asarray(r[0]), np.asarray(r[1 + k])) for lab, r in runs.items()}, floor=1e-16)
        for k in (0, 1)
    ]
    texts = numbered_labels(list(runs), same, ("(a)", "(b)"))
    for k, a in enumerate(ax):
        for i, r in enumerate(runs.values()):
            tc, _, hi = envelope(r[0], r[1 + k])
            a.semilogy(
                tc, np.maximum(hi, 1e-16), color=COLORS[i % len(COLORS)], **STYLES[i % len(STYLES)], label=texts[i]
            )
    for a, lab, panel in zip(ax, labels, ("(a) position", "(b) angles")):
        a.set_ylabel(lab)
        a.set_title(panel, fontsize=PANEL_PT, loc="left")
        a.grid(True, alpha=0.3)
    # one legend for both panels, under them
    legend(ax[1], loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax[1].set_xlabel("time t (s)")
    suptitle(fig, title)
    return save(fig, Path(path))


def comparison_plot(
    path: str | Path,
    curves: dict[str, tuple[np.ndarray, np.ndarray]],
    *,
    ylabel: str,
    after: float,
    title: str | None = None,
) -> Path:
    """|error| of one quantity for several runs, log scale (``curves``: label → (t, |e|))."""
    fig = figure(11, 4.5)
    ax = fig.subplots(1, 1)
    colors = ["tab:blue", "tab:red", "tab:gray"]
    floor = min(log_floor(t, e) for t, e in curves.values())
    for (label, (t, e)), c in zip(curves.items(), colors):
        tc, _, hi = envelope(t, e)
        ax.semilogy(tc, np.maximum(hi, floor), lw=0.9, color=c, label=label)
    ax.axvline(after, color="0.5", ls=":", lw=1, label=f"band measured after {after:g} s")
    ax.set_ylim(bottom=floor)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    legend(ax, outside=True)
    suptitle(fig, title)
    return save(fig, Path(path))
