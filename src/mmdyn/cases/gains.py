r"""The controller gains a case can vary (a sweep, a tuning): names, units, the papers' values.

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

import functools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from .base import OMNI_COORDS, Case
from .registry import get, names

__all__ = [
    "CASES",
    "GainParameter",
    "OMNI_COORDS",
    "DIFF_TRAJECTORIES",
    "check_case",
    "robot_name",
    "parameters",
    "check_names",
    "gains_for",
    "gain_values",
    "gain_columns",
    "paper_values",
    "omni_parameters",
    "diff_parameters",
]

#: Cases a sweep or a tuning runs (the papers' runs: :func:`mmdyn.cases.names` with ``paper=True``).
CASES = tuple(names(paper=True))
DIFF_TRAJECTORIES = ("circle", "lemniscate", "lissajous")


@dataclass(frozen=True)
class GainParameter:
    """One sweepable name: which entries of which gain vector it sets.

    ``vector`` is ``"kp"``/``"kd"`` (omni) or ``"kp"``/``"k"`` (diff); ``indices`` the
    entries (0-based); ``level`` 0 = all, 1 = group, 2 = single (order of application).
    """

    name: str
    vector: str
    indices: tuple[int, ...]
    unit: str
    description: str
    level: int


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


@functools.lru_cache(maxsize=1)
def _omni_parameters() -> dict[str, GainParameter]:
    out: dict[str, GainParameter] = {}
    groups = {"base": (0, 1, 2), "arm": (3, 4, 5)}
    for vec, unit, what in (("kp", "1/s²", "proportional"), ("kd", "1/s", "derivative")):
        out[vec] = GainParameter(vec, vec, tuple(range(6)), unit, f"{what} gain of all six coordinates", 0)
        for g, idx in groups.items():
            coords = ", ".join(OMNI_COORDS[i] for i in idx)
            out[f"{vec}_{g}"] = GainParameter(f"{vec}_{g}", vec, idx, unit, f"{what} gain of {coords}", 1)
        for i, c in enumerate(OMNI_COORDS):
            out[f"{vec}_{c}"] = GainParameter(f"{vec}_{c}", vec, (i,), unit, f"{what} gain of {c}", 2)
    return out


@functools.lru_cache(maxsize=1)
def _diff_parameters() -> dict[str, GainParameter]:
    out = {"kp": GainParameter("kp", "kp", (0, 1, 2, 3), "1/s", "K_p on all of e_η (k_p1..k_p4)", 0)}
    eta = ("e_v", "e_ω", "e_φ̇1", "e_φ̇2")
    for i in range(4):
        out[f"kp{i + 1}"] = GainParameter(f"kp{i + 1}", "kp", (i,), "1/s", f"K_p entry on {eta[i]}", 2)
    ks = (("1/s²", "u1 = k1 e_rx"), ("1/(m²·s)", "u2 ∋ k2 v_d sinc(e_θ) e_ry"), ("1/s²", "u2 ∋ k3 e_θ"),
          ("1/s²", "u3 = k4 e_φ1"), ("1/s²", "u4 = k5 e_φ2"))  # fmt: skip
    for i, (unit, what) in enumerate(ks):
        out[f"k{i + 1}"] = GainParameter(f"k{i + 1}", "k", (i,), unit, what, 2)
    return out


def omni_parameters() -> dict[str, GainParameter]:
    """The omni law's gain names (``kp``, ``kp_base``, ``kp_x``, …; see the module docstring)."""
    return dict(_omni_parameters())


def diff_parameters() -> dict[str, GainParameter]:
    """The diff law's gain names (``kp``, ``kp1``…``kp4``, ``k1``…``k5``)."""
    return dict(_diff_parameters())


def parameters(case: str) -> dict[str, GainParameter]:
    """The sweepable gain names of ``case`` (general first)."""
    return _case(case).parameters()


def check_names(case: str, names: Iterable[str]) -> None:
    """:class:`~mmdyn.exceptions.UnknownParameterError` (with the valid names) for a name ``case`` lacks."""
    _case(case).check_names(names)


def gains_for(case: str, values: Mapping[str, float] | None = None) -> Any:
    """The gains object (:class:`~mmdyn.control.OmniGains` / :class:`~mmdyn.control.DiffGains`)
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
