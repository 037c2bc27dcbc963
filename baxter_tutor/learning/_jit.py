"""Numba compilation with an on-disk cache that never crashes the program.

The learning loops are compiled once and cached next to their source (``__pycache__``) so a
fresh ``baxter-tutor learn`` does not pay the JIT again. When that directory is read-only
(a system-wide install) and the user did not set ``NUMBA_CACHE_DIR``, the cache moves to a
per-user temporary directory; when no cache can be written at all, the functions are still
compiled, only not cached.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

_HERE = Path(__file__).resolve().parent


def _cache_dir_usable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return os.access(path, os.W_OK | os.X_OK)


def _configure_cache() -> bool:
    """Make sure numba has a writable cache location; return whether caching is possible."""
    import numba

    if os.environ.get("NUMBA_CACHE_DIR"):
        return _cache_dir_usable(Path(os.environ["NUMBA_CACHE_DIR"]))
    if _cache_dir_usable(_HERE / "__pycache__"):
        return True
    fallback = Path(tempfile.gettempdir()) / f"baxter_tutor_numba_{os.getuid()}"
    if _cache_dir_usable(fallback):
        # numba reads config.CACHE_DIR when it locates a function's cache, so setting it
        # here works even if numba was imported (and configured) before us.
        numba.config.CACHE_DIR = str(fallback)
        return True
    return False


_CACHE_OK: bool | None = None


def njit(**kwargs: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``numba.njit(cache=True, **kwargs)`` when a cache is writable, plain ``njit`` otherwise."""
    import numba

    global _CACHE_OK
    if _CACHE_OK is None:
        _CACHE_OK = _configure_cache()

    def decorate(fn: Callable[..., Any]) -> Callable[..., Any]:
        if _CACHE_OK:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", numba.NumbaWarning)
                    return numba.njit(cache=True, **kwargs)(fn)
            except RuntimeError:  # "cannot cache function ... no locator available"
                pass
        return numba.njit(cache=False, **kwargs)(fn)

    return decorate
