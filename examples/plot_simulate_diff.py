"""
Simulate the diff robot
=======================

The diff paper's robot (a 2-link arm on a differential base) tracks the paper's circle (33)
with its leader-follower law (14)-(18) and the Table 2 gains, from rest 0.3 m / 0.3 rad off
the path (the start ``mmdyn reproduce`` uses).  ``simulate`` integrates the reduced
dynamics with RK4 at 1 ms, the torque held over each step; the result holds every state
and torque.  The figure shows the base in the plane and the wheel torques.

Takes about 2 s (8 s simulated, 8000 steps).
"""

import matplotlib.pyplot as plt
import numpy as np

import mmdyn
from mmdyn.papers.diff import ArmGeometry, DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.simulation import simulate

robot = mmdyn.load("diff")
reference = diff_paper_reference("circle", ArmGeometry.from_robot(robot))
ctl = DiffLeaderFollower(robot, reference, DiffGains.paper("circle"))

start = reference(0.0).q + np.array([0.3, 0.3, 0.3, 0.0, 0.0])  # [x, y, θ, φ1, φ2] off the path
q0 = robot.configuration(*start[:3], joints=start[3:])
res = simulate(robot, ctl, t_final=8.0, dt=0.001, q0=q0)

xi = res.coordinates(robot)
ref = reference(res.t).q
dist = np.hypot(*(xi[:, :2] - ref[:, :2]).T)
print(f"{res.n_steps} steps; base position error at 0 s {dist[0]:.3f} m, at 8 s {dist[-1]:.2e} m")
print(f"eta = {list(res.eta_names)}; tau = {list(res.actuator_names)}")

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.2), layout="constrained")
ax0.plot(ref[:, 0], ref[:, 1], "g-", lw=3, alpha=0.4, label="desired (circle (33))")
ax0.plot(xi[:, 0], xi[:, 1], "k-", lw=1, label="base (simulated)")
ax0.plot(*xi[0, :2], "ko", label="start")
ax0.set_aspect("equal")
ax0.set_xlabel("x (m)")
ax0.set_ylabel("y (m)")
ax0.set_title("diff robot: base path in the plane")
ax0.legend(fontsize=8, loc="lower left")
for j, label in enumerate(["τ_d (right wheel)", "τ_i (left wheel)"]):
    ax1.plot(res.t, res.tau[:, j], label=label)
ax1.set_xlabel("t (s)")
ax1.set_ylabel("torque (N·m)")
ax1.set_title("wheel torques")
ax1.legend(fontsize=8)
plt.show()
