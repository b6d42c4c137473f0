"""Negative controls for the cross-checks of :mod:`mmdyn.validation` (issue 16).

A cross-check is only worth what it can detect.  Each comparison here is fed a small,
realistic perturbation — one entry of one printed quantity off by 1e-6 relative, one link
1 % heavier on one side of the MuJoCo comparison, the wheel coupling H left out — and must
report it; each diagnosed mismatch must equal, number for number, the missing term its
diagnosis derives (not only "differ"), so a changed factor inside an already-wrong printed
term is seen.  The verdict tolerance is RTOL = 1e-9: a perturbation of 1e-6 is 1000× above
it, and loosening RTOL by 1e6 (to 1e-3) lets it through, which fails these tests.
"""

from __future__ import annotations

import numpy as np
import pytest

import mmdyn
from mmdyn.papers.diff import model as PD
from mmdyn.papers.omni import PaperOmniModel
from mmdyn.papers.omni import model as PO
from mmdyn.validation import DIAGNOSES, mismatches, validate_diff, validate_omni
from mmdyn.validation.reference import quadratic_terms
from mmdyn.validation.sampling import random_diff_params, random_omni_params

REL = 1e-6  # the injected relative error


def _bump(fn, *entries):
    """``fn`` with each ``entries`` index of its result multiplied by 1 + REL."""

    def tampered(*args, **kw):
        out = np.array(fn(*args, **kw), dtype=float)
        for idx in entries:
            out[idx] *= 1.0 + REL
        return out

    return tampered


def _flagged(result):
    return {(e.quantity, e.label) for e in mismatches(result)}


# ----------------------------------------------------------------------------- diff
_DIFF_CASES = {
    # quantity: (function of mmdyn.papers.diff to tamper, entries, the entry that must be flagged)
    "D (A.1)": ("D", [(3, 4), (4, 3)], "phi1,phi2"),
    "G (A.3)": ("G", [(3,)], "phi1"),
    "C q̇ (A.2)": ("C", [(2, 2)], "theta"),
    "S (9)": ("S", [(2, 1)], "theta,omega"),
    "P = Sᵀ B (9)-(10)": ("B", [(3, 2)], "dphi1,tau_1"),
}


@pytest.mark.parametrize("quantity", list(_DIFF_CASES))
def test_diff_comparison_sees_a_1e6_error_in_one_entry(monkeypatch, quantity):
    name, entries, label = _DIFF_CASES[quantity]
    clean = validate_diff(n_params=2, n_states=2, seed=7)
    assert mismatches(clean) == []
    monkeypatch.setattr(PD, name, _bump(getattr(PD, name), *entries))
    res = validate_diff(n_params=2, n_states=2, seed=7)
    flagged = _flagged(res)
    assert quantity in {q for q, _ in flagged}, flagged
    if quantity == "P = Sᵀ B (9)-(10)":  # the actuator names depend on the robot
        label = label.replace("tau_1", mmdyn.load("diff").actuator_names[2])
    assert any(q == quantity and lab == label for q, lab in flagged), flagged
    worst = max(e.max_rel for e in res["entries"] if e.quantity == quantity)
    assert 1e-8 < worst < 1e-5  # the size of the injected error, not a blow-up


@pytest.mark.parametrize("field", ["D", "Ceta", "G"])
def test_diff_reduced_model_comparison_sees_a_1e6_error(monkeypatch, field):
    original = PD.reduced
    quantity = {"D": "D̄ (11)", "Ceta": "C̄ η (11)", "G": "Ḡ (11)"}[field]

    def tampered(p, q, eta):
        r = original(p, q, eta)
        val = np.array(getattr(r, field), dtype=float)
        idx = (2, 2) if val.ndim == 2 else (2,)
        val[idx] *= 1.0 + REL
        return PD.PaperReduced(**{**{k: getattr(r, k) for k in ("D", "C", "Ceta", "G", "P")}, field: val})

    monkeypatch.setattr(PD, "reduced", tampered)
    res = validate_diff(n_params=2, n_states=2, seed=7)
    assert {q for q, _ in _flagged(res)} == {quantity}


# ----------------------------------------------------------------------------- omni
def test_omni_comparison_sees_a_1e6_error_in_each_quantity(monkeypatch):
    """One run with one entry of each printed quantity off by 1e-6: every one is flagged."""
    monkeypatch.setattr(PO, "M", _bump(PO.M, (3, 3)))
    monkeypatch.setattr(PO, "G", _bump(PO.G, (4,)))
    monkeypatch.setattr(PO, "C", _bump(PO.C, (3, 4)))  # C_45 q̇2: row 4's q̇2² term
    monkeypatch.setattr(PO, "A_bar", _bump(PO.A_bar, (2, 0)))
    monkeypatch.setattr(PO, "H", _bump(PO.H, (2, 2)))
    res = validate_omni(n_params=1, n_states=2, seed=2)
    flagged = _flagged(res)
    for quantity, label in [
        ("M (23)", "q1,q1"),
        ("G (23)", "q2"),
        ("C q̇ terms (23)", "row 4 (q1): dq2^2"),
        ("Ā (20)", "3,1"),
        ("H", "3,3"),
    ]:
        assert (quantity, label) in flagged, (quantity, label)


# ----------------------------------------------------------------------------- diagnoses, exactly
_VN = ["vx", "vy", "w", "dq1", "dq2", "dq3"]
_PAIRS = {(f"{_VN[i]}^2" if i == j else f"{_VN[i]}*{_VN[j]}"): (i, j) for i in range(6) for j in range(i, 6)}


def _expected_printed_minus_derived(p, qm):
    """Each diagnosis's missing term, from the paper's own M (which agrees with Pinocchio).

    X = M_23, Y = M_13, M_1j = ∂X/∂q_j; C_63's φ̇² term is -½ ∂M_33/∂q3 (central
    difference, step 1e-5: error ~1e-11 of the entry).
    """
    M = PO.M(p, qm)
    X, Y = M[1, 2], M[0, 2]
    h = 1e-5
    qp, qn = np.array(qm, float), np.array(qm, float)
    qp[5] += h
    qn[5] -= h
    dM33 = (PO.M(p, qp)[2, 2] - PO.M(p, qn)[2, 2]) / (2 * h)
    return {
        (1, "w^2"): X,  # C_13 = 0 printed, -X φ̇ derived
        (2, "w^2"): -Y,  # + Y φ̇ missing from C_23
        (2, "w*dq1"): -M[0, 3],  # Coriolis of row 2 at half its value
        (2, "w*dq2"): -M[0, 4],
        (2, "w*dq3"): -M[0, 5],
        (3, "vx*w"): X,  # C_31 = 2 X φ̇ printed, X φ̇ derived
        (3, "vy*w"): -Y,  # C_32 = -2 Y φ̇ printed, -Y φ̇ derived
        (4, "vy*w"): -M[0, 3],  # C_j2 = -2 ∂X/∂q_j printed, -∂X/∂q_j derived
        (5, "vy*w"): -M[0, 4],
        (6, "vy*w"): -M[0, 5],
        (6, "w^2"): 0.5 * dM33,  # C_63 absent; derived -½ ∂M_33/∂q3
    }


def test_each_omni_diagnosis_equals_its_derivation_number_for_number():
    rng = np.random.default_rng(11)
    for params in (None, random_omni_params(rng)):
        body = mmdyn.load("omni", params=params, base_velocity="body")
        p = PO.OmniParams.from_params(body.description.params)
        for q, _ in [body.random_state(rng) for _ in range(3)]:
            qm = body.coordinates(q)
            Qp = quadratic_terms(lambda e, p=p, qm=qm: PO.C(p, qm, e) @ e, 6)
            Qm = quadratic_terms(lambda e, body=body, q=q: body.reduced(q, e, coriolis_matrix=False).Ceta, 6)
            expected = _expected_printed_minus_derived(p, qm)
            assert set(expected) == {(k[2], k[3]) for k in DIAGNOSES}
            scale = np.abs(Qm).max()
            for row in range(6):
                for term, (i, j) in _PAIRS.items():
                    measured = Qp[row, i, j] - Qm[row, i, j]
                    want = expected.get((row + 1, term), 0.0)
                    assert abs(measured - want) <= 1e-9 * scale, (row + 1, term, measured, want)
            # and the diagnosed terms are real mismatches, not rounding
            assert min(abs(v) for v in expected.values()) > 1e-6 * scale


# ----------------------------------------------------------------------------- H and the printed omni model
@pytest.mark.parametrize("frame", ["world", "body"])
def test_printed_omni_model_inertia_includes_H(frame):
    """The paper's model as a plant: its inertia (M + H, or (26)'s) is mmdyn's, to rounding;
    without H it is off by J̄-sized terms, which this must see."""
    robot = mmdyn.load("omni", base_velocity=frame)
    paper = PaperOmniModel(robot)
    p = paper.params
    assert np.abs(PO.H(p)).max() > 1e-2  # J̄ = 7.8e-4 kg·m² over r̄² = 3.9e-3 m²
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, eta = robot.random_state(rng)
        mine, theirs = robot.reduced(q, eta, coriolis_matrix=False), paper.reduced(q, eta)
        scale = np.abs(mine.D).max()
        assert np.abs(theirs.D - mine.D).max() < 1e-10 * scale
        assert np.abs(theirs.G - mine.G).max() < 1e-10 * max(1.0, np.abs(mine.G).max())
        assert np.abs(theirs.P - mine.P).max() < 1e-10 * np.abs(mine.P).max()


def test_whole_model_26_without_H_is_seen(monkeypatch):
    """(26) with the C fix agrees with mmdyn to 1e-8; dropping H from it must break that."""
    res = validate_omni(n_params=1, n_states=2, seed=4)
    fixed = res["forward_dynamics"]["(26), printed, C from Euler–Poincaré"]
    assert fixed["max_abs_diff"] < 1e-8 * fixed["max_abs_eta_dot"]
    monkeypatch.setattr(PO, "H", lambda p: np.zeros((3, 3)))
    res = validate_omni(n_params=1, n_states=2, seed=4)
    fixed = res["forward_dynamics"]["(26), printed, C from Euler–Poincaré"]
    assert fixed["max_abs_diff"] > 1e-4 * fixed["max_abs_eta_dot"]
    assert ("H", "1,1") in _flagged(res)


# ----------------------------------------------------------------------------- the MuJoCo cross-check
def test_mujoco_sees_a_1_percent_mass_change_on_one_side(monkeypatch):
    from mmdyn.validation import engines

    base = mmdyn.load("omni")
    m2 = base.description.params["arm"]["link2"]["mass"]
    heavier = mmdyn.load("omni", params={"arm": {"link2": {"mass": 1.01 * m2}}})
    same = engines.compare_with_mujoco(base, n_states=3)
    assert same["M_max_rel_diff"] < 1e-7 and same["bias_max_rel_diff"] < 1e-7
    original = engines.MujocoModel
    monkeypatch.setattr(engines, "MujocoModel", lambda robot: original(heavier))
    res = engines.compare_with_mujoco(base, n_states=3)
    # 1 % of one link's mass: far above the 1e-7 agreement, and of the expected size
    assert 1e-5 < res["M_max_rel_diff"] < 1e-2, res
    assert 1e-5 < res["bias_max_rel_diff"] < 1e-1, res


def test_mujoco_sees_a_1_percent_mass_change_in_diff(monkeypatch):
    from mmdyn.validation import engines

    p = random_diff_params(np.random.default_rng(5))
    base = mmdyn.load("diff", params=p)
    p2 = {**p, "arm": {**p["arm"], "link2": {**p["arm"]["link2"], "mass": 1.01 * p["arm"]["link2"]["mass"]}}}
    heavier = mmdyn.load("diff", params=p2)
    original = engines.MujocoModel
    monkeypatch.setattr(engines, "MujocoModel", lambda robot: original(heavier))
    res = engines.compare_with_mujoco(base, n_states=3)
    assert res["M_max_rel_diff"] > 1e-5 and res["bias_max_rel_diff"] > 1e-5, res
