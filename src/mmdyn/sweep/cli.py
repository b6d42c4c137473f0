"""``mmdyn sweep`` and ``mmdyn tune`` (registered by :func:`add_parsers`).

``mmdyn sweep CASE [--grid NAME=a,b,c …] [--random NAME=LO:HI … --samples N --seed S]
[--perturb 0.1 --perturb-samples N] [--t-final T] [--out DIR] [--resume]
[--workers N | --scheduler URL | --in-process]`` — see :mod:`mmdyn.sweep`.

``mmdyn tune CASE [--limit 3.0] [--params kp,kd] [--bounds NAME=LO:HI …] …`` — see
:mod:`mmdyn.sweep.tune`.

Heavy imports (Dask, scipy, matplotlib) happen inside the command functions.  SIGTERM is
turned into the same clean stop as Ctrl-C while a command runs (finished rows kept,
workers shut down).
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
from collections.abc import Iterator
from types import FrameType

__all__ = ["add_parsers", "cmd_sweep", "cmd_tune"]

from ..cases.registry import names as _case_names

#: The cases a sweep or a tuning runs (the papers' runs of :mod:`mmdyn.cases`), for the help texts.
_CASES = ", ".join(_case_names(paper=True))


def _where(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("where the runs execute (default: an embedded Dask LocalCluster on all cores)")
    m = g.add_mutually_exclusive_group()
    m.add_argument(
        "--workers", type=int, metavar="N", help="worker processes of the embedded LocalCluster (1 thread each)"
    )
    m.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on an existing Dask cluster: tcp://HOST:PORT, tls://HOST:PORT or HOST:PORT, e.g. "
        "tcp://10.0.0.5:8786 (the embedded cluster listens on 127.0.0.1 only)",
    )
    m.add_argument("--in-process", action="store_true", help="run here, one after the other, without Dask (debugging)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar / messages on stderr")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG figures")
    p.add_argument(
        "--force",
        action="store_true",
        help="write into an --out folder that holds files mmdyn did not write there (same names replaced)",
    )


def _horizon(p: argparse.ArgumentParser, default: str = "the scenario's: omni 150, diff 20") -> None:
    p.add_argument("--quick", action="store_true", help="the scenario's short run (omni 6 s, diff 1 s)")
    p.add_argument("--t-final", type=float, metavar="T", help=f"run length in s (default: {default})")
    p.add_argument(
        "--band-after",
        type=float,
        metavar="S",
        help="measure the error band on [S, T] (default: the scenario's t_conv)",
    )


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` and ``tune`` commands to the CLI's sub-parsers."""
    p = subparsers.add_parser(
        "sweep", help="run a case over a grid / random sample of gains and ±x %% parameter perturbations (Dask)",
        description="Run CASE (" + _CASES + ") over a grid or random sample of gains and/or perturbed masses and "
        "inertias; each run gives the tracking-error band, peak |u|, stability margin, diverged or not. Writes "
        "DIR/results.csv (one row per finished run, appended as they finish), DIR/sweep.json, DIR/summary.md and "
        "PNG figures. An interrupted sweep continues with --resume.",
        epilog="examples:\n  mmdyn sweep omni --grid kp=1,2,4 --grid kd=2,3,5 --t-final 40\n"
        "  mmdyn sweep omni --perturb 0.1 --perturb-samples 50 --t-final 60     # ±10 %% robustness table\n"
        "  mmdyn sweep diff-circle --random kp=10:200:log --random k1=10:200:log --samples 64 --seed 1\n"
        "  mmdyn sweep omni --list-params",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    p.add_argument("case", metavar="CASE", help=_CASES)
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=a,b,c",
        help="grid values of a gain (also NAME=LO:HI:N or NAME=LO:HI:N:log); repeat for a product",
    )
    p.add_argument(
        "--random",
        action="append",
        default=[],
        metavar="NAME=LO:HI",
        help="draw a gain uniformly in [LO, HI] (NAME=LO:HI:log: log-uniform); with --samples",
    )
    p.add_argument("--samples", type=int, default=0, metavar="N", help="number of random draws")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the draws (default 0)")
    p.add_argument(
        "--perturb",
        type=float,
        default=0.0,
        metavar="P",
        help="relative error of every body's mass and inertia, e.g. 0.1 for ±10 %%",
    )
    p.add_argument(
        "--perturb-samples", type=int, default=None, metavar="N", help="perturbed samples per gain point (default 20)"
    )
    p.add_argument(
        "--perturb-dist",
        choices=["uniform", "corners"],
        default="uniform",
        help="factor per body uniform in [1-P, 1+P] (default) or 1±P with random signs",
    )
    p.add_argument(
        "--perturb-target",
        choices=["model", "plant"],
        default="model",
        help="perturb the controller's model (default, as `mmdyn reproduce robustness-*`) or the plant",
    )
    p.add_argument(
        "--perturb-seed", type=int, default=None, metavar="S", help="seed of the perturbations (default: --seed)"
    )
    _horizon(p)
    p.add_argument("--saturate", action="store_true", help="clip the torques at the robot's effort limits")
    p.add_argument("--noise", action="store_true", help="the robustness case's measurement noise (seeded)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: sweeps/CASE)")
    p.add_argument(
        "--resume", action="store_true", help="continue the sweep in DIR (same options): run only what is missing"
    )
    p.add_argument("--retry-failed", action="store_true", help="with --resume: run the failed points again")
    p.add_argument(
        "--list-params", action="store_true", help="list CASE's gain names, units and paper values, and exit"
    )
    p.add_argument(
        "--max-runs",
        type=int,
        default=None,
        metavar="N",
        help="refuse a sweep of more than N runs (default 100000), checked before anything is allocated",
    )
    _where(p)
    p.set_defaults(func=cmd_sweep)

    t = subparsers.add_parser(
        "tune",
        help="find gains minimising the error band with peak |u| within a limit (differential evolution on Dask)",
        description="Tune CASE's gains: minimise the tracking-error band after convergence subject to peak |u| <= "
        "--limit on every actuator (default: omni the paper's 3 N·m, diff the robot's effort limits), with scipy's "
        "differential evolution evaluating each generation in parallel. Reports the best gains against the paper's "
        "(Table I, Tables 2-4) in DIR/tune.md, DIR/result.json and DIR/tune.png; every evaluation is a row of "
        "DIR/evaluations.csv, and --resume continues an interrupted tuning. Only gains within --bounds can be the "
        "result; when none there is feasible the outcome is 'infeasible' (exit status 1) with the closest candidate "
        "and why.",
        epilog="examples:\n  mmdyn tune omni                      # k_p, k_d for 3 N·m, ~2 min on 2 cores\n"
        "  mmdyn tune omni --params kp_base,kd_base,kp_arm,kd_arm --limit 3\n"
        "  mmdyn tune diff-lemniscate --no-require-stability",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    t.add_argument("case", metavar="CASE", help=_CASES)
    t.add_argument(
        "--limit", metavar="N·m", help="peak |u| limit: one value for all actuators or one per actuator (a,b,…)"
    )
    t.add_argument("--params", metavar="A,B,…", help="gains to tune (default omni: kp,kd; diff: kp,k1,k2,k3,k4,k5)")
    t.add_argument(
        "--bounds",
        action="append",
        default=[],
        metavar="NAME=LO:HI",
        help="search range of a gain (default: the paper's value ÷ 10 … × 10)",
    )
    t.add_argument(
        "--objective",
        default="band",
        choices=["band", "band_position_m", "band_angles_rad"],
        help="which band to minimise (default: band, the max over all coordinates)",
    )
    t.add_argument(
        "--require-stability",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="require the papers' stability conditions (diff: (30) throughout, (31) where defined; default: yes)",
    )
    _horizon(t, default="omni 40, diff 15")
    t.add_argument("--seed", type=int, default=0, metavar="S", help="optimiser seed (default 0)")
    t.add_argument("--popsize", type=int, default=8, metavar="M", help="population = M × number of gains (default 8)")
    t.add_argument(
        "--maxiter", type=int, default=12, metavar="G", help="at most G generations after the first (default 12)"
    )
    t.add_argument(
        "--tol", type=float, default=0.01, help="differential evolution's convergence tolerance (default 0.01)"
    )
    t.add_argument(
        "--no-verify", action="store_true", help="do not re-run paper and tuned gains over the scenario's full run"
    )
    t.add_argument("--out", metavar="DIR", help="output folder (default: tuning/CASE)")
    t.add_argument("--resume", action="store_true", help="continue the tuning in DIR (same options)")
    _where(t)
    t.set_defaults(func=cmd_tune)


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM → KeyboardInterrupt while a command runs (clean shutdown, rows kept)."""

    def handler(signum: int, frame: FrameType | None) -> None:
        raise KeyboardInterrupt

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _list_params(case: str) -> int:
    from ..cases.gains import check_case, paper_values, parameters

    check_case(case)
    params = parameters(case)
    pv = paper_values(case, params)
    print(
        f"gain parameters of {case} (the others keep the paper's values; general names first, specific ones override):"
    )
    for n, p in params.items():
        v = "–" if pv[n] is None else f"{pv[n]:g}"
        print(f"  {n:<10} {p.unit:<9} paper {v:<7} {p.description}")
    return 0


def _command(argv_name: str) -> str:
    return "mmdyn " + " ".join([argv_name] + sys.argv[2:]) if len(sys.argv) > 1 else f"mmdyn {argv_name}"


def _check_early(args: argparse.Namespace, default_out: str) -> None:
    """What can be checked before any work: the scheduler's address and the --out path."""
    from .. import io
    from .execute import scheduler_address

    if args.scheduler is not None:
        args.scheduler = scheduler_address(args.scheduler)
    io.check_output_dir(args.out or default_out)


def cmd_sweep(args: argparse.Namespace) -> int:
    """``mmdyn sweep CASE …``: run the sweep (or list CASE's gains with ``--list-params``) and print its summary."""
    from ..exceptions import SweepError
    from .space import MAX_RUNS, SweepSpec, check_run_count, grid_size, parse_grid, parse_random, run_count

    if args.list_params:
        return _list_params(args.case)
    _check_early(args, f"sweeps/{args.case}")
    perturb_samples = args.perturb_samples if args.perturb_samples is not None else (20 if args.perturb else 0)
    max_runs = MAX_RUNS if args.max_runs is None else args.max_runs
    if max_runs < 1:
        raise SweepError(f"--max-runs {max_runs}: must be ≥ 1")
    # the size from the specs alone, before any grid is made
    check_run_count(
        run_count([grid_size(g) for g in args.grid], args.samples if args.random else 0, perturb_samples), max_runs
    )
    grid, random = {}, {}
    for g in args.grid:
        name, vals = parse_grid(g, max_runs)
        if name in grid:
            raise SweepError(f"--grid {name} given twice: give all its values in one --grid {name}=a,b,c")
        grid[name] = vals
    for r in args.random:
        name, rng = parse_random(r)
        if name in random:
            raise SweepError(f"--random {name} given twice")
        random[name] = rng
    if args.retry_failed and not args.resume:
        raise SweepError("--retry-failed goes with --resume")
    spec = SweepSpec(
        args.case, grid=grid, random=random, samples=args.samples, seed=args.seed, perturb=args.perturb,
        perturb_samples=perturb_samples, perturb_seed=args.perturb_seed, perturb_dist=args.perturb_dist,
        perturb_target=args.perturb_target, quick=args.quick, t_final=args.t_final, band_after=args.band_after,
        saturate=args.saturate, noise=args.noise, max_runs=max_runs,
    )  # fmt: skip
    from .summary import fmt
    from .sweep import run_sweep

    out = args.out or f"sweeps/{args.case}"
    with _sigterm_as_interrupt():
        res = run_sweep(spec, out, resume=args.resume, retry_failed=args.retry_failed, workers=args.workers,
                        scheduler=args.scheduler, in_process=args.in_process, progress=not args.no_progress,
                        plots=not args.no_plots, command=_command("sweep"), force=args.force)  # fmt: skip
    c = res.counts
    print(f"mmdyn sweep: {spec.describe()}")
    print(
        f"  {res.n_points} point{'s' if res.n_points != 1 else ''}: {res.n_run} run now, {res.n_skipped} already done"
        + (f", {res.dropped} torn/unreadable rows dropped" if res.dropped else "")
        + f"; {c['ok']} ok, {c['diverged']} diverged, {c['failed']} failed ("
        + (f"{res.wall_s:.1f} s on {res.executor})" if res.n_run else "nothing to run)")
    )
    best = res.summary.get("best_within_limits")
    if best:
        print("  best within the effort limits: " + ", ".join(f"{k} = {fmt(v)}" for k, v in best.items()))
    rob = res.summary.get("robustness", [])
    for entry in rob[:8]:
        gains = ", ".join(f"{k} = {fmt(v)}" for k, v in entry["gains"].items()) or "paper's gains"
        print(
            f"  {gains} over {entry['samples']} perturbed samples ({entry['diverged']} diverged, "
            f"{entry['failed']} failed):"
        )
        for m in ("band", "peak_tau_cmd"):
            s = entry["metrics"].get(m)
            if s:
                print(
                    f"    {m}: nominal {fmt(s['nominal'])}, perturbed mean {fmt(s['mean'])}, 95 % {fmt(s['p95'])}, "
                    f"worst {fmt(s['worst'])} ({fmt(s['worst_over_nominal'])} × nominal)"
                )
    if len(rob) > 8:
        print(f"  … {len(rob) - 8} more gain points in summary.md")
    print(
        f"  table {res.table}; summary {res.out / 'summary.md'}"
        + (f"; figures {', '.join(p.name for p in res.files)}" if res.files else "")
    )
    return 0


def cmd_tune(args: argparse.Namespace) -> int:
    """``mmdyn tune CASE …``: tune the gains and print them against the paper's (exit status 1: infeasible)."""
    from ..exceptions import SweepError
    from .space import parse_random
    from .summary import fmt
    from .tune import tune

    _check_early(args, f"tuning/{args.case}")
    limit = None
    if args.limit is not None:
        try:
            limit = [float(x) for x in args.limit.split(",")]
        except ValueError:
            raise SweepError(f"--limit {args.limit!r}: N·m, one number or one per actuator (a,b,…)") from None
    params = [s.strip() for s in args.params.split(",") if s.strip()] if args.params else None
    bounds = {}
    for b in args.bounds:
        name, rng = parse_random(b, "--bounds")
        bounds[name] = (rng.lo, rng.hi)
    out = args.out or f"tuning/{args.case}"
    with _sigterm_as_interrupt():
        res = tune(args.case, out, params=params, bounds=bounds, limit=limit, objective=args.objective,
                   require_stability=args.require_stability, t_final=args.t_final, band_after=args.band_after,
                   quick=args.quick, seed=args.seed, popsize=args.popsize, maxiter=args.maxiter, tol=args.tol,
                   verify=not args.no_verify, resume=args.resume, workers=args.workers, scheduler=args.scheduler,
                   in_process=args.in_process, progress=not args.no_progress, plots=not args.no_plots,
                   command=_command("tune"), force=args.force)  # fmt: skip
    print(
        f"mmdyn tune {res.case}: {res.n_evaluations} evaluations ({res.n_new} run now), {res.generations} "
        f"generations, {res.wall_s:.0f} s on {res.executor}"
    )
    rows = [("paper", res.paper), ("tuned", res.best)]
    if res.verification:
        rows += [
            (f"paper, {res.verification['t_final']:g} s", res.verification["paper"]),
            (f"tuned, {res.verification['t_final']:g} s", res.verification["best"]),
        ]
    if res.outcome == "infeasible":
        rows = [("paper", res.paper), ("closest (infeasible)", res.closest)]
    for label, r in rows:
        if r is None:
            print(f"  {label:<16} none within the limit")
            continue
        gains = ", ".join(f"{k} = {fmt(r[k])}" for k in res.params)
        print(
            f"  {label:<16} {gains}: {res.objective} {fmt(r.get(res.objective))}, peak |u| "
            f"{fmt(r.get('peak_tau_cmd'))} N·m, margin {fmt(r.get('stability_margin'))} 1/s ({r['status']})"
        )
    print(f"  report {res.out / 'tune.md'}")
    if res.outcome == "infeasible":
        print(
            f"mmdyn tune {res.case}: infeasible: no evaluated gains within --bounds meet the limit"
            + (" and the stability conditions" if res.require_stability else "")
            + f"; closest: {res.why}; widen "
            f"--bounds, raise --limit or add generations (exit status 1)",
            file=sys.stderr,
        )
        return 1
    return 0
