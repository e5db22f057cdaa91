"""Set operations, measures and the certain / possible comparisons.

Comparisons are two-sided on purpose: ``certainly_lt(a, b)`` is true when
every member of ``a`` is below every member of ``b``; ``possibly_lt`` when
some member is.  Their negations are not each other.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval._round import down, up
from ampt_cli.interval.core import Interval, as_interval

__all__ = [
    "hull",
    "intersect",
    "is_empty",
    "width",
    "mid",
    "rad",
    "mag",
    "contains",
    "subset",
    "interior",
    "inflate",
    "certainly_pos",
    "certainly_neg",
    "certainly_lt",
    "possibly_zero",
    "max_width",
    "split",
]


def is_empty(a) -> np.ndarray:
    """Boolean array: which entries are empty."""
    return np.isnan(as_interval(a).lo)


def hull(a, b) -> Interval:
    """Smallest interval containing both (empty is the neutral element)."""
    a, b = as_interval(a), as_interval(b)
    return Interval._unsafe(np.fmin(a.lo, b.lo), np.fmax(a.hi, b.hi))


def intersect(a, b) -> Interval:
    """Intersection (empty where disjoint or where an operand is empty)."""
    a, b = as_interval(a), as_interval(b)
    lo = np.maximum(a.lo, b.lo)
    hi = np.minimum(a.hi, b.hi)
    with np.errstate(invalid="ignore"):
        dead = ~(lo <= hi)
    if dead.any():
        lo = np.where(dead, np.nan, lo)
        hi = np.where(dead, np.nan, hi)
    return Interval._unsafe(lo, hi)


def width(a) -> np.ndarray:
    """``hi - lo`` rounded up (NaN for empty)."""
    a = as_interval(a)
    with np.errstate(invalid="ignore"):
        return up(a.hi - a.lo)


def max_width(a, axis=-1) -> np.ndarray:
    """Largest width along ``axis`` (NaN if any entry is empty)."""
    return np.max(width(a), axis=axis)


def mid(a) -> np.ndarray:
    """A float inside each interval, near its centre (not an enclosure).

    Unbounded sides give 0 for the whole line and the largest finite float
    toward the bounded end for half-lines.
    """
    a = as_interval(a)
    with np.errstate(invalid="ignore", over="ignore"):
        m = 0.5 * a.lo + 0.5 * a.hi  # halves first: no overflow
    m = np.where(np.isinf(a.lo) & np.isinf(a.hi), 0.0, m)
    m = np.where(np.isinf(m), np.sign(m) * np.finfo(np.float64).max, m)
    return np.clip(m, a.lo, a.hi)


def rad(a) -> np.ndarray:
    """An upper bound of the radius: the larger distance from ``mid`` to a bound."""
    a = as_interval(a)
    m = mid(a)
    with np.errstate(invalid="ignore"):
        return np.maximum(up(m - a.lo), up(a.hi - m))


def mag(a) -> np.ndarray:
    """Magnitude: largest absolute value of a member."""
    a = as_interval(a)
    return np.fmax(np.abs(a.lo), np.abs(a.hi))


def contains(a, x) -> np.ndarray:
    """Whether the float ``x`` is a member (False for empty)."""
    a = as_interval(a)
    x = np.asarray(x, dtype=np.float64)
    return (a.lo <= x) & (x <= a.hi)


def subset(a, b) -> np.ndarray:
    """``a ⊆ b`` (empty is a subset of everything)."""
    a, b = as_interval(a), as_interval(b)
    return np.isnan(a.lo) | ((b.lo <= a.lo) & (a.hi <= b.hi))


def interior(a, b) -> np.ndarray:
    """``a`` inside the interior of ``b``: strict at finite bounds (1788 ``interior``)."""
    a, b = as_interval(a), as_interval(b)
    left = (b.lo < a.lo) | ((b.lo == -np.inf) & (a.lo == -np.inf))
    right = (a.hi < b.hi) | ((b.hi == np.inf) & (a.hi == np.inf))
    return np.isnan(a.lo) | (left & right)


def inflate(a, delta: float, eps: float) -> Interval:
    """``mid + delta (a - mid) + eps [-1, 1]`` (Algorithm 1), rounded outward.

    The result always contains ``a`` for ``delta >= 1``, ``eps >= 0``.
    """
    a = as_interval(a)
    m = mid(a)
    with np.errstate(invalid="ignore", over="ignore"):
        lo = down(down(m - up(delta * up(m - a.lo))) - eps)
        hi = up(up(m + up(delta * up(a.hi - m))) + eps)
    return Interval._unsafe(np.minimum(lo, a.lo), np.maximum(hi, a.hi))


def certainly_pos(a) -> np.ndarray:
    """Every member > 0."""
    return as_interval(a).lo > 0


def certainly_neg(a) -> np.ndarray:
    """Every member < 0."""
    return as_interval(a).hi < 0


def certainly_lt(a, b) -> np.ndarray:
    """Every member of ``a`` below every member of ``b``."""
    return as_interval(a).hi < as_interval(b).lo


def possibly_zero(a) -> np.ndarray:
    """0 is a member."""
    return contains(a, 0.0)


def split(a, n: int, axis_index: int) -> Interval:
    """Cut component ``axis_index`` (last axis) into ``n`` equal-width cells.

    Returns shape ``(n,) + a.shape``: cell ``j`` covers
    ``[lo + j w, lo + (j+1) w]`` with shared cut points, so the cells cover
    ``a`` exactly.
    """
    a = as_interval(a)
    lo = a.lo[..., axis_index]
    hi = a.hi[..., axis_index]
    with np.errstate(invalid="ignore"):  # empty rows stay NaN
        cuts = [lo + (hi - lo) * (j / n) for j in range(n + 1)]
    cuts[0], cuts[-1] = lo, hi  # exact ends
    out_lo = np.broadcast_to(a.lo, (n,) + a.shape).copy()
    out_hi = np.broadcast_to(a.hi, (n,) + a.shape).copy()
    for j in range(n):
        out_lo[j, ..., axis_index] = cuts[j]
        out_hi[j, ..., axis_index] = cuts[j + 1]
    return Interval._unsafe(out_lo, out_hi)
