r"""MPC cases: receding-horizon Box-FDDP (:mod:`mmdyn.ocp`) on the papers' tasks, beside
computed torque, through mmdyn's own simulator (``mmdyn mpc [CASE…]``).

Cases (the registry's ``kind="mpc"`` cases, :mod:`mmdyn.cases.mpc`: each an
:class:`~mmdyn.cases.mpc.MPCCase` that owns its settings and the runs beside MPC):

* ``mpc-omni`` — the omni paper's task (references (39)-(44), χ(0) of the paper), every
  actuator boxed to |u| ≤ 3 N·m, 25 s simulated, band after 20 s; beside the same run with
  computed torque, tuned gains (k_p = 4.017, k_d = 1.715: ``mmdyn tune omni``) and Table I's
  gains, both saturated at 3 N·m, over the same 25 s through the same simulator loop;
* ``mpc-diff-circle``, ``mpc-diff-lemniscate`` — the diff paper's paths (start offset as in
  ``mmdyn reproduce``), the box at the robot's effort limits, 10 s, band after 5 s; beside
  the paper's law (Tables 2/3) at the same 5 ms step.

Every run: RK4 with the torque held over each 5 ms step (zero-order hold), the plant the
robot's Pinocchio dynamics.  ``quick=True``: 2 s (omni, band after 1.5 s) and 1 s (diff,
after 0.75 s), a shorter horizon — for CI; the numbers are then not the comparison's.

A new MPC case is one :class:`~mmdyn.cases.mpc.MPCCase` instance registered
(:func:`mmdyn.cases.register`): its class says its plan, comparisons, verdict and figures
(:meth:`~mmdyn.cases.mpc.MPCCase.figures`); this application runs it and writes the report.

Files: ``DIR/<case>/<run>.npz`` + ``.json``, figures (errors, torques with the limit,
solve time per step, MPC vs CT errors), ``replay.html``; ``DIR/mpc.md`` and ``DIR/mpc.json``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ...cases.mpc import MPCCase, MPCPlan, mpc_case
from ...cases.registry import names as case_names

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ...cases import Case
    from ...cases.scenarios import Scenario
    from ...control import Controller
    from ...ocp import MPCController
    from ...simulation import SimulationResult

__all__ = ["run_mpc", "run_mpc_case", "case_settings"]

DT = 0.005


def case_settings(name: str, quick: bool = False) -> MPCPlan:
    """(MPCSettings, t_final, band_after, why) of MPC case ``name`` (its :meth:`~mmdyn.cases.mpc.MPCCase.plan`)."""
    return mpc_case(name).plan(quick)


@dataclass
class _Run:
    key: str
    label: str
    result: object
    wall_s: float
    band: dict
    peak_u: float
    peak_u_after: float
    mpc: dict | None = None
    log: object = None
    files: list = field(default_factory=list)

    def row(self) -> dict:
        out = {
            "run": self.key,
            "label": self.label,
            "band": self.band,
            "peak_abs_u": self.peak_u,
            "peak_abs_u_after_band_start": self.peak_u_after,
            "wall_s": self.wall_s,
            "real_time_factor": float(self.result.t[-1] / self.wall_s),
        }
        if self.mpc is not None:
            out["mpc"] = self.mpc
        return out


def _bands(case: Case, scn: Scenario, res: SimulationResult, after: float) -> dict:
    late = res.t >= after
    names, e = case.band_errors(scn.errors(res))
    return dict(zip(names, np.abs(e[late]).max(axis=0).tolist()))


def _simulate(scn: Scenario, controller: Controller, t_final: float, progress: bool, desc: str
              ) -> tuple[SimulationResult, float]:  # fmt: skip
    from ...simulation import simulate

    t0 = time.perf_counter()
    res = simulate(
        scn.robot,
        controller,
        t_final=t_final,
        dt=DT,
        q0=scn.q0,
        eta0=scn.eta0,
        closed_loop=False,
        progress=progress,
        desc=desc,
    )
    return res, time.perf_counter() - t0


def run_mpc_case(
    name: str, out: Path, *, quick: bool = False, progress: bool = False, limit: float | None = None
) -> dict[str, Any]:
    """Run MPC case ``name`` (:func:`~mmdyn.cases.mpc.mpc_case`) into ``out/<name>/``; returns its summary dict."""
    from ...ocp import MPCController, check_box

    case = mpc_case(name)
    directory = Path(out) / name
    directory.mkdir(parents=True, exist_ok=True)
    scn = case.scenario(quick=quick)
    robot = scn.robot
    if limit is not None:
        box = np.full(robot.nu, float(limit))
    else:
        box = np.asarray(case.default_limits(robot.effort_limits), dtype=float)
    check_box(robot, scn.q0, box)  # an infeasible box fails here, before anything runs or is solved
    st, t_final, after, why = case.plan(quick)
    runs: list[_Run] = []

    def record(key: str, label: str, ctrl: Controller, mpc: MPCController | None = None) -> _Run:
        res, wall = _simulate(scn, ctrl, t_final, progress, f"{name}:{key}")
        late = res.t >= after
        run = _Run(
            key,
            label,
            res,
            wall,
            _bands(case, scn, res, after),
            float(np.abs(res.tau).max()),
            float(np.abs(res.tau[late]).max()),
            mpc.summary() if mpc is not None else None,
            mpc.log if mpc is not None else None,
        )
        run.files.append(res.save(directory / f"{key}.npz", metrics=run.row()))
        runs.append(run)
        return run

    mpc = MPCController(robot, scn.reference, dt=DT, limits=box, settings=st)
    record("mpc", "MPC (Box-FDDP, receding horizon)", mpc, mpc)
    for key, label, ctrl in case.comparisons(scn, box):
        record(key, label, ctrl)
    figs = _figures(case, scn, runs, directory, box, after)
    summary = {
        "name": name,
        "title": case.title,
        "t_final_s": t_final,
        "band_after_s": after,
        "dt_s": DT,
        "box_Nm": box.tolist(),
        "settings": st.as_dict(),
        "why": why,
        "runs": [r.row() for r in runs],
        "events": [e.__dict__ for e in mpc.events[:50]],
        "figures": figs,
    }
    try:
        from ...viz import save_replay

        p = save_replay(
            robot,
            runs[0].result.t,
            runs[0].result.q,
            directory / "replay.html",
            paths=scn.desired_paths(),
            fps=30,
            title=f"{name}: {case.title}",
        )
        summary["replay"] = str(Path(p).relative_to(Path(out)))
    except ImportError as exc:
        summary["replay"] = None
        summary["replay_note"] = f"no replay.html: {exc}"
    from ... import io

    io.write_json(directory / "summary.json", summary)
    return summary


# ---------------------------------------------------------------------------- figures
def solve_time_plot(
    path: str | Path,
    t: ArrayLike,
    solve_s: ArrayLike,
    iterations: Sequence[int],
    *,
    dt: float,
    title: str | None = None,
) -> Path:
    """Solve time per control step (ms) with the control period, and iterations per step."""
    from ...cases.figures import PANEL_PT, figure, legend, save, suptitle

    fig = figure(11, 5.5)
    ax = fig.subplots(2, 1, sharex=True)
    ms = 1e3 * np.asarray(solve_s)
    ax[0].plot(t, ms, lw=0.6, color="tab:blue", label="solve time per step")
    ax[0].axhline(1e3 * dt, color="k", ls="--", lw=0.8, label=f"control period {1e3 * dt:g} ms (real time)")
    med, period = float(np.median(ms)), 1e3 * dt
    on_top = " — on top of the control period" if abs(med - period) <= 0.005 * period else ""
    ax[0].axhline(med, color="tab:orange", lw=0.8, label=f"median {med:.1f} ms{on_top}")
    ax[0].set_ylabel("solve time (ms)")
    ax[0].set_yscale("log")
    ax[1].step(t, iterations, where="post", lw=0.6, color="tab:green", label="Box-FDDP iterations")
    ax[1].set_ylabel("iterations (count)")
    ax[1].set_ylim(0, max(iterations, default=1) + 0.5)
    ax[1].set_xlabel("time t (s)")
    for a, what in zip(ax, ("(a) wall-clock solve time per 5 ms control step", "(b) iterations per step")):
        a.grid(True, alpha=0.3)
        a.set_title(what, fontsize=PANEL_PT, loc="left")
        legend(a, outside=True)
    suptitle(fig, title)
    return save(fig, Path(path))


def _figures(case: MPCCase, scn: Scenario, runs: Sequence[_Run], directory: Path, box: np.ndarray, after: float
             ) -> dict:  # fmt: skip
    """The case's own figures (:meth:`~mmdyn.cases.mpc.MPCCase.figures`) and the solve-time figure."""
    out = case.figures(scn, runs, directory, box, after)
    log = runs[0].log
    p = solve_time_plot(
        directory / "solve_time.png",
        np.asarray(log.t),
        log.solve_time,
        log.iterations,
        dt=DT,
        title=f"MPC solve time per control step, {case.name}",
    )
    out["MPC solve time per step"] = p.name
    return out


# ---------------------------------------------------------------------------- report
def _fmt(x: float | None, p: int = 3) -> str:
    if x is None:
        return "–"
    x = float(x)
    return f"{x:.{p}g}" if x != 0 else "0"


def _report(summaries: Sequence[dict], command: str, runtime_s: float, quick: bool) -> str:
    lines = [
        "# MPC on the reduced dynamics vs computed torque",
        "",
        f"Command: `{command}` — {runtime_s:.0f} s in all."
        + (" **Quick run: short horizons, the numbers are not the comparison's.**" if quick else ""),
        "",
        "Every run: mmdyn's simulator (RK4, torque held over each 5 ms step — zero-order hold), the plant "
        "the robot's Pinocchio dynamics; MPC = crocoddyl Box-FDDP on `mmdyn.ocp.ReducedStepAction` (the "
        "same RK4 + ZOH step, analytic derivatives).  Band = max |error| after the stated time.  Solve "
        "time = wall clock of one MPC solve on the shared 2-core machine; real-time factor = simulated "
        "time / wall time of the whole run (≥ 1: faster than real time).  Not converged = control steps "
        "whose solve stopped on its budget before crocoddyl's stopping criterion (the torque applied "
        "then is the solver's last iterate — the previous solution shifted if no iteration was "
        "accepted; see `mmdyn/ocp/mpc.py`).",
        "",
    ]
    for s in summaries:
        lines += [
            f"## {s['name']}: {s['title']}",
            "",
            f"{s['t_final_s']:g} s simulated, band after {s['band_after_s']:g} s, box |u_i| ≤ "
            f"{', '.join(_fmt(b) for b in s['box_Nm'])} N·m.  MPC settings: horizon {s['settings']['horizon']} "
            f"nodes, node step {s['settings']['node_dt']:g} s, max {s['settings']['max_iter']} iterations, "
            f"th_stop {s['settings']['th_stop']:g} — {s['why']}.",
            "",
        ]
        coords = list(s["runs"][0]["band"])
        head = (
            ["run"]
            + [f"band {c}" for c in coords]
            + [
                "peak abs u (N·m)",
                "peak after band start",
                "solve median / p95 / max (ms)",
                "real-time factor",
                "not converged",
            ]
        )
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in s["runs"]:
            m = r.get("mpc")
            solve = (
                (
                    f"{1e3 * m['solve_time_median_s']:.1f} / {1e3 * m['solve_time_p95_s']:.1f} / "
                    f"{1e3 * m['solve_time_max_s']:.1f}"
                )
                if m
                else "–"
            )
            nc = (
                f"{m['not_converged']} of {m['steps']}"
                + (f" (+{m['solver_failure']} failures)" if m["solver_failure"] else "")
                if m
                else "–"
            )
            cells = (
                [r["label"]]
                + [_fmt(r["band"][c]) for c in coords]
                + [
                    _fmt(r["peak_abs_u"]),
                    _fmt(r["peak_abs_u_after_band_start"]),
                    solve,
                    _fmt(r["real_time_factor"]),
                    nc,
                ]
            )
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        lines += mpc_case(s["name"]).verdict(s)
        for cap, f in s["figures"].items():
            lines.append(f"![{cap}]({s['name']}/{f})")
        if s.get("replay"):
            lines.append(f"\nReplay: [{s['replay']}]({s['replay']})")
        lines.append("")
    return "\n".join(lines)


def run_mpc(
    cases: Sequence[str] | None = None,
    *,
    out: str | Path = "mpc",
    quick: bool = False,
    progress: bool = False,
    command: str | None = None,
    force: bool = False,
    limit: float | None = None,
) -> Path:
    """Run the MPC ``cases`` (default: every ``kind="mpc"`` case of the registry) into ``out/``;
    returns the report's path (``mpc.md``).  An unknown name → UnknownCaseError listing the MPC cases."""
    from ... import io
    from ...io import OutputFolder, check_output_dir

    names = list(cases) if cases else case_names(kind="mpc")
    for n in names:
        mpc_case(n)  # an unknown name fails here, listing the MPC cases, before anything runs
    check_output_dir(out)  # as given: a dangling link is refused, not resolved into a new folder
    out = Path(out).resolve()
    t0 = time.perf_counter()
    with OutputFolder(out, force=force):
        summaries = []
        for k, n in enumerate(names, 1):
            if progress:
                print(f"mmdyn mpc: case {k} of {len(names)}: {n} …", file=sys.stderr, flush=True)
            summaries.append(run_mpc_case(n, out, quick=quick, progress=progress, limit=limit))
        cmd = command or "mmdyn mpc " + " ".join(names)
        io.write_json(out / "mpc.json", {"command": cmd, "quick": quick, "cases": summaries})
        return io.write_text(out / "mpc.md", _report(summaries, cmd, time.perf_counter() - t0, quick))
