r"""The MPC cases (``mmdyn mpc``): receding-horizon Box-FDDP on a paper case's task, beside
the controllers it is compared with.

An :class:`MPCCase` is a :class:`~mmdyn.cases.Case` of kind ``"mpc"`` (registered in the one
registry, :mod:`mmdyn.cases.registry`, but outside ``reproduce``/``sweep``/``tune``'s lists):
it runs its ``base`` paper case's scenario and knows its MPC settings, run length and band
start (:meth:`~MPCCase.plan`), the runs beside MPC (:meth:`~MPCCase.comparisons`) and what
the report concludes (:meth:`~MPCCase.verdict`).  Its subclasses, one per paper:

* :class:`OmniMPC` — the omni paper's task, beside computed torque with tuned gains
  (:data:`OMNI_TUNED`) and with Table I's gains;
* :class:`DiffMPC` — a diff paper path, beside the paper's law with its table's gains.

A new MPC case is one instance passed to :func:`~mmdyn.cases.register` (``mmdyn mpc`` and
its ``--help`` list it from the registry).  numpy, the controllers and :mod:`mmdyn.ocp` are
imported inside the methods only, so that listing the cases stays light.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

from .base import Case

if TYPE_CHECKING:
    from ..control import Controller
    from ..ocp import MPCSettings
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .scenarios import Scenario

__all__ = ["MPCCase", "OmniMPC", "DiffMPC", "MPCPlan", "OMNI_TUNED", "mpc_case"]

#: ``mmdyn tune omni``'s gains (docs/sweeps.md): band 0.037 rad on q3, 2.97 N·m over 150 s.
OMNI_TUNED = (4.017, 1.715)


class MPCPlan(NamedTuple):
    """What an MPC case runs with: the MPC ``settings``, the run length ``t_final`` (s), the
    time after which the band is measured ``band_after`` (s), and ``why`` (a sentence)."""

    settings: MPCSettings
    t_final: float
    band_after: float
    why: str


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


def _settings(quick: bool, w_base: float | list[float]) -> MPCSettings:
    """The MPC settings of both papers' tasks — horizon 6 nodes (4 with ``quick``) of 40 ms
    after the first 5 ms, 100 on the arm joints, 1 on η, 1e-2 on u − τ_ff, the terminal node
    ×10, at most 2 Box-FDDP iterations per step (``th_stop`` 1e-4) — with the base pose
    weighted ``w_base``."""
    from ..ocp import MPCSettings

    return MPCSettings(horizon=4 if quick else 6, node_dt=0.04, w_base=w_base, w_joints=100.0, w_eta=1.0,
                       w_tau=1e-2, terminal_scale=10.0, max_iter=2, th_stop=1e-4)  # fmt: skip


def _g(x: float) -> str:
    """``x`` to 3 significant digits (0 as ``0``), as the report prints numbers."""
    x = float(x)
    return f"{x:.3g}" if x != 0 else "0"


class OmniMPC(MPCCase):
    """MPC on the omni paper's task, |u| ≤ 3 N·m, beside computed torque (tuned, Table I)."""

    def plan(self, quick: bool = False) -> MPCPlan:
        """Horizon 6 (4 with ``quick``) nodes of 40 ms, every pose coordinate weighted 100; 25 s,
        band after 20 s (``quick``: 2 s, after 1.5 s)."""
        st = _settings(quick, w_base=100.0)
        why = (
            f"horizon {st.horizon} nodes (5 ms, then {st.horizon - 1} × 40 ms: "
            f"{0.005 + 0.04 * (st.horizon - 1):.3g} s look-ahead;"
            " 40 ms is below the RK4 stability "
            "limit of the light arm's fastest mode — 50 ms nodes diverge); weights 100 on every pose "
            "coordinate (1 cm or 0.01 rad costs like 0.1 N·m of torque beyond the feed-forward), 1 on η, "
            "1e-2 on u − τ_ff; terminal ×10; at most 2 Box-FDDP iterations per 5 ms step"
        )
        return MPCPlan(st, 2.0 if quick else 25.0, 1.5 if quick else 20.0, why)

    def comparisons(self, scn: Scenario, box: Any) -> list[tuple[str, str, Controller]]:
        """Computed torque with :data:`OMNI_TUNED` gains (``ct_tuned``) and Table I's (``ct_table1``)."""
        from ..control import OmniComputedTorque, OmniGains

        return [
            (
                "ct_tuned",
                f"computed torque, tuned gains k_p = {OMNI_TUNED[0]}, k_d = {OMNI_TUNED[1]}",
                OmniComputedTorque(scn.robot, scn.reference, gains=OmniGains(*OMNI_TUNED), limits=box),
            ),
            ("ct_table1", "computed torque, Table I gains", scn.controller(limits=box)),
        ]

    def verdict(self, summary: Mapping[str, Any]) -> list[str]:
        """MPC's q3 band against tuned computed torque's, within the box."""
        mpc, ct = summary["runs"][0], summary["runs"][1]
        a, b = mpc["band"]["q3"], ct["band"]["q3"]
        verdict = (
            f"MPC's q3 band {_g(a)} rad is {b / a:.3g}× smaller than tuned computed torque's {_g(b)} rad"
            if a < b
            else f"MPC's q3 band {_g(a)} rad does **not** beat tuned computed torque's {_g(b)} rad (by {_g(a - b)} rad)"
        )
        return [
            f"q3: {verdict}, within |u| ≤ {_g(max(summary['box_Nm']))} N·m (MPC peak {_g(mpc['peak_abs_u'])} N·m).",
            "",
        ]


class DiffMPC(MPCCase):
    """MPC on a diff paper path, the box at the robot's effort limits, beside the paper's law."""

    def plan(self, quick: bool = False) -> MPCPlan:
        """As :class:`OmniMPC`, the base position weighted 1000; 10 s, band after 5 s (``quick``:
        1 s, after 0.75 s)."""
        st = _settings(quick, w_base=[1000.0, 1000.0, 100.0])
        why = (
            "as omni, with the base position weighted 1000 (the nonholonomic base corrects a lateral error "
            "only by turning: a heavier position weight makes the horizon plan that turn)"
        )
        return MPCPlan(st, 1.0 if quick else 10.0, 0.75 if quick else 5.0, why)

    def comparisons(self, scn: Scenario, box: Any) -> list[tuple[str, str, Controller]]:
        """The paper's law with its table's gains (``ct_paper``)."""
        return [("ct_paper", f"the paper's law, {self.gains_table} gains", scn.controller(limits=box))]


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
            "make it an instance of mmdyn.cases.mpc.MPCCase (OmniMPC, DiffMPC)"
        )
    return case
