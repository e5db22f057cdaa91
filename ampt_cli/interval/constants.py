"""Enclosures of decimal constants.

``0.118`` is not a double: the nearest double may lie on either side of the
decimal.  ``enclose_decimal`` returns the tightest float pair ``(lo, hi)``
containing the exact value of its text, compared exactly with
``fractions.Fraction`` (no rounding-mode assumption).
"""

from __future__ import annotations

import math
import sys
from decimal import Decimal
from fractions import Fraction

__all__ = ["enclose_decimal", "enclose_fraction", "PI", "TWO_PI", "HALF_PI"]


def enclose_fraction(value: Fraction) -> tuple[float, float]:
    """Tightest ``(lo, hi)`` floats with ``lo <= value <= hi``."""
    try:
        f = float(value)  # correctly rounded to nearest by CPython
    except OverflowError:  # beyond the float range: an unbounded side
        big = sys.float_info.max
        return (big, math.inf) if value > 0 else (-math.inf, -big)
    if math.isinf(f):
        big = sys.float_info.max
        return (big, math.inf) if value > 0 else (-math.inf, -big)
    exact = Fraction(f)
    if exact == value:
        return f, f
    if exact > value:
        return math.nextafter(f, -math.inf), f
    return f, math.nextafter(f, math.inf)


def enclose_decimal(text: str | Decimal | int | float) -> tuple[float, float]:
    """Enclosure of the exact value of a decimal literal.

    A ``float`` argument is taken as the exact double it is (it carries no
    decimal text any more); pass strings or ``Decimal`` to keep the text.
    """
    if isinstance(text, float):
        if math.isnan(text):
            raise ValueError("NaN is not a number")
        return text, text
    if isinstance(text, bool):
        raise TypeError("bool is not a number")
    if isinstance(text, int):
        return enclose_fraction(Fraction(text))
    d = Decimal(text) if not isinstance(text, Decimal) else text
    if not d.is_finite():
        raise ValueError(f"{text!r} is not a finite number")
    return enclose_fraction(Fraction(d))


# pi to 50 digits; its enclosure is two adjacent doubles.
_PI_TEXT = "3.14159265358979323846264338327950288419716939937510"
_PI_ERR = Fraction(1, 10**50)  # |pi - _PI_TEXT| < 1e-50


def _enclose_with_error(center: Fraction, err: Fraction) -> tuple[float, float]:
    lo, _ = enclose_fraction(center - err)
    _, hi = enclose_fraction(center + err)
    return lo, hi


PI = _enclose_with_error(Fraction(Decimal(_PI_TEXT)), _PI_ERR)
TWO_PI = _enclose_with_error(2 * Fraction(Decimal(_PI_TEXT)), 2 * _PI_ERR)
HALF_PI = _enclose_with_error(Fraction(Decimal(_PI_TEXT)) / 2, _PI_ERR / 2)
