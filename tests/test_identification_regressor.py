"""Issue 26, items 1–2: the reduced regressor and the base parameters.

* ``W(q, η, η̇) π = D̄η̇ + C̄η + Ḡ`` (π: the loaded model's standard parameters, Pinocchio's
  joint order) to 1e-12 relative at seeded random states for every base kind — differential,
  omni (world and body frame), mecanum, Swedish, planar, steered, swerve — with passive
  casters and ``<mimic>`` chains (``tests/data/caster_mimic.urdf``, erd's ``tiago_dual``), TIAGo without its hand;
  skid steering is refused (its tyres slip: the constraint forces do work);
* the optional columns: armature, viscous and Coulomb friction, torque offsets, passive
  suspension springs: ``W π + known = D̄η̇ + C̄η + Ḡ − Sᵀf = P τ`` with each term on or off;
* the identity is sensitive to every term: dropping Ṡη, the gravity or the velocity terms
  moves it by far more than the tolerance on these robots (so a regressor that drops one
  fails the test above);
* base parameters: the rank is the same for two samples, ``W π = W₁ β`` on a fresh sample
  (1e-10 relative), W₁ has full column rank there, and the names read as combinations.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import mmdyn
from mmdyn.exceptions import IdentificationError, MmdynError
from mmdyn.identification import base_parameters
from mmdyn.identification.base import random_sample
from mmdyn.inertial import regressor_for

DATA = Path(__file__).parent / "data"
SMALL = DATA / "caster_mimic.urdf"

CASES = {
    "diff": ("diff", {}),
    "omni": ("omni", {}),
    "omni-body": ("omni", dict(base_velocity="body")),
    "mecanum": ("tiago_pro", dict(base="mecanum")),
    "swedish": (
        "omni",
        dict(base="swedish", roller_angle_deg={"wheel1_joint": 60.0, "wheel2_joint": -75.0, "wheel3_joint": 120.0}),
    ),
    "planar": (DATA / "skid_arm.urdf", dict(base="planar")),
    "steered": (DATA / "tricycle_arm.urdf", dict(base="steered")),
    "swerve": (DATA / "swerve3.urdf", dict(base="swerve")),
    "casters-mimic": (SMALL, {}),
    "tiago": ("tiago_no_hand", {}),
}

TOL = 1e-12


def _load(robot, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mmdyn.MmdynWarning)
        return mmdyn.load(robot, **kw)


@pytest.fixture(scope="module")
def kinds():
    return {key: _load(robot, **kw) for key, (robot, kw) in CASES.items()}


def _rhs(robot, q, eta, ed):
    t = robot.reduced(q, eta)
    return t.D @ ed + t.Ceta + t.G, t


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / max(1e-300, float(np.max(np.abs(b)))))


def _states(robot, n, seed):
    return list(zip(*random_sample(robot, n, seed=seed)))


@pytest.mark.parametrize("key", list(CASES))
def test_W_pi_equals_the_reduced_dynamics(kinds, key):
    robot = kinds[key]
    reg = regressor_for(robot)
    pi = reg.nominal
    assert reg.n == 10 * (robot.model.njoints - 1)
    worst = 0.0
    for q, eta, ed in _states(robot, 6, seed=11):
        W = robot.reduced_regressor(q, eta, ed)
        assert W.shape == (robot.n_eta, reg.n)
        rhs, _ = _rhs(robot, q, eta, ed)
        assert np.all(reg.known(q, eta, ed) == 0.0)  # no armature, friction or springs on these
        worst = max(worst, _rel(W @ pi, rhs))
    assert worst <= TOL, f"{key}: |Wπ − (D̄η̇ + C̄η + Ḡ)| = {worst:.3g} relative"


def test_tiago_dual_casters_and_its_91_reduced_velocities():
    robot = _load("tiago_dual")
    assert robot.casters and robot.n_eta == 91
    reg = regressor_for(robot)
    for q, eta, ed in _states(robot, 2, seed=3):
        rhs, _ = _rhs(robot, q, eta, ed)
        assert _rel(robot.reduced_regressor(q, eta, ed) @ reg.nominal, rhs) <= TOL


@pytest.mark.parametrize("key", ["omni", "casters-mimic", "steered"])
def test_every_term_matters_on_these_robots(kinds, key):
    """A regressor that drops Ṡη, the gravity or the velocity terms is off by ≫ 1e-12 (so the
    identity test above catches it)."""
    robot = kinds[key]
    reg = regressor_for(robot)
    model, data = robot.model, robot.model.createData()
    for q, eta, ed in _states(robot, 3, seed=5):
        rhs, _ = _rhs(robot, q, eta, ed)
        S = robot.S(q)
        v, a = S @ eta, S @ ed + robot.Sdot_eta(q, eta)
        assert np.linalg.norm(robot.Sdot_eta(q, eta)) > 1e-3
        no_sdot = S.T @ pin.computeJointTorqueRegressor(model, data, q, v, S @ ed) @ reg.nominal
        assert _rel(no_sdot, rhs) > 1e-4
        no_velocity = S.T @ pin.computeJointTorqueRegressor(model, data, q, 0 * v, a) @ reg.nominal
        assert _rel(no_velocity, rhs) > 1e-4
    if key == "omni":  # gravity on the arm: a regressor without it is off too
        q, eta, ed = _states(robot, 1, seed=6)[0]
        rhs, t = _rhs(robot, q, eta, ed)
        assert np.abs(t.G).max() > 1e-2 * np.abs(rhs).max()
        saved = model.gravity
        try:
            model.gravity = pin.Motion.Zero()
            no_gravity = S.T @ pin.computeJointTorqueRegressor(model, data, q, S @ eta, S @ ed + robot.Sdot_eta(q, eta))
        finally:
            model.gravity = saved
        S = robot.S(q)
        assert _rel(no_gravity @ reg.nominal, rhs) > 1e-4


def test_skid_steering_is_refused(kinds):
    skid = _load(DATA / "skid_arm.urdf", base="skid")
    q, eta = skid.neutral(), skid.zero_velocity()
    with pytest.raises(IdentificationError, match="slipping its tyres") as err:
        skid.reduced_regressor(q, eta, eta)
    assert isinstance(err.value, MmdynError)
    with pytest.raises(IdentificationError):
        base_parameters(skid)


def test_bad_input_is_an_mmdyn_error(kinds):
    robot = kinds["diff"]
    q, eta = robot.neutral(), robot.zero_velocity()
    with pytest.raises(MmdynError, match="eta_dot must have shape"):
        robot.reduced_regressor(q, eta, np.zeros(3))
    with pytest.raises(MmdynError, match="non-finite"):
        robot.reduced_regressor(q, eta, np.full(robot.n_eta, np.nan))
    with pytest.raises(MmdynError, match="manifold"):
        robot.reduced_regressor(2 * q + 1, eta, eta)


# ---------------------------------------------------------------------------- optional columns


@pytest.fixture(scope="module")
def damped(tmp_path_factory):
    """The small robot with <dynamics damping friction> on the arm, armature on every actuated
    joint and its suspension kept passive (spring–dampers)."""
    text = SMALL.read_text()
    marker = '<joint name="arm_joint" type="revolute">'
    assert marker in text
    text = text.replace(marker, marker + '\n    <dynamics damping="0.3" friction="0.2"/>')
    path = tmp_path_factory.mktemp("damped") / "damped.urdf"
    path.write_text(text)
    return _load(path, armature=0.02, suspension="passive")


@pytest.mark.parametrize(
    "options",
    [
        {},
        dict(armature=True),
        dict(friction=True),
        dict(springs=True),
        dict(offsets=True),
        dict(armature=True, friction=True, offsets=True, springs=True),
    ],
)
def test_optional_columns_and_the_known_terms(damped, options):
    robot = damped
    assert np.any(robot.model.armature) and robot.joint_friction is not None and robot.suspension is not None
    reg = regressor_for(robot, **options)
    pi = reg.nominal
    kinds = set(reg.layout.kinds)
    for q, eta, ed in _states(robot, 5, seed=21):
        W = robot.reduced_regressor(q, eta, ed, **options)
        Ptau = robot.dynamics.generalized_force(q, eta, ed)  # D̄η̇ + C̄η + Ḡ − Sᵀf
        assert _rel(W @ pi + reg.known(q, eta, ed), Ptau) <= TOL
        # an offset column is P e_k: a measured torque τ + o gives P(τ + o) = Wπ + P o
        if "offset" in kinds:
            o = np.linspace(-1.0, 1.0, robot.nu)
            pio = pi.copy()
            pio[[reg.layout.index(f"offset_{a}") for a in robot.actuator_names]] = o
            P = robot.reduced(q, eta).P
            assert _rel(W @ pio + reg.known(q, eta, ed), Ptau + P @ o) <= TOL
    full = regressor_for(robot, armature=True, friction=True, springs=True)
    q, eta, ed = _states(robot, 1, seed=2)[0]
    assert np.all(full.known(q, eta, ed) == 0.0)  # every term has its column
    names = full.names
    assert "armature_arm_joint" in names and "viscous_arm_joint" in names and "coulomb_arm_joint" in names
    assert full.nominal[names.index("viscous_arm_joint")] == 0.3
    assert full.nominal[names.index("coulomb_arm_joint")] == 0.2
    assert full.nominal[names.index("armature_arm_joint")] == 0.02
    assert "stiffness_suspension_left_joint" in names and "preload_suspension_right_joint" in names


def test_each_optional_column_matters(damped):
    """Zeroing one nominal optional parameter moves W π + known off P τ (the column is live)."""
    reg = regressor_for(damped, armature=True, friction=True, springs=True)
    q, eta, ed = _states(damped, 1, seed=4)[0]
    eta = eta * 3.0  # fast enough for viscous ≫ ε-smoothed Coulomb terms
    W, y = reg.evaluate(q, eta, ed, None)
    Ptau = damped.dynamics.generalized_force(q, eta, ed)
    for k, kind in enumerate(reg.layout.kinds):
        if kind == "inertial" or reg.nominal[k] == 0.0:
            continue
        pi = reg.nominal.copy()
        pi[k] = 0.0
        assert _rel(W @ pi - y, Ptau) > 1e-8, reg.names[k]


# ---------------------------------------------------------------------------- base parameters


@pytest.mark.parametrize("key, rank", [("diff", 30), ("omni", 49), ("tiago", 72)])
def test_base_parameters(kinds, key, rank):
    robot = kinds[key]
    bp = base_parameters(robot, seed=0)
    assert bp.rank == rank
    again = base_parameters(robot, seed=1)
    assert again.rank == rank  # (ties between equivalent columns may pivot differently: the same span)
    assert np.linalg.matrix_rank(np.vstack([bp.E, again.E]), tol=1e-8 * np.abs(bp.E).max()) == rank
    assert base_parameters(robot, seed=0).names == bp.names  # reproducible for a seed
    reg = regressor_for(robot)
    W, _ = reg.stack(*random_sample(robot, 30, seed=99))  # a fresh sample
    pi = reg.nominal
    assert _rel(bp.reduce(W) @ bp.beta(pi), W @ pi) <= 1e-10
    # any π with the same β gives the same torques: W (π + null direction) = W π
    null = np.zeros(reg.n)
    null[bp.dependent[0]] = 1.0
    null[bp.independent] = -bp.K[:, 0]
    assert np.abs(bp.E @ null).max() <= 1e-12
    assert np.abs(W @ null).max() <= 1e-10 * np.abs(W).max()
    s = np.linalg.svd(bp.reduce(W), compute_uv=False)
    assert s[-1] / s[0] > 1e-8  # the r kept columns are independent
    assert len(bp.names) == rank and all(n.split(" ")[0] in reg.names for n in bp.names)
    text = bp.table(bp.beta(pi))
    assert f"{rank} base parameters (of {reg.n})" in text


def test_base_parameter_names_read_as_combinations(kinds):
    bp = base_parameters(kinds["diff"])
    names = set(bp.names)
    # the arm's last link: its first moment along the link alone; the first link's carries link2's mass
    assert "mx_link2" in names
    assert any(n.startswith("mx_link1 + ") and "m_link2" in n for n in names)
    # the wheels' spin inertia only shows with the masses (rolling: m r² and I_zz move together)
    assert any("Izz_wheel_left_link" in n and "m_base_link" in n for n in names)
    # a wheel's mass and spin inertia are not separable
    assert not any(n == "m_wheel_left_link" for n in names)
