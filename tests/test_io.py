"""Result files are written atomically."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mmdyn import io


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
