"""``mmdyn excite ROBOT [--t-final S] [--out DIR]`` and ``mmdyn identify ROBOT LOG [--friction]
[--consistent] [--out DIR]`` (registered in :data:`mmdyn.cli.PLUGINS`; heavy imports inside
the commands)."""

from __future__ import annotations

import argparse

__all__ = ["add_parsers", "cmd_excite", "cmd_identify"]


def add_parsers(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``excite`` and ``identify`` commands to the CLI's sub-parsers."""
    from ..cli import add_robot_options

    p = subparsers.add_parser(
        "excite",
        help="an excitation trajectory for identification, and its simulated log",
        description="Draw periodic joint harmonics within the position and velocity limits plus base velocity "
        "harmonics, keep the candidate whose stacked base regressor has the smallest condition number, and "
        "write DIR/ with excitation.npz (t, joint positions/rates/accelerations, η, η̇: what the robot should "
        "follow), log.npz and log.csv (the run simulated on the URDF's model with the stated encoder "
        "resolution and torque noise: a log `mmdyn identify` reads), excitation.png, summary.json, report.md.",
    )
    add_robot_options(p)
    p.add_argument("--t-final", type=float, default=20.0, metavar="S", help="period and length (s; default 20)")
    p.add_argument("--dt", type=float, default=0.005, metavar="S", help="sampling period of the log (s; default 0.005)")
    p.add_argument("--seed", type=int, default=0, help="the candidates' and the noise's seed (default 0)")
    p.add_argument("--candidates", type=int, default=12, help="trajectories drawn (default 12)")
    p.add_argument("--torque-noise", type=float, default=0.05, metavar="NM", help="simulated torque noise (N·m; 0.05)")
    p.add_argument(
        "--encoder-counts", type=float, default=2**16, metavar="N", help="simulated encoder counts per rev (65536)"
    )
    p.add_argument("--out", default="excite", metavar="DIR", help="output folder (default: ./excite)")
    p.add_argument("--force", action="store_true", help="write into a folder holding files mmdyn did not write")
    p.set_defaults(func=cmd_excite)

    p = subparsers.add_parser(
        "identify",
        help="identify a robot's base inertial parameters from a log of encoders and torques",
        description="Read LOG (.npz or .csv, docs/identification.md), filter it (zero-phase, the same filter on "
        "positions and torques), estimate the base parameters by weighted least squares with standard "
        "deviations, optionally a physically consistent estimate (--consistent: an SDP with the URDF as a "
        "prior), validate on held-out data, and write DIR/ with report.md, summary.json, identified.urdf, "
        "torques.png (held-out measured vs predicted) and parameters.png (estimates with error bars).",
    )
    add_robot_options(p)
    p.add_argument("log", metavar="LOG", help="the log: .npz or .csv (docs/identification.md)")
    p.add_argument("--friction", action="store_true", help="identify viscous and Coulomb friction per actuated joint")
    p.add_argument("--consistent", action="store_true", help="physically consistent estimate (SDP; needs cvxpy)")
    p.add_argument("--prior-std", type=float, default=1.0, help="--consistent: the URDF prior's relative std (1)")
    p.add_argument("--validate", metavar="LOG2", help="a second log to validate on (default: hold out the log's end)")
    p.add_argument("--holdout", type=float, default=0.25, help="held-out fraction of LOG without --validate (0.25)")
    p.add_argument("--filter", choices=["savgol", "butter"], default="savgol", help="zero-phase filter (savgol)")
    p.add_argument("--window", type=float, default=0.05, metavar="S", help="Savitzky–Golay window (s; 0.05)")
    p.add_argument("--cutoff", type=float, default=15.0, metavar="HZ", help="Butterworth cut-off (Hz; 15)")
    p.add_argument("--out", default="identify", metavar="DIR", help="output folder (default: ./identify)")
    p.add_argument("--force", action="store_true", help="write into a folder holding files mmdyn did not write")
    p.set_defaults(func=cmd_identify)


def cmd_excite(args: argparse.Namespace) -> int:
    """``mmdyn excite``: write the excitation trajectory, its simulated log and a report."""
    import numpy as np

    from .. import io
    from ..cli import load_robot
    from .excitation import check_torques, excitation, simulate_log
    from .figures import excitation_figure
    from .log import write_log

    robot = load_robot(args)
    exc, cond = excitation(robot, t_final=args.t_final, seed=args.seed, candidates=args.candidates)
    log = simulate_log(
        robot,
        exc,
        dt=args.dt,
        encoder_counts=args.encoder_counts,
        torque_noise=args.torque_noise,
        rng=np.random.default_rng(args.seed),
    )
    over = check_torques(robot, log.tau)
    t = log.t
    states = [exc.joint_state(x) for x in t]
    base = [exc.eta(robot.n_eta, x) for x in t]
    folder = io.OutputFolder(args.out, force=args.force)
    with folder:
        io.write_npz(
            folder.path / "excitation.npz",
            t=t,
            joint_names=np.array(exc.joints),
            positions=np.array([s[0] for s in states]),
            rates=np.array([s[1] for s in states]),
            accelerations=np.array([s[2] for s in states]),
            eta_names=np.array(robot.eta_names),
            eta=np.array([b[0] for b in base]),
            eta_dot=np.array([b[1] for b in base]),
        )
        write_log(folder.path / "log.npz", log)
        write_log(folder.path / "log.csv", log)
        excitation_figure(folder.path / "excitation.png", t, np.array([s[0] for s in states]), exc.joints)
        summary = {
            "robot": robot.name,
            "t_final": args.t_final,
            "dt": args.dt,
            "seed": args.seed,
            "condition_number": cond,
            "torque_noise": args.torque_noise,
            "encoder_counts": args.encoder_counts,
            "peak_torque": dict(zip(robot.actuator_names, np.abs(log.tau).max(axis=0).tolist())),
            "over_effort_limits": over,
        }
        io.write_json(folder.path / "summary.json", summary)
        lines = [
            f"# Excitation for {robot.name}",
            "",
            f"- {args.t_final:g} s at {args.dt:g} s; condition number of the stacked base regressor: {cond:.3g}",
            f"- simulated log: the URDF's model, encoders {args.encoder_counts:g} counts/rev, torque noise "
            f"{args.torque_noise:g} N·m",
            "- peak torques: " + ", ".join(f"{k} {v:.3g}" for k, v in summary["peak_torque"].items()),
            "- over the effort limits: " + (", ".join(over) if over else "none"),
        ]
        io.write_text(folder.path / "report.md", "\n".join(lines) + "\n")
    print(
        f"mmdyn excite: {robot.name}: condition number {cond:.3g}; "
        f"{'over the limits: ' + ', '.join(over) if over else 'within the effort limits'}; written to {args.out}/"
    )
    return 0


def cmd_identify(args: argparse.Namespace) -> int:
    """``mmdyn identify``: identify from LOG, write the report, the figures and the identified URDF."""
    from .. import io
    from ..cli import load_robot
    from .figures import parameter_figure, torque_figure
    from .identify import identify
    from .log import read_log
    from .samples import Filter
    from .writeback import write_urdf

    robot = load_robot(args)
    log = read_log(args.log)
    val = read_log(args.validate) if args.validate else None
    filt = Filter(kind=args.filter, window=args.window, cutoff=args.cutoff)
    res = identify(
        robot,
        log,
        validate=val,
        holdout=args.holdout,
        friction=args.friction,
        consistent=args.consistent,
        prior_std=args.prior_std,
        filter=filt,
    )
    folder = io.OutputFolder(args.out, force=args.force)
    with folder:
        io.write_text(folder.path / "report.md", res.report())
        io.write_json(folder.path / "summary.json", res.summary())
        write_urdf(folder.path / "identified.urdf", robot, res.regressor.layout, res.pi)
        torque_figure(folder.path / "torques.png", res)
        parameter_figure(folder.path / "parameters.png", res)
    print(
        f"mmdyn identify: {robot.name}: {res.base.rank} base parameters; held-out torque rms {res.validation_rms:.3g} "
        f"(URDF {res.validation_rms_urdf:.3g}); least squares {'' if res.ls_realisable else 'not '}physically "
        f"realisable; written to {args.out}/"
    )
    return 0
