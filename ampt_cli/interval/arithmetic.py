"""The four operations, negation, square and sums (IEEE 1788 Table 9.1 forms).

Each bound is the float result moved one ulp outward (``_round``), which
encloses the exact result in any rounding mode, including over- and
underflow.  Empty operands (NaN) give empty results.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval._round import down, up
from ampt_cli.interval.core import Interval, as_interval

__all__ = ["add", "sub", "mul", "div", "neg", "sqr", "recip", "isum", "scale"]


def _pair(a, b) -> tuple[Interval, Interval]:
    return as_interval(a), as_interval(b)


def add(a, b) -> Interval:
    """``a + b``."""
    a, b = _pair(a, b)
    with np.errstate(invalid="ignore"):
        return Interval._unsafe(down(a.lo + b.lo), up(a.hi + b.hi))


def sub(a, b) -> Interval:
    """``a - b``."""
    a, b = _pair(a, b)
    with np.errstate(invalid="ignore"):
        return Interval._unsafe(down(a.lo - b.hi), up(a.hi - b.lo))


def neg(a) -> Interval:
    """``-a`` (exact)."""
    a = as_interval(a)
    return Interval._unsafe(-a.hi, -a.lo)


def mul(a, b) -> Interval:
    """``a * b``.

    ``fmin`` / ``fmax`` skip the NaN of ``0 * inf`` (whose limit the standard
    takes as 0); the only case left all-NaN is a zero interval times a
    doubly unbounded one, which is set to 0.
    """
    a, b = _pair(a, b)
    if b.lo is b.hi and not np.isinf(a.lo).any() and not np.isinf(a.hi).any():
        return _mul_point(a, b.lo)
    if a.lo is a.hi and not np.isinf(b.lo).any() and not np.isinf(b.hi).any():
        return _mul_point(b, a.lo)
    with np.errstate(invalid="ignore", over="ignore"):
        p1 = a.lo * b.lo
        p2 = a.lo * b.hi
        p3 = a.hi * b.lo
        p4 = a.hi * b.hi
        lo = np.fmin(np.fmin(p1, p2), np.fmin(p3, p4))
        hi = np.fmax(np.fmax(p1, p2), np.fmax(p3, p4))
    nan = np.isnan(lo)
    if nan.any():
        zero = nan & ~np.isnan(a.lo) & ~np.isnan(b.lo)
        lo = np.where(zero, 0.0, lo)
        hi = np.where(zero, 0.0, hi)
    return Interval._unsafe(down(lo), up(hi))


def _mul_point(a: Interval, c: np.ndarray) -> Interval:
    """``a * c`` for a point array ``c`` and a bounded ``a``: two products, not four.

    Used when an operand was built as a point (its two bound arrays are one
    object), e.g. a float preconditioner; NaN (empty) propagates.
    """
    with np.errstate(invalid="ignore", over="ignore"):
        p1 = a.lo * c
        p2 = a.hi * c
    return Interval._unsafe(down(np.minimum(p1, p2)), up(np.maximum(p1, p2)))


def scale(a, c: float) -> Interval:
    """``c * a`` for an exact float scalar ``c`` (one product per bound)."""
    a = as_interval(a)
    if c == 0:  # {0} for every non-empty a, also unbounded ones (0 * inf would be NaN)
        z = np.where(np.isnan(a.lo), np.nan, 0.0)
        return Interval._unsafe(z, z.copy())
    if c >= 0:
        return Interval._unsafe(down(a.lo * c), up(a.hi * c))
    return Interval._unsafe(down(a.hi * c), up(a.lo * c))


def div(a, b) -> Interval:
    """``a / b``, sound when ``b`` contains 0.

    Cases by the position of 0 in ``b`` (1788 Table 9.1 ``div``): ``b = [0, 0]``
    gives empty; 0 inside ``a`` with 0 in ``b`` gives the whole line; a
    divisor touching 0 at one end gives a half-line; a divisor straddling 0
    gives the whole line (the hull of the two half-lines).
    """
    a, b = _pair(a, b)
    a_lo, a_hi, b_lo, b_hi = np.broadcast_arrays(a.lo, a.hi, b.lo, b.hi)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        q1 = a_lo / b_lo
        q2 = a_lo / b_hi
        q3 = a_hi / b_lo
        q4 = a_hi / b_hi
        lo = np.fmin(np.fmin(q1, q2), np.fmin(q3, q4))
        hi = np.fmax(np.fmax(q1, q2), np.fmax(q3, q4))
    lo = down(lo)
    hi = up(hi)
    zero_in_b = (b_lo <= 0) & (b_hi >= 0)
    if zero_in_b.any():
        pos_a = a_lo > 0
        neg_a = a_hi < 0
        b_zero = (b_lo == 0) & (b_hi == 0)
        touch_lo = (b_lo == 0) & (b_hi > 0)  # b = [0, c]
        touch_hi = (b_lo < 0) & (b_hi == 0)  # b = [c, 0]
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            # b = [0, c]: a > 0 -> [a_lo / c, inf); a < 0 -> (-inf, a_hi / c]
            r_lo = np.where(touch_lo & pos_a, down(a_lo / b_hi), -np.inf)
            r_hi = np.where(touch_lo & neg_a, up(a_hi / b_hi), np.inf)
            # b = [c, 0]: a > 0 -> (-inf, a_lo / c]; a < 0 -> [a_hi / c, inf)
            r_hi = np.where(touch_hi & pos_a, up(a_lo / b_lo), r_hi)
            r_lo = np.where(touch_hi & neg_a, down(a_hi / b_lo), r_lo)
        lo = np.where(zero_in_b, r_lo, lo)
        hi = np.where(zero_in_b, r_hi, hi)
        a_zero = (a_lo == 0) & (a_hi == 0)  # 0 / b' = 0 for every b' != 0 in b
        lo = np.where(zero_in_b & a_zero, 0.0, lo)
        hi = np.where(zero_in_b & a_zero, 0.0, hi)
        dead = b_zero | np.isnan(a_lo) | np.isnan(b_lo)
        lo = np.where(dead, np.nan, lo)
        hi = np.where(dead, np.nan, hi)
    return Interval._unsafe(lo, hi)


def recip(b) -> Interval:
    """``1 / b``."""
    return div(Interval._unsafe(np.ones_like(as_interval(b).lo), np.ones_like(as_interval(b).lo)), b)


def sqr(a) -> Interval:
    """``a**2`` (tight: 0 when ``a`` contains 0)."""
    a = as_interval(a)
    with np.errstate(over="ignore"):
        l2 = a.lo * a.lo
        h2 = a.hi * a.hi
    pos = a.lo >= 0
    negv = a.hi <= 0
    lo = np.where(pos, l2, np.where(negv, h2, 0.0))
    hi = np.fmax(l2, h2)
    lo = np.maximum(down(lo), 0.0)  # a square is never negative
    lo = np.where(np.isnan(a.lo), np.nan, lo)
    return Interval._unsafe(lo, up(hi))


def isum(a: Interval, axis: int = -1) -> Interval:
    """Sum along an axis, rounding outward after every addition."""
    a = as_interval(a)
    lo = np.moveaxis(a.lo, axis, 0)
    hi = np.moveaxis(a.hi, axis, 0)
    s_lo, s_hi = lo[0], hi[0]
    with np.errstate(invalid="ignore"):
        for k in range(1, lo.shape[0]):
            s_lo = down(s_lo + lo[k])
            s_hi = up(s_hi + hi[k])
    return Interval._unsafe(np.asarray(s_lo), np.asarray(s_hi))
