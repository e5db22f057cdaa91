"""The outward rounding holds whatever the CPU rounding mode is.

Another library in the process (codac, pyibex) may leave the CPU rounding
upward; these tests switch the mode with the C library's ``fesetround`` and
check small and large batches against exact rational arithmetic.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from ampt_cli.interval import Interval, add, mul
from ampt_cli.interval._round import down, up

_LARGE = 2048

# the `rounding` fixture (every CPU rounding mode in turn) is in conftest.py


def _data(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    a = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    b = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    a[:8] = [0.0, -0.0, 5e-324, -5e-324, 1e308, -1e308, 1.0, 3.0]
    b[:8] = [1e-310, 2.0, 5e-324, 1e300, 1e308, -1e308, 2.0**-53, 1.0 / 3.0]
    return a, b


@pytest.mark.parametrize("n", [11, _LARGE])
def test_add_mul_enclose_exact_results_in_every_mode(rounding, n):
    a, b = _data(n, 1)
    ia, ib = Interval(a), Interval(b)
    for op, exact in ((add, lambda x, y: x + y), (mul, lambda x, y: x * y)):
        r = op(ia, ib)
        for i in range(0, n, max(1, n // 300)):
            e = exact(Fraction(a[i]), Fraction(b[i]))
            lo, hi = r.lo[i], r.hi[i]
            assert (lo == -np.inf or Fraction(lo) <= e) and (hi == np.inf or e <= Fraction(hi)), (op, a[i], b[i])


def test_rounding_is_outward_at_special_values():
    a, _ = _data(_LARGE, 2)
    a = np.concatenate([a, [np.inf, -np.inf, np.nan]])
    lo, hi = down(a), up(a)
    fin = np.isfinite(a)
    assert np.all(lo[fin] < a[fin]) and np.all(hi[fin] > a[fin])
    assert lo[-3] == np.finfo(float).max and hi[-3] == np.inf
    assert lo[-2] == -np.inf and hi[-2] == -np.finfo(float).max
    assert np.isnan(lo[-1]) and np.isnan(hi[-1])
