"""Optional dependencies of :mod:`mmdyn.viz`, imported only when a viewer is made.

``meshcat`` (and Pinocchio's ``MeshcatVisualizer``, which needs it) are imported by
:func:`require_meshcat`, never at import time, so ``import mmdyn.viz`` and
``mmdyn --help`` work without them.  A missing package is a
:class:`MissingDependencyError` (an :class:`~mmdyn.MmdynError`) that says what to install.
"""

from __future__ import annotations

import importlib
from types import SimpleNamespace

from ..exceptions import MissingDependencyError

__all__ = ["MESHCAT_REQUIREMENT", "MissingDependencyError", "require_meshcat"]

#: The meshcat release mmdyn's viewer is written and tested against.
MESHCAT_REQUIREMENT = "meshcat==0.3.2"


def require_meshcat() -> SimpleNamespace:
    """Import meshcat and Pinocchio's meshcat visualizer, or raise an install hint.

    Returns a namespace with ``meshcat``, ``geometry`` (``meshcat.geometry``),
    ``animation`` (``meshcat.animation``), ``commands``, ``umsgpack``, ``tree``
    (``meshcat.servers.tree``) and ``MeshcatVisualizer``.
    """
    try:
        meshcat = importlib.import_module("meshcat")
        geometry = importlib.import_module("meshcat.geometry")
        animation = importlib.import_module("meshcat.animation")
        commands = importlib.import_module("meshcat.commands")
        tree = importlib.import_module("meshcat.servers.tree")
        umsgpack = importlib.import_module("umsgpack")
    except ImportError as exc:
        missing = getattr(exc, "name", None) or "meshcat"
        raise MissingDependencyError(
            f"the meshcat viewer needs the 'meshcat' package ({missing!r} cannot be imported: {exc}). "
            f"Install it with: pip install 'mmdyn[viz]' (or: pip install {MESHCAT_REQUIREMENT})"
        ) from None
    try:
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:  # pragma: no cover - pinocchio always ships it
        raise MissingDependencyError(
            f"Pinocchio's MeshcatVisualizer cannot be imported ({exc}); reinstall pin==4.1.0 and "
            f"pip install {MESHCAT_REQUIREMENT}"
        ) from None
    return SimpleNamespace(
        meshcat=meshcat,
        geometry=geometry,
        animation=animation,
        commands=commands,
        tree=tree,
        umsgpack=umsgpack,
        MeshcatVisualizer=MeshcatVisualizer,
    )
