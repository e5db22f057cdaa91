"""The one place where bounds are rounded outward.

``np.nextafter`` moves a float one ulp towards -inf / +inf.  After a single
IEEE operation (+ - * / sqrt, correctly rounded in *any* rounding mode to
within one ulp), one step outward encloses the exact result whatever the
CPU rounding mode is, so nothing here depends on process-wide state (codac
and pyibex change that state; see docs/architecture.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["down", "up", "down_ulps", "up_ulps"]

_NINF = -np.inf
_PINF = np.inf


def down(a):
    """Largest float strictly below ``a`` (``-inf`` stays; NaN stays NaN)."""
    return np.nextafter(a, _NINF)


def up(a):
    """Smallest float strictly above ``a`` (``+inf`` stays; NaN stays NaN)."""
    return np.nextafter(a, _PINF)


def down_ulps(a, k: int):
    """``a`` moved ``k`` ulps towards -inf (for libm results with k-ulp error)."""
    for _ in range(k):
        a = np.nextafter(a, _NINF)
    return a


def up_ulps(a, k: int):
    """``a`` moved ``k`` ulps towards +inf."""
    for _ in range(k):
        a = np.nextafter(a, _PINF)
    return a
