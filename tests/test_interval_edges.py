"""Hand edge cases: empty, entire, half-lines, zero divisors, over/underflow, trig near k pi/2.

Expected values are written by hand (or decided by arb at high precision),
never taken from the project's formulas; set results are checked for
containment, plus sharpness where the expected set is small.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, ctx

from ampt_cli import interval as iv
from ampt_cli.interval import Interval

INF = math.inf
FMAX = 1.7976931348623157e308
TINY = 5e-324


def I(lo, hi=None):  # noqa: E743 - short constructor for the tables
    return Interval(lo, hi)


E = iv.empty()
R = iv.entire()


def bounds(x) -> tuple[float, float]:
    return float(np.asarray(x.lo)), float(np.asarray(x.hi))


def is_empty(x) -> bool:
    lo, hi = bounds(x)
    return math.isnan(lo) and math.isnan(hi)


def assert_contains(x, lo, hi, msg=""):
    """``x ⊇ [lo, hi]`` (bounds given exactly), and ``x`` is a well-formed interval."""
    got_lo, got_hi = bounds(x)
    assert not (math.isnan(got_lo) or math.isnan(got_hi)), f"{msg}: empty, expected ⊇ [{lo}, {hi}]"
    assert got_lo <= got_hi and got_lo != INF and got_hi != -INF, f"{msg}: malformed [{got_lo}, {got_hi}]"
    assert got_lo <= lo and hi <= got_hi, f"{msg}: [{got_lo!r}, {got_hi!r}] does not contain [{lo!r}, {hi!r}]"


def assert_near(x, lo, hi, ulps=2, msg=""):
    """Contains ``[lo, hi]`` and is at most ``ulps`` wider per side (infinite ends must match)."""
    assert_contains(x, lo, hi, msg)
    got_lo, got_hi = bounds(x)
    if lo == -INF:
        assert got_lo == -INF
    else:
        assert got_lo >= _steps(lo, ulps, -INF), f"{msg}: lower bound {got_lo!r} not within {ulps} ulps of {lo!r}"
    if hi == INF:
        assert got_hi == INF
    else:
        assert got_hi <= _steps(hi, ulps, INF), f"{msg}: upper bound {got_hi!r} not within {ulps} ulps of {hi!r}"


def _steps(x, k, d):
    for _ in range(k):
        x = math.nextafter(x, d)
    return x


# ------------------------------------------------------------------ construction
@pytest.mark.parametrize(
    "args",
    [(math.nan,), (math.nan, 1.0), (1.0, math.nan), (2.0, 1.0), (INF, INF), (-INF, -INF), (INF,), (-INF,), (1.0, -INF),
     (INF, 1.0)],
    ids=repr,
)
def test_invalid_construction_is_empty(args):
    assert is_empty(Interval(*args))


def test_construction_batch_marks_only_bad_entries():
    x = Interval([0.0, 2.0, math.nan, -INF, 1.0], [1.0, 1.0, 3.0, INF, INF])
    assert list(iv.is_empty(x)) == [False, True, True, False, False]
    assert x.lo[3] == -INF and x.hi[4] == INF


def test_construction_copies_its_input():
    lo = np.array([0.0, 1.0])
    x = Interval(lo, lo + 1)
    lo[0] = 5.0
    assert x.lo[0] == 0.0


def test_point_and_signed_zero():
    x = Interval(-0.0, 0.0)
    assert not is_empty(x) and bounds(x) == (0.0, 0.0)
    assert not is_empty(Interval(0.0, -0.0))  # equal as reals


def test_as_interval_refuses_infinities_and_takes_nan_as_empty():
    with pytest.raises(ValueError):
        iv.as_interval(INF)
    with pytest.raises(ValueError):
        iv.as_interval([1.0, -INF])
    assert is_empty(iv.as_interval(math.nan))


def test_point_interval_setitem_keeps_both_bounds():
    """``as_interval`` shares one array for both bounds; writing an interval into it must not collapse it."""
    pts = np.zeros(3)
    x = iv.as_interval(pts)
    x[0] = Interval(-1.0, 1.0)
    assert bounds(x[0]) == (-1.0, 1.0)
    assert pts[0] == 0.0, "the caller's array was written through"


# ------------------------------------------------------------------ empty and entire
UNARY = [iv.neg, iv.sqr, iv.sqrt, iv.sin, iv.cos, iv.iabs, iv.sign, iv.recip, lambda a: iv.scale(a, 2.0),
         lambda a: iv.scale(a, 0.0), lambda a: iv.inflate(a, 2.0, 1e-3), iv.sqr_rev, iv.abs_rev]
BINARY = [iv.add, iv.sub, iv.mul, iv.div, iv.imin, iv.imax, iv.intersect, iv.mul_rev, iv.add_rev]


@pytest.mark.parametrize("fn", UNARY, ids=lambda f: getattr(f, "__name__", "lambda"))
def test_unary_of_empty_is_empty(fn):
    with np.errstate(all="ignore"):
        assert is_empty(fn(E))
        assert np.all(iv.is_empty(fn(iv.empty((2, 3)))))


@pytest.mark.parametrize("fn", BINARY, ids=lambda f: f.__name__)
@pytest.mark.parametrize(
    "other", [I(1.0, 2.0), I(0.0), R, I(-INF, 0.0), E], ids=["[1,2]", "[0]", "entire", "[-inf,0]", "empty"]
)
def test_binary_with_empty_is_empty(fn, other):
    with np.errstate(all="ignore"):
        assert is_empty(fn(E, other)) and is_empty(fn(other, E))


def test_hull_empty_is_neutral_and_measures_are_nan():
    assert bounds(iv.hull(E, I(1.0, 2.0))) == (1.0, 2.0)
    assert is_empty(iv.hull(E, E))
    for f in (iv.width, iv.mid, iv.rad, iv.mag):
        assert math.isnan(float(f(E)))
    assert bool(iv.subset(E, I(1.0))) and bool(iv.subset(E, E)) and not bool(iv.contains(E, 0.0))


ENTIRE_CASES = [
    ("add", lambda: iv.add(R, I(1.0, 2.0)), (-INF, INF)),
    ("sub", lambda: iv.sub(I(1.0), R), (-INF, INF)),
    ("mul by [1,2]", lambda: iv.mul(R, I(1.0, 2.0)), (-INF, INF)),
    ("mul by 0", lambda: iv.mul(R, I(0.0)), (0.0, 0.0)),
    ("mul 0 by entire", lambda: iv.mul(I(0.0), R), (0.0, 0.0)),
    ("mul entire entire", lambda: iv.mul(R, R), (-INF, INF)),
    ("div by [1,2]", lambda: iv.div(R, I(1.0, 2.0)), (-INF, INF)),
    ("div [1,2] by entire", lambda: iv.div(I(1.0, 2.0), R), (-INF, INF)),
    ("sqr", lambda: iv.sqr(R), (0.0, INF)),
    ("sqrt", lambda: iv.sqrt(R), (0.0, INF)),
    ("sin", lambda: iv.sin(R), (-1.0, 1.0)),
    ("cos", lambda: iv.cos(R), (-1.0, 1.0)),
    ("abs", lambda: iv.iabs(R), (0.0, INF)),
    ("sign", lambda: iv.sign(R), (-1.0, 1.0)),
    ("min", lambda: iv.imin(R, I(1.0)), (-INF, 1.0)),
    ("max", lambda: iv.imax(R, I(1.0)), (1.0, INF)),
    ("recip", lambda: iv.recip(R), (-INF, INF)),
    ("scale 0", lambda: iv.scale(R, 0.0), (0.0, 0.0)),
    ("scale -0", lambda: iv.scale(R, -0.0), (0.0, 0.0)),
    ("scale -2", lambda: iv.scale(R, -2.0), (-INF, INF)),
    ("inflate", lambda: iv.inflate(R, 2.0, 1.0), (-INF, INF)),
    ("sqr_rev", lambda: iv.sqr_rev(R), (-INF, INF)),
    ("abs_rev", lambda: iv.abs_rev(R), (-INF, INF)),
    ("mul_rev", lambda: iv.mul_rev(R, R), (-INF, INF)),
    ("isum", lambda: iv.isum(iv.stack([R, I(1.0)])), (-INF, INF)),
]


@pytest.mark.parametrize("case", ENTIRE_CASES, ids=[c[0] for c in ENTIRE_CASES])
def test_entire(case):
    _, fn, (lo, hi) = case
    with np.errstate(all="ignore"):
        x = fn()
    if math.isinf(lo) or math.isinf(hi) or lo == hi == 0.0:
        assert_near(x, lo, hi, ulps=1, msg=case[0])
    else:
        assert_near(x, lo, hi, ulps=0, msg=case[0])


# ------------------------------------------------------------------ half-lines
HALF_CASES = [
    ("[1,inf)+[1,2]", lambda: iv.add(I(1.0, INF), I(1.0, 2.0)), (2.0, INF)),
    ("(-inf,1]-[1,2]", lambda: iv.sub(I(-INF, 1.0), I(1.0, 2.0)), (-INF, 0.0)),
    ("(-inf,1]*[2,3]", lambda: iv.mul(I(-INF, 1.0), I(2.0, 3.0)), (-INF, 3.0)),
    ("[1,inf)*[-1,1]", lambda: iv.mul(I(1.0, INF), I(-1.0, 1.0)), (-INF, INF)),
    ("[0,inf)*[0,0]", lambda: iv.mul(I(0.0, INF), I(0.0)), (0.0, 0.0)),
    ("[0,inf)*[-2,-1]", lambda: iv.mul(I(0.0, INF), I(-2.0, -1.0)), (-INF, 0.0)),
    ("[1,inf)/[2,4]", lambda: iv.div(I(1.0, INF), I(2.0, 4.0)), (0.25, INF)),
    ("[1,2]/[1,inf)", lambda: iv.div(I(1.0, 2.0), I(1.0, INF)), (0.0, 2.0)),
    ("1/[1,inf)", lambda: iv.recip(I(1.0, INF)), (0.0, 1.0)),
    ("1/(-inf,-1]", lambda: iv.recip(I(-INF, -1.0)), (-1.0, 0.0)),
    ("1/[0,inf)", lambda: iv.recip(I(0.0, INF)), (0.0, INF)),
    ("sqr(-inf,-2]", lambda: iv.sqr(I(-INF, -2.0)), (4.0, INF)),
    ("sqrt(-inf,4]", lambda: iv.sqrt(I(-INF, 4.0)), (0.0, 2.0)),
    ("sqrt(-inf,-1]", lambda: iv.sqrt(I(-INF, -1.0)), None),
    ("abs(-inf,-3]", lambda: iv.iabs(I(-INF, -3.0)), (3.0, INF)),
    ("sin[0,inf)", lambda: iv.sin(I(0.0, INF)), (-1.0, 1.0)),
    ("cos(-inf,0]", lambda: iv.cos(I(-INF, 0.0)), (-1.0, 1.0)),
    ("scale 0 [1,inf)", lambda: iv.scale(I(1.0, INF), 0.0), (0.0, 0.0)),
    ("scale -3 [1,inf)", lambda: iv.scale(I(1.0, INF), -3.0), (-INF, -3.0)),
    ("sqr_rev(-inf,4]", lambda: iv.sqr_rev(I(-INF, 4.0)), (-2.0, 2.0)),
    ("abs_rev(-inf,3]", lambda: iv.abs_rev(I(-INF, 3.0)), (-3.0, 3.0)),
    ("abs_rev[2,inf)", lambda: iv.abs_rev(I(2.0, INF)), (-INF, INF)),
    ("abs_rev(-inf,-1]", lambda: iv.abs_rev(I(-INF, -1.0)), None),
    ("add_rev", lambda: iv.add_rev(I(1.0, INF), I(0.0, 1.0)), (-INF, 0.0)),
]


@pytest.mark.parametrize("case", HALF_CASES, ids=[c[0] for c in HALF_CASES])
def test_half_lines(case):
    name, fn, expected = case
    with np.errstate(all="ignore"):
        x = fn()
    if expected is None:
        assert is_empty(x), name
    else:
        assert_near(x, *expected, ulps=1, msg=name)


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")  # the core warns when a bound overflows
def test_measures_of_unbounded():
    assert float(iv.width(I(1.0, INF))) == INF and float(iv.rad(I(-INF, 1.0))) == INF
    assert float(iv.mid(R)) == 0.0
    assert float(iv.mid(I(-INF, 1.0))) == -FMAX and float(iv.mid(I(1.0, INF))) == FMAX
    assert float(iv.mid(I(-FMAX, FMAX))) == 0.0
    assert float(iv.mag(I(-INF, 1.0))) == INF
    assert bool(iv.interior(I(0.0, INF), R)) and not bool(iv.interior(I(0.0, INF), I(0.0, INF)))


# ------------------------------------------------------------------ zero divisors
DIV_CASES = [
    ("[1,2]/[0,0]", (1.0, 2.0), (0.0, 0.0), None),
    ("[0,0]/[0,0]", (0.0, 0.0), (0.0, 0.0), None),
    ("[1,2]/[-0,-0]", (1.0, 2.0), (-0.0, -0.0), None),
    ("entire/[0,0]", (-INF, INF), (0.0, 0.0), None),
    ("[0,0]/[-1,1]", (0.0, 0.0), (-1.0, 1.0), (0.0, 0.0)),
    ("[0,0]/[0,1]", (0.0, 0.0), (0.0, 1.0), (0.0, 0.0)),
    ("[1,2]/[-1,1]", (1.0, 2.0), (-1.0, 1.0), (-INF, INF)),
    ("[-2,-1]/[-1,1]", (-2.0, -1.0), (-1.0, 1.0), (-INF, INF)),
    ("[-1,2]/[-1,1]", (-1.0, 2.0), (-1.0, 1.0), (-INF, INF)),
    ("[1,2]/[0,4]", (1.0, 2.0), (0.0, 4.0), (0.25, INF)),
    ("[1,2]/[-0,4]", (1.0, 2.0), (-0.0, 4.0), (0.25, INF)),
    ("[-2,-1]/[0,4]", (-2.0, -1.0), (0.0, 4.0), (-INF, -0.25)),
    ("[1,2]/[-4,0]", (1.0, 2.0), (-4.0, 0.0), (-INF, -0.25)),
    ("[1,2]/[-4,-0]", (1.0, 2.0), (-4.0, -0.0), (-INF, -0.25)),
    ("[-2,-1]/[-4,0]", (-2.0, -1.0), (-4.0, 0.0), (0.25, INF)),
    ("[0,2]/[0,4]", (0.0, 2.0), (0.0, 4.0), (0.0, INF)),
    ("[-2,0]/[0,4]", (-2.0, 0.0), (0.0, 4.0), (-INF, 0.0)),
    ("[1,2]/[0,inf)", (1.0, 2.0), (0.0, INF), (0.0, INF)),
    ("[1,2]/(-inf,0]", (1.0, 2.0), (-INF, 0.0), (-INF, 0.0)),
    ("[1,2]/entire", (1.0, 2.0), (-INF, INF), (-INF, INF)),
    ("[1,2]/[tiny,tiny]", (1.0, 2.0), (TINY, TINY), (FMAX, INF)),  # exact 2^1074 > FMAX
]


@pytest.mark.parametrize("case", DIV_CASES, ids=[c[0] for c in DIV_CASES])
def test_zero_divisors(case):
    name, a, b, expected = case
    with np.errstate(all="ignore"):
        x = iv.div(I(*a), I(*b))
    if expected is None:
        assert is_empty(x), f"{name}: [0,0] divisor must give empty, got {bounds(x)}"
    else:
        assert_contains(x, *expected, msg=name)
        # the finite side is sharp when the numerator stays away from 0
        lo, hi = bounds(x)
        if a[0] > 0 or a[1] < 0:
            for got, want, d in ((lo, expected[0], -INF), (hi, expected[1], INF)):
                if math.isfinite(want) and want != 0.0:
                    assert got == want or got == math.nextafter(want, d), f"{name}: {got!r} vs {want!r}"


def test_mul_rev_zero_factor_keeps_everything():
    """``t * 0 = 0`` for every t: with 0 in both b and c, no t may be dropped."""
    for b in (I(0.0), I(-1.0, 1.0), I(0.0, 2.0), R):
        for c in (I(0.0), I(-1.0, 1.0), I(-INF, 0.0)):
            assert_near(iv.mul_rev(b, c), -INF, INF, msg="mul_rev")
            assert_near(iv.mul_rev(b, c, I(-5.0, 7.0)), -5.0, 7.0, ulps=0, msg="mul_rev with x")
    assert is_empty(iv.mul_rev(I(0.0), I(1.0, 2.0)))


# ------------------------------------------------------------------ over- and underflow
@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
def test_overflow_gives_infinite_bound():
    x = iv.add(I(FMAX), I(FMAX))
    assert bounds(x) == (FMAX, INF)
    x = iv.mul(I(1e300), I(1e300))
    assert bounds(x) == (FMAX, INF)
    x = iv.mul(I(-1e300), I(1e300))
    assert bounds(x) == (-INF, -FMAX)
    x = iv.div(I(1e300), I(1e-300))
    assert bounds(x) == (FMAX, INF)
    x = iv.sqr(I(-1e200, 1e200))
    assert bounds(x)[1] == INF and bounds(x)[0] == 0.0
    assert bounds(iv.scale(I(FMAX), 2.0)) == (FMAX, INF)
    assert float(iv.width(I(-FMAX, FMAX))) == INF


@pytest.mark.parametrize(
    "name,fn,value",
    [
        ("1e-300*1e-300", lambda: iv.mul(I(1e-300), I(1e-300)), Fraction(1e-300) ** 2),
        ("-1e-300*1e-300", lambda: iv.mul(I(-1e-300), I(1e-300)), -(Fraction(1e-300) ** 2)),
        ("1e-300/1e300", lambda: iv.div(I(1e-300), I(1e300)), Fraction(1e-300) / Fraction(1e300)),
        ("tiny*0.5", lambda: iv.mul(I(TINY), I(0.5)), Fraction(TINY) / 2),
        ("-tiny/3", lambda: iv.div(I(-TINY), I(3.0)), -Fraction(TINY) / 3),
        ("tiny^2", lambda: iv.sqr(I(TINY)), Fraction(TINY) ** 2),
        ("tiny-tiny/2", lambda: iv.sub(I(TINY), iv.mul(I(TINY), I(0.5))), None),
    ],
)
def test_underflow_encloses(name, fn, value):
    x = fn()
    lo, hi = bounds(x)
    assert lo <= hi
    if value is not None:
        assert Fraction(lo) <= value <= Fraction(hi), f"{name}: [{lo!r}, {hi!r}] misses {float(value)!r}"
        assert hi - lo <= 4 * TINY, f"{name}: [{lo!r}, {hi!r}] too wide"
    else:
        assert lo <= TINY / 2 <= hi or lo <= 0.0 <= hi


def test_huge_tiny_sqrt():
    lo, hi = bounds(iv.sqrt(I(TINY, FMAX)))
    assert Fraction(lo) ** 2 <= Fraction(TINY) and Fraction(hi) ** 2 >= Fraction(FMAX)


# ------------------------------------------------------------------ sin / cos near k pi/2
PREC = 256


def _frac(a: arb) -> Fraction:
    m, e = a.man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def _nearest_kpi2(k: int) -> float:
    """The float nearest k pi / 2 (decided in arb)."""
    with ctx.workprec(PREC):
        return float(_frac((arb.pi() * k / 2).mid()))


def _around_kpi2(k: int, r: float = 1e-12) -> tuple[float, float]:
    """Floats enclosing [k pi/2 - r, k pi/2 + r], rounded outward in arb (r is below one ulp for big k)."""
    with ctx.workprec(PREC):
        v = arb.pi() * k / 2
        lo_exact = _frac((v - arb(r)).lower())
        hi_exact = _frac((v + arb(r)).upper())
    lo, hi = float(lo_exact), float(hi_exact)
    if Fraction(lo) > lo_exact:
        lo = math.nextafter(lo, -INF)
    if Fraction(hi) < hi_exact:
        hi = math.nextafter(hi, INF)
    return lo, hi


def _kpi2_inside(k: int, lo: float, hi: float) -> bool:
    with ctx.workprec(PREC):
        v = arb.pi() * k / 2
        inside = arb(lo) <= v and v <= arb(hi)
        outside = v < arb(lo) or v > arb(hi)
    assert inside or outside, "undecided at this precision"
    return bool(inside)


_rng = np.random.default_rng(20241213)
K_VALUES = sorted(
    {0, 1, 2, 3, 4, 5, 6, 7, 8, -1, -2, -3, -4, 10, 99, 1000, 12345, 123457, 999_998, 999_999, 1_000_000, -999_999,
     -1_000_000}
    | set(int(k) for k in _rng.integers(-1_000_000, 1_000_000, 24))
)

# sin has its maximum at k = 1 (mod 4) and minimum at k = 3; cos max at k = 0, min at k = 2
SIN_AT = {1: "max", 3: "min"}
COS_AT = {0: "max", 2: "min"}


@pytest.mark.parametrize("k", K_VALUES)
@pytest.mark.parametrize("name", ["sin", "cos"])
def test_trig_around_k_half_pi(name, k):
    lo, hi = _around_kpi2(k)
    assert _kpi2_inside(k, lo, hi)
    fn, table, meth = (iv.sin, SIN_AT, "sin") if name == "sin" else (iv.cos, COS_AT, "cos")
    got_lo, got_hi = bounds(fn(I(lo, hi)))
    with ctx.workprec(PREC):
        ends = [getattr(arb(t), meth)() for t in (lo, hi)]
        for b in ends:  # every member value is inside
            assert arb(got_lo) <= b and b <= arb(got_hi), f"{name}({k} pi/2 ± 1e-12): {b} outside [{got_lo}, {got_hi}]"
    kind = table.get(k % 4)
    if kind == "max":
        assert got_hi == 1.0, f"{name}: maximum at {k} pi/2 inside, ours hi {got_hi!r}"
        assert got_lo > 1.0 - 1e-20 - 8e-16
    elif kind == "min":
        assert got_lo == -1.0, f"{name}: minimum at {k} pi/2 inside, ours lo {got_lo!r}"
        assert got_hi < -1.0 + 1e-20 + 8e-16
    else:  # a zero crossing: narrow, contains 0, far from ±1
        assert got_lo <= 0.0 <= got_hi
        assert got_hi - got_lo <= 2 * (hi - lo) and got_hi < 0.5 and got_lo > -0.5


@pytest.mark.parametrize("k", [1, 3, 5, 1001, 999_999])
def test_trig_point_next_to_extremum(k):
    """A point interval at fl(k pi/2) does not contain the extremum, but must contain sin(fl(k pi/2))."""
    c = _nearest_kpi2(k)
    got_lo, got_hi = bounds(iv.sin(I(c)))
    with ctx.workprec(PREC):
        s = arb(c).sin()
        assert arb(got_lo) <= s and s <= arb(got_hi)
    assert got_hi - got_lo < 1e-14


@pytest.mark.parametrize(
    "lo,hi",
    [(0.0, 2 * math.pi + 1e-9), (-3.0, 3.3), (1e3, 1e3 + 6.3), (-1e6, 1e6), (1e300, FMAX), (-FMAX, FMAX),
     (2.0**40, 2.0**40 + 1)],
)
@pytest.mark.parametrize("fn", [iv.sin, iv.cos], ids=["sin", "cos"])
@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
def test_wide_or_huge_gives_unit_interval(fn, lo, hi):
    assert bounds(fn(I(lo, hi))) == (-1.0, 1.0)


def test_width_below_two_pi_is_not_saturated():
    # [0.1, 6.2] contains pi (cos min) but neither 0 nor 2 pi (cos max)
    got_lo, got_hi = bounds(iv.cos(I(0.1, 6.2)))
    assert got_lo == -1.0 and got_hi < 1.0
    with ctx.workprec(PREC):
        top = max(arb(0.1).cos(), arb(6.2).cos())
        assert top <= arb(got_hi) and arb(got_hi) <= top + 1e-14


# ------------------------------------------------------------------ batches with mixed cases
def test_batch_mixes_cases_elementwise():
    a = Interval([1.0, 0.0, -INF, math.nan, 1.0], [2.0, 0.0, INF, math.nan, 2.0])
    b = Interval([0.0, -1.0, 1.0, 1.0, -1.0], [0.0, 1.0, 2.0, 2.0, 1.0])
    with np.errstate(all="ignore"):
        q = iv.div(a, b)
    assert list(iv.is_empty(q)) == [True, False, False, True, False]
    assert (q.lo[1], q.hi[1]) == (0.0, 0.0)
    assert (q.lo[2], q.hi[2]) == (-INF, INF) and (q.lo[4], q.hi[4]) == (-INF, INF)
