"""The first-use compile note: printed when numba starts compiling, never before an error.

`mmdyn.cli.main` prints :func:`mmdyn.cli.first_use_note` through
:func:`mmdyn.cli.note_at_first_compile`, so a simulating command that fails at once on bad
input (an unknown case or robot, a bad ``--out``) prints only its one-line error.
"""

from __future__ import annotations

import io

import pytest

pytest.importorskip("numba")

from mmdyn.cli import main, note_at_first_compile  # noqa: E402

NOTE = "mmdyn: compiling the simulation kernels"


@pytest.fixture
def not_compiled(monkeypatch):
    """Make :func:`mmdyn.cli.first_use_note` believe the kernels are not compiled yet."""
    import mmdyn.fast.cache

    monkeypatch.setattr(mmdyn.fast, "compiled_on_disk", lambda root=None: False)  # the interface's name


def _fresh_kernel():
    """A new numba function: its first call really compiles (nothing cached)."""
    from numba import njit

    return njit(lambda x: x + 1)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["reproduce", "nosuch-case"], "unknown case 'nosuch-case'"),
        (["sweep", "nosuch"], "unknown case 'nosuch'"),
        (["tune", "nosuch"], "unknown case 'nosuch'"),
        (["view", "nosuch-robot"], "unknown robot 'nosuch-robot'"),
        (["reproduce", "omni", "--quick", "--out", "{file}/x"], "is a file"),
    ],
)
def test_bad_input_gives_the_error_without_the_compile_note(not_compiled, tmp_path, capsys, argv, message):
    from mmdyn.cli import first_use_note

    assert first_use_note(argv[0]) is not None  # the note would be due
    (tmp_path / "file").write_text("")
    argv = [a.format(file=tmp_path / "file") for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert NOTE not in err


def test_a_simulating_command_that_compiles_prints_the_note_once(not_compiled, monkeypatch, capsys):
    import mmdyn.reproduce.cli

    def compiles(args):
        print("before", flush=True)
        assert _fresh_kernel()(1) == 2 and _fresh_kernel()(2.0) == 3.0  # two compiles, one note
        return 0

    monkeypatch.setattr(mmdyn.reproduce.cli, "cmd_reproduce", compiles)  # the parser takes it
    assert main(["reproduce", "omni"]) == 0
    out, err = capsys.readouterr()
    assert out == "before\n" and err.count(NOTE) == 1 and err.count("\n") == 1, err


def test_no_note_when_compiled_or_not_simulating(monkeypatch, capsys):
    import mmdyn.cli
    import mmdyn.fast.cache

    monkeypatch.setattr(mmdyn.fast, "compiled_on_disk", lambda root=None: True)
    monkeypatch.setattr(mmdyn.cli, "cmd_info", lambda args: int(_fresh_kernel()(1) != 2))
    monkeypatch.setattr(mmdyn.reproduce.cli, "cmd_reproduce", lambda args: int(_fresh_kernel()(1) != 2))
    assert main(["reproduce", "omni"]) == 0
    monkeypatch.setattr(mmdyn.fast, "compiled_on_disk", lambda root=None: False)  # the interface's name
    assert main(["info", "diff"]) == 0  # not a simulating command
    assert NOTE not in capsys.readouterr().err


def test_note_at_first_compile_only_inside_the_block():
    buf = io.StringIO()
    with note_at_first_compile("the note", file=buf):
        assert buf.getvalue() == ""  # nothing compiled yet
        _fresh_kernel()(1)
        _fresh_kernel()(1)
    _fresh_kernel()(1)  # the listener is gone
    with note_at_first_compile(None, file=buf):
        _fresh_kernel()(1)
    assert buf.getvalue() == "the note\n"
