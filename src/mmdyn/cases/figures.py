"""The papers' figures, regenerated (matplotlib, Agg canvas, PNG, written atomically).

Every function takes arrays (SI units), writes one PNG and returns its path.  Figures are
built on :class:`matplotlib.figure.Figure` with the Agg canvas, never pyplot, so nothing
global is touched (safe in a library, in threads and without a display).  Axes carry
labels with units; panels are lettered as in the papers.

omni: :func:`omni_errors` (Fig. 3), :func:`omni_controls` (Fig. 4),
:func:`end_effector_paths` (Fig. 5), :func:`lyapunov_plot`.
diff: :func:`workspace_map` (Figs. 5, 12, 19), :func:`trajectory_space` (6, 13, 20),
:func:`trajectory_plane` (7, 14, 21), :func:`errors_with_zoom` (8-9, 15-16, 22-23),
:func:`torques_plot` (10, 17, 24), :func:`diff_stability` (11, 18, 25).
Both: :func:`error_norms` (runs compared: exact / continuous / paper model / robustness).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..cases.plotting import DPI, new_figure, resolution, save_png

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from numpy.typing import ArrayLike

    from ..control import StabilityConditions
    from ..trajectories import ArmGeometry

__all__ = [
    "resolution", "omni_errors", "omni_controls", "end_effector_paths", "lyapunov_plot", "workspace_map",
    "trajectory_space", "trajectory_plane", "errors_with_zoom", "torques_plot", "diff_stability", "error_norms",
    "torque_symbols", "log_floor", "coinciding", "DPI", "LEGEND_PT",
]  # fmt: skip

_MAX_POINTS = 4000
#: Font sizes (pt) at the written size: legends, panel titles, figure titles.
LEGEND_PT, PANEL_PT, TITLE_PT = 8, 9, 11
_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]


_figure, _save = new_figure, save_png  # this module's short names for the shared helpers


def _thin(*arrays: ArrayLike, n: int = _MAX_POINTS) -> list[np.ndarray]:
    """Every k-th row so that at most ``n`` are drawn (the last row always kept)."""
    m = len(arrays[0])
    k = max(1, int(np.ceil(m / n)))
    idx = np.r_[np.arange(0, m, k), m - 1] if (m - 1) % k else np.arange(0, m, k)
    return [np.asarray(a)[idx] for a in arrays]


def _envelope(t: np.ndarray, y: np.ndarray, n: int = 1500) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, min, max) of |y| per bin: a faithful picture of a band at any resolution."""
    m = len(t)
    if m <= 2 * n:
        return t, y, y
    edges = np.linspace(0, m, n + 1).astype(int)
    tc = np.array([t[a] for a in edges[:-1]])
    lo = np.array([y[a:b].min() for a, b in zip(edges[:-1], edges[1:])])
    hi = np.array([y[a:b].max() for a, b in zip(edges[:-1], edges[1:])])
    return tc, lo, hi


def _title(fig: Figure, title: str | None) -> None:
    if title:
        fig.suptitle(title, fontsize=TITLE_PT)


def _legend(ax: Axes, *, outside: bool = False, **kw: Any) -> Legend:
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
_STYLES = [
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


def _numbered(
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
            text += f" (≤ {_percent(max(r for _, r in hits))} apart)"
        out.append(text)
    return out


def _percent(r: float) -> str:
    return f"{100 * r:.2g} %" if r < 1 else f"×{1 + r:.2g}"


# ---------------------------------------------------------------------------- omni
def omni_errors(
    path: str | Path, t: np.ndarray, e: np.ndarray, *, t_conv: float, band_paper: float = 1e-3, title: str | None = None
) -> Path:
    """Fig. 3: position errors e = ξ_d - ξ: (a) base x, y (m); (b) θ, q1..q3 (rad); (c) |e| (log)."""
    fig = _figure(11, 9)
    ax = fig.subplots(3, 1, sharex=True)
    tt, ee = _thin(t, e)
    for i, name in enumerate(("e_x", "e_y")):
        ax[0].plot(tt, ee[:, i], color=_COLORS[i], label=f"${name}$")
    ax[0].set_ylabel("base position error (m)")
    for i, name in enumerate((r"e_\phi", "e_{q1}", "e_{q2}", "e_{q3}")):
        ax[1].plot(tt, ee[:, i + 2], color=_COLORS[i + 2], label=f"${name}$")
    ax[1].set_ylabel("angle error (rad)")
    floor = log_floor(t, np.abs(e[:, :6]), at_most=band_paper)
    for i, name in enumerate(("x (m)", "y (m)", "φ (rad)", "q1 (rad)", "q2 (rad)", "q3 (rad)")):
        tc, _, hi = _envelope(t, np.abs(e[:, i]))
        ax[2].semilogy(tc, np.maximum(hi, floor), color=_COLORS[i], lw=0.8, label=f"|e| {name}")
    ax[2].set_ylim(bottom=floor)
    ax[2].axhline(band_paper, color="k", ls="--", lw=1, label=f"paper: band ≈ {band_paper:g}")
    ax[2].axvline(t_conv, color="0.5", ls=":", lw=1, label=f"band measured after {t_conv:g} s")
    ax[2].set_ylabel("|error| (m or rad)")
    ax[2].set_xlabel("time t (s)")
    for a, what in zip(ax, ("(a) base position", "(b) heading and joint angles", "(c) |error|, log scale")):
        a.grid(True, alpha=0.3)
        a.set_title(what, fontsize=PANEL_PT, loc="left")
        _legend(a, outside=True)
    _title(fig, title or "Position error in trajectory tracking (omni paper, Fig. 3)")
    return _save(fig, Path(path))


#: Papers that number every torque τ1…τn (the omni paper; the diff paper names the wheels τ_d, τ_i).
_NUMBERED_TORQUES = frozenset({"omni"})


def torque_symbols(names: Sequence[str], paper: str) -> list[str]:
    """The papers' symbols of the actuators ``names`` (wheels first, then the arm): omni
    wheels τ4..τ6 and arm τ1..τ3; diff wheels τ_d (right), τ_i (left) and arm τ_1, τ_2."""
    nw = sum("wheel" in n for n in names)
    numbered = paper in _NUMBERED_TORQUES
    out = []
    for i, n in enumerate(names):
        if i >= nw:
            out.append(f"τ{i - nw + 1}" if numbered else f"τ_{i - nw + 1}")
        elif numbered:
            out.append(f"τ{len(names) - nw + i + 1}")
        else:
            out.append("τ_d" if "right" in n else "τ_i" if "left" in n else f"τ_w{i + 1}")
    return out


def _torque_panels(t: np.ndarray, tau: np.ndarray, names: Sequence[str], paper: str
                   ) -> tuple[Figure, Any, int, list[str]]:  # fmt: skip
    """A figure with wheel torques (top) and arm torques (bottom) plotted, labelled with the
    paper's symbol and the joint; (fig, axes, n_wheels, symbols)."""
    fig = _figure(11, 6.5)
    ax = fig.subplots(2, 1, sharex=True)
    tt, uu = _thin(t, tau)
    nw = sum("wheel" in n for n in names)
    sym = torque_symbols(names, paper)
    for i, n in enumerate(names):
        a = ax[0] if i < nw else ax[1]
        a.plot(tt, uu[:, i], color=_COLORS[i], lw=0.9, label=f"{sym[i]} ({n})")
    return fig, ax, nw, sym


def omni_controls(
    path: str | Path,
    t: np.ndarray,
    tau: np.ndarray,
    names: Sequence[str],
    *,
    limit: float = 3.0,
    title: str | None = None,
) -> Path:
    """Fig. 4: control signals u (N·m): (a) wheels τ4..τ6, (b) arm τ1..τ3, with ±limit."""
    fig, ax, nw, sym = _torque_panels(t, tau, names, "omni")
    for a, idx, what in zip(ax, (range(nw), range(nw, len(names))), ("(a) wheel", "(b) arm")):
        a.axhline(limit, color="k", ls="--", lw=0.8)
        a.axhline(-limit, color="k", ls="--", lw=0.8, label=f"±{limit:g} N·m (paper's design limit)")
        a.set_ylabel(f"{what} torques {', '.join(sym[i] for i in idx)} (N·m)")
        a.grid(True, alpha=0.3)
        _legend(a, outside=True)
    ax[1].set_xlabel("time t (s)")
    _title(fig, title or "Control signal in trajectory tracking (omni paper, Fig. 4)")
    return _save(fig, Path(path))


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

    fig = _figure(12, 5.5)
    a3 = fig.add_subplot(1, 2, 1, projection="3d")
    a2 = fig.add_subplot(1, 2, 2)
    (act,) = _thin(actual)
    (des,) = _thin(desired)
    # simulated first, wide; desired dashed on top: a path tracked closely keeps both visible
    a3.plot(act[:, 0], act[:, 1], act[:, 2], color="tab:blue", lw=2.0, alpha=0.7, label="simulated")
    a3.plot(des[:, 0], des[:, 1], des[:, 2], "k--", lw=0.8, label="desired (FK at the reference)")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_zlabel("z (m)")
    a3.view_init(elev=30, azim=-60)
    a3.set_title("(a) isometric view", fontsize=PANEL_PT)
    _legend(a3)
    a2.plot(act[:, 0], act[:, 1], color="tab:blue", lw=2.0, alpha=0.7, label="end effector, simulated")
    a2.plot(des[:, 0], des[:, 1], "k--", lw=0.8, zorder=3, label="end effector, desired")
    if base is not None:
        (b,) = _thin(base)
        a2.plot(b[:, 0], b[:, 1], color="tab:orange", lw=2.0, alpha=0.6, label="base, simulated")
    if base_desired is not None:
        (bd,) = _thin(base_desired)
        a2.plot(bd[:, 0], bd[:, 1], ":", color="saddlebrown", lw=1.2, zorder=3, label="base, desired")
    a2.set_xlabel("x (m)")
    a2.set_ylabel("y (m)")
    a2.set_aspect("equal", adjustable="datalim")
    a2.grid(True, alpha=0.3)
    _legend(a2)
    a2.set_title("(b) from above", fontsize=PANEL_PT)
    _title(fig, title or "End-effector trajectory in Cartesian space (omni paper, Fig. 5)")
    return _save(fig, Path(path))


def lyapunov_plot(
    path: str | Path, runs: Mapping[str, tuple[np.ndarray, np.ndarray]], *, title: str | None = None
) -> Path:
    """V(z(t)) = ½ zᵀPz along runs (label → (t, V)), log scale.  Each run has its own line
    style (the first wide and pale), so that runs that coincide stay visible; the legend
    says which ones coincide."""
    fig = _figure(11, 4.8)
    ax = fig.subplots()
    same = coinciding({k: (np.asarray(t), np.asarray(V)) for k, (t, V) in runs.items()}, floor=1e-300)
    texts = _numbered(list(runs), [same])
    for i, (t, V) in enumerate(runs.values()):
        tc, _, hi = _envelope(t, V)
        ax.semilogy(
            tc, np.maximum(hi, 1e-300), color=_COLORS[i % len(_COLORS)], **_STYLES[i % len(_STYLES)], label=texts[i]
        )
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("V(z) = ½ zᵀPz\n(mixed: m², rad², (m/s)², (rad/s)²)")
    ax.grid(True, alpha=0.3)
    _legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    _title(fig, title or "Lyapunov function (36) with P from (38), Q = I (omni paper; no figure there)")
    return _save(fig, Path(path))


# ---------------------------------------------------------------------------- diff
def workspace_map(
    path: str | Path,
    base_xy: np.ndarray,
    theta: np.ndarray,
    psi: np.ndarray,
    z_target: np.ndarray,
    arm: ArmGeometry,
    *,
    ee_desired: np.ndarray | None = None,
    t: np.ndarray | None = None,
    title: str | None = None,
) -> Path:
    """Figs. 5/12/19: the end effector's reachable set along the base path at the desired
    pitch ψ_ef,d(t): every φ1 with φ2 = ψ - φ1 (a circle arc of radius L1 per base pose),
    with the chosen z_ef,d; (b) z_ef,d(t) inside the reachable height interval."""
    import mpl_toolkits.mplot3d  # noqa: F401

    fig = _figure(12, 5.5)
    a3 = fig.add_subplot(1, 2, 1, projection="3d")
    a2 = fig.add_subplot(1, 2, 2)
    k = max(1, len(base_xy) // 60)
    f1 = np.linspace(-np.pi / 2, np.pi / 2, 61)
    for j in range(0, len(base_xy), k):
        coords = np.column_stack([np.full_like(f1, base_xy[j, 0]), np.full_like(f1, base_xy[j, 1]),
                                  np.full_like(f1, theta[j]), f1, psi[j] - f1])  # fmt: skip
        p = arm.end_effector(coords)
        a3.plot(
            p[:, 0],
            p[:, 1],
            p[:, 2],
            color="tab:green",
            lw=0.4 if j else 1.0,
            alpha=0.5 if j else 0.9,
            label=None if j else "reachable (φ1 ∈ [-π/2, π/2], φ1+φ2 = ψ_ef,d)",
        )
    if ee_desired is not None:
        a3.plot(ee_desired[:, 0], ee_desired[:, 1], ee_desired[:, 2], "k", lw=1.2, label="desired end effector")
    a3.plot(base_xy[:, 0], base_xy[:, 1], 0 * base_xy[:, 0], color="tab:orange", lw=1, label="base path")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_zlabel("z (m)")
    _legend(a3)
    a3.set_title("(a) reachable set along the path", fontsize=PANEL_PT)
    if t is not None:
        lo, hi = arm.z_range(psi)
        a2.fill_between(t, lo, hi, color="tab:green", alpha=0.25, label="reachable z at ψ_ef,d(t)")
        a2.plot(t, z_target, "k", lw=1.2, label="z_ef,d(t)")
        a2.set_xlabel("time t (s)")
        a2.set_ylabel("end-effector height z (m)")
        a2.grid(True, alpha=0.3)
        _legend(a2)
        a2.set_title("(b) target height inside the reachable interval", fontsize=PANEL_PT)
    _title(fig, title)
    return _save(fig, Path(path))


def trajectory_space(
    path: str | Path,
    base: np.ndarray,
    base_desired: np.ndarray,
    ee: np.ndarray,
    ee_desired: np.ndarray,
    *,
    title: str | None = None,
) -> Path:
    """Figs. 6/13/20: base and end-effector trajectories in space (m)."""
    import mpl_toolkits.mplot3d  # noqa: F401

    fig = _figure(8, 6.5)
    a = fig.add_subplot(projection="3d")
    b, bd, e, ed = (_thin(x)[0] for x in (base, base_desired, ee, ee_desired))
    # simulated first, wide and pale; desired on top, dashed / dotted: both stay visible where they meet
    a.plot(b[:, 0], b[:, 1], b[:, 2], color="tab:orange", lw=2.0, alpha=0.6, label="base, simulated")
    a.plot(bd[:, 0], bd[:, 1], bd[:, 2], "k--", lw=0.8, label="base, desired")
    a.plot(e[:, 0], e[:, 1], e[:, 2], color="tab:blue", lw=2.0, alpha=0.6, label="end effector, simulated")
    a.plot(ed[:, 0], ed[:, 1], ed[:, 2], "k:", lw=1.0, label="end effector, desired")
    a.scatter(*b[0], color="tab:orange", s=15)
    a.scatter(*e[0], color="tab:blue", s=15, label="start")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_zlabel("z (m)")
    _legend(a)
    _title(fig, title)
    return _save(fig, Path(path))


def trajectory_plane(
    path: str | Path,
    base: np.ndarray,
    base_desired: np.ndarray,
    ee: np.ndarray,
    ee_desired: np.ndarray,
    *,
    title: str | None = None,
) -> Path:
    """Figs. 7/14/21: the same in the xy plane (m)."""
    fig = _figure(7.5, 6.5)
    a = fig.subplots()
    b, bd, e, ed = (_thin(x)[0] for x in (base, base_desired, ee, ee_desired))
    # simulated first, wide and pale; desired on top, dashed / dotted: both stay visible where they meet
    a.plot(b[:, 0], b[:, 1], color="tab:orange", lw=2.0, alpha=0.6, label="base, simulated")
    a.plot(bd[:, 0], bd[:, 1], "k--", lw=0.8, zorder=3, label="base, desired")
    a.plot(e[:, 0], e[:, 1], color="tab:blue", lw=2.0, alpha=0.6, label="end effector, simulated")
    a.plot(ed[:, 0], ed[:, 1], "k:", lw=1.0, zorder=3, label="end effector, desired")
    a.plot(*b[0, :2], "o", color="tab:orange", ms=4)
    a.plot(*e[0, :2], "o", color="tab:blue", ms=4, label="start")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_aspect("equal", adjustable="datalim")
    a.grid(True, alpha=0.3)
    _legend(a)
    _title(fig, title)
    return _save(fig, Path(path))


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
    fig = _figure(11, 7)
    ax = fig.subplots(2, 1)
    tt, ee = _thin(t, err)
    late = tt >= t_zoom
    for i, lab in enumerate(labels):
        ax[0].plot(tt, ee[:, i], color=_COLORS[i], lw=0.9, label=lab)
        ax[1].plot(tt[late], ee[late, i], color=_COLORS[i], lw=0.9, label=lab)
    ax[0].set_title("(a) whole run", fontsize=PANEL_PT)
    ax[1].set_title(f"(b) zoom: t ≥ {t_zoom:g} s", fontsize=PANEL_PT)
    for a in ax:
        a.set_xlabel("time t (s)")
        a.set_ylabel(ylabel)
        a.grid(True, alpha=0.3)
        _legend(a, outside=True)
    _title(fig, title)
    return _save(fig, Path(path))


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
    fig, ax, nw, sym = _torque_panels(t, tau, names, "diff")
    for a, what, idx in zip(ax, ("(a) wheel", "(b) arm"), (range(nw), range(nw, len(names)))):
        if limits is not None and len(idx):
            lim = float(np.max(np.asarray(limits)[list(idx)]))
            a.axhline(lim, color="k", ls="--", lw=0.7, label=f"±{lim:g} N·m (effort limit, chosen)")
            a.axhline(-lim, color="k", ls="--", lw=0.7)
        a.set_ylabel(f"{what} torques {', '.join(sym[i] for i in idx)} (N·m)")
        a.grid(True, alpha=0.3)
        _legend(a, outside=True)
    ax[1].set_xlabel("time t (s)")
    _title(fig, title)
    return _save(fig, Path(path))


def diff_stability(path: str | Path, t: np.ndarray, sc: StabilityConditions, *, title: str | None = None) -> Path:
    """Figs. 11/18/25: (a) k2‖v_d‖ - k_p2 - k_p1 < 0 (30); (b) ‖e_Γ‖ vs the bound (31)."""
    fig = _figure(11, 7)
    ax = fig.subplots(2, 1, sharex=True)
    tt, c30 = _thin(t, sc.c30)
    ax[0].plot(tt, c30, color="tab:blue", lw=1, label="k2‖v_d‖ - k_p2 - k_p1")
    ax[0].axhline(0.0, color="k", lw=0.8)
    bad = c30 >= 0
    if bad.any():
        ax[0].fill_between(tt, 0, c30, where=bad, color="tab:red", alpha=0.3, label="(30) violated")
    ax[0].set_ylabel("condition (30) (1/s)")
    ax[0].set_title("(a) k2‖v_d‖ - k_p2 - k_p1 < 0", fontsize=PANEL_PT)
    floor = log_floor(t, np.column_stack([sc.norm_e_gamma, sc.norm_e_r]))
    tc, _, ng = _envelope(t, sc.norm_e_gamma)
    ax[1].semilogy(tc, np.maximum(ng, floor), color="tab:blue", lw=1, label="‖e_Γ‖ (20)")
    tt, b31, bc, ner = _thin(t, sc.bound31, sc.bound31_caption, sc.norm_e_r)
    ax[1].semilogy(tt, b31, "k--", lw=1, label="bound (31): 3k1‖η_1d‖/(k_p1+k_p2-k2‖v_d‖)")
    ax[1].semilogy(tt, np.maximum(ner, floor), color="tab:green", lw=0.8, alpha=0.8, label="‖e_r‖ (13)")
    ax[1].semilogy(tt, bc, ":", color="tab:green", lw=1, label="caption's bound: 3k1‖η_d‖/(…)")
    ax[1].set_ylim(bottom=floor)
    ax[1].set_ylabel("norm (mixed: m, rad, m/s, rad/s)")
    ax[1].set_xlabel("time t (s)")
    ax[1].set_title("(b) ‖e‖ ≤ 3k1‖η_d‖ / (k_p2 + k_p1 - k2‖v_d‖)  (undefined where (30) fails)", fontsize=PANEL_PT)
    for a in ax:
        a.grid(True, alpha=0.3)
        _legend(a, outside=True)
    _title(fig, title)
    return _save(fig, Path(path))


# ---------------------------------------------------------------------------- both
def error_norms(path: str | Path, runs: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]], *,
                title: str | None = None,
                labels: Sequence[str] = ("position error ‖(e_x, e_y)‖ (m)", "angle errors ‖(e_θ, joints)‖ (rad)")
                ) -> Path:  # fmt: skip
    """Runs compared: label → (t, position error norm, angle error norm), log scale.  Each
    run has its own line style (the first, the reference one, wide and pale) so that runs
    that coincide stay visible; the legends say which ones coincide."""
    fig = _figure(11, 8)
    ax = fig.subplots(2, 1, sharex=True)
    same = [
        coinciding({lab: (np.asarray(r[0]), np.asarray(r[1 + k])) for lab, r in runs.items()}, floor=1e-16)
        for k in (0, 1)
    ]
    texts = _numbered(list(runs), same, ("(a)", "(b)"))
    for k, a in enumerate(ax):
        for i, r in enumerate(runs.values()):
            tc, _, hi = _envelope(r[0], r[1 + k])
            a.semilogy(
                tc, np.maximum(hi, 1e-16), color=_COLORS[i % len(_COLORS)], **_STYLES[i % len(_STYLES)], label=texts[i]
            )
    for a, lab, panel in zip(ax, labels, ("(a) position", "(b) angles")):
        a.set_ylabel(lab)
        a.set_title(panel, fontsize=PANEL_PT, loc="left")
        a.grid(True, alpha=0.3)
    # one legend for both panels, under them
    _legend(ax[1], loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    ax[1].set_xlabel("time t (s)")
    _title(fig, title)
    return _save(fig, Path(path))
