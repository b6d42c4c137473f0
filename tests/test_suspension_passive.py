"""Passive suspension joints kept passive (``suspension="passive"``, :mod:`mmdyn.reduction.passive`).

* erd's ``tiago_dual`` and ``tests/data/caster_mimic.urdf``: η grows by the two suspension
  joints (unactuated: their rows of P = SᵀB are zero), the compiled path does not apply,
  ``info()`` says what was done (spring k, damping d, rest, preload);
* at seeded random states: D̄ symmetric positive definite; A S = 0 (1e-12); every drive
  wheel's contact point has zero horizontal velocity (Pinocchio joint velocities,
  LOCAL_WORLD_ALIGNED, r below the centre; 1e-12 of the state's speed) and a vertical one
  equal to the suspension rate (the vertical ground contact is not modelled);
* rest equilibrium: at neutral, zero velocity, the suspension rows of D̄η̇ + h vanish (1e-9)
  and with the arms' gravity held by τ, η̇ ≈ 0 (1e-9);
* unforced RK4 motion with d = 0 conserves T + V_gravity + V_spring: halving dt divides the
  drift by 16–32 (accepted 11–40: RK4's
  energy error on the linear spring is O(dt⁵)); with d > 0 the energy decays;
* the reduced-dynamics derivatives include the spring–damper (against central differences);
* bad input: negative/NaN stiffness or damping — an error naming the parameter;
  ``suspension="bogus"`` — an error listing "lock" and "passive".
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import MmdynError
from mmdyn.reduction.passive import DAMPING_RATIO, G0, STATIC_DEFLECTION

from .helpers import energy_drift, random_states
from .test_passive_joints import SMALL, TIAGO_DUAL

SUSP = ("suspension_left_joint", "suspension_right_joint")


def _load(path, **kw):
    # every moving joint driven 1:1 (erd's TIAGo hand motors drive several joints each: its
    # fingers would be undriven), the joints' <dynamics> friction off: the springs alone
    kw = {"actuators": "all", "joint_damping": False, "joint_friction": False, **kw}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the small URDF's cylinder-radius note
        return mmdyn.load(path, **kw)


@pytest.fixture(scope="module")
def robots():
    return {"tiago_dual": _load(TIAGO_DUAL, suspension="passive"), "small": _load(SMALL, suspension="passive")}


@pytest.fixture(params=["tiago_dual", "small"], scope="module")
def robot(request, robots):
    return robots[request.param]


def _susp_idx(robot):
    return [robot.eta_names.index(n) for n in SUSP]


def test_eta_grows_by_the_suspension_joints_which_are_unactuated(robot):
    locked = _load(robot.description.source)
    assert robot.n_eta == locked.n_eta + 2 and robot.nu == locked.nu
    assert robot.actuator_names == locked.actuator_names
    iu = _susp_idx(robot)
    assert [robot.eta_units[i] for i in iu] == ["m/s", "m/s"]
    t = robot.reduced(robot.neutral(), robot.zero_velocity())
    assert np.all(t.P[iu] == 0.0)  # no torque on the suspension coordinates
    assert robot.compiled is None  # passive forces: fast_form returns None, the numpy path runs
    assert all(robot.model.existJointName(n) for n in SUSP) and not robot.locked_joints
    info = robot.info()
    kept = {e["joint"]: e for e in info["passive_joints"]}
    assert set(kept) == set(SUSP) and all(e["rest"] == 0.0 for e in kept.values())
    assert {j["name"]: j["role"] for j in info["joints"]}[SUSP[0]].startswith("passive suspension, kept passive")


def test_defaults_are_the_documented_ones(robots):
    for key, urdf_damping in (("tiago_dual", 100.0), ("small", None)):
        r = robots[key]
        for e in r.suspension.elements:
            j = r.model.getJointId(e.joint)
            m = sum(r.model.inertias[k].mass for k in r.model.subtrees[j])
            assert e.stiffness == pytest.approx(m * G0 / STATIC_DEFLECTION, rel=1e-12)
            d = urdf_damping if urdf_damping is not None else 2 * DAMPING_RATIO * np.sqrt(e.stiffness * m)
            assert e.damping == pytest.approx(d, rel=1e-12)
            # the preload is the weight hanging from the (vertical, prismatic) joint
            assert e.preload == pytest.approx(m * np.linalg.norm(r.model.gravity.linear), rel=1e-9)
    r = _load(SMALL, suspension="passive", suspension_stiffness={"suspension_left_joint": 5e3}, suspension_damping=0.0)
    k = {e.joint: (e.stiffness, e.damping) for e in r.suspension.elements}
    assert k["suspension_left_joint"] == (5e3, 0.0) and k["suspension_right_joint"][1] == 0.0


def test_Dbar_is_spd_and_A_S_vanishes(robot):
    for q, eta in random_states(robot, 3, seed=11):
        q = _lift(robot, q, 0.004)
        t = robot.reduced(q, eta)
        assert np.abs(t.D - t.D.T).max() <= 1e-12 * np.abs(t.D).max()
        assert np.linalg.eigvalsh(t.D)[0] > 0
        assert np.abs(robot.A(q) @ robot.S(q)).max(initial=0.0) < 1e-12
        assert np.linalg.matrix_rank(robot.S(q)) == robot.n_eta


def _lift(robot, q, amp):
    """``q`` with the suspension joints at ±amp (random_state samples them within ±5 mm already)."""
    q = q.copy()
    for s, n in zip((1, -1), SUSP):
        q[robot.model.idx_qs[robot.model.getJointId(n)]] = s * amp
    return q


def test_wheels_roll_without_slipping_while_the_suspension_moves(robot):
    model = robot.model
    data = model.createData()
    iu = _susp_idx(robot)
    for q, eta in random_states(robot, 3, seed=12):
        q = _lift(robot, q, 0.003)
        v = robot.v(q, eta)
        pin.forwardKinematics(model, data, q, v)
        speed = max(1.0, np.abs(v).max())
        for w in robot.wheels:
            j = model.getJointId(w.joint)
            js = model.parents[j]
            assert model.names[js] in SUSP
            zs = q[model.idx_qs[js]]
            vel = pin.getVelocity(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            assert abs(data.oMi[j].translation[2] - (w.radius + zs)) < 1e-9
            vc = vel.linear + np.cross(vel.angular, [0.0, 0.0, -w.radius])
            assert np.abs(vc[:2]).max() < 1e-12 * speed, (w.joint, vc)  # rolling and lateral: zero
            assert vc[2] == pytest.approx(eta[iu[SUSP.index(model.names[js])]], abs=1e-12 * speed)


def test_the_robot_at_rest_sits_at_the_rest_position(robot):
    q, eta = robot.neutral(), robot.zero_velocity()
    iu = _susp_idx(robot)
    t = robot.reduced(q, eta, coriolis_matrix=False)
    assert np.abs(t.h[iu]).max() < 1e-9  # Ḡ − Sᵀf on the suspension rows: the preload carries the weight
    assert np.abs(robot.eta_dot(q, eta, np.zeros(robot.nu))[iu]).max() < 1e-9
    tau, *_ = np.linalg.lstsq(t.P, t.h, rcond=None)  # hold the arms' weight
    assert np.abs(robot.eta_dot(q, eta, tau)).max() < 1e-9
    # off rest (2 mm down) the spring pushes back
    q2 = _lift(robot, q, -0.002)
    q2[robot.model.idx_qs[robot.model.getJointId(SUSP[1])]] = -0.002
    acc = robot.eta_dot(q2, eta, tau)[iu]
    assert np.all(acc > 0)


RATIOS: dict[str, float] = {}
ENERGY = {"small": ({}, 0.1, 0.004), "tiago_dual": ({"suspension_stiffness": 2000.0}, 0.2, 0.01)}


@pytest.mark.parametrize("key", list(ENERGY))
def test_undamped_motion_conserves_kinetic_plus_spring_energy(key):
    kw, t_end, dt = ENERGY[key]
    path = SMALL if key == "small" else TIAGO_DUAL
    robot = _load(path, suspension="passive", suspension_damping=0.0, **kw)
    q0, eta0 = random_states(robot, 1, seed=5, velocity_scale=0.5)[0]
    q0 = _lift(robot, q0, 0.002)
    eta0[_susp_idx(robot)] = [0.05, -0.03]
    e1 = energy_drift(robot, q0, eta0, t_end, dt)
    e2 = energy_drift(robot, q0, eta0, t_end, dt / 2)
    assert e1 < 1e-3
    # fourth order (16×) for the nonlinear terms, fifth (32×) where the linear spring dominates:
    # RK4 on an oscillator has |R(iωdt)|² = 1 − (ωdt)⁶/72, an O(dt⁵) global energy error
    assert 11.0 < e1 / e2 < 40.0, (e1, e2)
    RATIOS[key] = e1 / e2


def test_damped_suspension_dissipates_energy():
    from mmdyn.simulation import TreeCoordinates, rk4_step

    robot = _load(SMALL, suspension="passive")
    coords = TreeCoordinates(robot)
    n = coords.nx
    q, eta = robot.neutral(), robot.zero_velocity()
    q = _lift(robot, q, 0.003)
    eta[_susp_idx(robot)] = [0.1, -0.1]
    tau = np.zeros(robot.nu)

    def f(s):
        qq = coords.to_q(s[:n])
        return np.concatenate([coords.rates(s[:n], robot.v(qq, s[n:])), robot.eta_dot(qq, s[n:], tau)])

    s = np.concatenate([coords.from_q(q), eta])
    E = [sum(robot.energy(q, eta))]
    for _ in range(100):
        s = rk4_step(f, s, 1e-3)
        E.append(sum(robot.energy(coords.to_q(s[:n]), s[n:])))
    E = np.array(E)
    assert np.all(np.diff(E) < 1e-9)  # never gains energy
    assert E[-1] < 0.1 * E[0] + 0.9 * E.min()  # and loses most of the spring's
    assert E[0] - E[-1] > 0.5 * (E[0] - sum(robot.energy(robot.neutral(), robot.zero_velocity())))


def test_derivatives_include_the_spring_damper():
    robot = _load(SMALL, suspension="passive")
    q, eta = random_states(robot, 1, seed=21)[0]
    tau = np.random.default_rng(3).standard_normal(robot.nu)
    d = robot.eta_dot_derivatives(q, eta, tau)
    h = 1e-6
    for k in range(robot.nv):
        e = np.zeros(robot.nv)
        e[k] = h
        fd = (
            robot.eta_dot(pin.integrate(robot.model, q, e), eta, tau)
            - robot.eta_dot(pin.integrate(robot.model, q, -e), eta, tau)
        ) / (2 * h)
        assert np.abs(d.dq[:, k] - fd).max() < 1e-5 * max(1.0, np.abs(fd).max()), k
    for k in range(robot.n_eta):
        e = np.zeros(robot.n_eta)
        e[k] = h
        fd = (robot.eta_dot(q, eta + e, tau) - robot.eta_dot(q, eta - e, tau)) / (2 * h)
        assert np.abs(d.deta[:, k] - fd).max() < 1e-5 * max(1.0, np.abs(fd).max()), k


@pytest.mark.parametrize(
    "kw, word",
    [
        ({"suspension_stiffness": -1.0}, "suspension_stiffness"),
        ({"suspension_stiffness": float("nan")}, "suspension_stiffness"),
        ({"suspension_damping": float("nan")}, "suspension_damping"),
        ({"suspension_damping": {"suspension_left_joint": -3.0}}, "suspension_damping"),
        ({"suspension_damping": {"no_such_joint": 3.0}}, "no_such_joint"),
    ],
)
def test_bad_spring_parameters_are_refused_by_name(kw, word):
    with pytest.raises(MmdynError, match=word):
        _load(SMALL, suspension="passive", **kw)


def test_bad_suspension_mode_lists_the_choices():
    with pytest.raises(MmdynError, match="'lock'.*'passive'"):
        _load(SMALL, suspension="bogus")
    with pytest.raises(MmdynError, match="suspension='passive' only"):
        _load(SMALL, suspension_stiffness=1e4)


def test_cli_info_says_kept_passive_and_refuses_bad_values(capsys):
    from mmdyn.cli import main

    assert main(["info", str(SMALL), "--suspension", "passive", "--suspension-damping", "5"]) == 0
    out = capsys.readouterr().out
    assert "kept passive: suspension_left_joint: spring k=17658, damping d=5, rest 0" in out
    assert main(["info", str(SMALL), "--suspension", "passive", "--suspension-stiffness", "-2"]) == 2
    err = capsys.readouterr().err.strip()
    assert "suspension_stiffness" in err and "\n" not in err and "Traceback" not in err


def test_computed_torque_prescribes_the_actuated_entries_and_leaves_the_suspension_alone():
    from mmdyn.control import computed_torque

    robot = _load(SMALL, suspension="passive")
    iu = _susp_idx(robot)
    ia = [i for i in range(robot.n_eta) if i not in iu]
    rng = np.random.default_rng(7)
    for q, eta in random_states(robot, 3, seed=31):
        a = rng.standard_normal(robot.n_eta)
        tau = computed_torque(robot, q, eta, a)
        acc = robot.eta_dot(q, eta, tau)
        assert np.abs(acc[ia] - a[ia]).max() < 1e-9 * max(1.0, np.abs(a).max())
        # the suspension's acceleration is its own dynamics' (a[iu] is ignored)
        a2 = a.copy()
        a2[iu] += 10.0
        assert np.abs(computed_torque(robot, q, eta, a2) - tau).max() < 1e-12 * max(1.0, np.abs(tau).max())


def test_mmdyn_track_runs_with_the_suspension_passive(tmp_path):
    import json

    from mmdyn.cli import main

    out = tmp_path / "trk"
    assert main(["track", str(SMALL), "--suspension", "passive", "--quick", "--no-progress", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    coords = {c["name"]: c for c in s["coordinates"]}
    for n in SUSP:  # not tracked: starts at rest, stays there (the base's planar motion does not excite it)
        assert coords[n]["initial"] == 0.0 and coords[n]["band"] < 1e-9
    assert all(coords[j]["band"] < 2e-3 for j in ("arm_joint", "finger_a_joint"))
    assert s["loop"] != "compiled"


def test_passive_forces_turn_the_compiled_path_off_where_it_would_otherwise_run():
    from mmdyn.optional import available

    locked = _load(SMALL, casters="lock")  # no casters, suspension locked: S = S₀, compiled
    robot = _load(SMALL, casters="lock", suspension="passive")
    if available("numba"):
        assert locked.compiled is not None
    assert robot.compiled is None  # fast_form decides: passive forces → the numpy path
    q, eta = robot.neutral(), robot.zero_velocity()
    assert np.abs(robot.eta_dot(q, eta, np.zeros(robot.nu))).max() < 1e-9  # at rest, the spring holds
    q = _lift(robot, q, 0.002)
    assert robot.eta_dot(q, eta, np.zeros(robot.nu))[_susp_idx(robot)[0]] < -1.0  # lifted: pushed back down


@pytest.mark.parametrize(
    "new",
    [
        '<joint name="suspension_left_joint" type="revolute">\n    <parent link="base_link"/>'
        '<child link="suspension_left_link"/>\n    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>',
        '<joint name="suspension_left_joint" type="prismatic">\n    <parent link="base_link"/>'
        '<child link="suspension_left_link"/>\n    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>',
    ],
)
def test_a_suspension_that_does_not_translate_vertically_cannot_be_kept_passive(tmp_path, new):
    text = SMALL.read_text()
    old = (
        '<joint name="suspension_left_joint" type="prismatic">\n    <parent link="base_link"/>'
        '<child link="suspension_left_link"/>\n    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>'
    )
    assert old in text
    path = tmp_path / "bad_suspension.urdf"
    path.write_text(text.replace(old, new))
    with pytest.raises(MmdynError, match="suspension_left_joint.*does not translate along the base's vertical"):
        _load(path, suspension="passive")
    assert _load(path).n_eta == 4  # locked (the default): loads as before
