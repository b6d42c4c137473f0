r"""A case is one class: what a paper's run is, which gains it has, what it measures.

:class:`Case` is what ``reproduce``, ``sweep``, ``tune``, ``mpc`` and the CLI ask about a
case; they never test the case's name.  Its subclasses:

* :class:`OmniCase` — the omni paper's run (computed torque (33), gains k_p, k_d);
* :class:`DiffCase` — one of the diff paper's runs (leader-follower (14)-(18), gains K_p,
  k1..k5), one per trajectory: circle, lemniscate, lissajous;
* :class:`RobustnessCase` — a paper case re-run with model error, saturation and noise;
* :class:`~mmdyn.cases.mpc.MPCCase` (:mod:`mmdyn.cases.mpc`, kind ``"mpc"``) — MPC on a
  paper case's task, beside the controllers it is compared with.

A case knows: its :meth:`~Case.scenario` (built with its gains, never changed afterwards),
its gain space (:meth:`~Case.parameters`, :meth:`~Case.gains` from values,
:meth:`~Case.gain_values`), its metrics (:meth:`~Case.metrics`, :meth:`~Case.row_metrics`:
the sweep table's), its :meth:`~Case.stability_margin`, and the papers' figures it owns
(:attr:`~Case.figure_numbers`, :attr:`~Case.paper_torque_limit`).  The registry is
:mod:`mmdyn.cases.registry`.

This module imports numpy and the controllers only inside the methods, so that listing
the cases (``mmdyn reproduce --help``) stays light.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

if TYPE_CHECKING:
    from ..robot import MobileManipulator
    from ..simulation import SimulationResult
    from .scenarios import Scenario

__all__ = ["Case", "OmniCase", "DiffCase", "RobustnessCase"]

#: The omni law's coordinates ξ, in gain-vector order.
OMNI_COORDS = ("x", "y", "theta", "q1", "q2", "q3")
#: The diff error coordinates of a band (e_x, e_y, e_θ (12), e_φ1, e_φ2).
DIFF_BAND = ("e_x", "e_y", "e_theta", "e_phi1", "e_phi2")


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
            f"a Case subclass must override it (see mmdyn.cases.base.OmniCase)"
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
        names first (:mod:`mmdyn.cases.gains`); :class:`~mmdyn.exceptions.GainError` for a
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
        """The report's metrics of a run (:mod:`mmdyn.cases.metrics`)."""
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


class OmniCase(Case):
    """The omni paper's run (Villarreal-Cervantes et al.): computed torque (33), Table I."""

    robot_name = "omni"
    default_tuned = ("kp", "kd")
    tune_horizon = (40.0, 20.0)
    stability_condition = "(34)"
    stability_text = " and a stable closed loop (34) (any k > 0)"
    band_coordinates = OMNI_COORDS
    paper_torque_limit = 3.0

    def __init__(self) -> None:
        self.name = "omni"
        self.title = "omni paper run: 5 ms, 150 s, χ(0) = [0, 0, 0, π/2, π, 0, 0…]"
        self.gains_table = "Table I"
        self.groups = ("paper",)
        self.figure_numbers = (3, 4, 5)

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
        """The omni paper's :class:`~mmdyn.cases.scenarios.OmniScenario` (see :meth:`Case.scenario`)."""
        from .scenarios import OmniScenario

        return OmniScenario(robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def parameters(self) -> dict[str, Any]:
        """``kp``, ``kd`` and their per-coordinate entries (:func:`~mmdyn.cases.gains.omni_parameters`)."""
        from .gains import omni_parameters

        return omni_parameters()

    def paper_vectors(self) -> dict[str, Any]:
        """Table I's ``{"kp": k_p, "kd": k_d}`` (fresh arrays of 6)."""
        from ..control import OmniGains

        g = OmniGains.paper()
        return {"kp": g.kp.copy(), "kd": g.kd.copy()}

    def make_gains(self, vectors: Mapping[str, Any]) -> Any:
        """The :class:`~mmdyn.control.OmniGains` of ``vectors["kp"]``, ``vectors["kd"]``."""
        from ..control import OmniGains

        return OmniGains(vectors["kp"], vectors["kd"])

    def gain_columns(self) -> list[str]:
        """``kp_x`` … ``kp_q3``, ``kd_x`` … ``kd_q3``."""
        return [f"{v}_{c}" for v in ("kp", "kd") for c in OMNI_COORDS]

    def gain_array(self, gains: Any) -> Any:
        """[k_p, k_d] of ``gains`` as one vector of 12."""
        import numpy as np

        return np.concatenate([gains.kp, gains.kd])

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The omni report's metrics (:func:`~mmdyn.cases.metrics.omni_metrics`)."""
        from .metrics import omni_metrics

        return omni_metrics(scn, result, errors)

    def row_metrics(self, scn: Any, result: SimulationResult) -> dict[str, Any]:
        """The sweep row of a run: the band per coordinate ξ, its max, position/angle bands, the margin."""
        m = self.metrics(scn, result)
        band = m["band"]
        out = {"band_position_m": m["band_position_m"], "band_angles_rad": m["band_angles_rad"],
               **{f"band.{c}": band[c] for c in OMNI_COORDS},
               "stability_margin": self.stability_margin(scn.gains, m)}  # fmt: skip
        out["band"] = float(max(band.values()))
        return out

    def stability_margin(self, gains: Any, metrics: Mapping[str, Any] | None = None) -> float:
        """min over coordinates of the decay rate of ë + k_d ė + k_p e = 0 (1/s; the gains only)."""
        from .metrics import omni_stability_margin

        return omni_stability_margin(gains)

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """(ξ's coordinate names, e = ξ_d - ξ)."""
        return ("x", "y", "theta", "q1", "q2", "q3"), errors["e"]

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """(the band per coordinate ξ, its max)."""
        per = dict(metrics["band"])
        return per, max(per.values())

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """(‖(e_x, e_y)‖, ‖(e_θ, e_q)‖) along a run."""
        import numpy as np

        return np.linalg.norm(errors["e"][:, :2], axis=1), np.linalg.norm(errors["e"][:, 2:], axis=1)


#: trajectory → (gains table, the paper's figure numbers: workspace, space, plane, e_q, e_η, τ, stability)
_DIFF_PAPER = {
    "circle": ("Table 2", (5, 6, 7, 8, 9, 10, 11), "diff paper, circle (33), Table 2 gains"),
    "lemniscate": ("Table 3", (12, 13, 14, 15, 16, 17, 18), "diff paper, lemniscate (34), Table 3 gains"),
    "lissajous": ("Table 4", (19, 20, 21, 22, 23, 24, 25), "diff paper, Lissajous (35)-(37), Table 4 gains"),
}


class DiffCase(Case):
    """One of the diff paper's runs (Pérez-Fuentevilla et al.): ``trajectory`` in
    circle, lemniscate, lissajous; law (14)-(18), Tables 2-4."""

    robot_name = "diff"
    default_tuned = ("kp", "k1", "k2", "k3", "k4", "k5")
    tune_horizon = (15.0, 10.0)
    stability_condition = "(30)"
    stability_text = " and the stability conditions: (30) throughout the run (margin > 0), (31) where defined"
    band_coordinates = DIFF_BAND
    extra_columns = ("c31_max_ratio", "c30_holds_fraction")
    #: The trajectories the paper runs.
    TRAJECTORIES: ClassVar[tuple[str, ...]] = tuple(_DIFF_PAPER)

    def __init__(self, trajectory: str) -> None:
        if trajectory not in _DIFF_PAPER:
            from ..exceptions import MmdynError

            raise MmdynError(f"no diff paper run {trajectory!r}: the trajectories are {', '.join(_DIFF_PAPER)}")
        self.trajectory = trajectory
        self.name = f"diff-{trajectory}"
        self.gains_table, self.figure_numbers, self.title = _DIFF_PAPER[trajectory]
        #: v_d and θ̇_d constant along the path (the circle): the ZOH band nearly vanishes.
        self.constant_speed = trajectory == "circle"
        self.groups = ("paper", "diff")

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
        """The diff paper's :class:`~mmdyn.cases.scenarios.DiffScenario` of this trajectory (see
        :meth:`Case.scenario`)."""
        from .scenarios import DiffScenario

        return DiffScenario(self.trajectory, robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def parameters(self) -> dict[str, Any]:
        """``kp``, ``k`` and their entries ``kp1`` … ``k5`` (:func:`~mmdyn.cases.gains.diff_parameters`)."""
        from .gains import diff_parameters

        return diff_parameters()

    def paper_vectors(self) -> dict[str, Any]:
        """This trajectory's table's ``{"kp": K_p (4), "k": k1..k5}`` (fresh arrays)."""
        from ..control import DiffGains

        g = DiffGains.paper(self.trajectory)
        return {"kp": g.kp.copy(), "k": g.k.copy()}

    def make_gains(self, vectors: Mapping[str, Any]) -> Any:
        """The :class:`~mmdyn.control.DiffGains` of ``vectors["kp"]``, ``vectors["k"]``."""
        from ..control import DiffGains

        return DiffGains(vectors["kp"], vectors["k"])

    def gain_columns(self) -> list[str]:
        """``kp1`` … ``kp4``, ``k1`` … ``k5``."""
        return [f"kp{i + 1}" for i in range(4)] + [f"k{i + 1}" for i in range(5)]

    def gain_array(self, gains: Any) -> Any:
        """[K_p, k1..k5] of ``gains`` as one vector of 9."""
        import numpy as np

        return np.concatenate([gains.kp, gains.k])

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The diff report's metrics (:func:`~mmdyn.cases.metrics.diff_metrics`)."""
        from .metrics import diff_metrics

        return diff_metrics(scn, result, errors)

    def row_metrics(self, scn: Any, result: SimulationResult) -> dict[str, Any]:
        """The sweep row of a run: the bands of e_x, e_y, e_θ, e_φ1, e_φ2, their max, the margin,
        and conditions (30)/(31) (``c31_max_ratio``, ``c30_holds_fraction``)."""
        m = self.metrics(scn, result)
        band = {**m["band_e"], **m["band_e_phi"]}
        out: dict[str, Any] = {f"band.{c}": band[c] for c in DIFF_BAND}
        out["band"] = float(max(band.values()))
        out["band_position_m"] = m["band_position_m"]
        out["band_angles_rad"] = float(max(band["e_theta"], band["e_phi1"], band["e_phi2"]))
        out["stability_margin"] = self.stability_margin(scn.gains, m)
        out["c31_max_ratio"] = m["c31_max_ratio"]
        out["c30_holds_fraction"] = m["c30_holds_fraction"]
        return out

    def stability_margin(self, gains: Any, metrics: Mapping[str, Any]) -> float:
        """min over the run of k_p1 + k_p2 - k2 |v_d| (1/s; (30) holds throughout iff > 0)."""
        return -metrics["c30_max"]

    def band_errors(self, errors: Mapping[str, Any]) -> tuple[tuple[str, ...], Any]:
        """((x, y, θ, φ1, φ2), [e, e_φ])."""
        import numpy as np

        return ("x", "y", "theta", "phi1", "phi2"), np.hstack([errors["e"], errors["e_phi"]])

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """(the band per coordinate x, y, θ, φ1, φ2, max ‖e_Γ‖ after convergence)."""
        mm = metrics
        per = {
            "x": mm["band_e"]["e_x"],
            "y": mm["band_e"]["e_y"],
            "theta": mm["band_e"]["e_theta"],
            "phi1": mm["band_e_phi"]["e_phi1"],
            "phi2": mm["band_e_phi"]["e_phi2"],
        }
        return per, mm["max_norm_e_gamma_after"]

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """(‖(e_x, e_y)‖, ‖(e_θ, e_φ)‖) along a run."""
        import numpy as np

        e = errors
        return (
            np.linalg.norm(e["e"][:, :2], axis=1),
            np.linalg.norm(np.column_stack([e["e"][:, 2:], e["e_phi"]]), axis=1),
        )


class RobustnessCase(Case):
    """A paper case re-run with a ±10 % model, saturation and measurement noise
    (:mod:`mmdyn.cases.perturb`): ``base`` is the paper case, ``t_final`` its run length
    (None: the base scenario's)."""

    paper = False

    def __init__(self, base: Case, title: str, *, t_final: float | None = None) -> None:
        self.base = base
        self.name = f"robustness-{base.robot_name}"
        self.title = title
        self.robot_name = base.robot_name  # type: ignore[misc]
        self.paper_torque_limit = base.paper_torque_limit  # type: ignore[misc]
        self.t_final = t_final
        self.groups = ("robustness",)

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
        """The base case's scenario, ``t_final`` defaulting to this case's (not with ``quick``)."""
        if t_final is None and self.t_final is not None and not quick:
            t_final = self.t_final
        return self.base.scenario(robot, quick=quick, gains=gains, t_final=t_final, t_conv=t_conv, dt=dt)

    def metrics(self, scn: Any, result: SimulationResult, errors: dict | None = None) -> dict:
        """The base case's metrics of the run."""
        return self.base.metrics(scn, result, errors)

    def per_coordinate_band(self, metrics: Mapping[str, Any]) -> tuple[dict[str, float], float]:
        """The base case's per-coordinate band."""
        return self.base.per_coordinate_band(metrics)

    def error_norms(self, errors: Mapping[str, Any]) -> tuple[Any, Any]:
        """The base case's error norms."""
        return self.base.error_norms(errors)
