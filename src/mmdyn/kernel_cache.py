"""The kernel cache's old address: everything is in :mod:`mmdyn.fast.cache` (the CLI's
first-use check still imports it from here)."""

from .fast.cache import KERNEL_MODULES, cache_dirs, compiled_on_disk, ensure_fresh, refresh

__all__ = ["KERNEL_MODULES", "cache_dirs", "compiled_on_disk", "ensure_fresh", "refresh"]
