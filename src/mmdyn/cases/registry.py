"""The one registry of cases: :func:`get`, :func:`names`, :func:`resolve`, :data:`GROUPS`.

``reproduce``, ``sweep``, ``tune``, ``mpc`` and the CLI all read it; a new case is one
:class:`~mmdyn.cases.Case` subclass instance passed to :func:`register`.  Light to import
(no numpy): ``mmdyn reproduce --help`` lists the cases from here.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .base import Case, DiffCase, OmniCase, RobustnessCase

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


def names(*, paper: bool | None = None) -> list[str]:
    """Every case's name in order; ``paper=True``: only the papers' runs (what ``sweep``,
    ``tune`` accept), ``paper=False``: only the others."""
    return [n for n, c in _CASES.items() if paper is None or c.paper == paper]


def get(name: str) -> Case:
    """The case ``name``; :class:`~mmdyn.exceptions.UnknownCaseError` (listing the names) if there is none."""
    try:
        return _CASES[name]
    except (KeyError, TypeError):
        from ..exceptions import UnknownCaseError

        raise UnknownCaseError(str(name), names()) from None


def titles() -> dict[str, str]:
    """case name → one-line title, in order."""
    return {n: c.title for n, c in _CASES.items()}


def groups() -> dict[str, tuple[str, ...]]:
    """Names that stand for several cases: ``all`` and each case's :attr:`~Case.groups`."""
    out: dict[str, tuple[str, ...]] = {"all": tuple(_CASES)}
    for n, c in _CASES.items():
        for g in c.groups:
            out[g] = (*out.get(g, ()), n)
    return out


def resolve(requested: Sequence[str] | None, *, within: Iterable[str] | None = None) -> list[str]:
    """Case names (groups expanded, order kept, duplicates dropped; default: all of
    ``within``, or every case); an unknown name → UnknownCaseError listing cases and groups."""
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
