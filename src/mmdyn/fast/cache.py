"""Keep numba's on-disk kernel cache consistent with mmdyn's sources.

mmdyn's kernels are compiled with ``cache=True``: the machine code is stored in the
``__pycache__`` folder next to each module and reused by later processes.  Numba checks
only the *calling* function's own file when it decides whether a cached kernel is still
valid; a kernel that calls (or inlines) a kernel of another module keeps the old code of
that callee after the callee's file changes.  Users of an installed release never see
this (an upgrade rewrites every file), but anyone editing the kernels would get silently
stale machine code.

So, before the first kernel is compiled or loaded, :func:`ensure_fresh` hashes the source
of every module that defines kernels (:data:`KERNEL_MODULES`) and, when the hash differs
from the one recorded at the last check, removes those modules' cached kernels; numba then
recompiles them (a few seconds, once).  Failures to read or write (a read-only install)
leave the cache as it is.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Sequence
from pathlib import Path

__all__ = ["KERNEL_MODULES", "compiled_on_disk", "ensure_fresh", "refresh"]

#: The modules (relative to :mod:`mmdyn.fast`, the only package with kernels) that define
#: mmdyn kernels (``@kernel``).  ``tests/test_perf.py`` checks that this list names every one.
KERNEL_MODULES = (
    "checks.py",
    "derivatives.py",
    "laws.py",
    "layout.py",
    "loop.py",
    "node.py",
    "omni_paper.py",
    "reduced.py",
    "step.py",
)

_STAMP = "mmdyn-kernels.sha256"


def cache_dirs(src: Path) -> list[Path]:
    """The folders where numba caches the kernels of source file ``src``: ``__pycache__``
    next to it, and — when ``NUMBA_CACHE_DIR`` is set — numba's folder for it there
    (``<dir name>_<sha1 of the dir's absolute path>``, as numba's cache locator names it)."""
    folder = os.path.dirname(os.path.abspath(src))
    dirs = [Path(folder) / "__pycache__"]
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        dirs.append(Path(user) / f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}")
    return dirs


_checked = False


def refresh(root: Path, modules: Sequence[str] = KERNEL_MODULES) -> bool:
    """Remove the cached kernels of ``modules`` under package folder ``root`` if their
    sources changed since the last call (recorded in ``root/__pycache__``).  Returns whether
    it removed anything (or would have: the first call on a fresh folder records only)."""
    root = Path(root)
    try:
        digest = hashlib.sha256()
        for rel in modules:
            digest.update(rel.encode() + b"\0" + (root / rel).read_bytes() + b"\0")
        now = digest.hexdigest()
        stamp = root / "__pycache__" / _STAMP
        before = stamp.read_text(encoding="ascii").strip() if stamp.exists() else None
        if before == now:
            return False
        for rel in modules:
            src = root / rel
            for folder in cache_dirs(src):
                for cached in folder.glob(f"{src.stem}.*.nb[ic]"):
                    cached.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.tmp")  # per process: workers may start together
        tmp.write_text(now + "\n", encoding="ascii")
        tmp.replace(stamp)
        return True
    except OSError:  # read-only install or a vanished file: numba's own checks still apply
        return False


def ensure_fresh() -> None:
    """:func:`refresh` the folder of :mod:`mmdyn.fast`, once per process."""
    global _checked
    if not _checked:
        _checked = True
        refresh(Path(__file__).resolve().parent)


def compiled_on_disk(root: Path | None = None) -> bool:
    """Whether the simulation step's kernels are cached under kernel folder ``root``
    (default: :mod:`mmdyn.fast`'s own); False means the first simulation compiles them (about 10 s)."""
    root = Path(__file__).resolve().parent if root is None else Path(root)
    return any(any(d.glob("step.*.nbi")) for d in cache_dirs(root / "step.py"))
