"""The one registry of cases: :func:`get`, :func:`names`, :func:`resolve`, :func:`groups`.

``reproduce``, ``sweep``, ``tune``, ``mpc`` and the CLI all read it; a new case is one
:class:`~mmdyn.cases.Case` subclass instance passed to :func:`register`.

The registry names no paper: on first use it loads its :data:`PROVIDERS`, modules named by
a string (imported with :func:`importlib.import_module`, so no import ties the core to
them), each with a function ``cases()`` that returns its cases in order — today
``mmdyn.papers``, whose :func:`mmdyn.papers.cases` gives the two papers' cases, their
robustness studies and their MPC cases.  Each case has a
:attr:`~mmdyn.cases.Case.kind`: ``"reproduce"`` (the default of :func:`names`, :func:`titles`,
:func:`groups`, :func:`resolve`: what ``reproduce``, ``sweep`` and ``tune`` see) or ``"mpc"``
(``mmdyn mpc``'s cases, :mod:`mmdyn.cases.mpc`: ``names(kind="mpc")``).  Light to import
(no numpy): ``mmdyn reproduce --help`` and ``mmdyn mpc --help`` list the cases from here.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from .base import Case
    from .scenarios import Scenario

__all__ = ["get", "names", "register", "resolve", "groups", "titles", "scenario", "PROVIDERS"]

#: Modules (by name) whose ``cases()`` the registry registers on first use, in order.
PROVIDERS: tuple[str, ...] = ("mmdyn.papers",)

_CASES: dict[str, Case] = {}
_loaded: list[bool] = []


def register(case: Case) -> Case:
    """Add ``case`` to the registry (its name must be new); returns it."""
    from ..exceptions import MmdynError

    _load()
    if case.name in _CASES:
        raise MmdynError(f"a case named {case.name!r} is already registered; give the new case another name")
    _CASES[case.name] = case
    return case


def _load() -> None:
    """Register every provider's cases, once (a provider's cases may call :func:`register`)."""
    if _loaded:
        return
    _loaded.append(True)
    for module in PROVIDERS:
        for case in importlib.import_module(module).cases():
            register(case)


def names(*, paper: bool | None = None, kind: str | None = "reproduce") -> list[str]:
    """The names of the cases of ``kind`` in order (default: ``mmdyn reproduce``'s; ``"mpc"``:
    ``mmdyn mpc``'s; None: every kind); ``paper=True``: only the papers' runs (what ``sweep``,
    ``tune`` accept), ``paper=False``: only the others."""
    _load()
    return [n for n, c in _CASES.items() if (paper is None or c.paper == paper) and (kind is None or c.kind == kind)]


def get(name: str) -> Case:
    """The case ``name``; :class:`~mmdyn.exceptions.UnknownCaseError` (listing the names) if there is none."""
    _load()
    try:
        return _CASES[name]
    except (KeyError, TypeError):
        from ..exceptions import UnknownCaseError

        raise UnknownCaseError(str(name), names(kind=None)) from None


def titles(*, kind: str | None = "reproduce") -> dict[str, str]:
    """case name → one-line title, in order, of the cases of ``kind`` (as :func:`names`)."""
    return {n: _CASES[n].title for n in names(kind=kind)}


def groups(*, kind: str | None = "reproduce") -> dict[str, tuple[str, ...]]:
    """Names that stand for several cases of ``kind`` (as :func:`names`): ``all`` and each
    case's :attr:`~Case.groups`."""
    members = names(kind=kind)
    out: dict[str, tuple[str, ...]] = {"all": tuple(members)}
    for n in members:
        for g in _CASES[n].groups:
            out[g] = (*out.get(g, ()), n)
    return out


def resolve(requested: Sequence[str] | None, *, within: Iterable[str] | None = None) -> list[str]:
    """Case names (groups expanded, order kept, duplicates dropped; default: all of
    ``within``, or :func:`names`' — ``mmdyn reproduce``'s); an unknown name → UnknownCaseError
    listing cases and groups."""
    from ..exceptions import UnknownCaseError

    known = list(within) if within is not None else names()
    if not requested:
        return known
    grp = groups()
    out: list[str] = []
    for n in requested:
        if n in grp:
            out += [c for c in grp[n] if c not in out]
        elif n in known:
            if n not in out:
                out.append(n)
        else:
            raise UnknownCaseError(n, [*known, *grp])
    return out


def scenario(
    name: str, robot: MobileManipulator | None = None, *, quick: bool = False, dt: float | None = None
) -> Scenario:
    """The scenario of case ``name`` (:func:`mmdyn.cases.get`; unknown → UnknownCaseError),
    with step ``dt`` (s; default the scenario's)."""
    return get(name).scenario(robot, quick=quick, dt=dt)
