"""The one figure helper every plot of mmdyn uses: a matplotlib figure without pyplot
(:func:`new_figure`), written as PNG atomically (:func:`save_png`) at the resolution of
the enclosing :func:`resolution` block (default :data:`DPI`).

Shared by the cases' figures (:mod:`mmdyn.cases.figures`) and the sweep and tuning
plots (:mod:`mmdyn.sweep.plots`), which sit side by side on :mod:`mmdyn.cases`.
"""

from __future__ import annotations

import contextlib
import contextvars
import io as _io
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .. import io

__all__ = ["DPI", "resolution", "new_figure", "save_png"]

#: Resolution of every figure (quick runs too): at 110 dpi an 8 pt legend is 12 px tall.
DPI = 110
_DPI: contextvars.ContextVar[int] = contextvars.ContextVar("mmdyn_figure_dpi", default=DPI)


@contextlib.contextmanager
def resolution(dpi: int) -> Iterator[None]:
    """Figures written inside the block use ``dpi`` (default :data:`DPI`)."""
    token = _DPI.set(int(dpi))
    try:
        yield
    finally:
        _DPI.reset(token)


def new_figure(w: float, h: float) -> Any:
    """A ``w`` × ``h`` inch matplotlib figure (constrained layout, Agg canvas, no pyplot)."""
    from ..optional import require

    FigureCanvasAgg = require(
        "matplotlib.backends.backend_agg", feature="mmdyn's figures", extra="reproduce"
    ).FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Any, path: Path) -> Path:
    """Write ``fig`` to ``path`` as PNG (atomically, :func:`mmdyn.io.write_bytes`); returns the path."""
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI.get())
    return io.write_bytes(path, buf.getvalue())
