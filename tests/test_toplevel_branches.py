"""Branches of the top-level modules and of ``mmdyn.validation`` that the rest of the suite
leaves out (issue 28): the rare paths of the atomic writers and output folders, the CLI's
argument parsers and error exits, the overflow diagnosis, the validation report's layout."""

from __future__ import annotations

import errno
import os
import runpy
import socket
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import mmdyn
from mmdyn import cli, io
from mmdyn.exceptions import (
    DimensionError,
    InvalidArgumentError,
    InvalidStateError,
    JointNotFoundError,
    MmdynError,
    NumericOverflowError,
    OutputLinkError,
    OutputPathError,
    OutputWriteError,
)

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def diff():
    return mmdyn.load("diff")


# ------------------------------------------------------------------------------------ io.py


def test_link_target_of_a_missing_path_is_a_question_mark(tmp_path):
    assert io._link_target(tmp_path / "missing") == "?"


def test_write_error_for_permission_names_permissions_and_the_option():
    err = io._write_error(Path("/r/o.json"), PermissionError(errno.EACCES, "Permission denied"), "--out")
    assert str(err) == (
        "cannot write /r/o.json (Permission denied); check that the folder is writable (permissions, "
        "a read-only disk), or give another --out folder"
    )
    assert err.errno == errno.EACCES


def test_recorded_temporary_name_taken_falls_back_to_a_fresh_one(tmp_path):
    taken = tmp_path / ".a.json.abcdefgh.tmp"
    taken.write_text("not ours")
    tmp, new = io._open_temp(tmp_path / "a.json", None, taken.name)
    try:
        assert tmp.path != taken and tmp.path.parent == tmp_path and tmp.path.name.startswith(".a.json.")
        assert new is False
    finally:
        os.close(tmp.fd)
        os.unlink(tmp.path)
    assert taken.read_text() == "not ours"


def test_temporary_name_collisions_in_an_open_folder(tmp_path, monkeypatch):
    out = tmp_path / "out"
    real = io._temp_name
    with io.OutputFolder(out) as folder:
        clash = out / ".r.txt.aaaaaaaa.tmp"
        clash.write_text("someone else's")
        names = iter([clash.name])

        def once(name):  # the first try collides, the next is fresh
            return next(names, None) or real(name) if name != io.MANIFEST else real(name)

        monkeypatch.setattr(io, "_temp_name", once)
        io.write_text(out / "r.txt", "mine")
        assert (out / "r.txt").read_text() == "mine" and clash.read_text() == "someone else's"
        assert "r.txt" in folder.files and not folder._temps

        monkeypatch.setattr(io, "_temp_name", lambda name: clash.name if name != io.MANIFEST else real(name))
        with pytest.raises(OutputWriteError, match=r"no unused temporary file name in .* after 100 tries"):
            io.write_text(out / "s.txt", "never")
        assert "s.txt" not in folder.files and not (out / "s.txt").exists()


def test_atomic_path_replaces_the_file_on_success(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("old")
    with io.atomic_path(p) as tmp:
        assert tmp != p and tmp.parent == tmp_path
        tmp.write_text("new")
        assert p.read_text() == "old"
    assert p.read_text() == "new"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.txt"]


def test_writes_go_to_the_innermost_open_folder_only(tmp_path):
    a, bc = tmp_path / "a", tmp_path / "b" / "c"
    with io.OutputFolder(a) as fa, io.OutputFolder(bc) as fbc:
        io.write_text(a / "x.txt", "1")  # the longer bc is looked at first, and skipped
        io.write_text(tmp_path / "elsewhere.txt", "2")  # in no open folder
        assert fa.files == {"x.txt"} and fbc.files == set()
    assert (tmp_path / "elsewhere.txt").read_text() == "2"


def test_open_append_in_a_missing_folder_names_the_path(tmp_path):
    p = tmp_path / "nodir" / "log.txt"
    with pytest.raises(OutputWriteError, match=r"cannot write .*log.txt \(No such file or directory\); check the path"):
        io.open_append(p)


def test_to_jsonable_converts_numpy_scalars_and_paths():
    got = io.to_jsonable({"i": np.int64(3), "b": np.bool_(True), "p": Path("/a/b"), "f": np.float32(np.inf)})
    assert got == {"i": 3, "b": True, "p": "/a/b", "f": None}
    assert type(got["i"]) is int and type(got["b"]) is bool


def test_check_output_dir_not_writable(tmp_path, monkeypatch):
    monkeypatch.setattr(io.os, "access", lambda *a, **k: False)
    with pytest.raises(OutputPathError, match=r"is not writable \(permission denied\); give a folder you can write"):
        io.check_output_dir(tmp_path / "new", option="--out")


def test_check_output_file_creates_the_folder_and_leaves_nothing(tmp_path):
    p = tmp_path / "sub" / "r.json"
    assert io.check_output_file(p) == p
    assert (tmp_path / "sub").is_dir() and list((tmp_path / "sub").iterdir()) == []


def test_lock_file_that_is_a_socket_is_refused(tmp_path, monkeypatch):
    folder = tmp_path / "o"
    folder.mkdir()
    monkeypatch.chdir(folder)  # (a short name: socket paths are limited to ~100 bytes)
    s = socket.socket(socket.AF_UNIX)
    try:
        s.bind(io.LOCK)
        with pytest.raises(OutputLinkError, match=r"\.mmdyn\.lock is not a regular file, not an mmdyn lock file"):
            io.FolderLock(folder).acquire()
    finally:
        s.close()


def test_releasing_a_lock_not_held_does_nothing(tmp_path):
    lock = io.FolderLock(tmp_path)
    lock.release()
    assert lock._fd is None and not (tmp_path / io.LOCK).exists()


@pytest.mark.parametrize("content", ["not json", "[1, 2]", '{"files": 3}'])
def test_unreadable_manifest_counts_as_none(tmp_path, content):
    (tmp_path / io.MANIFEST).write_text(content)
    assert io.OutputFolder(tmp_path)._read_manifest() == (set(), set())


def test_oversized_manifest_counts_as_none(tmp_path, monkeypatch):
    (tmp_path / io.MANIFEST).write_text('{"files": ["a.txt"]}')
    assert io.OutputFolder(tmp_path)._read_manifest() == ({"a.txt"}, set())
    monkeypatch.setattr(io, "_MANIFEST_MAX", 4)
    assert io.OutputFolder(tmp_path)._read_manifest() == (set(), set())


def test_record_adds_a_file_to_the_manifest_once(tmp_path, monkeypatch):
    with io.OutputFolder(tmp_path / "o") as folder:
        (tmp_path / "o" / "made.bin").write_bytes(b"x")
        folder.record(tmp_path / "o" / "made.bin")
        assert "made.bin" in io.OutputFolder(tmp_path / "o")._read_manifest()[0]
        calls = []
        monkeypatch.setattr(folder, "_write_manifest", lambda: calls.append(1))
        folder.record(tmp_path / "o" / "made.bin")
        assert calls == []


def test_a_write_whose_manifest_update_fails_is_not_recorded(tmp_path, monkeypatch):
    out = tmp_path / "o"
    with io.OutputFolder(out) as folder:

        def full():
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(folder, "_write_manifest", full)
        with pytest.raises(OutputWriteError, match=r"cannot write .*new.txt \(No space left on device\); free disk"):
            io.write_text(out / "new.txt", "x")
        assert "new.txt" not in folder.files and not folder._temps and not (out / "new.txt").exists()


def test_an_unreadable_subfolder_is_skipped_by_the_scan(tmp_path, monkeypatch):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        io.write_text(out / "sub" / "a.txt", "1")
    real = os.scandir

    def scandir(p):
        if Path(p).name == "sub":
            raise PermissionError(errno.EACCES, "Permission denied", str(p))
        return real(p)

    monkeypatch.setattr(io.os, "scandir", scandir)
    folder = io.OutputFolder(out)
    folder.files = {"sub/a.txt"}
    assert folder._scan(clean=False) == []


def test_a_folder_open_twice_in_one_process_is_refused(tmp_path, monkeypatch):
    class NoLock:  # (the flock would refuse the second opening first)
        def __init__(self, *a, **k):
            pass

        def acquire(self):
            return self

        def release(self):
            pass

    monkeypatch.setattr(io, "FolderLock", NoLock)
    out = tmp_path / "o"
    with io.OutputFolder(out) as first:
        second = io.OutputFolder(out)
        with pytest.raises(OutputPathError, match=r"is already open for writing in this process"):
            second.open()
        assert io._ACTIVE[out.absolute()] is first
    assert out.absolute() not in io._ACTIVE


def test_closing_a_folder_never_opened_does_nothing(tmp_path):
    folder = io.OutputFolder(tmp_path / "never")
    folder.close()
    assert not (tmp_path / "never").exists()


# ------------------------------------------------------------------------------ overflow.py


def _fake(D, P, Ceta):
    terms = SimpleNamespace(D=np.asarray(D, float), P=np.asarray(P, float), Ceta=np.asarray(Ceta, float))
    return SimpleNamespace(
        dynamics=SimpleNamespace(terms=lambda q, eta, coriolis_matrix: terms),
        actuator_names=("m1", "m2"),
        eta_names=("v", "w"),
        eta_units=("m/s", "rad/s"),
    )


def test_overflow_blames_q_when_D_is_not_finite():
    from mmdyn.overflow import terms_overflow

    err = terms_overflow(
        _fake([[np.nan, 0], [0, 1]], np.eye(2), [0, 0]), np.array([1.0, np.inf]), np.zeros(2), np.zeros(2)
    )
    assert isinstance(err, NumericOverflowError) and err.quantity == "q"
    assert "the reduced inertia D̄ is not finite at this configuration (q entries [1] non-finite); check q" in str(err)


def test_overflow_blames_the_velocity_when_C_eta_overflows():
    from mmdyn.overflow import terms_overflow

    err = terms_overflow(_fake(np.eye(2), np.eye(2), [np.inf, 0]), np.zeros(2), np.array([1.0, 2e160]), np.zeros(2))
    assert err.quantity == "eta" and "the reduced velocity w = 2e+160 rad/s is too large" in str(err)


def test_overflow_of_the_solve_blames_the_larger_term():
    from mmdyn.overflow import terms_overflow

    tiny = [[1e-300, 0], [0, 1]]
    err = terms_overflow(_fake(tiny, np.eye(2), [0, 0]), np.zeros(2), np.zeros(2), np.array([1e10, 0]))
    assert err.quantity == "tau" and "the torque m1 = 1e+10 N·m is too large" in str(err)
    err = terms_overflow(_fake(tiny, np.eye(2), [-1e10, 0]), np.zeros(2), np.array([3.0, 0]), np.zeros(2))
    assert err.quantity == "eta" and "the reduced velocity v = 3 m/s is too large" in str(err)
    singular = _fake(np.zeros((2, 2)), np.eye(2), [0, 0])
    err = terms_overflow(singular, np.zeros(2), np.zeros(2), np.array([0.0, 5.0]))
    assert err.quantity == "tau" and "m2 = 5 N·m" in str(err)
    assert terms_overflow(_fake(np.eye(2), np.eye(2), [0, 0]), np.zeros(2), np.zeros(2), np.ones(2)) is None


def test_eta_dot_overflow_without_a_culprit_says_so():
    from mmdyn.overflow import eta_dot_overflow

    err = eta_dot_overflow(_fake(np.eye(2), np.eye(2), [0, 0]), np.zeros(2), np.zeros(2), np.ones(2))
    assert "eta_dot: the forward dynamics returned a non-finite η̇ from finite q, η and τ" in str(err)


# ------------------------------------------------------------------- _lazy, conventions, main


def test_unknown_attribute_of_the_package_is_an_attribute_error():
    with pytest.raises(AttributeError, match=r"module 'mmdyn' has no attribute 'no_such_thing'"):
        mmdyn.no_such_thing  # noqa: B018


def test_conventions_base_pose_and_frame_changes():
    from mmdyn.conventions import base_pose, body_to_world, world_to_body

    th = np.pi / 6
    assert base_pose(np.array([1.0, 2.0, np.cos(th), np.sin(th), 0.0])) == pytest.approx((1.0, 2.0, th))
    w = body_to_world(th, [1.0, 0.0, 0.5])
    np.testing.assert_allclose(w, [np.cos(th), np.sin(th), 0.5], atol=1e-15)
    np.testing.assert_allclose(world_to_body(th, w), [1.0, 0.0, 0.5], atol=1e-15)


def test_python_dash_m_mmdyn_runs_the_cli(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["mmdyn", "robots"])
    monkeypatch.delitem(sys.modules, "mmdyn.__main__", raising=False)
    with pytest.raises(SystemExit) as exc:
        runpy.run_module("mmdyn", run_name="__main__")
    assert exc.value.code == 0
    assert "tiago_dual" in capsys.readouterr().out


# ------------------------------------------------------------------------------------ cli.py


@pytest.mark.parametrize(
    ("parse", "text", "message"),
    [
        (cli._xacro_env, "=x", "give NAME=VALUE, e.g. ROBOT_MODEL=mobile_base"),
        (cli._lock_joint, "j=soft", "give JOINT=VALUE (m or rad)"),
        (cli._roller_angles, "a=45,b=x", "give degrees (45) or JOINT=DEG,JOINT=DEG"),
    ],
)
def test_cli_option_parsers_refuse_bad_values(parse, text, message):
    import argparse

    with pytest.raises(argparse.ArgumentTypeError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse(text)


def test_cli_option_parsers_accept_good_values():
    assert cli._xacro_env(" ROBOT = tiago") == ("ROBOT", " tiago")
    assert cli._lock_joint("susp=0.25") == ("susp", 0.25)
    assert cli._roller_angles("a=45, b=-45") == {"a": 45.0, "b": -45.0}


def test_cli_mmdyn_error_exits_2_with_one_line(capsys):
    assert cli.main(["info", "no_such_robot_xyz"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mmdyn info: error: unknown robot 'no_such_robot_xyz'. Known robots: diff, omni")
    assert err.count("\n") == 1


def test_cli_interrupt_exits_130(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "cmd_robots", interrupted)
    assert cli.main(["robots"]) == 130
    assert capsys.readouterr().err == "mmdyn robots: interrupted\n"


def test_cli_skips_absent_layers_and_reraises_other_missing_modules(monkeypatch):
    monkeypatch.setattr(cli, "PLUGINS", ("mmdyn.no_such_layer",))
    parser = cli.build_parser()
    assert "robots" in parser.format_help() and "no_such_layer" not in parser.format_help()

    def broken(name):
        raise ModuleNotFoundError("No module named 'acme'", name="acme")

    monkeypatch.setattr(cli.importlib, "import_module", broken)
    with pytest.raises(ModuleNotFoundError, match="acme"):
        cli.build_parser()


def test_cli_info_prints_armature_friction_and_unsupported_transmissions(tmp_path, capsys):
    text = (DATA / "actuation" / "ros1_tiago_form.urdf").read_text()
    i = text.index('<transmission name="joint2_trans">')
    text = text[:i] + text[i:].replace(
        "transmission_interface/SimpleTransmission", "pr2_mechanism_model/PR2GripperTransmission", 1
    )
    (tmp_path / "r.urdf").write_text(text)
    assert cli.main(["info", str(tmp_path / "r.urdf")]) == 0
    out = capsys.readouterr().out
    assert "  armature joint1: 2.5 (n²·J = 50²·0.001 from 'joint1_motor')\n" in out
    assert "  joint friction (<dynamics>, switch off with --no-joint-damping/--no-joint-friction): " in out
    assert "joint1 d=0.5 f=0.2" in out
    assert "  transmission joint2_trans (pr2_mechanism_model/PR2GripperTransmission): " in out
    assert "undriven reduced velocities (1;" in out and "joint2" in out.split("undriven reduced velocities")[1]


# ------------------------------------------------------------------ robot, jointtable, kinematics


def test_robot_kinds_hint_and_repr(diff):
    from mmdyn.robot import _kinds_hint

    assert "differential" in _kinds_hint()
    assert repr(diff) == "MobileManipulator('diff': differential base, nq=10, nv=7, n_eta=4, nu=4)"


def test_joint_order_must_be_names_of_joints():
    with pytest.raises(InvalidArgumentError, match=r"joint_order must be a list of joint names, not 'phi1_joint'"):
        mmdyn.load("diff", joint_order="phi1_joint")
    with pytest.raises(JointNotFoundError, match="nope_joint"):
        mmdyn.load("diff", joint_order=["nope_joint"])


def test_configuration_joints_as_a_sequence(diff):
    q = diff.configuration(0.5, -1.0, 0.3, joints=[0.2, -0.4])
    assert q[0] == 0.5 and q[1] == -1.0 and np.arctan2(q[3], q[2]) == pytest.approx(0.3)
    m = diff.model
    assert q[m.idx_qs[m.getJointId("phi1_joint")]] == 0.2 and q[m.idx_qs[m.getJointId("phi2_joint")]] == -0.4
    with pytest.raises(DimensionError, match=r"joints: give 2 values for"):
        diff.configuration(0.0, 0.0, 0.0, joints=[1.0, 2.0, 3.0])


def test_joint_table_lookups_name_the_candidates(diff):
    table = diff.joint_table()
    assert table.joint("phi1_joint").name == "phi1_joint"
    with pytest.raises(JointNotFoundError, match="phi_1_joint"):
        table.joint("phi_1_joint")
    with pytest.raises(JointNotFoundError, match="wheel_middle_joint"):
        table.actuator("wheel_middle_joint")


def test_inverse_kinematics_refuses_bad_arguments(diff):
    from mmdyn.kinematics import inverse_kinematics

    with pytest.raises(DimensionError, match=r"target must be a world position \[x, y, z\] in m, got 'far'"):
        inverse_kinematics(diff, "far")
    with pytest.raises(DimensionError, match=r"orientation must be a 3×3 rotation matrix, got 'up'"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], orientation="up")
    with pytest.raises(InvalidStateError, match=r"orientation has non-finite entries"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], orientation=np.full((3, 3), np.nan))
    with pytest.raises(InvalidArgumentError, match=r"joints must be one of \['arm', 'all'\], got 'legs'"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], joints="legs")
    with pytest.raises(InvalidArgumentError, match=r"tol must be a finite number > 0, got 0"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], tol=0)
    # damping: zero is allowed (plain least squares), a negative value is refused as its message says
    with pytest.raises(InvalidArgumentError, match=r"damping must be a finite number >= 0, got -0.5"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], damping=-0.5)
    with pytest.raises(InvalidArgumentError, match=r"max_step must be a finite number > 0, got 0.0"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], max_step=0.0)


# ------------------------------------------------------------------------- validation report


def _entry(quantity, label, index, verdict="mismatch", ref=None):
    from mmdyn.validation.compare import Entry

    return Entry(quantity, index, label, max_abs=1.0, scale=1.0, samples=2, ref_vs_mmdyn=ref, ref_vs_paper=ref,
                 verdict=verdict, max_rel=0.5)  # fmt: skip


def test_robot_section_diagnoses_and_engine_cases(monkeypatch):
    from mmdyn.validation import engines, report

    res = {
        "entries": [
            _entry("C q̇ terms", "row 1 (x_m): w^2", (0, 3, 3), ref=1e-9),  # diagnosed
            _entry("C q̇ terms", "row 4 (q1): vx*vy", (3, 0, 1)),  # no diagnosis
            _entry("C q̇ (world)", "row 1", (0,)),  # follows from row 1's terms
            _entry("C q̇ (world)", "row 2", (1,)),  # row 2 has no bad terms: no diagnosis
            _entry("M", "M[1,1]", (0, 0)),  # neither
            _entry("M", "M[2,2]", (1, 1), verdict="match"),
        ],
        "samples": 20,
        "parameter_sets": 2,
        "paper_C_skew_violation": 0.25,
        "forward_dynamics": {"max_abs_diff": 1e-12, "max_abs_eta_dot": 3.0, "model": "(23)"},
        "alternative_convention_mismatching_terms": 7,
    }
    loads = []
    monkeypatch.setattr(mmdyn, "load", lambda name, params=None: loads.append(params) or name)

    def compare(robot, seed):
        if len(loads) > 2:
            raise MmdynError("the model has a zero mass")
        return {"robot": robot, "M_max_rel_diff": 1e-10, "bias_max_rel_diff": 2e-10, "states": 5}

    monkeypatch.setattr(engines, "compare_with_mujoco", compare)
    sec = report._robot_section("omni", res, symbolic=False, engine=True, seed=4)
    diags = [m["diagnosis"] for m in sec["mismatches"]]
    assert diags[0]["entries"] == "C_13" and "symbolic" not in diags[0]
    assert diags[1] is None and diags[3] is None and diags[4] is None
    assert diags[2]["kind"] == "follows from its terms" and diags[2]["entries"] == "row 1"
    assert [r["label"] for r in sec["independent_reference_on_mismatches"]] == ["row 1 (x_m): w^2"]
    assert sec["alternative_convention_mismatching_terms"] == 7 and sec["paper_C_is_skew_consistent"] is False
    assert sec["worst_relative_error_of_matches"] == {"M": 0.5}
    assert [e["case"] for e in sec["engine"]] == ["table values"] + [f"random parameters #{i}" for i in (1, 2, 3)]
    assert loads[0] is None and all(isinstance(p, dict) for p in loads[1:])
    assert "refused" not in sec["engine"][1] and sec["engine"][2]["refused"] == "the model has a zero mass"


def _section(**over):
    sec = {
        "samples": 10,
        "parameter_sets": 1,
        "conventions": "Conventions text.",
        "summary": {"M": {"match": 2, "mismatch": 1}},
        "worst_relative_error_of_matches": {},
        "paper_C_skew_violation": 1e-9,
        "paper_C_is_skew_consistent": True,
        "forward_dynamics": {"max_abs_diff": 1e-12, "max_abs_eta_dot": 3.0, "model": "(23)"},
        "mismatches": [],
        "symbolic_differences": {},
    }
    return sec | over


def test_markdown_report_layout():
    from mmdyn.validation.report import _markdown

    bad = {"quantity": "C q̇ terms", "label": "row 2: w^2", "max_rel": 0.5, "ref_vs_mmdyn": None, "ref_vs_paper": 0.1}
    rep = {
        "mmdyn_version": "9.9",
        "date": "2024-01-01",
        "machine": "CPython",
        "seed": 3,
        "verdict": "1 mismatch(es) without a diagnosis",
        "robots": {
            "omni": _section(
                alternative_convention_mismatching_terms=5,
                forward_dynamics={"(26)": {"max_abs_diff": 2e-3, "max_abs_eta_dot": 4.0}},
                engine=[
                    {"case": "table values", "M_max_rel_diff": 1e-10, "bias_max_rel_diff": 2e-10, "states": 5},
                    {"case": "random parameters #1", "refused": "no mass"},
                ],
                mismatches=[
                    bad | {"diagnosis": None},
                    bad | {"diagnosis": {"kind": "paper error", "entries": "C_23", "text": "Y φ̇ missing."}},
                ],
                symbolic_differences={"row 2: w^2": {"printed": "0", "derived": "Y", "printed_minus_derived": "-Y"}},
            ),
            "diff": _section(),
        },
    }
    md = _markdown(rep)
    assert "mmdyn 9.9, 2024-01-01, CPython, seed 3." in md and "**Verdict: 1 mismatch(es) without a diagnosis.**" in md
    assert "gives 5 mismatching terms (against 2 with (25))" in md
    assert "- Whole model, (26): max |η̇_paper − η̇_mmdyn| = 2.00e-03 (η̇ up to 4)" in md
    assert "- MuJoCo, table values: M max rel. diff 1.00e-10, bias (C q̇ + G) max rel. diff 2.00e-10 (5 states)." in md
    assert "- MuJoCo, random parameters #1: refused — no mass" in md
    assert "| C q̇ terms row 2: w^2 | 0.5 | — / 1.00e-01 | **UNDIAGNOSED** |" in md
    assert "| *paper error* (C_23): Y φ̇ missing. |" in md
    assert "- row 2: w^2: printed `0`, derived `Y`, printed − derived = `-Y`" in md
    diff_part = md.split("## diff")[1]
    assert "**No mismatches.**" in diff_part and "- Whole model, (23): max" in diff_part
    assert "| M | 3 | 2 | 1 | — |" in diff_part and "MuJoCo" not in diff_part


def test_validate_command_refuses_no_samples(tmp_path, capsys):
    assert cli.main(["validate", "--samples", "0", "--out", str(tmp_path / "v")]) == 2
    assert "mmdyn validate: error: --samples must be >= 1, got 0" in capsys.readouterr().err
    assert not (tmp_path / "v").exists()


def test_validate_command_with_progress(tmp_path, capsys, monkeypatch):
    from mmdyn.validation import report

    seen = []

    def fake_run(robots, samples, seed, *, symbolic, engine, progress):
        seen.append((robots, samples, seed, symbolic, engine, list(progress(range(3), "diff"))))
        sec = {"samples": samples, "summary": {"M": {"match": 4, "mismatch": 0}}, "mismatches": []}
        return {"robots": {"diff": sec}, "verdict": "every mismatch has a diagnosis", "undiagnosed": []}

    monkeypatch.setattr(report, "run_validation", fake_run)
    monkeypatch.setattr(report, "write_report", lambda rep, out: (Path(out) / "validation.md", Path(out) / "v.json"))
    assert cli.main(["validate", "diff", "--samples", "2", "--out", str(tmp_path / "v")]) == 0
    assert seen == [(("diff",), 2, 0, True, True, [0, 1, 2])]
    out = capsys.readouterr().out
    assert "diff: 2 samples, 4 entries match, 0 mismatches" in out and "every mismatch has a diagnosis (" in out


# ------------------------------------------------------------------------------- more misses


def test_cli_broken_pipe_exits_0_quietly(monkeypatch):
    import io as stdio

    def piped(args):
        raise BrokenPipeError(errno.EPIPE, "Broken pipe")

    err = stdio.StringIO()
    monkeypatch.setattr(cli, "cmd_robots", piped)
    monkeypatch.setattr(sys, "stderr", err)
    assert cli.main(["robots"]) == 0
    assert err.closed


def test_cli_info_notes_unused_wheel_like_joints(diff, monkeypatch, capsys):
    info = diff.info()
    monkeypatch.setattr(diff, "info", lambda: info | {"unused_wheel_like_joints": ["spare_wheel_joint"]})
    monkeypatch.setattr(cli, "load_robot", lambda args: diff)
    assert cli.main(["info", "diff"]) == 0
    out = capsys.readouterr().out
    assert "  note: joints that look like wheels but are independent (not the base's): spare_wheel_joint\n" in out


def test_dir_of_the_package_lists_the_lazy_names():
    names = dir(mmdyn)
    assert set(mmdyn.__dict__["_lazy_exports"]) <= set(names) and "load" in names and names == sorted(names)


def test_available_is_false_for_names_find_spec_refuses():
    from mmdyn.optional import available

    assert available("no_such_package_xyz.sub") is False  # ModuleNotFoundError from the parent
    assert available("") is False  # ValueError: empty module name
    assert available("numpy") is True


def test_missing_mujoco_names_the_extra(monkeypatch):
    from mmdyn.exceptions import MissingDependencyError
    from mmdyn.validation.engines import _import_mujoco

    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(
        MissingDependencyError, match=r"the engine cross-check needs MuJoCo .*pip install 'mmdyn\[validate\]'"
    ):
        _import_mujoco()


def test_reference_term_labels():
    from mmdyn.validation.reference import term_labels

    assert term_labels(["v", "w"]) == {(0, 0): "v^2", (0, 1): "v*w", (1, 1): "w^2"}


def test_overflow_blames_the_torque_when_P_tau_overflows():
    from mmdyn.overflow import terms_overflow

    robot = _fake(np.eye(2), [[10.0, 0], [0, 1]], [0, 0])
    err = terms_overflow(robot, np.zeros(2), np.zeros(2), np.array([1e308, 2.0]))
    assert err.quantity == "tau" and "the torque m1 = 1e+308 N·m is too large" in str(err)


def test_inverse_kinematics_without_an_end_effector_or_with_negative_iterations(diff, monkeypatch):
    from mmdyn.kinematics import inverse_kinematics

    with pytest.raises(InvalidArgumentError, match=r"max_iter must be >= 0, got -1"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5], max_iter=-1)
    monkeypatch.setattr(diff, "ee_frame", None)
    with pytest.raises(InvalidArgumentError, match=r"diff: the model has no link frame to aim .*pass frame=NAME"):
        inverse_kinematics(diff, [1.0, 0.0, 0.5])


def test_joint_table_dict_turns_non_finite_numbers_into_null(diff):
    import dataclasses

    table = diff.joint_table()
    row = dataclasses.replace(table.joints[-1], effort_limit=float("inf"))
    got = dataclasses.replace(table, joints=(row,)).to_dict()
    assert got["joints"][0]["effort_limit"] is None and got["joints"][0]["name"] == row.name


def test_lock_file_that_cannot_be_opened_names_the_folder(tmp_path, monkeypatch):
    real = os.open

    def denied(path, *a, **k):
        if Path(path).name == io.LOCK:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real(path, *a, **k)

    monkeypatch.setattr(io.os, "open", denied)
    with pytest.raises(
        OutputPathError, match=r"cannot write in the output folder .* \(Permission denied\); choose another --out"
    ):
        io.FolderLock(tmp_path / "o").acquire()


def test_actuators_and_armature_options_are_checked():
    with pytest.raises(MmdynError, match=r"actuators='bogus': give joint names, or 'all' \(every joint that moves\)"):
        mmdyn.load("diff", actuators="bogus")
    every = mmdyn.load("diff", actuators=["all"])
    assert every.info()["actuation"]["how"] == "actuators='all': every joint that moves, 1:1"
    assert every.actuator_names == ("wheel_right_joint", "wheel_left_joint", "phi1_joint", "phi2_joint")
    with pytest.raises(JointNotFoundError, match=r"no actuated joint named 'nope' in the model"):
        mmdyn.load("diff", actuators=["phi1_joint", "nope"])
    same = mmdyn.load("diff", armature=0.01)
    np.testing.assert_array_equal(same.model.armature, [0, 0, 0, 0.01, 0.01, 0.01, 0.01])
    for bad, shown in ((-1, "-1"), ("heavy", "'heavy'")):
        with pytest.raises(MmdynError, match=rf"armature={shown} for joint 'phi1_joint': give a finite number ≥ 0"):
            mmdyn.load("diff", armature={"phi1_joint": bad})
    with pytest.raises(JointNotFoundError, match=r"no armature joint named 'nope' in the model"):
        mmdyn.load("diff", armature={"nope": 0.1})


def test_unknown_caster_mode_names_both_modes():
    with pytest.raises(MmdynError, match=r"casters='sliding': use 'rolling' .* or 'lock'"):
        mmdyn.load("diff", casters="sliding")
