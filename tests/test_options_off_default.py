"""Options off their defaults, each test asserting an effect the default would not show (issue 28).

* the generic controllers' gains (``HolonomicComputedTorque(kp=, kd=)``, ``ArmLeaderFollower
  (base_kp=, base_k=, arm_kp=, arm_kd=)``), a distinct value per gain name and per coordinate:
  raising one gain by δ changes the acceleration by exactly δ × the error term that gain
  multiplies (computed here from the law's own ``errors``), in the compiled kernel and in the
  plain reference — a gain written into another's slot moves another entry, or by another term;
* the output folder's stale-temp-file rule (:mod:`mmdyn.io`): only a recorded name of the exact
  pattern ``.NAME.XXXXXXXX.tmp`` (8 of ``[a-z0-9_]``) is removed; a user's file of a near name
  that a (hostile or stale) manifest records survives;
* the sandbox's rules against the less obvious attacks: a single ``_`` (name and attribute),
  an exponent under the cap whose result is over it, a negative base, a shift, a sibling folder
  sharing the package's prefix (``/pkg`` vs ``/pkg-evil``) for the stub root, the package index
  and the child's allowed roots;
* ``mmdyn.load``'s options: ``wheel_radius`` per wheel, ``icr_offset``, ``armature`` and the
  suspension's stiffness and damping per joint, ``ee_frame``, ``casters="lock"``,
  ``joint_order``, ``actuators`` with ``allow_underactuated``, ``lock_joints`` at a value;
* the MPC's torque-box check on a NEGATIVE gravity torque (both signs, limits just under and
  over), and its feed-forward memo node by node at control times between the memo's points.
"""

from __future__ import annotations

import ast
import json
import math

import numpy as np
import pinocchio as pin
import pytest

from mmdyn import io
from mmdyn.control import ArmLeaderFollower, Controller, HolonomicComputedTorque
from mmdyn.control.generic import holonomic_reference, leader_follower_reference
from mmdyn.description import sandbox
from mmdyn.description.packages import PackageIndex
from mmdyn.description.sandbox import MAX_INT_BITS, RestrictedError, restricted_eval
from mmdyn.exceptions import ForeignFilesError
from mmdyn.trajectories import Harmonic
from mmdyn.trajectories.planar import Lemniscate

from .helpers import random_states
from .test_zoo import robot_of

PATH = Lemniscate((0.0, 0.0), 1.5, 0.4)
DELTA = 0.37


def _arm(n):
    return [Harmonic.sin(0.3 + 0.1 * j, 0.5 + 0.2 * j, 0.1 * j) for j in range(n)]


def _both(law, t, q, eta):
    """(compiled kernel, plain reference) accelerations."""
    return Controller.acceleration(law, t, q, eta), law.reference_acceleration(t, q, eta)


# ---------------------------------------------------------------------------- gains
def test_holonomic_gains_each_act_on_their_own_coordinate_and_error():
    robot = robot_of("omni_turret")  # world-frame η, a continuous and a prismatic arm joint
    n = robot.n_eta
    ref = holonomic_reference(PATH, _arm(n - 3), theta=Harmonic.sin(0.4, 0.6))
    kp, kd = 1.0 + 0.13 * np.arange(n), 2.3 + 0.29 * np.arange(n)  # all 2n distinct
    base = HolonomicComputedTorque(robot, ref, kp=kp, kd=kd)
    ((q, eta),) = random_states(robot, 1, seed=2801)
    t = 1.7
    err = base.errors(t, q, eta)
    a0 = _both(base, t, q, eta)
    for name, gains, term in (("kp", kp, err["e"]), ("kd", kd, err["edot"])):
        for i in range(n):
            bumped = gains.copy()
            bumped[i] += DELTA
            kw = {"kp": kp, "kd": kd, name: bumped}
            law = HolonomicComputedTorque(robot, ref, **kw)
            want = np.zeros(n)
            want[i] = DELTA * term[i]
            assert abs(term[i]) > 1e-3  # the state has an error there: the bump shows
            for a, b in zip(_both(law, t, q, eta), a0):
                np.testing.assert_allclose(a - b, want, rtol=0, atol=1e-12, err_msg=f"{name}[{i}]")


def test_leader_follower_gains_each_act_on_their_own_term():
    robot = robot_of("diff_two_arms")  # a continuous and a prismatic arm joint
    n = robot.n_eta
    ref = leader_follower_reference(PATH, _arm(n - 2))
    gains = {
        "base_kp": np.array([41.0, 59.0]),
        "base_k": np.array([31.0, 17.0, 153.0]),
        "arm_kp": np.array([101.0, 203.0, 307.0]),
        "arm_kd": np.array([19.0, 23.0, 29.0]),
    }
    base = ArmLeaderFollower(robot, ref, **gains)
    ((q, eta),) = random_states(robot, 1, seed=2802)
    t = 2.3
    e = base.errors(t, q, eta)
    er, e_eta, e_phi = e["e_r"], e["e_eta"], e["e_phi"]
    v_d = float(ref(t).eta[0])
    sinc = math.sin(er[2]) / er[2]
    # (gain name, entry) -> (η entry it moves, the error term it multiplies)
    terms = {("base_kp", 0): (0, e_eta[0]), ("base_kp", 1): (1, e_eta[1]), ("base_k", 0): (0, er[0]),
             ("base_k", 1): (1, v_d * sinc * er[1]), ("base_k", 2): (1, er[2])}  # fmt: skip
    for j in range(n - 2):
        terms[("arm_kp", j)] = (2 + j, e_phi[j])
        terms[("arm_kd", j)] = (2 + j, e_eta[2 + j])
    a0 = _both(base, t, q, eta)
    for (name, i), (row, term) in terms.items():
        bumped = gains[name].copy()
        bumped[i] += DELTA
        law = ArmLeaderFollower(robot, ref, **{**gains, name: bumped})
        want = np.zeros(n)
        want[row] = DELTA * term
        assert abs(term) > 1e-4, (name, i)
        for a, b in zip(_both(law, t, q, eta), a0):
            np.testing.assert_allclose(a - b, want, rtol=0, atol=1e-9, err_msg=f"{name}[{i}]")


# ---------------------------------------------------------------------------- temp-file names
NEAR_NAMES = (
    ".r.json.ABCDEFGH.tmp",  # upper case
    ".r.json.abcdefg.tmp",  # 7 characters
    ".r.json.abcdefghi.tmp",  # 9 characters
    ".r.json.abcd-fgh.tmp",  # a character outside [a-z0-9_]
    "r.json.abcdefgh.tmp",  # no leading dot
    ".r.json.abcdefgh.tmp~",  # not ending .tmp
    ".r.json.abcdefgh.TMP",
    "..abcdefgh.tmp",  # no NAME
)


def test_only_a_recorded_name_of_the_exact_temp_pattern_is_removed(tmp_path):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "r.json", "{}")
    genuine = ".r.json.k2_9zq1a.tmp"
    for name in (*NEAR_NAMES, genuine):
        (out / name).write_text("user")
    manifest = json.loads((out / io.MANIFEST).read_text())
    manifest["temporary"] = [*manifest.get("temporary", []), *NEAR_NAMES, genuine]  # all "recorded"
    (out / io.MANIFEST).write_text(json.dumps(manifest))
    with pytest.raises(ForeignFilesError):  # the near names are foreign files, not temporary ones
        io.OutputFolder(out).open()
    assert (out / genuine).exists()  # a refused open touches nothing
    with io.OutputFolder(out, force=True) as f:
        assert [p.name for p in f.removed] == [genuine]  # the one genuine stale temporary file: gone
    assert not (out / genuine).exists()
    assert all((out / n).read_text() == "user" for n in NEAR_NAMES)  # every near name survives


# ---------------------------------------------------------------------------- the sandbox
@pytest.mark.parametrize("expression", ["_", "_ + 1", "x._", "(1)._", "f(_)", "x[_]"])
def test_a_single_underscore_is_refused_as_a_name_and_an_attribute(expression):
    with pytest.raises(RestrictedError, match="starting with '_'"):
        restricted_eval(expression, {"_": 1, "x": {"_": 2, 1: 3}, "f": abs})


@pytest.mark.parametrize(
    "expression",
    [
        "3 ** 4000",  # exponent under the cap, result (6340 bits) over it
        "10 ** 1300",  # 4319 bits
        "(-3) ** 4000",  # a negative base
        "2 ** 4097",
        "1 << 4096",
        "(2 ** 4000) ** 4000",  # each exponent under the cap
    ],
)
def test_a_result_over_the_cap_is_refused_before_it_is_computed(expression, monkeypatch):
    """Refused by the size of the result, known before computing it (not by the exponent alone,
    and not only once the number exists: ``(2**4000) ** 4000`` would take 16 million bits)."""
    computed = []

    def spy(op):
        def run(a, b):
            computed.append((a, b))
            return op(a, b)

        return run

    for node in (ast.Pow, ast.LShift):
        monkeypatch.setitem(sandbox._BINOPS, node, spy(sandbox._BINOPS[node]))
    with pytest.raises(RestrictedError, match=f"more than {MAX_INT_BITS} bits"):
        restricted_eval(expression, {})
    # only results within the cap were computed (a ** b has ≈ b log2|a| bits, a << b |a|'s bits + b)
    assert all(b * math.log2(max(abs(a), 2)) <= MAX_INT_BITS + 1 for a, b in computed), computed


@pytest.mark.parametrize(
    "expression, value",
    [("2 ** 4095", 2**4095), ("1 ** 100000000", 1), ("(-1) ** 100000001", -1), ("1 << 4094", 1 << 4094)],
)
def test_a_big_exponent_with_a_small_result_is_computed(expression, value):
    assert restricted_eval(expression, {}) == value


def test_the_stub_root_is_not_a_prefix_match():
    root = sandbox.STUB_ROOT
    assert sandbox.under_stub(root) and sandbox.under_stub(root + "/meshes/a.stl")
    for evil in (root + "-evil", root + "-evil/a.stl", root + "x/a.stl", root[:-1]):
        assert not sandbox.under_stub(evil), evil


def test_a_package_sibling_sharing_the_prefix_is_outside(tmp_path):
    pkg, evil = tmp_path / "pkg", tmp_path / "pkg-evil"
    for d in (pkg / "urdf", evil):
        d.mkdir(parents=True)
    (pkg / "package.xml").write_text("<package><name>pkg</name></package>")
    (pkg / "urdf" / "r.urdf").write_text("<robot name='r'/>")
    (evil / "secret.yaml").write_text("v: 1\n")
    index = PackageIndex.build(pkg / "urdf" / "r.urdf", [pkg])
    assert index.root_of(pkg / "urdf" / "r.urdf") is not None
    for path in (evil / "secret.yaml", tmp_path / "pkg-evil", tmp_path / "pkgx" / "a"):
        assert index.root_of(path) is None, path
    allowed = sandbox.Allowed([str(pkg)])
    assert allowed.allows(str(pkg / "urdf" / "r.urdf"))
    assert not allowed.allows(str(evil / "secret.yaml")) and not allowed.allows(str(tmp_path / "pkg-evil"))


# ---------------------------------------------------------------------------- mmdyn.load's options
def _load(key, **options):
    from .zoo import BY_KEY, ZooRobot

    z = BY_KEY[key]
    return ZooRobot(key, z.path, {**z.options, **options}).load()


def test_wheel_radius_per_wheel_scales_only_that_wheels_row():
    robot = robot_of("diff_two_arms")  # radius 0.08 m from the collision cylinders
    small = _load("diff_two_arms", wheel_radius={"left_wheel_joint": 0.05})
    q = robot.neutral()
    S0, S1 = robot.S(q), small.S(q)
    m = robot.model
    left, right = (m.idx_vs[m.getJointId(f"{s}_wheel_joint")] for s in ("left", "right"))
    np.testing.assert_allclose(S1[left], S0[left] * 0.08 / 0.05, rtol=1e-14)
    np.testing.assert_array_equal(S1[right], S0[right])
    both = _load("diff_two_arms", wheel_radius=0.05)
    np.testing.assert_allclose(both.S(q)[right], S0[right] * 0.08 / 0.05, rtol=1e-14)


def test_icr_offset_moves_the_skid_bases_lateral_velocity():
    robot = robot_of("skid_arm")  # icr_offset=0.07
    zero = _load("skid_arm", icr_offset=0.0)
    S, S0 = robot.S(robot.neutral()), zero.S(zero.neutral())
    np.testing.assert_allclose(S[:3, :2], [[1, 0], [0, -0.07], [0, 1]], atol=1e-15)
    assert S0[1, 1] == 0.0


def test_armature_per_joint_adds_to_that_joints_inertia_only():
    robot = _load("omni_turret", armature=False)
    arm = _load("omni_turret", armature={"elbow_joint": 0.31, "lift_joint": 0.07})
    ((q, eta),) = random_states(robot, 1, seed=2803)
    d = arm.reduced(q, eta).D - robot.reduced(q, eta).D
    want = np.zeros_like(d)
    names = list(robot.independent_joints)
    want[3 + names.index("elbow_joint"), 3 + names.index("elbow_joint")] = 0.31
    want[3 + names.index("lift_joint"), 3 + names.index("lift_joint")] = 0.07
    np.testing.assert_allclose(d, want, rtol=0, atol=1e-12)


def test_suspension_stiffness_and_damping_per_joint_land_on_their_joints():
    robot = _load(
        "caster_mimic-passive",
        suspension_stiffness={"suspension_left_joint": 12000.0, "suspension_right_joint": 23000.0},
        suspension_damping={"suspension_left_joint": 110.0, "suspension_right_joint": 170.0},
    )
    got = {p["joint"]: (p["stiffness"], p["damping"]) for p in robot.info()["passive_joints"]}
    assert got == {"suspension_left_joint": (12000.0, 110.0), "suspension_right_joint": (23000.0, 170.0)}


def test_ee_frame_and_casters_lock_change_what_they_name():
    assert _load("diff_two_arms", ee_frame="left_tool_link").ee_frame == "left_tool_link"
    rolling, locked = robot_of("caster_mimic"), _load("caster_mimic", casters="lock")
    assert rolling.casters and not locked.casters
    assert "caster_swivel_joint" in {j["joint"] for j in locked.info()["locked_joints"]}


# ---------------------------------------------------------------------------- the MPC's box and memo
def _holonomic_ref(robot):
    return holonomic_reference(PATH, _arm(robot.n_eta - 3), theta=Harmonic.sin(0.4, 0.6))


def test_the_box_check_takes_a_negative_gravity_torque_by_its_size():
    from mmdyn.ocp import InfeasibleBoxError, check_box, gravity_torque

    robot = robot_of("omni_turret")
    i = list(robot.actuator_names).index("elbow_joint")
    signs = set()
    for elbow in (0.6, 1.9):  # the forearm below or above the horizontal: τ_g = -m g l cos(elbow), both signs
        q = robot.configuration(0.1, -0.2, 0.3, [0.4, 0.05, elbow])
        tau_g = gravity_torque(robot, q)
        need = abs(tau_g[i])
        assert need > 0.1
        signs.add(float(np.sign(tau_g[i])))
        lim = np.full(robot.nu, 1e3)
        lim[i] = 0.9 * need
        with pytest.raises(InfeasibleBoxError, match="elbow_joint needs"):
            check_box(robot, q, lim)
        lim[i] = 1.1 * need
        np.testing.assert_array_equal(check_box(robot, q, lim), tau_g)
    assert signs == {-1.0, 1.0}  # one of the two had a negative gravity torque


def test_the_feedforward_memo_gives_each_node_its_own_time():
    """Node by node, at control times between the memo's points: each node's τ_ff is the clipped
    computed torque along the reference at that node's own time."""
    pytest.importorskip("crocoddyl")
    from mmdyn.control import computed_torque
    from mmdyn.ocp import MPCController, MPCSettings

    robot = robot_of("omni_turret")
    ref = _holonomic_ref(robot)
    limits = np.full(robot.nu, 400.0)
    mpc = MPCController(robot, ref, dt=0.005, limits=limits, settings=MPCSettings(horizon=4, node_dt=0.0125))
    checked = 0
    for t in (0.0, 0.005, 0.0075, 0.0125, 0.0133, 0.02, 0.0251):
        tau = mpc._set_references(t)
        times = t + mpc.offsets[:-1]
        s = ref(times)
        for k, tk in enumerate(times):
            q = robot.configuration(*s.q[k][:3], joints=s.q[k][3:])
            want = np.clip(computed_torque(robot, q, s.eta[k], s.eta_dot[k]), -limits, limits)
            np.testing.assert_allclose(tau[k], want, rtol=0, atol=1e-9, err_msg=f"t={t}, node {k} ({tk} s)")
            np.testing.assert_array_equal(mpc.running[k].ref.tau, tau[k])
            checked += 1
    assert checked == 7 * 4 and len(mpc._tau_ff) > 20  # the memo was used and refilled


def test_joint_order_permutes_eta_and_the_reduced_inertia():
    robot = robot_of("omni_turret")
    order = ["elbow_joint", "turret_joint", "lift_joint", "wheel3_joint", "wheel1_joint", "wheel2_joint"]
    moved = _load("omni_turret", joint_order=order)
    assert moved.independent_joints == ("elbow_joint", "turret_joint", "lift_joint")
    assert moved.actuator_names == ("wheel3_joint", "wheel1_joint", "wheel2_joint", *order[:3])
    ((q, eta),) = random_states(robot, 1, seed=2804)
    perm = [0, 1, 2] + [3 + list(robot.independent_joints).index(n) for n in moved.independent_joints]
    D0, D1 = robot.reduced(q, eta).D, moved.reduced(q, eta[perm]).D
    np.testing.assert_allclose(D1, D0[np.ix_(perm, perm)], rtol=1e-13, atol=1e-13)


def test_actuators_subset_leaves_the_rest_undriven():
    robot = _load(
        "omni_turret",
        actuators=["wheel1_joint", "wheel2_joint", "wheel3_joint", "turret_joint", "elbow_joint"],
        allow_underactuated=True,
    )
    assert robot.nu == 5 and "lift_joint" not in robot.actuator_names
    P = robot.reduced(robot.neutral(), robot.zero_velocity()).P
    row = 3 + list(robot.independent_joints).index("lift_joint")
    assert np.abs(P[row]).max() == 0.0 and np.abs(np.delete(P, row, axis=0)).max() > 0


def test_lock_joints_holds_the_joint_at_the_value_given():
    at0 = _load("diff_two_arms", lock_joints={"right_slide_joint": 0.0})
    up = _load("diff_two_arms", lock_joints={"right_slide_joint": 0.123})
    assert "right_slide_joint" not in up.independent_joints
    z = []
    for r in (at0, up):
        data = r.model.createData()
        pin.framesForwardKinematics(r.model, data, r.neutral())
        z.append(data.oMf[r.model.getFrameId("right_tool_link")].translation[2])
    assert z[1] - z[0] == pytest.approx(0.123, abs=1e-12)
