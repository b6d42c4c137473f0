"""The diff paper's figures (Pérez-Fuentevilla et al.): :func:`workspace_map` (Figs. 5, 12,
19), :func:`trajectory_space` (6, 13, 20), :func:`trajectory_plane` (7, 14, 21),
:func:`diff_stability` (11, 18, 25); errors and torques use the shared
:func:`~mmdyn.cases.figures.errors_with_zoom` and :func:`~mmdyn.cases.figures.torques_plot`."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ...cases import figures as shared
from ...cases.figures import PANEL_PT, envelope, figure, legend, log_floor, suptitle, thin

if TYPE_CHECKING:
    from .control import StabilityConditions
    from .reference import ArmGeometry

__all__ = ["workspace_map", "trajectory_space", "trajectory_plane", "diff_stability"]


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

    fig = figure(12, 5.5)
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
    legend(a3)
    a3.set_title("(a) reachable set along the path", fontsize=PANEL_PT)
    if t is not None:
        lo, hi = arm.z_range(psi)
        a2.fill_between(t, lo, hi, color="tab:green", alpha=0.25, label="reachable z at ψ_ef,d(t)")
        a2.plot(t, z_target, "k", lw=1.2, label="z_ef,d(t)")
        a2.set_xlabel("time t (s)")
        a2.set_ylabel("end-effector height z (m)")
        a2.grid(True, alpha=0.3)
        legend(a2)
        a2.set_title("(b) target height inside the reachable interval", fontsize=PANEL_PT)
    suptitle(fig, title)
    return shared.save(fig, Path(path))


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

    fig = figure(8, 6.5)
    a = fig.add_subplot(projection="3d")
    b, bd, e, ed = (thin(x)[0] for x in (base, base_desired, ee, ee_desired))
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
    legend(a)
    suptitle(fig, title)
    return shared.save(fig, Path(path))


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
    fig = figure(7.5, 6.5)
    a = fig.subplots()
    b, bd, e, ed = (thin(x)[0] for x in (base, base_desired, ee, ee_desired))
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
    legend(a)
    suptitle(fig, title)
    return shared.save(fig, Path(path))


def diff_stability(path: str | Path, t: np.ndarray, sc: StabilityConditions, *, title: str | None = None) -> Path:
    """Figs. 11/18/25: (a) k2‖v_d‖ - k_p2 - k_p1 < 0 (30); (b) ‖e_Γ‖ vs the bound (31)."""
    fig = figure(11, 7)
    ax = fig.subplots(2, 1, sharex=True)
    tt, c30 = thin(t, sc.c30)
    ax[0].plot(tt, c30, color="tab:blue", lw=1, label="k2‖v_d‖ - k_p2 - k_p1")
    ax[0].axhline(0.0, color="k", lw=0.8)
    bad = c30 >= 0
    if bad.any():
        ax[0].fill_between(tt, 0, c30, where=bad, color="tab:red", alpha=0.3, label="(30) violated")
    ax[0].set_ylabel("condition (30) (1/s)")
    ax[0].set_title("(a) k2‖v_d‖ - k_p2 - k_p1 < 0", fontsize=PANEL_PT)
    floor = log_floor(t, np.column_stack([sc.norm_e_gamma, sc.norm_e_r]))
    tc, _, ng = envelope(t, sc.norm_e_gamma)
    ax[1].semilogy(tc, np.maximum(ng, floor), color="tab:blue", lw=1, label="‖e_Γ‖ (20)")
    tt, b31, bc, ner = thin(t, sc.bound31, sc.bound31_caption, sc.norm_e_r)
    ax[1].semilogy(tt, b31, "k--", lw=1, label="bound (31): 3k1‖η_1d‖/(k_p1+k_p2-k2‖v_d‖)")
    ax[1].semilogy(tt, np.maximum(ner, floor), color="tab:green", lw=0.8, alpha=0.8, label="‖e_r‖ (13)")
    ax[1].semilogy(tt, bc, ":", color="tab:green", lw=1, label="caption's bound: 3k1‖η_d‖/(…)")
    ax[1].set_ylim(bottom=floor)
    ax[1].set_ylabel("norm (mixed: m, rad, m/s, rad/s)")
    ax[1].set_xlabel("time t (s)")
    ax[1].set_title("(b) ‖e‖ ≤ 3k1‖η_d‖ / (k_p2 + k_p1 - k2‖v_d‖)  (undefined where (30) fails)", fontsize=PANEL_PT)
    for a in ax:
        a.grid(True, alpha=0.3)
        legend(a, outside=True)
    suptitle(fig, title)
    return shared.save(fig, Path(path))
