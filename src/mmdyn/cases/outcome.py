"""The reproduction cases: each runs its simulations, writes data, figures and a replay,
and states the papers' claims next to the measured numbers.

Cases (``mmdyn reproduce CASE``): ``omni``, ``diff-circle``, ``diff-lemniscate``,
``diff-lissajous`` (the papers' runs), ``robustness-omni``, ``robustness-diff`` (beyond
the papers).  Every paper case runs:

* ``nominal`` — true dynamics (Pinocchio) as the plant and as the controller's model,
  RK4 with the control held over each step (ZOH): the papers' setting;
* ``continuous`` — the adaptive cross-check (solve_ivp, control evaluated continuously);
* ``paper`` — the paper's printed model (``mmdyn.papers``) as the plant *and* the
  controller's model: what the paper's own equations give;
* ``paper_controller`` — the controller built on the paper's model, on the true plant;
* omni only, full runs: ``half_step`` — the nominal run with dt = 2.5 ms for 40 s, to
  measure how the error band scales with the step.

Files go to ``DIR/<case>/``: ``<run>.npz`` + ``<run>.json`` (atomic), the figures (PNG),
``replay.html`` (if :mod:`mmdyn.viz` is available).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, SupportsFloat

import numpy as np

from ..cases import registry
from ..cases.base import Case, DiffCase, OmniCase, RobustnessCase
from ..cases.metrics import torque_metrics
from ..cases.perturb import NOISE, PERTURBATION, VARIANTS, noise, perturbed_params
from ..control import stability_conditions
from ..simulation import simulate, simulate_continuous
from . import figures
from .runs import Context, RunRecord, ee_positions, execute, relative_path
from .titles import CASE_TITLES

if TYPE_CHECKING:
    from ..cases.scenarios import DiffScenario, OmniScenario, Scenario
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult

__all__ = ["Claim", "CaseOutcome", "CASES", "CASE_TITLES", "run_case"]


@dataclass
class Claim:
    """One row of the report's claims table: the paper's ``claim`` and value (``paper``), the
    ``measured`` number, what the paper's own model gives (``paper_model``), the ``verdict``
    (agrees, partly, differs, n/a) and ``why``."""

    claim: str
    paper: str
    measured: str
    paper_model: str
    verdict: str
    why: str = ""


@dataclass
class CaseOutcome:
    """What a case produced: its ``runs`` (:class:`~.runs.RunRecord` by key), settings, figures
    (caption, path), claims, notes, tables (caption, header, rows) and ``extra`` data, all under
    ``directory``."""

    name: str
    title: str
    directory: Path
    settings: dict
    runs: dict[str, RunRecord]
    figures: list[tuple[str, Path]] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    tables: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def summary(self, root: Path | None = None) -> dict:
        """The outcome as JSON-ready data; file paths relative to ``root`` (the result folder)."""
        extra = {k: relative_path(v, root) if k == "replay" else v for k, v in self.extra.items()}
        return {
            "name": self.name, "title": self.title, "settings": self.settings,
            "runs": {k: r.summary(root) for k, r in self.runs.items()},
            "claims": [c.__dict__ for c in self.claims], "notes": self.notes, "extra": extra,
            "figures": {cap: relative_path(p, root) for cap, p in self.figures},
        }  # fmt: skip


def g(x: SupportsFloat | None, p: int = 2) -> str:
    """A number for the report (None → "–")."""
    if x is None:
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    x = float(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e4:
        return f"{x:.{max(p, 1) + (0 if abs(x) >= 1 else 1)}g}"
    return f"{x:.{p}g}"


# ------------------------------------------------------------------------------ helpers
def _save_run(rec: RunRecord, directory: Path) -> None:
    if rec.ok:
        rec.files.append(rec.result.save(directory / f"{rec.key}.npz", metrics=rec.metrics))


def _replay(
    ctx: Context,
    outcome: CaseOutcome,
    robot: MobileManipulator,
    result: SimulationResult,
    paths: Mapping[str, np.ndarray],
) -> None:
    try:
        from ..viz import save_replay
    except ImportError as exc:
        outcome.notes.append(f"no replay.html: mmdyn.viz is not available ({exc})")
        return
    try:
        p = save_replay(
            robot,
            result.t,
            result.q,
            outcome.directory / "replay.html",
            paths=paths,
            fps=30,
            title=f"{outcome.name}: {CASE_TITLES.get(outcome.name, outcome.title)}",
        )
        outcome.extra["replay"] = str(p)
    except ImportError as exc:
        outcome.notes.append(f"no replay.html: {exc}")


def _run_continuous(
    ctx: Context, robot: MobileManipulator, scn: Scenario, label: str, *, sample_dt: float
) -> RunRecord:
    """The ``continuous`` run: the adaptive cross-check (solve_ivp, control evaluated
    continuously), sampled every ``sample_dt`` s."""
    rec = RunRecord(
        "continuous",
        "adaptive cross-check, continuous control",
        integrator="solve_ivp DOP853, rtol 1e-10, continuous control",
    )
    return execute(
        rec,
        lambda: simulate_continuous(
            robot,
            scn.controller(),
            t_final=scn.t_final,
            q0=scn.q0,
            eta0=scn.eta0,
            t_eval=np.arange(0.0, scn.t_final + 1e-9, sample_dt),
            progress=ctx.progress,
            desc=ctx.desc(label),
        ),
        tolerate=False,
    )


def _run_paper_models(
    ctx: Context, scn: Scenario, runs: dict[str, RunRecord], make: Callable[..., SimulationResult]
) -> Any:
    """The ``paper`` and ``paper_controller`` runs (skipped, with the reason, without mmdyn.papers)."""
    pm, why = ctx.paper_model(scn.robot)
    for key, label, plant_label, model_label in (
        (
            "paper",
            "paper's printed model as plant and controller model",
            "paper's printed model",
            "paper's printed model",
        ),
        (
            "paper_controller",
            "controller on the paper's model, true plant",
            "true dynamics (Pinocchio)",
            "paper's printed model",
        ),
    ):
        rec = RunRecord(key, label, plant=plant_label, model=model_label)
        if pm is None:
            rec.skipped = why
        else:
            plant = pm if key == "paper" else None
            execute(
                rec,
                lambda plant=plant, key=key: make(model=pm, plant=plant, desc=ctx.desc(f"{scn.name}:{key}")),
                tolerate=True,
            )
        runs[key] = rec
    return pm


def _run_text(runs: Mapping[str, RunRecord], key: str, fn: Callable[[Mapping[str, Any]], str]) -> str:
    """``fn(metrics)`` of run ``key``, its failure status, or "–" if it was not run."""
    r = runs.get(key)
    if r is None:
        return "–"
    if not r.ok:
        return r.status()
    return fn(r.metrics)


def _verdict(ok: bool | None, partly: bool = False) -> str:
    if ok is None:
        return "n/a"
    return "agrees" if ok else ("partly" if partly else "differs")


# ------------------------------------------------------------------------------ omni
def run_omni(ctx: Context, case: OmniCase | None = None) -> CaseOutcome:
    """The omni paper case: its runs, Figs. 3-5, the Lyapunov and comparison figures, the replay, the claims."""
    case = registry.get("omni") if case is None else case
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
    runs["continuous"] = _run_continuous(ctx, robot, scn, "omni:continuous", sample_dt=0.05)
    _run_paper_models(ctx, scn, runs, make)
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
            _save_run(r, d)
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
            figures.end_effector_paths(
                d / "fig5_end_effector.png", ee, paths["ee_desired"], base=base, base_desired=paths["base_desired"]
            ),
        )
    )
    from ..cases.stability import lyapunov_values, omni_lyapunov

    _, P, _ = omni_lyapunov(scn.gains)
    outcome.extra["lyapunov_P_eigenvalues"] = np.linalg.eigvalsh(P).tolist()
    lv = {runs[k].label: (runs[k].result.t, lyapunov_values(P, errors[k]["z"])) for k in errors if k != "half_step"}
    F.append(("V(z(t)) along the runs (Lyapunov (36)-(38))", figures.lyapunov_plot(d / "lyapunov.png", lv)))
    norms = {runs[k].label: (runs[k].result.t, *case.error_norms(errors[k])) for k in errors}
    F.append(
        (
            "Tracking errors, all runs compared",
            figures.error_norms(
                d / "runs_compared.png",
                norms,
                title="omni: error norms, true vs paper's model, ZOH vs continuous (no paper figure)",
            ),
        )
    )
    _replay(ctx, outcome, robot, nom, paths)
    outcome.claims = omni_claims(scn, runs, outcome, ee, nom, idx)
    return outcome


def omni_claims(
    scn: OmniScenario,
    runs: Mapping[str, RunRecord],
    outcome: CaseOutcome,
    ee: np.ndarray,
    nom: SimulationResult,
    idx: np.ndarray,
) -> list[Claim]:
    """The omni paper's claims (Figs. 3-5, (34)-(38)) next to the runs' numbers; ``ee``: the nominal
    run's end-effector positions at its rows ``idx``."""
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
        return _run_text(runs, key, fn)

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
            f"peak |u| = {g(m['torque']['peak_abs_tau_max'])} N·m (at t = {g(m['torque']['peak_abs_tau_time_s'])} s); "
            f"after 1 s: {g(m['torque']['peak_abs_tau_after_1s_max'])} N·m",
            paper_text("paper", lambda mm: f"peak |u| = {g(mm['torque']['peak_abs_tau_max'])} N·m"),
            _verdict(m["u_within_3Nm"]),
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
                lambda mm: f"deviation from (34): {g(mm['deviation_from_linear_34'])}, V floor {g(mm['V_max_after'])}",
            ),
            _verdict(mc["deviation_from_linear_34"] < 1e-5),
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


# ------------------------------------------------------------------------------ diff
def run_diff(ctx: Context, case: DiffCase | str) -> CaseOutcome:
    """A diff paper case (a :class:`DiffCase` or its trajectory's name): its runs, the paper's seven
    figures, the comparison figure, the replay, the claims."""
    case = registry.get(f"diff-{case}") if isinstance(case, str) else case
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
    runs["continuous"] = _run_continuous(ctx, robot, scn, f"{scn.name}:continuous", sample_dt=0.01)
    _run_paper_models(ctx, scn, runs, make)
    errors = {}
    for key, r in runs.items():
        if r.ok:
            r.metrics = case.metrics(scn, r.result)
            errors[key] = scn.errors(r.result)
            _save_run(r, d)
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
            figures.errors_with_zoom(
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
            figures.errors_with_zoom(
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
            figures.torques_plot(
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
            figures.error_norms(
                d / "runs_compared.png",
                norms,
                title=f"{trajectory}: error norms, true vs paper's model, ZOH vs continuous (no paper figure)",
            ),
        )
    )
    _replay(ctx, outcome, robot, nom, paths)
    outcome.claims = diff_claims(scn, runs, circle=case.constant_speed)
    return outcome


def diff_claims(scn: DiffScenario, runs: Mapping[str, RunRecord], *, circle: bool = False) -> list[Claim]:
    """The diff paper's claims (convergence, (30), (31), τ_red; with ``circle`` the circle's
    imperceptible bound) next to the runs' numbers."""
    m = runs["nominal"].metrics
    mc = runs["continuous"].metrics

    def band(mm: Mapping[str, Any]) -> str:
        return (
            f"|e_x|,|e_y| ≤ {g(mm['band_position_m'])} m, |e_θ| ≤ {g(mm['band_e']['e_theta'])} rad, "
            f"|e_φ| ≤ {g(max(mm['band_e_phi'].values()))} rad, |e_η| ≤ {g(max(mm['band_e_eta'].values()))}"
        )

    def other(key: str, fn: Callable[[Mapping[str, Any]], str]) -> str:
        return _run_text(runs, key, fn)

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
            _verdict(m["c30_holds_throughout"]),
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
            _verdict(m["c31_holds_where_defined"])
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
                _verdict(m["band_position_m"] < 1e-3),
                "v_d and θ̇_d are constant on the circle, so the ZOH "
                "disturbance nearly vanishes and the errors decay exponentially.",
            ),
        )
    return claims


# ------------------------------------------------------------------------------ robustness
def run_robustness(ctx: Context, case: RobustnessCase) -> CaseOutcome:
    """A robustness case: the base scenario under each of :data:`~mmdyn.cases.perturb.VARIANTS`, its
    table, figures and replay."""
    import mmdyn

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
            _save_run(rec, d)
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
    outcome.extra["interpretation"] = _robustness_text(case, bands, scn)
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
        lim = case.paper_torque_limit
        fn = figures.omni_controls if lim is not None else figures.torques_plot
        kw = {"limit": lim} if lim is not None else {"limits": robot.effort_limits}
        outcome.figures.append(
            (
                "Torques with everything on (saturated)",
                fn(
                    d / "torques_all.png",
                    r.t,
                    r.tau,
                    r.actuator_names,
                    title=f"{robot_name}: applied torques, model error + saturation + noise (no paper figure)",
                    **kw,
                ),
            )
        )
        _replay(ctx, outcome, robot, r, paths)
    outcome.extra["factors"] = factors
    return outcome


def _robustness_text(
    case: RobustnessCase, bands: Mapping[str, tuple[float, float, str, float]], scn: Scenario
) -> list[str]:
    """Sentences saying how each variant degrades the exact-model bands (from the numbers)."""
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
    if isinstance(case.base, OmniCase) and bands.get("model", (0, 0))[1] > 0.5:
        out.append(
            "With Table I's low gains (k_p = 1.58 1/s², ω_n = 1.26 rad/s) the computed torque relies on "
            "its model: a 10 % error in the light arm links' gravity and inertia is an acceleration error "
            "of several rad/s² on joints with D̄_ii ~ 1e-4–1e-2 kg·m², and k_p turns it into a steady "
            f"error of the order of a radian (worst: {bands['model'][2]}). The base, heavy and well modelled, "
            "stays within a "
            "few cm. Higher arm gains or an integral term would be needed on a real robot."
        )
    return out


#: What runs a case of each kind (the case classes of :mod:`mmdyn.cases`).
RUNNERS: dict[type[Case], Callable[[Context, Any], CaseOutcome]] = {
    OmniCase: run_omni,
    DiffCase: run_diff,
    RobustnessCase: run_robustness,
}


def runner(case: Case) -> Callable[[Context], CaseOutcome]:
    """``ctx → outcome`` for ``case`` (its class's entry of :data:`RUNNERS`)."""
    for kind in type(case).__mro__:
        if kind in RUNNERS:
            return functools.partial(RUNNERS[kind], case=case)
    from ..exceptions import MmdynError

    raise MmdynError(f"no reproduction runner for {case!r}: add its class to mmdyn.reproduce.cases.RUNNERS")


#: name → runner (``ctx → outcome``), every case of :func:`mmdyn.cases.names`.
CASES: dict[str, Callable[[Context], CaseOutcome]] = {n: runner(registry.get(n)) for n in registry.names()}


def run_case(ctx: Context, name: str) -> CaseOutcome:
    """Run case ``name`` (:data:`CASES`) in ``ctx``; unknown → UnknownCaseError."""
    from ..exceptions import UnknownCaseError

    if name not in CASES:
        raise UnknownCaseError(name, CASES)
    return CASES[name](ctx)
