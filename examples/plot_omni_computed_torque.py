"""
Computed-torque tracking on the omni robot
==========================================

The omni paper's computed-torque law (33) with its Table I gains on the omni robot, from the
paper's start χ(0) = [0, 0, 0, π/2, π, 0] and references (39)-(44): RK4, 5 ms steps, the
torque held over each step (zero-order hold), as in the paper.  With continuous control the
closed loop would be exactly ë + k_d ė + k_p e = 0 (34); the dashed line is that prediction
for the x error, exp(A t) of (34) from the same start.  The errors settle into the paper's
≈1e-3 band, the hold's.

Takes about 3 s (20 s simulated, 4000 steps, on the compiled closed loop).
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.linalg import expm

import mmdyn
from mmdyn.papers.omni import OmniComputedTorque, OmniGains, closed_loop_matrix, omni_paper_reference
from mmdyn.simulation import simulate

robot = mmdyn.load("omni")
reference = omni_paper_reference()
ctl = OmniComputedTorque(robot, reference, limits=robot.effort_limits)  # Table I gains
q0 = robot.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])
res = simulate(robot, ctl, t_final=20.0, dt=0.005, q0=q0)

xi = res.coordinates(robot)  # [x, y, θ, q1, q2, q3] per step
e = reference(res.t).q - xi
print(f"{res.n_steps} steps; |e| after 15 s: {np.abs(e[res.t >= 15.0]).max(axis=0).round(5)}")
print(f"peak |tau| = {np.abs(res.tau).max():.2f} N·m (limit {robot.effort_limits.max():g})")

# the closed loop (34) from the same initial error: ż = A z, z = [e, ė] per coordinate
A = closed_loop_matrix(OmniGains())
z0 = np.concatenate([e[0], reference(0.0).qdot - res.eta[0]])  # world-frame η = ξ̇ on the omni base
t_pred = res.t[::20]
e_pred = np.array([(expm(A * t) @ z0)[:6] for t in t_pred])

fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
for i, name in enumerate(["x (m)", "y (m)", "θ (rad)", "q1 (rad)", "q2 (rad)", "q3 (rad)"]):
    ax.semilogy(res.t, np.maximum(np.abs(e[:, i]), 1e-9), label=f"|e| {name}")
ax.semilogy(t_pred, np.maximum(np.abs(e_pred[:, 0]), 1e-9), "k--", label="x: closed loop (34)")
ax.set_xlabel("t (s)")
ax.set_ylabel("|error| (m or rad)")
ax.set_ylim(1e-7, 10)
ax.set_title("omni paper: computed torque (33), Table I gains, 5 ms hold")
ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
plt.show()
