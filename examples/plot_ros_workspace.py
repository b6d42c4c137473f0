"""
A robot from a ROS workspace
============================

Load a robot the way ROS users have it: the ``.urdf.xacro`` of a description package in a
workspace, with ``$(find PKG)`` includes across packages, ``package://`` meshes and xacro
arguments — here the small workspace the tests use, ``tests/data/ros_ws/src``.  The xacro
runs sandboxed (it comes from outside mmdyn); ``stub_packages`` stands in for an optional
camera package the workspace does not have.  Then track a circle with the diff paper's
leader-follower law (14)-(18), which applies to any differential base with any arm, and a
small sinusoid on each arm joint.  This is what ``mmdyn track ... --package-dir WS
--stub-package fancy_camera_description`` does from the command line (see "My robot").

Takes about 3 s (xacro in its sandbox, 8 s simulated at 2 ms).
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import mmdyn
from mmdyn.control import ArmLeaderFollower, leader_follower_reference
from mmdyn.simulation import simulate
from mmdyn.trajectories import Harmonic, circle, wrap_angle

# the repository's root: this script runs from it, from examples/ (as the gallery runs it) or below
ROOT = next(p for p in [Path.cwd(), *Path.cwd().parents] if (p / "tests" / "data" / "ros_ws").is_dir())
WS = ROOT / "tests" / "data" / "ros_ws" / "src"

robot = mmdyn.load(
    WS / "my_robot_description" / "urdf" / "robot.urdf.xacro",
    package_dirs=[WS],  # the folder whose sub-folders are packages (found by package.xml)
    stub_packages=["fancy_camera_description"],  # an accessory the robot includes, not used here
    xacro_args={"with_arm": "true"},
)
print(f"{robot.name}: {robot.base_kind} base, eta = {list(robot.eta_names)}")
print(f"actuators: {list(robot.actuator_names)}, effort limits {robot.effort_limits.tolist()}")

reference = leader_follower_reference(
    circle((0.0, 0.0), 1.0, 0.5),  # a 1 m circle at 0.5 rad/s
    [Harmonic.sin(0.15, 1.0), Harmonic.sin(0.15, 1.0, np.pi / 2)],  # one Harmonic per arm joint
)
ctl = ArmLeaderFollower(robot, reference, base_kp=(50, 50), base_k=(200, 1600, 200), arm_kp=100, arm_kd=20)
start = reference(0.0).q + np.array([0.05, 0.05, 0.05, 0.02, 0.02])  # off the path, at rest
res = simulate(robot, ctl, t_final=8.0, dt=0.002, q0=robot.configuration(*start[:3], joints=start[3:]))

e = reference(res.t).q - res.coordinates(robot)
e[:, 2] = wrap_angle(e[:, 2])  # the heading error, in (-π, π]
e = np.abs(e)
band = e[res.t >= 4.0].max(axis=0)
print(
    "band over the last half:",
    ", ".join(f"{n} {b:.1e}" for n, b in zip(["x", "y", "θ", "arm_joint1", "arm_joint2"], band)),
)

fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
for i, name in enumerate(["x (m)", "y (m)", "θ (rad)", "arm_joint1 (rad)", "arm_joint2 (rad)"]):
    ax.semilogy(res.t, np.maximum(e[:, i], 1e-9), label=name)
ax.axhline(0.01, color="k", ls=":", label="mmdyn track's tolerance (0.01)")
ax.set_xlabel("t (s)")
ax.set_ylabel("|error| (m or rad)")
ax.set_title("ws_robot from tests/data/ros_ws: leader-follower tracking")
ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
plt.show()
