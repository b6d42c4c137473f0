"""The robustness study: a case re-run with a ±10 % model error, torque saturation and
measurement noise (:mod:`mmdyn.cases.perturb`), one class, :class:`RobustnessCase`, that
wraps any case with a scenario and metrics (the papers register one per paper).

numpy is imported inside the methods only, so that listing the cases stays light.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from .base import Case

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .outcome import CaseOutcome
    from .runs import Context
    from .scenarios import Scenario

__all__ = ["RobustnessCase"]


class RobustnessCase(Case):
    """A case re-run with a ±10 % model, saturation and measurement noise
    (:mod:`mmdyn.cases.perturb`): ``base`` is the case (a paper's), ``t_final`` its run length
    (None: the base scenario's)."""

    paper = False

    def __init__(self, base: Case, title: str, *, t_final: float | None = None) -> None:
        self.base = base
        self.name = f"robustness-{base.robot_name}"
        self.title = title
        self.robot_name = base.robot_name  # type: ignore[misc]
        self.paper_torque_limit = base.paper_torque_limit  # type: ignore[misc]
        self.t_final = t_final
        self.groups = ("robustness",)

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
        """The base case's scenario, ``t_final`` defaulting to this case's (not with ``quick``)."""
        if t_final is None and self.t_final is not None and not quick:
            t_final = self.t_final
        return self.base.scenario(robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The base case's metrics of the run."""
        return self.base.metrics(scn, result, errors)

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """The base case's per-coordinate band."""
        return self.base.per_coordinate_band(metrics)

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """The base case's error norms."""
        return self.base.error_norms(errors)

    def run(self, ctx: Context) -> CaseOutcome:
        """The base scenario under each of :data:`~mmdyn.cases.perturb.VARIANTS`, its table,
        figures and replay."""
        import mmdyn

        from ..simulation import simulate
        from . import figures
        from .metrics import torque_metrics
        from .outcome import CaseOutcome, g, replay, save_run
        from .perturb import NOISE, PERTURBATION, VARIANTS, noise, perturbed_params
        from .runs import RunRecord, execute

        case = self

        robot_name = case.robot_name
        robot = ctx.robot(robot_name)
        scn = case.scenario(robot, quick=ctx.quick)
        metric = case.metrics
        name = case.name
        d = ctx.out / name
        overrides, factors = perturbed_params(robot)
        model = mmdyn.load(robot_name, params=overrides)
        paths = scn.desired_paths()
        settings = dict(scn.settings, t_final_s=scn.t_final, base_case=scn.name,
                        model_error={"magnitude": PERTURBATION, "factors": factors},
                        saturation_N_m=dict(zip(robot.actuator_names, robot.effort_limits.tolist())),
                        noise=NOISE)  # fmt: skip
        outcome = CaseOutcome(
            name, f"Robustness ({robot_name}): model error ±{PERTURBATION:.0%}, saturation, noise", d, settings, {}
        )
        errors = {}
        for key, label, m_err, sat, noisy in VARIANTS:
            rec = RunRecord(
                key,
                label,
                model="±10 % masses/inertias" if m_err else "exact (the plant)",
                integrator="RK4 + ZOH" + (", saturated" if sat else "") + (", noisy measurements" if noisy else ""),
            )

            def fn(m_err: bool = m_err, sat: bool = sat, noisy: bool = noisy, key: str = key) -> SimulationResult:
                ctl = scn.controller(model=model if m_err else None, limits=robot.effort_limits if sat else None)
                return simulate(
                    robot,
                    ctl,
                    t_final=scn.t_final,
                    dt=scn.dt,
                    q0=scn.q0,
                    eta0=scn.eta0,
                    noise=noise() if noisy else None,
                    progress=ctx.progress,
                    desc=ctx.desc(f"{name}:{key}"),
                    info={"case": name, "variant": key},
                )

            execute(rec, fn, tolerate=True)
            if rec.ok:
                rec.metrics = metric(scn, rec.result)
                rec.metrics["torque"] = torque_metrics(rec.result, limits=robot.effort_limits)
                errors[key] = scn.errors(rec.result)
                save_run(rec, d)
            outcome.runs[key] = rec
        # table
        head = [
            "variant",
            "position band (m)",
            "angle band (rad)",
            "worst coordinate",
            "max ‖e‖ after",
            "peak |τ| applied (N·m)",
            "steps with |τ_cmd| > limit",
            "status",
        ]
        rows = []
        bands = {}
        for key, rec in outcome.runs.items():
            if not rec.ok:
                rows.append([rec.label, "–", "–", "–", "–", "–", "–", rec.status()])
                continue
            mm = rec.metrics
            per, mx = case.per_coordinate_band(mm)
            ang = max(v for k, v in per.items() if k not in ("x", "y"))
            worst = max((k for k in per if k not in ("x", "y")), key=per.get)
            bands[key] = (mm["band_position_m"], ang, worst, mm["torque"]["saturated_fraction"])
            frac = mm["torque"]["saturated_fraction"]
            rows.append(
                [
                    rec.label,
                    g(mm["band_position_m"]),
                    g(ang),
                    worst,
                    g(mx),
                    g(mm["torque"]["peak_abs_tau_max"]),
                    "none" if frac == 0 else f"{100 * frac:.3g} %",
                    "ok",
                ]
            )
        outcome.tables.append((f"after {g(scn.t_conv)} s of {g(scn.t_final)} s ({scn.name} scenario)", head, rows))
        outcome.extra["interpretation"] = self.interpretation(bands)
        norms = {outcome.runs[k].label: (outcome.runs[k].result.t, *case.error_norms(e)) for k, e in errors.items()}
        outcome.figures.append(
            (
                "Error norms per variant",
                figures.error_norms(
                    d / "errors_by_variant.png",
                    norms,
                    title=f"{robot_name}: how the errors degrade (robustness study; no paper figure)",
                ),
            )
        )
        worst = outcome.runs["all"]
        if worst.ok:
            r = worst.result
            # the paper's printed limit (omni, 3 N·m) with its Fig. 4, else the robot's effort limits
            outcome.figures.append(
                (
                    "Torques with everything on (saturated)",
                    case.base.torque_figure(
                        d / "torques_all.png",
                        r.t,
                        r.tau,
                        r.actuator_names,
                        limits=robot.effort_limits,
                        title=f"{robot_name}: applied torques, model error + saturation + noise (no paper figure)",
                    ),
                )
            )
            replay(ctx, outcome, robot, r, paths, title=self.title)
        outcome.extra["factors"] = factors
        return outcome

    def interpretation(self, bands: Mapping[str, tuple[float, float, str, float]]) -> list[str]:
        """Sentences saying how each variant degrades the exact-model bands (from the numbers),
        then the base case's own (:meth:`~mmdyn.cases.Case.robustness_notes`)."""
        from .outcome import g

        if "exact" not in bands:
            return []
        p0, a0, _, _ = bands["exact"]
        out = []
        for key, what in (
            ("model", "±10 % model error"),
            ("saturation", "saturation"),
            ("noise", "measurement noise"),
            ("all", "all three together"),
        ):
            if key not in bands:
                continue
            p, a, worst, sat = bands[key]
            txt = f"{what}: position band ×{g(p / p0)} ({g(p)} m), angle band ×{g(a / a0)} ({g(a)} rad, worst: {worst})"
            if key in ("saturation", "all"):
                txt += "; the limits never bind" if sat == 0 else f"; the limits bind on {100 * sat:.3g} % of the steps"
            out.append(txt)
        out += self.base.robustness_notes(bands)
        return out
