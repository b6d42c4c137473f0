"""The numbers the report puts next to the papers' claims.

All metrics are plain dicts of floats/lists (JSON-able), SI units, and say over which
time window they are taken (``after_s``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..control import stability_conditions
from .stability import linear_closed_loop, lyapunov_values, omni_lyapunov

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..control import OmniGains
    from ..simulation import SimulationResult
    from .scenarios import DiffScenario, OmniScenario

__all__ = ["omni_metrics", "diff_metrics", "torque_metrics", "omni_stability_margin"]

OMNI_COORDS = ("x", "y", "theta", "q1", "q2", "q3")
DIFF_E_NAMES = ("e_x", "e_y", "e_theta")
DIFF_ETA_NAMES = ("e_v", "e_omega", "e_phi1dot", "e_phi2dot")


def torque_metrics(result: SimulationResult, limits: ArrayLike | None = None, after: float = 1.0) -> dict:
    """Peak |τ| per actuator (applied and commanded), overall and after ``after`` s."""
    tau, cmd = result.tau, result.tau_cmd
    late = result.t >= after
    out = {
        "actuators": list(result.actuator_names),
        "peak_abs_tau": np.abs(tau).max(axis=0).tolist(),
        "peak_abs_tau_max": float(np.abs(tau).max()),
        "peak_abs_tau_time_s": result.t[np.argmax(np.abs(tau).max(axis=1))].item(),
        "peak_abs_tau_cmd_max": float(np.abs(cmd).max()),
        f"peak_abs_tau_after_{after:g}s": np.abs(tau[late]).max(axis=0).tolist() if late.any() else None,
        f"peak_abs_tau_after_{after:g}s_max": float(np.abs(tau[late]).max()) if late.any() else None,
    }
    if limits is not None:
        lim = np.asarray(limits, dtype=float)
        sat = np.abs(cmd) > lim
        out["saturated_fraction"] = float(np.mean(sat.any(axis=1)))
        out["limits"] = lim.tolist()
    return out


def omni_metrics(scn: OmniScenario, result: SimulationResult, errors: dict | None = None) -> dict:
    """Error band after ``scn.t_conv``, peak |u|, V(z(t)), deviation from the linear (34)."""
    err = scn.errors(result) if errors is None else errors
    e, z = err["e"], err["z"]
    late = result.t >= scn.t_conv
    band = np.abs(e[late]).max(axis=0)
    A, P, _ = omni_lyapunov(scn.gains)
    V = lyapunov_values(P, z)
    early = ~late
    dV = np.diff(V[early]) if early.sum() > 1 else np.zeros(0)
    zlin = linear_closed_loop(A, z[0], result.t)
    out = {
        "after_s": scn.t_conv,
        "band": dict(zip(OMNI_COORDS, band.tolist())),
        "band_position_m": float(band[:2].max()),
        "band_angles_rad": float(band[2:].max()),
        "rms_late": dict(zip(OMNI_COORDS, np.sqrt(np.mean(e[late] ** 2, axis=0)).tolist())),
        "initial_error": dict(zip(OMNI_COORDS, e[0].tolist())),
        "V0": float(V[0]),
        "V_at_band_start": float(V[late][0]),
        "V_max_after": float(V[late].max()),
        "V_decreasing_fraction_before": float(np.mean(dV <= 0)) if dV.size else None,
        "deviation_from_linear_34": float(np.abs(z - zlin).max()),
        "deviation_from_linear_34_after": float(np.abs(z - zlin)[late].max()),
        "torque": torque_metrics(result),
        "u_within_3Nm": bool(np.abs(result.tau).max() <= 3.0),
    }
    return out


def diff_metrics(scn: DiffScenario, result: SimulationResult, errors: dict | None = None) -> dict:
    """Error bands after ``scn.t_conv``, conditions (30), (31) along the run, peak |τ|."""
    err = scn.errors(result) if errors is None else errors
    ref = scn.reference(result.t)
    sc = stability_conditions(scn.gains, ref.eta, err["e_gamma"], err["e_r"])
    late = result.t >= scn.t_conv
    defined = sc.holds30
    ratio = np.where(defined, sc.norm_e_gamma / np.where(defined, sc.bound31, 1.0), np.nan)
    ratio_c = np.where(defined, sc.norm_e_r / np.where(defined, sc.bound31_caption, 1.0), np.nan)
    return {
        "after_s": scn.t_conv,
        "band_e": dict(zip(DIFF_E_NAMES, np.abs(err["e"][late]).max(axis=0).tolist())),
        "band_e_phi": dict(zip(("e_phi1", "e_phi2"), np.abs(err["e_phi"][late]).max(axis=0).tolist())),
        "band_e_eta": dict(zip(DIFF_ETA_NAMES, np.abs(err["e_eta"][late]).max(axis=0).tolist())),
        "band_position_m": float(np.abs(err["e"][late][:, :2]).max()),
        "max_norm_e_gamma": float(sc.norm_e_gamma.max()),
        "max_norm_e_gamma_after": float(sc.norm_e_gamma[late].max()),
        "initial_norm_e_gamma": float(sc.norm_e_gamma[0]),
        "c30_max": float(sc.c30.max()),
        "c30_holds_fraction": float(np.mean(sc.holds30)),
        "c30_holds_throughout": bool(np.all(sc.holds30)),
        "vd_max_m_s": float(np.abs(ref.eta[:, 0]).max()),
        "vd_limit_for_c30_m_s": float((scn.gains.kp[0] + scn.gains.kp[1]) / scn.gains.k[1]),
        "bound31_min": float(np.nanmin(sc.bound31)) if defined.any() else None,
        "c31_holds_where_defined": (
            bool(np.all(sc.norm_e_gamma[defined] <= sc.bound31[defined])) if defined.any() else None
        ),
        "c31_holds_fraction_of_run": float(np.mean(sc.holds31)),
        "c31_max_ratio": float(np.nanmax(ratio)) if defined.any() else None,
        "c31_max_ratio_after": float(np.nanmax(ratio[late])) if (defined & late).any() else None,
        "c31_caption_holds_where_defined": bool(np.all(sc.norm_e_r[defined] <= sc.bound31_caption[defined]))
        if defined.any()
        else None,
        "c31_caption_max_ratio": float(np.nanmax(ratio_c)) if defined.any() else None,
        "torque": torque_metrics(result),
    }


def omni_stability_margin(gains: OmniGains) -> float:
    """min over coordinates of the decay rate of ë + k_d ė + k_p e = 0 (1/s)."""
    kp, kd = np.asarray(gains.kp, dtype=float), np.asarray(gains.kd, dtype=float)
    disc = kd**2 - 4 * kp
    rate = np.where(disc < 0, kd / 2, (kd - np.sqrt(np.maximum(disc, 0.0))) / 2)
    return float(rate.min())
