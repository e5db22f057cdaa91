"""Numba's disk cache kept honest: flush compiled functions whose sources changed.

numba stamps a cache entry with the source file of the function only.  Our
compiled functions are copies of templates and equations re-bound to other
modules' functions (``tracker/compiled.py``, ``tracker/generic_hooks.py``,
``robots/equations.py``): an edit to a primitive they call
(``interval/jit.py``, ``interval/jit_ops.py``) or to the equations would
leave a stale entry that numba happily loads.  A digest of every source file
involved is kept beside the cache; when it differs, the entries are flushed
and recompiled.
"""

from __future__ import annotations

import functools
import hashlib
from collections.abc import Callable
from pathlib import Path

from ampt_cli.refused_imports import refused

__all__ = ["flush_stale", "cached", "cache_folder", "without_scipy"]


def flush_stale(dispatchers: dict, sources, tag: str) -> None:
    """Flush ``dispatchers`` (name -> numba dispatcher) when the digest of ``sources`` changed since the last run.

    ``tag`` names the marker file (one per group of dispatchers).  Without a
    writable cache there is nothing to flush.
    """
    digest = hashlib.sha256(b"".join(Path(p).read_bytes() for p in sources)).hexdigest()
    try:
        first = next(iter(dispatchers.values()))
        marker = Path(first._cache.cache_path) / f"{tag}.sources.sha256"
        if marker.is_file() and marker.read_text().strip() == digest:
            return
        for d in dispatchers.values():
            d._cache.flush()
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest + "\n")
    except (OSError, AttributeError, StopIteration):
        pass


def cached(dispatchers) -> bool:
    """Whether numba's disk cache holds an entry of every one of ``dispatchers`` for this machine's CPU.

    Reads numba's index files only (a few kB, no code loaded): an index is
    empty when its source changed or it was written by another numba version
    (numba's own rules), and its keys name the CPU the code was compiled for.
    Anything unexpected (no cache, another numba layout) counts as not cached:
    the caller then says that it compiles, which at worst is a load.
    """
    try:
        from numba.core.registry import cpu_target

        magic = cpu_target.target_context.codegen().magic_tuple()
        for d in dispatchers:
            index = d._cache._cache_file._load_index()
            if not any(isinstance(k, tuple) and len(k) > 1 and k[1] == magic for k in index):
                return False
        return True
    except Exception:  # noqa: BLE001 - numba internals: a wrong guess only changes a message
        return False


def cache_folder(dispatcher) -> str:
    """The folder numba caches ``dispatcher`` in (``NUMBA_CACHE_DIR`` or a ``__pycache__``)."""
    try:
        return str(dispatcher._cache.cache_path)
    except AttributeError:
        return "(no disk cache)"


def without_scipy(load: Callable) -> Callable:
    """Run ``load`` (the loading or compiling of kernels) with scipy refused, unless it is imported already.

    The first time numba loads or compiles a function in a process it
    imports its numpy registries, and ``numba.np.arraymath`` asks whether a
    BLAS is there by importing ``scipy.linalg.cython_blas``: 0.15-0.3 s of a
    cold ``ampt track`` (scipy's package init), for an answer the kernels never
    use (they call no ``np.dot``, ``np.convolve`` or LAPACK). Refused, numba
    records "no BLAS" (``_HAVE_BLAS``), which changes only how a later compile
    in this process would build an inner product; ``np.dot`` itself still
    imports scipy when compiled. Nothing is refused once scipy is loaded.
    """

    @functools.wraps(load)
    def wrapper(*args, **kwargs):
        with refused("scipy", "to load ampt's kernels"):
            return load(*args, **kwargs)

    return wrapper
