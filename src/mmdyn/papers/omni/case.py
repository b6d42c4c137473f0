r"""The omni paper's case (Villarreal-Cervantes et al.): what it is, how it runs, its claims
and its figures, in one class, :class:`OmniCase`.

* what it is: the scenario (:class:`~mmdyn.papers.omni.scenario.OmniScenario`: RK4 + ZOH,
  5 ms, 150 s), Table I's gains and their sweepable names (:func:`omni_parameters`), the
  metrics (:func:`omni_metrics`) and the stability margin of (34);
* how it runs (:meth:`OmniCase.run`): ``nominal``, ``continuous``, ``paper``,
  ``paper_controller`` and, in full runs, ``half_step``; Figs. 3-5, V(z(t)), the runs
  compared, the replay;
* its claims (:meth:`OmniCase.claims`): Figs. 3-5 and (34)-(38) next to the measured numbers.

numpy and the controllers are imported inside the functions only, so that listing the
cases (``mmdyn reproduce --help``) stays light.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...cases.base import Case, GainParameter

if TYPE_CHECKING:
    import numpy as np

    from ...cases.outcome import CaseOutcome, Claim
    from ...cases.runs import Context, RunRecord
    from ...cases.scenarios import Scenario
    from ...robot import MobileManipulator
    from ...simulation import SimulationResult
    from .control import OmniGains
    from .scenario import OmniScenario

__all__ = ["OmniCase", "OMNI_COORDS", "omni_parameters", "omni_metrics", "omni_stability_margin"]

#: The omni law's coordinates ξ, in gain-vector order.
OMNI_COORDS = ("x", "y", "theta", "q1", "q2", "q3")


@functools.lru_cache(maxsize=1)
def _omni_parameters() -> dict[str, GainParameter]:
    out: dict[str, GainParameter] = {}
    groups = {"base": (0, 1, 2), "arm": (3, 4, 5)}
    for vec, unit, what in (("kp", "1/s²", "proportional"), ("kd", "1/s", "derivative")):
        out[vec] = GainParameter(vec, vec, tuple(range(6)), unit, f"{what} gain of all six coordinates", 0)
        for g, idx in groups.items():
            coords = ", ".join(OMNI_COORDS[i] for i in idx)
            out[f"{vec}_{g}"] = GainParameter(f"{vec}_{g}", vec, idx, unit, f"{what} gain of {coords}", 1)
        for i, c in enumerate(OMNI_COORDS):
            out[f"{vec}_{c}"] = GainParameter(f"{vec}_{c}", vec, (i,), unit, f"{what} gain of {c}", 2)
    return out


def omni_parameters() -> dict[str, GainParameter]:
    """The omni law's gain names (``kp``, ``kp_base``, ``kp_x``, …; see the module docstring)."""
    return dict(_omni_parameters())


def omni_metrics(scn: OmniScenario, result: SimulationResult, errors: dict | None = None) -> dict:
    """Error band after ``scn.t_conv``, peak |u|, V(z(t)), deviation from the linear (34)."""
    import numpy as np

    from ...cases.metrics import torque_metrics
    from .stability import linear_closed_loop, lyapunov_values, omni_lyapunov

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


def omni_stability_margin(gains: OmniGains) -> float:
    """min over coordinates of the decay rate of ë + k_d ė + k_p e = 0 (1/s)."""
    import numpy as np

    kp, kd = np.asarray(gains.kp, dtype=float), np.asarray(gains.kd, dtype=float)
    disc = kd**2 - 4 * kp
    rate = np.where(disc < 0, kd / 2, (kd - np.sqrt(np.maximum(disc, 0.0))) / 2)
    return float(rate.min())


class OmniCase(Case):
    """The omni paper's run (Villarreal-Cervantes et al.): computed torque (33), Table I."""

    robot_name = "omni"
    default_tuned = ("kp", "kd")
    tune_horizon = (40.0, 20.0)
    stability_condition = "(34)"
    stability_text = " and a stable closed loop (34) (any k > 0)"
    band_coordinates = OMNI_COORDS
    paper_torque_limit = 3.0

    def __init__(self) -> None:
        self.name = "omni"
        self.title = "omni paper run: 5 ms, 150 s, χ(0) = [0, 0, 0, π/2, π, 0, 0…]"
        self.gains_table = "Table I"
        self.groups = ("paper",)
        self.figure_numbers = (3, 4, 5)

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
        """The omni paper's :class:`~mmdyn.papers.omni.scenario.OmniScenario` (see :meth:`Case.scenario`)."""
        from .scenario import OmniScenario

        return OmniScenario(robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def parameters(self) -> dict[str, Any]:
        """``kp``, ``kd`` and their per-coordinate entries (:func:`omni_parameters`)."""
        return omni_parameters()

    def paper_vectors(self) -> dict[str, Any]:
        """Table I's ``{"kp": k_p, "kd": k_d}`` (fresh arrays of 6)."""
        from .control import OmniGains

        g = OmniGains.paper()
        return {"kp": g.kp.copy(), "kd": g.kd.copy()}

    def make_gains(self, vectors: Mapping[str, Any]) -> Any:
        """The :class:`~mmdyn.papers.omni.OmniGains` of ``vectors["kp"]``, ``vectors["kd"]``."""
        from .control import OmniGains

        return OmniGains(vectors["kp"], vectors["kd"])

    def gain_columns(self) -> list[str]:
        """``kp_x`` … ``kp_q3``, ``kd_x`` … ``kd_q3``."""
        return [f"{v}_{c}" for v in ("kp", "kd") for c in OMNI_COORDS]

    def gain_array(self, gains: Any) -> Any:
        """[k_p, k_d] of ``gains`` as one vector of 12."""
        import numpy as np

        return np.concatenate([gains.kp, gains.kd])

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The omni report's metrics (:func:`omni_metrics`)."""
        return omni_metrics(scn, result, errors)

    def row_metrics(self, scn: Any, result: SimulationResult) -> dict[str, Any]:
        """The sweep row of a run: the band per coordinate ξ, its max, position/angle bands, the margin."""
        m = self.metrics(scn, result)
        band = m["band"]
        out = {"band_position_m": m["band_position_m"], "band_angles_rad": m["band_angles_rad"],
               **{f"band.{c}": band[c] for c in OMNI_COORDS},
               "stability_margin": self.stability_margin(scn.gains, m)}  # fmt: skip
        out["band"] = float(max(band.values()))
        return out

    def stability_margin(self, gains: Any, metrics: Mapping[str, Any] | None = None) -> float:
        """min over coordinates of the decay rate of ë + k_d ė + k_p e = 0 (1/s; the gains only)."""
        return omni_stability_margin(gains)

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """(ξ's coordinate names, e = ξ_d - ξ)."""
        return ("x", "y", "theta", "q1", "q2", "q3"), errors["e"]

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """(the band per coordinate ξ, its max)."""
        per = dict(metrics["band"])
        return per, max(per.values())

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """(‖(e_x, e_y)‖, ‖(e_θ, e_q)‖) along a run."""
        import numpy as np

        return np.linalg.norm(errors["e"][:, :2], axis=1), np.linalg.norm(errors["e"][:, 2:], axis=1)

    def run(self, ctx: Context) -> CaseOutcome:
        """The omni paper case: its runs, Figs. 3-5, the Lyapunov and comparison figures, the replay, the claims."""
        import numpy as np

        from ...cases import figures as shared
        from ...cases.outcome import CaseOutcome, replay, run_continuous, run_paper_models, save_run
        from ...cases.runs import RunRecord, ee_positions, execute
        from ...simulation import simulate
        from . import figures
        from .stability import lyapunov_values, omni_lyapunov

        case = self
        robot = ctx.robot(case.robot_name)
        scn = case.scenario(robot, quick=ctx.quick)
        d = ctx.out / scn.name
        outcome = CaseOutcome(
            scn.name, "Omni paper: computed torque (33) on the coupled omni mobile manipulator", d, scn.settings, {}
        )
        paths = scn.desired_paths()

        def make(
            *,
            model: Any = None,
            plant: Any = None,
            desc: str | None = None,
            dt: float | None = None,
            t_final: float | None = None,
            observers: Sequence[Any] = (),
        ) -> SimulationResult:
            return simulate(
                robot,
                scn.controller(model=model),
                t_final=t_final or scn.t_final,
                dt=dt or scn.dt,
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
            RunRecord("nominal", "true dynamics, exact model (the paper's setting)"),
            lambda: make(desc=ctx.desc("omni:nominal"), observers=ctx.observers()),
            tolerate=False,
        )
        runs["continuous"] = run_continuous(ctx, robot, scn, "omni:continuous", sample_dt=0.05)
        run_paper_models(ctx, self.printed_model, scn, runs, make)
        if not ctx.quick:
            rec = RunRecord("half_step", "nominal with dt = 2.5 ms, 40 s", integrator="RK4 + ZOH, dt = 2.5 ms")
            runs["half_step"] = execute(
                rec, lambda: make(dt=scn.dt / 2, t_final=40.0, desc=ctx.desc("omni:half_step")), tolerate=True
            )
        errors = {}
        for key, r in runs.items():
            if r.ok:
                # the half-step run's band is measured after 20 s, as the nominal's in full runs
                r.metrics = case.metrics(
                    case.scenario(robot, quick=ctx.quick, t_conv=20.0) if key == "half_step" else scn, r.result
                )
                errors[key] = scn.errors(r.result)
                save_run(r, d)
        nom = runs["nominal"].result
        # the nominal band over [20, 40] s, to compare with the half-step run
        if "half_step" in runs and runs["half_step"].ok:
            e = errors["nominal"]["e"]
            w = (nom.t >= 20.0) & (nom.t <= 40.0)
            b5 = np.abs(e[w]).max(axis=0)
            b25 = np.abs(errors["half_step"]["e"][runs["half_step"].result.t >= 20.0]).max(axis=0)
            outcome.extra["band_ratio_dt5_over_dt2.5"] = dict(
                zip(("x", "y", "theta", "q1", "q2", "q3"), (b5 / b25).tolist())
            )

        # figures
        F = outcome.figures
        e = errors["nominal"]["e"]
        F.append(
            (
                "Omni paper, Fig. 3 — position errors (exact model, RK4 + ZOH, 5 ms)",
                figures.omni_errors(d / "fig3_position_errors.png", nom.t, e, t_conv=scn.t_conv),
            )
        )
        F.append(
            (
                "Omni paper, Fig. 4 — control signals",
                figures.omni_controls(d / "fig4_controls.png", nom.t, nom.tau, nom.actuator_names, limit=3.0),
            )
        )
        idx, ee = ee_positions(robot, nom.q)
        base = np.column_stack([nom.x[idx, 0], nom.x[idx, 1], np.zeros(len(idx))])
        F.append(
            (
                "Omni paper, Fig. 5 — end-effector path",
                shared.end_effector_paths(
                    d / "fig5_end_effector.png", ee, paths["ee_desired"], base=base, base_desired=paths["base_desired"]
                ),
            )
        )
        _, P, _ = omni_lyapunov(scn.gains)
        outcome.extra["lyapunov_P_eigenvalues"] = np.linalg.eigvalsh(P).tolist()
        lv = {runs[k].label: (runs[k].result.t, lyapunov_values(P, errors[k]["z"])) for k in errors if k != "half_step"}
        F.append(("V(z(t)) along the runs (Lyapunov (36)-(38))", figures.lyapunov_plot(d / "lyapunov.png", lv)))
        norms = {runs[k].label: (runs[k].result.t, *case.error_norms(errors[k])) for k in errors}
        F.append(
            (
                "Tracking errors, all runs compared",
                shared.error_norms(
                    d / "runs_compared.png",
                    norms,
                    title="omni: error norms, true vs paper's model, ZOH vs continuous (no paper figure)",
                ),
            )
        )
        replay(ctx, outcome, robot, nom, paths, title=self.title)
        outcome.claims = self.claims(scn, runs, outcome, ee, nom, idx)
        return outcome

    def claims(
        self,
        scn: OmniScenario,
        runs: Mapping[str, RunRecord],
        outcome: CaseOutcome,
        ee: np.ndarray,
        nom: SimulationResult,
        idx: np.ndarray,
    ) -> list[Claim]:
        """The omni paper's claims (Figs. 3-5, (34)-(38)) next to the runs' numbers; ``ee``: the nominal
        run's end-effector positions at its rows ``idx``."""
        import numpy as np

        from ...cases.outcome import Claim, g, run_text, verdict

        m = runs["nominal"].metrics
        mc = runs["continuous"].metrics
        b = m["band"]

        def band_text(mm: Mapping[str, Any]) -> str:
            bb = mm["band"]
            return (
                f"x {g(bb['x'])} m, y {g(bb['y'])} m; φ {g(bb['theta'])}, q1 {g(bb['q1'])}, q2 {g(bb['q2'])}, "
                f"q3 {g(bb['q3'])} rad"
            )

        def paper_text(key: str, fn: Callable[[Mapping[str, Any]], str]) -> str:
            return run_text(runs, key, fn)

        pos_ok = m["band_position_m"] <= 3e-3
        all_ok = max(b.values()) <= 3e-3
        ratio = outcome.extra.get("band_ratio_dt5_over_dt2.5")
        ratio_txt = (
            f" Halving the step to 2.5 ms shrinks the band by a factor "
            f"{g(np.median(list(ratio.values())))} (median over coordinates): it is first order in dt."
            if ratio
            else ""
        )
        claims = [
            Claim(
                "Fig. 3: the position error converges into a band bounded by about 1e-3",
                "≈ 1e-3",
                f"after {g(scn.t_conv)} s: {band_text(m)} (RK4 + ZOH, 5 ms). Continuous control: "
                f"max {g(max(mc['band'].values()))}",
                paper_text(
                    "paper",
                    lambda mm: (
                        f"paper's model as plant and controller: {band_text(mm)}; paper's "
                        f"controller on the true plant: " + paper_text("paper_controller", band_text)
                    ),
                ),
                "agrees" if all_ok else ("partly" if pos_ok else "differs"),
                "With an exact model the computed torque makes the closed loop exactly linear (34), so in "
                "continuous time the error goes to zero (continuous-control run: ≈1e-9, the integrator's "
                "tolerance). The band comes from the digital implementation: the torque is computed at t_k and "
                "held for 5 ms while the state moves, a disturbance of order dt × d/dt(D̄a + h) that the "
                "closed loop filters into a band." + ratio_txt + " The light end link (q3: D̄₆₆ ≈ 1.5e-4 kg·m²) "
                "turns the same held-torque mismatch into the largest angle error; the paper's ~1e-3 matches the "
                "base coordinates.",
            ),
            Claim(
                "Fig. 4: the gains keep the control within 3 N·m",
                "|u| ≤ 3 N·m",
                f"peak |u| = {g(m['torque']['peak_abs_tau_max'])} N·m "
                f"(at t = {g(m['torque']['peak_abs_tau_time_s'])} s); "
                f"after 1 s: {g(m['torque']['peak_abs_tau_after_1s_max'])} N·m",
                paper_text("paper", lambda mm: f"peak |u| = {g(mm['torque']['peak_abs_tau_max'])} N·m"),
                verdict(m["u_within_3Nm"]),
                "Per actuator (N·m): "
                + ", ".join(f"{n} {g(v)}" for n, v in zip(m["torque"]["actuators"], m["torque"]["peak_abs_tau"])),
            ),
            Claim(
                "(34)-(38): the closed loop is the linear ż = Az and z → 0 (Lyapunov V = ½zᵀPz, AᵀP + PA = -Q)",
                "z → 0 asymptotically",
                f"continuous control: max |z(t) - e^(At) z(0)| = {g(mc['deviation_from_linear_34'])}; "
                f"V falls from {g(mc['V0'])} to {g(mc['V_max_after'])} (max after {g(scn.t_conv)} s). "
                f"RK4 + ZOH: V floors at {g(m['V_max_after'])} (the band)",
                paper_text(
                    "paper",
                    lambda mm: (
                        f"deviation from (34): {g(mm['deviation_from_linear_34'])}, V floor {g(mm['V_max_after'])}"
                    ),
                ),
                verdict(mc["deviation_from_linear_34"] < 1e-5),
                f"P from scipy's Lyapunov solver, eigenvalues in [{g(min(outcome.extra['lyapunov_P_eigenvalues']))}, "
                f"{g(max(outcome.extra['lyapunov_P_eigenvalues']))}]. Exactness of (34) needs the controller's "
                f"model to be the plant; the paper-model rows show what happens when it is not.",
            ),
        ]
        late = nom.t[idx] >= scn.t_conv
        if late.any():
            xi_d = scn.reference(nom.t[idx][late]).q
            ee_d = np.array([scn.robot.frame_placement(scn.robot.configuration(*c[:3], joints=c[3:]), "end_effector")
                             .translation for c in xi_d])  # fmt: skip
            dist = float(np.linalg.norm(ee[late] - ee_d, axis=1).max())
            claims.append(
                Claim(
                    "Fig. 5: the end effector follows the desired path",
                    "(figure only)",
                    f"max end-effector position error after {g(scn.t_conv)} s: {g(dist)} m",
                    "–",
                    "n/a",
                    "The paper shows the path, not an error; the figure is regenerated.",
                )
            )
        return claims

    def robustness_notes(self, bands: Mapping[str, tuple[float, float, str, float]]) -> list[str]:
        """The robustness study's sentence on Table I's low gains and a ±10 % model (when it matters)."""
        if bands.get("model", (0, 0))[1] <= 0.5:
            return []
        return [
            "With Table I's low gains (k_p = 1.58 1/s², ω_n = 1.26 rad/s) the computed torque relies on "
            "its model: a 10 % error in the light arm links' gravity and inertia is an acceleration error "
            "of several rad/s² on joints with D̄_ii ~ 1e-4–1e-2 kg·m², and k_p turns it into a steady "
            f"error of the order of a radian (worst: {bands['model'][2]}). The base, heavy and well modelled, "
            "stays within a "
            "few cm. Higher arm gains or an integral term would be needed on a real robot."
        ]

    def torque_figure(
        self, path: Path, t: Any, tau: Any, names: Sequence[str], *, limits: Any, title: str | None = None
    ) -> Path:
        """Torques as the omni paper's Fig. 4, with its printed ±3 N·m limit."""
        from .figures import omni_controls

        return omni_controls(path, t, tau, names, limit=self.paper_torque_limit, title=title)

    def printed_model(self, robot: MobileManipulator) -> Any:
        """The omni appendix's printed model of ``robot`` (:class:`~mmdyn.papers.omni.PaperOmniModel`),
        through its compiled twin: the same numbers, ~10× faster."""
        from .model import PaperOmniModel

        return PaperOmniModel(robot, compiled=True)
