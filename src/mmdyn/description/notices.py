"""What the description layer's readers share: :class:`MmdynWarning`, :func:`warn_user`
(a warning pointing at the user's line), and :func:`urdf_dir` (mmdyn's own robot files).

It imports nothing of the layer, so every module of it (``urdf``, ``robots``, ...) may use
these without an import cycle.
"""

from __future__ import annotations

import os
import sys
import warnings
from importlib import resources
from pathlib import Path
from types import FrameType

from ..exceptions import DescriptionError

__all__ = ["MmdynWarning", "warn_user", "urdf_dir"]


class MmdynWarning(UserWarning):
    """Something the user should know, that does not stop the computation."""


_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def warn_user(message: str, category: type[Warning] = MmdynWarning) -> None:
    """``warnings.warn`` pointing at the first caller outside mmdyn (the user's line)."""
    level = 2
    frame: FrameType | None = sys._getframe(1)
    while frame is not None and frame.f_code.co_filename.startswith(_PACKAGE_DIR + os.sep):
        frame = frame.f_back
        level += 1
    warnings.warn(message, category, stacklevel=level)


def urdf_dir() -> Path:
    """The folder holding the built-in xacro and parameter files.

    Installed wheels carry it as ``mmdyn/urdf``; a source checkout has it at the top level.
    """
    packaged = Path(str(resources.files("mmdyn"))) / "urdf"
    if (packaged / "diff.urdf.xacro").is_file():
        return packaged
    checkout = Path(__file__).resolve().parents[3] / "urdf"
    if (checkout / "diff.urdf.xacro").is_file():
        return checkout
    raise DescriptionError(
        f"cannot find mmdyn's urdf/ folder (looked in {packaged} and {checkout}); "
        f"reinstall mmdyn with 'pip install .' from the repository root"
    )
