r"""What a sweep runs: the parameter space (gains, perturbations) and the run settings.

A :class:`SweepSpec` is a case (``omni``, ``diff-circle`` …), and:

* ``grid`` — ``{name: values}``: the Cartesian product of the values (gain names:
  :mod:`mmdyn.cases.gains`);
* ``random`` — ``{name: RandomRange(lo, hi, log)}`` and ``samples``, ``seed``: that many
  seeded draws, uniform (or log-uniform) in [lo, hi]; combined with the grid, every grid
  point gets every draw;
* ``perturb`` (a fraction, 0.1 = ±10 %) and ``perturb_samples``: physical-parameter
  perturbations.  Each sample scales every body's mass *and* inertia tensor (the chassis,
  each arm link, the wheels' spin inertia) by its own factor: ``perturb_dist="uniform"``
  draws it in [1 - p, 1 + p], ``"corners"`` takes 1 ± p with a random sign per body
  (:func:`mmdyn.cases.perturb.perturbed_params`, seed ``perturb_seed + i``; sample 0
  with the default seed is the ``model ±10 %`` run of ``mmdyn reproduce robustness-*``).
  The perturbed robot is the controller's model (``perturb_target="model"``, as in the
  robustness case) or the plant (``"plant"``: the robot is not what the controller
  thinks).  Every gain point runs once nominal (``perturb_sample`` empty) and once per
  sample, with the same samples for every gain point;
* run settings: ``quick`` (the scenario's short run), ``t_final`` (s; default the
  scenario's), ``band_after`` (s; the error band is measured on [band_after, t_final];
  default the scenario's ``t_conv``), ``saturate`` (clip at ``robot.effort_limits``),
  ``noise`` (the robustness case's measurement noise).  The step ``dt`` is the scenario's.

:meth:`SweepSpec.points` enumerates the runs, deterministically (gain points in grid
order, then draws; perturbation samples inside), each with a stable ``key``.
:meth:`SweepSpec.to_dict` is what the JSON sidecar stores and what ``--resume`` compares.
The parsers :func:`parse_grid` and :func:`parse_random` read the command-line syntax.

A sweep has at most ``max_runs`` runs (default :data:`MAX_RUNS`, ``--max-runs N``): the
number is computed from the sizes before any grid, draw or point is allocated
(:func:`grid_size`, :func:`run_count`), and a larger space raises
:class:`~mmdyn.exceptions.ResourceLimitError` with the count.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..cases.gains import check_case, check_names, gains_for, parameters, robot_name
from ..exceptions import GainError, ResourceLimitError, SweepError

if TYPE_CHECKING:
    from ..robot import MobileManipulator

__all__ = ["RandomRange", "SweepSpec", "Point", "parse_grid", "parse_random", "scenario_defaults",
           "body_names", "SPEC_VERSION", "MAX_RUNS", "grid_size", "run_count", "check_run_count"]  # fmt: skip

#: Version of the spec's JSON form (bumped when its meaning changes).
SPEC_VERSION = 1
#: Default cap on the number of runs of a sweep (``--max-runs`` raises it).
MAX_RUNS = 100_000
_DISTS = ("uniform", "corners")
_TARGETS = ("model", "plant")


@dataclass(frozen=True)
class RandomRange:
    """Draws in [lo, hi]; ``log``: log-uniform (lo > 0)."""

    lo: float
    hi: float
    log: bool = False

    def draw(self, rng: np.random.Generator) -> float:
        """One value drawn with ``rng``: uniform in [lo, hi], or log-uniform with ``log``."""
        if self.log:
            return float(math.exp(rng.uniform(math.log(self.lo), math.log(self.hi))))
        return float(rng.uniform(self.lo, self.hi))


@dataclass(frozen=True)
class Point:
    """One run: ``id`` (0-based position in the sweep), gain ``params`` (name → value),
    ``perturb_sample`` (None = nominal) and its per-body ``factors``, and ``key``."""

    id: int
    params: dict[str, float]
    perturb_sample: int | None = None
    factors: dict[str, float] | None = None

    @property
    def key(self) -> str:
        """12 hex digits of the SHA-1 of (params, perturb_sample, factors): the same run has the same
        key in every sweep (what ``--resume`` matches the table's rows by)."""
        blob = json.dumps([self.params, self.perturb_sample, self.factors], sort_keys=True)
        return hashlib.sha1(blob.encode()).hexdigest()[:12]

    def as_dict(self) -> dict[str, Any]:
        """The JSON-able form :func:`~mmdyn.sweep.run.run_point` takes (with the ``key``)."""
        return {"id": self.id, "key": self.key, "params": dict(self.params),
                "perturb_sample": self.perturb_sample, "factors": self.factors}  # fmt: skip


@functools.lru_cache(maxsize=8)
def _scenario_info(case: str, quick: bool) -> tuple[float, float, float, tuple[str, ...], tuple[float, ...]]:
    from ..cases import get

    c = get(case)
    scn = c.scenario(_robot(c.robot_name), quick=quick)
    return scn.dt, scn.t_final, scn.t_conv, tuple(scn.robot.actuator_names), tuple(scn.robot.effort_limits.tolist())


@functools.lru_cache(maxsize=4)
def _robot(name: str) -> MobileManipulator:
    """The built-in robot ``name`` (:func:`mmdyn.load`; the sweep's one loader, also :mod:`.run`'s)."""
    import mmdyn

    return mmdyn.load(name)


def scenario_defaults(case: str, quick: bool = False) -> dict[str, Any]:
    """``dt``, ``t_final``, ``t_conv`` (s), ``actuators`` and ``effort_limits`` (N·m) of a case."""
    dt, tf, tc, act, lim = _scenario_info(check_case(case), bool(quick))
    return {"dt": dt, "t_final": tf, "t_conv": tc, "actuators": list(act), "effort_limits": list(lim)}


def body_names(case: str) -> list[str]:
    """The perturbed bodies of the case's robot (``chassis``, ``arm.link1``, …, ``wheels.spin_inertia``)."""
    from ..cases.perturb import perturbed_params

    return list(perturbed_params(_robot(robot_name(case)), 0.0, 0)[1])


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise SweepError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise SweepError(f"{what}: {text!r} is not a finite number")
    return v


def _split(spec: str, option: str, example: str) -> tuple[str, str]:
    name, sep, rest = spec.partition("=")
    name = name.strip()
    if not sep or not name or not rest.strip():
        raise SweepError(f"{option} {spec!r}: expected NAME=VALUES, e.g. {option} {example}")
    return name, rest.strip()


def run_count(grid_sizes: Sequence[int], samples: int = 0, perturb_samples: int = 0) -> int:
    """The number of runs of a sweep from its sizes alone: ∏ grid sizes × (samples, if
    drawn) × (1 + perturbation samples)."""
    n = math.prod(int(k) for k in grid_sizes)
    if samples:
        n *= int(samples)
    return n * (1 + max(0, int(perturb_samples)))


def check_run_count(n: int, max_runs: int | None = None) -> None:
    """:class:`~mmdyn.exceptions.ResourceLimitError` if ``n`` runs exceed ``max_runs``
    (default :data:`MAX_RUNS`)."""
    cap = MAX_RUNS if max_runs is None else int(max_runs)
    if n > cap:
        raise ResourceLimitError(
            f"the sweep has {n:,} runs, more than the cap of {cap:,}: give fewer grid values, "
            f"--samples or --perturb-samples, or raise the cap with --max-runs {n}"
        )


def grid_size(spec: str) -> int:
    """The number of values of a ``--grid`` spec (as :func:`parse_grid` would give),
    without making them (``kp=1:4:100000000`` → 100000000)."""
    name, rest = _split(spec, "--grid", "kp=1,2,4 (or kp=1:4:7, kp=0.1:10:5:log)")
    if ":" in rest and "," not in rest:
        parts = rest.split(":")
        if parts[-1].strip() == "log":
            parts = parts[:-1]
        if len(parts) == 3:
            with contextlib.suppress(ValueError):
                return max(0, int(parts[2]))
        return 0  # malformed: parse_grid says why
    return rest.count(",") + 1


def parse_grid(spec: str, max_values: int | None = None) -> tuple[str, tuple[float, ...]]:
    """``"kp=1,2,4"`` → ``("kp", (1.0, 2.0, 4.0))``; also ``"kp=1:4:7"`` (7 values from 1 to
    4, linear) and ``"kp=0.1:10:5:log"`` (log-spaced).  A range of more than
    ``max_values`` (default :data:`MAX_RUNS`) values is refused before it is made."""
    name, rest = _split(spec, "--grid", "kp=1,2,4 (or kp=1:4:7, kp=0.1:10:5:log)")
    what = f"--grid {spec!r}"
    if ":" in rest and "," not in rest:
        parts = rest.split(":")
        log = parts[-1].strip() == "log"
        if log:
            parts = parts[:-1]
        if len(parts) != 3:
            raise SweepError(f"{what}: a range is LO:HI:N or LO:HI:N:log, e.g. --grid kp=1:4:7")
        lo, hi = _number(parts[0], what), _number(parts[1], what)
        try:
            n = int(parts[2])
        except ValueError:
            raise SweepError(f"{what}: N = {parts[2]!r} must be a whole number of values") from None
        if n < 1:
            raise SweepError(f"{what}: N must be ≥ 1")
        cap = MAX_RUNS if max_values is None else int(max_values)
        if n > cap:
            raise ResourceLimitError(
                f"{what}: {n:,} values, more than the cap of {cap:,} runs; give fewer values, "
                f"or raise the cap with --max-runs {n}"
            )
        if log:
            if lo <= 0 or hi <= 0:
                raise SweepError(f"{what}: a log range needs LO, HI > 0")
            vals = np.geomspace(lo, hi, n)
        else:
            vals = np.linspace(lo, hi, n)
        return name, tuple(float(v) for v in vals)
    items = [s for s in rest.split(",")]
    if any(not s.strip() for s in items):
        raise SweepError(f"{what}: expected comma-separated numbers, e.g. --grid {name}=1,2,4")
    return name, tuple(_number(s.strip(), what) for s in items)


def parse_random(spec: str, option: str = "--random") -> tuple[str, RandomRange]:
    """``"kp=0.5:5"`` → uniform in [0.5, 5]; ``"kp=0.5:5:log"`` → log-uniform."""
    name, rest = _split(spec, option, "kp=0.5:5 (or kp=0.5:5:log)")
    what = f"{option} {spec!r}"
    parts = rest.split(":")
    log = len(parts) == 3 and parts[2].strip() == "log"
    if not (len(parts) == 2 or log):
        raise SweepError(f"{what}: expected NAME=LO:HI or NAME=LO:HI:log, e.g. {option} {name}=0.5:5")
    lo, hi = _number(parts[0], what), _number(parts[1], what)
    if not lo < hi:
        raise SweepError(f"{what}: LO must be < HI")
    return name, RandomRange(lo, hi, log)


@dataclass
class SweepSpec:
    """A sweep (see the module docstring).  Checked on construction: unknown case or
    parameter names, k ≤ 0, duplicate values, a horizon that is not a whole number of
    steps or leaves no band window raise :class:`~mmdyn.exceptions.MmdynError` subclasses."""

    case: str
    grid: Mapping[str, Sequence[float]] = field(default_factory=dict)
    random: Mapping[str, RandomRange | Sequence[float]] = field(default_factory=dict)
    samples: int = 0
    seed: int = 0
    perturb: float = 0.0
    perturb_samples: int = 0
    perturb_seed: int | None = None
    perturb_dist: str = "uniform"
    perturb_target: str = "model"
    quick: bool = False
    t_final: float | None = None
    band_after: float | None = None
    saturate: bool = False
    noise: bool = False
    #: Cap on the number of runs (None: :data:`MAX_RUNS`); not part of the spec's JSON form.
    max_runs: int | None = None
    dt: float = field(init=False)

    def __post_init__(self) -> None:
        check_case(self.case)
        self.grid = {str(k): tuple(float(v) for v in vals) for k, vals in dict(self.grid).items()}
        self.random = {
            str(k): (v if isinstance(v, RandomRange) else RandomRange(*v)) for k, v in dict(self.random).items()
        }
        check_names(self.case, list(self.grid) + list(self.random))
        both = set(self.grid) & set(self.random)
        if both:
            raise SweepError(f"{sorted(both)} are both in the grid and random: give each parameter one way")
        for name, vals in self.grid.items():
            if not vals:
                raise SweepError(f"grid {name}: no values")
            if len(set(vals)) != len(vals):
                raise SweepError(f"grid {name}: duplicate values {list(vals)}; give each value once")
            for v in vals:
                _check_gain(self.case, name, v, "grid")
        for name, r in self.random.items():
            if not (math.isfinite(r.lo) and math.isfinite(r.hi) and r.lo < r.hi):
                raise SweepError(f"random {name}: need finite LO < HI, got {r.lo}:{r.hi}")
            _check_gain(self.case, name, r.lo, "random range")
        self.samples = int(self.samples)
        if self.random and self.samples < 1:
            raise SweepError("random parameters need a number of samples ≥ 1 (--samples N)")
        if self.samples and not self.random:
            raise SweepError("--samples without --random NAME=LO:HI: say which parameters to draw")
        self.seed = int(self.seed)
        self.perturb = float(self.perturb)
        if not (0.0 <= self.perturb < 1.0):
            raise SweepError(f"perturb = {self.perturb}: a relative error in [0, 1), e.g. 0.1 for ±10 %")
        self.perturb_samples = int(self.perturb_samples)
        if self.perturb > 0 and self.perturb_samples < 1:
            raise SweepError("a perturbation needs a number of samples ≥ 1 (--perturb-samples N)")
        if self.perturb == 0 and self.perturb_samples:
            raise SweepError("--perturb-samples without --perturb P: give the relative error, e.g. --perturb 0.1")
        check_run_count(
            run_count([len(v) for v in self.grid.values()], self.samples if self.random else 0, self.perturb_samples),
            self.max_runs,
        )  # before any draw or point is made
        self.perturb_seed = self.seed if self.perturb_seed is None else int(self.perturb_seed)
        if self.perturb_dist not in _DISTS:
            raise SweepError(f"perturb_dist {self.perturb_dist!r}: one of {', '.join(_DISTS)}")
        if self.perturb_target not in _TARGETS:
            raise SweepError(f"perturb_target {self.perturb_target!r}: one of {', '.join(_TARGETS)}")
        d = scenario_defaults(self.case, self.quick)
        self.dt = float(d["dt"])
        self.t_final = float(d["t_final"] if self.t_final is None else self.t_final)
        if not (math.isfinite(self.t_final) and self.t_final > 0):
            raise SweepError(f"t_final = {self.t_final} s must be > 0")
        n = round(self.t_final / self.dt)
        if n < 1 or abs(n * self.dt - self.t_final) > 1e-9 * max(1.0, self.t_final):
            raise SweepError(
                f"t_final = {self.t_final:g} s is not a whole number of steps of dt = {self.dt:g} s "
                f"(the {self.case} scenario's); e.g. --t-final {max(1, n) * self.dt:g}"
            )
        if self.band_after is None:
            self.band_after = float(d["t_conv"])
            if self.band_after >= self.t_final:
                raise SweepError(
                    f"the error band is measured after t_conv = {self.band_after:g} s, but the run ends at "
                    f"t_final = {self.t_final:g} s; give a longer --t-final or --band-after S < {self.t_final:g}"
                )
        self.band_after = float(self.band_after)
        if not (0 <= self.band_after < self.t_final):
            raise SweepError(f"band_after = {self.band_after:g} s must be in [0, t_final = {self.t_final:g} s)")
        self.saturate = bool(self.saturate)
        self.noise = bool(self.noise)
        self.quick = bool(self.quick)

    # ---------------------------------------------------------------- enumeration
    def gain_points(self) -> list[dict[str, float]]:
        """Every gain point (name → value), in order."""
        names = list(self.grid)
        grid = [dict(zip(names, combo)) for combo in itertools.product(*(self.grid[n] for n in names))]
        if not self.random:
            return grid
        rng = np.random.default_rng(self.seed)
        draws = [{n: r.draw(rng) for n, r in self.random.items()} for _ in range(self.samples)]
        return [dict(g, **d) for g in grid for d in draws]

    def perturbations(self) -> list[tuple[int | None, dict[str, float] | None]]:
        """``[(None, None)]`` (nominal) then ``(i, factors)`` for each sample."""
        out: list[tuple[int | None, dict[str, float] | None]] = [(None, None)]
        if self.perturb <= 0:
            return out
        bodies = body_names(self.case)
        if self.perturb_dist == "corners":
            from ..cases.perturb import perturbed_params

            robot = _robot(robot_name(self.case))
            for i in range(self.perturb_samples):
                out.append((i, dict(perturbed_params(robot, self.perturb, self.perturb_seed + i)[1])))
        else:
            for i in range(self.perturb_samples):
                rng = np.random.default_rng([self.perturb_seed, i])
                f = rng.uniform(1.0 - self.perturb, 1.0 + self.perturb, size=len(bodies))
                out.append((i, dict(zip(bodies, (float(x) for x in f)))))
        return out

    def points(self) -> list[Point]:
        """Every run of the sweep, in order (ids 0 … n-1)."""
        pert = self.perturbations()
        out = []
        for g in self.gain_points():
            for sample, factors in pert:
                out.append(Point(len(out), g, sample, factors))
        return out

    @property
    def swept(self) -> list[str]:
        """The gain names the sweep varies (grid, then random)."""
        return list(self.grid) + list(self.random)

    # ---------------------------------------------------------------- serialisation
    def to_dict(self) -> dict[str, Any]:
        """The JSON form (what the sidecar stores and ``--resume`` compares)."""
        return {
            "version": SPEC_VERSION, "case": self.case, "grid": {k: list(v) for k, v in self.grid.items()},
            "random": {k: [r.lo, r.hi, r.log] for k, r in self.random.items()}, "samples": self.samples,
            "seed": self.seed, "perturb": self.perturb, "perturb_samples": self.perturb_samples,
            "perturb_seed": self.perturb_seed, "perturb_dist": self.perturb_dist,
            "perturb_target": self.perturb_target, "quick": self.quick, "dt": self.dt, "t_final": self.t_final,
            "band_after": self.band_after, "saturate": self.saturate, "noise": self.noise,
        }  # fmt: skip

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SweepSpec:
        """The spec of a :meth:`to_dict` form (a sidecar's); :class:`~mmdyn.exceptions.SweepError` for
        another spec version."""
        if d.get("version") != SPEC_VERSION:
            raise SweepError(f"sweep spec version {d.get('version')!r}; this mmdyn reads version {SPEC_VERSION}")
        kw = {k: v for k, v in d.items() if k not in ("version", "dt")}
        kw["random"] = {k: RandomRange(*v) for k, v in d.get("random", {}).items()}
        kw.setdefault("max_runs", 2**62)  # a stored spec was accepted when it was written
        return cls(**kw)

    def differences(self, other: Mapping[str, Any]) -> list[str]:
        """Human-readable differences between this spec and another's JSON form."""
        mine = json.loads(json.dumps(self.to_dict()))
        theirs = json.loads(json.dumps(dict(other)))
        return [f"{k}: stored {theirs.get(k)!r}, given {mine.get(k)!r}"
                for k in sorted(set(mine) | set(theirs)) if mine.get(k) != theirs.get(k)]  # fmt: skip

    def describe(self) -> str:
        """One line: what is swept, how many runs."""

        def values(v: Sequence[float]) -> str:
            shown = [f"{x:.4g}" for x in v]
            return ", ".join(shown) if len(v) <= 8 else f"{', '.join(shown[:3])}, …, {shown[-1]} ({len(v)} values)"

        parts = [f"{n} ∈ [{values(v)}]" for n, v in self.grid.items()]
        parts += [f"{n} ~ {'log-' if r.log else ''}U[{r.lo:g}, {r.hi:g}]" for n, r in self.random.items()]
        if self.random:
            parts.append(f"{self.samples} draws (seed {self.seed})")
        if self.perturb:
            parts.append(
                f"±{self.perturb:.0%} {self.perturb_dist} masses/inertias of the {self.perturb_target} "
                f"× {self.perturb_samples} samples + nominal"
            )
        gains = "; ".join(parts) if parts else "the paper's gains"
        return (
            f"{self.case}: {gains}; t_final {self.t_final:g} s, band after {self.band_after:g} s, dt {self.dt:g} s"
            + (", saturated" if self.saturate else "")
            + (", noisy" if self.noise else "")
        )


def _check_gain(case: str, name: str, value: float, where: str) -> None:
    try:
        gains_for(case, {name: value})
    except GainError as exc:
        raise GainError(
            f"{where} {name} = {value:g} {parameters(case)[name].unit}: every gain must be finite "
            f"and > 0 (the stability analysis needs k > 0); give {name} positive values"
        ) from exc
