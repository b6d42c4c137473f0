"""The identification report's figures: held-out torques measured vs predicted, the base
parameters with their error bars, the excitation trajectory."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["torque_figure", "parameter_figure", "excitation_figure"]


def _png(fig: Any, path: Path) -> Path:
    import io as _io

    from ..io import write_bytes

    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return write_bytes(path, buf.getvalue())


def _figure(w: float, h: float) -> Any:
    from ..optional import require

    canvas = require("matplotlib.backends.backend_agg", feature="identification figures", extra="identify")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), layout="constrained")
    canvas.FigureCanvasAgg(fig)
    return fig


def torque_figure(path: Path, result: Any) -> Path:
    """Held-out samples: measured τ, predicted by the identified and by the URDF's model, per actuator."""
    from .estimate import predicted_torques

    val = result.validation
    reg, bp = result.regressor, result.base
    pred = predicted_torques(reg, bp, result.beta, val)
    urdf = predicted_torques(reg, bp, result.beta_urdf, val)
    names = reg.robot.actuator_names
    n = len(names)
    fig = _figure(8, 1.6 * n + 0.6)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for k, ax in enumerate(axes):
        ax.plot(val.t, val.tau[:, k], ".", ms=2, color="0.3", label="measured (filtered)")
        ax.plot(val.t, pred[:, k], "-", lw=1, color="C0", label="identified")
        ax.plot(val.t, urdf[:, k], "--", lw=1, color="C3", label="URDF")
        ax.set_ylabel(f"{names[k]}\nN·m", fontsize=7)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[0].set_title(
        f"held-out torques: rms error {result.validation_rms:.3g} (identified), "
        f"{result.validation_rms_urdf:.3g} (URDF)",
        fontsize=9,
    )
    axes[-1].set_xlabel("t (s)")
    return _png(fig, path)


def parameter_figure(path: Path, result: Any) -> Path:
    """The base parameters: least squares ± 2σ, the reported estimate and the URDF's, each scaled
    by max(|URDF|, |estimate|, 2σ) so they share one axis."""
    bp = result.base
    b, s, rep, urdf = result.fit.beta, result.fit.std, result.beta, result.beta_urdf
    scale = np.maximum.reduce([np.abs(urdf), np.abs(b), 2 * s, np.full_like(b, 1e-12)])
    x = np.arange(bp.rank)
    fig = _figure(max(6, 0.22 * bp.rank + 2), 4.5)
    ax = fig.subplots()
    ax.errorbar(x, b / scale, yerr=2 * s / scale, fmt="o", ms=3, color="C0", label="least squares ± 2σ")
    if result.consistent is not None:
        ax.plot(x, rep / scale, "s", ms=3, mfc="none", color="C2", label="consistent (SDP)")
    ax.plot(x, urdf / scale, "x", ms=4, color="C3", label="URDF")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xticks(x)
    ax.set_xticklabels([f"β{k + 1}" for k in x], rotation=90, fontsize=6)
    ax.set_ylabel("value / max(|URDF|, |estimate|, 2σ)")
    ax.legend(fontsize=7)
    ax.set_title(f"{bp.rank} base parameters of {result.robot} (names in report.md)", fontsize=9)
    return _png(fig, path)


def excitation_figure(path: Path, t: np.ndarray, positions: np.ndarray, names: tuple[str, ...]) -> Path:
    """The excitation's joint positions over time."""
    fig = _figure(8, 3.5)
    ax = fig.subplots()
    for k, n in enumerate(names):
        ax.plot(t, positions[:, k], lw=1, label=n)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("position (rad or m)")
    ax.legend(fontsize=6, ncol=3)
    return _png(fig, path)
