"""numba's on-disk cache for the compiled kernels, keyed on every source they compile in.

``numba.njit(cache=True)`` keys a function's cache on its own source file only, but the kernels
of :mod:`qvm.solve` inline the force laws of :mod:`qvm.vehicle.forces` and the metric updates of
:mod:`qvm.measures.outputs` and freeze the constants of :mod:`qvm.kernels.layout`, :mod:`qvm.measures.columns` and
:mod:`qvm.vehicle.model` into their code: after an edit of one of those, the plain cache keeps
running the old code. :func:`kernel_jit` compiles as ``njit(cache=True)`` does, with numba's
own locators (``NUMBA_CACHE_DIR`` if set, else the package's ``__pycache__``, else the user's
cache folder when the package is read-only, e.g. a system-wide install), but stamps every
cache index with :func:`sources_digest`, the SHA-256 of all of :data:`KERNEL_SOURCES`: an
index written under another stamp is stale and its kernel is compiled again (and the index
rewritten), one from the same sources is loaded.
"""

from __future__ import annotations

import functools
import hashlib
import pickle
import warnings
from pathlib import Path

from numba import njit
from numba.core.caching import (
    CompileResultCacheImpl,
    FunctionCache,
    InTreeCacheLocator,
    UserProvidedCacheLocator,
    UserWideCacheLocator,
)

__all__ = ["KERNEL_SOURCES", "NumbaCacheWarning", "is_cached", "kernel_jit", "sources_digest"]

_PACKAGE = Path(__file__).resolve().parent.parent  # the qvm package folder
# files of the qvm package whose code or constants a cached kernel may compile in (tested:
# every qvm module these import is listed)
KERNEL_SOURCES = (
    "solve/*.py",
    "kernels/*.py",
    "vehicle/forces.py",
    "vehicle/model.py",
    "measures/outputs.py",
    "measures/comfort.py",
    "measures/columns.py",
)


@functools.cache
def sources_digest() -> str:
    """SHA-256 (hex) of the names and contents of the files of :data:`KERNEL_SOURCES`."""
    digest = hashlib.sha256()
    for pattern in KERNEL_SOURCES:
        for path in sorted(_PACKAGE.glob(pattern)):
            digest.update(path.relative_to(_PACKAGE).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


class NumbaCacheWarning(UserWarning):
    """A cached kernel could not be loaded and is compiled again."""


class _SourcesStamp:
    """Locator mixin: the stamp of an index is the digest of all kernel sources."""

    def get_source_stamp(self):
        return sources_digest()


class _UserProvided(_SourcesStamp, UserProvidedCacheLocator):
    pass


class _InTree(_SourcesStamp, InTreeCacheLocator):
    pass


class _UserWide(_SourcesStamp, UserWideCacheLocator):
    pass


class _CacheImpl(CompileResultCacheImpl):
    _locator_classes = [_UserProvided, _InTree, _UserWide]


class _FunctionCache(FunctionCache):
    _impl_class = _CacheImpl

    def load_overload(self, sig, target_context):
        """The cached kernel, or None (compile it, and the save replaces the entry) when its
        data file cannot be read back: a damaged entry, e.g. a copy cut short, must not stop
        a study that would run after a recompilation."""
        try:
            return super().load_overload(sig, target_context)
        except (EOFError, pickle.UnpicklingError, ValueError) as exc:
            warnings.warn(
                f"numba cache entry of {self._py_func.__qualname__} unreadable ({exc}); compiling it again",
                NumbaCacheWarning,
                stacklevel=2,
            )
            return None


def kernel_jit(**options):
    """``numba.njit(**options)`` with the on-disk cache keyed on :func:`sources_digest`.

    Use it for every cached function of the kernels' modules (``cache`` is implied).
    """

    def decorate(py_func):
        dispatcher = njit(**options)(py_func)
        # what Dispatcher.enable_caching does (njit(cache=True)), with this module's cache
        dispatcher._cache = _FunctionCache(py_func)
        return dispatcher

    return decorate


def is_cached(dispatcher) -> bool:
    """Whether numba's on-disk cache holds the kernel compiled from today's sources (any signature).

    Reads the cache's index only (numba's ``IndexDataCacheFile``, a private member): a missing
    index, one of another numba version or another :func:`sources_digest` counts as not cached,
    as does any failure to read it (the kernel is then compiled on its first call, as always).
    """
    cache = getattr(dispatcher, "_cache", None)
    if not isinstance(cache, _FunctionCache):
        return False
    try:
        return bool(cache._cache_file._load_index())
    except Exception:  # a damaged index: load_overload compiles again, so it is not cached
        return False
