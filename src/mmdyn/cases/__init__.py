"""The cases: one class per reproducible, sweepable run — what it is, how it runs, what it
claims, which figures it draws — and one registry.  Names no paper: the papers' cases are
classes of :mod:`mmdyn.papers`, loaded by the registry by module name.

* :mod:`.base` — :class:`Case` (and :class:`GainParameter`, one sweepable gain name);
* :mod:`.robustness` — :class:`RobustnessCase`: a case re-run with model error, saturation, noise;
* :mod:`.mpc` — the ``mmdyn mpc`` cases (kind ``"mpc"``): :class:`MPCCase`;
* :mod:`.registry` — :func:`get`, :func:`names`, :func:`resolve`, :func:`register`;
* :mod:`.scenarios` — :class:`Scenario`, what every run has (robot, reference, step, start);
* :mod:`.gains` — the gain space by case name (sweep's and tune's view);
* :mod:`.metrics` — :func:`~.metrics.torque_metrics`; :mod:`.perturb` — the robustness perturbations;
* :mod:`.runs`, :mod:`.outcome` — what a run is (:class:`~.runs.RunRecord`, :class:`~.runs.Context`)
  and what a case produces (:class:`~.outcome.CaseOutcome`, :class:`~.outcome.Claim`), with
  the helpers every :meth:`Case.run` uses;
* :mod:`.figures` — the figure toolkit; :mod:`.plotting` — the figure / atomic-PNG helper every plot uses.

``reproduce`` and ``sweep`` (with ``tune``) sit side by side on this package::

    from mmdyn import cases
    case = cases.get("diff-circle")
    scn = case.scenario(quick=True, gains=case.gains({"kp": 20.0}))
"""

from __future__ import annotations

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".base": ("Case", "GainParameter"),
    ".robustness": ("RobustnessCase",),
    ".mpc": ("MPCCase",),
    ".registry": ("get", "groups", "names", "register", "resolve", "scenario", "titles"),
    ".scenarios": ("Scenario",),
    ".outcome": ("CaseOutcome", "Claim"),
    ".runs": ("Context", "RunRecord"),
})  # fmt: skip

__all__ = [
    "Case",
    "CaseOutcome",
    "Claim",
    "Context",
    "GainParameter",
    "MPCCase",
    "RobustnessCase",
    "RunRecord",
    "Scenario",
    "get",
    "groups",
    "names",
    "register",
    "resolve",
    "scenario",
    "titles",
]
