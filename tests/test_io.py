"""Result files are written atomically."""

from __future__ import annotations

import errno
import json
import os

import numpy as np
import pytest

from mmdyn import io
from mmdyn.exceptions import OutputWriteError


def test_write_json_and_npz(tmp_path):
    io.write_json(tmp_path / "a" / "m.json", {"x": np.float64(1.5), "nan": float("nan"), "v": np.arange(3)})
    assert json.loads((tmp_path / "a" / "m.json").read_text()) == {"x": 1.5, "nan": None, "v": [0, 1, 2]}
    io.write_npz(tmp_path / "d.npz", t=np.linspace(0, 1, 5))
    np.testing.assert_allclose(np.load(tmp_path / "d.npz")["t"], np.linspace(0, 1, 5))


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "r.json"
    io.write_json(target, {"ok": 1})
    with pytest.raises(TypeError):
        io.write_json(target, {"bad": object()})
    assert json.loads(target.read_text()) == {"ok": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_result_files_follow_the_umask(tmp_path):
    import os
    import stat

    path = io.write_text(tmp_path / "r.md", "x")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


# ----------------------------------------------------------------------------- failed writes
def _fail_writes(monkeypatch, root, *, after: int = 0, call: str = "write", name: str = ""):
    """Make ``os.<call>`` on files under ``root`` (whose name holds ``name``) write ``after``
    bytes (at most, once) and then fail with ENOSPC, as a full disk does; other files (the
    terminal, pytest's) are untouched."""
    real = getattr(os, call)
    state = {"left": after}

    def full(fd, data, *rest):
        try:
            where = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            where = ""
        if not where.startswith(str(root)) or name not in os.path.basename(where):
            return real(fd, data, *rest)
        if state["left"] > 0:
            n = real(fd, bytes(data[: state["left"]]), *rest)
            state["left"] = 0
            return n
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, call, full)


WRITERS = {
    "write_bytes": lambda p: io.write_bytes(p, b"new" * 1000),
    "write_text": lambda p: io.write_text(p, "new" * 1000),
    "write_json": lambda p: io.write_json(p, {"new": list(range(1000))}),
    "write_npz": lambda p: io.write_npz(p, t=np.arange(1000.0)),
}


@pytest.mark.parametrize("writer", sorted(WRITERS))
def test_a_full_disk_is_one_line_naming_the_path(tmp_path, monkeypatch, writer):
    target = tmp_path / "r.out"
    target.write_bytes(b"old")
    _fail_writes(monkeypatch, tmp_path)
    with pytest.raises(OutputWriteError) as err:
        WRITERS[writer](target)
    msg = str(err.value)
    assert msg.startswith(f"cannot write {target} (No space left on device); free disk space") and "\n" not in msg
    assert isinstance(err.value, OSError) and err.value.errno == errno.ENOSPC  # (what it was before, an OSError)
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["r.out"]


@pytest.mark.parametrize("writer", [*sorted(WRITERS), "atomic_path"])
@pytest.mark.parametrize("existed", [True, False])
def test_a_half_written_file_never_appears_under_its_final_name(tmp_path, monkeypatch, writer, existed):
    out = tmp_path / "o"
    with io.OutputFolder(out):
        if existed:
            io.write_bytes(out / "r.out", b"old")
    _fail_writes(monkeypatch, tmp_path, after=100, name="r.out")  # a part is written, then the disk is full
    with io.OutputFolder(out) as f, pytest.raises(OutputWriteError, match=r"r\.out \(No space left on device\)"):
        if writer == "atomic_path":
            with io.atomic_path(out / "r.out") as tmp, open(tmp, "wb") as fh:  # e.g. savefig(tmp)
                for _ in range(2):
                    os.write(fh.fileno(), b"new" * 500)
        else:
            WRITERS[writer](out / "r.out")
        monkeypatch.undo()
    if existed:
        assert (out / "r.out").read_bytes() == b"old"
    assert sorted(p.name for p in out.iterdir()) == sorted({io.MANIFEST, io.LOCK} | ({"r.out"} if existed else set()))
    manifest = json.loads((out / io.MANIFEST).read_text())
    assert manifest["files"] == (["r.out"] if existed else []) and f.files == set(manifest["files"])
    assert [t for t in manifest["temporary"] if "r.out" in t] == []  # (only the manifest's next one)


def test_a_full_disk_in_a_command_is_one_line_naming_the_path(tmp_path, monkeypatch, capsys):
    from mmdyn.cli import main

    out = tmp_path / "o"
    for call in ("write", "pwrite"):  # the manifest, the lock file
        _fail_writes(monkeypatch, tmp_path, call=call)
        assert main(["reproduce", "omni", "--quick", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "Traceback" not in err[0], err
        assert err[0].startswith(f"mmdyn reproduce: error: cannot write {out}/.mmdyn") and (
            "(No space left on device); free disk space" in err[0]
        )
        monkeypatch.undo()
