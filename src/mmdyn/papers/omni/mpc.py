"""MPC on the omni paper's task (``mmdyn mpc mpc-omni``): :class:`OmniMPC`, |u| ≤ 3 N·m,
beside computed torque with tuned gains (:data:`OMNI_TUNED`) and with Table I's; its plan,
comparisons, verdict and figures in one class.  numpy, the controllers and :mod:`mmdyn.ocp`
are imported inside the methods only, so that listing the cases stays light."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...cases.mpc import MPCCase, MPCPlan, MPCRun, mpc_settings, short

if TYPE_CHECKING:
    from ...cases.scenarios import Scenario
    from ...control import Controller

__all__ = ["OmniMPC", "OMNI_TUNED"]

#: ``mmdyn tune omni``'s gains (docs/sweeps.md): band 0.037 rad on q3, 2.97 N·m over 150 s.
OMNI_TUNED = (4.017, 1.715)


class OmniMPC(MPCCase):
    """MPC on the omni paper's task, |u| ≤ 3 N·m, beside computed torque (tuned, Table I)."""

    def plan(self, quick: bool = False) -> MPCPlan:
        """Horizon 6 (4 with ``quick``) nodes of 40 ms, every pose coordinate weighted 100; 25 s,
        band after 20 s (``quick``: 2 s, after 1.5 s)."""
        st = mpc_settings(quick, w_base=100.0)
        why = (
            f"horizon {st.horizon} nodes (5 ms, then {st.horizon - 1} × 40 ms: "
            f"{0.005 + 0.04 * (st.horizon - 1):.3g} s look-ahead;"
            " 40 ms is below the RK4 stability "
            "limit of the light arm's fastest mode — 50 ms nodes diverge); weights 100 on every pose "
            "coordinate (1 cm or 0.01 rad costs like 0.1 N·m of torque beyond the feed-forward), 1 on η, "
            "1e-2 on u − τ_ff; terminal ×10; at most 2 Box-FDDP iterations per 5 ms step"
        )
        return MPCPlan(st, 2.0 if quick else 25.0, 1.5 if quick else 20.0, why)

    def comparisons(self, scn: Scenario, box: Any) -> list[tuple[str, str, Controller]]:
        """Computed torque with :data:`OMNI_TUNED` gains (``ct_tuned``) and Table I's (``ct_table1``)."""
        from .control import OmniComputedTorque, OmniGains

        return [
            (
                "ct_tuned",
                f"computed torque, tuned gains k_p = {OMNI_TUNED[0]}, k_d = {OMNI_TUNED[1]}",
                OmniComputedTorque(scn.robot, scn.reference, gains=OmniGains(*OMNI_TUNED), limits=box),
            ),
            ("ct_table1", "computed torque, Table I gains", scn.controller(limits=box)),
        ]

    def verdict(self, summary: Mapping[str, Any]) -> list[str]:
        """MPC's q3 band against tuned computed torque's, within the box."""
        mpc, ct = summary["runs"][0], summary["runs"][1]
        a, b = mpc["band"]["q3"], ct["band"]["q3"]
        verdict = (
            f"MPC's q3 band {short(a)} rad is {b / a:.3g}× smaller than tuned computed torque's {short(b)} rad"
            if a < b
            else f"MPC's q3 band {short(a)} rad does **not** beat tuned computed torque's {short(b)} rad "
            f"(by {short(a - b)} rad)"
        )
        return [
            f"q3: {verdict}, within |u| ≤ {short(max(summary['box_Nm']))} N·m "
            f"(MPC peak {short(mpc['peak_abs_u'])} N·m).",
            "",
        ]

    def figures(self, scn: Scenario, runs: Sequence[MPCRun], directory: Path, box: Any, after: float) -> dict[str, str]:
        """The omni task's figures: errors and torques as the omni paper's Figs. 3-4, |e_q3| per run."""
        import numpy as np

        from ...cases.figures import comparison_plot
        from .figures import omni_controls, omni_errors

        res = runs[0].result
        out = {}
        e = scn.errors(res)["e"]
        p = omni_errors(
            directory / "errors.png",
            res.t,
            e,
            t_conv=after,
            title="MPC: position error, omni paper task (cf. omni paper Fig. 3)",
        )
        out["MPC tracking errors"] = p.name
        p = omni_controls(
            directory / "torques.png",
            res.t,
            res.tau,
            list(res.actuator_names),
            limit=float(box.max()),
            title="MPC: torques within the 3 N·m box (cf. omni paper Fig. 4)",
        )
        out["MPC torques, ±3 N·m box"] = p.name
        curves = {r.label: (r.result.t, np.abs(scn.errors(r.result)["e"][:, 5])) for r in runs}
        p = comparison_plot(
            directory / "compare_q3.png",
            curves,
            ylabel="|e_q3| (rad)",
            after=after,
            title="Last link q3: MPC vs computed torque, |u| ≤ 3 N·m",
        )
        out["|e_q3|: MPC vs computed torque"] = p.name
        return out
