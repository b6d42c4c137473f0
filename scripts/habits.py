#!/usr/bin/env python3
"""Coding habits of mmdyn's source, measured with the standard library's :mod:`ast` only.

    python scripts/habits.py [PATH ...]            # report (default: src/mmdyn)
    python scripts/habits.py --check PATH ...      # exit 1 if a PATH breaks a habit

Per module and per package (a folder with its modules, recursively) it reports:

- **typed %** — the share of annotation slots that carry an annotation: every parameter of
  every ``def`` (``self``/``cls`` of methods excluded, ``*args``/``**kwargs`` included) and
  every return;
- **undocumented public names** — a public module (its docstring), the names of ``__all__``
  that the module defines itself (or, without ``__all__``, its module-level functions and
  classes not starting with ``_``), every public class and the public methods of public
  classes (dunders excluded);
- **bare raises** — ``raise X`` / ``raise X(...)`` of a built-in exception class (``ValueError``,
  ``TypeError``, ``RuntimeError``, ...) instead of an mmdyn exception.  Not counted: a bare
  ``raise`` (re-raise), ``SystemExit``/``KeyboardInterrupt``/``StopIteration``, and the
  exceptions a Python protocol requires (``AttributeError`` from ``__getattr__``, ``KeyError``
  / ``IndexError`` from ``__getitem__``, ``NotImplementedError`` from an abstract method is
  *not* exempt), and a ``raise`` whose line carries the comment ``# habits: allow (reason)``.

``--check`` fails (exit status 1) when a given package or module is below 90 % typed
(``--min-typed F`` changes the share), has an undocumented public name, or raises a bare
built-in exception, and prints each finding as ``path:line: what``.
"""

from __future__ import annotations

import argparse
import ast
import builtins
import sys
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["ModuleHabits", "measure_module", "measure", "main"]

TYPED_MIN = 0.90

#: A comment on a ``raise`` line that allows a built-in exception there, with the reason
#: (e.g. a replacement of Python's ``eval`` that must raise what ``eval`` raises).
ALLOW = "# habits: allow"

#: Built-in exception classes whose ``raise`` counts as bare.
BUILTIN_EXCEPTIONS = frozenset(
    name
    for name, obj in vars(builtins).items()
    if isinstance(obj, type) and issubclass(obj, BaseException) and not issubclass(obj, Warning)
) - {"SystemExit", "KeyboardInterrupt", "GeneratorExit", "StopIteration", "StopAsyncIteration"}

#: Exceptions a protocol method must raise (so they are not "bare").
PROTOCOL_RAISES = {
    "__getattr__": {"AttributeError"},
    "__getattribute__": {"AttributeError"},
    "__setattr__": {"AttributeError"},
    "__delattr__": {"AttributeError"},
    "__getitem__": {"KeyError", "IndexError"},
    "__delitem__": {"KeyError", "IndexError"},
    "__next__": {"StopIteration"},
}


@dataclass
class ModuleHabits:
    """What :func:`measure_module` finds in one file."""

    path: Path
    slots: int = 0
    typed: int = 0
    untyped: list[tuple[int, str]] = field(default_factory=list)
    undocumented: list[tuple[int, str]] = field(default_factory=list)
    bare_raises: list[tuple[int, str]] = field(default_factory=list)

    @property
    def fraction(self) -> float:
        """Typed share of the annotation slots (1.0 for a file without functions)."""
        return self.typed / self.slots if self.slots else 1.0


def _is_public(name: str) -> bool:
    return not name.startswith("_")


def _module_all(tree: ast.Module) -> list[str] | None:
    for node in tree.body:
        targets: list[ast.expr] = []
        if isinstance(node, ast.Assign):
            targets = list(node.targets)
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            value = node.value
            if isinstance(value, (ast.List, ast.Tuple)):
                return [e.value for e in value.elts if isinstance(e, ast.Constant) and isinstance(e.value, str)]
    return None


def _count_function(fn: ast.FunctionDef | ast.AsyncFunctionDef, in_class: bool, qual: str, out: ModuleHabits) -> None:
    a = fn.args
    params = [*a.posonlyargs, *a.args]
    is_static = any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list)
    if in_class and not is_static and params and params[0].arg in ("self", "cls", "mcs", "metacls"):
        params = params[1:]
    params += a.kwonlyargs
    if a.vararg is not None:
        params.append(a.vararg)
    if a.kwarg is not None:
        params.append(a.kwarg)
    for p in params:
        out.slots += 1
        if p.annotation is not None:
            out.typed += 1
        else:
            out.untyped.append((fn.lineno, f"{qual}({p.arg})"))
    out.slots += 1
    if fn.returns is not None:
        out.typed += 1
    else:
        out.untyped.append((fn.lineno, f"{qual} -> ?"))


def _raised_name(exc: ast.expr | None) -> str | None:
    if exc is None:
        return None
    if isinstance(exc, ast.Call):
        exc = exc.func
    return exc.id if isinstance(exc, ast.Name) else None


class _Walker(ast.NodeVisitor):
    def __init__(self, out: ModuleHabits, lines: list[str]):
        self.out = out
        self.lines = lines
        self.stack: list[tuple[str, str]] = []  # (kind, name)

    def _qual(self, name: str) -> str:
        return ".".join([n for _, n in self.stack] + [name])

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        self.stack.append(("class", node.name))
        self.generic_visit(node)
        self.stack.pop()

    def _visit_fn(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        in_class = bool(self.stack) and self.stack[-1][0] == "class"
        _count_function(node, in_class, self._qual(node.name), self.out)
        self.stack.append(("def", node.name))
        self.generic_visit(node)
        self.stack.pop()

    visit_FunctionDef = _visit_fn
    visit_AsyncFunctionDef = _visit_fn

    def visit_Raise(self, node: ast.Raise) -> None:
        name = _raised_name(node.exc)
        if name in BUILTIN_EXCEPTIONS and ALLOW not in self.lines[node.lineno - 1]:
            fn = next((n for k, n in reversed(self.stack) if k == "def"), "")
            if name not in PROTOCOL_RAISES.get(fn, ()):
                where = ".".join(n for _, n in self.stack) or "<module>"
                self.out.bare_raises.append((node.lineno, f"raise {name} in {where}"))
        self.generic_visit(node)


def measure_module(path: Path) -> ModuleHabits:
    """Typed slots, undocumented public names and bare raises of the Python file ``path``."""
    text = path.read_text(encoding="utf-8")
    tree = ast.parse(text, filename=str(path))
    out = ModuleHabits(path)
    _Walker(out, text.splitlines()).visit(tree)

    private_module = any(part.startswith("_") and part != "__init__.py" for part in path.parts[-1:])
    if not private_module and ast.get_docstring(tree) is None:
        out.undocumented.append((1, "<module docstring>"))
    names = _module_all(tree)
    for node in tree.body:
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            continue
        public = node.name in names if names is not None else _is_public(node.name)
        if isinstance(node, ast.ClassDef):
            public = public or _is_public(node.name)
        if not public or (not isinstance(node, ast.ClassDef) and _is_overload_or_setter(node)):
            continue
        if ast.get_docstring(node) is None:
            out.undocumented.append((node.lineno, node.name))
        if isinstance(node, ast.ClassDef):
            for item in node.body:
                if (
                    isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef))
                    and _is_public(item.name)
                    and ast.get_docstring(item) is None
                    and not _is_overload_or_setter(item)
                ):
                    out.undocumented.append((item.lineno, f"{node.name}.{item.name}"))
    return out


def _is_overload_or_setter(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    """A property's setter/deleter or a ``typing.overload`` stub: documented by its getter."""
    for d in fn.decorator_list:
        if isinstance(d, ast.Attribute) and d.attr in ("setter", "deleter"):
            return True
        if isinstance(d, ast.Name) and d.id == "overload":
            return True
    return False


def _files(path: Path) -> list[Path]:
    if path.is_dir():
        return sorted(p for p in path.rglob("*.py") if "__pycache__" not in p.parts)
    return [path]


def measure(paths: list[Path]) -> dict[Path, list[ModuleHabits]]:
    """Per given path (a package folder or a module file), the habits of each of its files."""
    return {p: [measure_module(f) for f in _files(p)] for p in paths}


def _total(mods: list[ModuleHabits]) -> tuple[int, int, int, int]:
    slots = sum(m.slots for m in mods)
    typed = sum(m.typed for m in mods)
    return slots, typed, sum(len(m.undocumented) for m in mods), sum(len(m.bare_raises) for m in mods)


def _line(label: str, mods: list[ModuleHabits]) -> str:
    slots, typed, undoc, bare = _total(mods)
    pct = 100.0 * typed / slots if slots else 100.0
    return f"{label:<48} {pct:6.1f} % {typed:>5}/{slots:<5} {undoc:>7} {bare:>6}"


def _packages(root: Path) -> list[Path]:
    """The sub-packages of ``root`` and its top-level modules (one report row each)."""
    return sorted(
        [p for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists()] + [p for p in root.glob("*.py")]
    )


def report(paths: list[Path], verbose: bool = False) -> str:
    """The table of typed %, undocumented public names and bare raises per package and module."""
    head = f"{'package / module':<48} {'typed':>8} {'slots':>11} {'undoc':>7} {'raises':>6}"
    lines = [head, "-" * len(head)]
    every: list[ModuleHabits] = []
    for root in paths:
        rows = _packages(root) if root.is_dir() and (root / "__init__.py").exists() else [root]
        for row in rows:
            mods = [measure_module(f) for f in _files(row)]
            every += mods
            lines.append(_line(str(row), mods))
            if verbose and row.is_dir():
                for m in mods:
                    lines.append(_line("    " + str(m.path.relative_to(row)), [m]))
    lines.append("-" * len(head))
    lines.append(_line("total", every))
    return "\n".join(lines)


def check(paths: list[Path], typed_min: float = TYPED_MIN) -> list[str]:
    """Findings that break a habit in ``paths`` (empty: all good); ``typed_min``: the typed share
    each path needs."""
    findings: list[str] = []
    for path, mods in measure(paths).items():
        slots, typed, _, _ = _total(mods)
        if slots and typed / slots < typed_min:
            findings.append(f"{path}: {100.0 * typed / slots:.1f} % typed (< {100 * typed_min:.0f} %); untyped:")
            for m in mods:
                findings += [f"  {m.path}:{line}: {what}" for line, what in m.untyped]
        for m in mods:
            findings += [f"{m.path}:{line}: public name without a docstring: {what}" for line, what in m.undocumented]
            findings += [
                f"{m.path}:{line}: bare built-in exception: {what} (raise an mmdyn exception)"
                for line, what in m.bare_raises
            ]
    return findings


def main(argv: list[str] | None = None) -> int:
    """Print the report, or with ``--check`` the findings (exit status 1 if any)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="*", type=Path, help="packages or modules (default: src/mmdyn)")
    ap.add_argument("--check", action="store_true", help="exit 1 if a path breaks a habit")
    ap.add_argument(
        "--min-typed",
        type=float,
        default=TYPED_MIN,
        metavar="F",
        help=f"typed share --check requires (default {TYPED_MIN})",
    )
    ap.add_argument("-v", "--verbose", action="store_true", help="also one row per module of each package")
    args = ap.parse_args(argv)
    paths = args.paths or [Path(__file__).resolve().parent.parent / "src" / "mmdyn"]
    missing = [p for p in paths if not p.exists()]
    if missing:
        print(f"habits.py: no such file or folder: {', '.join(map(str, missing))}", file=sys.stderr)
        return 2
    if not args.check:
        print(report(paths, verbose=args.verbose))
        return 0
    findings = check(paths, args.min_typed)
    for f in findings:
        print(f)
    print(f"habits.py --check: {len(findings)} finding(s) in {len(paths)} path(s)", file=sys.stderr)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
