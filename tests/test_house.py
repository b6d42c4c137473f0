"""The house rules of issues 13 and 23 that a reader cannot see break: the case kind lives in
the case classes only (no case-name string test elsewhere), ``sweep/``, ``reproduce/`` and
``apps/`` sit side by side on ``cases/`` (none imports another, no private name crosses a
package boundary), one registry answers for every case, ``tune`` is small functions, no
module imports itself back through others (no circles), the papers' packages use only the
core's public names, the core names no paper, and only ``fast/`` reaches past its interface.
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
        ("cases", "mmdyn.apps"),
        ("apps", "mmdyn.reproduce"),
        ("apps", "mmdyn.sweep"),
        ("reproduce", "mmdyn.apps"),
        ("sweep", "mmdyn.apps"),
        ("papers", "mmdyn.reproduce"),
        ("papers", "mmdyn.sweep"),
        ("papers", "mmdyn.apps"),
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


@pytest.mark.parametrize("pkg", ["cases", "sweep", "reproduce", "apps", "papers"])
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


# ------------------------------------------------------------------ issue 23: one house, second step
#: The generic core: what a robot is and how it moves, is controlled and is shown.  The
#: applications on it (``reproduce``, ``sweep``, ``apps``, ``validation``, ``perf``, the CLI)
#: and the papers (``papers/``) are not the core.
NOT_CORE = ("papers/", "apps/", "reproduce/", "sweep/", "validation/", "perf/", "cli.py", "__main__.py")


def _module_names() -> dict[str, str]:
    """dotted module name → path relative to mmdyn/, every module of the package."""
    out = {}
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).as_posix()
        parts = ["mmdyn", *rel[:-3].split("/")]
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = rel
    return out


def _edges(tree: ast.AST, rel: str, known: dict[str, str]) -> set[str]:
    """The modules ``rel`` imports, anywhere in it (top level, functions, TYPE_CHECKING): for
    ``from P import n`` the submodule P.n when there is one, else P itself."""
    out = set()
    pkg = ["mmdyn", *rel.split("/")[:-1]]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in known}
        elif isinstance(node, ast.ImportFrom):
            base = pkg[: len(pkg) - node.level + 1] if node.level else []
            mod = ".".join([*base, *([node.module] if node.module else [])])
            subs = {f"{mod}.{a.name}" for a in node.names if f"{mod}.{a.name}" in known}
            out |= subs
            if len(subs) < len(node.names) and mod in known:
                out.add(mod)
    return out


def import_graph() -> dict[str, set[str]]:
    """module → the mmdyn modules it imports (see :func:`_edges`)."""
    known = _module_names()
    return {known_name: _edges(tree, rel, known) - {known_name}
            for rel, tree in _modules() for known_name in [n for n, r in known.items() if r == rel]}  # fmt: skip


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_the_circle_finder_finds_circles():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set(), "c": {"a", "b"}}) == []


def _package(module: str) -> str:
    """mmdyn.cases.base → mmdyn.cases; mmdyn.robot → mmdyn.robot (a top-level module is its own)."""
    return ".".join(module.split(".")[:2])


def test_no_circles_among_modules_or_packages():
    """Issue 23: no module imports itself back through others, counting every import (in
    functions and under TYPE_CHECKING too), and no package does either (mmdyn.cases ->
    mmdyn.papers -> mmdyn.cases would be one): what ``farm-studio look`` draws as circles."""
    graph = import_graph()
    assert not circles(graph), "import circles among mmdyn's modules:\n" + "\n".join(map(str, circles(graph)))
    packages: dict[str, set[str]] = {}
    for a, targets in graph.items():
        packages.setdefault(_package(a), set())
        packages[_package(a)] |= {_package(b) for b in targets if b != "mmdyn" and a != "mmdyn"} - {_package(a)}
    assert not circles(packages), "import circles among mmdyn's packages:\n" + "\n".join(map(str, circles(packages)))


def test_the_papers_packages_use_only_public_core_names():
    """Issue 23: ``mmdyn/papers/`` imports from the core only public modules and names (no
    ``_private`` module or name; from ``mmdyn.fast`` only its interface, checked below)."""
    bad = []
    for rel, tree in _modules("papers"):
        for mod, names in _imports(tree, rel):
            if not mod.startswith("mmdyn") or mod.startswith("mmdyn.papers"):
                continue
            if any(part.startswith("_") for part in mod.split(".")):
                bad.append(f"{rel}: imports the private module {mod}")
            bad += [f"{rel}: {mod}.{n} is private" for n in names if n.startswith("_")]
    assert not bad, "\n".join(bad)


def test_the_core_names_no_paper():
    """Issue 23: the core (everything but :data:`NOT_CORE`) imports nothing from
    ``mmdyn.papers``, anywhere.  The one tie is the case registry's :data:`PROVIDERS`: module
    names as strings, imported with ``importlib`` on first use of the registry."""
    from mmdyn.cases import registry

    bad = []
    mentions = []
    for rel, tree in _modules():
        if rel.startswith(NOT_CORE):
            continue
        for mod, names in _imports(tree, rel):
            if mod == "mmdyn.papers" or mod.startswith("mmdyn.papers.") or (mod == "mmdyn" and "papers" in names):
                bad.append(f"{rel}: imports {mod}")
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("mmdyn.papers"):
                mentions.append(rel)
    assert not bad, "the core imports the papers:\n" + "\n".join(bad)
    assert set(mentions) == {"cases/registry.py"}, mentions
    assert registry.PROVIDERS == ("mmdyn.papers",)
    # what the provider gives is what the registry holds, in its order
    import mmdyn.papers

    assert [c.name for c in mmdyn.papers.cases()] == cases.names(kind=None)


def test_the_import_reader_sees_imports_in_functions_and_private_modules():
    tree = ast.parse("def f():\n    from ..papers.omni import OmniGains\n")
    assert [m for m, _ in _imports(tree, "control/x.py")] == ["mmdyn.papers.omni"]
    tree = ast.parse("from ..._lazy import lazy_exports\n")
    assert [m for m, _ in _imports(tree, "papers/omni/x.py")] == ["mmdyn._lazy"]


def test_a_case_is_one_class_with_no_runner_table_beside_it():
    """Issue 23, item 2: what runs a case is its class's :meth:`run` (no ``RUNNERS`` or
    ``MPC_FIGURES`` dict keyed by case type anywhere), and every case defines it."""
    from mmdyn.cases import Case, MPCCase

    for n in cases.names(kind=None):
        c = cases.get(n)
        method = "figures" if isinstance(c, MPCCase) else "run"
        assert getattr(type(c), method) is not getattr(MPCCase if method == "figures" else Case, method), (n, method)
    tables = []
    for rel, tree in _modules():
        for node in ast.walk(tree):
            targets = (
                node.targets
                if isinstance(node, ast.Assign)
                else [node.target]
                if isinstance(node, ast.AnnAssign)
                else []
            )
            for t in targets:
                if isinstance(t, ast.Name) and t.id in ("RUNNERS", "MPC_FIGURES"):
                    tables.append(f"{rel}:{node.lineno}: {t.id}")
    assert not tables, tables
