"""The validation against the papers: verdicts, diagnoses, independent references, engines.

Small sample counts keep this fast; `mmdyn validate` runs 1000 samples per robot.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import mmdyn
from mmdyn.papers import paper_model
from mmdyn.papers.diff import PaperDiffModel
from mmdyn.papers.omni import PaperOmniModel
from mmdyn.validation import DIAGNOSES, mismatches, validate_diff, validate_omni
from mmdyn.validation.compare import term_name
from mmdyn.validation.engines import compare_with_mujoco
from mmdyn.validation.sampling import random_diff_params, random_inertia, random_omni_params


@pytest.fixture(scope="module")
def diff_result():
    return validate_diff(n_params=6, n_states=4, seed=3)


@pytest.fixture(scope="module")
def omni_result():
    return validate_omni(n_params=6, n_states=4, seed=3)


def test_diff_appendix_agrees_everywhere(diff_result):
    assert mismatches(diff_result) == []
    assert max(e.max_rel for e in diff_result["entries"]) < 1e-10
    assert diff_result["paper_C_skew_violation"] < 1e-6
    assert diff_result["forward_dynamics"]["max_abs_diff"] < 1e-9


def _omni_bad_terms(result):
    return {("omni", "Cqd", *term_name(e.label)) for e in mismatches(result) if "terms" in e.quantity}


def test_omni_mismatches_are_exactly_the_diagnosed_ones(omni_result):
    assert _omni_bad_terms(omni_result) == set(DIAGNOSES)
    bad_rows = {e.index[0] + 1 for e in mismatches(omni_result) if e.quantity == "C q̇ (23)"}
    assert bad_rows == {k[2] for k in DIAGNOSES}
    # everything else (M, G, H, Ā and all other velocity terms) agrees to rounding
    others = [e for e in omni_result["entries"] if e.verdict == "match"]
    assert {e.quantity for e in mismatches(omni_result)} == {"C q̇ (23)", "C q̇ terms (23)"}
    assert max(e.max_rel for e in others) < 1e-10


def test_independent_reference_sides_with_mmdyn_on_every_mismatch(omni_result):
    for e in mismatches(omni_result):
        assert e.ref_vs_mmdyn < 1e-6, e.label  # Euler–Poincaré from the paper's own M
        assert e.ref_vs_paper > 1e-2, e.label


def test_paper_C_is_not_christoffel_consistent(omni_result):
    assert omni_result["paper_C_skew_violation"] > 1.0


def test_whole_model_26_differs_only_through_C(omni_result):
    fd = omni_result["forward_dynamics"]
    printed, fixed = fd["(26), printed"], fd["(26), printed, C from Euler–Poincaré"]
    assert printed["max_abs_diff"] > 1e-3 * printed["max_abs_eta_dot"]
    assert fixed["max_abs_diff"] < 1e-8 * fixed["max_abs_eta_dot"]


def test_the_check_can_fail(monkeypatch):
    # a sign error slipped into a printed M entry must be found, and be undiagnosed
    from mmdyn.papers.omni import model as P

    original = P.M

    def tampered(p, q, xp=np):
        out = original(p, q, xp)
        out[0, 4] = out[4, 0] = -out[0, 4]
        return out

    monkeypatch.setattr(P, "M", tampered)
    res = validate_omni(n_params=2, n_states=3, seed=1)
    bad = {(e.quantity, e.label) for e in mismatches(res)}
    assert ("M (23)", "x_m,q2") in bad and ("M (23)", "q2,x_m") in bad


def test_symbolic_derivation_finds_the_same_terms():
    from mmdyn.validation.symbolic import diff_term_differences, omni_term_differences

    assert diff_term_differences() == {}
    assert {("omni", "Cqd", r, t) for (r, t) in omni_term_differences()} == set(DIAGNOSES)
    # e.g. C_13: the printed coefficient of φ̇² in the x_m equation is 0, the derived one -M_23
    row1 = omni_term_differences()[(1, "w^2")]
    assert row1["printed"] == "0" and "l_mx*m1" in row1["derived"]


def test_random_parameters_are_physical():
    rng = np.random.default_rng(0)
    for _ in range(50):
        t = random_inertia(rng, 1.0)
        inertia = np.array(
            [[t["ixx"], t["ixy"], t["ixz"]], [t["ixy"], t["iyy"], t["iyz"]], [t["ixz"], t["iyz"], t["izz"]]]
        )
        lam = np.linalg.eigvalsh(inertia)
        assert lam[0] > 0 and lam[0] + lam[1] >= lam[2]
    # and the robots accept them (strict inertia checks), with non-zero offsets
    p = random_diff_params(rng)
    assert p["chassis"]["p_x"] != 0 and p["arm"]["L_x"] != 0
    mmdyn.load("diff", params=p)
    mmdyn.load("omni", params=random_omni_params(rng))


def test_mujoco_agrees_with_pinocchio():
    rng = np.random.default_rng(5)
    for robot in (mmdyn.load("omni"), mmdyn.load("diff", params=random_diff_params(rng))):
        res = compare_with_mujoco(robot, n_states=5)
        assert res["M_max_rel_diff"] < 1e-7 and res["bias_max_rel_diff"] < 1e-7, res


def test_mujoco_refuses_table_1_inertias_like_mmdyn():
    with pytest.raises(mmdyn.MmdynError, match="inertia must satisfy A \\+ B >= C.*link1"):
        compare_with_mujoco(mmdyn.load("diff"))


def test_paper_models_as_plants(diff, omni):
    assert isinstance(paper_model(diff), PaperDiffModel)
    assert isinstance(paper_model(omni), PaperOmniModel)
    with pytest.raises(mmdyn.MmdynError, match="no paper model"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            paper_model(mmdyn.load("tiago"))
    q, eta = diff.random_state(np.random.default_rng(1))
    tau = np.array([0.3, -0.2, 1.0, 0.5])
    np.testing.assert_allclose(paper_model(diff).eta_dot(q, eta, tau), diff.eta_dot(q, eta, tau), rtol=1e-9, atol=1e-9)


def test_validate_command_writes_the_report(tmp_path, capsys):
    from mmdyn.cli import main

    assert main(["validate", "omni", "--samples", "20", "--no-engine", "--no-progress", "--out", str(tmp_path)]) == 0
    rep = json.loads((tmp_path / "validation.json").read_text())
    assert rep["undiagnosed"] == [] and rep["verdict"] == "every mismatch has a diagnosis"
    sec = rep["robots"]["omni"]
    assert sec["samples"] == 20 and len(sec["mismatches"]) == 17
    assert all(m["diagnosis"] for m in sec["mismatches"])
    md = (tmp_path / "validation.md").read_text()
    assert "C_63" in md and "Does the paper's C make" in md
    mmdyn_own = (".mmdyn-manifest.json", ".mmdyn.lock")  # the output folder's manifest and lock (mmdyn.io)
    assert sorted(p.name for p in tmp_path.iterdir() if p.name not in mmdyn_own) == ["validation.json", "validation.md"]
    with pytest.raises(SystemExit):
        main(["validate", "tiago"])
