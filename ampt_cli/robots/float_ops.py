"""The uniform API of robot equations on plain floats: the equations bound to float64 (numpy, batched).

The same names and signatures as ``interval/ops.py`` (``add(a, b, f)``,
``cos(a, f)``, ...), on numpy floats or arrays that broadcast: a robot's
equations bound to this module (``robots/equations.bind(module, "float")``)
are its point model, written once with its interval models
(``robots/float_model.py``).  The set operations of the contractors have no
float meaning and return their argument (``intersect(a, b)`` is ``a``,
``sqr_rev(c, x)`` is ``x``); ``sign`` is numpy's (0 at 0).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "point", "make", "lo", "hi", "add", "sub", "mul", "div", "sqr", "sqrt", "scale", "neg", "cos", "sin",
    "sign", "intersect", "hull", "sqr_rev", "mul_rev", "mid", "empty", "possibly_zero", "certainly_pos",
    "certainly_neg", "BACKEND",
]

BACKEND = "float"


def point(c):
    return np.asarray(c, dtype=np.float64)


def make(lo, hi):
    """A float from the bounds of a point interval (its lower bound)."""
    return np.asarray(lo, dtype=np.float64)


def lo(a):
    return a


def hi(a):
    return a


def add(a, b, f):
    return a + b


def sub(a, b, f):
    return a - b


def mul(a, b, f):
    return a * b


def div(a, b, f):
    return a / b


def sqr(a, f):
    return a * a


def sqrt(a, f):
    return np.sqrt(a)


def scale(a, c, f):
    return a * c


def neg(a):
    return -a


def cos(a, f):
    return np.cos(a)


def sin(a, f):
    return np.sin(a)


def sign(a):
    return np.sign(a)


def intersect(a, b):
    return a


def hull(a, b):
    return a


def sqr_rev(c, x, f):
    return x


def mul_rev(b, c, x, f):
    return x


def mid(a):
    return a


def empty(a):
    return np.isnan(a)


def possibly_zero(a):
    return np.asarray(a) == 0


def certainly_pos(a):
    return np.asarray(a) > 0


def certainly_neg(a):
    return np.asarray(a) < 0
