"""
MPC on the reduced dynamics (short run)
=======================================

``mmdyn.ocp.MPCController`` solves, at every 5 ms control step, a short-horizon optimal
control problem on the reduced dynamics with crocoddyl's Box-FDDP — the transition is the
simulator's own RK4 + zero-order-hold step with its analytic derivatives — and applies the
first torque, within the box ``|u| ≤ 3`` N·m (the omni paper's limit).  The horizon is 6 nodes
(5 ms, then 5 × 40 ms); at most 2 solver iterations per step.  Beside it, the paper's
computed torque (Table I gains) from the same start.  [The full comparison, 25 s per run, is
``mmdyn mpc``; its report is the "MPC" page.]

Takes about 6 s of CPU (1 s simulated: 201 MPC solves of 13–40 ms each, Python-bound;
the wall time grows with the machine's load).
"""

import matplotlib.pyplot as plt
import numpy as np

import mmdyn
from mmdyn.ocp import MPCController, MPCSettings
from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
from mmdyn.simulation import simulate

robot = mmdyn.load("omni")
reference = omni_paper_reference()
q0 = robot.configuration(0.0, 0.0, 0.0, joints=[np.pi / 2, np.pi, 0.0])
mpc = MPCController(robot, reference, dt=0.005, limits=3.0, settings=MPCSettings(horizon=6, node_dt=0.04, max_iter=2))
runs = {
    "MPC (Box-FDDP, |u| ≤ 3 N·m)": simulate(robot, mpc, t_final=1.0, dt=0.005, q0=q0),
    "computed torque, Table I": simulate(
        robot, OmniComputedTorque(robot, reference, limits=3.0), t_final=1.0, dt=0.005, q0=q0
    ),
}
summary = mpc.summary()
print({k: summary[k] for k in ("steps", "not_converged", "solve_time_median_s")})

fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
for label, res in runs.items():
    e = reference(res.t).q - res.coordinates(robot)
    ax0.semilogy(res.t, np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-9), label=label)
    ax1.plot(res.t, np.abs(res.tau).max(axis=1), label=label)
    print(f"{label}: position error at 1 s {np.hypot(*e[-1, :2]):.3e} m, peak |u| {np.abs(res.tau).max():.2f} N·m")
ax0.set_xlabel("t (s)")
ax0.set_ylabel("base position error (m)")
ax0.set_title("omni task: base position error")
ax0.legend(fontsize=8)
ax1.axhline(3.0, color="k", ls=":", label="box: 3 N·m")
ax1.set_xlabel("t (s)")
ax1.set_ylabel("max |u_i| over the actuators (N·m)")
ax1.set_title("largest torque")
ax1.legend(fontsize=8)
plt.show()
