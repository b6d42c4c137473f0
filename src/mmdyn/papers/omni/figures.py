"""The omni paper's figures (Villarreal-Cervantes et al.): Fig. 3 :func:`omni_errors`,
Fig. 4 :func:`omni_controls`, and :func:`lyapunov_plot` (V(z(t)) of (36)-(38)); drawn with
the shared toolkit :mod:`mmdyn.cases.figures`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ...cases import figures as shared
from ...cases.figures import (
    COLORS,
    PANEL_PT,
    STYLES,
    coinciding,
    envelope,
    figure,
    legend,
    log_floor,
    numbered_labels,
    suptitle,
    thin,
    torque_panels,
)

__all__ = ["omni_errors", "omni_controls", "lyapunov_plot"]


def omni_errors(
    path: str | Path, t: np.ndarray, e: np.ndarray, *, t_conv: float, band_paper: float = 1e-3, title: str | None = None
) -> Path:
    """Fig. 3: position errors e = ξ_d - ξ: (a) base x, y (m); (b) θ, q1..q3 (rad); (c) |e| (log)."""
    fig = figure(11, 9)
    ax = fig.subplots(3, 1, sharex=True)
    tt, ee = thin(t, e)
    for i, name in enumerate(("e_x", "e_y")):
        ax[0].plot(tt, ee[:, i], color=COLORS[i], label=f"${name}$")
    ax[0].set_ylabel("base position error (m)")
    for i, name in enumerate((r"e_\phi", "e_{q1}", "e_{q2}", "e_{q3}")):
        ax[1].plot(tt, ee[:, i + 2], color=COLORS[i + 2], label=f"${name}$")
    ax[1].set_ylabel("angle error (rad)")
    floor = log_floor(t, np.abs(e[:, :6]), at_most=band_paper)
    for i, name in enumerate(("x (m)", "y (m)", "φ (rad)", "q1 (rad)", "q2 (rad)", "q3 (rad)")):
        tc, _, hi = envelope(t, np.abs(e[:, i]))
        ax[2].semilogy(tc, np.maximum(hi, floor), color=COLORS[i], lw=0.8, label=f"|e| {name}")
    ax[2].set_ylim(bottom=floor)
    ax[2].axhline(band_paper, color="k", ls="--", lw=1, label=f"paper: band ≈ {band_paper:g}")
    ax[2].axvline(t_conv, color="0.5", ls=":", lw=1, label=f"band measured after {t_conv:g} s")
    ax[2].set_ylabel("|error| (m or rad)")
    ax[2].set_xlabel("time t (s)")
    for a, what in zip(ax, ("(a) base position", "(b) heading and joint angles", "(c) |error|, log scale")):
        a.grid(True, alpha=0.3)
        a.set_title(what, fontsize=PANEL_PT, loc="left")
        legend(a, outside=True)
    suptitle(fig, title or "Position error in trajectory tracking (omni paper, Fig. 3)")
    return shared.save(fig, Path(path))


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
    fig, ax, nw, sym = torque_panels(t, tau, names, numbered=True)
    for a, idx, what in zip(ax, (range(nw), range(nw, len(names))), ("(a) wheel", "(b) arm")):
        a.axhline(limit, color="k", ls="--", lw=0.8)
        a.axhline(-limit, color="k", ls="--", lw=0.8, label=f"±{limit:g} N·m (paper's design limit)")
        a.set_ylabel(f"{what} torques {', '.join(sym[i] for i in idx)} (N·m)")
        a.grid(True, alpha=0.3)
        legend(a, outside=True)
    ax[1].set_xlabel("time t (s)")
    suptitle(fig, title or "Control signal in trajectory tracking (omni paper, Fig. 4)")
    return shared.save(fig, Path(path))


def lyapunov_plot(
    path: str | Path, runs: Mapping[str, tuple[np.ndarray, np.ndarray]], *, title: str | None = None
) -> Path:
    """V(z(t)) = ½ zᵀPz along runs (label → (t, V)), log scale.  Each run has its own line
    style (the first wide and pale), so that runs that coincide stay visible; the legend
    says which ones coincide."""
    fig = figure(11, 4.8)
    ax = fig.subplots()
    same = coinciding({k: (np.asarray(t), np.asarray(V)) for k, (t, V) in runs.items()}, floor=1e-300)
    texts = numbered_labels(list(runs), [same])
    for i, (t, V) in enumerate(runs.values()):
        tc, _, hi = envelope(t, V)
        ax.semilogy(
            tc, np.maximum(hi, 1e-300), color=COLORS[i % len(COLORS)], **STYLES[i % len(STYLES)], label=texts[i]
        )
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("V(z) = ½ zᵀPz\n(mixed: m², rad², (m/s)², (rad/s)²)")
    ax.grid(True, alpha=0.3)
    legend(ax, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    suptitle(fig, title or "Lyapunov function (36) with P from (38), Q = I (omni paper; no figure there)")
    return shared.save(fig, Path(path))
