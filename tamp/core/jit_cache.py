"""Keep numba's on-disk cache of compiled functions in step with the modules they call.

Numba keys a cached function by its own source file only: a compiled function that calls
compiled code of another module keeps that code as it was when it was compiled, after the other
module changes (numba documents the limitation and has no option for it). A planner would then
run an old collision kernel, silently, until its own file changed. :func:`refresh`, called at
the end of a module whose compiled functions call another module's, stores a digest of those
modules' sources next to the module's cache and flushes the module's cached functions when the
digest changes. Written here because numba has no such hook.

The flush costs one compilation after a change; nothing when the sources are as they were.
"""

from __future__ import annotations

import hashlib
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

__all__ = ["refresh"]

log = logging.getLogger(__name__)


def _digest(modules: Sequence[ModuleType]) -> str:
    h = hashlib.sha256()
    for module in modules:
        h.update(module.__name__.encode())
        h.update(Path(module.__file__).read_bytes())
    return h.hexdigest()


def refresh(module_name: str, depends_on: Sequence[ModuleType]) -> int:
    """Flush the on-disk cache of every cached compiled function of module ``module_name``
    when the sources of ``depends_on`` (the modules whose compiled code its functions call)
    differ from those it was compiled against. Returns the number of functions flushed.

    A cache that cannot be read or written (a read-only install) is left alone: numba then
    compiles in memory as usual."""
    module = sys.modules[module_name]
    caches = []
    for value in vars(module).values():
        cache = getattr(value, "_cache", None)  # a numba dispatcher's cache (NullCache if none)
        own = getattr(getattr(value, "py_func", None), "__module__", None) == module_name
        if own and hasattr(cache, "cache_path") and hasattr(cache, "flush"):
            caches.append(cache)
    if not caches:
        return 0
    try:
        digest = _digest(depends_on)
        stamp = Path(caches[0].cache_path) / f"{module_name.rsplit('.', 1)[-1]}.depends"
        if stamp.is_file() and stamp.read_text() == digest:
            return 0
        stamp.parent.mkdir(parents=True, exist_ok=True)
        for cache in caches:
            cache.flush()
        stamp.write_text(digest)
    except OSError as error:  # (a read-only cache directory, a missing source file)
        log.debug("numba cache of %s not refreshed: %s", module_name, error)
        return 0
    log.debug("%s: a callee module changed; %d cached functions flushed", module_name, len(caches))
    return len(caches)
