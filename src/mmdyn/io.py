"""Atomic result files, and output folders that never lose the user's data.

Each writer writes to a temporary file in the destination folder, flushes it to disk and
renames it over the destination (``os.replace`` is atomic on POSIX and Windows).  If
anything fails, the temporary file is removed and the destination is left as it was.

:class:`OutputFolder` is how a command writes a folder (``reproduce``, ``sweep``,
``tune``, ``validate``):

* the path is checked before any work (:func:`check_output_dir`): a file, a path under a
  file, or a folder that cannot be created or written is an
  :class:`~mmdyn.exceptions.OutputPathError` naming it;
* one writer per folder: :class:`FolderLock`, an exclusive ``flock`` on
  ``DIR/.mmdyn.lock`` (released when the process ends, however it ends); a second writer
  gets :class:`~mmdyn.exceptions.FolderBusyError` naming the pid of the first;
* a manifest, ``DIR/.mmdyn-manifest.json`` (written atomically), lists every file mmdyn
  wrote there: every :func:`atomic_path` write into an open folder is added to it *before*
  the file appears.  A folder holding files not in the manifest is refused
  (:class:`~mmdyn.exceptions.ForeignFilesError`) unless ``force=True`` (``--force``);
* stale temporary files of :func:`atomic_path` (``.NAME.XXXXXXXX.tmp``, left by a crash at
  the instant of a write) are removed on entry, with the lock held, and nothing else.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import tempfile
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from .exceptions import FolderBusyError, ForeignFilesError, OutputPathError

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _umask()

__all__ = [
    "atomic_path",
    "write_bytes",
    "write_text",
    "write_json",
    "write_npz",
    "to_jsonable",
    "OutputFolder",
    "FolderLock",
    "check_output_dir",
    "check_output_file",
    "MANIFEST",
    "LOCK",
]

#: The manifest of an output folder: the files mmdyn wrote there.
MANIFEST = ".mmdyn-manifest.json"
#: The lock file of an output folder.
LOCK = ".mmdyn.lock"
#: The names :func:`atomic_path`'s temporary files have (``tempfile.mkstemp``'s 8 random characters).
_TMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it replaces ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results follow the umask like open() does
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        with open(tmp_path, "rb+") as fh:
            os.fsync(fh.fileno())
        _record(path)  # in the folder's manifest before it appears there
        os.replace(tmp_path, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (a temporary file renamed into place); returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; returns the path."""
    return write_bytes(path, text.encode("utf-8"))


def to_jsonable(obj: Any) -> Any:
    """numpy scalars/arrays and Paths to plain JSON types (NaN/inf become None)."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if np.isfinite(f) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as indented JSON (through :func:`to_jsonable`) to ``path`` atomically."""
    return write_text(path, json.dumps(to_jsonable(obj), indent=2) + "\n")


def write_npz(path: str | Path, **arrays: Any) -> Path:
    """Write ``arrays`` as a compressed ``.npz`` to ``path`` atomically; returns the path."""
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return write_bytes(path, buf.getvalue())


# ---------------------------------------------------------------------------- output folders


def _first_existing(path: Path) -> Path:
    p = path
    while not p.exists() and not p.is_symlink():
        if p.parent == p:
            break
        p = p.parent
    return p


def check_output_dir(path: str | Path, *, option: str = "--out") -> Path:
    """Raise :class:`~mmdyn.exceptions.OutputPathError` if ``path`` cannot be an output
    folder (it is a file, sits under a file, or its nearest existing folder is not
    writable); nothing is created.  Returns ``Path(path)``."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputPathError(f"{option} {p}: is a file, not a folder; give a folder path with {option}")
    anc = _first_existing(p.absolute())
    if not anc.is_dir():
        raise OutputPathError(
            f"{option} {p}: {anc} is a file, so no folder can be made under it; give another {option}"
        )
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputPathError(
            f"{option} {p}: {anc} is not writable (permission denied); give a folder you can write with {option}"
        )
    return p


def check_output_file(path: str | Path, *, option: str = "--json") -> Path:
    """Raise :class:`~mmdyn.exceptions.OutputPathError` if ``path`` cannot be written as a
    file (it is a folder, its folder cannot be created, or is not writable), before any
    work: the folder is created and a temporary file is written and removed there."""
    p = Path(path)
    if p.is_dir():
        raise OutputPathError(f"{option} {p}: is a folder; give a file name, e.g. {option} {p / 'out.json'}")
    anc = _first_existing(p.absolute().parent)
    if not anc.is_dir():
        raise OutputPathError(
            f"{option} {p}: {anc} is a file, so nothing can be written under it; give another {option} path"
        )
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise OutputPathError(
            f"{option} {p}: cannot write in {p.parent} ({exc.strerror or exc}); give another {option} path"
        ) from None
    return p


class FolderLock:
    """An exclusive, non-blocking lock on a folder: ``flock`` on ``DIR/.mmdyn.lock`` holding
    the owner's pid (released when the process ends, however it ends).  POSIX only;
    elsewhere it does nothing."""

    NAME = LOCK

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self._fh: IO[str] | None = None

    def acquire(self) -> FolderLock:
        """Take the lock (creating the folder), or :class:`FolderBusyError` naming the holder's pid."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputPathError(
                f"cannot create the output folder {self.folder} ({exc.strerror or exc}); choose another --out"
            ) from None
        if fcntl is None:  # pragma: no cover
            return self
        try:
            fh = open(self.folder / self.NAME, "a+", encoding="utf-8")
        except OSError as exc:
            raise OutputPathError(
                f"cannot write in the output folder {self.folder} ({exc.strerror or exc}); choose another --out"
            ) from None
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.seek(0)
            owner = fh.read().strip() or "unknown"
            fh.close()
            raise FolderBusyError(
                f"{self.folder} is being written by another mmdyn process (pid {owner}); wait for "
                f"it to finish or stop it (Ctrl-C), or choose another --out folder"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        self._fh = fh
        return self

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()

    def release(self) -> None:
        """Give the lock back (nothing if it is not held)."""
        if self._fh is not None:
            fcntl.flock(self._fh.fileno(), fcntl.LOCK_UN)
            self._fh.close()
            self._fh = None


_ACTIVE: dict[Path, OutputFolder] = {}
_ACTIVE_LOCK = threading.RLock()


def _record(path: Path) -> None:
    """Add ``path`` to the manifest of the open :class:`OutputFolder` that contains it."""
    if not _ACTIVE or path.name in (MANIFEST, LOCK):
        return
    full = path.absolute()
    with _ACTIVE_LOCK:
        for folder in sorted(_ACTIVE, key=lambda f: len(f.parts), reverse=True):
            if full.parent == folder or folder in full.parents:
                _ACTIVE[folder].record(full)
                return


class OutputFolder:
    """A folder a command writes (see the module docstring): checked, locked, cleaned of
    stale temporary files, refused if it holds files mmdyn did not write (unless
    ``force``); while it is open, every :func:`atomic_path` write into it goes into its
    manifest.

    Args:
        path: the folder (created if missing).
        force: write into a folder that holds other files (same-named ones are replaced).
        option: the command-line option that names the folder (for the messages).
    """

    def __init__(self, path: str | Path, *, force: bool = False, option: str = "--out") -> None:
        self.path = Path(path)
        self.force = bool(force)
        self.option = option
        self.files: set[str] = set()
        self.removed: list[Path] = []
        self._lock: FolderLock | None = None
        self._key: Path | None = None

    @property
    def manifest(self) -> Path:
        """The folder's manifest file (the files mmdyn wrote there)."""
        return self.path / MANIFEST

    def _read_manifest(self) -> set[str]:
        try:
            data = json.loads(self.manifest.read_text(encoding="utf-8"))
            return {str(f) for f in data.get("files", [])}
        except (OSError, ValueError, AttributeError):
            return set()

    def _write_manifest(self) -> None:
        write_json(self.manifest, {"written_by": "mmdyn", "files": sorted(self.files)})

    def record(self, path: str | Path) -> None:
        """Add ``path`` (a file in this folder) to the manifest (rewritten atomically)."""
        rel = Path(path).absolute().relative_to(self._key or self.path.absolute()).as_posix()
        if rel not in self.files:
            self.files.add(rel)
            self._write_manifest()

    def _scan(self, clean: bool = True) -> list[str]:
        """Relative paths of the files in the folder (stale temporary files removed if
        ``clean``, else skipped).  Without ``force`` it stops at the first foreign file (it
        is refused anyway); with ``force`` it only descends into the subfolders mmdyn wrote
        to (a big foreign tree, e.g. ``--out ~ --force``, is not walked)."""
        out = []
        known = {"."}
        for written in self.files:
            known.update(p.as_posix() for p in Path(written).parents)
        for root, dirs, names in os.walk(self.path):
            base = Path(root).relative_to(self.path)
            dirs.sort()
            if self.force:
                dirs[:] = [d for d in dirs if (base / d).as_posix() in known]
            for n in sorted(names):
                f = Path(root) / n
                rel = (base / n).as_posix()
                if rel in (MANIFEST, LOCK):
                    continue
                if _TMP_NAME.match(n) and f.is_file():
                    if not clean:
                        continue
                    with contextlib.suppress(FileNotFoundError):
                        f.unlink()
                        self.removed.append(f)
                    continue
                out.append(rel)
                if not self.force and rel not in self.files:
                    return out
        return out

    def _check_foreign(self, present: list[str]) -> None:
        foreign = [f for f in present if f not in self.files]
        if foreign and not self.force:
            raise ForeignFilesError(
                f"{self.path} holds files mmdyn did not write there (e.g. {foreign[0]}); choose a new or "
                f"empty {self.option} folder, or pass --force to write into it anyway (files of the same name "
                f"are replaced)"
            )

    def open(self) -> OutputFolder:
        """Check, lock, clean and register the folder (see the class docstring)."""
        check_output_dir(self.path, option=self.option)
        if self.path.is_dir():  # a foreign folder is refused before anything (even the lock file) is put there
            self.files = self._read_manifest()
            self._check_foreign(self._scan(clean=False))
        lock = FolderLock(self.path)
        lock.acquire()
        try:
            self.files = self._read_manifest()  # again, now that nobody else writes here
            present = self._scan()
            self._check_foreign(present)
            self.files &= set(present)  # forget files that are gone
            self._key = self.path.absolute()
            with _ACTIVE_LOCK:
                if self._key in _ACTIVE:
                    raise OutputPathError(f"{self.path} is already open for writing in this process")
                _ACTIVE[self._key] = self
            self._write_manifest()
        except BaseException:
            lock.release()
            with _ACTIVE_LOCK:
                if self._key is not None and _ACTIVE.get(self._key) is self:
                    del _ACTIVE[self._key]
            raise
        self._lock = lock
        return self

    def close(self) -> None:
        """Release the folder (its lock and its entry among the open folders)."""
        with _ACTIVE_LOCK:
            if self._key is not None and _ACTIVE.get(self._key) is self:
                del _ACTIVE[self._key]
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def __enter__(self) -> OutputFolder:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()
