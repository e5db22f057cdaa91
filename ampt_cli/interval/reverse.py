"""Reverse (backward) projections for forward-backward contractors (HC4).

``op_rev(..., x)`` returns the part of ``x`` that is consistent with the
forward operation's result (IEEE 1788 section 10.5.4 "reverse-mode"
elementary functions).  They never drop a consistent point.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval.arithmetic import div, neg, sub
from ampt_cli.interval.core import Interval, as_interval, entire
from ampt_cli.interval.elementary import sqrt
from ampt_cli.interval.setops import hull, intersect

__all__ = ["sqr_rev", "mul_rev", "add_rev", "abs_rev"]


def sqr_rev(c, x=None) -> Interval:
    """Members ``t`` of ``x`` with ``t**2`` in ``c``."""
    c = as_interval(c)
    x = entire(c.shape) if x is None else as_interval(x)
    r = sqrt(c)  # empty where c < 0
    return hull(intersect(x, r), intersect(x, neg(r)))


def abs_rev(c, x=None) -> Interval:
    """Members ``t`` of ``x`` with ``|t|`` in ``c``."""
    c = as_interval(c)
    x = entire(c.shape) if x is None else as_interval(x)
    pos = intersect(c, Interval._unsafe(np.zeros_like(c.lo), np.full_like(c.lo, np.inf)))
    return hull(intersect(x, pos), intersect(x, neg(pos)))


def mul_rev(b, c, x=None) -> Interval:
    """Members ``t`` of ``x`` with ``t * b' = c'`` for some ``b'`` in ``b``, ``c'`` in ``c``.

    Uses ``c / b``, whose zero-divisor cases are sound (a half-line or the
    whole line), so this is a superset of the tight 1788 ``mulRev``.  Where
    both ``b`` and ``c`` contain 0, every ``t`` qualifies (``t * 0 = 0``).
    """
    b, c = as_interval(b), as_interval(c)
    x = entire(c.shape) if x is None else as_interval(x)
    q = div(c, b)
    free = (b.lo <= 0) & (b.hi >= 0) & (c.lo <= 0) & (c.hi >= 0)
    if np.any(free):
        q = Interval._unsafe(np.where(free, -np.inf, q.lo), np.where(free, np.inf, q.hi))
    return intersect(x, q)


def add_rev(b, c, x=None) -> Interval:
    """Members ``t`` of ``x`` with ``t + b' = c'``: ``x ∩ (c - b)``."""
    b, c = as_interval(b), as_interval(c)
    x = entire(c.shape) if x is None else as_interval(x)
    return intersect(x, sub(c, b))
