"""Coding habits (issue 13): ``scripts/habits.py --check`` holds on the packages listed here —
≥ 90 % of parameters and returns typed, a docstring on every public name, and no ``raise`` of
a bare built-in exception (mmdyn exceptions only).  Extend ``CHECKED`` as packages are done."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "habits.py"
SRC = ROOT / "src" / "mmdyn"

#: Packages and modules that keep every habit.
CHECKED = [
    "description", "dynamics", "trajectories", "validation", "viz", "ocp", "papers",
    "io.py", "optional.py", "overflow.py", "conventions.py", "exceptions.py", "_lazy.py", "__init__.py",
    "__main__.py", "reduction/maps.py", "reduction/wheels.py", "reduction/casters.py", "reduction/derivatives.py",
    "cases", "reproduce", "sweep", "cli.py", "robot.py", "fast",
]
#: Documented and raising mmdyn exceptions only, but not yet 90 % typed: perf's robot parameters
#: wait for its import rewrite (a ``MobileManipulator`` under ``TYPE_CHECKING``).
DOCUMENTED_ONLY = ["perf"]


def _check(paths: list[Path], *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), "--check", *extra, *map(str, paths)],
                          capture_output=True, text=True, cwd=ROOT)


def test_checked_packages_keep_the_habits():
    res = _check([SRC / p for p in CHECKED])
    assert res.returncode == 0, res.stdout + res.stderr


def test_perf_is_documented_and_raises_mmdyn_exceptions():
    res = _check([SRC / p for p in DOCUMENTED_ONLY], "--min-typed", "0")
    assert res.returncode == 0, res.stdout + res.stderr


def test_the_check_finds_each_broken_habit(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(textwrap.dedent('''
        """A module that breaks every habit."""

        __all__ = ["public"]


        def public(x, y):
            if x:
                raise ValueError("bare")
            return y


        class Thing:
            def method(self) -> None:
                raise NotImplementedError


        def allowed() -> None:
            """Documented, typed, and its built-in raise is allowed with a reason."""
            raise NameError("eval's contract")  # habits: allow (eval's contract)
    '''))
    res = _check([bad])
    assert res.returncode == 1
    out = res.stdout
    assert "% typed (< 90 %)" in out and "public(x)" in out and "public -> ?" in out
    assert "public name without a docstring: public" in out
    assert "public name without a docstring: Thing" in out and "Thing.method" in out
    assert "raise ValueError in public" in out and "raise NotImplementedError in Thing.method" in out
    assert "NameError" not in out
    good = tmp_path / "good.py"
    good.write_text('"""Fine."""\n\n\ndef f(x: int) -> int:\n    """Twice x."""\n    return 2 * x\n')
    assert _check([good]).returncode == 0
