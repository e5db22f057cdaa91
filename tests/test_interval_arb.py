"""Property tests of every interval operation against arb (python-flint).

The reference is never the project's own formula: each exact result range
is computed with arb balls at high precision from the exact float
endpoints, and every comparison is exact (``fractions.Fraction`` against
floats).  For an operation ``op`` and random batches of finite intervals:

* soundness: the arb enclosure of the exact range lies inside ours;
* sharpness: ours is at most a few ulps wider per side (2 for the IEEE
  operations, 8 for sin/cos, whose libm values are widened by TRIG_ULPS);
* empty operands give empty results;
* the width ratio ours / reference (floored at one ulp) stays small; its
  summary is printed in the failure message.
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, ctx
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st

from ampt_cli import interval as iv

PREC = 320  # bits: every float sum/product is (near-)exact, sin/cos balls are ~1e-90 wide
# explicit per-test settings (a loaded profile would leak into other modules' tests)
PROPERTY = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
TINY = 5e-324
FMAX = 1.7976931348623157e308
EPS = Fraction(1, 2**52)

RATIOS: dict[str, list[float]] = defaultdict(list)
RATIO_BOUND = {"default": 8.0, "sin": 40.0, "cos": 40.0, "inflate": 40.0, "isum": 40.0}


def stats(op: str) -> str:
    r = RATIOS[op]
    if not r:
        return f"{op}: no ratios recorded"
    fin = [x for x in r if math.isfinite(x)]
    return (
        f"{op}: {len(r)} ratios, median {statistics.median(fin) if fin else 'n/a'}, "
        f"max {max(r)}, > 2: {sum(x > 2 for x in r)}"
    )


# ------------------------------------------------------------------ exact helpers
def F(x: float):
    """Exact value of a float: a Fraction, or the float itself if infinite."""
    return x if math.isinf(x) else Fraction(x)


def _frac_of_exact(a: arb) -> Fraction:
    m, e = a.man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


class End:
    """Enclosure ``[a, b]`` (Fractions or ±inf) of one exact endpoint value."""

    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    @classmethod
    def of(cls, ball: arb) -> "End":
        if not ball.is_finite():
            raise ValueError(f"reference ball not finite: {ball}")
        return cls(_frac_of_exact(ball.lower()), _frac_of_exact(ball.upper()))

    @classmethod
    def exact(cls, v) -> "End":
        v = F(v) if isinstance(v, float) else Fraction(v)
        return cls(v, v)

    def __repr__(self):
        return f"End({_show(self.a)}..{_show(self.b)})"


def _show(v) -> str:
    return repr(_float(v))


def _isinf(v) -> bool:
    return isinstance(v, float) and math.isinf(v)


def _float(v) -> float:
    """Nearest float, saturating to ±inf beyond the float range."""
    try:
        return float(v)
    except OverflowError:
        return math.inf if v > 0 else -math.inf


def end_min(*es: End) -> End:
    return End(min(e.a for e in es), min(e.b for e in es))


def end_max(*es: End) -> End:
    return End(max(e.a for e in es), max(e.b for e in es))


NEG_INF = End(-math.inf, -math.inf)
POS_INF = End(math.inf, math.inf)


def steps(x: float, k: int, direction: float) -> float:
    for _ in range(k):
        x = math.nextafter(x, direction)
    return x


def check_range(op, lo, hi, ref_lo: End, ref_hi: End, ulps=2, tol_lo=0, tol_hi=0, where="", floor=None):
    """Ours ``[lo, hi]`` contains the reference and is at most ``ulps`` (or ``tol``) wider per side."""
    assert not math.isnan(lo) and not math.isnan(hi), f"{op}{where}: ours empty, reference [{ref_lo}, {ref_hi}]"
    assert F(lo) <= ref_lo.a and ref_hi.b <= F(hi), (
        f"{op}{where}: ours [{lo!r}, {hi!r}] does not contain reference [{ref_lo}, {ref_hi}]\n{stats(op)}"
    )
    if ulps is not None:
        ok_lo = F(steps(lo, ulps, math.inf)) >= ref_lo.b or (
            tol_lo and ref_lo.b - tol_lo <= F(lo) if not math.isinf(lo) else tol_lo and ref_lo.b - tol_lo < -FMAX
        )
        ok_hi = F(steps(hi, ulps, -math.inf)) <= ref_hi.a or (
            tol_hi and F(hi) <= ref_hi.a + tol_hi if not math.isinf(hi) else tol_hi and ref_hi.a + tol_hi > FMAX
        )
        assert ok_lo and ok_hi, (
            f"{op}{where}: ours [{lo!r}, {hi!r}] more than {ulps} ulps wider than [{ref_lo}, {ref_hi}]\n{stats(op)}"
        )
        record(op, lo, hi, ref_lo, ref_hi, floor)  # only where ours is meant to be sharp


def record(op, lo, hi, ref_lo: End, ref_hi: End, floor=None):
    """Width ratio ours / reference, the reference floored at one ulp of its magnitude (or ``floor``)."""
    if _isinf(ref_lo.a) or _isinf(ref_hi.b) or math.isinf(lo) or math.isinf(hi):
        return  # unbounded, or overflowed past the largest float (checked by the sharpness test)
    w_ref = ref_hi.b - ref_lo.a
    if floor is None:
        floor = Fraction(math.ulp(min(_float(max(abs(ref_lo.a), abs(ref_hi.b))), FMAX)))
    w = F(hi) - F(lo)
    r = _float(w / max(w_ref, floor))
    RATIOS[op].append(r)
    bound = RATIO_BOUND.get(op, RATIO_BOUND["default"])
    assert r <= bound, f"{op}: width ratio {r} > {bound} for ours [{lo!r}, {hi!r}]\n{stats(op)}"


def ball(x: float) -> arb:
    return arb(x)


# ------------------------------------------------------------------ strategies
SPECIAL = [
    0.0, -0.0, 1.0, -1.0, 2.0, -2.0, 0.5, 3.0, 0.1, 1 / 3, TINY, -TINY, 2.2250738585072014e-308,
    1e-300, -1e-300, 1e300, -1e300, FMAX, -FMAX, 2.0**53, -(2.0**53), 2.0**-1074 * 3, 1e-30, 1e30,
]

finite = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),  # hypothesis favours edge values
    st.floats(-1e3, 1e3),
    st.builds(math.ldexp, st.floats(-1.0, 1.0), st.integers(-1000, 1000)),  # 1e-300 .. 1e300
    st.integers(-(2**53), 2**53).map(float),
    st.sampled_from(SPECIAL),
    st.floats(-1e-300, 1e-300),
)


@st.composite
def interval(draw, nonempty=True):
    """A finite interval ``(lo, hi)``, or ``None`` (empty) when ``nonempty`` is False."""
    if not nonempty and draw(st.integers(0, 9)) == 0:
        return None
    kind = draw(st.integers(0, 5))
    x = draw(finite)
    if kind == 0:  # point
        return (x, x)
    if kind == 1:  # touching zero
        z = draw(st.sampled_from([0.0, -0.0]))
        return (z, abs(x)) if draw(st.booleans()) else (-abs(x), z)
    if kind == 2:  # near x, small width
        y = steps(x, draw(st.integers(0, 4)), math.inf)
        return (x, y) if y <= FMAX else (x, x)
    y = draw(finite)
    return (min(x, y), max(x, y))


@st.composite
def batch(draw, nargs=1, nonempty=False, elem=None, broadcast=True):
    """``nargs`` (lo, hi) array pairs of one shape: (), (n,) or (n, 2)."""
    elem = elem or [interval(nonempty=nonempty)] * nargs
    shape = draw(st.sampled_from([(), (1,), (3,), (5,), (2, 2), (4, 2)]))
    out = []
    for k in range(nargs):
        own = shape
        if broadcast and k > 0 and shape and draw(st.integers(0, 4)) == 0:
            own = ()  # a scalar operand broadcast against the batch
        items = [draw(elem[k]) for _ in range(int(np.prod(own)))]
        lo = np.array([np.nan if t is None else t[0] for t in items], dtype=float).reshape(own)
        hi = np.array([np.nan if t is None else t[1] for t in items], dtype=float).reshape(own)
        out.append((lo, hi))
    return out


def make(pair) -> iv.Interval:
    lo, hi = pair
    return iv.Interval._unsafe(np.array(lo, dtype=float), np.array(hi, dtype=float))


def elems(result: iv.Interval, *pairs):
    """Iterate over batch elements: (index, ours lo, ours hi, [(lo, hi) or None per operand])."""
    shape = np.broadcast_shapes(result.shape, *(np.shape(p[0]) for p in pairs))
    r_lo = np.broadcast_to(result.lo, shape)
    r_hi = np.broadcast_to(result.hi, shape)
    ops = [(np.broadcast_to(p[0], shape), np.broadcast_to(p[1], shape)) for p in pairs]
    for idx in np.ndindex(shape):
        args = []
        for lo, hi in ops:
            a, b = float(lo[idx]), float(hi[idx])
            args.append(None if math.isnan(a) else (a, b))
        yield idx, float(r_lo[idx]), float(r_hi[idx]), args


def assert_empty(op, lo, hi, idx):
    assert math.isnan(lo) and math.isnan(hi), f"{op}{idx}: empty operand but ours [{lo}, {hi}]"


def run_binary(op, fn, ref, data, ulps=2, sharp=None):
    """Check a binary op elementwise; ``ref(a, b)`` -> (End, End) or None (empty).

    ``sharp(a, b)`` says where the sharpness bound applies (default: everywhere).
    """
    a, b = data
    with np.errstate(all="ignore"):
        out = fn(make(a), make(b))
    assert out.shape == np.broadcast_shapes(np.shape(a[0]), np.shape(b[0]))
    with ctx.workprec(PREC):
        for idx, lo, hi, (x, y) in elems(out, a, b):
            if x is None or y is None:
                assert_empty(op, lo, hi, idx)
                continue
            r = ref(x, y)
            note(f"{op}{idx}: {x} {y} -> ours [{lo!r}, {hi!r}], ref {r}")
            if r is None:
                assert_empty(op, lo, hi, idx)
            else:
                u = ulps if sharp is None or sharp(x, y) else None
                check_range(op, lo, hi, *r, ulps=u, where=str(idx))


def run_unary(op, fn, ref, data, ulps=2):
    (a,) = data
    with np.errstate(all="ignore"):
        out = fn(make(a))
    assert out.shape == np.shape(a[0])
    with ctx.workprec(PREC):
        for idx, lo, hi, (x,) in elems(out, a):
            if x is None:
                assert_empty(op, lo, hi, idx)
                continue
            r = ref(x)
            note(f"{op}{idx}: {x} -> ours [{lo!r}, {hi!r}], ref {r}")
            if r is None:
                assert_empty(op, lo, hi, idx)
            else:
                check_range(op, lo, hi, *r, ulps=ulps, where=str(idx))


# ------------------------------------------------------------------ references (arb)
def ref_add(x, y):
    return End.of(ball(x[0]) + ball(y[0])), End.of(ball(x[1]) + ball(y[1]))


def ref_sub(x, y):
    return End.of(ball(x[0]) - ball(y[1])), End.of(ball(x[1]) - ball(y[0]))


def ref_mul(x, y):
    ps = [End.of(ball(p) * ball(q)) for p in x for q in y]
    return end_min(*ps), end_max(*ps)


def _q(p, q):
    return End.of(ball(p) / ball(q))


def ref_div(x, y):
    """Exact 1788 division ``{p / q : p in x, q in y, q != 0}`` as (End, End) or None."""
    (al, ah), (bl, bh) = x, y
    if bl == 0 and bh == 0:
        return None
    if bl > 0 or bh < 0:
        qs = [_q(p, q) for p in x for q in y]
        return end_min(*qs), end_max(*qs)
    if al == 0 and ah == 0:
        return End.exact(0), End.exact(0)
    if bl < 0 < bh:
        return NEG_INF, POS_INF
    if bl == 0:  # y = [0, bh], bh > 0
        if al > 0:
            return _q(al, bh), POS_INF
        if ah < 0:
            return NEG_INF, _q(ah, bh)
        if al == 0:
            return End.exact(0), POS_INF
        if ah == 0:
            return NEG_INF, End.exact(0)
        return NEG_INF, POS_INF
    # y = [bl, 0], bl < 0
    if al > 0:
        return NEG_INF, _q(al, bl)
    if ah < 0:
        return _q(ah, bl), POS_INF
    if al == 0:
        return NEG_INF, End.exact(0)
    if ah == 0:
        return End.exact(0), POS_INF
    return NEG_INF, POS_INF


def ref_sqr(x):
    lo, hi = x
    sq = [End.of(ball(lo) * ball(lo)), End.of(ball(hi) * ball(hi))]
    top = end_max(*sq)
    if lo <= 0 <= hi:
        return End.exact(0), top
    return end_min(*sq), top


def ref_sqrt(x):
    lo, hi = x
    if hi < 0:
        return None
    return End.of(ball(max(lo, 0.0)).sqrt()), End.of(ball(hi).sqrt())


def ref_neg(x):
    return End.exact(-x[1]), End.exact(-x[0])


def ref_abs(x):
    lo, hi = x
    top = End.exact(max(abs(lo), abs(hi)))
    if lo >= 0:
        return End.exact(lo), top
    if hi <= 0:
        return End.exact(-hi), top
    return End.exact(0), top


def ref_sign(x):
    """IEEE 1788 ``sign``: the exact range of the point function (0 at 0)."""
    s = [(-1 if v < 0 else (1 if v > 0 else 0)) for v in x]
    return End.exact(s[0]), End.exact(s[1])


def ref_min(x, y):
    return End.exact(min(x[0], y[0])), End.exact(min(x[1], y[1]))


def ref_max(x, y):
    return End.exact(max(x[0], y[0])), End.exact(max(x[1], y[1]))


def ref_intersect(x, y):
    lo, hi = max(x[0], y[0]), min(x[1], y[1])
    return None if lo > hi else (End.exact(lo), End.exact(hi))


# ------------------------------------------------------------------ the four operations
@PROPERTY
@given(batch(2))
def test_add(data):
    run_binary("add", iv.add, ref_add, data)


@PROPERTY
@given(batch(2))
def test_sub(data):
    run_binary("sub", iv.sub, ref_sub, data)


@PROPERTY
@given(batch(2))
def test_mul(data):
    run_binary("mul", iv.mul, ref_mul, data)


@st.composite
def divisor(draw):
    kind = draw(st.integers(0, 5))
    x = abs(draw(finite))
    if kind == 0:
        return (0.0, 0.0) if draw(st.booleans()) else (-0.0, 0.0)
    if kind == 1:  # touching zero from above / below, both signed zeros
        z = draw(st.sampled_from([0.0, -0.0]))
        return (z, x if x > 0 else 1.0) if draw(st.booleans()) else (-(x if x > 0 else 1.0), z)
    if kind == 2:  # straddling zero
        y = abs(draw(finite))
        return (-(x or TINY), y or TINY)
    return draw(interval())


@PROPERTY
@given(batch(2, elem=[interval(nonempty=False), st.one_of(divisor(), st.none())]))
def test_div(data):
    run_binary("div", iv.div, ref_div, data, sharp=_div_sharp)


def _div_sharp(x, y):
    """Ours is sharp except when 0 is in both operands (then it may return the whole line)."""
    (al, ah), (bl, bh) = x, y
    return not ((bl <= 0 <= bh) and (al <= 0 <= ah) and not (al == ah == 0))


@PROPERTY
@given(batch(2, nonempty=True, elem=[interval(), divisor()]), st.data())
def test_div_sampled_members(data, draw):
    """Quotients of sampled members (arb) lie in ours; independent of the case analysis."""
    a, b = data
    with np.errstate(all="ignore"):
        out = iv.div(make(a), make(b))
    with ctx.workprec(PREC):
        for idx, lo, hi, (x, y) in elems(out, a, b):
            for _ in range(3):
                p = draw.draw(st.sampled_from([v for v in (x[0], x[1], 0.5 * x[0] + 0.5 * x[1]) if x[0] <= v <= x[1]]))
                near = (y[0], y[1], 0.5 * y[0] + 0.5 * y[1], TINY, -TINY, 1.0, -1.0)
                cands = [q for q in near if y[0] <= q <= y[1] and q != 0]
                if not cands:
                    continue
                q = draw.draw(st.sampled_from(cands))
                r = End.of(ball(p) / ball(q))
                assert F(lo) <= r.a and r.b <= F(hi), f"div{idx}: {p}/{q} = {r} not in ours [{lo}, {hi}]"


@PROPERTY
@given(batch(1, elem=[divisor()]))
def test_recip(data):
    run_unary("recip", iv.recip, lambda y: ref_div((1.0, 1.0), y), data)


@PROPERTY
@given(batch(1))
def test_neg(data):
    run_unary("neg", iv.neg, ref_neg, data, ulps=0)
    run_unary("neg", lambda a: -a, ref_neg, data, ulps=0)


@PROPERTY
@given(batch(1))
def test_sqr(data):
    run_unary("sqr", iv.sqr, ref_sqr, data)


@PROPERTY
@given(batch(1))
def test_sqrt(data):
    run_unary("sqrt", iv.sqrt, ref_sqrt, data)


@PROPERTY
@given(batch(1))
def test_iabs(data):
    run_unary("iabs", iv.iabs, ref_abs, data, ulps=0)


@PROPERTY
@given(batch(1))
def test_sign(data):
    """Contains the 1788 sign, and is the set-valued sign of Coulomb friction: [-1, 1] when 0 is inside."""
    run_unary("sign", iv.sign, ref_sign, data, ulps=None)
    (a,) = data
    out = iv.sign(make(a))
    for idx, lo, hi, (x,) in elems(out, a):
        if x is None:
            continue
        expected = (1.0, 1.0) if x[0] > 0 else (-1.0, -1.0) if x[1] < 0 else (-1.0, 1.0)
        assert (lo, hi) == expected, f"sign{idx}: {x} -> [{lo}, {hi}], expected {expected}"


@PROPERTY
@given(batch(2))
def test_imin(data):
    run_binary("imin", iv.imin, ref_min, data, ulps=0)


@PROPERTY
@given(batch(2))
def test_imax(data):
    run_binary("imax", iv.imax, ref_max, data, ulps=0)


@PROPERTY
@given(batch(2))
def test_intersect(data):
    run_binary("intersect", iv.intersect, ref_intersect, data, ulps=0)


@PROPERTY
@given(batch(2))
def test_hull(data):
    """Hull: the smallest interval containing both; empty is neutral."""
    a, b = data
    out = iv.hull(make(a), make(b))
    for idx, lo, hi, (x, y) in elems(out, a, b):
        parts = [p for p in (x, y) if p is not None]
        if not parts:
            assert_empty("hull", lo, hi, idx)
            continue
        ref = End.exact(min(p[0] for p in parts)), End.exact(max(p[1] for p in parts))
        check_range("hull", lo, hi, *ref, ulps=0, where=str(idx))


@PROPERTY
@given(batch(1), st.one_of(finite, st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5])))
def test_scale(data, c):
    def ref(x):
        ps = [End.of(ball(c) * ball(v)) for v in x]
        return end_min(*ps), end_max(*ps)

    run_unary("scale", lambda a: iv.scale(a, c), ref, data)


# ------------------------------------------------------------------ measures
@PROPERTY
@given(batch(1))
def test_width(data):
    (a,) = data
    with np.errstate(all="ignore"):
        w = np.broadcast_to(iv.width(make(a)), np.shape(a[0]))
    with ctx.workprec(PREC):
        for idx in np.ndindex(np.shape(a[0])):
            lo, hi = float(a[0][idx]), float(a[1][idx])
            got = float(w[idx])
            if math.isnan(lo):
                assert math.isnan(got)
                continue
            exact = End.of(ball(hi) - ball(lo))
            assert F(got) >= exact.b, f"width{idx}: {got!r} below exact {exact} of [{lo}, {hi}]"
            assert F(steps(got, 2, -math.inf)) <= exact.a, f"width{idx}: {got!r} not tight for [{lo}, {hi}]"


@PROPERTY
@given(batch(1))
def test_mid_inside(data):
    (a,) = data
    m = np.broadcast_to(iv.mid(make(a)), np.shape(a[0]))
    for idx in np.ndindex(np.shape(a[0])):
        lo, hi, got = float(a[0][idx]), float(a[1][idx]), float(m[idx])
        if math.isnan(lo):
            assert math.isnan(got)
            continue
        assert lo <= got <= hi, f"mid{idx}: {got!r} not in [{lo}, {hi}]"
        centre = (F(lo) + F(hi)) / 2
        assert abs(F(got) - centre) <= EPS * max(abs(F(lo)), abs(F(hi))) + Fraction(TINY), (lo, hi, got)


@PROPERTY
@given(batch(1))
def test_rad(data):
    """``[mid - rad, mid + rad]`` covers the interval, and rad is within 2 ulps of that need."""
    (a,) = data
    x = make(a)
    with np.errstate(all="ignore"):
        m = np.broadcast_to(iv.mid(x), np.shape(a[0]))
        r = np.broadcast_to(iv.rad(x), np.shape(a[0]))
    for idx in np.ndindex(np.shape(a[0])):
        lo, hi, mm, rr = float(a[0][idx]), float(a[1][idx]), float(m[idx]), float(r[idx])
        if math.isnan(lo):
            assert math.isnan(rr)
            continue
        need = max(F(mm) - F(lo), F(hi) - F(mm))
        assert F(rr) >= need, f"rad{idx}: {rr!r} < {float(need)!r} for [{lo}, {hi}]"
        assert F(rr) >= (F(hi) - F(lo)) / 2
        assert F(steps(rr, 2, -math.inf)) <= need, f"rad{idx}: {rr!r} not tight for [{lo}, {hi}]"


@PROPERTY
@given(
    batch(1),
    st.one_of(st.floats(1.0, 10.0), st.sampled_from([1.0, 1.5, 2.0])),
    st.one_of(st.floats(0.0, 1.0), st.sampled_from([0.0, TINY, 1e-300, 1e-9, 1e-3, 1.0])),
)
def test_inflate(data, delta, eps):
    """Contains the input and ``mid + delta (x - mid) + eps [-1, 1]`` computed in arb."""
    (a,) = data
    x = make(a)
    with np.errstate(all="ignore"):
        out = iv.inflate(x, delta, eps)
        m = np.broadcast_to(iv.mid(x), np.shape(a[0]))
    with ctx.workprec(PREC):
        for idx, lo, hi, (xx,) in elems(out, a):
            if xx is None:
                assert_empty("inflate", lo, hi, idx)
                continue
            mm = float(m[idx])
            am, ad, ae = ball(mm), ball(delta), ball(eps)
            f_lo = End.of(am + ad * (ball(xx[0]) - am) - ae)
            f_hi = End.of(am + ad * (ball(xx[1]) - am) + ae)
            ref_lo = end_min(f_lo, End.exact(xx[0]))
            ref_hi = end_max(f_hi, End.exact(xx[1]))
            scale_lo = abs(F(mm)) + Fraction(delta) * (F(mm) - F(xx[0])) + Fraction(eps)
            scale_hi = abs(F(mm)) + Fraction(delta) * (F(xx[1]) - F(mm)) + Fraction(eps)
            # an intermediate beyond the float range is clamped or overflows: sound, not sharp
            u = 8 if max(scale_lo, scale_hi) <= FMAX / 2 else None
            check_range(
                "inflate", lo, hi, ref_lo, ref_hi, ulps=u,
                tol_lo=8 * EPS * scale_lo + 16 * Fraction(TINY), tol_hi=8 * EPS * scale_hi + 16 * Fraction(TINY),
                where=str(idx),
            )


@PROPERTY
@given(
    st.integers(1, 6).flatmap(
        lambda k: st.tuples(st.just(k), st.lists(interval(nonempty=False), min_size=3 * k, max_size=3 * k))
    ),
    st.sampled_from([-1, 0]),
)
def test_isum(data, axis):
    k, items = data
    lo = np.array([np.nan if t is None else t[0] for t in items]).reshape(3, k)
    hi = np.array([np.nan if t is None else t[1] for t in items]).reshape(3, k)
    if axis == 0:
        lo, hi = lo.T.copy(), hi.T.copy()
    with np.errstate(all="ignore"):
        out = iv.isum(make((lo, hi)), axis=axis)
    assert out.shape == (3,)
    with ctx.workprec(PREC):
        for i in range(3):
            row_lo = lo[i] if axis == -1 else lo[:, i]
            row_hi = hi[i] if axis == -1 else hi[:, i]
            got_lo, got_hi = float(out.lo[i]), float(out.hi[i])
            if np.isnan(row_lo).any():
                assert_empty("isum", got_lo, got_hi, i)
                continue
            s_lo = End.of(sum((ball(float(v)) for v in row_lo), arb(0)))
            s_hi = End.of(sum((ball(float(v)) for v in row_hi), arb(0)))
            n = len(row_lo) - 1
            m_lo = sum(abs(F(float(v))) for v in row_lo)
            m_hi = sum(abs(F(float(v))) for v in row_hi)
            t_lo = 2 * n * EPS * m_lo + 2 * n * Fraction(TINY)
            t_hi = 2 * n * EPS * m_hi + 2 * n * Fraction(TINY)
            # an overflowed partial sum is clamped to the largest float: sound but not sharp
            u = 2 if max(m_lo, m_hi) <= FMAX / 2 else None
            floor = max(Fraction(math.ulp(_float(min(max(m_lo, m_hi), FMAX)))), Fraction(TINY))
            check_range(
                "isum", got_lo, got_hi, s_lo, s_hi, ulps=u, tol_lo=t_lo, tol_hi=t_hi, where=str(i), floor=floor
            )


# ------------------------------------------------------------------ sin / cos
_PI_CACHE: dict[int, arb] = {}


def _pi() -> arb:
    p = ctx.prec
    if p not in _PI_CACHE:
        _PI_CACHE[p] = arb.pi()
    return _PI_CACHE[p]


def extremum_inside(lo: float, hi: float, offset_half_pis: int) -> bool:
    """Whether ``offset * pi/2 + 2 k pi`` lies in ``[lo, hi]`` for an integer k (decided in arb)."""
    pi = _pi()
    off = pi * offset_half_pis / 2
    q_lo = End.of((ball(lo) - off) / (2 * pi))
    q_hi = End.of((ball(hi) - off) / (2 * pi))
    k_lo, k_lo2 = math.ceil(q_lo.a), math.ceil(q_lo.b)
    k_hi, k_hi2 = math.floor(q_hi.a), math.floor(q_hi.b)
    assume(k_lo == k_lo2 and k_hi == k_hi2)  # undecided at this precision: vanishingly rare
    return k_lo <= k_hi


def _trig_ball(t: float, meth: str) -> End:
    """arb's enclosure of sin(t) / cos(t), clipped to [-1, 1] (the ball may poke out near ±1)."""
    e = End.of(getattr(ball(t), meth)())
    return End(max(e.a, Fraction(-1)), min(e.b, Fraction(1)))


_TRIG = {
    # name: (ours, arb method, offset of maxima, offset of minima) in units of pi/2
    "sin": (iv.sin, "sin", 1, -1),
    "cos": (iv.cos, "cos", 0, 2),
}


def _kpi2_near(lo: float, hi: float, limit: int = 8) -> list[float]:
    """Floats next to the multiples of pi/2 inside [lo, hi] (if there are few)."""
    if not (abs(lo) < 1e15 and abs(hi) < 1e15):
        return []
    half = math.pi / 2
    k0, k1 = math.ceil(lo / half) - 1, math.floor(hi / half) + 1
    if k1 - k0 > limit:
        return []
    out = []
    for k in range(k0, k1 + 1):
        c = k * half
        for t in (steps(c, 2, -math.inf), math.nextafter(c, -math.inf), c, math.nextafter(c, math.inf)):
            if lo <= t <= hi:
                out.append(t)
    return out


trig_lo = st.one_of(
    st.floats(-100.0, 100.0),
    st.builds(lambda k, d: k * (math.pi / 2) + d, st.integers(-2000, 2000), st.floats(-1e-9, 1e-9)),
    st.floats(-1e12, 1e12),
    finite,
)
trig_width = st.one_of(
    st.just(0.0), st.floats(0.0, 1e-12), st.floats(0.0, 1.0), st.floats(0.0, 7.0),
    st.sampled_from([math.pi, 2 * math.pi, math.nextafter(2 * math.pi, 0.0), math.pi / 2]), st.floats(0.0, 1e3),
)


@st.composite
def trig_interval(draw):
    lo = draw(trig_lo)
    w = draw(trig_width)
    hi = lo + w
    if not math.isfinite(hi) or hi < lo:
        hi = lo
    return (lo, hi)


@pytest.mark.parametrize("name", ["sin", "cos"])
@PROPERTY
@given(data=batch(1, elem=[st.one_of(trig_interval(), st.none())], broadcast=False), pick=st.data())
def test_trig(name, data, pick):
    fn = _TRIG[name][0]
    (a,) = data
    with np.errstate(all="ignore"):
        out = fn(make(a))
    assert out.shape == np.shape(a[0])
    with ctx.workprec(PREC):
        for idx, lo, hi, (x,) in elems(out, a):
            if x is None:
                assert_empty(name, lo, hi, idx)
                continue
            pts = [pick.draw(st.floats(x[0], x[1])) for _ in range(4)] if x[0] < x[1] else []
            check_trig(name, lo, hi, x, idx, pts)


def check_trig(name, lo, hi, x, idx, extra_points=()):
    """One element of sin/cos: (a) members inside, (b) sharp against the true range."""
    _, meth, max_at, min_at = _TRIG[name]
    xl, xh = x
    note(f"{name}{idx}: [{xl!r}, {xh!r}] -> ours [{lo!r}, {hi!r}]")
    assert -1.0 <= lo <= hi <= 1.0, f"{name}{idx}: [{lo}, {hi}] not within [-1, 1]"
    # (a) members: the ends, the floats next to k pi/2 inside, sampled points
    pts = [xl, xh] + _kpi2_near(xl, xh) + list(extra_points)
    for t in pts:
        v = _trig_ball(t, meth)
        assert F(lo) <= v.a and v.b <= F(hi), f"{name}{idx}: {name}({t!r}) = {v} outside ours [{lo}, {hi}]"
    # (b) sharpness against the true range, when ours is meant to be sharp
    if max(abs(xl), abs(xh)) >= 2.0**40 or xh - xl >= 2 * math.pi:
        return
    ends = [_trig_ball(t, meth) for t in (xl, xh)]
    has_max, has_min = extremum_inside(xl, xh, max_at), extremum_inside(xl, xh, min_at)
    true_hi = End.exact(1) if has_max else end_max(*ends)
    true_lo = End.exact(-1) if has_min else end_min(*ends)
    if has_max:
        assert hi == 1.0, f"{name}{idx}: maximum inside [{xl!r}, {xh!r}] but ours hi {hi!r}"
    if has_min:
        assert lo == -1.0, f"{name}{idx}: minimum inside [{xl!r}, {xh!r}] but ours lo {lo!r}"
    tol_hi = 8 * Fraction(math.ulp(float(true_hi.a))) + Fraction(1e-300)
    tol_lo = 8 * Fraction(math.ulp(float(true_lo.b))) + Fraction(1e-300)
    check_range(name, lo, hi, true_lo, true_hi, ulps=8, tol_lo=tol_lo, tol_hi=tol_hi, where=str(idx))


# ------------------------------------------------------------------ empties everywhere
UNARY = {
    "neg": iv.neg, "sqr": iv.sqr, "sqrt": iv.sqrt, "sin": iv.sin, "cos": iv.cos, "iabs": iv.iabs,
    "sign": iv.sign, "recip": iv.recip, "scale": lambda a: iv.scale(a, -2.0),
    "inflate": lambda a: iv.inflate(a, 1.5, 1e-9),
}
BINARY = {
    "add": iv.add, "sub": iv.sub, "mul": iv.mul, "div": iv.div, "imin": iv.imin, "imax": iv.imax,
    "intersect": iv.intersect,
}


@PROPERTY
@given(batch(2, nonempty=False))
def test_empty_propagates(data):
    a, b = data
    ea = np.isnan(a[0])
    eb = np.isnan(b[0])
    with np.errstate(all="ignore"):
        for name, fn in UNARY.items():
            out = fn(make(a))
            assert np.array_equal(np.isnan(out.lo), np.isnan(out.hi)), name
            assert np.all(np.isnan(out.lo)[ea]), f"{name}: empty operand gave non-empty"
        for name, fn in BINARY.items():
            out = fn(make(a), make(b))
            dead = np.broadcast_to(ea, out.shape) | np.broadcast_to(eb, out.shape)
            assert np.all(np.isnan(out.lo)[dead]) and np.all(np.isnan(out.hi)[dead]), name
        for name, fn in {"width": iv.width, "mid": iv.mid, "rad": iv.rad, "mag": iv.mag}.items():
            assert np.all(np.isnan(np.broadcast_to(fn(make(a)), np.shape(ea)))[ea]), name


# ------------------------------------------------------------------ large batches
SPECIAL_ARR = np.array(SPECIAL)


def _rng_floats(rng, n):
    """Floats mixing magnitudes 1e-300..1e300, integers, specials, tiny and moderate values."""
    kind = rng.integers(0, 6, n)
    v = np.select(
        [kind == 0, kind == 1, kind == 2, kind == 3, kind == 4],
        [
            rng.uniform(-1e3, 1e3, n),
            np.ldexp(rng.uniform(-1, 1, n), rng.integers(-1000, 1000, n)),
            rng.integers(-(2**53), 2**53, n).astype(float),
            SPECIAL_ARR[rng.integers(0, len(SPECIAL_ARR), n)],
            rng.uniform(-1e-300, 1e-300, n),
        ],
        rng.normal(0.0, 10.0, n),
    )
    return v


def _rng_intervals(rng, n, empties=True):
    x, y = _rng_floats(rng, n), _rng_floats(rng, n)
    lo, hi = np.minimum(x, y), np.maximum(x, y)
    kind = rng.integers(0, 8, n)
    lo = np.where(kind == 0, hi, lo)  # points
    lo = np.where(kind == 1, 0.0, lo)  # touching zero
    hi = np.where(kind == 1, np.abs(hi), hi)
    hi = np.where(kind == 2, -0.0, hi)
    lo = np.where(kind == 2, -np.abs(lo), lo)
    if empties:
        dead = kind == 3
        lo, hi = np.where(dead, np.nan, lo), np.where(dead, np.nan, hi)
    return lo, hi


LARGE_OPS = {
    "add": (iv.add, ref_add, 2),
    "sub": (iv.sub, ref_sub, 2),
    "mul": (iv.mul, ref_mul, 2),
    "div": (iv.div, ref_div, 2),
    "sqr": (iv.sqr, ref_sqr, 1),
    "sqrt": (iv.sqrt, ref_sqrt, 1),
    "recip": (iv.recip, lambda y: ref_div((1.0, 1.0), y), 1),
}


@pytest.mark.parametrize("name", sorted(LARGE_OPS) + ["mul_point", "sin", "cos", "scale"])
@settings(PROPERTY, max_examples=4)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(512, 700))
def test_large_batch(name, seed, n):
    """Batches above the outward-rounding fast-path threshold (512) are as sound and sharp."""
    rng = np.random.default_rng(seed)
    a = _rng_intervals(rng, n)
    b = _rng_intervals(rng, n)
    with np.errstate(all="ignore"):
        if name in ("sin", "cos"):
            lo = rng.uniform(-50, 50, n)
            w = np.where(rng.integers(0, 2, n) == 0, rng.uniform(0, 1e-6, n), rng.uniform(0, 7, n))
            a = (lo, lo + w)
            out = _TRIG[name][0](make(a))
            with ctx.workprec(PREC):
                for idx, olo, ohi, (x,) in elems(out, a):
                    check_trig(name, olo, ohi, x, idx)
            return
        if name == "scale":
            c = float(_rng_floats(rng, 1)[0])
            run_unary("scale", lambda t: iv.scale(t, c), lambda x: (
                end_min(*[End.of(ball(c) * ball(v)) for v in x]), end_max(*[End.of(ball(c) * ball(v)) for v in x])
            ), [a])
            return
        if name == "mul_point":
            pts = _rng_floats(rng, n)
            point = iv.as_interval(pts)  # one array for both bounds: arithmetic's point path
            assert point.lo is point.hi
            out = iv.mul(make(a), point)
            out2 = iv.mul(point, make(a))
            assert np.array_equal(out.lo, out2.lo, equal_nan=True) and np.array_equal(out.hi, out2.hi, equal_nan=True)
            with ctx.workprec(PREC):
                for idx, olo, ohi, (x, y) in elems(out, a, (pts, pts)):
                    if x is None:
                        assert_empty("mul", olo, ohi, idx)
                    else:
                        check_range("mul", olo, ohi, *ref_mul(x, y), where=str(idx))
            return
    fn, ref, nargs = LARGE_OPS[name]
    if name in ("div", "recip"):  # plenty of zero divisors
        kind = rng.integers(0, 4, n)
        b = (np.where(kind == 0, 0.0, b[0]), np.where(kind <= 1, 0.0, b[1]))
        b = (np.minimum(b[0], b[1]), np.maximum(b[0], b[1]))
    if nargs == 2:
        run_binary(name, fn, ref, [a, b], sharp=_div_sharp if name == "div" else None)
    else:
        run_unary(name, fn, ref, [b if name == "recip" else a])
