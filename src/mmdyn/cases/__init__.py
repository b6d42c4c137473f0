"""The cases: one class per reproducible, sweepable run, and one registry.

* :mod:`.base` — :class:`Case` and its subclasses :class:`OmniCase`, :class:`DiffCase`
  (circle, lemniscate, lissajous), :class:`RobustnessCase`;
* :mod:`.mpc` — the ``mmdyn mpc`` cases (kind ``"mpc"``): :class:`MPCCase`, :class:`OmniMPC`,
  :class:`DiffMPC`;
* :mod:`.registry` — :func:`get`, :func:`names`, :func:`resolve`, :func:`register`;
* :mod:`.scenarios` — the papers' runs (robot, reference, gains, step, duration, start);
* :mod:`.gains` — the gain space (names, units, the papers' values);
* :mod:`.metrics`, :mod:`.stability` — the measured numbers, Lyapunov P and V(z(t));
* :mod:`.perturb` — model error, saturation, measurement noise of the robustness runs;
* :mod:`.plotting` — the figure / atomic-PNG helper every plot uses.

``reproduce`` and ``sweep`` (with ``tune``) sit side by side on this package::

    from mmdyn import cases
    case = cases.get("diff-circle")
    scn = case.scenario(quick=True, gains=case.gains({"kp": 20.0}))
"""

from __future__ import annotations

from .._lazy import lazy_exports

lazy_exports(__name__, {
    ".base": ("Case", "DiffCase", "OmniCase", "RobustnessCase"),
    ".mpc": ("DiffMPC", "MPCCase", "OmniMPC"),
    ".registry": ("get", "groups", "names", "register", "resolve", "titles"),
    ".scenarios": ("DiffScenario", "OmniScenario", "Scenario", "scenario"),
    ".gains": ("GainParameter",),
})  # fmt: skip

__all__ = [
    "Case",
    "DiffCase",
    "DiffMPC",
    "DiffScenario",
    "GainParameter",
    "MPCCase",
    "OmniCase",
    "OmniMPC",
    "OmniScenario",
    "RobustnessCase",
    "Scenario",
    "get",
    "groups",
    "names",
    "register",
    "resolve",
    "scenario",
    "titles",
]
