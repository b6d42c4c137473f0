r"""A case is one class: what a run is, which gains it has, what it measures, how it runs,
what it claims and which figures it draws.

:class:`Case` is what ``reproduce``, ``sweep``, ``tune``, ``mpc`` and the CLI ask about a
case; they never test the case's name, and nothing beside the class says how it runs
(``mmdyn reproduce`` calls :meth:`Case.run`).  Its subclasses:

* the papers' cases, each in its paper's package: :class:`mmdyn.papers.omni.OmniCase`
  (computed torque (33), gains k_p, k_d) and :class:`mmdyn.papers.diff.DiffCase`
  (leader-follower (14)-(18), gains K_p, k1..k5; one per trajectory);
* :class:`~mmdyn.cases.robustness.RobustnessCase` — a case re-run with model error,
  saturation and noise;
* :class:`~mmdyn.cases.mpc.MPCCase` (:mod:`mmdyn.cases.mpc`, kind ``"mpc"``) — MPC on a
  case's task, beside the controllers it is compared with.

A case knows: its :meth:`~Case.scenario` (built with its gains, never changed afterwards),
its gain space (:meth:`~Case.parameters`, :meth:`~Case.gains` from values,
:meth:`~Case.gain_values`), its metrics (:meth:`~Case.metrics`, :meth:`~Case.row_metrics`:
the sweep table's), its :meth:`~Case.stability_margin`, and the papers' figures it owns
(:attr:`~Case.figure_numbers`, :attr:`~Case.paper_torque_limit`), how it runs and what it
claims (:meth:`~Case.run`), its printed model (:meth:`~Case.printed_model`, for the
``paper`` runs).  The registry is :mod:`mmdyn.cases.registry`; :class:`GainParameter` is one
sweepable gain name.

This module imports numpy and the controllers only inside the methods, so that listing
the cases (``mmdyn reproduce --help``) stays light.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .outcome import CaseOutcome
    from .runs import Context
    from .scenarios import Scenario

__all__ = ["Case", "GainParameter"]


@dataclass(frozen=True)
class GainParameter:
    """One sweepable name: which entries of which gain vector it sets.

    ``vector`` is a key of the case's :meth:`~Case.paper_vectors` (omni: ``"kp"``/``"kd"``,
    diff: ``"kp"``/``"k"``); ``indices`` the entries (0-based); ``level`` 0 = all,
    1 = group, 2 = single (order of application).
    """

    name: str
    vector: str
    indices: tuple[int, ...]
    unit: str
    description: str
    level: int


class Case:
    """One reproducible, sweepable case (see the module docstring).

    Class attributes a subclass sets: ``robot_name`` (the built-in robot it runs on),
    ``gains_table`` (where the paper prints its gains), ``default_tuned`` (gains ``mmdyn
    tune`` tunes by default), ``tune_horizon`` ((t_final, band_after) s), ``stability_condition``
    and ``stability_text`` (what "stable" means for ``tune``), ``band_coordinates`` (the
    sweep's ``band.<c>`` columns), ``extra_columns`` (further metric columns),
    ``paper_torque_limit`` (the paper's printed |u| limit, N·m, or None: the robot's effort
    limits) and ``groups`` (the ``mmdyn reproduce`` groups it belongs to).
    """

    name: str
    title: str
    robot_name: ClassVar[str]
    gains_table: str = ""
    #: A paper run: ``mmdyn sweep``/``tune``/``mpc`` accept it.
    paper: ClassVar[bool] = True
    #: Which command runs it: ``"reproduce"`` (``mmdyn reproduce``; with :attr:`paper` also
    #: ``sweep``/``tune``) or ``"mpc"`` (``mmdyn mpc``: :class:`~mmdyn.cases.mpc.MPCCase`).
    kind: ClassVar[str] = "reproduce"
    groups: tuple[str, ...] = ()
    default_tuned: ClassVar[tuple[str, ...]] = ()
    tune_horizon: ClassVar[tuple[float, float]] = (0.0, 0.0)
    stability_condition: ClassVar[str] = ""
    stability_text: ClassVar[str] = ""
    band_coordinates: ClassVar[tuple[str, ...]] = ()
    extra_columns: ClassVar[tuple[str, ...]] = ()
    paper_torque_limit: ClassVar[float | None] = None
    #: The papers' figure numbers this case regenerates.
    figure_numbers: tuple[int, ...] = ()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"

    def _undefined(self, method: str) -> NoReturn:
        from ..exceptions import UnsupportedOperationError

        raise UnsupportedOperationError(
            f"case {self.name!r} ({type(self).__name__}) does not define {method}(); "
            f"a Case subclass must override it (see mmdyn.papers.omni.OmniCase)"
        )

    # -------------------------------------------------------------- scenario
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
        """The case's :class:`~mmdyn.cases.scenarios.Scenario`, built with ``gains`` (default:
        the paper's), ``t_final``, ``t_conv`` and step ``dt`` (default: the scenario's, shorter with ``quick``)."""
        self._undefined("scenario")

    # -------------------------------------------------------------- gains
    def parameters(self) -> dict[str, Any]:
        """The sweepable gain names (name → :class:`~mmdyn.cases.gains.GainParameter`, general first)."""
        self._undefined("parameters")

    def paper_vectors(self) -> dict[str, Any]:
        """The paper's gain vectors by name (fresh arrays)."""
        self._undefined("paper_vectors")

    def make_gains(self, vectors: Mapping[str, Any]) -> Any:
        """The gains object of gain vectors ``vectors`` (as :meth:`paper_vectors`)."""
        self._undefined("make_gains")

    def gain_columns(self) -> list[str]:
        """Names of every individual gain (the sweep table's ``gain.<name>`` columns)."""
        self._undefined("gain_columns")

    def gain_array(self, gains: Any) -> Any:
        """Every individual gain of ``gains`` as one vector, in :meth:`gain_columns` order."""
        self._undefined("gain_array")

    def check_names(self, names: Iterable[str]) -> None:
        """:class:`~mmdyn.exceptions.UnknownParameterError` (with the valid names) for a name this case lacks."""
        from ..exceptions import UnknownParameterError

        known = self.parameters()
        for n in names:
            if n not in known:
                raise UnknownParameterError(n, known, self.name)

    def gains(self, values: Mapping[str, float] | None = None) -> Any:
        """The gains of a point: the paper's with ``values`` (name → value) applied, general
        names first (:class:`GainParameter` ``level``); :class:`~mmdyn.exceptions.GainError` for a
        value that is not a finite number > 0."""
        import numpy as np

        from ..exceptions import GainError

        values = dict(values or {})
        self.check_names(values)
        params = self.parameters()
        vec = self.paper_vectors()
        for name in sorted(values, key=lambda n: params[n].level):
            v = values[name]
            try:
                v = float(v)
            except (TypeError, ValueError):
                raise GainError(f"gain {name} = {v!r} is not a number") from None
            if not (np.isfinite(v) and v > 0):
                p = params[name]
                raise GainError(
                    f"gain {name} = {v!r} {p.unit}: every gain must be finite and > 0 (the stability "
                    f"analysis needs k > 0); give {name} positive values"
                )
            vec[params[name].vector][list(params[name].indices)] = v
        return self.make_gains(vec)

    def gain_values(self, gains: Any) -> dict[str, float]:
        """``{individual gain name: value}`` of a gains object (see :meth:`gain_columns`)."""
        return dict(zip(self.gain_columns(), (float(a) for a in self.gain_array(gains))))

    def paper_values(self, names: Iterable[str]) -> dict[str, float | None]:
        """The paper's value of each name (None for a group whose entries differ)."""
        import numpy as np

        names = list(names)
        params = self.parameters()
        vec = self.paper_vectors()
        self.check_names(names)
        out: dict[str, float | None] = {}
        for n in names:
            vals = vec[params[n].vector][list(params[n].indices)]
            out[n] = float(vals[0]) if np.all(vals == vals[0]) else None
        return out

    # -------------------------------------------------------------- metrics
    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The report's metrics of a run (a JSON-ready dict)."""
        self._undefined("metrics")

    def row_metrics(self, scn: Any, result: SimulationResult) -> dict[str, Any]:
        """The sweep table's band and stability columns of a run (``band``, ``band.<c>``,
        ``band_position_m``, ``band_angles_rad``, ``stability_margin``, :attr:`extra_columns`)."""
        self._undefined("row_metrics")

    def stability_margin(self, gains: Any, metrics: Mapping[str, Any]) -> float:
        """The stability margin (1/s; > 0: the paper's stability condition holds)."""
        self._undefined("stability_margin")

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """(coordinate names, errors (n, k)) whose max |·| is the band (``mmdyn mpc``)."""
        self._undefined("band_errors")

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """(band per coordinate name, the worst error after convergence) from :meth:`metrics`."""
        self._undefined("per_coordinate_band")

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """(‖position error‖, ‖angle errors‖) along a run, for the error-norm figures."""
        self._undefined("error_norms")

    def default_limits(self, effort_limits: Iterable[float]) -> list[float]:
        """The |u| limit per actuator: the paper's printed one, else the robot's effort limits."""
        lim = list(effort_limits)
        return [float(self.paper_torque_limit)] * len(lim) if self.paper_torque_limit is not None else lim

    # -------------------------------------------------------------- running
    def run(self, ctx: Context) -> CaseOutcome:
        """Run the case in ``ctx`` (``mmdyn reproduce``): its runs, data, figures and replay under
        ``ctx.out/<name>/``, its claims next to the measured numbers."""
        self._undefined("run")

    def printed_model(self, robot: MobileManipulator) -> Any:
        """The paper's printed model of ``robot`` (the ``paper`` runs' plant and model);
        :class:`~mmdyn.exceptions.UnsupportedOperationError` if the case has none."""
        self._undefined("printed_model")

    def robustness_notes(self, bands: Mapping[str, tuple[float, float, str, float]]) -> list[str]:
        """Sentences the robustness study adds for this case, from ``bands`` (variant →
        (position band, angle band, worst coordinate, saturated fraction)); none by default."""
        return []

    def torque_figure(
        self, path: Path, t: Any, tau: Any, names: Sequence[str], *, limits: Any, title: str | None = None
    ) -> Path:
        """A figure of the torques ``tau`` (N·m) of ``names`` along ``t`` with the limits
        ``limits`` (default: :func:`mmdyn.cases.figures.torques_plot`; a paper may draw its own)."""
        from .figures import torques_plot

        return torques_plot(path, t, tau, names, limits=limits, title=title)
