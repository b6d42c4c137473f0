r"""The MPC cases (``mmdyn mpc``): receding-horizon Box-FDDP on a paper case's task, beside
the controllers it is compared with.

An :class:`MPCCase` is a :class:`~mmdyn.cases.Case` of kind ``"mpc"`` (registered in the one
registry, :mod:`mmdyn.cases.registry`, but outside ``reproduce``/``sweep``/``tune``'s lists):
it runs its ``base`` paper case's scenario and knows its MPC settings, run length and band
start (:meth:`~MPCCase.plan`), the runs beside MPC (:meth:`~MPCCase.comparisons`) and what
the report concludes (:meth:`~MPCCase.verdict`) and the figures it draws
(:meth:`~MPCCase.figures`).  Its subclasses, one per paper, live in the papers' packages:
:class:`mmdyn.papers.omni.OmniMPC` (beside computed torque, tuned and Table I) and
:class:`mmdyn.papers.diff.DiffMPC` (beside the paper's law).  :func:`mpc_settings` are
both papers' MPC settings, with the base pose weight as a parameter.

A new MPC case is one instance passed to :func:`~mmdyn.cases.register` (``mmdyn mpc`` and
its ``--help`` list it from the registry).  numpy, the controllers and :mod:`mmdyn.ocp` are
imported inside the methods only, so that listing the cases stays light.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, Protocol

from .base import Case

if TYPE_CHECKING:
    from ..control import Controller
    from ..ocp import MPCSettings
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .scenarios import Scenario

__all__ = ["MPCCase", "MPCPlan", "MPCRun", "mpc_case", "mpc_settings", "short"]


class MPCPlan(NamedTuple):
    """What an MPC case runs with: the MPC ``settings``, the run length ``t_final`` (s), the
    time after which the band is measured ``band_after`` (s), and ``why`` (a sentence)."""

    settings: MPCSettings
    t_final: float
    band_after: float
    why: str


class MPCRun(Protocol):
    """What :meth:`MPCCase.figures` reads of one run of ``mmdyn mpc``: its ``label`` and ``result``."""

    label: str
    result: Any


class MPCCase(Case):
    """An MPC case on paper case ``base``'s task (see the module docstring).

    Its scenario, metrics and error coordinates are ``base``'s; a subclass defines
    :meth:`plan` and :meth:`comparisons` (and may add a :meth:`verdict`).
    """

    kind: ClassVar[str] = "mpc"
    paper = False

    def __init__(self, name: str, title: str, base: Case) -> None:
        self.name = name
        self.title = title
        self.base = base
        self.robot_name = base.robot_name  # type: ignore[misc]
        self.paper_torque_limit = base.paper_torque_limit  # type: ignore[misc]
        self.gains_table = base.gains_table

    def scenario(
        self,
        robot: MobileManipulator | None = None,
        *,
        quick: bool = False,
        gains: Any = None,
        t_final: float | None = None,
        t_conv: float | None = None,
        dt: float | None = None,
    ) -> Scenario:
        """The base case's scenario (see :meth:`Case.scenario`)."""
        return self.base.scenario(robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The base case's metrics of the run."""
        return self.base.metrics(scn, result, errors)

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """The base case's band coordinates and errors."""
        return self.base.band_errors(errors)

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """The base case's per-coordinate band."""
        return self.base.per_coordinate_band(metrics)

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """The base case's error norms."""
        return self.base.error_norms(errors)

    # -------------------------------------------------------------- MPC
    def plan(self, quick: bool = False) -> MPCPlan:
        """The MPC settings, run length, band start and why (shorter with ``quick``: for CI)."""
        self._undefined("plan")

    def comparisons(self, scn: Scenario, box: Any) -> list[tuple[str, str, Controller]]:
        """The runs beside MPC: (file key, label, controller), each saturated at ``box`` (N·m per actuator)."""
        self._undefined("comparisons")

    def verdict(self, summary: Mapping[str, Any]) -> list[str]:
        """Report lines that conclude the comparison of ``summary`` (``mmdyn mpc``'s per-case
        dict: ``runs`` in order MPC, then :meth:`comparisons`); none by default."""
        return []

    def figures(self, scn: Scenario, runs: Sequence[MPCRun], directory: Path, box: Any, after: float) -> dict[str, str]:
        """This case's figures of ``runs`` (MPC first, then :meth:`comparisons`) in
        ``directory``, besides the solve-time figure every MPC case has: caption → file name."""
        self._undefined("figures")


def mpc_settings(quick: bool, w_base: float | list[float]) -> MPCSettings:
    """The MPC settings of both papers' tasks — horizon 6 nodes (4 with ``quick``) of 40 ms
    after the first 5 ms, 100 on the arm joints, 1 on η, 1e-2 on u − τ_ff, the terminal node
    ×10, at most 2 Box-FDDP iterations per step (``th_stop`` 1e-4) — with the base pose
    weighted ``w_base``."""
    from ..ocp import MPCSettings

    return MPCSettings(horizon=4 if quick else 6, node_dt=0.04, w_base=w_base, w_joints=100.0, w_eta=1.0,
                       w_tau=1e-2, terminal_scale=10.0, max_iter=2, th_stop=1e-4)  # fmt: skip


def short(x: float) -> str:
    """``x`` to 3 significant digits (0 as ``0``), as the report prints numbers."""
    x = float(x)
    return f"{x:.3g}" if x != 0 else "0"


def mpc_case(name: str) -> MPCCase:
    """The MPC case ``name`` of the registry; :class:`~mmdyn.exceptions.UnknownCaseError`
    (listing the MPC cases) if there is none."""
    from ..exceptions import MmdynError, UnknownCaseError
    from .registry import get, names

    known = names(kind="mpc")
    if name not in known:
        raise UnknownCaseError(str(name), known)
    case = get(name)
    if not isinstance(case, MPCCase):
        raise MmdynError(
            f"case {name!r} has kind 'mpc' but is a {type(case).__name__}, not an MPCCase; "
            "make it an instance of mmdyn.cases.mpc.MPCCase (as mmdyn.papers.omni.OmniMPC is)"
        )
    return case
