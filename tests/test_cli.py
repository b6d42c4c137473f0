"""The command line: ``mmdyn info``, ``python -m mmdyn``, error exits."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from mmdyn.cli import main


def test_info_json(capsys):
    assert main(["info", "diff", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["nq"], info["nv"], info["n_eta"], info["nu"]) == (10, 7, 4, 4)
    assert info["total_mass_kg"] == pytest.approx(11.324)
    assert info["independent_coordinates"] == ["x", "y", "theta", "phi1_joint", "phi2_joint"]
    assert [a["joint"] for a in info["actuators"]] == [
        "wheel_right_joint",
        "wheel_left_joint",
        "phi1_joint",
        "phi2_joint",
    ]
    assert {j["name"] for j in info["joints"]} >= {"wheel_left_joint", "phi2_joint"}


def test_info_text_omni(capsys):
    assert main(["info", "omni"]) == 0
    out = capsys.readouterr().out
    assert "nq = 15   nv = 11   reduced dimension n_eta = 6" in out
    assert "link3_joint" in out and "passive, closed loop" in out
    assert "13.159 kg" in out


def test_info_unknown_robot_exits_2(capsys):
    assert main(["info", "difff"]) == 2
    err = capsys.readouterr().err
    assert "unknown robot 'difff'" in err and "diff" in err


def test_python_dash_m():
    out = subprocess.run(
        [sys.executable, "-m", "mmdyn", "info", "diff", "--json"], capture_output=True, text=True, check=True
    ).stdout
    assert json.loads(out)["name"] == "diff"


def test_first_use_note_only_for_simulating_commands_without_cached_kernels(tmp_path):
    from mmdyn.cli import first_use_note
    from mmdyn.fast.cache import compiled_on_disk

    assert first_use_note("reproduce", compiled=False).startswith("mmdyn: compiling the simulation kernels")
    assert first_use_note("reproduce", compiled=True) is None
    assert first_use_note("info", compiled=False) is None
    assert not compiled_on_disk(tmp_path)
    (tmp_path / "__pycache__").mkdir(parents=True)  # tmp_path as the kernel folder mmdyn/fast
    (tmp_path / "__pycache__" / "step._stage-120.py311.nbi").write_text("")
    assert compiled_on_disk(tmp_path)
