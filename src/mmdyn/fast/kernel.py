"""The ``@kernel`` decorator every compiled function of :mod:`mmdyn.fast` uses.

numba is an extra (``mmdyn[fast]``): without it :data:`HAVE_NUMBA` is False, the kernels stay
plain (uncalled) Python functions and :func:`mmdyn.fast.compile` answers None, so the reduced
dynamics take their numpy path.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

from .cache import ensure_fresh

__all__ = ["HAVE_NUMBA", "entry", "kernel", "on_first_compile"]

try:  # numba is an extra (mmdyn[fast]); without it ReducedDynamics takes its numpy path
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # the core install: the kernels stay plain (uncalled) Python functions
    HAVE_NUMBA = False

    def njit(*args: Any, **kwargs: Any) -> Any:  # type: ignore[no-redef]
        return (lambda f: f) if not args or not callable(args[0]) else args[0]


def kernel(fn: Callable[..., Any] | None = None, *, inline: bool = False) -> Any:
    """Compile ``fn`` as one of mmdyn's kernels: cached next to the package (a fresh install
    compiles on first use), and numpy's error model (no Python-style zero-division checks:
    a zero pivot is tested explicitly where it matters, the rest propagates inf/NaN, which the
    divergence checks catch).  ``inline=True`` (``@kernel(inline=True)``): inlined into its
    callers at compile time — for the small helpers that make views, whose results would
    otherwise cost reference counting at every call.  Every module that uses it must be
    listed in :data:`mmdyn.fast.cache.KERNEL_MODULES` (a test checks)."""
    if fn is None:
        return lambda f: kernel(f, inline=inline)
    ensure_fresh()  # numba's cache does not notice a changed kernel in another module
    return njit(cache=True, error_model="numpy", inline="always" if inline else "never")(fn)


def entry(fn: Any, *args: Any) -> Any:
    """``fn``'s compiled entry point for the types of ``args`` (compiled or loaded from the
    cache now), or ``fn`` itself without numba or when numba cannot say.

    A call through numba's dispatcher resolves every argument's type first (≈ 100 ns per
    array argument); the entry point skips that, so it is only for a hot loop whose
    arguments keep exactly these types (dtype, dimensions, layout) on every call — the
    caller resolves it from the arguments of its first call.  The same machine code runs.
    """
    if not HAVE_NUMBA:
        return fn
    try:
        from numba import typeof

        return fn.compile(tuple(typeof(a) for a in args))
    except Exception:  # noqa: BLE001 — the dispatcher always works
        return fn


@contextlib.contextmanager
def on_first_compile(callback: Callable[[], None]) -> Iterator[None]:
    """Call ``callback()`` once, when numba starts its first compilation inside the ``with``
    block (never if nothing compiles).  It listens to numba's ``numba:compile`` event, which
    numba raises only when it compiles — a kernel loaded from the on-disk cache raises none.
    Without numba the block just runs."""
    if not HAVE_NUMBA:
        yield
        return
    from numba.core import event

    class _Once(event.Listener):  # type: ignore[misc]
        called = False

        def on_start(self, ev: event.Event) -> None:
            if not self.called:
                self.called = True
                callback()

        def on_end(self, ev: event.Event) -> None:
            pass

    with event.install_listener("numba:compile", _Once()):
        yield
