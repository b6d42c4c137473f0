"""What a base kind is, and the registry every other module reads.

A base kind (differential, skid, omni, mecanum, …) is one class derived from
:class:`BaseKind`, in a file of its own in this package, registered with
:func:`register`.  The class says everything mmdyn needs to know of the kind:

* its ``name``, ``aliases`` and a one-line ``summary`` (:data:`mmdyn.BASE_KINDS`);
* how it is **detected** when ``base=`` is not given: ``wheel_count`` (two wheels: a
  differential base, three: omni) and ``name_hints`` (four or more wheels whose joint or
  link names say "mecanum"/"omni");
* its **options** (instance attributes, ``None`` when not given): ``velocity_frame``
  (holonomic kinds), ``roller_angle_deg`` (Swedish wheels), ``icr_offset`` (skid), checked
  by :meth:`BaseKind.velocity_map` with one message each;
* its **velocity map** (:meth:`BaseKind.velocity_map`: the base rows of S(q));
* whether it is holonomic (``law``: the family of control laws that applies);
* what ``info`` says about it (:meth:`BaseKind.describe`).

``base=`` takes a name (``"skid"``) or an instance with its options
(``base=Skid(icr_offset=0.1)``); :func:`make` turns either into an instance.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

from ..exceptions import BaseDetectionError, MmdynError

__all__ = ["BaseKind", "register", "kinds", "kind_class", "make", "names", "summaries", "hint", "detect"]

#: name or alias → class; the classes in their ``order`` (the order of :func:`names`)
_REGISTRY: dict[str, type[BaseKind]] = {}
_KINDS: list[type[BaseKind]] = []


class BaseKind:
    """A kind of wheeled (or wheel-less) base; subclasses set the class attributes and
    implement :meth:`_map` (see the module docstring)."""

    #: the kind's name (``base=NAME``, ``<mmdyn:base type=NAME>``)
    name: ClassVar[str] = ""
    #: other names ``base=`` accepts for it
    aliases: ClassVar[tuple[str, ...]] = ()
    #: one line: what the kind needs and its reduced base velocities η_b
    summary: ClassVar[str] = ""
    #: where the kind stands in listings (``BASE_KINDS``, ``--base``, messages): lowest first
    order: ClassVar[int] = 1000
    #: the family of control laws that applies: ``"holonomic"`` or ``"leader-follower"``
    law: ClassVar[str] = "holonomic"
    #: a base with wheels (False: the planar joint is driven directly)
    wheeled: ClassVar[bool] = True
    #: detection: the number of wheels that makes this kind the default, if any
    wheel_count: ClassVar[int | None] = None
    #: detection: words in the wheels' joint or link names that name this kind (4+ wheels),
    #: tried in ``hint_order`` (lowest first: "mecanum" before "omni")
    name_hints: ClassVar[tuple[str, ...]] = ()
    hint_order: ClassVar[int] = 100
    #: options the kind takes
    takes_roller_angles: ClassVar[bool] = False
    takes_icr_offset: ClassVar[bool] = False
    #: actuators of the base itself (planar: its body-frame force and torque), before the joints'
    base_actuators: ClassVar[tuple[str, ...]] = ()
    #: the constraint forces do no work along the admissible motions S (d'Alembert: rolling
    #: without slipping), so ``P τ = Sᵀ Y(q, Sη, Sη̇ + Ṡη) π`` holds and the inertial
    #: parameters can be identified from joint encoders and torques
    #: (:mod:`mmdyn.identification`); False where the model's constraint forces do work
    #: (skid steering: the turning torque is tyre slip)
    workless_constraints: ClassVar[bool] = True

    def __init__(
        self,
        *,
        velocity_frame: str | None = None,
        roller_angle_deg: float | Mapping[str, float] | None = None,
        icr_offset: float | None = None,
    ) -> None:
        self.velocity_frame = velocity_frame
        self.roller_angle_deg = roller_angle_deg
        self.icr_offset = icr_offset

    @property
    def holonomic(self) -> bool:
        """Whether the base can move in any planar direction (η_b = [ẋ, ẏ, θ̇])."""
        return self.law == "holonomic"

    def with_options(self, **options: Any) -> BaseKind:
        """A copy with the options that are None here filled from ``options`` (None values skipped)."""
        mine: dict[str, Any] = {"velocity_frame": self.velocity_frame, "roller_angle_deg": self.roller_angle_deg}
        mine["icr_offset"] = self.icr_offset
        for key, value in options.items():
            if mine.get(key) is None and value is not None:
                mine[key] = value
        return type(self)(**mine)

    # ------------------------------------------------------------------ the velocity map
    def wheel_mounts(self, model: Any) -> tuple[int, ...]:
        """Ids of joints on the base body that this kind's wheels may hang from (steered
        kinds: their steer joints); none for wheels on the base body itself."""
        return ()

    def velocity_map(self, wheels: Sequence[Any], spec: Any = None, *, model: Any = None) -> Any:
        """The base's velocity map (:mod:`mmdyn.reduction.wheels`) for ``wheels``; options
        not given are taken from ``spec`` (the description's ``<mmdyn:base>``), then checked.
        ``model`` (the Pinocchio model) is for kinds whose map reads more than the wheels."""
        roller, icr = self.roller_angle_deg, self.icr_offset
        if roller is None and spec is not None and spec.roller_angles_deg:
            roller = (
                dict(zip(spec.wheels, spec.roller_angles_deg))
                if len(spec.roller_angles_deg) > 1
                else spec.roller_angles_deg[0]
            )
        if icr is None and spec is not None and spec.icr_offset is not None:
            icr = spec.icr_offset
        if roller is not None and not self.takes_roller_angles:
            raise BaseDetectionError(
                f"roller_angle_deg applies to Swedish wheels (base='swedish', 'mecanum'); this base is {self.name!r}"
            )
        if icr is not None and not self.takes_icr_offset:
            raise BaseDetectionError(
                f"icr_offset applies to skid-steered bases (base='skid'); this base is {self.name!r}"
            )
        frame = self.velocity_frame
        if self.law == "leader-follower":
            if frame not in (None, "body"):
                raise MmdynError(
                    f"base_velocity={frame!r}: a {self.name} base's reduced velocities are "
                    f"[v, ω] (forward speed, yaw rate); base_velocity applies to omni and the other "
                    f"holonomic bases (mecanum, swedish, planar)"
                )
        elif frame not in (None, "world", "body"):
            raise MmdynError(f"base_velocity must be 'world' or 'body', got {frame!r}")
        return self._map(wheels, roller=roller, icr_offset=icr, frame=frame or "world")

    def _map(self, wheels: Sequence[Any], *, roller: Any, icr_offset: float | None, frame: str) -> Any:
        raise MmdynError(f"base kind {self.name!r} ({type(self).__name__}) defines no velocity map (_map)")

    # ------------------------------------------------------------------ presentation
    def describe(self, base_map: Any) -> dict[str, Any]:
        """What ``info`` says about the base beyond its kind and wheels."""
        return {}

    def wheel_role(self, base_map: Any, joint: str) -> str:
        """What ``info`` says a wheel joint of this base does."""
        return "wheel (follows η)"

    def __repr__(self) -> str:
        opts = [
            f"{k}={v!r}"
            for k, v in (
                ("velocity_frame", self.velocity_frame),
                ("roller_angle_deg", self.roller_angle_deg),
                ("icr_offset", self.icr_offset),
            )
            if v is not None
        ]
        return f"{type(self).__name__}({', '.join(opts)})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and repr(other) == repr(self)

    def __hash__(self) -> int:
        return hash(repr(self))


def register(cls: type[BaseKind]) -> type[BaseKind]:
    """Add a base kind to the registry (a class decorator); its name and aliases must be new."""
    if not cls.name:
        raise MmdynError(f"{cls.__name__}: a base kind needs a name")
    for key in (cls.name, *cls.aliases):
        if key in _REGISTRY and _REGISTRY[key] is not cls:
            raise MmdynError(f"base kind name {key!r} is taken by {_REGISTRY[key].__name__}")
        _REGISTRY[key] = cls
    if cls not in _KINDS:
        _KINDS.append(cls)
        _KINDS.sort(key=lambda c: (c.order, c.name))
    return cls


def kinds() -> tuple[type[BaseKind], ...]:
    """The registered kinds, in their ``order``."""
    return tuple(_KINDS)


def names() -> tuple[str, ...]:
    """The registered kinds' names, in their ``order``."""
    return tuple(k.name for k in _KINDS)


def summaries() -> dict[str, str]:
    """``{name: summary}`` of every kind (:data:`mmdyn.BASE_KINDS`)."""
    return {k.name: k.summary for k in _KINDS}


def hint() -> str:
    """The kinds' names, quoted, for messages."""
    return ", ".join(f"{n!r}" for n in names())


def kind_class(name: str) -> type[BaseKind] | None:
    """The class registered under ``name`` (a name or an alias), or None."""
    return _REGISTRY.get(name)


def make(base: str | BaseKind | None, **options: Any) -> BaseKind | None:
    """``base=`` as an instance: a name (or alias) with ``options``, or an instance (its
    own options win; the others fill the ones it leaves at None); None stays None."""
    if base is None:
        return None
    if isinstance(base, BaseKind):
        return base.with_options(**options)
    cls = _REGISTRY.get(base) if isinstance(base, str) else None
    if cls is None:
        raise BaseDetectionError(
            f"base={base!r} is not a base kind; use one of {hint()} (or 'diff'); on the command line: --base KIND"
        )
    return cls(**{k: v for k, v in options.items() if v is not None})


def geometry_hint(axles: Sequence[tuple[Any, Any]]) -> str:
    """The kinds that fit wheels at these ``(centre, axle)`` (base frame; axles horizontal),
    as a sentence for messages ("" when there is nothing to say): parallel axles with k
    wheels on each side → 'skid' (or 'mecanum', whose wheels look the same), axles that are
    not parallel → 'omni' / 'swedish' (omniwheels, X-drives)."""
    import numpy as np

    if len(axles) < 3:
        return ""
    pos = np.array([[float(p[0]), float(p[1])] for p, _ in axles])
    ax = np.array([[float(a[0]), float(a[1])] for _, a in axles])
    ax /= np.linalg.norm(ax, axis=1)[:, None]
    a0 = ax[0]
    if all(abs(a0[0] * a[1] - a0[1] * a[0]) < 1e-3 for a in ax):
        side = (pos - pos.mean(axis=0)) @ a0
        left, right = int(np.sum(side > 1e-6)), int(np.sum(side < -1e-6))
        if left == right and left + right == len(axles):
            mecanum = " or base='mecanum' (mecanum wheels: their axles look the same)" if len(axles) % 2 == 0 else ""
            return f"their axles are parallel with {left} wheels on each side: base='skid' (standard wheels){mecanum}"
        return f"their axles are parallel but the wheels are not as many on each side ({left} and {right})"
    angles = ", ".join(f"{np.degrees(np.arctan2(a[1], a[0])):.0f}°" for a in ax)
    return (
        f"their axles are not parallel (at {angles} to the base x axis): omniwheels, base='omni' (rollers at 90°) "
        f"or base='swedish' with roller_angle_deg=..."
    )


def detect(
    n_wheels: int,
    words: str,
    source: str,
    wheel_names: Sequence[str],
    axles: Sequence[tuple[Any, Any]] = (),
) -> tuple[type[BaseKind], str]:
    """The kind of a base with ``n_wheels`` wheels whose joint and link names are ``words``
    (lower case), and how it was decided; :class:`BaseDetectionError` if nothing says
    (suggesting, from the wheels' ``(centre, axle)`` ``axles``, the kinds that fit them:
    :func:`geometry_hint`)."""
    for k in _KINDS:
        if k.wheel_count is not None and k.wheel_count == n_wheels:
            return k, f"kind: {n_wheels} wheels → {k.name}"
    if n_wheels >= 4:
        for k in sorted(_KINDS, key=lambda c: c.hint_order):
            for word in k.name_hints:
                if word in words:
                    return k, f"kind: 4+ wheels named {word!r} → {k.name}" + (" (X)" if k.name == "mecanum" else "")
        fits = geometry_hint(axles)
        raise BaseDetectionError(
            f"{source}: {n_wheels} wheel joints {list(wheel_names)}: the description does not say "
            f"which kind of base this is (skid-steer, mecanum, omni ...){'; ' + fits if fits else ''}. Pass base=KIND "
            f"(on the command line --base KIND), one of {hint()}, or declare "
            f"<mmdyn:base type=KIND wheels=...> in the URDF; if some of them are not wheels, "
            f"name the wheels with wheel_joints=[...] (--wheel-joints)"
        )
    raise BaseDetectionError(
        f"cannot tell the base type from {n_wheels} wheel(s) {list(wheel_names)}; pass base=KIND "
        f"(--base KIND), one of {hint()}"
    )
