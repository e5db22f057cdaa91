"""Robot equations written once, bound to a backend: numpy batches or compiled numba code.

A robot's equations module (``robots/rpr3_equations.py``) holds plain Python
functions that call the uniform interval API (``interval/ops.py``:
``add(a, b, f)``, ``mul``, ``cos``, ...) through module-level names, and lists
them in ``EQUATIONS``.  :func:`bind` copies every listed function with its
globals re-bound to one backend's API (``interval/rebind.py``):

* ``"numpy"``: ``interval/ops.py``, the batched core: the functions run on
  :class:`~ampt_cli.interval.Interval` batches (the reference the generic
  tracker uses through ``robots/generic.py``);
* ``"numba"``: ``interval/jit_ops.py``, the scalar compiled primitives: each
  copy is compiled with numba (disk cache), intervals being ``(lo, hi)``
  tuples, for the compiled step (``tracker/generic_hooks.py``).  Each is
  compiled once as a function of its own, which LLVM may inline: numba's
  inliner would compile it again at every call site (it did; the first
  compile took half again as long).

Copies, not the module's own functions, because numba caches neither
closures nor functions passed as arguments, but does cache a function whose
globals are plain module objects; the copies get a name per robot
(``lce__rpr3``) so their cache entries never collide.
"""

from __future__ import annotations

import types

from ampt_cli.interval.rebind import rebind_all

__all__ = ["bind"]

_BOUND: dict[tuple[str, str], types.SimpleNamespace] = {}
_INLINE = frozenset({"pose_tuple", "joint_tuple", "param_tuple", "dyn_tuple"})
"""The compiled functions inlined into their callers by numba (the others are left to LLVM's inliner)."""


def bind(module: types.ModuleType, backend: str) -> types.SimpleNamespace:
    """The functions of ``module.EQUATIONS`` (and its private helpers) bound to ``backend``."""
    key = (module.__name__, backend)
    if key in _BOUND:
        return _BOUND[key]
    if backend == "numpy":
        from ampt_cli.interval import ops as api
    elif backend == "numba":
        from ampt_cli.interval import jit_ops as api
    else:
        raise ValueError(f"unknown backend {backend!r}")
    g = dict(vars(module))
    g.update({name: getattr(api, name) for name in api.__all__})
    suffix = module.__name__.rsplit(".", 1)[-1].replace("_equations", "")
    functions = {n: v for n, v in vars(module).items()
                 if isinstance(v, types.FunctionType) and v.__module__ == module.__name__}
    if backend == "numba":
        from numba import njit

        def wrap(name, f):
            return njit(cache=True, error_model="numpy", inline="always" if name in _INLINE else "never")(f)
    else:
        wrap = None
    out = rebind_all(functions, g, suffix, wrap)
    ns = types.SimpleNamespace(**out, module=module, backend=backend)
    _BOUND[key] = ns
    return ns
