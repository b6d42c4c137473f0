"""Where a robot's files may come from: its own folder tree and its packages.

A robot description names other files — meshes, textures, included xacros, parameter
files.  Every one of them is untrusted input *and* may end up in what mmdyn writes (a
replay page carries its meshes and textures), so mmdyn reads such a file only from
inside an **allowed root**, after resolving symbolic links:

* the robot's **own root**: the ROS package that holds the description file (the nearest
  folder above it with a ``package.xml`` or ``manifest.xml``), else the file's own folder;
* the **packages** of its package folders (``package_dirs=`` / ``--package-dir``, with
  Pinocchio's meaning: folders whose sub-folders are packages; a package folder that is a
  package itself counts as one).

The package folders also include those a ROS environment names (:func:`environment_dirs`:
``ROS_PACKAGE_PATH``, ``AMENT_PREFIX_PATH``'s ``share/``).  The same index resolves
``$(find PKG)`` in a xacro (trusted or sandboxed) and ``package://PKG/...`` meshes.

A root is never the file system's root, a home folder or a folder above one, nor the
system's temporary folder: a description saved straight into ``~`` or ``/tmp`` has no own
root (move it into a folder of its own).  Below a root, no part of the path may start with
``.`` (``.ssh``, ``.git``, ``.env``): dot-files and dot-folders are refused.  A root
itself may lie under a dot-folder (a conda or pixi environment, ``~/.local``).

:class:`PackageIndex` holds the roots of one description; :meth:`PackageIndex.check`
is the one test every reader of a robot's files goes through.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..exceptions import DescriptionError

__all__ = [
    "FileOutsideRobotError",
    "PackageIndex",
    "forbidden_root",
    "own_root",
    "package_name",
    "environment_dirs",
    "MAX_SCAN_FOLDERS",
]

#: Most folders one package folder's scan visits (a ``ROS_PACKAGE_PATH`` of a whole
#: distribution stays bounded).
MAX_SCAN_FOLDERS = 20_000
#: How far above a description file its package's ``package.xml`` is looked for.
_MAX_UP = 8
_MARKERS = ("package.xml", "manifest.xml")
_IGNORE = ("COLCON_IGNORE", "CATKIN_IGNORE", "AMENT_IGNORE")


class FileOutsideRobotError(DescriptionError):
    """A file a robot description names lies outside the folders it may read from."""


def _homes() -> set[Path]:
    homes = set()
    for h in (os.environ.get("HOME"), os.path.expanduser("~")):
        if h:
            homes.add(Path(os.path.realpath(h)))
    try:
        import pwd

        homes.add(Path(os.path.realpath(pwd.getpwuid(os.getuid()).pw_dir)))
    except (ImportError, KeyError, OSError):
        pass
    return homes


def forbidden_root(folder: str | Path) -> str | None:
    """Why ``folder`` (resolved) cannot be an allowed root, or None if it can."""
    real = Path(os.path.realpath(folder))
    if real == Path(real.anchor):
        return "it is the root of the file system"
    for home in _homes():
        if real == home:
            return "it is a home folder"
        if home.is_relative_to(real):
            return f"it holds the home folder {home}"
    if real == Path(os.path.realpath(tempfile.gettempdir())):
        return "it is the system's temporary folder"
    return None


def package_name(folder: Path) -> str | None:
    """The ``<name>`` of the package in ``folder`` (its folder name if the manifest has
    none), or None if ``folder`` is not a package."""
    for marker in _MARKERS:
        manifest = folder / marker
        if manifest.is_file():
            try:
                root = ET.parse(manifest).getroot()
                name = (root.findtext("name") or "").strip()
            except (ET.ParseError, OSError):
                name = ""
            return name or folder.name
    return None


def own_root(description_file: str | Path) -> Path | None:
    """The robot's own root for ``description_file`` (see the module docstring), or None
    when that folder is not allowed as a root."""
    start = Path(os.path.realpath(description_file)).parent
    folder = start
    for _ in range(_MAX_UP):
        if forbidden_root(folder) is not None:
            break
        if package_name(folder) is not None:
            return folder
        if folder.parent == folder:
            break
        folder = folder.parent
    return None if forbidden_root(start) is not None else start


@dataclass
class PackageIndex:
    """The allowed roots of one robot description and its packages by name."""

    own: Path | None = None
    packages: dict[str, Path] = field(default_factory=dict)
    duplicates: list[tuple[str, Path, Path]] = field(default_factory=list)
    skipped: list[tuple[Path, str]] = field(default_factory=list)

    @classmethod
    def build(cls, description_file: str | Path | None, package_dirs: Iterable[str | Path] = ()) -> PackageIndex:
        """The index of ``description_file``'s own root and the packages under ``package_dirs``
        (scanned in the order given; a package found twice keeps its first folder)."""
        index = cls(own=own_root(description_file) if description_file is not None else None)
        for d in package_dirs:
            index._scan(Path(os.path.realpath(d)))
        return index

    def _add(self, name: str, folder: Path) -> None:
        if name in self.packages:
            if self.packages[name] != folder:
                self.duplicates.append((name, self.packages[name], folder))
            return
        self.packages[name] = folder

    def _scan(self, top: Path) -> None:
        why = forbidden_root(top)
        if why is not None:
            self.skipped.append((top, why))
            return
        if not top.is_dir():
            return
        name = package_name(top)
        if name is not None:
            self._add(name, top)
            return
        # Pinocchio's meaning: every sub-folder is a package (by its folder name) ...
        try:
            children = sorted(p for p in top.iterdir() if p.is_dir() and not p.name.startswith("."))
        except OSError:
            return
        children = [c for c in children if not any((c / m).exists() for m in _IGNORE)]
        for child in children:
            self._add(child.name, Path(os.path.realpath(child)))
        # ... and ROS's: packages below, found by their manifest's <name>
        visited = 0
        stack = list(reversed(children))
        while stack and visited < MAX_SCAN_FOLDERS:
            folder = stack.pop()
            visited += 1
            if any((folder / m).exists() for m in _IGNORE):
                continue
            name = package_name(folder)
            if name is not None:
                if name != folder.name:
                    self._add(name, Path(os.path.realpath(folder)))
                continue  # scanning stops at a package
            try:
                subs = sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))
            except OSError:
                continue
            stack.extend(reversed(subs))

    def roots(self) -> list[Path]:
        """Every allowed root: the own root first, then the packages' folders."""
        out = [self.own] if self.own is not None else []
        return list(dict.fromkeys([*out, *self.packages.values()]))

    def find(self, package: str) -> Path | None:
        """The folder of ``package``, or None."""
        return self.packages.get(package)

    def root_of(self, path: str | Path) -> tuple[Path, Path] | None:
        """``(root, path relative to it)`` of the first allowed root that holds ``path``
        (resolved) with no dot-named part below it, or None."""
        real = Path(os.path.realpath(path))
        for root in self.roots():
            if real.is_relative_to(root):
                rel = real.relative_to(root)
                if not any(part.startswith(".") for part in rel.parts):
                    return root, rel
        return None

    def check(self, path: str | Path, what: str) -> Path:
        """``path`` resolved, if it lies inside an allowed root; else
        :class:`FileOutsideRobotError` naming ``what`` (e.g. "the visual mesh 'x.stl' of
        link 'base'"), where it leads and the fix."""
        real = Path(os.path.realpath(path))
        if self.root_of(real) is not None:
            return real
        roots = self.roots()
        inside = [r for r in roots if real.is_relative_to(r)]
        if inside:
            reason = f"{real} is a dot-file or lies in a dot-folder of {inside[0]}"
        else:
            reason = f"it leads to {real}, outside the robot's folders ({', '.join(map(str, roots)) or 'none'})"
        hint = ""
        if self.own is None:
            hint = (
                " (the description file lies in a folder that cannot be a robot's own: a home folder, "
                "the temporary folder or above; move the robot into a folder of its own)"
            )
        raise FileOutsideRobotError(
            f"{what}: {reason}{hint}. mmdyn reads a robot's files only from its own package or "
            f"folder and its --package-dir packages, never through links out of them nor from "
            f"dot-files; copy the file into the robot's package, or pass its package's parent "
            f"folder with package_dirs= (--package-dir)"
        )


def environment_dirs() -> list[Path]:
    """The package folders a ROS environment names, when set: every ``ROS_PACKAGE_PATH``
    entry (ROS 1) and every ``AMENT_PREFIX_PATH`` prefix's ``share/`` (ROS 2: ``share/<pkg>``),
    in that order; they join the folders given (after them)."""
    out: list[Path] = []
    for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if d:
            out.append(Path(d))
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix and (Path(prefix) / "share").is_dir():
            out.append(Path(prefix) / "share")
    return out
