"""Base kinds: Swedish (omni 90°, mecanum 45° X/O, any γ), skid-steer (ICR model), planar.

For each kind — TIAGo Pro (example-robot-data) with ``base="mecanum"``/``"mecanum_o"``, the
omni paper's robot through the Swedish block, a generic Swedish base, the Husky-like
``tests/data/skid_arm.urdf`` with ``base="skid"`` (two ICR offsets) and ``base="planar"`` —
at seeded random states:

* D̄ symmetric (1e-12 relative) and positive definite;  A S = 0 (1e-12);
* every wheel's contact-point velocity, from Pinocchio's joint velocities
  (``forwardKinematics`` + ``getVelocity``, LOCAL_WORLD_ALIGNED, contact point r below the
  wheel centre), vanishes along the constrained directions (1e-12 of the state's speed):
  Swedish wheels along the roller axis ``u = cos γ a + sin γ d``; skid-steer wheels along
  their rolling direction, and sideways they slip at exactly the ICR model's ``ω (s_i - c)``;
* unforced RK4 motion (tree coordinates, as ``tests/test_reduction.py``) conserves
  T + V: halving dt divides the drift by 16 (accepted: 11 to 22);
* the compiled path equals the numpy one (1e-10), analytic derivatives equal manifold
  finite differences (1e-6, the stencil of ``tests/test_derivatives.py``);
* mecanum S equals the textbook inverse kinematics (convention in
  :func:`mmdyn.reduction.wheels.mecanum_roller_angles`), skid S equals Kozłowski–Pazderski's;
* the omni paper's base through :class:`SwedishDrive` (γ = 90°) equals today's
  :class:`OmniDrive` (D̄, C̄η, Ḡ, P: ≤ 1e-12).

Then the bad inputs: four wheels and no kind, non-coaxial differential wheels,
inconsistent mecanum angles, a wheel joint that does not exist, and the rest.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.reduction import OmniDrive, PlanarBase, SkidSteer, SwedishDrive

from .helpers import energy_drift, random_states, rel_err

DATA = Path(__file__).parent / "data"
SKID = DATA / "skid_arm.urdf"


def _erd_urdf(sub: str, urdf: str) -> Path:
    from example_robot_data.robots_loader import getModelPath

    robots = Path(getModelPath(sub)).resolve()
    return robots / sub / urdf


TIAGO_PRO = _erd_urdf("tiago_pro_description", "robots/tiago_pro.urdf")  # the file: no base default

CASES = {
    "tiago_pro-mecanum": ("tiago_pro", dict(base="mecanum")),
    "tiago_pro-mecanum-body": ("tiago_pro", dict(base="mecanum", base_velocity="body")),
    "tiago_pro-mecanum_o": ("tiago_pro", dict(base="mecanum_o")),
    "omni-swedish90": ("omni", dict(base="swedish", roller_angle_deg=90.0)),
    "omni-swedish": (
        "omni",
        dict(base="swedish", roller_angle_deg={"wheel1_joint": 60.0, "wheel2_joint": -75.0, "wheel3_joint": 120.0}),
    ),
    "skid": (SKID, dict(base="skid")),
    "skid-icr": (SKID, dict(base="skid", icr_offset=0.12)),
    "skid-planar": (SKID, dict(base="planar")),
    "omni-planar-body": ("omni", dict(base="planar", base_velocity="body")),
}


@pytest.fixture(scope="module")
def kinds():
    return {key: mmdyn.load(robot, **kw) for key, (robot, kw) in CASES.items()}


@pytest.fixture(params=list(CASES), scope="module")
def kind(request, kinds):
    return kinds[request.param]


# ---------------------------------------------------------------------------- the map itself


def test_Dbar_is_symmetric_positive_definite_and_A_S_vanishes(kind):
    for q, eta in random_states(kind, 5, seed=1):
        t = kind.reduced(q, eta)
        assert np.abs(t.D - t.D.T).max() <= 1e-12 * np.abs(t.D).max()
        assert np.linalg.eigvalsh(t.D)[0] > 0
        assert np.abs(kind.A(q) @ kind.S(q)).max(initial=0.0) < 1e-12
        assert np.linalg.matrix_rank(kind.S(q)) == kind.n_eta


def _contact_velocities(robot, q, eta):
    """Each wheel's (contact-point velocity, base rotation): from Pinocchio's joint velocities."""
    model = robot.model
    data = model.createData()
    v = robot.v(q, eta)
    pin.forwardKinematics(model, data, q, v)
    R = data.oMi[1].rotation
    out = []
    for w in robot.wheels:
        j = model.getJointId(w.joint)
        vel = pin.getVelocity(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        centre = data.oMi[j].translation
        # the wheel centre is w.radius above the ground (the root frame's plane)
        assert abs(centre[2] - w.radius) < 1e-9
        out.append(vel.linear + np.cross(vel.angular, [0.0, 0.0, -w.radius]))
    return out, R, v


def test_swedish_contact_points_do_not_move_along_the_roller_axis(kinds):
    for key in ("tiago_pro-mecanum", "tiago_pro-mecanum_o", "omni-swedish90", "omni-swedish"):
        robot = kinds[key]
        bm = robot.base_map
        assert isinstance(bm, SwedishDrive)
        U = bm.roller_axes()
        for q, eta in random_states(robot, 5, seed=2):
            vcs, R, v = _contact_velocities(robot, q, eta)
            speed = max(1.0, np.abs(v).max())
            for vc, u, w, g in zip(vcs, U, robot.wheels, bm.roller_angles_deg):
                u_world = R @ np.array([u[0], u[1], 0.0])
                # the roller axis is what the docstring says, from the joint axis and γ
                a, d = w.axis, np.array([*w.direction, 0.0])
                assert np.allclose(u_world, R @ (np.cos(np.radians(g)) * a + np.sin(np.radians(g)) * d), atol=1e-12)
                assert abs(u_world @ vc) < 1e-12 * speed, (key, w.joint)
                assert abs(vc[2]) < 1e-12 * speed
            # and the contact velocities are not all zero: the rollers do turn
            if np.abs(eta[:3]).max() > 0.1 and key != "omni-swedish90":
                assert max(np.linalg.norm(vc) for vc in vcs) > 1e-6


def test_skid_wheels_roll_without_longitudinal_slip_and_slip_sideways_as_the_icr_model_says(kinds):
    for key in ("skid", "skid-icr"):
        robot = kinds[key]
        bm = robot.base_map
        assert isinstance(bm, SkidSteer)
        d0 = np.array([*bm.forward, 0.0])
        n0 = np.array([*bm.lateral, 0.0])
        assert bm.icr_line == pytest.approx(0.12 if key == "skid-icr" else 0.0, abs=1e-15)
        for q, eta in random_states(robot, 5, seed=3):
            vcs, R, v = _contact_velocities(robot, q, eta)
            speed = max(1.0, np.abs(v).max())
            omega = v[2]
            for vc, w in zip(vcs, robot.wheels):
                d_world = R @ np.array([*w.direction, 0.0])
                assert abs(d_world @ vc) < 1e-12 * speed, w.joint  # no longitudinal slip
                lateral = (R @ n0) @ vc
                assert abs(lateral - omega * (w.position @ d0 - bm.icr_line)) < 1e-12 * speed
            # the base point on the ICR line has no lateral velocity (K&P's v_y + x_ICR ω = 0)
            data = robot.model.createData()
            pin.forwardKinematics(robot.model, data, q, v)
            base = pin.getVelocity(robot.model, data, 1, pin.ReferenceFrame.LOCAL)
            p = bm.icr_line * d0
            assert abs(n0 @ (base.linear + np.cross(base.angular, p))) < 1e-12 * speed
            # same-side wheels turn together
            rates = dict(zip(robot.wheel_joints, v[[w.v_index for w in robot.wheels]]))
            sign = {w.joint: np.sign(w.axis @ np.array([0.0, 1.0, 0.0])) for w in robot.wheels}
            for side in (bm.left, bm.right):
                vals = [rates[n] * sign[n] for n in side]
                assert np.ptp(vals) < 1e-12 * speed


def test_skid_S_is_kozlowski_pazderski(kinds):
    robot = kinds["skid-icr"]
    S = robot.S(robot.neutral())
    x_icr = 0.12
    # base twist: (v_x, v_y, ω) = (v, -x_ICR ω, ω)
    assert np.allclose(S[:3, :2], [[1, 0], [0, -x_icr], [0, 1]], atol=1e-15)
    for w in robot.wheels:
        sign = np.sign(w.axis[1])  # the rear right axle points -y in this URDF
        # r θ̇ = v - y_i ω (longitudinal velocity of the wheel centre)
        want = sign * np.array([1.0, -w.position[1]]) / w.radius
        assert np.allclose(S[w.v_index, :2], want, atol=1e-14), w.joint


def test_mecanum_S_is_the_textbook_inverse_kinematics(kinds):
    """X arrangement, spin positive when the wheel rolls forward (axles +y on TIAGo Pro):
    r ω_FL = v_x - v_y - (l_x + l_y) ω, r ω_FR = v_x + v_y + (l_x + l_y) ω,
    r ω_RL = v_x + v_y - (l_x + l_y) ω, r ω_RR = v_x - v_y + (l_x + l_y) ω;  O: l_x - l_y, signs of v_y flipped."""
    for key, arr in (("tiago_pro-mecanum-body", "X"), ("tiago_pro-mecanum_o", "O")):
        robot = kinds[key]
        assert robot.base_map.arrangement == arr
        q = robot.neutral()
        S = robot.S(q)
        if key == "tiago_pro-mecanum_o":  # world-frame η_b: at θ = 0 it is the body twist
            assert robot.base_map.frame == "world"
        lx, ly = 0.244, 0.223175
        r = 0.0762
        want = {
            "X": {
                "front_left": [1, -1, -(lx + ly)],
                "front_right": [1, 1, lx + ly],
                "rear_left": [1, 1, -(lx + ly)],
                "rear_right": [1, -1, lx + ly],
            },
            "O": {
                "front_left": [1, 1, lx - ly],
                "front_right": [1, -1, -(lx - ly)],
                "rear_left": [1, -1, lx - ly],
                "rear_right": [1, 1, -(lx - ly)],
            },
        }[arr]
        for w in robot.wheels:
            assert np.allclose(w.axis, [0, 1, 0], atol=1e-12)
            corner = w.joint.replace("wheel_", "").replace("_joint", "")
            assert np.allclose(S[w.v_index, :3], np.array(want[corner]) / r, atol=1e-12), (key, w.joint)
    # rotating the base: world-frame columns are the body ones through R(θ)ᵀ
    robot = kinds["tiago_pro-mecanum"]
    body = kinds["tiago_pro-mecanum-body"]
    th = 0.7
    q = robot.configuration(theta=th)
    Rt = np.array([[np.cos(th), np.sin(th), 0], [-np.sin(th), np.cos(th), 0], [0, 0, 1]])
    assert np.allclose(robot.S(q)[:, :3], body.S(q)[:, :3] @ Rt, atol=1e-14)


def test_planar_base_is_driven_by_body_frame_forces(kinds):
    for key in ("skid-planar", "omni-planar-body"):
        robot = kinds[key]
        assert isinstance(robot.base_map, PlanarBase) and robot.wheels == ()
        assert robot.actuator_names[:3] == PlanarBase.ACTUATORS
        assert np.array_equal(robot.B[:3, :3], np.eye(3))
        q, eta = random_states(robot, 1, seed=4)[0]
        th = np.arctan2(q[3], q[2])
        P = robot.reduced(q, eta).P
        R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
        # world-frame η_b = [ẋ, ẏ, θ̇]: the body force F does the work (R F)·(ẋ, ẏ)
        assert np.allclose(P[:3, :3], R if robot.base_map.frame == "world" else np.eye(3), atol=1e-14)
        # τ on the base actuators is the body-frame wrench on the base body: Pinocchio's ABA
        # with that external force (joint 1's local frame) and no joint torque gives S η̇ + Ṡη
        # (on the tree without loops: the omni arm's parallelogram is not a tree)
        if robot.coupling is not None:
            continue
        tau = np.zeros(robot.nu)
        tau[:3] = [3.0, -2.0, 0.5]
        fext = [pin.Force.Zero() for _ in range(robot.model.njoints)]
        fext[1] = pin.Force(np.array([3.0, -2.0, 0.0]), np.array([0.0, 0.0, 0.5]))
        v = robot.v(q, eta)
        a_tree = pin.aba(robot.model, robot.model.createData(), q, v, np.zeros(robot.nv), fext)
        a_red = robot.S(q) @ robot.eta_dot(q, eta, tau) + robot.Sdot_eta(q, eta)
        assert rel_err(a_red, a_tree) < 1e-9
        # the former wheels are independent joints driven by their own actuators
        former = [n for n in robot.joint_names if "wheel" in n]
        assert former and set(former) <= set(robot.independent_joints) and set(former) <= set(robot.actuator_names)
        assert robot.info()["unused_wheel_like_joints"] == former
    info = kinds["skid-planar"].info()
    assert "body-frame force" in info["base"]["actuation"]
    assert all(j["role"] == "independent" for j in info["joints"])


# ---------------------------------------------------------------------------- dynamics


ENERGY = {  # (t_end, dt): dt large enough that the RK4 error is above round-off
    "tiago_pro-mecanum": (0.2, 0.01),
    "omni-swedish": (0.5, 0.02),
    "skid": (0.5, 0.02),
    "skid-icr": (0.5, 0.02),
    "skid-planar": (0.5, 0.02),
}


@pytest.mark.parametrize("key", list(ENERGY))
def test_unforced_motion_conserves_energy_to_fourth_order(kinds, key):
    robot = kinds[key]
    q0, eta0 = random_states(robot, 1, seed=5, velocity_scale=0.5)[0]
    t_end, dt = ENERGY[key]
    e1 = energy_drift(robot, q0, eta0, t_end, dt)
    e2 = energy_drift(robot, q0, eta0, t_end, dt / 2)
    assert e1 < 1e-3
    assert 11.0 < e1 / e2 < 22.0, (e1, e2)


def test_compiled_path_covers_the_new_kinds_and_equals_numpy(kinds):
    from mmdyn.reduction import ReducedDynamics

    for key, robot in kinds.items():
        assert robot.dynamics.fast is not None, key
        generic = ReducedDynamics(robot.model, robot.reduction, robot.B, generic=True)
        rng = np.random.default_rng(6)
        for q, eta in random_states(robot, 3, seed=6):
            tau = rng.standard_normal(robot.nu)
            a, b = robot.eta_dot(q, eta, tau), generic.eta_dot(q, eta, tau)
            assert rel_err(a, b) < 1e-10, key


EPS_Q, EPS_ETA, EPS_TAU = 1e-3, 1e-1, 1e-2


def _fd(robot, q, eta, tau, f):
    model = robot.model

    def dq(e):
        fq = [f(pin.integrate(model, q, k * EPS_Q * e), eta, tau) for k in (2, 1, -1, -2)]
        return (8.0 * (fq[1] - fq[2]) - (fq[0] - fq[3])) / (12.0 * EPS_Q)

    Jq = np.column_stack([dq(e) for e in np.eye(model.nv)])
    Je = np.column_stack(
        [(f(q, eta + EPS_ETA * e, tau) - f(q, eta - EPS_ETA * e, tau)) / (2 * EPS_ETA) for e in np.eye(robot.n_eta)]
    )
    Jt = np.column_stack(
        [(f(q, eta, tau + EPS_TAU * e) - f(q, eta, tau - EPS_TAU * e)) / (2 * EPS_TAU) for e in np.eye(robot.nu)]
    )
    return Jq, Je, Jt


def _rel(J, J_fd):
    return float(np.abs(J - J_fd).max() / max(1.0, np.abs(J_fd).max()))


@pytest.mark.parametrize("key", ["omni-swedish", "skid-icr", "skid-planar", "tiago_pro-mecanum"])
@pytest.mark.parametrize("generic", [False, True])
def test_analytic_derivatives_match_finite_differences(kinds, key, generic):
    from mmdyn.reduction import ReducedDerivatives

    robot = kinds[key]
    deriv = ReducedDerivatives(robot.dynamics, generic=generic)
    # the new maps have analytic dS/dq and d(Ṡη): no finite-difference fallback
    assert robot.base_map.dS_dq(robot.neutral()) is not None
    assert robot.base_map.dSdot_eta(robot.neutral(), np.zeros(robot.base_map.n_eta)) is not None
    rng = np.random.default_rng(7)
    f = robot.dynamics.eta_dot
    for q, eta in random_states(robot, 2, seed=7, velocity_scale=0.5):
        tau = rng.standard_normal(robot.nu)
        out = deriv(q, eta, tau)
        Jq, Je, Jt = _fd(robot, q, eta, tau, f)
        assert _rel(out.dq, Jq) < 1e-6 and _rel(out.deta, Je) < 1e-6 and _rel(out.dtau, Jt) < 1e-6, key


def test_omni_paper_base_through_the_swedish_block_is_unchanged(kinds):
    omni = mmdyn.load("omni")
    sw = kinds["omni-swedish90"]
    assert type(omni.base_map) is OmniDrive and isinstance(sw.base_map, SwedishDrive)
    assert np.array_equal(omni.base_map.A_bar, sw.base_map.A_bar)
    rng = np.random.default_rng(8)
    for q, eta in random_states(omni, 10, seed=8):
        a, b = omni.reduced(q, eta), sw.reduced(q, eta)
        for name in ("D", "Ceta", "G", "P", "S", "Sdot_eta"):
            x, y = getattr(a, name), getattr(b, name)
            assert np.abs(x - y).max() <= 1e-12 * max(1.0, np.abs(x).max()), name
        tau = rng.standard_normal(omni.nu)
        assert rel_err(sw.eta_dot(q, eta, tau), omni.eta_dot(q, eta, tau)) <= 1e-12


def test_omni_drive_numbers_are_todays(kinds):
    """OmniDrive's Ā and S from the paper's formula (eq. 20-21), written out here."""
    omni = mmdyn.load("omni")
    cols = []
    for w in omni.wheels:
        d = np.cross(w.axis, [0, 0, 1])[:2]
        d = d / np.linalg.norm(d)
        cols.append([d[0], d[1], w.position[0] * d[1] - w.position[1] * d[0]])
    A_bar = np.array(cols).T
    assert np.array_equal(omni.base_map.A_bar, A_bar)
    q = omni.configuration(theta=0.3)
    th = 0.3
    Rt = np.array([[np.cos(th), np.sin(th), 0], [-np.sin(th), np.cos(th), 0], [0, 0, 1]])
    W = np.diag(1 / np.array([w.radius for w in omni.wheels])) @ A_bar.T
    S = omni.S(q)
    assert np.allclose(S[:3, :3], Rt, atol=1e-15)
    assert np.allclose(S[[w.v_index for w in omni.wheels], :3], W @ Rt, atol=1e-15)


def test_info_explains_each_kind(kinds):
    info = kinds["tiago_pro-mecanum"].info()
    assert info["base"]["kind"] == "mecanum" and info["base"]["arrangement"] == "X"
    assert "base='mecanum'" in info["base"]["found"]
    assert sorted(info["base"]["roller_angles_deg"]) == [-45.0, -45.0, 45.0, 45.0]
    roles = {j["name"]: j["role"] for j in info["joints"]}
    assert roles["wheel_front_left_joint"] == "Swedish wheel, roller angle -45° (follows η)"
    assert roles["arm_left_1_joint"] == "independent"
    info = kinds["skid-icr"].info()
    assert info["base"]["kind"] == "skid" and info["base"]["icr_offset_m"] == 0.12
    assert "Kozłowski–Pazderski" in info["base"]["model"]
    roles = {j["name"]: j["role"] for j in info["joints"]}
    assert roles["rear_right_wheel_joint"].startswith("skid-steer wheel, right side")


def test_cli_base_options(capsys):
    from mmdyn.cli import main

    assert main(["info", str(SKID), "--base", "skid", "--icr-offset", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "base: skid" in out and "Kozłowski–Pazderski" in out
    assert main(["info", "tiago_pro", "--base", "mecanum"]) == 0
    out = capsys.readouterr().out
    assert "X arrangement" in out and "roller -45°" in out
    assert (
        main(
            [
                "info",
                "omni",
                "--base",
                "swedish",
                "--roller-angle-deg",
                "wheel1_joint=60,wheel2_joint=-75,wheel3_joint=120",
            ]
        )
        == 0
    )
    assert "roller 120°" in capsys.readouterr().out
    assert main(["info", str(SKID)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--base KIND" in err and "'skid'" in err


def test_mmdyn_base_element_declares_the_kind(tmp_path):
    text = SKID.read_text().replace(
        '<robot name="skid_arm">',
        '<robot name="skid_arm" xmlns:mmdyn="urn:mmdyn:urdf">\n  <mmdyn:base type="skid" icr_offset="0.05" '
        'wheels="front_left_wheel_joint front_right_wheel_joint rear_left_wheel_joint rear_right_wheel_joint"/>',
    )
    path = tmp_path / "skid_declared.urdf"
    path.write_text(text)
    robot = mmdyn.load(path)
    assert robot.base_kind == "skid" and robot.base_map.icr_offset == 0.05
    assert "<mmdyn:base type='skid'>" in robot.base_detection
    path.write_text(text.replace('type="skid" icr_offset="0.05"', 'type="mecanum" roller_angles_deg="-45 45 45 -45"'))
    robot = mmdyn.load(path)
    assert robot.base_kind == "mecanum" and robot.base_map.arrangement == "X"
    path.write_text(text.replace('type="skid"', 'type="tank"'))
    with pytest.raises(mmdyn.DescriptionError, match="type must be one of differential, skid"):
        mmdyn.load(path)


# ---------------------------------------------------------------------------- bad input


def test_four_wheels_and_no_kind_lists_the_kinds_and_the_flag():
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(SKID)
    msg = str(err.value)
    for word in (
        "4 wheel joints",
        "front_left_wheel_joint",
        "base=KIND",
        "--base KIND",
        "'skid'",
        "'mecanum'",
        "'omni'",
        "'swedish'",
        "'planar'",
        "<mmdyn:base",
    ):
        assert word in msg, word
    with pytest.raises(mmdyn.BaseDetectionError, match="does not say which kind"):
        mmdyn.load(TIAGO_PRO)
    with pytest.raises(mmdyn.BaseDetectionError, match="is not a base kind; use one of 'differential', 'skid'"):
        mmdyn.load(SKID, base="tank")


def test_non_coaxial_differential_wheels_name_the_joints_and_the_offsets():
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load(SKID, base="differential", wheel_joints=["front_left_wheel_joint", "rear_right_wheel_joint"])
    msg = str(err.value)
    assert "'front_left_wheel_joint' and 'rear_right_wheel_joint' are not on a common axle" in msg
    assert "0.256 m and -0.256 m" in msg and "base='skid'" in msg


def test_inconsistent_mecanum_angles_name_the_wheel_and_its_geometry():
    angles = {
        "wheel_front_left_joint": -45,
        "wheel_front_right_joint": 45,
        "wheel_rear_left_joint": 45,
        "wheel_rear_right_joint": 45,
    }
    with pytest.raises(mmdyn.BaseDetectionError) as err:
        mmdyn.load("tiago_pro", base="mecanum", roller_angle_deg=angles)
    msg = str(err.value)
    assert "inconsistent mecanum roller angles" in msg
    assert "wheel_rear_right_joint at (-0.244, -0.223175) m has γ = 45°, the X arrangement needs -45°" in msg
    # the same angle on every wheel: neither X nor O
    with pytest.raises(mmdyn.BaseDetectionError, match="fit neither the X nor the O"):
        mmdyn.load("tiago_pro", base="mecanum", roller_angle_deg=45)
    # γ and γ ± 180° are the same roller line; the O angles given with base="mecanum" are an O base
    robot = mmdyn.load(
        "tiago_pro",
        base="mecanum",
        roller_angle_deg={k: v + 180 for k, v in angles.items() if k != "wheel_rear_right_joint"}
        | {"wheel_rear_right_joint": 135},
    )
    assert robot.base_map.arrangement == "X"
    # a square O base cannot turn: a rank error that shows the geometry and the fix
    omni = mmdyn.load("omni")
    wheels = list(omni.wheels)
    from mmdyn.reduction.wheels import Wheel

    square = [
        Wheel(f"w{i}", wheels[0].v_index, np.array([sx * 0.2, sy * 0.2, 0.05]), np.array([0, 1.0, 0]), 0.05)
        for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    from mmdyn.reduction import mecanum_roller_angles

    with pytest.raises(mmdyn.BaseDetectionError, match=r"rank < 3.*w0 at \[0.2, 0.2\] m, γ = 45°.*O arrangement"):
        SwedishDrive(square, mecanum_roller_angles(square, "O"), kind="mecanum")
    # and the X one can
    SwedishDrive(square, mecanum_roller_angles(square, "X"), kind="mecanum")


def test_a_wheel_joint_that_does_not_exist_is_named():
    with pytest.raises(mmdyn.JointNotFoundError) as err:
        mmdyn.load(
            SKID,
            base="skid",
            wheel_joints=[
                "front_left_wheel_joint",
                "front_right_wheel_joint",
                "rear_left_wheel_joint",
                "rear_rigth_wheel_joint",
            ],
        )
    msg = str(err.value)
    assert "no wheel joint named 'rear_rigth_wheel_joint'" in msg and "Did you mean 'rear_right_wheel_joint'" in msg


def test_wheels_that_do_not_fit_the_kind():
    # skid: an odd number of wheels; wheels of one side that would not turn together
    with pytest.raises(mmdyn.BaseDetectionError, match="even number ≥ 4 of wheels"):
        mmdyn.load(
            SKID,
            base="skid",
            wheel_joints=["front_left_wheel_joint", "front_right_wheel_joint", "rear_left_wheel_joint"],
        )
    text = SKID.read_text().replace('xyz="-0.256 0.2854 0.1651"', 'xyz="-0.256 0.3 0.1651"')
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "skew.urdf"
        path.write_text(text)
        with pytest.raises(
            mmdyn.BaseDetectionError,
            match="'front_left_wheel_joint' and 'rear_left_wheel_joint' are on one side but would not "
            "turn together: lateral offsets 0.28175 m and 0.29635 m",
        ):
            mmdyn.load(path, base="skid")
    with pytest.raises(mmdyn.BaseDetectionError, match="within the wheelbase, \\[-0.256, 0.256\\] m"):
        mmdyn.load(SKID, base="skid", icr_offset=0.3)
    # mecanum: three wheels; wheels not at the corners
    with pytest.raises(mmdyn.BaseDetectionError, match="mecanum base needs 4"):
        mmdyn.load("omni", base="mecanum")
    # swedish without angles; a 0° roller; options of another kind
    with pytest.raises(mmdyn.BaseDetectionError, match="needs the wheels' roller angles: pass roller_angle_deg"):
        mmdyn.load("omni", base="swedish")
    with pytest.raises(mmdyn.BaseDetectionError, match="roller angle 0.0° is not a Swedish wheel's"):
        mmdyn.load("omni", base="swedish", roller_angle_deg=0.0)
    with pytest.raises(mmdyn.BaseDetectionError, match="icr_offset applies to skid-steered bases"):
        mmdyn.load("tiago_pro", base="mecanum", icr_offset=0.1)
    with pytest.raises(mmdyn.BaseDetectionError, match="roller_angle_deg applies to Swedish wheels"):
        mmdyn.load(SKID, base="skid", roller_angle_deg=45)
    with pytest.raises(mmdyn.BaseDetectionError, match="base='planar' has no wheels"):
        mmdyn.load(SKID, base="planar", wheel_joints=["front_left_wheel_joint"])
    # a wheel named twice (four names for omni's three wheels) is refused before the axles are looked at
    with pytest.raises(mmdyn.BaseDetectionError, match="'wheel1_joint' named more than once"):
        mmdyn.load("omni", base="skid", wheel_joints=["wheel1_joint", "wheel2_joint", "wheel3_joint", "wheel1_joint"])


def test_erd_pr2_loads_as_a_planar_base():
    """erd's PR2 has its casters fixed (their transmissions drive nothing): base="planar"."""
    with pytest.warns(mmdyn.MmdynWarning, match="sensor_mount_link: triangle inequality"):  # erd's own inertias
        # the joints' <dynamics> friction off, as the built-ins load (it is a passive force the compiled path lacks)
        robot = mmdyn.load(
            _erd_urdf("pr2_description", "urdf/pr2.urdf"), base="planar", joint_damping=False, joint_friction=False
        )
    assert robot.base_kind == "planar" and robot.wheels == ()
    assert "fl_caster_rotation_joint" in robot.ignored_transmissions
    assert robot.actuator_names[:3] == PlanarBase.ACTUATORS
    assert robot.dynamics.fast is not None
    for q, eta in random_states(robot, 3, seed=9):
        t = robot.reduced(q, eta)
        assert np.abs(t.D - t.D.T).max() <= 1e-12 * np.abs(t.D).max()
        assert np.linalg.eigvalsh(t.D)[0] > 0
    assert robot.info()["ignored_transmissions"][0]["joint"] == "fl_caster_rotation_joint"


def test_wheels_left_out_of_the_base_are_warned_about():
    """The issue's Husky case: two of four wheels named — the other two would silently be free joints."""
    with pytest.warns(
        mmdyn.MmdynWarning,
        match=r"joints \['rear_left_wheel_joint', 'rear_right_wheel_joint'\] look "
        r"like wheels .*base='skid'",
    ):
        robot = mmdyn.load(
            SKID, base="differential", wheel_joints=["front_left_wheel_joint", "front_right_wheel_joint"]
        )
    assert robot.unused_wheel_like == ("rear_left_wheel_joint", "rear_right_wheel_joint")
