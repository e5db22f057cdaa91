"""Algorithm 1 against hand-solvable inclusions, with arb as the reference.

The exact flows are written in arb (python-flint), never with the project's
interval code: ẍ ∈ [a, b] (constant), whose reachable set at t is
x0 + t v0 + t²/2 [a, b], and ẍ = -x, whose flow is a rotation.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

flint = pytest.importorskip("flint")
from flint import arb, ctx  # noqa: E402

from ampt_cli.inclusion import enclose_flow  # noqa: E402
from ampt_cli.interval import Interval  # noqa: E402


@pytest.fixture(autouse=True)
def _precise_arb():
    """Tight reference balls: 53-bit arb balls can poke out of a 1-ulp enclosure."""
    old = ctx.prec
    ctx.prec = 300
    yield
    ctx.prec = old


def _inside(value: arb, lo: float, hi: float) -> bool:
    """arb ball certainly inside [lo, hi]."""
    return bool(arb(lo) <= value.lower()) and bool(value.upper() <= arb(hi))


small = st.floats(-2.0, 2.0, allow_nan=False)
radius = st.floats(0.0, 0.5, allow_nan=False)
step = st.floats(1e-4, 0.2, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(x0=small, rx=radius, v0=small, rv=radius, a=small, ab=st.floats(0.0, 3.0), h=step)
def test_constant_acceleration_box(x0, rx, v0, rv, a, ab, h):
    b = a + ab
    X0 = Interval([[x0 - rx]], [[x0 + rx]])
    V0 = Interval([[v0 - rv]], [[v0 + rv]])
    H = Interval([h])
    res = enclose_flow(X0, V0, H, lambda x, v: Interval(np.full(x.shape, a), np.full(x.shape, b)))
    assert res.proved[0] and not res.empty[0]
    # corners of the exact reachable set at h and at sampled t in [0, h]
    for xs in (X0.lo[0, 0], X0.hi[0, 0]):
        for vs in (V0.lo[0, 0], V0.hi[0, 0]):
            for c in (a, b):
                exact_end = arb(xs) + arb(h) * arb(vs) + arb(h) ** 2 / 2 * arb(c)
                assert _inside(exact_end, res.x_end.lo[0, 0], res.x_end.hi[0, 0])
                assert _inside(arb(vs) + arb(h) * arb(c), res.v_end.lo[0, 0], res.v_end.hi[0, 0])
                for frac in (0.0, 0.3, 0.5, 0.9, 1.0):
                    t = arb(h) * arb(frac)
                    xt = arb(xs) + t * arb(vs) + t**2 / 2 * arb(c)
                    assert _inside(xt, res.x_whole.lo[0, 0], res.x_whole.hi[0, 0])
                    assert _inside(arb(vs) + t * arb(c), res.v_whole.lo[0, 0], res.v_whole.hi[0, 0])
    # the end-of-step enclosure is the exact reachable set up to rounding
    exact_w = 2 * rx + h * 2 * rv + h * h / 2 * ab
    assert res.x_end.hi[0, 0] - res.x_end.lo[0, 0] <= exact_w * (1 + 1e-9) + 1e-12


@settings(max_examples=150, deadline=None)
@given(x0=small, rx=radius, v0=small, rv=radius, h=step)
def test_harmonic_oscillator(x0, rx, v0, rv, h):
    X0 = Interval([[x0 - rx]], [[x0 + rx]])
    V0 = Interval([[v0 - rv]], [[v0 + rv]])
    res = enclose_flow(X0, V0, Interval([h]), lambda x, v: -x)
    assert res.proved[0]
    for xs in (X0.lo[0, 0], X0.hi[0, 0]):
        for vs in (V0.lo[0, 0], V0.hi[0, 0]):
            for frac in (0.0, 0.25, 0.5, 0.75, 1.0):
                t = arb(h) * arb(frac)
                xt = arb(xs) * t.cos() + arb(vs) * t.sin()
                vt = -arb(xs) * t.sin() + arb(vs) * t.cos()
                assert _inside(xt, res.x_whole.lo[0, 0], res.x_whole.hi[0, 0])
                assert _inside(vt, res.v_whole.lo[0, 0], res.v_whole.hi[0, 0])
                if frac == 1.0:
                    assert _inside(xt, res.x_end.lo[0, 0], res.x_end.hi[0, 0])
                    assert _inside(vt, res.v_end.lo[0, 0], res.v_end.hi[0, 0])


def test_batch_rows_are_independent():
    """Two runs in one batch give what each gives alone (masking, no mixing)."""
    X0 = Interval([[0.0], [1.0]], [[0.1], [1.2]])
    V0 = Interval([[0.0], [-1.0]], [[0.0], [1.0]])
    H = Interval([0.01, 0.02])
    both = enclose_flow(X0, V0, H, lambda x, v: -x)
    for i in range(2):
        one = enclose_flow(X0[i : i + 1], V0[i : i + 1], H[i : i + 1], lambda x, v: -x)
        np.testing.assert_array_equal(one.x_end.lo, both.x_end.lo[i : i + 1])
        np.testing.assert_array_equal(one.x_end.hi, both.x_end.hi[i : i + 1])


def test_empty_acceleration_is_reported_empty():
    X0 = Interval([[0.0]], [[1.0]])
    V0 = Interval([[0.0]], [[1.0]])
    res = enclose_flow(X0, V0, Interval([0.01]), lambda x, v: Interval(np.full(x.shape, np.nan)))
    assert res.empty[0] and not res.proved[0]


def test_unprovable_enclosure_is_not_proved():
    """ẍ = 1e6 x³ blows up: no guess box can be proved within kmax inflations."""
    X0 = Interval([[1.0]], [[2.0]])
    V0 = Interval([[0.0]], [[1.0]])

    def f(x, v):
        from ampt_cli.interval import mul

        return mul(mul(mul(x, x), x), Interval(1e6))

    res = enclose_flow(X0, V0, Interval([0.1]), f, kmax=10)
    assert not res.proved[0] and not res.empty[0]
