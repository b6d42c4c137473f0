"""Real robots as shipped (issue 24, the trials of docs/real-robots.md), with mmdyn's own small
test packages in ``tests/data/real_robots/`` that have what the real files have:

* ``stiff_wrist.urdf``: a wrist roll with little inertia behind a large Gazebo-style damping
  (Fetch's: ``d = 5`` on about 1e-3 kg·m²) decays at 5000 /s, and RK4 at 1 ms diverges:
  ``mmdyn track`` divides its step (:func:`mmdyn.simulation.stiffness.stable_step`);
* ``swivel_mecanum.urdf``: youBot's form — each mecanum wheel hangs under a zero-trail
  vertical continuous swivel (``pivot_*_joint``): locked with a note unless a steered kind
  claims it (:func:`mmdyn.assembly._swivel_locks`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.exceptions import BaseDetectionError, MmdynError
from mmdyn.simulation.stiffness import RK4_REAL_LIMIT, STEP_MARGIN, passive_rate, stable_step

DATA = Path(__file__).parent / "data" / "real_robots"


def test_passive_rate_is_the_damped_wrists_decay_and_the_step_is_divided():
    r = mmdyn.load(DATA / "stiff_wrist.urdf")
    rate, name = passive_rate(r)
    # the wrist roll about its own principal axis: decoupled, λ = −d / I_xx = −5 / 0.001
    assert rate == pytest.approx(5.0 / 0.001, rel=1e-9) and name == "wrist_roll_joint"
    step, rate2, _ = stable_step(r, 1e-3)
    assert rate2 == rate and step == pytest.approx(1e-3 / 3, rel=1e-15)  # 5 / (0.8·2.785) → 3 sub-steps
    assert rate * step <= STEP_MARGIN * RK4_REAL_LIMIT < rate * 1e-3 / 2
    assert stable_step(r, 1e-4)[0] == 1e-4  # slow enough: unchanged
    calm = mmdyn.load(DATA / "stiff_wrist.urdf", joint_damping=False)
    assert passive_rate(calm) == (0.0, "") and stable_step(calm, 1e-3)[0] == 1e-3


def test_builtin_robots_keep_their_step():
    for name in ("diff", "omni"):
        assert stable_step(mmdyn.load(name), 1e-3)[0] == 1e-3


def test_track_takes_a_stable_step_where_1ms_diverges(tmp_path, capsys):
    from mmdyn import cli

    urdf = str(DATA / "stiff_wrist.urdf")
    common = ["track", urdf, "--t-final", "0.3", "--no-progress"]
    code = cli.main([*common, "--dt", "0.001", "--out", str(tmp_path / "fixed")])
    err = capsys.readouterr().err
    assert code != 0 and "likely unstable" in err and "--dt 0.0003333" in err
    assert "diverged" in err  # the negative control: RK4 at 1 ms blows up on the damped wrist
    cli.main([*common, "--out", str(tmp_path / "auto")])  # 0.3 s: too short to converge, exit 1
    err = capsys.readouterr().err
    assert "step 0.0003333 s instead of 0.001 s" in err and "wrist_roll_joint" in err
    s = json.loads((tmp_path / "auto" / "summary.json").read_text())
    assert s["dt_s"] == pytest.approx(1e-3 / 3, rel=1e-15)
    bands = {c["name"]: c["band"] for c in s["coordinates"]}
    assert np.isfinite(s["max_band"]) and bands["wrist_roll_joint"] < 0.02  # started 0.02 off, no blow-up
    # units by joint type in the report's torque table (a revolute joint: N·m)
    report = (tmp_path / "auto" / "report.md").read_text()
    assert "| wrist_roll_joint | " in report and " | 10 N·m | " in report


def test_track_units_by_joint_type():
    """A prismatic joint's actuator is in N, a revolute one's in N·m (``mmdyn track``'s table)."""
    from mmdyn.apps.track.track import _units

    r = mmdyn.load(Path(__file__).parent / "data" / "actuation" / "ros2_control.urdf")
    units = dict(zip(r.actuator_names, _units(r)))
    assert units["joint2"] == "N" and units["joint1"] == "N·m" and units["wheel_left_joint"] == "N·m"


SWIVELS = ("pivot_fl_joint", "pivot_fr_joint", "pivot_bl_joint", "pivot_br_joint")
WHEELS = tuple(s.replace("pivot", "wheel") for s in SWIVELS)


def _with_swivel_motors(tmp_path: Path, trail: float = 0.0) -> Path:
    """The test package with a transmission on every swivel (youBot's Gazebo form), and the
    wheels moved ``trail`` m off the swivel axes."""
    text = (DATA / "swivel_mecanum.urdf").read_text()
    motors = "".join(
        f'<transmission name="{s}_trans"><type>transmission_interface/SimpleTransmission</type>'
        f'<joint name="{s}"><hardwareInterface>VelocityJointInterface</hardwareInterface></joint>'
        f'<actuator name="{s}_motor"><mechanicalReduction>20</mechanicalReduction></actuator></transmission>'
        for s in SWIVELS
    )
    text = text.replace("</robot>", motors + "</robot>")
    if trail:
        text = text.replace(
            '<origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>',
            f'<origin xyz="{-trail} 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>',
        )
    out = tmp_path / "swivels.urdf"
    out.write_text(text)
    return out


def test_unactuated_zero_trail_swivels_are_locked_with_a_note():
    r = mmdyn.load(DATA / "swivel_mecanum.urdf", base="mecanum")
    assert set(r.locked_joints) == set(SWIVELS) and r.wheel_joints == WHEELS
    for s, w in zip(SWIVELS, WHEELS):
        position, why = r.locked_joints[s]
        assert position == 0.0 and f"zero-trail swivel above the driven wheel {w!r}" in why and "no actuator" in why
    assert r.actuator_names == (*WHEELS, "arm_joint") and r.n_eta == 4 and not r.undriven
    info = r.info()
    assert {lk["joint"] for lk in info["locked_joints"]} == set(SWIVELS)
    assert "pivot_fl_joint at 0 (zero-trail swivel above the driven wheel" in info["base"]["found"]
    # without base=, the wheels are found all the same and only the kind is asked for
    with pytest.raises(BaseDetectionError, match="4 wheel joints.*base='mecanum'"):
        mmdyn.load(DATA / "swivel_mecanum.urdf")
    # lock_joints= wins for its joint
    r2 = mmdyn.load(DATA / "swivel_mecanum.urdf", base="mecanum", lock_joints={"pivot_fl_joint": 0.0})
    assert r2.locked_joints["pivot_fl_joint"][1] == "lock_joints="


def test_swivels_with_motors_and_a_kind_that_does_not_steer_are_locked(tmp_path):
    path = _with_swivel_motors(tmp_path)
    r = mmdyn.load(path, base="mecanum")
    assert set(r.locked_joints) == set(SWIVELS)
    assert "base='mecanum' does not steer" in r.locked_joints["pivot_fl_joint"][1]
    assert set(r.ignored_transmissions) == set(SWIVELS)  # their motors drive fixed joints
    assert r.actuator_names == (*WHEELS, "arm_joint") and not r.undriven
    # a steered kind claims them: steer joints, nothing locked
    sw = mmdyn.load(path, base="swerve")
    assert not sw.locked_joints and set(sw.base_map.steer_joints) == set(SWIVELS)
    # no kind given: an actuated swivel may be a steer motor, left to the base detection, whose
    # error names both ways
    with pytest.raises(BaseDetectionError, match="cannot find the wheel joints") as exc:
        mmdyn.load(path)
    assert "hang from vertical joints" in str(exc.value) and "base='swerve'" in str(exc.value)
    assert "base='mecanum'" in str(exc.value) and "locks the zero-trail ones" in str(exc.value)


def test_a_swivel_with_trail_is_not_locked(tmp_path):
    with pytest.raises(MmdynError, match="cannot find the wheel joints"):
        mmdyn.load(_with_swivel_motors(tmp_path, trail=0.02), base="mecanum")


def test_coulomb_friction_counts_where_the_joint_crosses_zero(tmp_path):
    """The smoothed Coulomb term's slope f/ε is the stiffness at rest (youBot's arm: 1e4 /s) and
    vanishes on a joint that keeps moving (a base's wheels on a circle)."""
    text = (DATA / "stiff_wrist.urdf").read_text().replace('<dynamics damping="5.0"/>', '<dynamics friction="0.5"/>')
    (tmp_path / "f.urdf").write_text(text)
    r = mmdyn.load(tmp_path / "f.urdf")
    from mmdyn.actuation import COULOMB_SMOOTHING

    at_rest, name = passive_rate(r)
    assert name == "wrist_roll_joint" and at_rest == pytest.approx(0.5 / COULOMB_SMOOTHING / 0.001, rel=1e-9)
    iv = r.model.idx_vs[r.model.getJointId("wrist_roll_joint")]
    moving = np.zeros((2, r.nv))
    moving[:, iv] = [1.0, -2.0]  # 100 ε and more: tanh flat
    assert passive_rate(r, velocities=moving)[0] < 20.0  # the shoulder's d = 1 only
    crossing = np.vstack([moving, np.zeros(r.nv)])
    assert passive_rate(r, velocities=crossing)[0] == pytest.approx(at_rest, rel=1e-9)
    assert stable_step(r, 1e-3, velocities=moving)[0] == 1e-3 and stable_step(r, 1e-3)[0] < 1e-4


def _contact_velocities(robot, q: np.ndarray, eta: np.ndarray) -> list[np.ndarray]:
    """Each wheel's contact-point velocity (the wheel body's point r below its centre, world)."""
    import pinocchio as pin

    m, d = robot.model, robot.model.createData()
    pin.forwardKinematics(m, d, q, robot.S(q) @ eta)
    out = []
    for w in robot.wheels:
        tw = pin.getVelocity(m, d, m.getJointId(w.joint), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        out.append(tw.linear + np.cross(tw.angular, [0.0, 0.0, -w.radius]))
    return out


def test_a_rounded_axle_rolls_without_slip_in_the_tree(tmp_path):
    """TurtleBot3's wheels: ``rpy="-1.57 0 0"`` tilts the axle 8e-4 rad; the base map uses the
    horizontal axle, and the tree's wheel joint is turned onto it too, so the contact points do
    not slip (before: 2.6e-7 m/s on TurtleBot3's run, second order in the tilt)."""
    text = (DATA / "stiff_wrist.urdf").read_text()
    for side in ("0.2", "-0.2"):
        old = f'<origin xyz="0 {side} 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>'
        assert old in text
        text = text.replace(old, f'<origin xyz="0 {side} 0.08" rpy="-1.57 0 0"/><axis xyz="0 0 1"/>')
    (tmp_path / "tilted.urdf").write_text(text)
    with pytest.warns(mmdyn.MmdynWarning, match="tilted 0.000796 rad"):
        r = mmdyn.load(tmp_path / "tilted.urdf", joint_damping=False)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, eta = r.random_state(rng)
        eta = 10.0 * eta  # a few m/s: a second-order slip would show (≈ 3e-7 · v)
        for vc in _contact_velocities(r, q, eta):
            assert np.linalg.norm(vc) < 1e-13


def _footprint_robot(tmp_path: Path, wheel_geometry: str) -> Path:
    """Husky's layout: the root ``base_link`` 0.13 m above a ``base_footprint`` on the ground,
    two wheels of radius 0.165 m whose centres are 0.035 m above the root."""
    wheels = "".join(
        f'<link name="{s}_wheel_link"><inertial><mass value="2"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.04" '
        f'iyz="0" izz="0.03"/></inertial><collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>'
        f"<geometry>{wheel_geometry}</geometry></collision></link>"
        f'<joint name="{s}_wheel_joint" type="continuous"><parent link="base_link"/><child link="{s}_wheel_link"/>'
        f'<origin xyz="0 {y} 0.035"/><axis xyz="0 1 0"/></joint>'
        for s, y in (("left", 0.28), ("right", -0.28))
    )
    text = (
        '<?xml version="1.0"?><robot name="footprint">'
        '<link name="base_link"><inertial><mass value="40"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" '
        'izz="1"/></inertial></link><link name="base_footprint"/>'
        '<joint name="base_footprint_joint" type="fixed"><parent link="base_link"/><child link="base_footprint"/>'
        '<origin xyz="0 0 -0.13"/></joint>' + wheels + "</robot>"
    )
    path = tmp_path / "footprint.urdf"
    path.write_text(text)
    return path


def test_a_root_above_its_footprint_takes_the_ground_at_the_footprint(tmp_path, recwarn):
    """Husky: without a cylinder (mesh wheels) the radius came from the height above the root
    frame, 0.035 m for 0.165 m; with one, a false warning.  The ground is the footprint's."""
    mesh = _footprint_robot(tmp_path, '<mesh filename="wheel.stl"/>')
    r = mmdyn.load(mesh)
    assert [w.radius for w in r.wheels] == pytest.approx([0.165, 0.165], abs=1e-12)
    cyl = mmdyn.load(_footprint_robot(tmp_path, '<cylinder radius="0.165" length="0.1"/>'))
    assert [w.radius for w in cyl.wheels] == pytest.approx([0.165, 0.165], abs=1e-15)
    assert not [w for w in recwarn if "differs from its height" in str(w.message)]
    # a cylinder that disagrees with the footprint's ground is still told
    with pytest.warns(mmdyn.MmdynWarning, match="cylinder radius 0.1 m differs from its height above 'base_footprint'"):
        mmdyn.load(_footprint_robot(tmp_path, '<cylinder radius="0.1" length="0.1"/>'))
