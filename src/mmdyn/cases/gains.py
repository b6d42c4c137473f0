r"""The controller gains a case can vary (a sweep, a tuning), asked by case name: names,
units, the papers' values.  Each case defines its own gain space
(:meth:`mmdyn.cases.Case.parameters`, :class:`~mmdyn.cases.base.GainParameter`s; the
papers': :func:`mmdyn.papers.omni.omni_parameters`, :func:`mmdyn.papers.diff.diff_parameters`):

**omni** (law (33), Table I: k_p = 1.5791 1/s², k_d = 2.5133 1/s for every coordinate of
ξ = [x, y, θ, q1, q2, q3]):

* ``kp``, ``kd`` — one value for all six coordinates (Table I's form);
* ``kp_base``, ``kd_base`` (x, y, θ) and ``kp_arm``, ``kd_arm`` (q1, q2, q3) — per group;
* ``kp_x``, ``kp_y``, ``kp_theta``, ``kp_q1``, ``kp_q2``, ``kp_q3`` (and ``kd_…``) — per
  coordinate.

**diff-circle, diff-lemniscate, diff-lissajous** (law (14)-(18), Tables 2-4):

* ``kp1`` … ``kp4`` — K_p = diag(k_p1..k_p4) on e_η (1/s); ``kp`` sets all four;
* ``k1`` (e_rx, 1/s²), ``k2`` (v_d·e_ry, 1/(m²·s)), ``k3`` (e_θ, 1/s²), ``k4``, ``k5``
  (e_φ1, e_φ2, 1/s²).

A point gives values to some names; every other gain keeps the paper's value.  Names are
applied from general to specific (``kp`` then ``kp_base`` then ``kp_x``), so
``{"kp": 2, "kp_q3": 5}`` means 2 everywhere except q3.  Every gain must be finite and
> 0 (:class:`~mmdyn.exceptions.GainError` names the parameter).

The functions here take a case name and ask the case (:func:`mmdyn.cases.get`); the gain
space itself is :meth:`mmdyn.cases.Case.parameters`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from .base import Case, GainParameter
from .registry import get, names

__all__ = [
    "CASES",
    "GainParameter",
    "check_case",
    "robot_name",
    "parameters",
    "check_names",
    "gains_for",
    "gain_values",
    "gain_columns",
    "paper_values",
]

#: Cases a sweep or a tuning runs (the papers' runs: :func:`mmdyn.cases.names` with ``paper=True``).
CASES = tuple(names(paper=True))


def check_case(case: str) -> str:
    """``case`` if it is one of :data:`CASES`, else :class:`~mmdyn.exceptions.UnknownCaseError`."""
    from ..exceptions import UnknownCaseError

    if case not in CASES:
        raise UnknownCaseError(case, CASES)
    return case


def _case(case: str) -> Case:
    return get(check_case(case))


def robot_name(case: str) -> str:
    """The built-in robot ``case`` runs on (``"omni"`` or ``"diff"``)."""
    return _case(case).robot_name


def parameters(case: str) -> dict[str, GainParameter]:
    """The sweepable gain names of ``case`` (general first)."""
    return _case(case).parameters()


def check_names(case: str, names: Iterable[str]) -> None:
    """:class:`~mmdyn.exceptions.UnknownParameterError` (with the valid names) for a name ``case`` lacks."""
    _case(case).check_names(names)


def gains_for(case: str, values: Mapping[str, float] | None = None) -> Any:
    """The gains object (the case's: :class:`~mmdyn.papers.omni.OmniGains`, :class:`~mmdyn.papers.diff.DiffGains`)
    of a point: the paper's gains with ``values`` (name → value, see the module docstring) applied."""
    return _case(case).gains(values)


def gain_columns(case: str) -> list[str]:
    """Names of every individual gain (the table's ``gain.<name>`` columns)."""
    return _case(case).gain_columns()


def gain_values(case: str, gains: Any) -> dict[str, float]:
    """``{individual gain name: value}`` of a gains object (see :func:`gain_columns`)."""
    return _case(case).gain_values(gains)


def paper_values(case: str, names: Iterable[str]) -> dict[str, float | None]:
    """The paper's value of each name (None for a group whose entries differ)."""
    return _case(case).paper_values(names)
