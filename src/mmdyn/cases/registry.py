"""The one registry of cases: :func:`get`, :func:`names`, :func:`resolve`, :data:`GROUPS`.

``reproduce``, ``sweep``, ``tune``, ``mpc`` and the CLI all read it; a new case is one
:class:`~mmdyn.cases.Case` subclass instance passed to :func:`register`.  Each case has a
:attr:`~mmdyn.cases.Case.kind`: ``"reproduce"`` (the default of :func:`names`, :func:`titles`,
:func:`groups`, :func:`resolve`: what ``reproduce``, ``sweep`` and ``tune`` see) or ``"mpc"``
(``mmdyn mpc``'s cases, :mod:`mmdyn.cases.mpc`: ``names(kind="mpc")``).  Light to import
(no numpy): ``mmdyn reproduce --help`` and ``mmdyn mpc --help`` list the cases from here.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .base import Case, DiffCase, OmniCase, RobustnessCase
from .mpc import DiffMPC, OmniMPC

__all__ = ["get", "names", "register", "resolve", "groups", "titles"]

_CASES: dict[str, Case] = {}


def register(case: Case) -> Case:
    """Add ``case`` to the registry (its name must be new); returns it."""
    from ..exceptions import MmdynError

    if case.name in _CASES:
        raise MmdynError(f"a case named {case.name!r} is already registered; give the new case another name")
    _CASES[case.name] = case
    return case


def _builtin() -> None:
    omni = register(OmniCase())
    diffs = [register(DiffCase(t)) for t in DiffCase.TRAJECTORIES]
    register(RobustnessCase(omni, "omni: ±10 % model error, 3 N·m saturation, measurement noise", t_final=60.0))
    register(RobustnessCase(diffs[1], "diff (lemniscate): ±10 % model error, saturation, measurement noise"))
    register(OmniMPC("mpc-omni", "omni paper task, |u| ≤ 3 N·m: MPC vs computed torque (tuned, Table I)", omni))
    register(DiffMPC("mpc-diff-circle", "diff paper circle: MPC vs the paper's law (Table 2)", diffs[0]))
    register(DiffMPC("mpc-diff-lemniscate", "diff paper lemniscate: MPC vs the paper's law (Table 3)", diffs[1]))


def names(*, paper: bool | None = None, kind: str | None = "reproduce") -> list[str]:
    """The names of the cases of ``kind`` in order (default: ``mmdyn reproduce``'s; ``"mpc"``:
    ``mmdyn mpc``'s; None: every kind); ``paper=True``: only the papers' runs (what ``sweep``,
    ``tune`` accept), ``paper=False``: only the others."""
    return [n for n, c in _CASES.items() if (paper is None or c.paper == paper) and (kind is None or c.kind == kind)]


def get(name: str) -> Case:
    """The case ``name``; :class:`~mmdyn.exceptions.UnknownCaseError` (listing the names) if there is none."""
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


_builtin()
