"""example-robot-data's TIAGo Pro and TIAGo Dual as built-in names.

* ``tiago_pro`` and ``tiago_dual`` are in :func:`mmdyn.known_robots` and ``mmdyn robots``;
* ``mmdyn.load("tiago_pro")`` is ``mmdyn.load(<erd path>, base="mecanum")`` and
  ``mmdyn.load("tiago_dual")`` is ``mmdyn.load(<erd path>)``: same sizes, η and actuator
  names, base kind, and η̇ bit for bit (``np.array_equal``) at 3 seeded random states with
  seeded random torques;
* the built-in's default options fill only the arguments left at None: an explicit
  ``base="mecanum_o"`` gives the O arrangement, ``base="swedish", roller_angle_deg=45`` the
  library's error (all rollers at +45° cannot move the base in every direction);
* the CLI: ``mmdyn info tiago_pro``, ``mmdyn track tiago_pro --quick`` (its meshes resolve,
  so the replay is written).

TIAGo Dual (102 dof, numpy path) is loaded once per form for the whole module.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn import cli
from mmdyn.description import describe
from mmdyn.description.robots import builtin_defaults
from mmdyn.exceptions import BaseDetectionError

pytest.importorskip("example_robot_data")


def _erd_urdf(sub: str, urdf: str) -> str:
    from example_robot_data.robots_loader import getModelPath

    return str(Path(getModelPath(sub)).resolve() / sub / urdf)


#: built-in name → (its example-robot-data path, the load options the path form needs)
PATH_FORM = {
    "tiago_pro": (("tiago_pro_description", "robots/tiago_pro.urdf"), {"base": "mecanum"}),
    "tiago_dual": (("tiago_description", "robots/tiago_dual.urdf"), {}),
}


@pytest.fixture(scope="module")
def pairs():
    """name → (built-in, path form), each loaded once for the module."""
    out = {}
    for name, (where, options) in PATH_FORM.items():
        from mmdyn.description.robots import BUILTIN_ACTUATION  # the built-ins keep <dynamics> friction off

        out[name] = (mmdyn.load(name), mmdyn.load(_erd_urdf(*where), **options, **BUILTIN_ACTUATION))
    return out


def test_names_are_known_robots(capsys):
    known = mmdyn.known_robots()
    assert {"tiago", "tiago_no_hand", "tiago_pro", "tiago_dual"} <= set(known)
    assert "mecanum" in known["tiago_pro"]
    assert cli.main(["robots"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == list(known)


def test_defaults_are_load_options_left_at_none():
    from mmdyn.description.robots import BUILTIN_ACTUATION

    fields = {f.name: f.default for f in dataclasses.fields(mmdyn.LoadOptions)}
    assert builtin_defaults("tiago_pro") == {"base": "mecanum", **BUILTIN_ACTUATION}
    assert builtin_defaults("tiago_dual") == dict(BUILTIN_ACTUATION) == builtin_defaults("tiago")
    assert builtin_defaults("no/such.urdf") == {}
    for name in mmdyn.known_robots():
        for key in builtin_defaults(name):
            assert key in fields and fields[key] is None, (name, key)


@pytest.mark.parametrize("name", list(PATH_FORM))
def test_builtin_equals_path_form(pairs, name):
    a, b = pairs[name]
    assert (a.nq, a.nv, a.n_eta, a.nu) == (b.nq, b.nv, b.n_eta, b.nu)
    assert a.eta_names == b.eta_names and a.actuator_names == b.actuator_names
    assert a.base_kind == b.base_kind == ("mecanum" if name == "tiago_pro" else "differential")
    assert a.info()["name"] == b.info()["name"] == name
    assert a.info()["source"] == b.info()["source"]
    rng = np.random.default_rng(13)
    for _ in range(3):
        q, eta = a.random_state(rng)
        tau = rng.normal(size=a.nu)
        fa, fb = a.eta_dot(q, eta, tau), b.eta_dot(q, eta, tau)
        assert np.all(np.isfinite(fa))
        assert np.array_equal(fa, fb), float(np.max(np.abs(fa - fb)))


def test_builtin_resolves_meshes_in_erd_share(pairs):
    """The built-ins resolve ``package://example-robot-data/...`` (as ``tiago``); the bare
    path form only searches the URDF's own folder."""
    tiago_dirs = describe("tiago").package_dirs
    for a, b in pairs.values():
        share = Path(a.description.package_dirs[0])
        assert (share / "example-robot-data").is_dir(), a.description.package_dirs
        assert a.description.package_dirs == tiago_dirs
        assert a.description.package_dirs != b.description.package_dirs


def test_explicit_base_overrides_the_default():
    o = mmdyn.load("tiago_pro", base="mecanum_o")
    assert o.base_kind == "mecanum_o" and o.info()["base"]["arrangement"] == "O"
    assert "base='mecanum_o'" in o.info()["base"]["found"]
    with pytest.raises(BaseDetectionError, match=r"swedish wheels cannot move the base in every direction"):
        mmdyn.load("tiago_pro", base="swedish", roller_angle_deg=45)


def test_cli_info_tiago_pro(capsys):
    assert cli.main(["info", "tiago_pro"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("tiago_pro  (") and "base: mecanum" in out and "X arrangement" in out


def test_cli_track_tiago_pro_quick(tmp_path, capsys):
    out = tmp_path / "track"
    # --quick's 10 ms step leaves a steady 0.03 rad error on the arms (held torque: it scales with dt,
    # and track's criterion is 0.01 rad): exit status 1, the report says why; at 2 ms it converges
    assert cli.main(["track", "tiago_pro", "--quick", "--out", str(tmp_path / "coarse"), "--no-progress"]) == 1
    assert "a finer --dt (e.g. 0.002)" in (tmp_path / "coarse" / "report.md").read_text()
    assert cli.main(["track", "tiago_pro", "--quick", "--dt", "0.002", "--out", str(out), "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"] == "tiago_pro" and summary["base_kind"] == "mecanum"
    assert (out / "track.npz").is_file() and (out / "report.md").is_file()
    assert "not on disk" not in summary.get("replay_skipped", ""), summary["replay_skipped"]  # meshes found
