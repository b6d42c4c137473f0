"""MPC on a diff paper path (``mmdyn mpc mpc-diff-circle``, ``mpc-diff-lemniscate``):
:class:`DiffMPC`, the box at the robot's effort limits, beside the paper's law; its plan,
comparisons and figures in one class.  numpy, the controllers and :mod:`mmdyn.ocp` are
imported inside the methods only, so that listing the cases stays light."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...cases.mpc import MPCCase, MPCPlan, MPCRun, mpc_settings

if TYPE_CHECKING:
    from ...cases.scenarios import Scenario
    from ...control import Controller

__all__ = ["DiffMPC"]


class DiffMPC(MPCCase):
    """MPC on a diff paper path, the box at the robot's effort limits, beside the paper's law."""

    def plan(self, quick: bool = False) -> MPCPlan:
        """As :class:`OmniMPC`, the base position weighted 1000; 10 s, band after 5 s (``quick``:
        1 s, after 0.75 s)."""
        st = mpc_settings(quick, w_base=[1000.0, 1000.0, 100.0])
        why = (
            "as omni, with the base position weighted 1000 (the nonholonomic base corrects a lateral error "
            "only by turning: a heavier position weight makes the horizon plan that turn)"
        )
        return MPCPlan(st, 1.0 if quick else 10.0, 0.75 if quick else 5.0, why)

    def comparisons(self, scn: Scenario, box: Any) -> list[tuple[str, str, Controller]]:
        """The paper's law with its table's gains (``ct_paper``)."""
        return [("ct_paper", f"the paper's law, {self.gains_table} gains", scn.controller(limits=box))]

    def figures(self, scn: Scenario, runs: Sequence[MPCRun], directory: Path, box: Any, after: float) -> dict[str, str]:
        """A diff path's figures: errors with a zoom, torques with the box, ‖e_xy‖ per run."""
        import numpy as np

        from ...cases.figures import comparison_plot, errors_with_zoom, torques_plot

        name = self.name
        res = runs[0].result
        out = {}
        err = scn.errors(res)
        e = np.hstack([err["e"], err["e_phi"]])
        p = errors_with_zoom(
            directory / "errors.png",
            res.t,
            e,
            ["e_x (m)", "e_y (m)", "e_θ (rad)", "e_φ1 (rad)", "e_φ2 (rad)"],
            ylabel="error (m or rad)",
            t_zoom=after,
            title=f"MPC: tracking errors, {name}",
        )
        out["MPC tracking errors"] = p.name
        p = torques_plot(
            directory / "torques.png",
            res.t,
            res.tau,
            list(res.actuator_names),
            limits=box,
            title=f"MPC: torques within the box, {name}",
        )
        out["MPC torques with the box"] = p.name
        curves = {}
        for r in runs:
            er = scn.errors(r.result)
            curves[r.label] = (r.result.t, np.linalg.norm(er["e"][:, :2], axis=1))
        p = comparison_plot(
            directory / "compare_position.png",
            curves,
            ylabel="base position error ‖e_xy‖ (m)",
            after=after,
            title=f"Base position error: MPC vs the paper's law, {name}",
        )
        out["‖e_xy‖: MPC vs the paper's law"] = p.name
        return out
