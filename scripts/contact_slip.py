#!/usr/bin/env python3
"""The contact points' slip along a ``mmdyn track`` run (docs/real-robots.md).

    python scripts/contact_slip.py OUT/track.npz ROBOT [the robot options of mmdyn track]

Loads ROBOT as ``mmdyn track`` did (same options), replays the run's states (q, η) from
``track.npz`` (every ``--every``-th row) and, for each wheel, takes the velocity of the wheel
body's material point at its ground contact (the wheel centre minus r ẑ, world frame) from
Pinocchio's forward kinematics with v = S(q) η.  It prints the largest value over the run of

* standard wheels (differential, steered): the whole contact-point velocity (m/s);
* skid-steer wheels: its component along the rolling direction (the ICR model lets the
  wheels slip sideways by design; that component is printed apart);
* Swedish / mecanum / omni wheels: its component along the roller axis in contact
  ``u = cos γ a + sin γ d`` (the roller turns freely across it), and the vertical one.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pinocchio as pin

from mmdyn.cli import add_robot_options, load_robot


def main(argv: list[str] | None = None) -> int:
    """Print the largest contact-point slip of the run (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("npz", help="a mmdyn track output's track.npz")
    p.add_argument("--every", type=int, default=10, help="use every N-th row (default 10)")
    add_robot_options(p)
    args = p.parse_args(argv)
    robot = load_robot(args)
    run = np.load(args.npz)
    qs, etas = run["q"][:: args.every], run["eta"][:: args.every]
    model, data = robot.model, robot.model.createData()
    info = robot.info()["base"]
    gammas = info.get("roller_angles_deg")
    kind = robot.base_kind
    along, lateral, vertical = 0.0, 0.0, 0.0
    for q, eta in zip(qs, etas):
        v = robot.S(q) @ eta
        pin.forwardKinematics(model, data, q, v)
        for i, w in enumerate(robot.wheels):
            j = model.getJointId(w.joint)
            twist = pin.getVelocity(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            vc = twist.linear + np.cross(twist.angular, [0.0, 0.0, -w.radius])
            R = data.oMi[1].rotation  # base frame → world
            a = R @ w.axis
            d = np.cross(a, [0.0, 0.0, 1.0])
            d /= np.linalg.norm(d)
            vertical = max(vertical, abs(vc[2]))
            if gammas is not None:
                g = np.radians(gammas[i])
                u = np.cos(g) * a + np.sin(g) * d
                along = max(along, abs(vc @ u))
            elif kind == "skid":
                along = max(along, abs(vc @ d))
                lateral = max(lateral, abs(vc @ np.cross([0.0, 0.0, 1.0], d)))
            else:
                along = max(along, float(np.linalg.norm(vc)))
    what = {
        True: "along the roller axes in contact",
        False: "along the rolling directions" if kind == "skid" else "whole contact-point velocity",
    }[gammas is not None]
    print(f"{robot.name} ({kind}): {len(qs)} states, {len(robot.wheels)} wheels: max slip {what} {along:.3g} m/s")
    if kind == "skid":
        print(f"  lateral (the ICR model's sideways slip, by design): max {lateral:.3g} m/s")
    print(f"  vertical: max {vertical:.3g} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
