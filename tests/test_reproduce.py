"""The papers' claims that must hold on an exact model, and ``mmdyn reproduce`` end to end.

Tolerances:
* omni, exact model, continuous control (solve_ivp, rtol 1e-10): z(t) = e^(At) z(0) of
  (34) within 1e-6 over 4 s (starting 1.5 m and π rad off);
* diff circle, RK4 + ZOH at 1 ms: condition (30) throughout and ‖e_Γ‖ ≤ the bound (31)
  at every step; arm errors follow the linear (24)-(25) within 1e-6 rad (continuous control).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import mmdyn
from mmdyn.cases.perturb import perturbed_params
from mmdyn.cli import main
from mmdyn.exceptions import UnknownCaseError
from mmdyn.papers.diff import DiffScenario, stability_conditions
from mmdyn.papers.omni import OmniScenario
from mmdyn.papers.omni.stability import linear_closed_loop, lyapunov_values, omni_lyapunov
from mmdyn.reproduce import CASES, resolve_cases
from mmdyn.simulation import simulate, simulate_continuous


@pytest.fixture(scope="module")
def omni_scn(omni):
    return OmniScenario(omni)


def _omni_deviation(scn, controller, t_final=4.0):
    res = simulate_continuous(
        scn.robot,
        controller,
        t_final=t_final,
        q0=scn.q0,
        eta0=scn.eta0,
        t_eval=np.linspace(0, t_final, 81),
        rtol=1e-10,
        atol=1e-12,
    )
    z = scn.errors(res)["z"]
    A, _, _ = omni_lyapunov(scn.gains)
    return np.abs(z - linear_closed_loop(A, z[0], res.t)).max(), z


def test_omni_exact_model_follows_the_linear_closed_loop_34(omni_scn):
    dev, z = _omni_deviation(omni_scn, omni_scn.controller())
    assert np.abs(z[0]).max() == pytest.approx(np.pi)  # starts far off: e_q2 = -π
    assert dev < 1e-6


def test_omni_wrong_model_does_not_follow_34(omni_scn, omni):
    overrides, _ = perturbed_params(omni)
    dev, _ = _omni_deviation(omni_scn, omni_scn.controller(model=mmdyn.load("omni", params=overrides)), 2.0)
    assert dev > 1e-3  # the check above can fail


def test_lyapunov_38(omni_scn):
    A, P, Q = omni_lyapunov(omni_scn.gains)
    assert np.abs(A.T @ P + P @ A + Q).max() < 1e-12
    assert np.linalg.eigvalsh(P).min() > 0
    z = linear_closed_loop(A, np.r_[np.ones(6), np.zeros(6)], np.linspace(0, 10, 101))
    assert np.all(np.diff(lyapunov_values(P, z)) < 0)  # V decreases along (34)


def test_diff_circle_errors_stay_within_the_bound_31(diff):
    scn = DiffScenario("circle", diff)
    res = simulate(diff, scn.controller(), t_final=1.5, dt=scn.dt, q0=scn.q0, eta0=scn.eta0)
    err = scn.errors(res)
    sc = stability_conditions(scn.gains, scn.reference(res.t).eta, err["e_gamma"], err["e_r"])
    assert np.all(sc.holds30) and np.all(sc.holds31)
    assert sc.norm_e_gamma[-1] < 0.25 * sc.norm_e_gamma[0]  # converging
    assert np.all(sc.norm_e_gamma <= 0.3 * sc.bound31)  # with margin: ‖e_Γ(0)‖ ≈ 1.9 vs 9


def test_diff_arm_errors_follow_24_25(diff):
    scn = DiffScenario("lemniscate", diff)
    res = simulate_continuous(
        diff, scn.controller(), t_final=0.5, q0=scn.q0, eta0=scn.eta0, t_eval=np.linspace(0, 0.5, 51)
    )
    err = scn.errors(res)
    kp, k = scn.gains.kp, scn.gains.k
    for i in range(2):
        A = np.array([[0.0, 1.0], [-k[3 + i], -kp[2 + i]]])
        z = np.column_stack([err["e_phi"][:, i], err["e_eta"][:, 2 + i]])
        assert np.abs(z - linear_closed_loop(A, z[0], res.t)).max() < 1e-6


def test_unknown_case_lists_the_cases(capsys):
    with pytest.raises(UnknownCaseError) as err:
        resolve_cases(["omni", "diff-circel"])
    msg = str(err.value)
    assert "Did you mean 'diff-circle'" in msg and all(c in msg for c in CASES)
    assert main(["reproduce", "nope", "--no-progress"]) == 2
    assert "unknown case 'nope'" in capsys.readouterr().err


def test_case_groups():
    assert resolve_cases(["diff"]) == ["diff-circle", "diff-lemniscate", "diff-lissajous"]
    assert resolve_cases([]) == list(CASES)
    assert resolve_cases(["omni", "paper"])[0] == "omni" and len(resolve_cases(["omni", "paper"])) == 4


def test_perturbed_params_scale_masses_by_ten_percent(diff):
    overrides, factors = perturbed_params(diff)
    assert set(factors) == {"chassis", "arm.link1", "arm.link2"}
    assert all(abs(abs(f - 1) - 0.1) < 1e-12 for f in factors.values())
    model = mmdyn.load("diff", params=overrides)
    assert model.total_mass != pytest.approx(diff.total_mass)


def test_reproduce_quick_end_to_end(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["reproduce", "--quick", "--out", str(out), "--no-progress"]) == 0
    assert str(out / "report.md") in capsys.readouterr().out
    report = (out / "report.md").read_text()
    assert "## Claims" in report and "Quick mode" in report
    assert "Villarreal-Cervantes" in report and "Pérez-Fuentevilla" in report  # the papers cited
    for case in CASES:
        assert f"## {case}:" in report
        pngs = list((out / case).glob("*.png"))
        assert pngs and all(p.stat().st_size > 5000 for p in pngs)
        assert (out / case / "nominal.npz").exists() or (out / case / "exact.npz").exists()
    for fig in ("fig3_position_errors", "fig4_controls", "fig5_end_effector", "lyapunov"):
        assert (out / "omni" / f"{fig}.png").exists()
    for n, fig in zip(
        range(19, 26),
        ("workspace", "trajectory_space", "trajectory_plane", "errors_q", "errors_eta", "torques", "stability"),
    ):
        assert (out / "diff-lissajous" / f"fig{n}_{fig}.png").exists()  # the diff paper's Figs. 19-25
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["quick"] is True and set(metrics["cases"]) == set(CASES)
    omni = metrics["cases"]["omni"]["runs"]
    assert omni["nominal"]["metrics"]["u_within_3Nm"] is True
    assert omni["continuous"]["metrics"]["deviation_from_linear_34"] < 1e-6
    assert not list(out.rglob(".*.tmp"))  # atomic writes left nothing behind


def test_missing_paper_model_is_a_note_not_a_failure(tmp_path, tiago):
    from mmdyn import cases
    from mmdyn.reproduce import Context

    ctx = Context(out=tmp_path)
    pm, why = ctx.paper_model(tiago, cases.get("omni").printed_model)
    assert pm is None and "paper model not available" in why
    assert any("tiago" in n for n in ctx.notes)
