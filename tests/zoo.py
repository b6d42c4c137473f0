"""The robot zoo of the tests: small URDFs that between them run every joint type and branch.

Each :class:`ZooRobot` names a file (``tests/data/zoo/`` for the zoo's own robots, written for
mmdyn's tests; ``tests/data/`` for the test robots that already existed), the options it is
loaded with, the base kind that gives, and what it is there for.  ``tests/test_zoo.py`` runs
the generic invariants over every entry; :data:`FEATURES` says which entry carries which
branch, and that test checks the claims (a robot edited so that it no longer has a continuous
arm joint fails there, not silently).

The zoo's own files (``tests/data/zoo/*.urdf``, round inertias, no product):

* ``omni_turret.urdf`` — three omniwheels at 120° and a CONTINUOUS turret, a PRISMATIC lift
  and a revolute elbow (the holonomic law's continuous-joint branch);
* ``diff_two_arms.urdf`` — a differential base and two arms of different depths: a one-joint
  CONTINUOUS left arm ending at ``left_tool_link`` and a deeper prismatic + revolute right arm
  ending at ``right_tool_link`` (the leader-follower law's continuous branch; the end-effector
  guess's depth order: the deeper ``right_tool_link`` wins over the name order);
* ``mecanum_bare.urdf`` — four corner wheels and no arm (mecanum X and O).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

DATA = Path(__file__).parent / "data"
ZOO = DATA / "zoo"


@dataclass(frozen=True)
class ZooRobot:
    """One zoo entry: a file, its load options and what loading it must give."""

    key: str
    path: Path
    options: dict[str, Any] = field(default_factory=dict)
    base_kind: str = ""
    #: the compiled reduction exists (casters and steered wheels run the numpy path only)
    compiled: bool = True
    #: the generic control law the base kind takes ("holonomic", "leader-follower", "steered")
    law: str = ""
    #: what this entry is there for
    why: str = ""

    def load(self):
        """The robot (warnings about the test files' round numbers silenced)."""
        import mmdyn

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", mmdyn.MmdynWarning)
            return mmdyn.load(self.path, **self.options)


_SWEDISH = {"wheel1_joint": 80.0, "wheel2_joint": -70.0, "wheel3_joint": 100.0}

ZOO_ROBOTS: tuple[ZooRobot, ...] = (
    ZooRobot("omni_turret", ZOO / "omni_turret.urdf", {"base": "omni"}, "omni", True, "holonomic",
             "continuous + prismatic arm joints on a holonomic base"),
    ZooRobot("omni_turret-body", ZOO / "omni_turret.urdf", {"base": "omni", "base_velocity": "body"}, "omni", True,
             "holonomic", "the same in body-frame η"),
    ZooRobot("omni_turret-swedish", ZOO / "omni_turret.urdf", {"base": "swedish", "roller_angle_deg": _SWEDISH},
             "swedish", True, "holonomic", "Swedish wheels, three different roller angles"),
    ZooRobot("diff_two_arms", ZOO / "diff_two_arms.urdf", {}, "differential", True, "leader-follower",
             "continuous + prismatic arm joints on a differential base; two arms of different depths"),
    ZooRobot("mecanum_bare", ZOO / "mecanum_bare.urdf", {"base": "mecanum"}, "mecanum", True, "holonomic", "no arm"),
    ZooRobot("mecanum_bare-o", ZOO / "mecanum_bare.urdf", {"base": "mecanum_o", "base_velocity": "body"},
             "mecanum_o", True, "holonomic", "no arm, O arrangement, body-frame η"),
    ZooRobot("skid_arm", DATA / "skid_arm.urdf", {"base": "skid", "icr_offset": 0.07}, "skid", True,
             "leader-follower", "skid-steer with an ICR offset"),
    ZooRobot("skid_arm-planar", DATA / "skid_arm.urdf", {"base": "planar"}, "planar", True, "holonomic",
             "no wheel constraint: body-frame forces"),
    ZooRobot("caster_mimic", DATA / "caster_mimic.urdf", {}, "differential", False, "",
             "rolling caster, a mimic chain (finger_c → finger_b → finger_a), suspension locked"),
    ZooRobot("caster_mimic-passive", DATA / "caster_mimic.urdf", {"suspension": "passive"}, "differential", False,
             "", "suspension kept passive (spring–damper η entries)"),
    ZooRobot("tricycle_arm", DATA / "tricycle_arm.urdf", {"base": "steered"}, "steered", False, "steered",
             "one steered wheel and a fixed axle"),
    ZooRobot("swerve3", DATA / "swerve3.urdf", {"base": "swerve"}, "swerve", False, "steered",
             "three steered wheels, no arm"),
)  # fmt: skip

#: which entry carries which branch (checked by tests/test_zoo.py::test_the_zoo_has_what_it_claims)
FEATURES = {
    "continuous arm joint": ("omni_turret", "diff_two_arms"),
    "prismatic arm joint": ("omni_turret", "diff_two_arms"),
    "two arms of different depths": ("diff_two_arms",),
    "mimic chain": ("caster_mimic",),
    "caster": ("caster_mimic",),
    "passive suspension": ("caster_mimic-passive",),
    "no arm": ("mecanum_bare", "swerve3"),
}

BY_KEY = {z.key: z for z in ZOO_ROBOTS}
