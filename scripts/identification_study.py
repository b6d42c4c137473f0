#!/usr/bin/env python3
"""Issue 26's done-when study: identification of the omni and diff robots on a perturbed plant.

    python scripts/identification_study.py [--seeds 50] [--robots diff omni] [--json out.json]

For each robot (:func:`mmdyn.identification.study.noise_study`): the plant's bodies scaled
±30 % (mass, first moment and inertia together; seeded, known), a 20 s excitation (the best
of 12 candidates by condition number) logged at 5 ms with 2¹⁶-count encoders, 0.05 N·m
Gaussian torque noise redrawn for each of ``--seeds`` seeds, a different held-out
excitation; prints per robot the 95 % interval coverage, the base parameters with relative
standard deviation ≤ 5 %, the held-out torque error over the noise floor, and the SDP's
(physically consistent) estimate on the first seeds.  ``docs/identification.md`` quotes
its numbers.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


def main() -> int:
    """Run the study and print (and optionally write) its numbers."""
    import numpy as np

    import mmdyn
    from mmdyn.identification.study import ZERO, noise_study

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--sdp-seeds", type=int, default=5)
    ap.add_argument("--robots", nargs="+", default=["diff", "omni"])
    ap.add_argument("--t-final", type=float, default=20.0)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--no-tracking", action="store_true", help="skip the computed-torque comparison (omni)")
    args = ap.parse_args()
    out = {}
    for name in args.robots:
        t0 = time.perf_counter()
        res = noise_study(mmdyn.load(name), seeds=args.seeds, sdp_seeds=args.sdp_seeds, t_final=args.t_final)
        s = res.summary()
        s["wall_s"] = time.perf_counter() - t0
        out[name] = s
        print(f"## {name}: {s['rank']} base parameters, condition number {s['condition_number']:.3g}")
        print(f"- 95 % coverage: mean {s['coverage_mean']:.3f}, lowest {s['coverage_min']:.2f} ({args.seeds} seeds)")
        nonzero = int(np.sum(np.abs(res.truth) > ZERO * np.abs(res.truth).max()))
        print(f"- rel. std <= 5 %: {len(s['rel_std_le_5pct'])} of {nonzero} nonzero")
        for n, r in s["rel_std"].items():
            print(f"    {r:8.4f}  {n}")
        print(
            f"- held-out torque error / floor: median {s['held_out_ratio_median']:.4f}, max "
            f"{s['held_out_ratio_max']:.4f} (URDF model: {s['held_out_ratio_urdf']:.3g})"
        )
        print(
            f"- consistent (SDP): median ratio {s['consistent_ratio_median']}, least squares unphysical in "
            f"{s['least_squares_unphysical']} seeds; {s['wall_s']:.0f} s"
        )
        if not args.no_tracking and name == "omni":  # holonomic: the omni paper's computed torque
            band = tracking(mmdyn.load(name))
            s["tracking_band"] = {k: v.tolist() for k, v in band.items()}
            for k, v in band.items():
                print(f"- tracking band after convergence, {k} model: base {v[:3].max():.3g}, arm {v[3:].max():.3g}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


def tracking(robot):  # noqa: ANN001, ANN201 - a script helper
    """The computed-torque bands on the study's perturbed plant, with the URDF's and the identified model."""
    import numpy as np

    from mmdyn.identification import excitation, identify, perturbed_parameters, simulate_log
    from mmdyn.identification.tracking import tracking_comparison

    truth = perturbed_parameters(robot, np.random.default_rng(7))
    exc, _ = excitation(robot, t_final=20.0, seed=0)
    log = simulate_log(robot, exc, dt=0.005, plant_pi=truth, torque_noise=0.05, rng=np.random.default_rng(1))
    res = identify(robot, log, consistent=True)
    return tracking_comparison(robot, truth, res.pi)


if __name__ == "__main__":
    raise SystemExit(main())
