"""Optional dependencies: which extra installs what, and one clear error when one is missing.

mmdyn's core (description → dynamics → reduction → robot: :func:`mmdyn.load`,
``robot.reduced``, ``robot.eta_dot``, ``mmdyn info``) needs only Pinocchio, numpy, PyYAML
and xacro.  Every other feature imports its packages through :func:`require`, which turns
a missing package into a :class:`~mmdyn.exceptions.MissingDependencyError` naming the extra
to install — one line and exit status 2 on the command line::

    mmdyn validate needs sympy and mujoco: pip install 'mmdyn[validate]'

The extras themselves are defined in ``pyproject.toml`` (docs/getting-started.md, "Install").
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Iterable
from types import ModuleType

from .exceptions import MissingDependencyError

__all__ = ["PACKAGES", "available", "check_command", "command_needs", "require"]

#: Import name -> the name pip installs it by (where they differ).
PACKAGES = {
    "example_robot_data": "example-robot-data-loaders",
    "distributed": "distributed",
    "yaml": "pyyaml",
    "pinocchio": "pin",
}


def available(module: str) -> bool:
    """Whether ``module`` can be imported (without importing it; an entry of None in
    :data:`sys.modules`, as tests set to hide a package, counts as absent)."""
    import sys

    if module in sys.modules:
        return sys.modules[module] is not None
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def _names(packages: list[str]) -> str:
    return packages[0] if len(packages) == 1 else ", ".join(packages[:-1]) + " and " + packages[-1]


def require(modules: str | Iterable[str], *, feature: str, extra: str) -> ModuleType:
    """Import every module of ``modules`` (a name or several), or raise one
    :class:`~mmdyn.exceptions.MissingDependencyError` that names the missing packages and
    the extra that installs them: ``"{feature} needs {packages}: pip install 'mmdyn[{extra}]'"``.

    Returns the first module (``sp = require("sympy", feature=..., extra="validate")``).
    """
    names = [modules] if isinstance(modules, str) else list(modules)
    loaded: list[ModuleType] = []
    missing: list[str] = []
    for name in names:
        try:
            loaded.append(importlib.import_module(name))
        except ImportError:
            pkg = PACKAGES.get(name.split(".")[0], name.split(".")[0])
            if pkg not in missing:
                missing.append(pkg)
    if missing:
        raise MissingDependencyError(f"{feature} needs {_names(missing)}: pip install 'mmdyn[{extra}]'")
    return loaded[0]


def command_needs(command: str, args: object = None) -> tuple[str, list[str], str] | None:
    """What CLI subcommand ``command`` (with parsed ``args``) imports beyond the core:
    ``(feature, modules, extra)``, or None for a core command (``info``, ``robots``).
    :func:`mmdyn.cli.main` checks it before the command starts, so a missing package is
    one line before any work, not a traceback halfway through a run."""

    def flag(name: str) -> bool:
        return bool(getattr(args, name, False))

    if command == "validate":
        modules = [m for m, skip in (("sympy", flag("no_symbolic")), ("mujoco", flag("no_engine"))) if not skip]
        return "mmdyn validate", modules + ["scipy"] + ([] if flag("no_progress") else ["tqdm"]), "validate"
    if command == "reproduce":  # figures, the solve_ivp runs, progress bars, the offline 3D replay
        return "mmdyn reproduce", ["matplotlib", "scipy", "tqdm", "meshcat"], "reproduce"
    if command in ("sweep", "tune"):  # reproduce's cases, plots, differential evolution; Dask unless --in-process
        dask = [] if flag("in_process") else ["dask", "distributed"]
        return f"mmdyn {command}", ["scipy", "tqdm", "matplotlib"] + dask, "cluster"
    if command == "bench":
        return "mmdyn bench", ["scipy", "numba"], "sim"
    if command == "view":
        return "mmdyn view", ["meshcat"], "viz"
    if command == "mpc":  # crocoddyl's solver, plus reproduce's figures, replays and metrics
        return "mmdyn mpc", ["crocoddyl", "matplotlib", "scipy", "tqdm", "meshcat"], "ocp,reproduce"
    if command == "track":  # figures, the progress bar; the replay only if meshcat is there
        return "mmdyn track", ["matplotlib"] + ([] if flag("no_progress") else ["tqdm"]), "reproduce"
    return None


def check_command(command: str, args: object = None) -> None:
    """Raise :class:`~mmdyn.exceptions.MissingDependencyError` if ``command`` needs a
    package that is not installed (:func:`command_needs`); import nothing otherwise heavy
    (each package is only looked up)."""
    needs = command_needs(command, args)
    if needs is None:
        return
    feature, modules, extra = needs
    missing: list[str] = []
    for name in modules:
        if not available(name):
            pkg = PACKAGES.get(name, name)
            if pkg not in missing:
                missing.append(pkg)
    if missing:
        raise MissingDependencyError(f"{feature} needs {_names(missing)}: pip install 'mmdyn[{extra}]'")
