"""Coding habits (issue 13): ``scripts/habits.py --check`` holds on the packages listed here —
≥ 90 % of parameters and returns typed, a docstring on every public name, and no ``raise`` of
a bare built-in exception (mmdyn exceptions only).  Extend ``CHECKED`` as packages are done."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "habits.py"
SRC = ROOT / "src" / "mmdyn"


def _check(paths: list[Path], *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(SCRIPT), "--check", *extra, *map(str, paths)], capture_output=True, text=True, cwd=ROOT
    )


def test_the_whole_package_keeps_the_habits():
    """Every module of ``src/mmdyn``: ≥ 90 % typed, every public name documented, no bare
    built-in exception raised (``scripts/habits.py --check``)."""
    res = _check([SRC])
    assert res.returncode == 0, res.stdout + res.stderr


#: A mypy "type: ignore" comment without an error code in brackets (which names what it hides).
BARE_IGNORE = re.compile(r"#\s*type:\s*ignore(?!\[)")


def test_no_type_ignore_without_an_error_code():
    found = [
        f"{path.relative_to(ROOT)}:{i}: {line.strip()}"
        for folder in (SRC, ROOT / "scripts", ROOT / "tests")
        for path in sorted(folder.rglob("*.py"))
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1)
        if BARE_IGNORE.search(line)
    ]
    assert not found, "each mypy ignore comment must name its error code:\n" + "\n".join(found)
    ignore = "# type" + ": ignore"  # not spelled out, or this file would be a finding
    assert BARE_IGNORE.search(f"x = f()  {ignore}") and BARE_IGNORE.search(f"x = f()  {ignore}  # why")
    assert not BARE_IGNORE.search(f"x = f()  {ignore}[attr-defined]")


def test_the_check_finds_each_broken_habit(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(
        textwrap.dedent('''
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
    ''')
    )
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
