"""``mmdyn --help`` / ``--version`` stay fast: building the parser imports no heavy package.

No timed assertion (the machine is shared): the guard is what gets imported, checked in a
fresh interpreter; :func:`startup_seconds` measures the time and the test prints it
(``pytest -s tests/test_startup.py``) — about 0.07–0.09 s against 1.3 s before the
imports were made lazy, on a 2-vCPU VM.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
HEAVY = ("numpy", "scipy", "pinocchio", "matplotlib", "numba", "dask", "meshcat", "tqdm")


def _python(code: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)


def startup_seconds(*args: str, repeat: int = 3) -> float:
    """Best wall time (s) of ``python -m mmdyn ARGS`` over ``repeat`` runs (a measurement
    helper, not a test)."""
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "mmdyn", *args], capture_output=True, env=env, timeout=120, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def test_parser_imports_no_heavy_package():
    r = _python(
        "import sys, json, mmdyn.cli as c\n"
        "p = c.build_parser()\n"
        "names = [a.dest for a in p._actions]\n"
        "sub = next(a for a in p._actions if a.dest == 'command')\n"
        f"print(json.dumps({{'commands': sorted(sub.choices), 'heavy': [m for m in {HEAVY!r} if m in sys.modules]}}))"
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["heavy"] == [], f"building the parser imported {out['heavy']}"
    assert {"info", "robots", "reproduce", "sweep", "tune", "view", "bench", "validate"} <= set(out["commands"])


def test_version_and_help_import_no_heavy_package():
    for args in (["--version"], ["--help"], ["reproduce", "--help"], ["sweep", "--help"]):
        r = _python(
            "import sys, runpy\n"
            f"sys.argv = ['mmdyn', *{args!r}]\n"
            "try:\n    runpy.run_module('mmdyn', run_name='__main__')\nexcept SystemExit:\n    pass\n"
            f"print('HEAVY', [m for m in {HEAVY!r} if m in sys.modules])"
        )
        assert r.returncode == 0, r.stderr
        assert r.stdout.strip().endswith("HEAVY []"), (args, r.stdout[-300:])


def test_lazy_package_attributes_resolve():
    r = _python(
        "import mmdyn, mmdyn.sweep.tune, mmdyn.viz.view\n"
        "import mmdyn.sweep as s, mmdyn.viz as v\n"
        "from mmdyn import load, MmdynWarning, MobileManipulator, known_robots\n"
        "assert callable(s.tune) and not isinstance(s.tune, type(mmdyn)), s.tune\n"
        "assert callable(v.view) and not isinstance(v.view, type(mmdyn)), v.view\n"
        "assert mmdyn.reduction.__name__ == 'mmdyn.reduction'\n"
        "from mmdyn.reproduce import CASES, Context, reproduce\n"
        "assert set(dir(mmdyn)) >= {'load', 'MobileManipulator'}\n"
        "try:\n    mmdyn.no_such_thing\nexcept AttributeError as e:\n    print('ok', e)\n"
    )
    assert r.returncode == 0, r.stderr
    assert "ok module 'mmdyn' has no attribute 'no_such_thing'" in r.stdout


def test_info_and_robots_have_descriptions(capsys):
    from mmdyn.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    for name in ("info", "robots"):
        assert sub.choices[name].description, name
    sweep = " ".join(sub.choices["sweep"].format_help().split())
    assert "omni 40" not in sweep, "sweep's --t-final help quotes tune's defaults"
    assert "--t-final T run length in s (default: the scenario's: omni 150, diff 20)" in sweep
    assert "(default: omni 40, diff 15)" in " ".join(sub.choices["tune"].format_help().split())


@pytest.mark.parametrize("args", [["--version"], ["--help"]])
def test_measure_startup(args):
    """Prints the measured time (no assertion on it)."""
    s = startup_seconds(*args)
    print(f"\nmmdyn {' '.join(args)}: {s:.3f} s (best of 3)")
    assert s > 0
