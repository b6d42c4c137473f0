#!/usr/bin/env python3
"""Per-package branch coverage of ``src/mmdyn`` from a coverage.py data file.

    python -m pytest --cov                      # writes .coverage (branch mode: pyproject.toml)
    python scripts/coverage_table.py [.coverage] [--markdown] [--min PCT]

Prints, per package (``mmdyn/<package>/`` or a top-level module as ``(modules)``), the
branches taken / branches there are, the branch figure, and coverage.py's own combined figure
(statements and branches together), then the totals.  ``--min PCT`` exits 1 when the total
branch figure is below ``PCT`` (a gate CI may use); the default only prints.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _json_report(data: Path) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "coverage.json"
        cmd = [sys.executable, "-m", "coverage", "json", f"--data-file={data}", "-o", str(out), "-q"]
        subprocess.run(cmd, check=True, cwd=ROOT)
        return json.loads(out.read_text())


def _package(path: str) -> str:
    parts = Path(path).parts
    i = parts.index("mmdyn") if "mmdyn" in parts else -1
    rest = parts[i + 1 :]
    return rest[0] if len(rest) > 1 else "(modules)"


def table(report: dict) -> list[tuple[str, int, int, int, int]]:
    """Rows (package, branches covered, branches, statements covered, statements)."""
    acc: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0, 0])
    for path, f in report["files"].items():
        s = f["summary"]
        row = acc[_package(path)]
        row[0] += s.get("covered_branches", 0)
        row[1] += s.get("num_branches", 0)
        row[2] += s["covered_lines"]
        row[3] += s["num_statements"]
    return [(pkg, *acc[pkg]) for pkg in sorted(acc)]


def _pct(a: int, b: int) -> float:
    return 100.0 * a / b if b else 100.0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("data", nargs="?", default=str(ROOT / ".coverage"))
    p.add_argument("--markdown", action="store_true", help="a Markdown table (for the README)")
    p.add_argument("--min", type=float, default=None, help="exit 1 if the total branch figure is below this")
    args = p.parse_args(argv)
    data = Path(args.data).resolve()
    if not data.is_file():
        print(f"coverage_table: no coverage data at {data}: run `python -m pytest --cov` first", file=sys.stderr)
        return 2
    rows = table(_json_report(data))
    tb, nb, tl, nl = (sum(r[i] for r in rows) for i in range(1, 5))
    combined = lambda b, n, s, ns: _pct(b + s, n + ns)  # noqa: E731  coverage.py's own figure
    if args.markdown:
        print("| package | branches taken | branch coverage | statements and branches |")
        print("| --- | ---: | ---: | ---: |")
        for pkg, b, n, s, ns in rows:
            print(f"| `{pkg}` | {b} / {n} | {_pct(b, n):.1f} % | {combined(b, n, s, ns):.1f} % |")
        print(f"| **all of `src/mmdyn`** | {tb} / {nb} | **{_pct(tb, nb):.1f} %** | {combined(tb, nb, tl, nl):.1f} % |")
    else:
        print(f"{'package':14s} {'branches':>13s} {'branch %':>9s} {'stmt+branch %':>14s}")
        for pkg, b, n, s, ns in rows:
            print(f"{pkg:14s} {b:6d}/{n:6d} {_pct(b, n):8.1f}% {combined(b, n, s, ns):13.1f}%")
        print(f"{'all':14s} {tb:6d}/{nb:6d} {_pct(tb, nb):8.1f}% {combined(tb, nb, tl, nl):13.1f}%")
    if args.min is not None and _pct(tb, nb) < args.min:
        print(f"coverage_table: branch coverage {_pct(tb, nb):.1f} % is below {args.min:.1f} %", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
