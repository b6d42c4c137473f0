"""
A replay as one static HTML file
================================

``mmdyn.viz.save_replay`` writes a recorded run as one self-contained HTML page — meshcat's
viewer, the robot's geometry and the animation inside — that any browser with WebGL plays
offline from the file, with no server (drag to orbit; "Open Controls → Animations" to play,
pause and scrub).  Here: the diff robot on the paper's circle, with the desired base and
end-effector paths drawn as lines.  The page's figure is the same run seen from above, with
the end effector's position (``mmdyn.forward_kinematics`` of ``robot.ee_frame``) every second.

Takes about 4 s (5 s simulated at 1 ms; the replay is resampled to 30 frames per second).
"""

import re
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import mmdyn
from mmdyn.papers.diff import ArmGeometry, DiffGains, DiffLeaderFollower, diff_paper_reference
from mmdyn.simulation import simulate
from mmdyn.viz import save_replay

robot = mmdyn.load("diff")
reference = diff_paper_reference("circle", ArmGeometry.from_robot(robot))
start = reference(0.0).q + np.array([0.3, 0.3, 0.3, 0.0, 0.0])
res = simulate(
    robot,
    DiffLeaderFollower(robot, reference, DiffGains.paper("circle")),
    t_final=5.0,
    dt=0.001,
    q0=robot.configuration(*start[:3], joints=start[3:]),
)

# the desired paths as (N, 3) world points: the base on the ground, the end effector by FK
t_ref = np.linspace(0.0, 5.0, 251)
ref = reference(t_ref).q
base_desired = np.column_stack([ref[:, 0], ref[:, 1], np.zeros(len(t_ref))])
ee_desired = np.array([mmdyn.forward_kinematics(robot, robot.configuration(*r[:3], joints=r[3:]))[0] for r in ref])

out = Path(tempfile.mkdtemp()) / "diff-circle-replay.html"
save_replay(robot, res.t, res.q, out, paths={"base_desired": base_desired, "ee_desired": ee_desired},
            title="diff-circle: leader-follower (14)-(18), Table 2 gains")  # fmt: skip
html = out.read_text()
print(f"wrote {out.name}: {out.stat().st_size / 1e6:.2f} MB, one file")
print("loads anything from the network:", bool(re.search(r"<script[^>]+src=[\"']https?:", html)))

every = [int(k) for k in np.searchsorted(res.t, np.arange(0.0, 5.01, 1.0))]
ee = np.array([mmdyn.forward_kinematics(robot, res.q[k])[0] for k in every])
fig, ax = plt.subplots(figsize=(6, 5), layout="constrained")
ax.plot(base_desired[:, 0], base_desired[:, 1], "g-", lw=3, alpha=0.4, label="base, desired")
ax.plot(res.x[:, 0], res.x[:, 1], "w-", lw=1.5, label="base, actual")
ax.plot(ee_desired[:, 0], ee_desired[:, 1], "r-", lw=1, alpha=0.6, label="end effector, desired")
ax.plot(ee[:, 0], ee[:, 1], "yo", mec="k", label="end effector, every 1 s")
ax.set_facecolor("0.35")
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_title("the replay's run, from above (the page's colours)")
ax.legend(fontsize=8, loc="lower left")
plt.show()
