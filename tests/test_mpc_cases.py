"""The MPC cases live in the one registry (:mod:`mmdyn.cases.mpc`, kind ``"mpc"``; the papers'
in :mod:`mmdyn.papers`): ``mmdyn mpc``
finds them there, a new one is one instance, and ``reproduce``/``sweep``/``tune`` never see them."""

from __future__ import annotations

import argparse

import pytest

from mmdyn import cases
from mmdyn.cases import registry
from mmdyn.cases.mpc import MPCCase, mpc_case
from mmdyn.exceptions import MmdynError, UnknownCaseError
from mmdyn.papers.diff import DiffMPC
from mmdyn.papers.omni import OmniCase, OmniMPC

MPC_NAMES = ["mpc-omni", "mpc-diff-circle", "mpc-diff-lemniscate"]


def test_the_registry_holds_exactly_the_three_mpc_cases():
    assert cases.names(kind="mpc") == MPC_NAMES
    assert list(cases.titles(kind="mpc")) == MPC_NAMES
    for n in MPC_NAMES:
        c = mpc_case(n)
        assert isinstance(c, MPCCase) and c.kind == "mpc" and not c.paper
    assert isinstance(cases.get("mpc-omni"), OmniMPC) and cases.get("mpc-omni").base is cases.get("omni")
    assert cases.get("mpc-diff-lemniscate").base is cases.get("diff-lemniscate")
    assert cases.names(kind=None) == [*cases.names(), *MPC_NAMES]


def test_reproduce_sweep_and_tune_do_not_see_the_mpc_cases():
    from mmdyn import reproduce, sweep

    for listed in (
        cases.names(),
        cases.names(paper=True),
        cases.titles(),
        cases.groups()["all"],
        list(reproduce.CASES),
        list(sweep.CASES),
        reproduce.resolve_cases(None),
        reproduce.resolve_cases(["all"]),
    ):
        assert not set(listed) & set(MPC_NAMES), listed
    with pytest.raises(UnknownCaseError):
        reproduce.resolve_cases(["mpc-omni"])


def test_mpc_unknown_case_lists_the_mpc_cases(tmp_path):
    from mmdyn.apps.mpc.mpc import run_mpc

    for bad in ("nosuch", "omni"):  # a paper case is not an MPC case
        with pytest.raises(UnknownCaseError) as info:
            run_mpc([bad], out=tmp_path / "out")
        text = str(info.value)
        assert repr(bad) in text and all(n in text for n in MPC_NAMES) and "robustness-omni" not in text
    assert not (tmp_path / "out").exists()


def test_the_mpc_settings_are_the_cases(monkeypatch):
    from mmdyn.apps.mpc.mpc import case_settings

    omni, diff = case_settings("mpc-omni"), case_settings("mpc-diff-circle", quick=True)
    assert (omni.t_final, omni.band_after, omni.settings.horizon) == (25.0, 20.0, 6)
    assert (diff.t_final, diff.band_after, diff.settings.horizon) == (1.0, 0.75, 4)
    st, t_final, after, why = case_settings("mpc-diff-lemniscate")
    assert (t_final, after) == (10.0, 5.0) and "1000" in why


def _register_new(monkeypatch: pytest.MonkeyPatch) -> MPCCase:
    """A new MPC case (the lissajous path) registered for this test only."""
    registry.names()  # the registry loads its providers first: the copy holds every case
    monkeypatch.setattr(registry, "_CASES", dict(registry._CASES))
    return cases.register(
        DiffMPC("mpc-diff-lissajous", "diff paper Lissajous: MPC vs the paper's law", cases.get("diff-lissajous"))
    )


def test_a_new_mpc_case_is_one_registered_instance(monkeypatch, tmp_path):
    from mmdyn.apps.mpc import cli as mpc_cli
    from mmdyn.apps.mpc.mpc import run_mpc

    new = _register_new(monkeypatch)
    assert cases.names(kind="mpc") == [*MPC_NAMES, "mpc-diff-lissajous"]
    assert mpc_case("mpc-diff-lissajous") is new
    assert "mpc-diff-lissajous" not in cases.names() and "mpc-diff-lissajous" not in cases.groups()["all"]
    # run_mpc's name check accepts it (no table edit): it gets as far as the torque box,
    # which is infeasible here, so nothing is simulated or written.
    with pytest.raises(MmdynError, match="infeasible torque box") as info:
        run_mpc(["mpc-diff-lissajous"], out=tmp_path / "out", limit=1e-6)
    assert not isinstance(info.value, UnknownCaseError)
    assert not (tmp_path / "out" / "mpc.md").exists()
    # and `mmdyn mpc --help` lists it
    parser = argparse.ArgumentParser()
    mpc_cli.add_parsers(parser.add_subparsers())
    sub = parser._subparsers._group_actions[0].choices["mpc"]  # type: ignore[union-attr]
    assert "mpc-diff-lissajous" in sub.description


def test_a_kind_mpc_case_that_is_no_mpc_case_is_a_clear_error(monkeypatch):
    class Odd(OmniCase):
        kind = "mpc"

    registry.names()  # the registry loads its providers first: the copy holds every case
    monkeypatch.setattr(registry, "_CASES", dict(registry._CASES))
    odd = Odd()
    odd.name = "mpc-odd"
    cases.register(odd)
    with pytest.raises(MmdynError, match="not an MPCCase"):
        mpc_case("mpc-odd")


def test_a_new_mpc_case_runs_quick_with_its_class_figures(monkeypatch, tmp_path):
    import json

    from mmdyn.apps.mpc.mpc import run_mpc

    _register_new(monkeypatch)
    out = tmp_path / "mpc"
    run_mpc(["mpc-diff-lissajous"], out=out, quick=True)
    summary = json.loads((out / "mpc.json").read_text())["cases"][0]
    assert summary["name"] == "mpc-diff-lissajous" and summary["t_final_s"] == 1.0
    assert [r["run"] for r in summary["runs"]] == ["mpc", "ct_paper"]
    assert summary["runs"][1]["label"] == "the paper's law, Table 4 gains"
    for f in ("mpc.npz", "ct_paper.npz", "errors.png", "torques.png", "solve_time.png", "compare_position.png"):
        assert (out / "mpc-diff-lissajous" / f).is_file(), f
