"""Copies of functions with their globals re-bound: how a template is specialised per backend or per robot.

Code written once against module-level names (a robot's equations against
the uniform interval API ``add``, ``mul``, ...; a tracker template against
its ``robot_*`` / ``eq_*`` placeholders) is specialised by copying each of
its functions with another globals dict, where those names are bound to one
backend's functions or one robot's compiled hooks.  Copies rather than
closures or function arguments because numba's disk cache keys a function on
its globals being plain module-level objects (closures and functions passed
as arguments are compiled again in every process); each copy is named
``<name>__<suffix>`` so the cache entries of two specialisations never
collide.  Used by ``robots/equations.py`` (``bind``),
``tracker/generic_hooks.py`` and ``tracker/compiled.py``.

Nothing here knows what is bound: numba is the caller's business (``wrap``).
"""

from __future__ import annotations

import types
from typing import Callable

__all__ = ["rebind", "rebind_all"]


def rebind(f0: types.FunctionType, namespace: dict, suffix: str, name: str | None = None) -> types.FunctionType:
    """A copy of ``f0`` whose globals are ``namespace``, named ``name`` (default ``f0``'s) and
    qualified ``<name>__<suffix>``; its module is kept."""
    name = f0.__name__ if name is None else name
    f = types.FunctionType(f0.__code__, namespace, name, f0.__defaults__, f0.__closure__)
    f.__qualname__ = f"{name}__{suffix}"
    f.__module__ = f0.__module__
    return f


def rebind_all(functions: dict[str, types.FunctionType], namespace: dict, suffix: str,
               wrap: Callable[[str, types.FunctionType], object] | None = None) -> dict:
    """:func:`rebind` every function of ``functions`` (name -> function) into ``namespace``, in order.

    Each copy (``wrap(name, copy)`` when given, e.g. numba's ``njit``) is put
    into ``namespace`` under its name as it is made, so the copies call one
    another; returns them by name.
    """
    out = {}
    for name, f0 in functions.items():
        f = rebind(f0, namespace, suffix, name)
        namespace[name] = out[name] = f if wrap is None else wrap(name, f)
    return out
