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

import contextlib
import contextvars
import io as _io
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np

from .. import io

__all__ = [
    "resolution", "omni_errors", "omni_controls", "end_effector_paths", "lyapunov_plot", "workspace_map", "trajectory_space",
    "trajectory_plane", "errors_with_zoom", "torques_plot", "diff_stability", "error_norms",
]  # fmt: skip

_MAX_POINTS = 4000
_DPI: contextvars.ContextVar[int] = contextvars.ContextVar("mmdyn_figure_dpi", default=110)


@contextlib.contextmanager
def resolution(dpi: int) -> Iterator[None]:
    """Figures written inside the block use ``dpi`` (quick runs use a low one)."""
    token = _DPI.set(int(dpi))
    try:
        yield
    finally:
        _DPI.reset(token)
_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"]


def _figure(w: float, h: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: Path) -> Path:
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI.get())
    return io.write_bytes(path, buf.getvalue())


def _thin(*arrays, n: int = _MAX_POINTS):
    """Every k-th row so that at most ``n`` are drawn (the last row always kept)."""
    m = len(arrays[0])
    k = max(1, int(np.ceil(m / n)))
    idx = np.r_[np.arange(0, m, k), m - 1] if (m - 1) % k else np.arange(0, m, k)
    return [np.asarray(a)[idx] for a in arrays]


def _envelope(t, y, n: int = 1500):
    """(t, min, max) of |y| per bin: a faithful picture of a band at any resolution."""
    m = len(t)
    if m <= 2 * n:
        return t, y, y
    edges = np.linspace(0, m, n + 1).astype(int)
    tc = np.array([t[a] for a in edges[:-1]])
    lo = np.array([y[a:b].min() for a, b in zip(edges[:-1], edges[1:])])
    hi = np.array([y[a:b].max() for a, b in zip(edges[:-1], edges[1:])])
    return tc, lo, hi


def _title(fig, title: str | None):
    if title:
        fig.suptitle(title, fontsize=11)


# ---------------------------------------------------------------------------- omni
def omni_errors(path, t, e, *, t_conv: float, band_paper: float = 1e-3, title: str | None = None) -> Path:
    """Fig. 3: position errors e = ξ_d - ξ: (a) base x, y (m); (b) θ, q1..q3 (rad); (c) |e| (log)."""
    fig = _figure(9, 9)
    ax = fig.subplots(3, 1, sharex=True)
    tt, ee = _thin(t, e)
    for i, name in enumerate(("e_x", "e_y")):
        ax[0].plot(tt, ee[:, i], color=_COLORS[i], label=f"${name}$")
    ax[0].set_ylabel("base position error (m)")
    for i, name in enumerate((r"e_\phi", "e_{q1}", "e_{q2}", "e_{q3}")):
        ax[1].plot(tt, ee[:, i + 2], color=_COLORS[i + 2], label=f"${name}$")
    ax[1].set_ylabel("angle error (rad)")
    for i, name in enumerate(("x (m)", "y (m)", "φ (rad)", "q1 (rad)", "q2 (rad)", "q3 (rad)")):
        tc, _, hi = _envelope(t, np.abs(e[:, i]))
        ax[2].semilogy(tc, np.maximum(hi, 1e-16), color=_COLORS[i], lw=0.8, label=f"|e| {name}")
    ax[2].axhline(band_paper, color="k", ls="--", lw=1, label="paper: band ≈ 1e-3")
    ax[2].axvline(t_conv, color="0.5", ls=":", lw=1, label=f"band measured after {t_conv:g} s")
    ax[2].set_ylabel("|error| (m or rad)")
    ax[2].set_xlabel("time t (s)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=4, loc="upper right")
    _title(fig, title or "Position error in trajectory tracking (omni, cf. paper Fig. 3)")
    return _save(fig, Path(path))


def _torque_panels(t, tau, names: Sequence[str]):
    """A figure with wheel torques (top) and arm torques (bottom) plotted; (fig, axes, n_wheels)."""
    fig = _figure(9, 6.5)
    ax = fig.subplots(2, 1, sharex=True)
    tt, uu = _thin(t, tau)
    nw = sum("wheel" in n for n in names)
    for i, n in enumerate(names):
        a = ax[0] if i < nw else ax[1]
        a.plot(tt, uu[:, i], color=_COLORS[i], lw=0.9, label=n)
    return fig, ax, nw


def omni_controls(path, t, tau, names: Sequence[str], *, limit: float = 3.0, title: str | None = None) -> Path:
    """Fig. 4: control signals u (N·m): (a) wheels τ4..τ6, (b) arm τ1..τ3, with ±limit."""
    fig, ax, nw = _torque_panels(t, tau, names)
    for a, what in zip(ax, ("wheel torques τ4..τ6", "arm torques τ1..τ3")):
        a.axhline(limit, color="k", ls="--", lw=0.8)
        a.axhline(-limit, color="k", ls="--", lw=0.8, label=f"±{limit:g} N·m (paper's design limit)")
        a.set_ylabel(f"{what} (N·m)")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=4, loc="upper right")
    ax[1].set_xlabel("time t (s)")
    _title(fig, title or "Control signal in trajectory tracking (omni, cf. paper Fig. 4)")
    return _save(fig, Path(path))


def end_effector_paths(path, actual: np.ndarray, desired: np.ndarray, *, base: np.ndarray | None = None,
                       base_desired: np.ndarray | None = None, title: str | None = None) -> Path:
    """Fig. 5: end-effector path (m, world frame), (a) isometric 3D view, (b) from above."""
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    fig = _figure(12, 5.5)
    a3 = fig.add_subplot(1, 2, 1, projection="3d")
    a2 = fig.add_subplot(1, 2, 2)
    (act,) = _thin(actual)
    (des,) = _thin(desired)
    a3.plot(des[:, 0], des[:, 1], des[:, 2], "k--", lw=0.8, label="desired (FK at the reference)")
    a3.plot(act[:, 0], act[:, 1], act[:, 2], color="tab:blue", lw=1.0, label="simulated")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_zlabel("z (m)")
    a3.view_init(elev=30, azim=-60)
    a3.set_title("(a) isometric view", fontsize=9)
    a3.legend(fontsize=7)
    a2.plot(des[:, 0], des[:, 1], "k--", lw=0.8, label="end effector, desired")
    a2.plot(act[:, 0], act[:, 1], color="tab:blue", lw=1.0, label="end effector, simulated")
    if base is not None:
        (b,) = _thin(base)
        a2.plot(b[:, 0], b[:, 1], color="tab:orange", lw=0.8, alpha=0.8, label="base, simulated")
    if base_desired is not None:
        (bd,) = _thin(base_desired)
        a2.plot(bd[:, 0], bd[:, 1], ":", color="tab:orange", lw=0.8, label="base, desired")
    a2.set_xlabel("x (m)")
    a2.set_ylabel("y (m)")
    a2.set_aspect("equal", adjustable="datalim")
    a2.grid(True, alpha=0.3)
    a2.legend(fontsize=7)
    a2.set_title("(b) from above", fontsize=9)
    _title(fig, title or "End-effector trajectory in Cartesian space (omni, cf. paper Fig. 5)")
    return _save(fig, Path(path))


def lyapunov_plot(path, runs: Mapping[str, tuple[np.ndarray, np.ndarray]], *, title: str | None = None) -> Path:
    """V(z(t)) = ½ zᵀPz along runs (label → (t, V)), log scale."""
    fig = _figure(9, 4.5)
    ax = fig.subplots()
    for i, (label, (t, V)) in enumerate(runs.items()):
        tc, _, hi = _envelope(t, V)
        ax.semilogy(tc, np.maximum(hi, 1e-300), color=_COLORS[i], lw=1, label=label)
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("V(z) = ½ zᵀPz (mixed units: m², rad², (m/s)², (rad/s)²)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _title(fig, title or "Lyapunov function (36) with P from (38), Q = I")
    return _save(fig, Path(path))


# ---------------------------------------------------------------------------- diff
def workspace_map(path, base_xy, theta, psi, z_target, arm, *, ee_desired=None, t=None, title=None) -> Path:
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
        a3.plot(p[:, 0], p[:, 1], p[:, 2], color="tab:green", lw=0.4, alpha=0.5)
    if ee_desired is not None:
        a3.plot(ee_desired[:, 0], ee_desired[:, 1], ee_desired[:, 2], "k", lw=1.2, label="desired end effector")
    a3.plot(base_xy[:, 0], base_xy[:, 1], 0 * base_xy[:, 0], color="tab:orange", lw=1, label="base path")
    a3.plot([], [], color="tab:green", lw=1, label="reachable (φ1 ∈ [-π/2, π/2], φ1+φ2 = ψ_ef,d)")
    a3.set_xlabel("x (m)")
    a3.set_ylabel("y (m)")
    a3.set_zlabel("z (m)")
    a3.legend(fontsize=7)
    a3.set_title("(a) reachable set along the path", fontsize=9)
    if t is not None:
        lo, hi = arm.z_range(psi)
        a2.fill_between(t, lo, hi, color="tab:green", alpha=0.25, label="reachable z at ψ_ef,d(t)")
        a2.plot(t, z_target, "k", lw=1.2, label="z_ef,d(t)")
        a2.set_xlabel("time t (s)")
        a2.set_ylabel("end-effector height z (m)")
        a2.grid(True, alpha=0.3)
        a2.legend(fontsize=7)
        a2.set_title("(b) target height inside the reachable interval", fontsize=9)
    _title(fig, title)
    return _save(fig, Path(path))


def trajectory_space(path, base, base_desired, ee, ee_desired, *, title=None) -> Path:
    """Figs. 6/13/20: base and end-effector trajectories in space (m)."""
    import mpl_toolkits.mplot3d  # noqa: F401

    fig = _figure(8, 6.5)
    a = fig.add_subplot(projection="3d")
    b, bd, e, ed = (_thin(x)[0] for x in (base, base_desired, ee, ee_desired))
    a.plot(bd[:, 0], bd[:, 1], bd[:, 2], "k--", lw=0.8, label="base, desired")
    a.plot(b[:, 0], b[:, 1], b[:, 2], color="tab:orange", lw=1, label="base, simulated")
    a.plot(ed[:, 0], ed[:, 1], ed[:, 2], "k:", lw=0.8, label="end effector, desired")
    a.plot(e[:, 0], e[:, 1], e[:, 2], color="tab:blue", lw=1, label="end effector, simulated")
    a.scatter(*b[0], color="tab:orange", s=15)
    a.scatter(*e[0], color="tab:blue", s=15, label="start")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_zlabel("z (m)")
    a.legend(fontsize=7)
    _title(fig, title)
    return _save(fig, Path(path))


def trajectory_plane(path, base, base_desired, ee, ee_desired, *, title=None) -> Path:
    """Figs. 7/14/21: the same in the xy plane (m)."""
    fig = _figure(7.5, 6.5)
    a = fig.subplots()
    b, bd, e, ed = (_thin(x)[0] for x in (base, base_desired, ee, ee_desired))
    a.plot(bd[:, 0], bd[:, 1], "k--", lw=0.8, label="base, desired")
    a.plot(b[:, 0], b[:, 1], color="tab:orange", lw=1, label="base, simulated")
    a.plot(ed[:, 0], ed[:, 1], "k:", lw=0.8, label="end effector, desired")
    a.plot(e[:, 0], e[:, 1], color="tab:blue", lw=1, label="end effector, simulated")
    a.plot(*b[0, :2], "o", color="tab:orange", ms=4)
    a.plot(*e[0, :2], "o", color="tab:blue", ms=4, label="start")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.set_aspect("equal", adjustable="datalim")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=7)
    _title(fig, title)
    return _save(fig, Path(path))


def errors_with_zoom(path, t, err, labels: Sequence[str], *, ylabel: str, t_zoom: float, title=None) -> Path:
    """Figs. 8/9 (15/16, 22/23): (a) errors over the run, (b) zoom on t ≥ t_zoom."""
    fig = _figure(9, 7)
    ax = fig.subplots(2, 1)
    tt, ee = _thin(t, err)
    late = tt >= t_zoom
    for i, lab in enumerate(labels):
        ax[0].plot(tt, ee[:, i], color=_COLORS[i], lw=0.9, label=lab)
        ax[1].plot(tt[late], ee[late, i], color=_COLORS[i], lw=0.9, label=lab)
    ax[0].set_title("(a) whole run", fontsize=9)
    ax[1].set_title(f"(b) zoom: t ≥ {t_zoom:g} s", fontsize=9)
    for a in ax:
        a.set_xlabel("time t (s)")
        a.set_ylabel(ylabel)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=5, loc="upper right")
    _title(fig, title)
    return _save(fig, Path(path))


def torques_plot(path, t, tau, names: Sequence[str], *, limits=None, title=None) -> Path:
    """Figs. 10/17/24: τ_red(t) (N·m), with the actuators' effort limits if given."""
    fig, ax, nw = _torque_panels(t, tau, names)
    for a, what, idx in zip(ax, ("wheel torques τ_d, τ_i", "arm torques τ_1, τ_2"), (range(nw), range(nw, len(names)))):
        if limits is not None and len(idx):
            lim = float(np.max(np.asarray(limits)[list(idx)]))
            a.axhline(lim, color="k", ls="--", lw=0.7, label=f"±{lim:g} N·m (effort limit, chosen)")
            a.axhline(-lim, color="k", ls="--", lw=0.7)
        a.set_ylabel(f"{what} (N·m)")
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3, loc="upper right")
    ax[1].set_xlabel("time t (s)")
    _title(fig, title)
    return _save(fig, Path(path))


def diff_stability(path, t, sc, *, title=None) -> Path:
    """Figs. 11/18/25: (a) k2‖v_d‖ - k_p2 - k_p1 < 0 (30); (b) ‖e_Γ‖ vs the bound (31)."""
    fig = _figure(9, 7)
    ax = fig.subplots(2, 1, sharex=True)
    tt, c30 = _thin(t, sc.c30)
    ax[0].plot(tt, c30, color="tab:blue", lw=1, label="k2‖v_d‖ - k_p2 - k_p1")
    ax[0].axhline(0.0, color="k", lw=0.8)
    bad = c30 >= 0
    if bad.any():
        ax[0].fill_between(tt, 0, c30, where=bad, color="tab:red", alpha=0.3, label="(30) violated")
    ax[0].set_ylabel("condition (30) (1/s)")
    ax[0].set_title("(a) k2‖v_d‖ - k_p2 - k_p1 < 0", fontsize=9)
    tc, _, ng = _envelope(t, sc.norm_e_gamma)
    ax[1].semilogy(tc, np.maximum(ng, 1e-16), color="tab:blue", lw=1, label="‖e_Γ‖ (20)")
    tt, b31, bc, ner = _thin(t, sc.bound31, sc.bound31_caption, sc.norm_e_r)
    ax[1].semilogy(tt, b31, "k--", lw=1, label="bound (31): 3k1‖η_1d‖/(k_p1+k_p2-k2‖v_d‖)")
    ax[1].semilogy(tt, np.maximum(ner, 1e-16), color="tab:green", lw=0.8, alpha=0.8, label="‖e_r‖ (13)")
    ax[1].semilogy(tt, bc, ":", color="tab:green", lw=1, label="caption's bound: 3k1‖η_d‖/(…)")
    ax[1].set_ylabel("norm (mixed units)")
    ax[1].set_xlabel("time t (s)")
    ax[1].set_title("(b) ‖e‖ ≤ 3k1‖η_d‖ / (k_p2 + k_p1 - k2‖v_d‖)  (undefined where (30) fails)", fontsize=9)
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    _title(fig, title)
    return _save(fig, Path(path))


# ---------------------------------------------------------------------------- both
def error_norms(path, runs: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]], *, title=None,
                labels=("position error ‖(e_x, e_y)‖ (m)", "angle errors ‖(e_θ, joints)‖ (rad)")) -> Path:
    """Runs compared: label → (t, position error norm, angle error norm), log scale."""
    fig = _figure(9, 7)
    ax = fig.subplots(2, 1, sharex=True)
    for i, (lab, (t, ep, ea)) in enumerate(runs.items()):
        for a, y in zip(ax, (ep, ea)):
            tc, _, hi = _envelope(t, y)
            # the first run (the reference one) wide and pale, so runs that coincide with it stay visible
            a.semilogy(tc, np.maximum(hi, 1e-16), color=_COLORS[i % len(_COLORS)], lw=2.6 if i == 0 else 0.9,
                       alpha=0.45 if i == 0 else 1.0, label=lab)
    for a, lab in zip(ax, labels):
        a.set_ylabel(lab)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    ax[1].set_xlabel("time t (s)")
    _title(fig, title)
    return _save(fig, Path(path))
