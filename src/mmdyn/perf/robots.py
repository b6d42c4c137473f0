"""The cost of one simulation step per robot: the papers' robots and the ones nobody here
modelled (TIAGo, TIAGo Dual, TIAGo Pro, a skid-steer URDF), on the path mmdyn takes for each.

One RK4 + zero-order-hold step (``FastZOHStep`` where the robot's reduction has a compiled
form, else the plain ``ZOHStep`` on the numpy path — rolling casters, for one, have no
compiled form), from a seeded random state with zero torque, timed over ``steps`` steps per
repetition; the median of ``repeat`` repetitions.  And one closed-loop step: the kind's
law (:mod:`mmdyn.control.generic`: holonomic computed torque or leader-follower, as
``mmdyn track``) on a circle with small arm sinusoids, through :func:`mmdyn.simulate` —
the compiled closed loop where it applies (the law compiled, a compiled reduction whose P₀
has full row rank), else the general Python loop (``loop`` says which; robots with rolling
casters have no compiled reduction).  ``mmdyn bench`` prints the table; nothing asserts a
time.
"""

from __future__ import annotations

import statistics
import time
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..control import Controller
    from ..control.generic import holonomic_reference, leader_follower_reference
    from ..robot import MobileManipulator

__all__ = ["ROBOTS", "bench_robot_steps", "format_robot_steps"]

_AS_BUILTIN = {"joint_damping": False, "joint_friction": False}
#: name → (how to load it: built-in name, or (erd package, file in it) / test file, load options)
ROBOTS: dict[str, tuple[object, dict]] = {
    "diff": ("diff", {}),
    "omni": ("omni", {}),
    "tiago": ("tiago", {"actuators": "all"}),  # every moving joint driven (its hand: 15 motors for 48 joints)
    # the path forms as the built-ins load: the joints' <dynamics> friction off (the numbers they had)
    "tiago_dual": (("tiago_description", "robots/tiago_dual.urdf"), {"actuators": "all", **_AS_BUILTIN}),
    "tiago_pro": (("tiago_pro_description", "robots/tiago_pro.urdf"), {"base": "mecanum", **_AS_BUILTIN}),
    "skid_arm": ("tests/data/skid_arm.urdf", {"base": "skid"}),
}


def _load(name: str) -> MobileManipulator | None:
    from .. import load
    from ..description import MmdynWarning

    where, options = ROBOTS[name]
    if isinstance(where, tuple):
        from example_robot_data.robots_loader import getModelPath

        where = Path(getModelPath(where[0])).resolve() / where[0] / where[1]
    elif str(where).endswith(".urdf"):  # a source checkout's tests/data: from the current folder or the checkout
        found = [p for p in (Path.cwd() / str(where), Path(__file__).resolve().parents[3] / str(where)) if p.is_file()]
        if not found:
            return None
        where = found[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MmdynWarning)
        return load(str(where), **options)


def _kind_law(robot: MobileManipulator) -> tuple[Controller, holonomic_reference | leader_follower_reference]:
    """The kind's law on a circle plus small arm sinusoids (the ``mmdyn track`` set-up, for timing)."""
    from ..control.generic import (
        ArmLeaderFollower,
        HolonomicComputedTorque,
        holonomic_reference,
        leader_follower_reference,
    )
    from ..trajectories import Harmonic
    from ..trajectories.planar import circle

    xi0 = robot.coordinates(robot.neutral(), check=False)
    arm = [Harmonic.sin(0.05, 0.6 + 0.07 * j, offset=float(c)) for j, c in enumerate(xi0[3:])]
    path = circle((0.0, 0.0), 1.0, 0.5)
    if robot.base_type.holonomic:
        ref = holonomic_reference(path, arm, eta_frame=getattr(robot.base_map, "frame", "world"))
        return HolonomicComputedTorque(robot, ref, kp=25.0, kd=10.0), ref
    ref = leader_follower_reference(path, arm)
    return ArmLeaderFollower(robot, ref, arm_kp=100.0, arm_kd=20.0), ref


def _closed_loop_cost(
    robot: MobileManipulator, dt: float, steps: int, repeat: int, closed_loop: bool | None = None
) -> tuple[str, float, int]:
    """(loop taken, µs per closed-loop step, steps timed) for the kind's law on ``robot``
    (``closed_loop=False``: the general loop, as :func:`~mmdyn.simulation.simulate`)."""
    from ..simulation import simulate

    law, ref = _kind_law(robot)
    s0 = ref(0.0)
    q0 = robot.configuration(*s0.q[:3], s0.q[3:])
    kw = dict(dt=dt, q0=q0, eta0=s0.eta)
    kw = dict(kw, closed_loop=closed_loop)
    first = simulate(robot, law, t_final=2 * dt, **kw)  # warm-up (compiles the kernels on first use)
    loop = first.meta.get("loop", "python")
    # a run's set-up amortised over 5× the steps; the general loop on the numpy step (casters) is ~100× slower
    n = 5 * steps if loop == "compiled" else steps if robot.dynamics.fast is not None else max(5, steps // 20)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(robot, law, t_final=n * dt, **kw)
        times.append((time.perf_counter() - t0) / n)
    return loop, statistics.median(times) * 1e6, n


def bench_robot_steps(
    robots: Sequence[str] = tuple(ROBOTS), *, dt: float = 1e-3, steps: int = 200, repeat: int = 5, seed: int = 11
) -> list[dict]:
    """µs per simulation step for each robot (see the module docstring); a robot that cannot
    be loaded here (no example-robot-data, an installed package without ``tests/``) is left out."""
    from ..fast import step_for as fast_step_for
    from ..optional import available
    from ..simulation import StateRate, ZOHStep

    rows = []
    for name in robots:
        if isinstance(ROBOTS[name][0], tuple) or name == "tiago":
            if not available("example_robot_data"):
                continue
        robot = _load(name)
        if robot is None:
            continue
        rate = StateRate(robot)
        step = fast_step_for(robot, None, dt)
        compiled = step is not None
        if step is None:
            step = ZOHStep(rate, dt)
        rng = np.random.default_rng(seed)
        q, eta = robot.random_state(rng, velocity_scale=0.1)
        s0 = np.concatenate([rate.coords.from_q(q), eta])
        tau = np.zeros(robot.nu)
        step(s0.copy(), tau)  # warm-up (compiles the kernels on first use)
        n = steps if compiled else max(5, steps // 20)  # the numpy path is ~100× slower per step
        times = []
        for _ in range(repeat):
            s = s0.copy()
            t0 = time.perf_counter()
            for _ in range(n):
                s = step(s, tau)
            times.append((time.perf_counter() - t0) / n)
        loop, loop_us, loop_n = _closed_loop_cost(robot, dt, steps, repeat)
        rows.append(
            {
                "robot": name,
                "nv": robot.nv,
                "n_eta": robot.n_eta,
                "path": "compiled" if compiled else "numpy",
                "us_per_step": statistics.median(times) * 1e6,
                "dt": dt,
                "steps": n,
                "repeat": repeat,
                "loop": loop,
                "loop_us_per_step": loop_us,
                "loop_steps": loop_n,
            }
        )
    return rows


def format_robot_steps(rows: list[dict]) -> str:
    """A plain-text table of :func:`bench_robot_steps`' rows."""
    lines = [
        f"{'robot':<12}{'nv':>5}{'nη':>5}  {'path':<9}{'µs/step':>10}{'× real time at dt':>20}"
        f"   {'closed loop':<12}{'µs/step':>10}"
    ]
    for r in rows:
        factor = r["dt"] / (r["us_per_step"] * 1e-6)
        lines.append(
            f"{r['robot']:<12}{r['nv']:>5}{r['n_eta']:>5}  {r['path']:<9}{r['us_per_step']:>10.1f}"
            f"{factor:>14.1f} at {r['dt'] * 1e3:g} ms   {r.get('loop', '-'):<12}"
            f"{r.get('loop_us_per_step', float('nan')):>10.1f}"
        )
    lines.append(
        "one RK4 + ZOH step from a seeded random state, zero torque; closed loop: one step of a run of "
        "the kind's law (compiled: the compiled closed loop; python: the general loop); median of "
        f"{rows[0]['repeat'] if rows else 0} repetitions (wall; numpy-path robots over fewer steps)"
    )
    return "\n".join(lines)
