r"""Sums of sinusoids with exact derivatives of any order.

A :class:`Harmonic` is

.. math:: f(t) = c + \sum_i a_i \sin(\omega_i t + \varphi_i),
          \qquad f^{(k)}(t) = \sum_i a_i \omega_i^k \sin(\omega_i t + \varphi_i + k\pi/2),

which covers every reference of the omni paper (39)-(44), the diff paper's circle (33),
Lissajous figure (35) and end-effector references (36)-(37).  Units are whatever the
signal's are (m, rad) per second\ :sup:`k` for the k-th derivative; ``t`` in s,
``ω`` in rad/s, phases in rad.  Every method takes a scalar ``t`` or an array of times.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..exceptions import TrajectoryError

__all__ = ["Harmonic", "HarmonicBank", "stack"]


@dataclass(frozen=True)
class Harmonic:
    """``offset + Σ amplitude·sin(omega·t + phase)``; ``terms`` = ((amplitude, omega, phase), ...)."""

    offset: float = 0.0
    terms: tuple[tuple[float, float, float], ...] = ()

    def __post_init__(self) -> None:
        terms = tuple((float(a), float(w), float(p)) for a, w, p in self.terms)
        if not np.isfinite([self.offset, *np.ravel(terms)]).all():
            raise TrajectoryError(
                f"Harmonic: offset and terms (amplitude, omega, phase) must be finite, got "
                f"offset = {self.offset!r}, terms = {terms!r}"
            )
        object.__setattr__(self, "offset", float(self.offset))
        object.__setattr__(self, "terms", terms)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def constant(cls, value: float) -> Harmonic:
        """The constant signal ``value`` (no terms)."""
        return cls(offset=value)

    @classmethod
    def sin(cls, amplitude: float, omega: float, phase: float = 0.0, offset: float = 0.0) -> Harmonic:
        """``offset + amplitude·sin(omega·t + phase)``."""
        return cls(offset=offset, terms=((amplitude, omega, phase),))

    @classmethod
    def cos(cls, amplitude: float, omega: float, phase: float = 0.0, offset: float = 0.0) -> Harmonic:
        """``offset + amplitude·cos(omega·t + phase)`` (= a sine shifted by π/2)."""
        return cls(offset=offset, terms=((amplitude, omega, phase + np.pi / 2),))

    def __add__(self, other: Harmonic | float) -> Harmonic:
        if isinstance(other, Harmonic):
            return Harmonic(self.offset + other.offset, self.terms + other.terms)
        return Harmonic(self.offset + float(other), self.terms)

    __radd__ = __add__

    # ------------------------------------------------------------------ evaluation
    def __call__(self, t: ArrayLike, order: int = 0) -> np.ndarray:
        """The ``order``-th time derivative at ``t`` (scalar or array)."""
        if order < 0:
            raise TrajectoryError(f"derivative order must be >= 0, got {order}; pass order=0 (value), 1, 2, ...")
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, self.offset if order == 0 else 0.0)
        for a, w, p in self.terms:
            out = out + a * w**order * np.sin(w * t + p + order * np.pi / 2)
        return out

    def derivatives(self, t: ArrayLike, order: int) -> list[np.ndarray]:
        """``[f, f', ..., f^(order)]`` at ``t``."""
        return [self(t, k) for k in range(order + 1)]

    def bounds(self) -> tuple[float, float]:
        """A guaranteed range ``offset ∓ Σ|a_i|`` (exact for one term)."""
        s = float(sum(abs(a) for a, _, _ in self.terms))
        return self.offset - s, self.offset + s


class HarmonicBank:
    """A vector of :class:`Harmonic` signals evaluated together (one numpy pass per call).

    ``bank(t, order)`` returns ``[F, F', ..., F^(order)]``, each of shape ``t.shape + (n,)``,
    the same numbers as evaluating each signal on its own.
    """

    def __init__(self, signals: Iterable[Harmonic]) -> None:
        self.signals = tuple(signals)
        n = len(self.signals)
        terms = [(i, a, w, p) for i, sig in enumerate(self.signals) for a, w, p in sig.terms]
        self.n = n
        self.offsets = np.array([sig.offset for sig in self.signals], dtype=float)
        self._amp = np.array([a for _, a, _, _ in terms], dtype=float)
        self._omega = np.array([w for _, _, w, _ in terms], dtype=float)
        self._phase = np.array([p for _, _, _, p in terms], dtype=float)
        self._owner = np.zeros((len(terms), n))  # term -> signal assignment
        for k, (i, _, _, _) in enumerate(terms):
            self._owner[k, i] = 1.0

    def __call__(self, t: ArrayLike, order: int) -> list[np.ndarray]:
        t = np.asarray(t, dtype=float)
        angle = t[..., None] * self._omega + self._phase
        out = []
        for k in range(order + 1):
            vals = (self._amp * self._omega**k) * np.sin(angle + k * np.pi / 2)
            f = vals @ self._owner
            out.append(f + self.offsets if k == 0 else f)
        return out


def stack(signals: Iterable[Harmonic], t: ArrayLike, order: int) -> list[np.ndarray]:
    """``[F, F', ..., F^(order)]`` of a vector of signals, each of shape ``t.shape + (n,)``."""
    return HarmonicBank(signals)(t, order)
