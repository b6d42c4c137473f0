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
  and the child's allowed roots.
"""

from __future__ import annotations

import json
import math

import numpy as np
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
        "3 ** (4000)",
    ],
)
def test_a_result_over_the_cap_is_refused_whatever_the_exponent(expression):
    with pytest.raises(RestrictedError, match=f"{MAX_INT_BITS}"):
        restricted_eval(expression, {})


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
