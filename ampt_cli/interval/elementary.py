"""Elementary functions: sqrt, sin, cos, abs, sign, min, max.

``np.sqrt`` is correctly rounded (IEEE), so one ulp outward suffices.
``np.sin`` / ``np.cos`` come from the C library or numpy's SIMD kernels,
which are not correctly rounded: measured at <= 0.52 ulp with glibc, and
documented at up to 4 ulp for the AVX-512 paths.  Their endpoint values are
therefore widened by ``TRIG_ULPS`` = 5 ulps (4 documented + 1 of margin) and
clipped to [-1, 1].  Extrema inside the interval are found against an
enclosure of pi: when the test cannot decide, the extremum is taken as
present, which is wider but never wrong.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval._round import down, down_ulps, up, up_ulps
from ampt_cli.interval.constants import HALF_PI, PI, TWO_PI
from ampt_cli.interval.core import Interval, as_interval

__all__ = ["sqrt", "sin", "cos", "iabs", "sign", "imin", "imax", "TRIG_ULPS"]

TRIG_ULPS = 5
# beyond this magnitude the float period count is too coarse to place the
# extrema; the result is then [-1, 1] (sound, and irrelevant for joint angles)
_TRIG_MAX_ARG = 2.0**40


def sqrt(a) -> Interval:
    """Square root over the part of ``a`` in [0, inf) (empty if none)."""
    a = as_interval(a)
    lo = np.maximum(a.lo, 0.0)
    dead = ~(a.hi >= 0)  # also NaN
    with np.errstate(invalid="ignore"):
        r_lo = np.maximum(down(np.sqrt(lo)), 0.0)
        r_hi = up(np.sqrt(np.maximum(a.hi, 0.0)))
    if dead.any():
        r_lo = np.where(dead, np.nan, r_lo)
        r_hi = np.where(dead, np.nan, r_hi)
    return Interval._unsafe(r_lo, r_hi)


def _contains_point(a_lo, a_hi, offset: tuple[float, float]):
    """Whether ``offset + 2 k pi`` may lie in ``[a_lo, a_hi]`` for some integer k.

    Candidates k around the float estimate are checked with enclosures of
    ``offset + 2 k pi``; "may" errs towards True.
    """
    with np.errstate(invalid="ignore"):
        k0 = np.ceil((a_lo - offset[0]) / TWO_PI[0])
    hit = np.zeros(np.shape(a_lo), dtype=bool)
    for dk in (-1.0, 0.0, 1.0):
        k = k0 + dk
        # enclosure of k * 2pi: the product of the point k by [2pi]
        p1 = k * TWO_PI[0]
        p2 = k * TWO_PI[1]
        t_lo = down(down(np.minimum(p1, p2)) + offset[0])
        t_hi = up(up(np.maximum(p1, p2)) + offset[1])
        hit |= (t_hi >= a_lo) & (t_lo <= a_hi)
    return hit


def _trig(a: Interval, fn, max_at: tuple[float, float], min_at: tuple[float, float]) -> Interval:
    with np.errstate(invalid="ignore"):
        f_lo = fn(a.lo)
        f_hi = fn(a.hi)
    lo = down_ulps(np.minimum(f_lo, f_hi), TRIG_ULPS)
    hi = up_ulps(np.maximum(f_lo, f_hi), TRIG_ULPS)
    with np.errstate(invalid="ignore"):
        wide = (up(a.hi - a.lo) >= TWO_PI[0]) | ~(np.abs(a.lo) < _TRIG_MAX_ARG) | ~(np.abs(a.hi) < _TRIG_MAX_ARG)
    hi = np.where(wide | _contains_point(a.lo, a.hi, max_at), 1.0, hi)
    lo = np.where(wide | _contains_point(a.lo, a.hi, min_at), -1.0, lo)
    lo = np.clip(lo, -1.0, 1.0)
    hi = np.clip(hi, -1.0, 1.0)
    dead = np.isnan(a.lo)
    if dead.any():
        lo = np.where(dead, np.nan, lo)
        hi = np.where(dead, np.nan, hi)
    return Interval._unsafe(lo, hi)


_NEG_HALF_PI = (-HALF_PI[1], -HALF_PI[0])
_ZERO = (0.0, 0.0)


def sin(a) -> Interval:
    """Sine; maxima at pi/2 + 2k pi, minima at -pi/2 + 2k pi."""
    return _trig(as_interval(a), np.sin, HALF_PI, _NEG_HALF_PI)


def cos(a) -> Interval:
    """Cosine; maxima at 2k pi, minima at pi + 2k pi."""
    return _trig(as_interval(a), np.cos, _ZERO, PI)


def iabs(a) -> Interval:
    """``|a|`` (exact)."""
    a = as_interval(a)
    lo = np.where(a.lo >= 0, a.lo, np.where(a.hi <= 0, -a.hi, 0.0))
    hi = np.fmax(np.abs(a.lo), np.abs(a.hi))
    lo = np.where(np.isnan(a.lo), np.nan, lo)
    return Interval._unsafe(lo, np.where(np.isnan(a.lo), np.nan, hi))


def sign(a) -> Interval:
    """Set-valued sign for Coulomb friction (eq. 38): [-1, 1] whenever ``a`` contains 0.

    At zero velocity dry friction can take any value in [-Fs, Fs], so the
    sign of 0 is the whole [-1, 1], not the point 0 of IEEE 1788's ``sign``
    (which gives [0, 1] on [0, c]); ours contains the standard's result.
    """
    a = as_interval(a)
    lo = np.where(a.lo > 0, 1.0, -1.0)
    hi = np.where(a.hi < 0, -1.0, 1.0)
    dead = np.isnan(a.lo)
    return Interval._unsafe(np.where(dead, np.nan, lo), np.where(dead, np.nan, hi))


def imin(a, b) -> Interval:
    """Elementwise minimum (exact)."""
    a, b = as_interval(a), as_interval(b)
    return Interval._unsafe(np.minimum(a.lo, b.lo), np.minimum(a.hi, b.hi))


def imax(a, b) -> Interval:
    """Elementwise maximum (exact)."""
    a, b = as_interval(a), as_interval(b)
    return Interval._unsafe(np.maximum(a.lo, b.lo), np.maximum(a.hi, b.hi))
