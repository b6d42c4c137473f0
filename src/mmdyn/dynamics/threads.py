"""Per-thread state: what a robot's public calls write into (Pinocchio ``Data``, work buffers,
the compiled path's memo) exists once per thread, so one robot can be called from many threads.

The calls hold the GIL throughout (Pinocchio's bindings and mmdyn's numba kernels do not
release it), so threads make them safe, not faster: for parallel work use processes (Dask:
``dask worker --nthreads 1 --nworkers -1``).  A lock around each call was the alternative: on
``robot.eta_dot`` it cost 0.35–0.6 µs a call against 0.05–0.1 µs for the thread-local lookup
(paired medians against the unprotected call; ``mmdyn bench`` reports the latter).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Generic, TypeVar

__all__ = ["PerThread", "Shared"]

T = TypeVar("T")


class PerThread(threading.local, Generic[T]):
    """``holder.value``: ``make()``, built lazily in each thread at its first access there
    (``threading.local`` runs ``__init__`` once per thread) and dropped with the thread.

    Pickling or deep-copying gives a fresh holder with the same ``make`` (whose values are then
    built anew: per-thread state is scratch, never part of an object's value)."""

    def __init__(self, make: Callable[[], T]) -> None:
        self.make = make
        self.value: T = make()

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.make,))


class Shared(Generic[T]):
    """:class:`PerThread`'s interface with ONE ``value`` for all threads — not thread-safe: the
    unprotected baseline ``mmdyn bench`` times the thread safety against
    (:meth:`mmdyn.fast.Compiled.unshared`)."""

    __slots__ = ("make", "value")

    def __init__(self, make: Callable[[], T]) -> None:
        self.make = make
        self.value: T = make()
