"""The lean install: the core imports only the core packages, the optional ones are extras,
and a missing extra is one clear line (issue 13, "Install").

A package is hidden with ``sys.modules[name] = None`` (``import name`` then raises
ImportError), or, for the core-only check, by a subprocess whose import system refuses
every optional package — the same import chains as a fresh ``pip install .``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mmdyn
from mmdyn.cli import main
from mmdyn.exceptions import MissingDependencyError, MmdynError
from mmdyn.optional import available, command_needs, require

ROOT = Path(__file__).resolve().parents[1]

#: Every package that is not the core's (pyproject's extras), by import name.
OPTIONAL = (
    "scipy",
    "numba",
    "llvmlite",
    "matplotlib",
    "sympy",
    "mujoco",
    "dask",
    "distributed",
    "tqdm",
    "meshcat",
    "example_robot_data",
    "crocoddyl",
    "yourdfpy",
)


def hide(monkeypatch, *names):
    """Make ``import name`` (and its submodules already imported) raise ImportError."""
    for name in names:
        for mod in [m for m in sys.modules if m == name or m.startswith(name + ".")]:
            monkeypatch.setitem(sys.modules, mod, None)
        monkeypatch.setitem(sys.modules, name, None)


def _states(robot, rng, n):
    for _ in range(n):
        joints = rng.uniform(-0.5, 0.5, len(robot.independent_joints))  # inside tiago's joint limits too
        q = robot.configuration(*rng.uniform(-2, 2, 3), joints=joints)
        yield q, rng.normal(size=robot.n_eta), rng.normal(size=robot.nu)


# ---------------------------------------------------------------------- the numbers without extras
@pytest.mark.parametrize("name", ["diff", "omni", "tiago"])
def test_numpy_paths_give_the_compiled_numbers(name, monkeypatch):
    """Without numba (the plain numpy path) and without scipy (numpy's Cholesky), η̇ is the
    compiled path's to 1e-12 (relative to the largest entry), at seeded random states."""
    from mmdyn.fast import reduced as compiled
    from mmdyn.reduction import ReducedDynamics, reduced

    robot = mmdyn.load(name)
    assert robot.dynamics.fast is not None  # the reference: the compiled path
    d = robot.dynamics
    monkeypatch.setattr(compiled, "HAVE_NUMBA", False)  # what mmdyn.fast.compile reads
    plain = ReducedDynamics(d.model, d.reduction, d.B)
    assert plain.fast is None
    scipy_linalg = pytest.importorskip("scipy.linalg")
    rng = np.random.default_rng(13)
    worst = 0.0
    for q, eta, tau in _states(robot, rng, 20):
        ref = robot.eta_dot(q, eta, tau)
        monkeypatch.setattr(reduced, "_scipy_linalg", scipy_linalg)
        with_scipy = plain.eta_dot(q, eta, tau)
        monkeypatch.setattr(reduced, "_scipy_linalg", None)
        numpy_only = plain.eta_dot(q, eta, tau)
        scale = max(1.0, float(np.abs(ref).max()))
        worst = max(worst, float(np.abs(with_scipy - ref).max()) / scale, float(np.abs(numpy_only - ref).max()) / scale)
    assert worst <= 1e-12


def test_numpy_cholesky_refuses_what_scipy_refuses(monkeypatch):
    """The numpy solve keeps the named error for a D̄ that is not positive definite."""
    from mmdyn.reduction import reduced

    dyn = mmdyn.load("diff").dynamics
    monkeypatch.setattr(reduced, "_scipy_linalg", None)
    with pytest.raises(MmdynError, match="not positive definite"):
        dyn.solve(np.diag([1.0, -1.0]), np.ones(2))
    D = np.array([[4.0, 1.0], [1.0, 3.0]])
    assert np.allclose(dyn.solve(D, np.array([1.0, 2.0])), np.linalg.solve(D, [1.0, 2.0]), rtol=0, atol=1e-15)


def test_derivatives_without_scipy(monkeypatch):
    """The derivatives' solve falls back to numpy: the same matrix to 1e-12."""
    from mmdyn.reduction import derivatives

    rng = np.random.default_rng(5)
    A = rng.normal(size=(6, 6))
    D = A @ A.T + 6 * np.eye(6)
    rhs = rng.normal(size=(6, 4))
    with_lapack = derivatives._spd_solve(D, rhs)
    monkeypatch.setattr(derivatives, "lapack", None)
    assert np.abs(derivatives._spd_solve(D, rhs) - with_lapack).max() <= 1e-12


def test_inertial_rpy_matches_scipy_convention():
    """The URDF reader's inertial rotation (Pinocchio's rpy, no scipy) is scipy's extrinsic "xyz"."""
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    import pinocchio as pin

    rng = np.random.default_rng(2)
    for rpy in rng.uniform(-4, 4, (200, 3)):
        assert np.abs(pin.rpy.rpyToMatrix(*rpy) - Rotation.from_euler("xyz", rpy).as_matrix()).max() <= 1e-14


# ---------------------------------------------------------------------- the core alone
_BLOCKER = textwrap.dedent("""
    import importlib.abc, sys
    BLOCKED = {blocked!r}
    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ModuleNotFoundError(f"No module named {{name!r}} (hidden by the test)", name=name)
            return None
    sys.meta_path.insert(0, Block())
""")


def _core_only(code: str, cwd: Path) -> subprocess.CompletedProcess:
    src = _BLOCKER.format(blocked=set(OPTIONAL)) + textwrap.dedent(code)
    return subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_core_runs_without_any_extra(tmp_path):
    """load, reduced, eta_dot and `mmdyn info` with every optional package hidden: the
    numbers are the compiled path's (≤ 1e-12) and no optional package got imported."""
    rng = np.random.default_rng(7)
    cases = {}
    for name in ("diff", "omni"):
        robot = mmdyn.load(name)
        q, eta, tau = next(_states(robot, rng, 1))
        cases[name] = [
            q.tolist(),
            eta.tolist(),
            tau.tolist(),
            robot.eta_dot(q, eta, tau).tolist(),
            robot.reduced(q, eta).D.tolist(),
        ]
    proc = _core_only(
        f"""
        import json, sys
        import numpy as np, mmdyn
        from mmdyn.cli import main
        out = {{}}
        for name, (q, eta, tau, ref, D) in json.loads({json.dumps(json.dumps(cases))}).items():
            robot = mmdyn.load(name)
            assert robot.dynamics.fast is None  # no numba: the numpy path
            got = robot.eta_dot(np.array(q), np.array(eta), np.array(tau))
            red = robot.reduced(np.array(q), np.array(eta))
            out[name] = [float(np.abs(got - ref).max() / max(1, np.abs(ref).max())),
                         float(np.abs(red.D - np.array(D)).max())]
        assert main(["info", "omni", "--json"]) == 0
        heavy = sorted(m for m in sys.modules if m.split(".")[0] in {set(OPTIONAL)!r})
        print(json.dumps({{"errors": out, "heavy": heavy}}))
    """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["heavy"] == []
    for name, (e_eta_dot, e_D) in report["errors"].items():
        assert e_eta_dot <= 1e-12 and e_D <= 1e-12, (name, e_eta_dot, e_D)


def test_simulation_without_numba_matches_the_compiled_run(tmp_path):
    """[sim] without [fast]: numba hidden, the omni paper's closed loop takes the plain step
    and gives the compiled run's states to 1e-12 (relative) over 2 s."""
    pytest.importorskip("scipy")
    pytest.importorskip("tqdm")
    code = """
        import numpy as np, mmdyn
        from mmdyn.papers.omni import OmniComputedTorque, omni_paper_reference
        from mmdyn.simulation import simulate
        robot = mmdyn.load("omni")
        ctl = OmniComputedTorque(robot, omni_paper_reference(), limits=robot.effort_limits)
        res = simulate(robot, ctl, t_final=2.0, dt=0.005, q0=robot.configuration(0, 0, 0, joints=[np.pi / 2, np.pi, 0]))
        np.save(OUT, res.x)
        print(robot.dynamics.fast is None)
    """
    blocker = textwrap.dedent("""
        import importlib.abc, sys
        class Block(importlib.abc.MetaPathFinder):
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("numba", "llvmlite"):
                    raise ModuleNotFoundError(name, name=name)
        sys.meta_path.insert(0, Block())
    """)
    outs = []
    for label, prefix in (("compiled", ""), ("plain", blocker)):
        out = tmp_path / f"{label}.npy"
        src = prefix + f"OUT = {str(out)!r}\n" + textwrap.dedent(code)
        proc = subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, cwd=tmp_path, timeout=600)
        assert proc.returncode == 0, proc.stderr
        assert proc.stdout.split() == [str(label == "plain")]
        outs.append(np.load(out))
    compiled, plain = outs
    assert compiled.shape == plain.shape == (401, 11)
    assert np.abs(plain - compiled).max() <= 1e-12 * np.abs(compiled).max()


def test_core_cli_names_the_extra(tmp_path):
    """Without the extras each feature command is one line naming its extra, exit 2."""
    proc = _core_only(
        """
        import sys
        from mmdyn.cli import main
        codes = [main(["info", "tiago"]), main(["validate", "--out", "never-written"]),
                 main(["reproduce", "--quick", "--out", "never-written"]), main(["sweep", "omni"]),
                 main(["view", "diff"])]
        print(codes)
    """,
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[2, 2, 2, 2, 2]"
    lines = proc.stderr.strip().splitlines()
    assert lines == [
        "mmdyn info: error: robot 'tiago' comes from example-robot-data, which is not installed: "
        "pip install 'mmdyn[robots]'",
        "mmdyn validate: error: mmdyn validate needs sympy, mujoco, scipy and tqdm: pip install 'mmdyn[validate]'",
        "mmdyn reproduce: error: mmdyn reproduce needs matplotlib, scipy, tqdm and meshcat: "
        "pip install 'mmdyn[reproduce]'",
        "mmdyn sweep: error: mmdyn sweep needs scipy, tqdm, matplotlib, dask and distributed: "
        "pip install 'mmdyn[cluster]'",
        "mmdyn view: error: mmdyn view needs meshcat: pip install 'mmdyn[viz]'",
    ]
    assert list(tmp_path.iterdir()) == []  # checked before any work


# ---------------------------------------------------------------------- the guards, one by one
def test_require_names_the_extra(monkeypatch):
    hide(monkeypatch, "sympy", "mujoco")
    with pytest.raises(MissingDependencyError) as err:
        require(["sympy", "mujoco", "numpy"], feature="mmdyn validate", extra="validate")
    assert str(err.value) == "mmdyn validate needs sympy and mujoco: pip install 'mmdyn[validate]'"
    assert isinstance(err.value, MmdynError) and isinstance(err.value, ImportError)
    assert require("numpy", feature="x", extra="y") is np
    assert not available("sympy") and available("numpy")


def test_validate_without_sympy_and_mujoco(monkeypatch, capsys, tmp_path):
    hide(monkeypatch, "sympy", "mujoco")
    assert main(["validate", "--out", str(tmp_path / "v")]) == 2
    err = capsys.readouterr().err
    assert err == "mmdyn validate: error: mmdyn validate needs sympy and mujoco: pip install 'mmdyn[validate]'\n"
    assert not (tmp_path / "v").exists()
    # the flags that skip them also skip the check
    assert command_needs("validate", type("A", (), {"no_symbolic": True, "no_engine": True})())[1] == ["scipy", "tqdm"]


def test_tiago_without_example_robot_data(monkeypatch, capsys):
    hide(monkeypatch, "example_robot_data")
    assert main(["info", "tiago"]) == 2
    assert capsys.readouterr().err == (
        "mmdyn info: error: robot 'tiago' comes from example-robot-data, which is "
        "not installed: pip install 'mmdyn[robots]'\n"
    )
    with pytest.raises(MissingDependencyError, match=r"mmdyn\[robots\]"):
        mmdyn.load("tiago")


@pytest.mark.parametrize("argv, hidden, extra", [
    (["reproduce", "--quick"], "matplotlib", "reproduce"),
    (["sweep", "omni"], "distributed", "cluster"),
    (["tune", "omni"], "scipy", "cluster"),
    (["bench"], "numba", "sim"),
    (["view", "diff"], "meshcat", "viz"),
    (["mpc", "--quick"], "crocoddyl", "ocp,reproduce"),
])  # fmt: skip
def test_feature_commands_name_their_extra(argv, hidden, extra, monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    hide(monkeypatch, hidden)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"needs {hidden}: pip install 'mmdyn[{extra}]'" in err, err
    assert list(tmp_path.iterdir()) == []  # checked before any work


def test_no_compile_note_without_numba(monkeypatch):
    """Without numba nothing compiles, so the simulating commands do not announce a pause."""
    from mmdyn.cli import first_use_note

    assert first_use_note("reproduce", compiled=False) is not None
    hide(monkeypatch, "numba")
    assert first_use_note("reproduce", compiled=False) is None


def test_library_guards(monkeypatch):
    """The library's own optional imports raise the same error (for API users)."""
    from mmdyn.simulation import simulate_continuous
    from mmdyn.validation.symbolic import _sympy
    from mmdyn.viz.deps import require_meshcat

    hide(monkeypatch, "scipy", "sympy", "meshcat")
    robot = mmdyn.load("diff")
    with pytest.raises(MissingDependencyError, match=r"needs scipy: pip install 'mmdyn\[sim\]'"):
        simulate_continuous(robot, lambda t, q, eta: np.zeros(robot.nu), t_final=0.1, q0=robot.neutral())
    with pytest.raises(MissingDependencyError, match=r"mmdyn\[validate\]"):
        _sympy()
    with pytest.raises(MissingDependencyError, match=r"mmdyn\[viz\]"):
        require_meshcat()


# ---------------------------------------------------------------------- pyproject and constraints
def _pyproject():
    import tomllib

    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _name(req: str) -> str:
    import re

    return re.split(r"[\[<>=!~; ]", req, maxsplit=1)[0].lower().replace("_", "-")


def test_core_dependencies_are_the_core():
    deps = _pyproject()["project"]["dependencies"]
    assert sorted(_name(d) for d in deps) == ["numpy", "pin", "pyyaml", "xacro"]
    assert all("<" in d and ">=" in d for d in deps), "ranges, not pins (the pins are constraints.txt)"


def test_every_requirement_is_pinned_in_constraints():
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, version = line.split("==")
            pins[name.lower().replace("_", "-")] = version
    project = _pyproject()["project"]
    extras = project["optional-dependencies"]
    reqs = [r for r in project["dependencies"] + sum(extras.values(), []) if not r.startswith("mmdyn[")]
    assert reqs
    missing = sorted({_name(r) for r in reqs} - set(pins))
    assert not missing, f"constraints.txt has no pin for {missing}"
    from packaging.requirements import Requirement

    for r in reqs:  # each pin inside its range
        req = Requirement(r)
        assert req.specifier.contains(pins[_name(r)], prereleases=True), (r, pins[_name(r)])
    assert "mmdyn" not in pins
    # [all] is every feature extra, [test] is [all] plus the tools (and the docs' tools, [docs])
    assert set(extras["all"][0][len("mmdyn[") : -1].split(",")) == set(extras) - {"all", "test", "docs"}
    assert {"mmdyn[all]", "mmdyn[docs]"} <= set(extras["test"])
    assert {"pytest", "ruff", "mypy"} <= {_name(r) for r in extras["test"]}


def test_readme_commands_use_the_constraints():
    readme = (ROOT / "README.md").read_text()
    for marker in ("<!-- main job -->", "<!-- .ci/run runs the next command verbatim -->"):
        block = readme.split(marker, 1)[1].split("```sh\n", 1)[1].splitlines()[0]
        assert "-c constraints.txt" in block, block


def test_the_wheel_ships_py_typed_and_the_license(tmp_path):
    """Issue 27: downstream type checkers see mmdyn's types (``py.typed`` in the wheel), and
    the wheel carries the LICENSE that pyproject.toml names."""
    import zipfile

    root = Path(__file__).resolve().parents[1]
    assert (root / "src" / "mmdyn" / "py.typed").is_file() and (root / "LICENSE").is_file()
    out = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(root)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if out.returncode != 0 and "hatchling" in out.stderr and "No matching distribution" in out.stderr:
        pytest.skip("the build backend (hatchling) cannot be installed here")
    assert out.returncode == 0, out.stderr[-2000:]
    (wheel,) = tmp_path.glob("mmdyn-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "mmdyn/py.typed" in names
    assert any(n.endswith("licenses/LICENSE") or n.endswith("/LICENSE") for n in names), names[-10:]
    assert "mmdyn/urdf/diff.urdf.xacro" in names
