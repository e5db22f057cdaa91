"""The uniform interval API of robot equations written once: the compiled backend.

The same functions as ``interval/ops.py`` (see it) on intervals that are
``(lo, hi)`` tuples of floats, for numba: each calls its scalar twin in
``interval/jit.py``, which reproduces the batched core's floats, with the
rounding flag ``f`` (``fast``) the caller proved right before the kernel.
These one-line wrappers are left to LLVM's inliner, not numba's: numba's
``inline="always"`` copies and re-compiles a callee's IR at every call site,
and the hundreds of call sites of the equations made that most of a robot's
first compile.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ampt_cli.interval import jit as _j

__all__ = [
    "point", "make", "lo", "hi", "add", "sub", "mul", "div", "sqr", "sqrt", "scale", "neg", "cos", "sin",
    "sign", "intersect", "hull", "sqr_rev", "mul_rev", "mid", "empty", "possibly_zero", "certainly_pos",
    "certainly_neg", "BACKEND",
]

BACKEND = "numba"
_op = njit(cache=True, error_model="numpy")


@_op
def point(c):
    return (c, c)


@_op
def make(lo, hi):
    return (lo, hi)


@_op
def lo(a):
    return a[0]


@_op
def hi(a):
    return a[1]


@_op
def add(a, b, f):
    return _j.add(a[0], a[1], b[0], b[1], f)


@_op
def sub(a, b, f):
    return _j.sub(a[0], a[1], b[0], b[1], f)


@_op
def mul(a, b, f):
    # the sign cases of jit.mul give arithmetic.mul's floats, its point-operand path included
    return _j.mul(a[0], a[1], b[0], b[1], f)


@_op
def div(a, b, f):
    return _j.div(a[0], a[1], b[0], b[1], f)


@_op
def sqr(a, f):
    return _j.sqr(a[0], a[1], f)


@_op
def sqrt(a, f):
    return _j.sqrt(a[0], a[1], f)


@_op
def scale(a, c, f):
    return _j.scale(a[0], a[1], c, f)


@_op
def neg(a):
    return _j.neg(a[0], a[1])


@_op
def cos(a, f):
    return _j.cos(a[0], a[1], f)


@_op
def sin(a, f):
    return _j.sin(a[0], a[1], f)


@_op
def sign(a):
    return _j.sign(a[0], a[1])


@_op
def intersect(a, b):
    return _j.intersect(a[0], a[1], b[0], b[1])


@_op
def hull(a, b):
    return _j.hull(a[0], a[1], b[0], b[1])


@_op
def sqr_rev(c, x, f):
    return _j.sqr_rev(c[0], c[1], x[0], x[1], f)


@_op
def mul_rev(b, c, x, f):
    return _j.mul_rev(b[0], b[1], c[0], c[1], x[0], x[1], f)


@_op
def mid(a):
    return _j.mid(a[0], a[1])


@_op
def empty(a):
    return a[0] != a[0]


@_op
def possibly_zero(a):
    return _j.contains_zero(a[0], a[1])


@_op
def certainly_pos(a):
    return a[0] > 0


@_op
def certainly_neg(a):
    return a[1] < 0


_ = np  # numpy is numba's array module here
