"""The house rules of issue 13 that a reader cannot see break: the case kind lives in
``mmdyn.cases`` only (no case-name string test elsewhere), ``sweep/`` and ``reproduce/``
sit side by side on ``cases/`` (neither imports the other, no private name crosses a
package boundary), one registry answers for every case, and ``tune`` is small functions.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import mmdyn
from mmdyn import cases
from mmdyn.exceptions import MmdynError, UnknownCaseError

SRC = Path(mmdyn.__file__).resolve().parent


def _case_literals() -> set[str]:
    return {"omni", "diff", *cases.names(kind=None)}


#: (module, name) pairs whose comparison against "omni" is about a *base kind* (the robot's
#: wheel arrangement: omni, differential, mecanum, … detected from the wheel names), not a case.
BASE_KIND_NAMES = {("robot.py", "kind"), ("robot.py", "words")}


def _names(node: ast.AST) -> set[str]:
    if isinstance(node, ast.Name):
        return {node.id}
    if isinstance(node, ast.Attribute):
        return {node.attr}
    return set()


def _strings(node: ast.AST) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [s for e in node.elts for s in _strings(e)]
    return []


def case_string_tests(tree: ast.AST, rel: str, literals: set[str]) -> list[str]:
    """Every case-kind string test in ``tree``: a comparison with a case name, a
    ``startswith("diff-")``-style prefix test, a ``name[5:]`` / ``name[len("diff-"):]`` slice."""
    prefixes = ("omni", "diff", "robustness", "mpc-")
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            hits = [s for o in operands for s in _strings(o) if s in literals]
            others = set().union(*(_names(o) for o in operands))
            if hits and "base_kind" not in others and not any((rel, n) in BASE_KIND_NAMES for n in others):
                out.append(f"{rel}:{node.lineno}: comparison with {hits[0]!r}")
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in ("startswith", "endswith", "removeprefix")
        ):
            for s in (s for a in node.args for s in _strings(a)):
                if s.startswith(prefixes):
                    out.append(f"{rel}:{node.lineno}: .{node.func.attr}({s!r})")
        elif isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Slice):
            lo = node.slice.lower
            if isinstance(lo, ast.Constant) and lo.value == 5 and node.slice.upper is None:
                out.append(f"{rel}:{node.lineno}: [5:] slice")
            elif (
                isinstance(lo, ast.Call)
                and _names(lo.func) == {"len"}
                and lo.args
                and any(s.startswith(prefixes) for s in _strings(lo.args[0]))
            ):
                out.append(f"{rel}:{node.lineno}: [len({_strings(lo.args[0])[0]!r}):] slice")
    return out


def _modules(under: str = ""):
    for path in sorted((SRC / under).rglob("*.py")):
        yield path.relative_to(SRC).as_posix(), ast.parse(path.read_text(encoding="utf-8"))


def test_no_case_string_test_outside_cases():
    literals = _case_literals()
    found = [
        hit
        for rel, tree in _modules()
        if not rel.startswith("cases/")
        for hit in case_string_tests(tree, rel, literals)
    ]
    assert not found, (
        "case-kind string tests outside mmdyn/cases/ (make them a Case attribute or method):\n" + "\n".join(found)
    )


@pytest.mark.parametrize(
    "code, caught",
    [
        ('if case == "omni": pass', True),
        ('ok = "diff-circle" != name', True),
        ('ok = name in ("diff-lemniscate", "x")', True),
        ('ok = name.startswith("diff-")', True),
        ("t = case[5:]", True),
        ('t = name[len("mpc-diff-"):]', True),
        ('ok = robot.base_kind != "omni"', False),
        ("ok = case.paper_torque_limit is not None", False),
        ("t = name[4:]", False),
    ],
)
def test_the_checker_catches_what_it_should(code, caught):
    assert bool(case_string_tests(ast.parse(code), "x.py", _case_literals())) is caught


def _imports(tree: ast.AST, rel: str):
    """(absolute module, imported names) of every import in module ``rel``."""
    pkg = ["mmdyn", *rel.split("/")[:-1]]
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = pkg[: len(pkg) - node.level + 1] if node.level else []
            mod = ".".join([*base, *([node.module] if node.module else [])])
            yield mod, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []


@pytest.mark.parametrize(
    "pkg, forbidden",
    [
        ("sweep", "mmdyn.reproduce"),
        ("reproduce", "mmdyn.sweep"),
        ("cases", "mmdyn.reproduce"),
        ("cases", "mmdyn.sweep"),
    ],
)
def test_sweep_and_reproduce_sit_side_by_side_on_cases(pkg, forbidden):
    bad = [
        f"{rel}: {mod}"
        for rel, tree in _modules(pkg)
        for mod, _ in _imports(tree, rel)
        if mod == forbidden or mod.startswith(forbidden + ".")
    ]
    assert not bad, f"{pkg}/ imports {forbidden}:\n" + "\n".join(bad)


@pytest.mark.parametrize("pkg", ["cases", "sweep", "reproduce"])
def test_no_private_name_crosses_a_package_boundary(pkg):
    own = f"mmdyn.{pkg}"
    bad = [
        f"{rel}: {mod}.{n}"
        for rel, tree in _modules(pkg)
        for mod, names in _imports(tree, rel)
        if mod.startswith("mmdyn") and not (mod == own or mod.startswith(own + "."))
        for n in names
        if n.startswith("_") and not n.startswith("__")
    ]
    assert not bad, "private names imported from another package:\n" + "\n".join(bad)


def test_no_scenario_is_changed_after_construction():
    bad = []
    for rel, tree in _modules():
        for node in ast.walk(tree):
            if isinstance(node, (ast.Assign, ast.AugAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    for e in t.elts if isinstance(t, ast.Tuple) else [t]:
                        if isinstance(e, ast.Attribute) and isinstance(e.value, ast.Name) and e.value.id == "scn":
                            bad.append(f"{rel}:{node.lineno}: scn.{e.attr} = …")
    assert not bad, "scenarios are built with their gains and horizon, not changed afterwards:\n" + "\n".join(bad)


def test_one_registry_for_reproduce_sweep_and_tune():
    from mmdyn import reproduce, sweep

    assert list(reproduce.CASES) == cases.names()
    assert list(sweep.CASES) == cases.names(paper=True) == ["omni", "diff-circle", "diff-lemniscate", "diff-lissajous"]
    assert reproduce.resolve_cases(["diff", "omni"]) == ["diff-circle", "diff-lemniscate", "diff-lissajous", "omni"]
    with pytest.raises(UnknownCaseError) as info:
        cases.get("diff-cirle")
    text = str(info.value)
    assert "'diff-cirle'" in text and "diff-circle" in text and "robustness-omni" in text
    assert isinstance(info.value, MmdynError)
    for n in cases.names():
        assert cases.get(n).name == n
    with pytest.raises(MmdynError, match="already registered"):
        cases.register(cases.get("omni"))


def test_a_case_builds_its_scenario_with_its_gains():
    case = cases.get("diff-lemniscate")
    gains = case.gains({"kp": 7.0, "k3": 2.5})
    scn = case.scenario(quick=True, gains=gains, t_final=0.5, t_conv=0.25)
    assert scn.gains is gains and (scn.t_final, scn.t_conv) == (0.5, 0.25)
    assert scn.controller().gains is gains
    assert case.gain_values(gains)["k3"] == 2.5 and case.gain_values(gains)["kp2"] == 7.0
    paper = case.scenario(quick=True)
    assert paper.gains.kp.tolist() == case.paper_vectors()["kp"].tolist() and paper.t_final == 1.0


def test_tune_is_small_functions():
    import importlib

    tune_module = importlib.import_module("mmdyn.sweep.tune")

    path = Path(tune_module.__file__)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    long = [
        f"{n.name}: {n.end_lineno - n.lineno + 1} lines"
        for n in ast.walk(tree)
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)) and n.end_lineno - n.lineno + 1 > 80
    ]
    assert not long, long
    assert not hasattr(tune_module.TuneResult, "best_gains")


def test_modules_outside_fast_use_only_its_interface():
    """Issue 23, item 5: outside ``mmdyn/fast/``, only ``mmdyn.fast`` itself is imported
    from (never ``mmdyn.fast.<module>``), and only the names of ``fast.INTERFACE``."""
    from mmdyn import fast

    bad = []
    for rel, tree in _modules():
        if rel.startswith("fast/"):
            continue
        for mod, names in _imports(tree, rel):
            if mod.startswith("mmdyn.fast."):
                bad.append(f"{rel}: imports from {mod}")
            elif mod == "mmdyn.fast":
                bad += [f"{rel}: {n} is not in fast.INTERFACE" for n in names if n not in fast.INTERFACE]
            elif mod == "mmdyn" and "fast" in names:
                bad.append(f"{rel}: imports the fast package itself")
    assert not bad, "\n".join(bad)
    assert set(fast.INTERFACE) <= set(fast.__all__)
    for name in fast.INTERFACE:
        assert getattr(fast, name) is not None
