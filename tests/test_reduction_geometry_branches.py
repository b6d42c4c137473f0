"""The geometry refusals of ``mmdyn.reduction`` (issue 28): malformed wheels, casters and
steered wheels, each refused with a message that names the joint and the problem.

Most of these checks sit behind earlier ones in :func:`mmdyn.load` (the assembly pairs the
casters and names the wheels before the reduction reads their geometry), so the tests feed
the reduction's own entry points: a Pinocchio model built from a few-line URDF (planar
root), or hand-made :class:`~mmdyn.reduction.wheels.Wheel` records.  One steered robot goes
through :func:`mmdyn.load`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import BaseDetectionError, CasterGeometryError, JointNotFoundError
from mmdyn.reduction.casters import caster_geometry
from mmdyn.reduction.derivatives import ReducedDerivatives
from mmdyn.reduction.steered import SteeredBase, SteeredWheel
from mmdyn.reduction.wheels import (
    DifferentialDrive,
    SkidSteer,
    Wheel,
    _common_axes,
    mecanum_roller_angles,
    wheel_geometry,
)

DATA = Path(__file__).parent / "data"

_INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'


def _joint(name: str, kind: str, parent: str, child: str, xyz: str = "0 0 0", axis: str = "0 1 0") -> str:
    limit = '<limit lower="-1" upper="1" effort="10" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    return (
        f'<link name="{child}">{_INERTIAL}</link>'
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def _model(*joints: str) -> pin.Model:
    """A planar-root model: ``base_link`` and the given joints (see :func:`_joint`)."""
    text = f'<robot name="r"><link name="base_link">{_INERTIAL}</link>{"".join(joints)}</robot>'
    return pin.buildModelFromXML(text, pin.JointModelPlanar())


def _refused(exc: type[Exception], message: str, fn, *args, **kwargs) -> None:
    with pytest.raises(exc) as info:
        fn(*args, **kwargs)
    assert str(info.value) == message


_LEFT = _joint("left_wheel_joint", "continuous", "base_link", "left_wheel_link", "0 0.2 0.1")


# ---------------------------------------------------------------------------------- casters
def _caster(swivel_axis: str = "0 0 1", wheel_xyz: str = "-0.04 0 -0.05", wheel_axis: str = "0 1 0") -> pin.Model:
    return _model(
        _LEFT,
        _joint("caster_swivel_joint", "continuous", "base_link", "caster_swivel_link", "-0.3 0 0.1", swivel_axis),
        _joint("caster_wheel_joint", "continuous", "caster_swivel_link", "caster_wheel_link", wheel_xyz, wheel_axis),
    )


_PAIR = [("caster_swivel_joint", "caster_wheel_joint")]


def test_a_well_formed_caster_is_read():  # the control for the refusals below
    (c,) = caster_geometry(_caster(), _PAIR)
    assert np.allclose(c.trail, [-0.04, 0.0]) and c.radius == pytest.approx(0.05) and c.sigma == 1.0


def test_caster_whose_wheel_does_not_hang_from_its_swivel_is_refused():
    _refused(
        CasterGeometryError,
        "caster 'caster_swivel_joint'/'left_wheel_joint': the swivel must hang from the base body and the wheel "
        "from the swivel; lock it instead (casters='lock')",
        caster_geometry,
        _caster(),
        [("caster_swivel_joint", "left_wheel_joint")],
    )


def test_caster_with_a_tilted_swivel_is_refused():
    _refused(
        CasterGeometryError,
        "caster swivel 'caster_swivel_joint': its axis [1.0, 0.0, 0.0] (base frame) is not vertical; "
        "a caster's swivel turns about the base's z axis: fix the joint's <axis>/<origin rpy> in the URDF, "
        "or lock the caster (casters='lock')",
        caster_geometry,
        _caster(swivel_axis="1 0 0"),
        _PAIR,
    )


def test_caster_wheel_with_a_vertical_spin_axis_is_refused():
    _refused(
        CasterGeometryError,
        "caster wheel 'caster_wheel_joint': its spin axis [0.0, 0.0, 1.0] (base frame) is not horizontal: "
        "fix the joint's <axis>/<origin rpy> in the URDF, or lock the caster (casters='lock')",
        caster_geometry,
        _caster(wheel_axis="0 0 1"),
        _PAIR,
    )


def test_a_caster_radius_is_measured_from_the_footprint_like_a_wheel_radius():
    """A root link 0.132 m above its ``base_footprint`` (Husky-style, REP 120): the caster
    without a cylinder has the same radius as on a robot whose root is on the ground (it was
    the wheel centre's height above the root: 0.05 - 0.132 < 0, refused)."""
    h = 0.132
    footprint = (
        '<link name="base_footprint"/><joint name="base_footprint_joint" type="fixed">'
        f'<parent link="base_link"/><child link="base_footprint"/><origin xyz="0 0 {-h}"/></joint>'
    )
    raised = _model(
        footprint,
        _joint("left_wheel_joint", "continuous", "base_link", "left_wheel_link", f"0 0.2 {0.1 - h}"),
        _joint("caster_swivel_joint", "continuous", "base_link", "caster_swivel_link", f"-0.3 0 {0.1 - h}", "0 0 1"),
        _joint("caster_wheel_joint", "continuous", "caster_swivel_link", "caster_wheel_link", "-0.04 0 -0.05"),
    )
    (on_ground,), (above,) = caster_geometry(_caster(), _PAIR), caster_geometry(raised, _PAIR)
    assert above.radius == pytest.approx(on_ground.radius, abs=1e-12) and on_ground.radius == pytest.approx(0.05)
    assert np.allclose(above.trail, on_ground.trail, atol=1e-12)


def test_caster_wheel_with_its_centre_on_the_ground_has_no_radius():
    _refused(
        CasterGeometryError,
        "caster wheel 'caster_wheel_joint': radius 0 m (from its centre's height above the ground); it must be "
        "> 0: give the wheel link a <cylinder> collision or visual of its radius, or lock the caster "
        "(casters='lock')",
        caster_geometry,
        _caster(wheel_xyz="-0.04 0 -0.1"),
        _PAIR,
    )


def test_caster_spinning_about_its_trail_is_refused():
    _refused(
        CasterGeometryError,
        "caster 'caster_swivel_joint'/'caster_wheel_joint': the spin axis [1.0, 0.0] is parallel to the trail "
        "[-0.04, 0.0] m: the wheel would roll around the swivel axis; fix the wheel joint's <axis> in the URDF "
        "(it spins about the axle, across the trail), or lock the caster (casters='lock')",
        caster_geometry,
        _caster(wheel_axis="1 0 0"),
        _PAIR,
    )


# --------------------------------------------------------------------------- wheel geometry
def test_unknown_wheel_joint_lists_the_movable_joints():
    _refused(
        JointNotFoundError,
        "no wheel joint named 'left_whel_joint' in the model. Did you mean 'left_wheel_joint'? "
        "Joints of the model: left_wheel_joint.",
        wheel_geometry,
        _model(_LEFT),
        ["left_whel_joint"],
    )


def test_wheel_joint_with_six_dof_is_refused():
    model = _model(_joint("left_wheel_joint", "floating", "base_link", "left_wheel_link", "0 0.2 0.1"))
    _refused(
        BaseDetectionError,
        "wheel joint 'left_wheel_joint' is a JointModelFreeFlyer with 6 DOF; a wheel joint must be revolute or "
        "continuous (1 DOF)",
        wheel_geometry,
        model,
        ["left_wheel_joint"],
    )


def test_wheel_on_an_arm_link_is_refused():
    model = _model(
        _joint("arm_joint", "revolute", "base_link", "arm_link", "0 0 0.3", "0 0 1"),
        _joint("left_wheel_joint", "continuous", "arm_link", "left_wheel_link", "0 0.2 -0.2"),
    )
    _refused(
        BaseDetectionError,
        "wheel joint 'left_wheel_joint' hangs from joint 'arm_joint', not from the base body; mmdyn needs wheels "
        "attached (through fixed joints only) to the root link",
        wheel_geometry,
        model,
        ["left_wheel_joint"],
    )


def test_prismatic_wheel_joint_is_refused():
    model = _model(_joint("left_wheel_joint", "prismatic", "base_link", "left_wheel_link", "0 0.2 0.1"))
    _refused(
        BaseDetectionError,
        "wheel joint 'left_wheel_joint' is not a rotation about a fixed axis",
        wheel_geometry,
        model,
        ["left_wheel_joint"],
    )


def test_wheel_on_the_ground_without_a_cylinder_has_no_radius():
    model = _model(_joint("left_wheel_joint", "continuous", "base_link", "left_wheel_link", "0 0.2 0"))
    _refused(
        BaseDetectionError,
        "cannot tell the radius of wheel 'left_wheel_joint': its link has no cylinder geometry and its centre is "
        "not above the root frame; pass wheel_radius=<metres>",
        wheel_geometry,
        model,
        ["left_wheel_joint"],
    )
    (w,) = wheel_geometry(model, ["left_wheel_joint"], radius=0.1)  # the fix the message names
    assert w.radius == 0.1


# ------------------------------------------------------------------------ wheeled base maps
def _wheel(name: str, x: float, y: float, axis=(0.0, 1.0, 0.0), radius: float = 0.1, v: int = 3) -> Wheel:
    return Wheel(name, v, np.array([x, y, radius]), np.array(axis, dtype=float), radius)


def test_differential_drive_with_non_parallel_axles_is_refused():
    _refused(
        BaseDetectionError,
        "wheels 'l' and 'r' have non-parallel axles [0.0, 1.0, 0.0] and [1.0, 0.0, 0.0]: not a differential drive",
        DifferentialDrive,
        [_wheel("l", 0, 0.2), _wheel("r", 0, -0.2, axis=(1, 0, 0), v=4)],
    )


def test_differential_drive_forward_has_a_positive_x_component():
    # axles along -y roll along -x: "forward" is turned to +x
    base = DifferentialDrive([_wheel("l", 0, 0.2, axis=(0, -1, 0)), _wheel("r", 0, -0.2, axis=(0, -1, 0), v=4)])
    assert np.allclose(base.forward, [1.0, 0.0]) and np.allclose(base.lateral, [0.0, 1.0])


_CORNERS = [(0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2)]


def _corner_wheels(axis=(0.0, 1.0, 0.0), radii=(0.1, 0.1, 0.1, 0.1)) -> list[Wheel]:
    names = ("fl", "fr", "rl", "rr")
    return [_wheel(n, x, y, axis, r, 3 + i) for i, (n, (x, y), r) in enumerate(zip(names, _CORNERS, radii))]


def test_mecanum_wheels_on_non_parallel_axles_are_refused():
    wheels = _corner_wheels()
    wheels[2] = _wheel("rl", -0.3, 0.2, axis=(1, 0, 0), v=5)
    _refused(
        BaseDetectionError,
        "a mecanum base needs parallel wheel axles: wheel 'rl' spins about [1.0, 0.0, 0.0], wheel 'fl' about "
        "[0.0, 1.0, 0.0] (base frame); pass the right base kind (base='omni' or 'swedish' for Swedish wheels on "
        "non-parallel axles)",
        mecanum_roller_angles,
        wheels,
    )


def test_common_forward_direction_has_a_positive_x_component():
    d, n = _common_axes(_corner_wheels(axis=(0, -1, 0)), "mecanum")
    assert np.allclose(d, [1.0, 0.0]) and np.allclose(n, [0.0, 1.0])


def test_mecanum_wheel_not_at_a_corner_is_refused():
    wheels = [*_corner_wheels(), _wheel("ml", 0.0, 0.2, v=7), _wheel("mr", 0.0, -0.2, v=8)]
    _refused(
        BaseDetectionError,
        "mecanum wheel 'ml' at (0, 0.2) m (forward, left of the wheels' centre) is not at a corner: its roller "
        "angle cannot be told from the X/O arrangement; pass roller_angle_deg={joint: angle} with base='swedish'",
        mecanum_roller_angles,
        wheels,
    )


def test_skid_steer_with_more_wheels_left_than_right_is_refused():
    wheels = [
        _wheel(n, x, y, v=3 + i)
        for i, (n, x, y) in enumerate([("fl", 0.25, 1.0), ("rl", -0.25, 1.0), ("fr", 0.25, -1.0), ("ml", 0.0, 1.0)])
    ]
    _refused(
        BaseDetectionError,
        "a skid-steered base needs as many wheels left as right of its centre line: fl +0.5 m left; rl +0.5 m "
        "left; fr -1.5 m left; ml +0.5 m left",
        SkidSteer,
        wheels,
    )


def test_skid_steer_wheels_of_one_side_with_different_radii_are_refused():
    _refused(
        BaseDetectionError,
        "skid-steer wheels 'fl' and 'rl' are on one side but would not turn together: lateral offsets 0.2 m and "
        "0.2 m, radii 0.1 m and 0.12 m (the same side's wheels need the same lateral offset and radius)",
        SkidSteer,
        _corner_wheels(radii=(0.1, 0.1, 0.12, 0.1)),
    )


# ------------------------------------------------------------------------- steered wheels
def test_steered_wheel_off_its_steer_axis_is_refused(tmp_path):
    text = (DATA / "tricycle_arm.urdf").read_text()
    old = '<origin xyz="0 0 0"/><axis xyz="0 1 0"/>'  # front_wheel_joint's origin in the fork
    assert text.count(old) == 1
    path = tmp_path / "offset_tricycle.urdf"
    path.write_text(text.replace(old, '<origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>'))
    _refused(
        BaseDetectionError,
        "steered wheel 'front_wheel_joint': its centre is 0.05 m from the axis of steer joint 'front_steer_joint'; "
        "mmdyn's steered bases need zero offset (fix the wheel joint's origin; a passive off-centred wheel is a "
        "caster: name its joints *caster*)",
        mmdyn.load,
        path,
        base="steered",
    )


def _steered(name: str, x: float, y: float, q: int) -> SteeredWheel:
    """A zero-offset steered wheel at (x, y) rolling along +x at β = 0, its revolute steer angle at q[q]."""
    return SteeredWheel(_wheel(f"{name}_wheel", x, y, v=10 + q), f"{name}_steer", q, 1, 20 + q, 1.0)


_AXLE = [_wheel("rl", 0.0, 0.25, v=3), _wheel("rr", 0.0, -0.25, v=4)]


def test_steered_base_with_two_steered_wheels_and_a_fixed_axle_is_refused():
    _refused(
        BaseDetectionError,
        "base='steered' (Campion (1,1)) takes one fixed axle and ONE steered wheel, got 2 steered "
        "(['a_steer', 'b_steer']); model an Ackermann pair as a bicycle (one steered wheel on the centre line), "
        "or use base='swerve' (steered wheels only)",
        SteeredBase,
        _AXLE,
        [_steered("a", 0.6, 0.2, 0), _steered("b", 0.6, -0.2, 1)],
    )


def test_steered_base_whose_fixed_wheels_are_not_on_one_axle_is_refused():
    _refused(
        BaseDetectionError,
        "fixed wheels 'rl' and 'rr' are not on one axle: a (1,1) steered base has one fixed axle; pass its wheels "
        "and the steered one (wheel_joints=[...])",
        SteeredBase,
        [_AXLE[0], _wheel("rr", 0.1, -0.25, v=4)],
        [_steered("front", 0.6, 0.0, 0)],
    )


def test_steered_wheel_on_the_fixed_axle_line_is_refused():
    _refused(
        BaseDetectionError,
        "steered wheel 'front_wheel' is on the fixed axle's line (wheelbase 0 m): its steering would not turn the "
        "base; it must be ahead of or behind the axle",
        SteeredBase,
        _AXLE,
        [_steered("front", 0.0, 0.0, 0)],
    )


def test_swerve_base_with_one_steered_wheel_is_refused():
    _refused(
        BaseDetectionError,
        "base='swerve' (Campion (1,2)) needs two or more steered wheels, got 1 (['a_steer']); a single steered "
        "wheel needs a fixed axle (base='steered')",
        SteeredBase,
        [],
        [_steered("a", 0.3, 0.0, 0)],
    )


def test_swerve_wheels_sharing_a_contact_point_are_refused():
    _refused(
        BaseDetectionError,
        "steered wheels ['a_steer', 'b_steer']: two share a contact point",
        SteeredBase,
        [],
        [_steered("a", 0.3, 0.2, 0), _steered("b", 0.3, 0.2, 1)],
    )


def _swerve(*xy: tuple[float, float]) -> SteeredBase:
    return SteeredBase([], [_steered(chr(ord("a") + k), x, y, k) for k, (x, y) in enumerate(xy)])


def test_swerve_curvature_through_the_reference_wheel_is_refused():
    base = _swerve((0.0, 0.0), (1.0, 0.0))
    _refused(
        BaseDetectionError,
        "swerve base: every axle passes through the reference wheel 'a_steer' (its ICR): the curvature κ is "
        "infinite, a singular configuration; steer away from it",
        base.S,
        np.array([0.0, np.pi / 2]),  # wheel b's axle (along x) passes through wheel a
    )


def test_swerve_close_leaves_a_wheel_at_the_icr_alone():
    base = _swerve((0.0, 0.0), (1.0, 0.0))
    q = np.array([np.pi / 2, 0.3])  # a rolls along +y turning about b's contact point (κ = -1)
    assert base.kappa(q) == pytest.approx(-1.0)
    assert np.array_equal(base.close(q), q)  # b's angle is undefined there: kept
    _refused(
        BaseDetectionError,
        "swerve base: the ICR is at steered wheel 'b_wheel''s contact point, where its steering angle is undefined "
        "(a singular configuration); steer away from it",
        base.S,
        q,
    )


def test_swerve_close_coordinates_revolute_steer_angles():
    base = _swerve((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))
    q = np.array([0.0, 0.3, 0.0])
    assert np.abs(base._coordination(q)).max() > 1e-3  # not coordinated
    closed = base.close(q)
    assert closed[0] == 0.0 and not np.allclose(closed, q)
    assert np.abs(base._coordination(closed)).max() < 1e-12


def test_swerve_straight_motion_has_no_icr():
    base = _swerve((0.0, 0.0), (1.0, 0.0), (1.0, 1.0))
    assert base.icr(np.zeros(3)) is None
    icr = base.icr(base.close(np.array([0.0, 0.3, 0.0])))
    assert icr is not None and np.all(np.isfinite(icr))


# ---------------------------------------------------------------------------- derivatives
class _ThetaMap:
    """A velocity map whose S depends on the tangent direction 0 only: ∂S/∂q_0 = ``block``."""

    constant = False

    def __init__(self, v_idx: list[int], block: np.ndarray) -> None:
        self.v_idx = np.array(v_idx)
        self.block = block

    def dS_dq(self, q):
        return {0: self.block}

    def dSdot_eta(self, q, eta):
        return {}, np.zeros((len(self.v_idx), self.block.shape[1]))


def test_two_maps_depending_on_one_coordinate_both_keep_their_blocks():
    # ∂S/∂q_0 is assembled from both maps' blocks: the second must not reset the first's
    der = ReducedDerivatives.__new__(ReducedDerivatives)
    der.nv, der.n_eta = 4, 2
    first, second = _ThetaMap([0, 1], np.array([[1.0], [2.0]])), _ThetaMap([2, 3], np.array([[3.0], [4.0]]))
    der._varying = [(first, np.array([0])), (second, np.array([1]))]
    dS, dc_dq, dc_deta = der.S_derivatives(np.zeros(4), np.zeros(2))
    assert list(dS) == [0]
    assert np.array_equal(dS[0], [[1.0, 0.0], [2.0, 0.0], [0.0, 3.0], [0.0, 4.0]])
    assert not dc_dq.any() and not dc_deta.any()


def test_the_steered_law_refuses_a_base_origin_off_the_fixed_axle(tmp_path):
    """mmdyn.control.steered tracks the base origin as the fixed axle's point: a tricycle whose
    rear axle is 0.1 m behind the base origin loads as a steered base, but its law is refused
    naming the offset."""
    from mmdyn.control.steered import steered_geometry
    from mmdyn.exceptions import MmdynError

    text = (DATA / "tricycle_arm.urdf").read_text()
    for y in ("0.25", "-0.25"):
        old = f'<origin xyz="0 {y} 0.12"/>'
        assert text.count(old) == 1
        text = text.replace(old, f'<origin xyz="-0.1 {y} 0.12"/>')
    path = tmp_path / "axle_behind.urdf"
    path.write_text(text)
    robot = mmdyn.load(path, base="steered")
    steered_geometry(mmdyn.load(DATA / "tricycle_arm.urdf", base="steered"))  # the control: accepted
    with pytest.raises(MmdynError, match=r"must roll along the base x axis with the origin on its line \(it rolls "
                       r"along \[1\.0, 0\.0\], -0\.1 m ahead of the origin\)"):  # fmt: skip
        steered_geometry(robot)
