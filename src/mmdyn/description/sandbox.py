"""Untrusted input as data: a private YAML loader and a restricted xacro renderer.

Two things here treat a file from outside mmdyn as *data*, not as a program:

* :func:`safe_load_yaml` parses YAML with a loader whose constructor table is its own
  (the standard tags a parameter file needs: null, bool, int, float, str, seq, map, set,
  omap, pairs, timestamp).  Other code registering constructors on ``yaml.SafeLoader`` —
  xacro 2.x adds evaluating ``!degrees``/``!radians``/... tags there for the whole process
  — does not reach it.  Aliases that would expand to more than :data:`MAX_YAML_NODES`
  nodes ("billion laughs") are refused.  :func:`describe_yaml_error` says what is wrong
  with a YAML file without quoting it (line and column only).
* :func:`render_restricted` runs xacro with a whitelisting evaluator instead of Python's
  ``eval``: literals, arithmetic, comparisons, boolean operators, conditional expressions,
  subscripts, calls of math functions and xacro's own helpers and a few harmless builtins
  (``len``, ``min``, ``dict`` ...), attribute access only on namespaces and dictionaries
  (never a name starting with ``_``, never ``python``).  A function is never a value (it
  may only be called where it is named: nothing reaches one through ``map`` or
  ``sorted(key=...)``).  ``**``, ``<<`` and big-integer products are capped at
  :data:`MAX_INT_BITS` bits; every string, list or ``%`` format at :data:`MAX_SEQ` items
  (counting a shared item each time it occurs); expressions at :data:`MAX_DEPTH` levels of
  nesting.  ``$(arg ...)``, ``$(dirname)``, ``$(find PKG)`` (from the robot's package
  index) and ``$(env X)``/``$(optenv X d)`` (only what ``--xacro-env`` gives:
  :func:`resolve_substitution`, shared with trusted expansions) are the substitution args
  (no ``$(eval)``, ``$(cwd)``, ``$(anon)``); ``xacro:include`` and
  ``xacro.load_yaml`` may only read files the parent allowed (:class:`Allowed`: the
  robot's own package or folder and its packages, links resolved, no dot-files).

This module imports nothing from mmdyn (but its base error class, when imported as part of
it): :mod:`mmdyn.description.urdf` runs it as a script in a child process (``python -I
sandbox.py``) under ``RLIMIT_AS``/``RLIMIT_CPU`` and a wall-clock timeout, so that an
expansion that is slow or large within the caps (a macro that calls itself twice per level
...) ends with an error instead of a hang.  The rules above are patterns; the child also
holds by mechanism: once its modules are imported, :func:`lock_down` installs an audit
hook that lets it read nothing but the allowed files and refuses writing, imports,
processes, sockets and ``ctypes`` (and sets ``RLIMIT_FSIZE`` 0, ``RLIMIT_NOFILE`` 16).
The child reads one JSON request on stdin and writes one JSON line on stdout (with the
files its hook allowed, for the parent's audit), followed by the URDF's UTF-8 bytes.
"""

from __future__ import annotations

import ast
import io
import json
import math
import operator
import os
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.parser import Parser
from yaml.reader import Reader
from yaml.resolver import Resolver
from yaml.scanner import Scanner

__all__ = [
    "MAX_INT_BITS",
    "MAX_SEQ",
    "MAX_YAML_NODES",
    "MAX_DEPTH",
    "Allowed",
    "RestrictedError",
    "SubstitutionError",
    "resolve_substitution",
    "under_stub",
    "STUB_ROOT",
    "SandboxRefusal",
    "describe_yaml_error",
    "lock_down",
    "safe_load_yaml",
    "restricted_eval",
    "render_restricted",
]

#: Largest integer (in bits) an untrusted expression may make with ``**``, ``*`` or ``<<``.
MAX_INT_BITS = 4096
#: Longest string, list or range an untrusted expression may make.
MAX_SEQ = 1_000_000
#: Most nodes a YAML document may expand to through aliases.
MAX_YAML_NODES = 100_000
#: Largest URDF text (characters, and bytes of UTF-8) an untrusted xacro may expand to.
MAX_URDF_CHARS = 64_000_000
#: Deepest nesting (levels of the syntax tree) of an untrusted expression.
MAX_DEPTH = 100
#: Most digits ``round(x, n)`` may round to (either way) in an untrusted expression.
MAX_ROUND_DIGITS = 1000
#: Largest file ``xacro.load_yaml`` reads in the sandbox.
MAX_YAML_BYTES = 16_000_000
#: Most characters of the child's prints passed on to its stderr (the rest are dropped).
MAX_STDERR_CHARS = 64 * 1024
#: Longest error message the child reports.
MAX_MESSAGE = 4000


try:  # imported as mmdyn.description.sandbox: an mmdyn error; run as the child's script: no package
    from ..exceptions import MmdynError as _ErrorBase
except ImportError:
    _ErrorBase = Exception  # type: ignore[assignment,misc]


class RestrictedError(_ErrorBase):
    """An untrusted file asked for something the restricted reader does not allow (an
    :class:`~mmdyn.exceptions.MmdynError` when this module is imported from mmdyn)."""


class SubstitutionError(_ErrorBase):
    """A ``$(find)``/``$(env)`` that mmdyn cannot resolve: a package that is not among the
    robot's packages, an environment variable that was not given."""


#: Where a stub package (``--stub-package NAME``) seems to live: a folder that does not exist;
#: ``xacro:include``s below it are skipped, so its optional accessory is simply left out.
STUB_ROOT = "/mmdyn-stub-package"


def resolve_substitution(
    inner: str,
    *,
    packages: dict[str, str],
    stubs: tuple[str, ...] = (),
    env: dict[str, str] | None = None,
    current_file: str = "",
    read_environment: bool = False,
) -> str | None:
    """The value of ``$(find PKG)``, ``$(env X)`` or ``$(optenv X [default])`` (``inner`` is
    what stands between the parentheses) the way mmdyn resolves them, in trusted and
    sandboxed expansions alike: a package from the robot's package index (``packages``:
    name → folder; ``stubs``: names that stand in for absent optional packages), a variable
    from ``env`` (what ``--xacro-env X=VALUE`` gives), then — ``read_environment``, a trusted
    expansion only — the process's environment; ``$(optenv)`` falls back on its default.  A
    sandboxed expansion never reads the environment.  None for any other command;
    :class:`SubstitutionError` naming the package or variable and the fix."""
    words = inner.split()
    command = words[0] if words else ""
    where = f" in {current_file}" if current_file else ""
    env = {**(dict(os.environ) if read_environment else {}), **(env or {})}
    if command == "find":
        if len(words) != 2:
            raise SubstitutionError(f"$({inner}){where}: $(find PKG) takes one package name")
        name = words[1]
        if name in packages:
            return packages[name]
        if name in stubs:
            return f"{STUB_ROOT}/{name}"
        known = ", ".join(sorted(packages)[:12]) + (" ..." if len(packages) > 12 else "")
        raise SubstitutionError(
            f"package {name!r} (wanted by $(find {name}){where}) is not among the robot's packages "
            f"({known or 'none'}); pass --package-dir DIR (package_dirs=[DIR]) with the folder that holds it "
            f"(a workspace's src/, or a share/ folder), or --stub-package {name} (stub_packages=[{name!r}]) "
            f"if it is an optional accessory the robot does not use"
        )
    if command == "env":
        if len(words) != 2:
            raise SubstitutionError(f"$({inner}){where}: $(env NAME) takes one variable name")
        if words[1] in env:
            return env[words[1]]
        raise SubstitutionError(
            f"$(env {words[1]}){where} reads the environment variable {words[1]!r}, which mmdyn does not pass "
            f"on to a xacro; give its value with --xacro-env {words[1]}=VALUE (xacro_env={{{words[1]!r}: '...'}})"
        )
    if command == "optenv":
        if len(words) < 2:
            raise SubstitutionError(f"$({inner}){where}: $(optenv NAME [default]) needs a variable name")
        return env.get(words[1], " ".join(words[2:]))
    return None


def under_stub(path: str) -> bool:
    """Whether ``path`` lies below :data:`STUB_ROOT` (a stub package's file)."""
    return path == STUB_ROOT or path.startswith(STUB_ROOT + "/")


# --------------------------------------------------------------------------- YAML
_SC = SafeConstructor
_STANDARD_CONSTRUCTORS = {
    "tag:yaml.org,2002:null": _SC.construct_yaml_null,
    "tag:yaml.org,2002:bool": _SC.construct_yaml_bool,
    "tag:yaml.org,2002:int": _SC.construct_yaml_int,
    "tag:yaml.org,2002:float": _SC.construct_yaml_float,
    "tag:yaml.org,2002:timestamp": _SC.construct_yaml_timestamp,
    "tag:yaml.org,2002:omap": _SC.construct_yaml_omap,
    "tag:yaml.org,2002:pairs": _SC.construct_yaml_pairs,
    "tag:yaml.org,2002:set": _SC.construct_yaml_set,
    "tag:yaml.org,2002:str": _SC.construct_yaml_str,
    "tag:yaml.org,2002:seq": _SC.construct_yaml_seq,
    "tag:yaml.org,2002:map": _SC.construct_yaml_map,
    None: _SC.construct_undefined,
}


class _DataLoader(Reader, Scanner, Parser, Composer, SafeConstructor, Resolver):
    """A safe YAML loader with its own constructor tables (never ``yaml.SafeLoader``'s)."""

    yaml_constructors = dict(_STANDARD_CONSTRUCTORS)
    yaml_multi_constructors: dict = {}

    def __init__(self, stream: str) -> None:
        Reader.__init__(self, stream)
        Scanner.__init__(self)
        Parser.__init__(self)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)


def _expanded_size(node: Any, memo: dict[int, int], limit: int) -> int:
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = 1  # guards against recursive structures
    size = 1
    if isinstance(node, dict):
        for k, v in node.items():
            size += _expanded_size(k, memo, limit) + _expanded_size(v, memo, limit)
            if size > limit:
                break
    elif isinstance(node, (list, tuple, set)):
        for v in node:
            size += _expanded_size(v, memo, limit)
            if size > limit:
                break
    memo[key] = size
    return size


def safe_load_yaml(text: str, *, extra_constructors: dict | None = None) -> Any:
    """Parse YAML ``text`` as plain data with mmdyn's private loader.

    Raises ``yaml.YAMLError`` for invalid YAML or a tag that is not a standard one
    (``!!python/object``, ``!degrees`` ...), and :class:`RestrictedError` for a document
    that aliases expand beyond :data:`MAX_YAML_NODES` nodes.  ``extra_constructors``
    (tag → function(loader, node)) is used by the restricted xacro renderer for xacro's
    unit tags.
    """
    loader_cls: type = _DataLoader
    if extra_constructors:
        loader_cls = type(
            "_DataLoaderWithUnits",
            (_DataLoader,),
            {
                "yaml_constructors": {**_STANDARD_CONSTRUCTORS, **extra_constructors},
                "yaml_multi_constructors": {},
            },
        )
    loader = loader_cls(text)
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    if _expanded_size(data, {}, MAX_YAML_NODES) > MAX_YAML_NODES:
        raise RestrictedError(
            f"the YAML expands (through aliases) to more than {MAX_YAML_NODES} values; "
            f"write the values out instead of nesting aliases"
        )
    return data


# --------------------------------------------------------------------------- expressions
_BINOPS = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
    ast.Pow: operator.pow,
    ast.LShift: operator.lshift,
    ast.RShift: operator.rshift,
    ast.BitAnd: operator.and_,
    ast.BitOr: operator.or_,
    ast.BitXor: operator.xor,
}
_UNARY: dict[type, Callable[[Any], Any]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
    ast.Not: operator.not_,
    ast.Invert: operator.invert,
}
_CMPOPS = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
    ast.In: lambda a, b: a in b,
    ast.NotIn: lambda a, b: a not in b,
    ast.Is: operator.is_,
    ast.IsNot: operator.is_not,
}
#: Methods of plain values an untrusted expression may call (none that pads or formats:
#: ``rjust``/``ljust``/``center``/``zfill``/``expandtabs``/``format`` are not reachable).
_METHODS = {
    str: {
        "upper",
        "lower",
        "strip",
        "lstrip",
        "rstrip",
        "split",
        "rsplit",
        "join",
        "replace",
        "startswith",
        "endswith",
        "capitalize",
        "title",
        "count",
        "find",
        "index",
        "isdigit",
    },
    dict: {"get", "keys", "values", "items"},
    list: {"index", "count"},
    tuple: {"index", "count"},
}
#: Built-in callables an untrusted expression may call (whatever name reaches them).
_SAFE_BUILTINS = (
    list,
    dict,
    tuple,
    len,
    str,
    float,
    int,
    bool,
    min,
    max,
    round,
    abs,
    sorted,
    map,
    zip,
    enumerate,
    reversed,
    all,
    any,
    sum,
    range,
)
#: math functions whose cost grows with their integer argument.
_EXPENSIVE_MATH = {"factorial", "comb", "perm", "prod"}
#: One ``%`` conversion: ``%(key)`` flags width ``.precision`` length-modifier type.
_FORMAT_SPEC = re.compile(r"%(\([^)]*\))?[-#0 +]*(\*|\d+)?(?:\.(\*|\d*))?[hlL]?(.|$)", re.DOTALL)
_SCALARS = (int, float, bool, type(None))


def _capped_range(*args: int) -> range:
    r = range(*args)
    if len(r) > MAX_SEQ:
        raise RestrictedError(f"range{args} has {len(r)} items, more than the {MAX_SEQ} allowed")
    return r


def _capped_sum(iterable: Any, start: Any = 0) -> Any:
    """``sum`` of numbers only (summing lists or strings is quadratic)."""
    items = list(iterable)
    for x in (start, *items):
        if not isinstance(x, (int, float)):
            raise RestrictedError(f"sum() of a {type(x).__name__} is not allowed in an untrusted xacro (numbers only)")
    return sum(items, start)


def _capped_round(number: Any, ndigits: Any = None) -> Any:
    """``round`` with at most :data:`MAX_ROUND_DIGITS` digits either way (``round(1, -10**8)``
    computes ``10**10**8``)."""
    if isinstance(ndigits, int) and abs(ndigits) > MAX_ROUND_DIGITS:
        raise RestrictedError(f"round(..., {ndigits}) has more than {MAX_ROUND_DIGITS} digits; not allowed")
    return round(number, ndigits)


def _weight(value: Any, memo: dict[int, int] | None = None, level: int = 0) -> int:
    """The size of ``value`` as text would make it, roughly: characters of a string, one
    per number (and per 64 bits of a big integer), one plus the items of a container —
    counting a shared item each time it occurs (``[[0]*1000]*1000`` weighs 1 001 001)."""
    if isinstance(value, str):
        return len(value)
    if isinstance(value, bool) or value is None or isinstance(value, float):
        return 1
    if isinstance(value, int):
        return 1 + value.bit_length() // 64
    if isinstance(value, range):
        return 1 + len(value)
    if not isinstance(value, (list, tuple, dict, set, frozenset)):
        return 1
    if memo is None:
        memo = {}
    key = id(value)
    if key in memo:
        return memo[key]
    if level > MAX_DEPTH:
        raise RestrictedError(f"a value nested more than {MAX_DEPTH} levels deep is not allowed in an untrusted xacro")
    items: Any = list(value.keys()) + list(value.values()) if isinstance(value, dict) else value
    kinds = set(map(type, items))
    if kinds <= {float, bool, type(None)}:
        total = 1 + len(items)
    elif kinds <= {int, bool}:
        total = 1 + len(items) + sum(map(int.bit_length, items)) // 64
    elif kinds <= {str}:
        total = 1 + len(items) + sum(map(len, items))
    else:
        total = 1
        for item in items:
            total += _weight(item, memo, level + 1)
            if total > MAX_SEQ:
                break
    memo[key] = total
    return total


def _text_size(x: Any, kind: str) -> int:
    """The most characters the ``%`` conversion ``kind`` (``s``, ``d``, ``f`` ...) makes of ``x``
    (besides its width and precision)."""
    if isinstance(x, str):
        return len(x)
    if isinstance(x, int):
        return 2 + x.bit_length() // 3
    if isinstance(x, float):  # '%f' % 1e308 and '%d' % 1e308 write all 309 digits
        big = kind in "fFdiu" and math.isfinite(x) and abs(x) >= 1
        return 25 + (int(math.log10(abs(x))) if big else 0)
    return 25 * _weight(x)


def _check_format(fmt: str, args: Any) -> None:
    """Refuse, before formatting, a ``%`` format that makes more than :data:`MAX_SEQ`
    characters: its widths and precisions plus the text of its arguments."""
    total, i = len(fmt), 0
    for m in _FORMAT_SPEC.finditer(fmt):
        key, width, precision, kind = m.groups()
        for part in (width, precision):
            if part == "*":
                raise RestrictedError(f"a '*' width or precision in the format {fmt[:40]!r} is not allowed")
            if part and (len(part) > 7 or int(part) > MAX_SEQ):
                raise RestrictedError(
                    f"a width or precision of {part[:12]}{'...' if len(part) > 12 else ''} in a '%' format is more "
                    f"than the {MAX_SEQ} characters an untrusted xacro may make"
                )
            total += int(part or 0)
        if kind == "%":
            continue
        if key is not None and isinstance(args, dict):
            arg = args.get(key[1:-1])
        elif isinstance(args, tuple):
            arg = args[i] if i < len(args) else None
            i += 1
        else:
            arg = args
        total += _text_size(arg, kind)
        if total > MAX_SEQ:
            raise RestrictedError(
                f"the '%' format would make more than the {MAX_SEQ} characters an untrusted xacro may make"
            )


def _check_value(value: Any) -> Any:
    """``value``, if it is within the caps (integer bits, :func:`_weight`); else refused."""
    if isinstance(value, int) and not isinstance(value, bool):
        if value.bit_length() > MAX_INT_BITS:
            raise RestrictedError(f"an integer of {value.bit_length()} bits is more than the {MAX_INT_BITS} allowed")
    elif isinstance(value, (str, list, tuple, dict, range, set, frozenset)):
        size = _weight(value)
        if size > MAX_SEQ:
            raise RestrictedError(f"a value of {size} items or characters is more than the {MAX_SEQ} allowed")
    return value


def _tree_depth(tree: ast.AST) -> int:
    """How many levels deep the syntax tree ``tree`` nests (iteratively: any depth)."""
    deepest, todo = 0, [(tree, 1)]
    while todo:
        node, level = todo.pop()
        deepest = max(deepest, level)
        todo.extend((c, level + 1) for c in ast.iter_child_nodes(node) if not isinstance(c, ast.expr_context))
    return deepest


def _too_deep() -> RestrictedError:
    return RestrictedError(
        f"the expression nests more than {MAX_DEPTH} levels deep (brackets, operators, calls); an untrusted "
        f"xacro may not nest deeper — split it into properties"
    )


#: The role of a sub-expression: a value (the default), the function of a call, or the
#: object before a ``.`` (a namespace such as ``math`` or ``xacro`` may only be that).
_VALUE, _CALLEE, _BASE = "value", "callee", "base"


class _Evaluator:
    """Evaluate a parsed expression by walking its AST (no ``eval``, no code objects).

    A function (or a class, or a namespace) is never a value: it may only be called where
    it is named (``f(...)``, ``math.f(...)``), so nothing reaches a refused function through
    ``map``/``sorted(key=...)``/``min(key=...)``/a list of functions.
    """

    def __init__(self, symbols: Any, allowed: dict[int, Any], namespaces: tuple[type, ...]) -> None:
        self.symbols = symbols
        self.allowed = allowed  # id(callable) -> the callable to call instead
        self.namespaces = namespaces

    def run(self, text: str) -> Any:
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as exc:
            msg = f"invalid expression {text.strip()[:200]!r}: {exc.msg}"
            raise SyntaxError(msg) from None  # habits: allow (eval's contract)
        except (MemoryError, RecursionError):  # Python's parser: "s_push: parser stack overflow"
            raise _too_deep() from None
        if _tree_depth(tree) > MAX_DEPTH + 1:
            raise _too_deep()
        return self.eval(tree.body)

    def eval(self, node: ast.AST, role: str = _VALUE) -> Any:
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            raise RestrictedError(
                f"{type(node).__name__} expressions ({ast.unparse(node)[:200]!r}) are not allowed in an untrusted xacro"
            )
        result = method(node)
        if role == _VALUE and callable(result):
            raise RestrictedError(
                f"{ast.unparse(node)[:200]!r} is a function: an untrusted xacro may only call it where it "
                f"names it (f(...)), never pass it as a value (to map, sorted(key=...), min, max, a list ...)"
            )
        if role == _VALUE and isinstance(result, self.namespaces):
            raise RestrictedError(
                f"{ast.unparse(node)[:200]!r} is a namespace: an untrusted xacro may only use its members "
                f"({ast.unparse(node)[:40]}.NAME)"
            )
        return result

    # literals and containers
    def _Constant(self, node: ast.Constant) -> Any:
        if isinstance(node.value, complex):
            raise RestrictedError("complex numbers are not allowed in an untrusted xacro")
        if isinstance(node.value, bytes):
            raise RestrictedError("bytes literals are not allowed in an untrusted xacro")
        return node.value

    def _List(self, node: ast.List) -> Any:
        return _check_value([self.eval(e) for e in node.elts])

    def _Tuple(self, node: ast.Tuple) -> Any:
        return _check_value(tuple(self.eval(e) for e in node.elts))

    def _Dict(self, node: ast.Dict) -> Any:
        if any(k is None for k in node.keys):
            raise RestrictedError("'**' in a dict display is not allowed in an untrusted xacro")
        return _check_value({self.eval(k): self.eval(v) for k, v in zip(node.keys, node.values)})  # type: ignore[arg-type]

    def _Name(self, node: ast.Name) -> Any:
        name = node.id
        self._check_name(name)
        try:
            return self.symbols[name]
        except KeyError:
            raise NameError(f"name '{name}' is not defined") from None  # habits: allow (eval's contract)

    @staticmethod
    def _check_name(name: str) -> None:
        if name.startswith("_") or name == "python":
            what = "the 'python' namespace" if name == "python" else f"names starting with '_' ({name!r})"
            raise RestrictedError(f"{what} cannot be used in an untrusted xacro")

    def _Attribute(self, node: ast.Attribute) -> Any:
        obj = self.eval(node.value, _BASE)
        attr = node.attr
        self._check_name(attr)
        if isinstance(obj, self.namespaces):
            try:
                return obj[attr]  # type: ignore[index]
            except KeyError:
                raise NameError(f"name '{attr}' is not defined") from None  # habits: allow (eval's contract)
        if isinstance(obj, dict) and attr in obj:
            return obj[attr]  # xacro's dotted access to YAML mappings
        raise RestrictedError(f"attribute '.{attr}' of a {type(obj).__name__} is not allowed in an untrusted xacro")

    def _Subscript(self, node: ast.Subscript) -> Any:
        obj = self.eval(node.value)
        if not isinstance(obj, (str, list, tuple, dict, range)):
            raise RestrictedError(f"subscripting a {type(obj).__name__} is not allowed in an untrusted xacro")
        return obj[self.eval(node.slice)]

    def _Slice(self, node: ast.Slice) -> Any:
        return slice(*(None if p is None else self.eval(p) for p in (node.lower, node.upper, node.step)))

    # operators
    def _BinOp(self, node: ast.BinOp) -> Any:
        a, b = self.eval(node.left), self.eval(node.right)
        op = type(node.op)
        if op not in _BINOPS:
            raise RestrictedError(f"operator {type(node.op).__name__} is not allowed in an untrusted xacro")
        _check_size(op, a, b)
        return _check_value(_BINOPS[op](a, b))

    def _UnaryOp(self, node: ast.UnaryOp) -> Any:
        return _UNARY[type(node.op)](self.eval(node.operand))

    def _BoolOp(self, node: ast.BoolOp) -> Any:
        result = None
        for value in node.values:
            result = self.eval(value)
            if isinstance(node.op, ast.And) and not result:
                return result
            if isinstance(node.op, ast.Or) and result:
                return result
        return result

    def _Compare(self, node: ast.Compare) -> bool:
        left = self.eval(node.left)
        for op, comp in zip(node.ops, node.comparators):
            right = self.eval(comp)
            if not _CMPOPS[type(op)](left, right):
                return False
            left = right
        return True

    def _IfExp(self, node: ast.IfExp) -> Any:
        return self.eval(node.body) if self.eval(node.test) else self.eval(node.orelse)

    # calls
    def _Call(self, node: ast.Call) -> Any:
        if any(isinstance(a, ast.Starred) for a in node.args) or any(k.arg is None for k in node.keywords):
            raise RestrictedError("'*args' and '**kwargs' are not allowed in an untrusted xacro")
        if isinstance(node.func, ast.Attribute):
            obj = self.eval(node.func.value, _BASE)
            attr = node.func.attr
            self._check_name(attr)
            if not isinstance(obj, self.namespaces) and not (isinstance(obj, dict) and attr in obj):
                kind = next((t for t in _METHODS if isinstance(obj, t)), None)
                if kind is None or attr not in _METHODS[kind]:
                    raise RestrictedError(
                        f"calling '.{attr}()' of a {type(obj).__name__} is not allowed in an untrusted xacro"
                    )
                args = [self.eval(a) for a in node.args]
                kwargs = {k.arg: self.eval(k.value) for k in node.keywords}
                _check_method(obj, attr, args)
                return _check_value(getattr(obj, attr)(*args, **kwargs))  # type: ignore[arg-type]
        func = self.eval(node.func, _CALLEE)
        target = self.allowed.get(id(func))
        if target is None:
            raise RestrictedError(
                f"calling {ast.unparse(node.func)[:200]!r} is not allowed in an untrusted xacro (allowed: math "
                f"functions, xacro.load_yaml/arg/dotify/tokenize/fatal/message/warning/error and "
                f"{', '.join(f.__name__ for f in _SAFE_BUILTINS)})"
            )
        args = [self.eval(a) for a in node.args]
        kwargs = {k.arg: self.eval(k.value) for k in node.keywords}
        return _check_value(target(*args, **kwargs))  # type: ignore[arg-type]


def _bits(x: Any) -> int:
    return abs(x).bit_length() if isinstance(x, int) and not isinstance(x, bool) else 0


def _check_size(op: type, a: Any, b: Any) -> None:
    """Refuse, before computing it, a result beyond the caps (``9**9**9``, ``'x'*10**8``,
    ``'%999999999s' % 1``)."""
    ints = all(isinstance(x, int) for x in (a, b))
    if op is ast.Pow and ints and b > 0 and abs(a) > 1:
        if b * math.log2(abs(a)) > MAX_INT_BITS:
            raise RestrictedError(
                f"{a!r} ** {b!r} is an integer of more than {MAX_INT_BITS} bits; an untrusted xacro "
                f"may not make numbers that large"
            )
    elif op is ast.LShift and ints and _bits(a) + max(b, 0) > MAX_INT_BITS:
        raise RestrictedError(f"{a!r} << {b!r} is more than {MAX_INT_BITS} bits")
    elif op is ast.Mult:
        if ints and _bits(a) + _bits(b) > MAX_INT_BITS:
            raise RestrictedError(f"the product is an integer of more than {MAX_INT_BITS} bits")
        for seq, n in ((a, b), (b, a)):
            if isinstance(seq, (str, list, tuple)) and isinstance(n, int) and _weight(seq) * max(n, 0) > MAX_SEQ:
                nested = "" if isinstance(seq, str) else f" (weighing {_weight(seq)} with what it holds)"
                raise RestrictedError(
                    f"repeating a {type(seq).__name__} of length {len(seq)}{nested} {n} times is more than the "
                    f"{MAX_SEQ} items an untrusted xacro may make"
                )
    elif op is ast.Add and isinstance(a, (str, list, tuple)) and isinstance(b, type(a)):
        if _weight(a) + _weight(b) > MAX_SEQ:
            raise RestrictedError(f"a value of {len(a) + len(b)} items is more than the {MAX_SEQ} allowed")
    elif op is ast.Mod and isinstance(a, str):
        _check_format(a, b)


def _check_method(obj: Any, attr: str, args: list) -> None:
    if attr == "replace" and len(args) >= 2 and isinstance(args[0], str) and isinstance(args[1], str):
        grow = obj.count(args[0]) * (len(args[1]) - len(args[0])) if args[0] else (len(obj) + 1) * len(args[1])
        if len(obj) + grow > MAX_SEQ:
            raise RestrictedError(f"str.replace would make {len(obj) + grow} characters; not allowed")
    if attr == "join" and args:
        items = list(args[0]) if not isinstance(args[0], (str, list, tuple)) else args[0]
        args[0] = items  # an iterator (reversed, zip ...) is used up by list(): join the list
        if sum(len(x) if isinstance(x, str) else 0 for x in items) + len(obj) * len(items) > MAX_SEQ:
            raise RestrictedError(f"str.join would make more than {MAX_SEQ} characters; not allowed")


def restricted_eval(
    text: str, symbols: Any, allowed: dict[int, Any] | None = None, namespaces: tuple[type, ...] = ()
) -> Any:
    """Evaluate the xacro expression ``text`` with the whitelisting evaluator.

    ``symbols`` maps names to values (a dict or xacro's symbol ``Table``); ``allowed``
    maps ``id(callable)`` to the callable to run for it (default: :data:`_SAFE_BUILTINS`
    and the math functions, ``range``/``sum``/``round`` capped); ``namespaces`` are the
    types whose attributes are lookups.

    Raises :class:`RestrictedError` for what an untrusted xacro may not do or make (the caps:
    :data:`MAX_INT_BITS`, :data:`MAX_SEQ`, :data:`MAX_DEPTH`), ``SyntaxError`` for text that
    is not an expression, ``NameError`` for an unknown name, and the errors the allowed
    operations themselves raise — ``TypeError``, ``ValueError``, ``ArithmeticError``
    (``ZeroDivisionError``, ``OverflowError``) and ``LookupError`` (``KeyError``,
    ``IndexError``) — nothing else.
    """
    if allowed is None:
        allowed = _default_allowed()
    if type(symbols) is dict:  # a plain mapping (not xacro's table): add the safe builtins
        import collections

        names = {f.__name__: f for f in _SAFE_BUILTINS}
        names.update((k, v) for k, v in vars(math).items() if not k.startswith("_"))
        symbols = collections.ChainMap(symbols, names, {"True": True, "False": False})
    return _Evaluator(symbols, allowed, tuple(namespaces)).run(text)


def _default_allowed() -> dict[int, Any]:
    allowed: dict[int, Any] = {id(f): f for f in _SAFE_BUILTINS}
    allowed[id(range)] = _capped_range
    allowed[id(sum)] = _capped_sum
    allowed[id(round)] = _capped_round
    for name, f in vars(math).items():
        if callable(f) and not name.startswith("_") and name not in _EXPENSIVE_MATH:
            allowed[id(f)] = f
    return allowed


# --------------------------------------------------------------------------- where files may be read
class SandboxRefusal(RestrictedError):
    """What the child's audit hook refused (an open outside the allowed roots, a process, a
    socket, an import ...); raised where Python raised the audit event."""


class Allowed:
    """The files an untrusted expansion may read: below one of ``roots`` (resolved folders)
    with no dot-named part below the root, and the files ``files`` (the top-level xacro,
    wherever it lies) — the rule of :meth:`mmdyn.description.packages.PackageIndex.root_of`,
    restated here because this module imports nothing from mmdyn in the child.  ``own``:
    whether the robot has an own root (a xacro straight in ``~`` has none)."""

    def __init__(self, roots: Sequence[str], files: Sequence[str] = (), own: bool = True) -> None:
        self.roots = [os.path.realpath(r) for r in roots]
        self.files = {os.path.realpath(f) for f in files}
        self.own = own

    def root_of(self, path: str) -> str | None:
        """The root holding ``path`` (resolved) with no dot part below it, else None."""
        real = os.path.realpath(path)
        for root in self.roots:
            if real == root:
                return root
            if os.path.commonpath([real, root]) == root:
                rel = os.path.relpath(real, root)
                if not any(part.startswith(".") for part in rel.split(os.sep)):
                    return root
        return None

    def allows(self, path: str) -> bool:
        """Whether ``path`` may be read."""
        return os.path.realpath(path) in self.files or self.root_of(path) is not None

    def why_not(self, path: str) -> str:
        """Why ``path`` may not be read (for an error message)."""
        real = os.path.realpath(path)
        inside = [r for r in self.roots if os.path.commonpath([real, r]) == r]
        if inside:
            why = f"is a dot-file or lies in a dot-folder of {inside[0]}"
        else:
            why = (
                f"is outside the folder tree of the robot's own package or folder and its packages "
                f"({', '.join(self.roots) or 'none'})"
            )
            if real != os.path.abspath(path):
                why += f" (it leads to {real})"
        if not self.own:
            why += (
                "; the xacro lies in a folder that cannot be a robot's own (a home folder, the temporary "
                "folder or above): move the robot into a folder of its own"
            )
        return why


# --------------------------------------------------------------------------- the mechanism
#: Audit events the child refuses whatever their arguments (with the prefixes below).
_REFUSED_EVENTS = {
    "import",
    "exec",
    "os.system",
    "os.kill",
    "os.killpg",
    "os.startfile",
    "os.remove",
    "os.rename",
    "os.rmdir",
    "os.mkdir",
    "os.symlink",
    "os.link",
    "os.truncate",
    "os.chmod",
    "os.chown",
    "os.chdir",
    "os.chflags",
    "os.lchflags",
    "os.utime",
    "os.putenv",
    "os.unsetenv",
    "os.setxattr",
    "os.removexattr",
    "os.getxattr",
    "os.listxattr",
    "os.add_dll_directory",
    "os.lockf",
    "builtins.input",
    "code.__new__",
    "function.__new__",
    "gc.get_referrers",
    "gc.get_referents",
    "gc.get_objects",
    "object.__setattr__",
    "object.__delattr__",
}
_REFUSED_PREFIXES = (
    "subprocess.",
    "os.exec",
    "os.spawn",
    "os.posix_spawn",
    "os.fork",
    "os.forkpty",
    "pty.",
    "socket.",
    "ctypes.",
    "_ctypes.",
    "mmap.",
    "marshal.",
    "pickle.",
    "shutil.",
    "tempfile.",
    "urllib.",
    "http.",
    "ftplib.",
    "smtplib.",
    "poplib.",
    "imaplib.",
    "nntplib.",
    "telnetlib.",
    "webbrowser.",
    "sqlite3.",
    "syslog.",
    "fcntl.",
    "resource.",
    "signal.",
    "winreg.",
    "msvcrt.",
    "_winapi.",
)
#: Audit events naming a path to read or list: allowed only inside the allowed roots.
_PATH_EVENTS = {"os.listdir", "os.scandir", "os.fwalk", "glob.glob", "glob.glob/2"}
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND
#: Most files, folders and patterns the child records as read (the audit list).
MAX_RECORDED = 1000

#: What the audit hook allowed (resolved paths) and refused (messages), in this process.
_OPENED: dict[str, None] = {}
_REFUSALS: list[str] = []


def _refuse(what: str) -> SandboxRefusal:
    message = f"the expansion tried to {what}, which the sandbox refuses"
    if len(_REFUSALS) < 10:
        _REFUSALS.append(message)
    return SandboxRefusal(message)


def _event_path(value: Any) -> str:
    return os.fsdecode(os.fspath(value))


def lock_down(allowed: Allowed) -> None:
    """Make this process unable to do more than read the allowed files (call it once the
    modules the expansion needs are imported; it cannot be undone).

    An audit hook (:func:`sys.addaudithook`) lets ``open`` (and ``os.listdir``,
    ``os.scandir``, ``os.fwalk``, ``glob.glob``) through only for reading a path that
    :meth:`Allowed.allows` (resolved: links are followed before the check), and the
    standard streams by number; it refuses writing, every new import, ``exec`` of code
    objects, processes (``subprocess``, ``os.system``/``exec*``/``spawn*``/``fork``),
    sockets, ``ctypes``, ``mmap``, ``pickle``/``marshal``, changes to files, folders and the
    environment, new audit hooks and resource limits.  Python itself needs nothing more to
    finish the expansion and write the answer (its modules are loaded; the answer goes to
    the already-open standard output).  ``RLIMIT_FSIZE`` 0 (with ``SIGXFSZ`` ignored: a
    write fails) and ``RLIMIT_NOFILE`` 16 back it up where ``resource`` exists.
    """
    try:
        import resource
        import signal
    except ImportError:  # pragma: no cover - not POSIX
        resource = None  # type: ignore[assignment]
    if resource is not None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (0, 0))
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (16, 16))
        except (ValueError, OSError):  # pragma: no cover - a hard limit below 16
            pass

    def record(path: str) -> None:
        if len(_OPENED) < MAX_RECORDED:
            _OPENED.setdefault(os.path.realpath(path), None)

    def check_read(path: str, what: str) -> None:
        if not allowed.allows(path):
            raise _refuse(f"{what} {path!r}, which {allowed.why_not(path)}")
        record(path)

    def hook(event: str, args: tuple[Any, ...]) -> None:
        if event == "open":
            path, mode, flags = args
            if isinstance(path, int):
                if path in (0, 1, 2):
                    return
                raise _refuse(f"open the file descriptor {path}")
            name = _event_path(path)
            if (mode is not None and any(c in mode for c in "wax+")) or (flags or 0) & _WRITE_FLAGS:
                raise _refuse(f"write the file {name!r}")
            check_read(name, "read")
        elif event in _PATH_EVENTS:
            name = _event_path(args[0]) if args and args[0] is not None else "."
            if event.startswith("glob"):
                name = os.path.dirname(re.split(r"[*?[]", name, maxsplit=1)[0]) or "."
            if isinstance(args[0], int):  # scandir/listdir of a file descriptor
                raise _refuse(f"list the folder of file descriptor {args[0]}")
            check_read(name, "list")
        elif event == "sys.addaudithook":  # only a RuntimeError keeps the new hook out
            _refuse("add an audit hook")
            no_hook = "the sandbox refuses new audit hooks"
            raise RuntimeError(no_hook)  # habits: allow (only a RuntimeError keeps a hook out)
        elif event in _REFUSED_EVENTS or event.startswith(_REFUSED_PREFIXES):
            detail = f" {args[0]!r}" if event == "import" and args else ""
            raise _refuse(f"{'import' if event == 'import' else 'use ' + event}{detail}")

    sys.addaudithook(hook)


# --------------------------------------------------------------------------- xacro
def describe_yaml_error(exc: BaseException) -> str:
    """What a YAML error says, without quoting the file: its problem and context with every
    quoted part elided, and the line and column (a YAML error's own text quotes the line)."""
    quoted = re.compile(r"'[^']*'|\"[^\"]*\"")
    parts = [getattr(exc, "context", None), getattr(exc, "problem", None)]
    text = "; ".join(quoted.sub("'...'", p) for p in parts if isinstance(p, str) and p)
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"{text or type(exc).__name__}{at}"


def _install_restrictions(allowed: Allowed, substitutions: dict[str, Any] | None = None) -> None:
    """Patch the imported xacro module (in the child process only) to the restricted rules;
    ``substitutions``: the ``packages``, ``stubs`` and ``env`` of :func:`resolve_substitution`."""
    import xacro

    subst = dict(substitutions or {})
    packages = {str(k): str(v) for k, v in dict(subst.get("packages") or {}).items()}
    stubs = tuple(str(n) for n in subst.get("stubs") or ())
    env_given = {str(k): str(v) for k, v in dict(subst.get("env") or {}).items()}

    evaluator_allowed = _default_allowed()

    def restricted_safe_eval(expr: str, globals: Any, locals: Any = None) -> Any:  # noqa: A002 - xacro's signature
        return restricted_eval(expr, globals, evaluator_allowed, (xacro.NameSpace,))

    def check_file(filename: str, what: str) -> None:
        if not allowed.allows(filename):
            raise RestrictedError(
                f"{what} {filename!r} {allowed.why_not(filename)}; an untrusted xacro may only read files of the robot"
            )

    unit_constructors = {}
    for unit in xacro.ConstructUnits:

        def construct(loader: Any, node: Any, factor: float = unit.value.conversion_constant) -> float:
            value = loader.construct_scalar(node)
            return float(restricted_eval(value, {}, evaluator_allowed)) * factor

        unit_constructors[unit.value.tag] = construct

    def load_yaml(filename: str) -> Any:
        filename = xacro.abs_filename_spec(str(filename))
        check_file(filename, "xacro.load_yaml of")
        try:
            with open(filename, "rb") as f:
                raw = f.read(MAX_YAML_BYTES + 1)
        except OSError as exc:
            raise xacro.XacroException(f"xacro.load_yaml of {filename!r}: {exc.strerror or 'cannot read it'}") from None
        if len(raw) > MAX_YAML_BYTES:
            raise RestrictedError(f"xacro.load_yaml of {filename!r}: the file is larger than {MAX_YAML_BYTES} bytes")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise xacro.XacroException(
                f"xacro.load_yaml of {filename!r}: not UTF-8 text (at byte {exc.start})"
            ) from None
        xacro.filestack.append(filename)
        try:
            data = safe_load_yaml(text, extra_constructors=unit_constructors)
        except Exception as exc:  # yaml.YAMLError, or a unit tag's expression failing
            if isinstance(exc, RestrictedError):
                raise
            raise xacro.XacroException(
                f"xacro.load_yaml of {filename!r}: not valid YAML ({describe_yaml_error(exc)}); the "
                f"message does not quote the file"
            ) from None
        finally:
            xacro.filestack.pop()
            xacro.all_includes.append(filename)
        return xacro.YamlListWrapper.wrap(data)

    original_includes = xacro.get_include_files

    def get_include_files(filename_spec: str, symbols: Any) -> Iterator[str]:
        spec = xacro.abs_filename_spec(xacro.eval_text(filename_spec, symbols))
        if under_stub(spec):
            return  # a stub package's file: the optional accessory is left out
        folder = os.path.dirname(spec) if re.search("[*[?]+", spec) else spec
        check_file(folder, "xacro:include of")
        for filename in original_includes(filename_spec, symbols):
            check_file(filename, "xacro:include of")
            yield filename

    def undefined_arg(name: str) -> xacro.XacroException:
        return xacro.XacroException(
            f"xacro argument {name!r} is not defined; pass it with render_xacro(path, mappings={{{name!r}: "
            f"'...'}}) or give it a default in the file: <xacro:arg name={str(name)!r} default='...'/>"
        )

    def xacro_arg(name: str) -> Any:
        try:
            return xacro.substitution_args_context["arg"][name]
        except (KeyError, TypeError):
            raise undefined_arg(name) from None

    def eval_extension(s: str) -> Any:
        inner = s[2:-1].strip()
        words = inner.split()
        command = words[0] if words else ""
        if command == "arg" and len(words) == 2:
            return xacro_arg(words[1])
        if command == "dirname" and len(words) == 1:
            return os.path.dirname(os.path.abspath(xacro.filestack[-1]))
        value = resolve_substitution(
            inner,
            packages=packages,
            stubs=stubs,
            env=env_given,
            current_file=xacro.filestack[-1] if xacro.filestack else "",
        )
        if value is not None:
            return value
        what = {
            "env": "reads the environment",
            "optenv": "reads the environment",
            "eval": "runs Python",
            "find": "needs ROS",
            "cwd": "reads the working directory",
            "anon": "is not supported",
        }.get(command, "is not supported")
        raise RestrictedError(
            f"$({inner}) {what}; an untrusted xacro may only use $(arg NAME), $(dirname), $(find PKG) "
            f"(the robot's packages) and $(env NAME)/$(optenv NAME) (what --xacro-env gives)"
        )

    xacro.safe_eval = restricted_safe_eval
    xacro.load_yaml = load_yaml
    xacro.get_include_files = get_include_files
    xacro.eval_extension = eval_extension
    xacro._global_symbols = xacro.create_global_symbols()  # picks up the restricted load_yaml
    xacro._global_symbols["xacro"]["arg"] = xacro_arg
    evaluator_allowed[id(xacro.YamlDictWrapper)] = xacro.YamlDictWrapper
    for value in (
        list(xacro._global_symbols.values())
        + list(xacro._global_symbols["xacro"].values())
        + list(xacro._global_symbols["math"].values())
    ):
        if callable(value) and not isinstance(value, type) and id(value) not in evaluator_allowed:
            name = getattr(value, "__name__", "")
            if name not in _EXPENSIVE_MATH:
                evaluator_allowed[id(value)] = value
    # the deprecated global range/sorted wrappers: cap range as well
    for key in ("range",):
        wrapper = xacro._global_symbols.get(key)
        if wrapper is not None:
            evaluator_allowed[id(wrapper)] = _capped_range
        evaluator_allowed[id(xacro._global_symbols["python"]["range"])] = _capped_range


def _preload() -> None:
    """Import what an expansion imports lazily, before :func:`lock_down` refuses imports."""
    import xml.dom.expatbuilder  # noqa: F401 - minidom.parse imports it on first use
    import xml.dom.minidom

    xml.dom.minidom.parseString("<r a='1'><!-- c --><b/>t</r>").toprettyxml(indent="  ")


def render_restricted(
    path: str,
    mappings: dict[str, str] | None = None,
    allowed: Allowed | None = None,
    substitutions: dict[str, Any] | None = None,
) -> str:
    """Expand the xacro ``path`` under the restricted rules, in this process (reading only what
    ``allowed`` allows; default: the xacro's own folder tree).

    Call it only in a child process: it patches the ``xacro`` module for good.
    """
    import xacro

    if allowed is None:
        allowed = Allowed([os.path.dirname(os.path.abspath(path))], [path])
    _install_restrictions(allowed, substitutions)
    doc = xacro.process_file(path, mappings=dict(mappings or {}))
    text = doc.toprettyxml(indent="  ")
    if len(text) > MAX_URDF_CHARS:
        raise RestrictedError(f"the expanded URDF has {len(text)} characters, more than the {MAX_URDF_CHARS} allowed")
    return text


def _cause(exc: BaseException) -> BaseException | None:
    """The RestrictedError or MemoryError that xacro wrapped into its own exception, if any."""
    seen = set()
    todo: list[BaseException | None] = [exc]
    while todo:
        e = todo.pop()
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        if isinstance(e, (RestrictedError, SubstitutionError, MemoryError)):
            return e
        todo.extend([getattr(e, "exc", None), e.__cause__, e.__context__])
    return None


class _Sink(io.TextIOBase):
    """A text stream that passes the first ``limit`` characters on and drops (counts) the rest:
    the child's ``sys.stdout``/``sys.stderr`` (what the file prints never reaches the answer,
    and ``xacro.message`` in a loop cannot flood the parent)."""

    def __init__(self, target: Any, limit: int) -> None:
        super().__init__()
        self.target, self.left, self.dropped = target, limit, 0

    def write(self, s: str) -> int:
        keep = s[: max(self.left, 0)]
        if keep:
            self.target.write(keep)
            self.left -= len(keep)
        self.dropped += len(s) - len(keep)
        return len(s)

    def flush(self) -> None:
        self.target.flush()

    def isatty(self) -> bool:
        return False


def _short(message: str) -> str:
    return message if len(message) <= MAX_MESSAGE else message[:MAX_MESSAGE] + " [...]"


def _child_main() -> int:  # pragma: no cover - runs in the child process
    request = json.loads(sys.stdin.read())
    max_mb, max_s = int(request["max_mb"]), int(request["max_seconds"])
    try:
        import resource
    except ImportError:  # not POSIX: only the parent's wall-clock timeout bounds the expansion
        resource = None  # type: ignore[assignment]
    if resource is not None:
        resource.setrlimit(resource.RLIMIT_AS, (max_mb * 2**20, max_mb * 2**20))
        resource.setrlimit(resource.RLIMIT_CPU, (max_s, max_s + 1))
    out = sys.stdout.buffer
    sys.stdout = sys.stderr = _Sink(sys.stderr, MAX_STDERR_CHARS)  # prints stay off the answer
    allowed = Allowed(request["roots"], request["files"], bool(request.get("own", True)))
    answer: dict[str, Any]
    urdf = b""
    try:
        import xacro  # noqa: F401 - imported before the lock-down

        _preload()
        lock_down(allowed)
        text = render_restricted(request["path"], request.get("mappings"), allowed, request.get("substitutions"))
        urdf = text.encode("utf-8")
        if len(urdf) > MAX_URDF_CHARS:
            urdf = b""
            raise RestrictedError(f"the expanded URDF has more than {MAX_URDF_CHARS} bytes of UTF-8")
        answer = {"ok": True, "urdf_bytes": len(urdf)}
    except MemoryError:
        answer = {"ok": False, "kind": "memory", "message": ""}
    except RestrictedError as exc:
        answer = {"ok": False, "kind": "refused", "message": str(exc)}
    except SubstitutionError as exc:
        answer = {"ok": False, "kind": "substitution", "message": str(exc)}
    except RecursionError:
        answer = {
            "ok": False,
            "kind": "error",
            "type": "RecursionError",
            "message": "the expansion nests too deeply (a macro that calls itself?)",
        }
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises
        inner = _cause(exc)
        if isinstance(inner, RestrictedError):
            answer = {"ok": False, "kind": "refused", "message": str(inner)}
        elif isinstance(inner, SubstitutionError):
            answer = {"ok": False, "kind": "substitution", "message": str(inner)}
        elif isinstance(inner, MemoryError):
            answer = {"ok": False, "kind": "memory", "message": ""}
        else:
            answer = {"ok": False, "kind": "error", "type": type(exc).__name__, "message": str(exc)}
    if _REFUSALS:  # refused by the audit hook, even where the expansion caught the error
        answer = {"ok": False, "kind": "refused", "message": _REFUSALS[0]}
        urdf = b""
    answer["message"] = _short(answer.get("message", ""))
    answer["opened"] = list(_OPENED)
    answer["opened_complete"] = len(_OPENED) < MAX_RECORDED
    out.write(json.dumps(answer).encode("utf-8") + b"\n" + urdf)
    out.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_child_main())
