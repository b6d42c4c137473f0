"""Atomic result files, and output folders that never lose the user's data.

Each writer writes to a temporary file in the destination folder, flushes it to disk and
renames it over the destination (``os.replace`` is atomic on POSIX and Windows).  If
anything fails, the temporary file is removed and the destination is left as it was: a
half-written file never appears under its final name.  A failed write (disk full, quota,
permission) is an :class:`~mmdyn.exceptions.OutputWriteError` naming the path: "cannot
write PATH (No space left on device); free disk space ...".

:class:`OutputFolder` is how a command writes a folder (``reproduce``, ``sweep``,
``tune``, ``validate``, ``mpc``, ``track``):

* the path is checked before any work (:func:`check_output_dir`): a file, a path under a
  file, a dangling link, or a folder that cannot be created or written is an
  :class:`~mmdyn.exceptions.OutputPathError` naming it;
* one writer per folder: :class:`FolderLock`, an exclusive ``flock`` on
  ``DIR/.mmdyn.lock`` (released when the process ends, however it ends); a second writer
  gets :class:`~mmdyn.exceptions.FolderBusyError` naming the pid of the first.  The lock
  file is opened without following links and never truncated unless it is a regular
  file of one link holding nothing but a pid; anything else is refused
  (:class:`~mmdyn.exceptions.OutputLinkError`);
* a manifest, ``DIR/.mmdyn-manifest.json`` (written atomically), lists every file mmdyn
  wrote there: every :func:`atomic_path` write into an open folder is added to it *before*
  the file appears.  A folder holding files not in the manifest is refused
  (:class:`~mmdyn.exceptions.ForeignFilesError`) unless ``force=True`` (``--force``);
* symbolic links are never written through: a link anywhere in the folder (to a file or a
  folder, inside or outside it, dangling) is refused before any work
  (:class:`~mmdyn.exceptions.OutputLinkError`, naming it), also with ``force`` when it is
  one mmdyn would write (a folder or file in the manifest); and every write into an open
  folder checks each folder between the output folder and the file, and the file itself;
* the manifest also records, under ``"temporary"``, the name of every temporary file
  before it is created (and the name the manifest's own next temporary file will have).
  On entry, with the lock held, the recorded ones still present (left by a crash at the
  instant of a write) are removed — only those: a file that merely looks like a temporary
  file (``.NAME.XXXXXXXX.tmp``) is a foreign file like any other, never deleted.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import os
import re
import secrets
import stat
import tempfile
import threading
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from .exceptions import (
    FolderBusyError,
    ForeignFilesError,
    MmdynError,
    OutputLinkError,
    OutputPathError,
    OutputWriteError,
)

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
    "open_append",
    "MANIFEST",
    "LOCK",
]

#: The manifest of an output folder: the files mmdyn wrote there.
MANIFEST = ".mmdyn-manifest.json"
#: The lock file of an output folder.
LOCK = ".mmdyn.lock"
#: The names :func:`atomic_path`'s temporary files have (``tempfile.mkstemp``'s 8 random
#: characters).  A name alone never gets a file deleted: it must also be recorded in the manifest.
_TMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")
#: The characters of a temporary file's 8 random ones (as ``tempfile.mkstemp``'s).
_TMP_CHARS = "abcdefghijklmnopqrstuvwxyz0123456789_"
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_CLOEXEC = getattr(os, "O_CLOEXEC", 0)
#: A new file, never an existing one nor through a link.
_CREATE = os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | _CLOEXEC
_NONBLOCK = getattr(os, "O_NONBLOCK", 0)


def _temp_name(name: str) -> str:
    """A fresh temporary file name for ``name``: ``.NAME.XXXXXXXX.tmp``."""
    return f".{name}.{''.join(secrets.choice(_TMP_CHARS) for _ in range(8))}.tmp"


def _link_target(path: Path) -> str:
    """Where the link ``path`` points (as written in the link), for messages."""
    try:
        return os.readlink(path)
    except OSError:
        return "?"


def _write_error(path: Path, exc: OSError, option: str | None) -> OutputWriteError:
    """One line for a failed write of ``path``: the path, the system's reason, the fix."""
    what = exc.strerror or str(exc) or type(exc).__name__
    other = f"give another {option} folder" if option else "give another path"
    if exc.errno in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)):
        fix = f"free disk space there (or raise the quota), or {other}"
    elif exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        fix = f"check that the folder is writable (permissions, a read-only disk), or {other}"
    else:
        fix = f"check the path and the disk, or {other}"
    err = OutputWriteError(" ".join(f"cannot write {path} ({what}); {fix}".split()))
    err.errno = exc.errno
    return err


class _Temp:
    """The temporary file of one atomic write: its path and, while open, its descriptor."""

    def __init__(self, fd: int | None, path: Path) -> None:
        self.fd = fd
        self.path = path


def _open_temp(path: Path, folder: OutputFolder | None, tmp_name: str | None) -> tuple[_Temp, bool]:
    """Create the temporary file of a write of ``path`` (not following links, never an
    existing file).  In an open ``folder`` its name (and ``path``) go into the folder's
    manifest first; ``tmp_name``: a name recorded before (the manifest's own).  Returns the
    temporary file and whether ``path`` was newly added to the manifest."""
    if folder is None:
        if tmp_name is not None:
            tmp = path.parent / tmp_name
            try:
                return _Temp(os.open(tmp, _CREATE, 0o666), tmp), False
            except FileExistsError:
                pass  # (not ours to remove) an unrecorded name instead
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; results follow the umask like open() does
        return _Temp(fd, Path(name)), False
    for _ in range(100):
        tmp = path.parent / _temp_name(path.name)
        new = folder._begin(path, tmp)  # in the manifest before the temporary file exists
        try:
            fd = os.open(tmp, _CREATE, 0o666)
        except FileExistsError:
            folder._end(path, tmp, failed_new=new)
            continue
        return _Temp(fd, tmp), new
    raise OutputWriteError(
        f"cannot write {path} (no unused temporary file name in {path.parent} after 100 tries); "
        f"remove the .{path.name}.*.tmp files there, or choose another {folder.option} folder"
    )


@contextlib.contextmanager
def _atomic(path: Path, folder: OutputFolder | None, tmp_name: str | None = None) -> Iterator[_Temp]:
    """The atomic write of ``path``: yields its temporary file (open); on success the file
    is flushed to disk and renamed over ``path``; on failure it is removed, ``path`` is left
    as it was, and an OSError becomes an :class:`OutputWriteError` naming ``path``."""
    tmp: _Temp | None = None
    new = False
    try:
        if folder is not None:
            folder.check_links(path)  # before mkdir, which would create folders through a link
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp, new = _open_temp(path, folder, tmp_name)
        yield tmp
        if tmp.fd is None:
            tmp.fd = os.open(tmp.path, os.O_RDWR | _NOFOLLOW | _CLOEXEC)
        os.fsync(tmp.fd)
        os.close(tmp.fd)
        tmp.fd = None
        os.replace(tmp.path, path)
        if folder is not None:
            folder._end(path, tmp.path)
        tmp = None
    except BaseException as exc:
        if tmp is not None:
            if tmp.fd is not None:
                with contextlib.suppress(OSError):
                    os.close(tmp.fd)
            with contextlib.suppress(OSError):  # (a recorded temporary file left is removed next time)
                os.unlink(tmp.path)
            if folder is not None:
                folder._end(path, tmp.path, failed_new=new)
        if isinstance(exc, OSError) and not isinstance(exc, MmdynError):
            raise _write_error(path, exc, folder.option if folder is not None else None) from exc
        raise


def _write_all(fd: int, data: bytes) -> None:
    """Write all of ``data`` to ``fd`` (``os.write`` may write less than asked)."""
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view) :]


def _folder_of(path: Path) -> OutputFolder | None:
    """The open :class:`OutputFolder` that contains ``path`` (the innermost), if any."""
    if not _ACTIVE or path.name in (MANIFEST, LOCK):
        return None
    full = path.absolute()
    with _ACTIVE_LOCK:
        for folder in sorted(_ACTIVE, key=lambda f: len(f.parts), reverse=True):
            if full.parent == folder or folder in full.parents:
                return _ACTIVE[folder]
    return None


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; on success it replaces ``path`` (see the
    module docstring: recorded in an open folder's manifest first, never through a link)."""
    path = Path(path)
    with _atomic(path, _folder_of(path)) as tmp:
        assert tmp.fd is not None
        os.close(tmp.fd)
        tmp.fd = None
        yield tmp.path


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (a temporary file renamed into place); returns the path."""
    path = Path(path)
    with _atomic(path, _folder_of(path)) as tmp:
        assert tmp.fd is not None
        _write_all(tmp.fd, data)
    return path


def open_append(path: str | Path) -> IO[str]:
    """``path`` opened for appending text (UTF-8, created if missing), never through a
    symbolic link: a link is an :class:`~mmdyn.exceptions.OutputLinkError` naming it."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | _NOFOLLOW | _CLOEXEC, 0o666)
    except OSError as exc:
        if path.is_symlink():
            raise OutputLinkError(
                f"{path} is a symbolic link (to {_link_target(path)}); mmdyn does not write through links "
                f"in an output folder; remove the link, or choose another --out folder"
            ) from None
        raise _write_error(path, exc, None) from exc
    return os.fdopen(fd, "a", encoding="utf-8", newline="")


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
    folder (it is a file, a dangling link, sits under a file, or its nearest existing folder
    is not writable); nothing is created.  Returns ``Path(path)``."""
    p = Path(path)
    if p.is_symlink() and not p.exists():
        raise OutputLinkError(
            f"{option} {p}: is a link to {_link_target(p)}, which does not exist; remove the link or "
            f"make its target, or give another folder with {option}"
        )
    if p.exists() and not p.is_dir():
        if p.is_symlink():
            raise OutputPathError(
                f"{option} {p}: is a link to {_link_target(p)}, which is a file, not a folder; give a "
                f"folder path with {option}"
            )
        raise OutputPathError(f"{option} {p}: is a file, not a folder; give a folder path with {option}")
    anc = _first_existing(p.absolute())
    if anc.is_symlink() and not anc.exists():
        raise OutputLinkError(
            f"{option} {p}: {anc} is a link to {_link_target(anc)}, which does not exist, so no folder "
            f"can be made under it; give another {option}"
        )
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


#: The most a lock file holds: a pid and a newline.
_LOCK_MAX = 32


class FolderLock:
    """An exclusive, non-blocking lock on a folder: ``flock`` on ``DIR/.mmdyn.lock`` holding
    the owner's pid (released when the process ends, however it ends).  POSIX only;
    elsewhere it does nothing.

    The lock file is opened without following links and without truncating it; it is
    refused (:class:`~mmdyn.exceptions.OutputLinkError`, naming it) if it is a link, not a
    regular file, has other hard links, or holds anything but a pid, so no file but an
    mmdyn lock is ever written."""

    NAME = LOCK

    def __init__(self, folder: str | Path, *, option: str = "--out") -> None:
        self.folder = Path(folder)
        self.option = option
        self._fd: int | None = None

    def _refuse(self, what: str) -> OutputLinkError:
        lock = self.folder / self.NAME
        return OutputLinkError(
            f"{lock} {what}, not an mmdyn lock file; mmdyn writes its lock only into a regular file of its own: "
            f"remove {lock} (it is not mmdyn's), or choose another {self.option} folder"
        )

    def acquire(self) -> FolderLock:
        """Take the lock (creating the folder), or :class:`FolderBusyError` naming the holder's pid."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputPathError(
                f"cannot create the output folder {self.folder} ({exc.strerror or exc}); choose another {self.option}"
            ) from None
        if fcntl is None:  # pragma: no cover
            return self
        lock = self.folder / self.NAME
        try:  # no O_TRUNC: nothing is changed before the file is known to be a lock
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | _NOFOLLOW | _NONBLOCK | _CLOEXEC, 0o666)
        except OSError as exc:
            if lock.is_symlink():
                raise self._refuse(f"is a symbolic link (to {_link_target(lock)})") from None
            if lock.is_dir():
                raise self._refuse("is a folder") from None
            if lock.exists() and not lock.is_file():
                raise self._refuse("is not a regular file") from None
            raise OutputPathError(
                f"cannot write in the output folder {self.folder} ({exc.strerror or exc}); choose another {self.option}"
            ) from None
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise self._refuse("is not a regular file (a FIFO or a device)")
            if st.st_nlink != 1:
                raise self._refuse(f"has {st.st_nlink} hard links (it is also another file)")
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                owner = os.pread(fd, _LOCK_MAX, 0).decode("ascii", "replace").strip() or "unknown"
                raise FolderBusyError(
                    f"{self.folder} is being written by another mmdyn process (pid {owner}); wait for "
                    f"it to finish or stop it (Ctrl-C), or choose another {self.option} folder"
                ) from None
            held = os.pread(fd, _LOCK_MAX + 1, 0) if st.st_size <= _LOCK_MAX else b"x" * (_LOCK_MAX + 1)
            if held.strip() and not re.fullmatch(rb"\s*[0-9]+\s*", held):
                raise self._refuse("holds other data than a process id")
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
            except OSError as exc:
                raise _write_error(lock, exc, self.option) from exc
        except BaseException:
            os.close(fd)  # (closing releases the flock too)
            raise
        self._fd = fd
        return self

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()

    def release(self) -> None:
        """Give the lock back (nothing if it is not held)."""
        if self._fd is not None:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = None


_ACTIVE: dict[Path, OutputFolder] = {}
_ACTIVE_LOCK = threading.RLock()
#: The most of a manifest that is read (a bigger one is not mmdyn's: treated as none).
_MANIFEST_MAX = 64 * 2**20


class OutputFolder:
    """A folder a command writes (see the module docstring): checked, locked, cleaned of
    the temporary files a crash left (those its manifest recorded, only), refused if it
    holds files mmdyn did not write (unless ``force``) or a symbolic link; while it is
    open, every :func:`atomic_path` write into it goes into its manifest.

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
        self._temps: set[str] = set()  # the temporary files being written (recorded in the manifest)
        self._recorded: set[str] = set()  # the temporary files the manifest on disk recorded at entry
        self._manifest_tmp: str | None = None  # the (recorded) name of the manifest's next temporary file
        self._dirty = False
        self._mutex = threading.RLock()
        self._lock: FolderLock | None = None
        self._key: Path | None = None

    @property
    def manifest(self) -> Path:
        """The folder's manifest file (the files mmdyn wrote there)."""
        return self.path / MANIFEST

    def _read_manifest(self) -> tuple[set[str], set[str]]:
        """The files and the temporary files the manifest lists (none if it cannot be read,
        is not a regular file, or is a link)."""
        try:
            fd = os.open(self.manifest, os.O_RDONLY | _NOFOLLOW | _NONBLOCK | _CLOEXEC)
        except OSError:
            return set(), set()
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode) or st.st_size > _MANIFEST_MAX:
                return set(), set()
            with os.fdopen(os.dup(fd), "rb") as fh:
                data = json.loads(fh.read(_MANIFEST_MAX).decode("utf-8"))
            return {str(f) for f in data.get("files", [])}, {str(f) for f in data.get("temporary", [])}
        except (OSError, ValueError, AttributeError, TypeError):
            return set(), set()
        finally:
            os.close(fd)

    def _write_manifest(self) -> None:
        """Write the manifest (atomically, through the temporary file name its previous
        version recorded), recording the name of its next temporary file."""
        with self._mutex:
            nxt = _temp_name(MANIFEST)
            data = {"written_by": "mmdyn", "files": sorted(self.files), "temporary": sorted(self._temps | {nxt})}
            text = json.dumps(data, indent=2) + "\n"
            with _atomic(self.manifest, None, self._manifest_tmp) as tmp:
                assert tmp.fd is not None
                _write_all(tmp.fd, text.encode("utf-8"))
            self._manifest_tmp = nxt
            self._dirty = False

    def _rel(self, path: Path) -> str:
        return path.absolute().relative_to(self._key or self.path.absolute()).as_posix()

    def record(self, path: str | Path) -> None:
        """Add ``path`` (a file in this folder) to the manifest (rewritten atomically)."""
        rel = self._rel(Path(path))
        with self._mutex:
            if rel not in self.files:
                self.files.add(rel)
                self._write_manifest()

    def _begin(self, path: Path, tmp: Path) -> bool:
        """Record the temporary file ``tmp`` of a write of ``path`` (and ``path``) in the
        manifest, before either exists; returns whether ``path`` is new to the manifest."""
        rel = self._rel(path)
        trel = self._rel(tmp)
        with self._mutex:
            new = rel not in self.files
            self.files.add(rel)
            self._temps.add(trel)
            try:
                self._write_manifest()
            except BaseException:  # not recorded: neither is written
                self._temps.discard(trel)
                if new:
                    self.files.discard(rel)
                raise
        return new

    def _end(self, path: Path, tmp: Path, *, failed_new: bool = False) -> None:
        """The write of ``path`` through ``tmp`` is over (``tmp`` is gone); ``failed_new``:
        it failed, and ``path`` was not in the manifest before (it is taken out again).
        The manifest on disk is updated at its next write (or :meth:`close`)."""
        with self._mutex:
            self._temps.discard(self._rel(tmp))
            if failed_new:
                self.files.discard(self._rel(path))
            self._dirty = True

    def check_links(self, path: str | Path) -> None:
        """Raise :class:`~mmdyn.exceptions.OutputLinkError` if a folder between this folder
        and ``path``, or ``path`` itself, is a symbolic link (mmdyn never writes through one)."""
        full = Path(path).absolute()
        root = self._key or self.path.absolute()
        p = root
        for part in full.relative_to(root).parts:
            p = p / part
            if p.is_symlink():
                raise OutputLinkError(
                    f"cannot write {full}: {p} is a symbolic link (to {_link_target(p)}); mmdyn does not write "
                    f"through links in an output folder; remove the link, or choose another {self.option} folder"
                )

    def _link_error(self, rel: str) -> OutputLinkError:
        target = _link_target(self.path / rel)
        return OutputLinkError(
            f"{self.path} holds a symbolic link, {rel} -> {target}; mmdyn does not write through links in an "
            f"output folder (what it points to is not mmdyn's); remove the link, or choose another {self.option} "
            f"folder"
        )

    def _scan(self, clean: bool = True) -> list[str]:
        """Relative paths of the files in the folder (the temporary files the manifest
        recorded removed if ``clean``, else skipped).  Without ``force`` it stops at the
        first foreign file (it is refused anyway) and refuses any symbolic link; with
        ``force`` it only descends into the subfolders mmdyn wrote to (a big foreign tree,
        e.g. ``--out ~ --force``, is not walked) and refuses the links mmdyn would write
        (its manifest, a file or folder in it)."""
        out: list[str] = []
        known = {"."}
        for written in self.files | self._recorded:
            known.update(p.as_posix() for p in Path(written).parents)
        mine = known | self.files | self._recorded | {MANIFEST}

        def walk(rel: str) -> bool:  # True: stop (a foreign file found)
            try:
                with os.scandir(self.path if rel == "." else self.path / rel) as it:
                    entries = sorted(it, key=lambda e: e.name)
            except OSError:  # (as os.walk: an unreadable folder is skipped)
                return False
            subdirs = []
            for e in entries:
                r = e.name if rel == "." else f"{rel}/{e.name}"
                if r == LOCK:  # checked by FolderLock
                    continue
                if e.is_symlink():
                    if not self.force or r in mine:
                        raise self._link_error(r)
                    continue  # --force: left alone, and never written through (check_links)
                if e.is_dir(follow_symlinks=False):
                    if not self.force or r in known:
                        subdirs.append(r)
                    continue
                if r == MANIFEST:
                    continue
                if r in self._recorded and _TMP_NAME.match(e.name) and e.is_file(follow_symlinks=False):
                    if clean:
                        with contextlib.suppress(FileNotFoundError):
                            os.unlink(e.path)
                            self.removed.append(Path(e.path))
                    continue
                out.append(r)
                if not self.force and r not in self.files:
                    return True
            return any(walk(d) for d in subdirs)

        walk(".")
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
            self.files, self._recorded = self._read_manifest()
            self._check_foreign(self._scan(clean=False))
        lock = FolderLock(self.path, option=self.option)
        lock.acquire()
        try:
            self.files, self._recorded = self._read_manifest()  # again, now that nobody else writes here
            own = [t for t in self._recorded if "/" not in t and t.startswith(f".{MANIFEST}.")]
            self._manifest_tmp = own[0] if len(own) == 1 and _TMP_NAME.match(own[0]) else None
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
        """Release the folder (its lock and its entry among the open folders); the manifest
        is rewritten first if writes since its last version changed it."""
        with _ACTIVE_LOCK:
            if self._key is not None and _ACTIVE.get(self._key) is self:
                del _ACTIVE[self._key]
        if self._lock is not None:
            if self._dirty:
                # a failure here leaves records of temporary files that are gone: harmless
                with contextlib.suppress(OSError, MmdynError):
                    self._write_manifest()
            self._lock.release()
            self._lock = None

    def __enter__(self) -> OutputFolder:
        return self.open()

    def __exit__(self, *exc: object) -> None:
        self.close()
