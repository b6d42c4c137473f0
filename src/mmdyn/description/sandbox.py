"""Untrusted input as data: a private YAML loader and a restricted xacro renderer.

Two things here treat a file from outside mmdyn as *data*, not as a program:

* :func:`safe_load_yaml` parses YAML with a loader whose constructor table is its own
  (the standard tags a parameter file needs: null, bool, int, float, str, seq, map, set,
  omap, pairs, timestamp).  Other code registering constructors on ``yaml.SafeLoader`` —
  xacro 2.x adds evaluating ``!degrees``/``!radians``/... tags there for the whole process
  — does not reach it.  Aliases that would expand to more than :data:`MAX_YAML_NODES`
  nodes ("billion laughs") are refused.
* :func:`render_restricted` runs xacro with a whitelisting evaluator instead of Python's
  ``eval``: literals, arithmetic, comparisons, boolean operators, conditional expressions,
  subscripts, calls of math functions and xacro's own helpers and a few harmless builtins
  (``len``, ``min``, ``dict`` ...), attribute access only on namespaces and dictionaries
  (never a name starting with ``_``, never ``python``); ``**``, ``<<`` and big-integer
  products are capped at :data:`MAX_INT_BITS` bits and string/list repetition at
  :data:`MAX_SEQ` items.  ``$(arg ...)`` and ``$(dirname)`` are the only substitution
  args (no ``$(env)``, ``$(optenv)``, ``$(eval)``, ``$(find)``, ``$(cwd)``);
  ``xacro:include`` and ``xacro.load_yaml`` may only read files inside the folder tree of
  the top-level file (symbolic links resolved).

This module imports nothing from mmdyn (but its base error class, when imported as part of
it): :mod:`mmdyn.description.urdf` runs it as a script in a child process (``python -I
sandbox.py``) under ``RLIMIT_AS``/``RLIMIT_CPU`` and a wall-clock timeout, so that an
expansion that is slow or large within the caps (a macro that calls itself twice per level
...) ends with an error instead of a hang.  The child reads one JSON request on stdin and
writes one JSON answer on stdout.
"""

from __future__ import annotations

import ast
import json
import math
import operator
import os
import re
import sys
from collections.abc import Callable, Iterator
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
    "RestrictedError",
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
#: Largest URDF text (characters) an untrusted xacro may expand to.
MAX_URDF_CHARS = 64_000_000


try:  # imported as mmdyn.description.sandbox: an mmdyn error; run as the child's script: no package
    from ..exceptions import MmdynError as _ErrorBase
except ImportError:
    _ErrorBase = Exception  # type: ignore[assignment,misc]


class RestrictedError(_ErrorBase):
    """An untrusted file asked for something the restricted reader does not allow (an
    :class:`~mmdyn.exceptions.MmdynError` when this module is imported from mmdyn)."""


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
#: Methods of plain values an untrusted expression may call.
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
_FORMAT_WIDTH = re.compile(r"%[-+ #0]*(\*|\d{4,})|%[-+ #0]*\d*\.(\*|\d{4,})")


def _capped_range(*args: int) -> range:
    r = range(*args)
    if len(r) > MAX_SEQ:
        raise RestrictedError(f"range{args} has {len(r)} items, more than the {MAX_SEQ} allowed")
    return r


class _Evaluator:
    """Evaluate a parsed expression by walking its AST (no ``eval``, no code objects)."""

    def __init__(self, symbols: Any, allowed: dict[int, Any], namespaces: tuple[type, ...]) -> None:
        self.symbols = symbols
        self.allowed = allowed  # id(callable) -> the callable to call instead
        self.namespaces = namespaces

    def run(self, text: str) -> Any:
        try:
            tree = ast.parse(text.strip(), mode="eval")
        except SyntaxError as exc:
            msg = f"invalid expression {text.strip()!r}: {exc.msg}"
            raise SyntaxError(msg) from None  # habits: allow (eval's contract)
        return self.eval(tree.body)

    def eval(self, node: ast.AST) -> Any:
        method = getattr(self, "_" + type(node).__name__, None)
        if method is None:
            raise RestrictedError(
                f"{type(node).__name__} expressions ({ast.unparse(node)!r}) are not allowed in an untrusted xacro"
            )
        return method(node)

    # literals and containers
    def _Constant(self, node: ast.Constant) -> Any:
        if isinstance(node.value, complex):
            raise RestrictedError("complex numbers are not allowed in an untrusted xacro")
        return node.value

    def _List(self, node: ast.List) -> Any:
        return [self.eval(e) for e in node.elts]

    def _Tuple(self, node: ast.Tuple) -> Any:
        return tuple(self.eval(e) for e in node.elts)

    def _Dict(self, node: ast.Dict) -> Any:
        if any(k is None for k in node.keys):
            raise RestrictedError("'**' in a dict display is not allowed in an untrusted xacro")
        return {self.eval(k): self.eval(v) for k, v in zip(node.keys, node.values)}  # type: ignore[arg-type]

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
        obj = self.eval(node.value)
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
        if isinstance(obj, self.namespaces) or not isinstance(obj, (str, list, tuple, dict, range)):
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
        return _BINOPS[op](a, b)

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
        args = [self.eval(a) for a in node.args]
        kwargs = {k.arg: self.eval(k.value) for k in node.keywords}
        if isinstance(node.func, ast.Attribute):
            obj = self.eval(node.func.value)
            attr = node.func.attr
            self._check_name(attr)
            if not isinstance(obj, self.namespaces) and not (isinstance(obj, dict) and attr in obj):
                kind = next((t for t in _METHODS if isinstance(obj, t)), None)
                if kind is None or attr not in _METHODS[kind]:
                    raise RestrictedError(
                        f"calling '.{attr}()' of a {type(obj).__name__} is not allowed in an untrusted xacro"
                    )
                _check_method(obj, attr, args)
                return getattr(obj, attr)(*args, **kwargs)  # type: ignore[arg-type]
        func = self.eval(node.func)
        target = self.allowed.get(id(func))
        if target is None:
            raise RestrictedError(
                f"calling {ast.unparse(node.func)!r} is not allowed in an untrusted xacro (allowed: math "
                f"functions, xacro.load_yaml/arg/dotify/tokenize/fatal/message/warning/error and "
                f"{', '.join(f.__name__ for f in _SAFE_BUILTINS)})"
            )
        result = target(*args, **kwargs)  # type: ignore[arg-type]
        if isinstance(result, (str, list, tuple, dict)) and len(result) > MAX_SEQ:
            raise RestrictedError(f"a value of {len(result)} items is more than the {MAX_SEQ} allowed")
        return result


def _bits(x: Any) -> int:
    return abs(x).bit_length() if isinstance(x, int) and not isinstance(x, bool) else 0


def _check_size(op: type, a: Any, b: Any) -> None:
    """Refuse, before computing it, a result beyond the caps (``9**9**9``, ``'x'*10**8``)."""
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
            if isinstance(seq, (str, list, tuple)) and isinstance(n, int) and len(seq) * max(n, 0) > MAX_SEQ:
                raise RestrictedError(
                    f"repeating a {type(seq).__name__} of length {len(seq)} {n} times is more than the "
                    f"{MAX_SEQ} items an untrusted xacro may make"
                )
    elif op is ast.Add and isinstance(a, (str, list, tuple)) and isinstance(b, type(a)):
        if len(a) + len(b) > MAX_SEQ:
            raise RestrictedError(f"a value of {len(a) + len(b)} items is more than the {MAX_SEQ} allowed")
    elif op is ast.Mod and isinstance(a, str) and _FORMAT_WIDTH.search(a):
        raise RestrictedError(f"the format {a!r} has a '*' or 4-digit width/precision; not allowed")


def _check_method(obj: Any, attr: str, args: list) -> None:
    if attr == "replace" and len(args) >= 2 and isinstance(args[0], str) and isinstance(args[1], str):
        grow = obj.count(args[0]) * (len(args[1]) - len(args[0])) if args[0] else len(obj) * len(args[1])
        if len(obj) + grow > MAX_SEQ:
            raise RestrictedError(f"str.replace would make {len(obj) + grow} characters; not allowed")
    if attr == "join" and args:
        items = list(args[0]) if not isinstance(args[0], (str, list, tuple)) else args[0]
        if sum(len(x) if isinstance(x, str) else 0 for x in items) + len(obj) * len(items) > MAX_SEQ:
            raise RestrictedError(f"str.join would make more than {MAX_SEQ} characters; not allowed")


def restricted_eval(
    text: str, symbols: Any, allowed: dict[int, Any] | None = None, namespaces: tuple[type, ...] = ()
) -> Any:
    """Evaluate the xacro expression ``text`` with the whitelisting evaluator.

    ``symbols`` maps names to values (a dict or xacro's symbol ``Table``); ``allowed``
    maps ``id(callable)`` to the callable to run for it (default: :data:`_SAFE_BUILTINS`
    and the math functions); ``namespaces`` are the types whose attributes are lookups.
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
    for name, f in vars(math).items():
        if callable(f) and not name.startswith("_") and name not in _EXPENSIVE_MATH:
            allowed[id(f)] = f
    return allowed


# --------------------------------------------------------------------------- xacro
def _inside(path: str, root: str) -> bool:
    real = os.path.realpath(path)
    return os.path.commonpath([real, root]) == root


def _install_restrictions(root: str) -> None:
    """Patch the imported xacro module (in the child process only) to the restricted rules."""
    import xacro

    root = os.path.realpath(root)
    allowed = _default_allowed()

    def restricted_safe_eval(expr: str, globals: Any, locals: Any = None) -> Any:  # noqa: A002 - xacro's signature
        return restricted_eval(expr, globals, allowed, (xacro.NameSpace,))

    def check_file(filename: str, what: str) -> None:
        if not _inside(filename, root):
            raise RestrictedError(
                f"{what} {filename!r} is outside the folder tree of the xacro file ({root}); an "
                f"untrusted xacro may only read files under its own folder"
            )

    unit_constructors = {}
    for unit in xacro.ConstructUnits:

        def construct(loader: Any, node: Any, factor: float = unit.value.conversion_constant) -> float:
            value = loader.construct_scalar(node)
            return float(restricted_eval(value, {}, allowed)) * factor

        unit_constructors[unit.value.tag] = construct

    def load_yaml(filename: str) -> Any:
        filename = xacro.abs_filename_spec(str(filename))
        check_file(filename, "xacro.load_yaml of")
        with open(filename, encoding="utf-8") as f:
            text = f.read()
        xacro.filestack.append(filename)
        try:
            return xacro.YamlListWrapper.wrap(safe_load_yaml(text, extra_constructors=unit_constructors))
        finally:
            xacro.filestack.pop()
            xacro.all_includes.append(filename)

    original_includes = xacro.get_include_files

    def get_include_files(filename_spec: str, symbols: Any) -> Iterator[str]:
        spec = xacro.abs_filename_spec(xacro.eval_text(filename_spec, symbols))
        folder = os.path.dirname(spec) if re.search("[*[?]+", spec) else spec
        check_file(folder, "xacro:include of")
        for filename in original_includes(filename_spec, symbols):
            check_file(filename, "xacro:include of")
            yield filename

    def eval_extension(s: str) -> Any:
        inner = s[2:-1].strip()
        words = inner.split()
        command = words[0] if words else ""
        if command == "arg" and len(words) == 2:
            try:
                return xacro.substitution_args_context["arg"][words[1]]
            except KeyError:
                raise xacro.XacroException("Undefined substitution argument", exc=KeyError(words[1])) from None
        if command == "dirname" and len(words) == 1:
            return os.path.dirname(os.path.abspath(xacro.filestack[-1]))
        what = {
            "env": "reads the environment",
            "optenv": "reads the environment",
            "eval": "runs Python",
            "find": "needs ROS",
            "cwd": "reads the working directory",
            "anon": "is not supported",
        }.get(command, "is not supported")
        raise RestrictedError(f"$({inner}) {what}; an untrusted xacro may only use $(arg NAME) and $(dirname)")

    xacro.safe_eval = restricted_safe_eval
    xacro.load_yaml = load_yaml
    xacro.get_include_files = get_include_files
    xacro.eval_extension = eval_extension
    xacro._global_symbols = xacro.create_global_symbols()  # picks up the restricted load_yaml
    allowed[id(xacro.YamlDictWrapper)] = xacro.YamlDictWrapper
    for value in (
        list(xacro._global_symbols.values())
        + list(xacro._global_symbols["xacro"].values())
        + list(xacro._global_symbols["math"].values())
    ):
        if callable(value) and not isinstance(value, type) and id(value) not in allowed:
            name = getattr(value, "__name__", "")
            if name not in _EXPENSIVE_MATH:
                allowed[id(value)] = value
    # the deprecated global range/sorted wrappers: cap range as well
    for key in ("range",):
        wrapper = xacro._global_symbols.get(key)
        if wrapper is not None:
            allowed[id(wrapper)] = _capped_range
        allowed[id(xacro._global_symbols["python"]["range"])] = _capped_range


def render_restricted(path: str, mappings: dict[str, str] | None = None) -> str:
    """Expand the xacro ``path`` under the restricted rules, in this process.

    Call it only in a child process: it patches the ``xacro`` module for good.
    """
    import xacro

    _install_restrictions(os.path.dirname(os.path.abspath(path)))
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
        if isinstance(e, (RestrictedError, MemoryError)):
            return e
        todo.extend([getattr(e, "exc", None), e.__cause__, e.__context__])
    return None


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
    answer: dict[str, Any]
    real_stdout, sys.stdout = sys.stdout, sys.stderr  # whatever the file prints stays off the answer
    try:
        answer = {"ok": True, "urdf": render_restricted(request["path"], request.get("mappings"))}
    except MemoryError:
        answer = {"ok": False, "kind": "memory", "message": ""}
    except RestrictedError as exc:
        answer = {"ok": False, "kind": "refused", "message": str(exc)}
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
        elif isinstance(inner, MemoryError):
            answer = {"ok": False, "kind": "memory", "message": ""}
        else:
            answer = {"ok": False, "kind": "error", "type": type(exc).__name__, "message": str(exc)}
    sys.stdout = real_stdout
    sys.stdout.write(json.dumps(answer))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(_child_main())
