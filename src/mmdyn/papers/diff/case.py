r"""The diff paper's cases (Pérez-Fuentevilla et al.): what each is, how it runs, its claims
and its figures, in one class, :class:`DiffCase` (one instance per trajectory: circle,
lemniscate, lissajous).

* what it is: the scenario (:class:`~mmdyn.papers.diff.scenario.DiffScenario`: RK4 + ZOH,
  1 ms, 20 s, offset start), Tables 2-4's gains and their sweepable names
  (:func:`diff_parameters`), the metrics (:func:`diff_metrics`: bands, (30), (31));
* how it runs (:meth:`DiffCase.run`): ``nominal``, ``continuous``, ``paper``,
  ``paper_controller``; the paper's seven figures, the runs compared, the replay;
* its claims (:meth:`DiffCase.claims`).

numpy and the controllers are imported inside the functions only, so that listing the
cases (``mmdyn reproduce --help``) stays light.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

from ...cases.base import Case, GainParameter

if TYPE_CHECKING:
    from ...cases.outcome import CaseOutcome, Claim
    from ...cases.runs import Context, RunRecord
    from ...cases.scenarios import Scenario
    from ...robot import MobileManipulator
    from ...simulation import SimulationResult
    from .scenario import DiffScenario

__all__ = ["DiffCase", "DIFF_BAND", "diff_parameters", "diff_metrics"]

#: The diff error coordinates of a band (e_x, e_y, e_θ (12), e_φ1, e_φ2).
DIFF_BAND = ("e_x", "e_y", "e_theta", "e_phi1", "e_phi2")
DIFF_E_NAMES = ("e_x", "e_y", "e_theta")
DIFF_ETA_NAMES = ("e_v", "e_omega", "e_phi1dot", "e_phi2dot")


@functools.lru_cache(maxsize=1)
def _diff_parameters() -> dict[str, GainParameter]:
    out = {"kp": GainParameter("kp", "kp", (0, 1, 2, 3), "1/s", "K_p on all of e_η (k_p1..k_p4)", 0)}
    eta = ("e_v", "e_ω", "e_φ̇1", "e_φ̇2")
    for i in range(4):
        out[f"kp{i + 1}"] = GainParameter(f"kp{i + 1}", "kp", (i,), "1/s", f"K_p entry on {eta[i]}", 2)
    ks = (("1/s²", "u1 = k1 e_rx"), ("1/(m²·s)", "u2 ∋ k2 v_d sinc(e_θ) e_ry"), ("1/s²", "u2 ∋ k3 e_θ"),
          ("1/s²", "u3 = k4 e_φ1"), ("1/s²", "u4 = k5 e_φ2"))  # fmt: skip
    for i, (unit, what) in enumerate(ks):
        out[f"k{i + 1}"] = GainParameter(f"k{i + 1}", "k", (i,), unit, what, 2)
    return out


def diff_parameters() -> dict[str, GainParameter]:
    """The diff law's gain names (``kp``, ``kp1``…``kp4``, ``k1``…``k5``)."""
    return dict(_diff_parameters())


def diff_metrics(scn: DiffScenario, result: SimulationResult, errors: dict | None = None) -> dict:
    """Error bands after ``scn.t_conv``, conditions (30), (31) along the run, peak |τ|."""
    import numpy as np

    from ...cases.metrics import torque_metrics
    from .control import stability_conditions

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


#: trajectory → (gains table, the paper's figure numbers: workspace, space, plane, e_q, e_η, τ, stability)
_DIFF_PAPER = {
    "circle": ("Table 2", (5, 6, 7, 8, 9, 10, 11), "diff paper, circle (33), Table 2 gains"),
    "lemniscate": ("Table 3", (12, 13, 14, 15, 16, 17, 18), "diff paper, lemniscate (34), Table 3 gains"),
    "lissajous": ("Table 4", (19, 20, 21, 22, 23, 24, 25), "diff paper, Lissajous (35)-(37), Table 4 gains"),
}


class DiffCase(Case):
    """One of the diff paper's runs (Pérez-Fuentevilla et al.): ``trajectory`` in
    circle, lemniscate, lissajous; law (14)-(18), Tables 2-4."""

    robot_name = "diff"
    default_tuned = ("kp", "k1", "k2", "k3", "k4", "k5")
    tune_horizon = (15.0, 10.0)
    stability_condition = "(30)"
    stability_text = " and the stability conditions: (30) throughout the run (margin > 0), (31) where defined"
    band_coordinates = DIFF_BAND
    extra_columns = ("c31_max_ratio", "c30_holds_fraction")
    #: The trajectories the paper runs.
    TRAJECTORIES: ClassVar[tuple[str, ...]] = tuple(_DIFF_PAPER)

    def __init__(self, trajectory: str) -> None:
        if trajectory not in _DIFF_PAPER:
            from ...exceptions import MmdynError

            raise MmdynError(f"no diff paper run {trajectory!r}: the trajectories are {', '.join(_DIFF_PAPER)}")
        self.trajectory = trajectory
        self.name = f"diff-{trajectory}"
        self.gains_table, self.figure_numbers, self.title = _DIFF_PAPER[trajectory]
        #: v_d and θ̇_d constant along the path (the circle): the ZOH band nearly vanishes.
        self.constant_speed = trajectory == "circle"
        self.groups = ("paper", "diff")

    def scenario(
        self,
        robot: MobileManipulator | None = None,
        *,
        quick: bool = False,
        gains: Any = None,
        t_final: float | None = None,
        t_conv: float | None = None,
        dt: float | None = None,
    ) -> Scenario:
        """The diff paper's :class:`~mmdyn.papers.diff.scenario.DiffScenario` of this trajectory (see
        :meth:`Case.scenario`)."""
        from .scenario import DiffScenario

        return DiffScenario(self.trajectory, robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def parameters(self) -> dict[str, Any]:
        """``kp``, ``k`` and their entries ``kp1`` … ``k5`` (:func:`diff_parameters`)."""
        return diff_parameters()

    def paper_vectors(self) -> dict[str, Any]:
        """This trajectory's table's ``{"kp": K_p (4), "k": k1..k5}`` (fresh arrays)."""
        from .control import DiffGains

        g = DiffGains.paper(self.trajectory)
        return {"kp": g.kp.copy(), "k": g.k.copy()}

    def make_gains(self, vectors: Mapping[str, Any]) -> Any:
        """The :class:`~mmdyn.papers.diff.DiffGains` of ``vectors["kp"]``, ``vectors["k"]``."""
        from .control import DiffGains

        return DiffGains(vectors["kp"], vectors["k"])

    def gain_columns(self) -> list[str]:
        """``kp1`` … ``kp4``, ``k1`` … ``k5``."""
        return [f"kp{i + 1}" for i in range(4)] + [f"k{i + 1}" for i in range(5)]

    def gain_array(self, gains: Any) -> Any:
        """[K_p, k1..k5] of ``gains`` as one vector of 9."""
        import numpy as np

        return np.concatenate([gains.kp, gains.k])

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The diff report's metrics (:func:`diff_metrics`)."""
        return diff_metrics(scn, result, errors)

    def row_metrics(self, scn: Any, result: SimulationResult) -> dict[str, Any]:
        """The sweep row of a run: the bands of e_x, e_y, e_θ, e_φ1, e_φ2, their max, the margin,
        and conditions (30)/(31) (``c31_max_ratio``, ``c30_holds_fraction``)."""
        m = self.metrics(scn, result)
        band = {**m["band_e"], **m["band_e_phi"]}
        out: dict[str, Any] = {f"band.{c}": band[c] for c in DIFF_BAND}
        out["band"] = float(max(band.values()))
        out["band_position_m"] = m["band_position_m"]
        out["band_angles_rad"] = float(max(band["e_theta"], band["e_phi1"], band["e_phi2"]))
        out["stability_margin"] = self.stability_margin(scn.gains, m)
        out["c31_max_ratio"] = m["c31_max_ratio"]
        out["c30_holds_fraction"] = m["c30_holds_fraction"]
        return out

    def stability_margin(self, gains: Any, metrics: Mapping[str, Any]) -> float:
        """min over the run of k_p1 + k_p2 - k2 |v_d| (1/s; (30) holds throughout iff > 0)."""
        return -metrics["c30_max"]

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """((x, y, θ, φ1, φ2), [e, e_φ])."""
        import numpy as np

        return ("x", "y", "theta", "phi1", "phi2"), np.hstack([errors["e"], errors["e_phi"]])

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """(the band per coordinate x, y, θ, φ1, φ2, max ‖e_Γ‖ after convergence)."""
        mm = metrics
        per = {
            "x": mm["band_e"]["e_x"],
            "y": mm["band_e"]["e_y"],
            "theta": mm["band_e"]["e_theta"],
            "phi1": mm["band_e_phi"]["e_phi1"],
            "phi2": mm["band_e_phi"]["e_phi2"],
        }
        return per, mm["max_norm_e_gamma_after"]

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """(‖(e_x, e_y)‖, ‖(e_θ, e_φ)‖) along a run."""
        import numpy as np

        e = errors
        return (
            np.linalg.norm(e["e"][:, :2], axis=1),
            np.linalg.norm(np.column_stack([e["e"][:, 2:], e["e_phi"]]), axis=1),
        )

    def run(self, ctx: Context) -> CaseOutcome:
        """This diff paper case: its runs, the paper's seven figures, the comparison figure, the
        replay, the claims."""
        import numpy as np

        from ...cases import figures as shared
        from ...cases.outcome import CaseOutcome, replay, run_continuous, run_paper_models, save_run
        from ...cases.runs import RunRecord, ee_positions, execute
        from ...simulation import simulate
        from . import figures
        from .control import stability_conditions

        case = self
        trajectory = case.trajectory
        robot = ctx.robot(case.robot_name)
        scn = case.scenario(robot, quick=ctx.quick)
        d = ctx.out / scn.name
        fig_no = case.figure_numbers
        outcome = CaseOutcome(
            scn.name, f"Diff paper: {trajectory} (law (14)-(18), gains {case.gains_table})", d, scn.settings, {}
        )
        paths = scn.desired_paths()

        def make(
            *, model: Any = None, plant: Any = None, desc: str | None = None, observers: Sequence[Any] = ()
        ) -> SimulationResult:
            return simulate(
                robot,
                scn.controller(model=model),
                t_final=scn.t_final,
                dt=scn.dt,
                q0=scn.q0,
                eta0=scn.eta0,
                plant=plant,
                observers=observers,
                progress=ctx.progress,
                desc=desc,
                info={"case": scn.name, "paths": paths, "q0": scn.q0},
            )

        runs = outcome.runs
        runs["nominal"] = execute(
            RunRecord("nominal", "true dynamics, exact model"),
            lambda: make(desc=ctx.desc(f"{scn.name}:nominal"), observers=ctx.observers()),
            tolerate=False,
        )
        runs["continuous"] = run_continuous(ctx, robot, scn, f"{scn.name}:continuous", sample_dt=0.01)
        run_paper_models(ctx, self.printed_model, scn, runs, make)
        errors = {}
        for key, r in runs.items():
            if r.ok:
                r.metrics = case.metrics(scn, r.result)
                errors[key] = scn.errors(r.result)
                save_run(r, d)
        nom = runs["nominal"].result
        err = errors["nominal"]
        ref = scn.reference(nom.t)
        F = outcome.figures
        tw = scn.times(400)
        rw = scn.reference(tw)
        F.append(
            (
                f"Diff paper, Fig. {fig_no[0]} — reachable workspace of the end effector",
                figures.workspace_map(
                    d / f"fig{fig_no[0]}_workspace.png",
                    rw.q[:, :2],
                    rw.q[:, 2],
                    scn.reference.psi(tw),
                    scn.reference.z(tw),
                    scn.arm,
                    ee_desired=scn.arm.end_effector(rw.q),
                    t=tw,
                    title=f"{trajectory}: reachable space of the end effector (diff paper, Fig. {fig_no[0]})",
                ),
            )
        )
        idx, ee = ee_positions(robot, nom.q)
        base = np.column_stack([nom.x[idx, 0], nom.x[idx, 1], np.zeros(len(idx))])
        F.append(
            (
                f"Diff paper, Fig. {fig_no[1]} — trajectory in space",
                figures.trajectory_space(
                    d / f"fig{fig_no[1]}_trajectory_space.png",
                    base,
                    paths["base_desired"],
                    ee,
                    paths["ee_desired"],
                    title=f"{trajectory}: trajectory in space (diff paper, Fig. {fig_no[1]})",
                ),
            )
        )
        F.append(
            (
                f"Diff paper, Fig. {fig_no[2]} — trajectory in the plane",
                figures.trajectory_plane(
                    d / f"fig{fig_no[2]}_trajectory_plane.png",
                    base,
                    paths["base_desired"],
                    ee,
                    paths["ee_desired"],
                    title=f"{trajectory}: trajectory in the plane (diff paper, Fig. {fig_no[2]})",
                ),
            )
        )
        eq = np.column_stack([err["e"], err["e_phi"]])
        tz = min(scn.t_conv / 2, scn.t_final / 2) if not ctx.quick else scn.t_final / 2
        F.append(
            (
                f"Diff paper, Fig. {fig_no[3]} — errors in q",
                shared.errors_with_zoom(
                    d / f"fig{fig_no[3]}_errors_q.png",
                    nom.t,
                    eq,
                    ["e_x (m)", "e_y (m)", "e_θ (rad)", "e_φ1 (rad)", "e_φ2 (rad)"],
                    ylabel="e_q = q_d - q (m, rad)",
                    t_zoom=tz,
                    title=f"{trajectory}: errors in q = [x, y, θ, φ1, φ2] (diff paper, Fig. {fig_no[3]})",
                ),
            )
        )
        F.append(
            (
                f"Diff paper, Fig. {fig_no[4]} — errors in η",
                shared.errors_with_zoom(
                    d / f"fig{fig_no[4]}_errors_eta.png",
                    nom.t,
                    err["e_eta"],
                    ["e_v (m/s)", "e_θ̇ (rad/s)", "e_φ̇1 (rad/s)", "e_φ̇2 (rad/s)"],
                    ylabel="e_η = η_d - η (m/s, rad/s)",
                    t_zoom=tz,
                    title=f"{trajectory}: errors in η = [v, θ̇, φ̇1, φ̇2] (diff paper, Fig. {fig_no[4]})",
                ),
            )
        )
        F.append(
            (
                f"Diff paper, Fig. {fig_no[5]} — control τ_red",
                shared.torques_plot(
                    d / f"fig{fig_no[5]}_torques.png",
                    nom.t,
                    nom.tau,
                    nom.actuator_names,
                    limits=robot.effort_limits,
                    title=f"{trajectory}: control τ_red = [τ_d, τ_i, τ_1, τ_2] (diff paper, Fig. {fig_no[5]})",
                ),
            )
        )
        sc = stability_conditions(scn.gains, ref.eta, err["e_gamma"], err["e_r"])
        F.append(
            (
                f"Diff paper, Fig. {fig_no[6]} — stability conditions (30), (31)",
                figures.diff_stability(
                    d / f"fig{fig_no[6]}_stability.png",
                    nom.t,
                    sc,
                    title=f"{trajectory}: stability conditions (30), (31) (diff paper, Fig. {fig_no[6]})",
                ),
            )
        )
        norms = {runs[k].label: (runs[k].result.t, *case.error_norms(errors[k])) for k in errors}
        F.append(
            (
                "Tracking errors, all runs compared",
                shared.error_norms(
                    d / "runs_compared.png",
                    norms,
                    title=f"{trajectory}: error norms, true vs paper's model, ZOH vs continuous (no paper figure)",
                ),
            )
        )
        replay(ctx, outcome, robot, nom, paths, title=self.title)
        outcome.claims = self.claims(scn, runs)
        return outcome

    def claims(self, scn: DiffScenario, runs: Mapping[str, RunRecord]) -> list[Claim]:
        """The diff paper's claims (convergence, (30), (31), τ_red; on the circle,
        :attr:`constant_speed`, its imperceptible bound) next to the runs' numbers."""
        from ...cases.outcome import Claim, g, run_text, verdict

        circle = self.constant_speed
        m = runs["nominal"].metrics
        mc = runs["continuous"].metrics

        def band(mm: Mapping[str, Any]) -> str:
            return (
                f"|e_x|,|e_y| ≤ {g(mm['band_position_m'])} m, |e_θ| ≤ {g(mm['band_e']['e_theta'])} rad, "
                f"|e_φ| ≤ {g(max(mm['band_e_phi'].values()))} rad, |e_η| ≤ {g(max(mm['band_e_eta'].values()))}"
            )

        def other(key: str, fn: Callable[[Mapping[str, Any]], str]) -> str:
            return run_text(runs, key, fn)

        def both(fn: Callable[[Mapping[str, Any]], str]) -> str:
            return (
                f"paper's model as plant+controller: {other('paper', fn)}; paper's controller on the true plant: "
                f"{other('paper_controller', fn)}"
            )

        claims = [
            Claim(
                "Errors stay bounded and converge (uniform ultimate boundedness), Figs. e_q, e_η",
                "bounded, effective convergence",
                f"from ‖e_Γ(0)‖ = {g(m['initial_norm_e_gamma'])}; after {g(scn.t_conv)} s: {band(m)} "
                f"(continuous control: |e_x|,|e_y| ≤ {g(mc['band_position_m'])} m)",
                both(band),
                "agrees"
                if m["max_norm_e_gamma_after"] < 1e-2 * m["initial_norm_e_gamma"]
                else ("partly" if m["max_norm_e_gamma_after"] < m["initial_norm_e_gamma"] else "differs"),
                "With an exact model the residual band is the zero-order hold's (compare the continuous-control run).",
            ),
            Claim(
                "Condition (30) k2‖v_d‖ - k_p2 - k_p1 < 0 holds throughout",
                "holds (Fig. a)",
                f"max = {g(m['c30_max'])} 1/s; holds {g(100 * m['c30_holds_fraction'], 3)} % of the run "
                f"(needs ‖v_d‖ < (k_p1 + k_p2)/k2 = {g(m['vd_limit_for_c30_m_s'])} m/s; "
                f"max ‖v_d‖ = {g(m['vd_max_m_s'])} m/s)",
                "same (it depends on the reference and gains only)",
                verdict(m["c30_holds_throughout"]),
                ""
                if m["c30_holds_throughout"]
                else "With Table 4's gains and (35)'s printed ω_x = 2, ω_y = 3 rad/s, ‖v_d‖ reaches 5 m/s, above the "
                "2.8 m/s that (30) allows: the condition fails on most of the path, and (31)'s bound is undefined "
                "there. Tracking still converges (the conditions are sufficient, not necessary).",
            ),
            Claim(
                "Bound (31) ‖e_Γ‖ ≤ 3k1‖η_1d‖/(k_p1 + k_p2 - k2‖v_d‖) holds",
                "holds (Fig. b)",
                f"holds wherever defined: {g(m['c31_holds_where_defined'])}; max ‖e_Γ‖/bound = {g(m['c31_max_ratio'])} "
                f"(after {g(scn.t_conv)} s: {g(m['c31_max_ratio_after'])}); caption's variant (‖e_r‖ vs 3k1‖η_d‖/…): "
                f"{g(m['c31_caption_holds_where_defined'])}, max ratio {g(m['c31_caption_max_ratio'])}",
                both(lambda mm: f"holds: {g(mm['c31_holds_where_defined'])}, max ratio {g(mm['c31_max_ratio'])}"),
                verdict(m["c31_holds_where_defined"])
                if m["c30_holds_throughout"]
                else ("partly" if m["c31_holds_where_defined"] else "differs"),
                "The bound is loose (≈ {} at its smallest): the measured errors are orders of magnitude inside it. "
                "Note that (29) does not follow from (28) — it bounds the negative terms -k_p2 ė_θ² - k_p1 e_η1² "
                "from the wrong side — so (31) is a heuristic, checked here empirically.".format(g(m["bound31_min"])),
            ),
            Claim(
                "Control actions τ_red (no numeric claim)",
                "(figure only)",
                f"peak |τ| = {g(m['torque']['peak_abs_tau_max'])} N·m at t = {g(m['torque']['peak_abs_tau_time_s'])} s "
                f"(start-up from rest); after 1 s: {g(m['torque']['peak_abs_tau_after_1s_max'])} N·m",
                other("paper", lambda mm: f"peak |τ| = {g(mm['torque']['peak_abs_tau_max'])} N·m"),
                "n/a",
                "Per actuator (N·m): "
                + ", ".join(f"{n} {g(v)}" for n, v in zip(m["torque"]["actuators"], m["torque"]["peak_abs_tau"])),
            ),
        ]
        if circle:  # the circle: constant v_d, θ̇_d
            claims.insert(
                1,
                Claim(
                    "Circle: the error bound becomes imperceptible (conclusions)",
                    "imperceptible",
                    f"|e_x|,|e_y| ≤ {g(m['band_position_m'])} m after {g(scn.t_conv)} s",
                    "–",
                    verdict(m["band_position_m"] < 1e-3),
                    "v_d and θ̇_d are constant on the circle, so the ZOH "
                    "disturbance nearly vanishes and the errors decay exponentially.",
                ),
            )
        return claims

    def printed_model(self, robot: MobileManipulator) -> Any:
        """The diff appendix's printed model of ``robot`` (:class:`~mmdyn.papers.diff.PaperDiffModel`)."""
        from .model import PaperDiffModel

        return PaperDiffModel(robot)
