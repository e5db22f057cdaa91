"""A package refused for the time of a call: start-up time kept from imports a library makes only to probe.

pyarrow imports pandas the first time it builds an array, to recognise
pandas objects among its inputs (``report/steps.py``); numba imports
scipy.linalg the first time it loads a kernel, to probe for a BLAS
(``tracker/jit_cache.py``).  Neither answer is used by ampt, and each import
costs a cold ``ampt track`` 0.15-0.6 s.  Both libraries take a failed import
as "not there" and carry on.  Nothing is refused when the package is loaded
already: then there is nothing to save.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

__all__ = ["refused"]


class _Refuse:
    """A meta-path finder that refuses one top-level package and its submodules."""

    def __init__(self, package: str, why: str):
        self.package, self.why = package, why

    def find_spec(self, name, path=None, target=None):
        if name == self.package or name.startswith(self.package + "."):
            raise ImportError(f"{self.package} is not needed {self.why}")
        return None


@contextlib.contextmanager
def refused(package: str, why: str) -> Iterator[None]:
    """``import package`` raises ImportError inside the block, unless ``package`` is imported already."""
    if package in sys.modules:
        yield
        return
    finder = _Refuse(package, why)
    sys.meta_path.insert(0, finder)
    try:
        yield
    finally:
        sys.meta_path.remove(finder)
