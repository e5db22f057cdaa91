"""Linear algebra against arb: products, determinants, Gauss-Seidel and the Newton step.

Properties (hypothesis): every sampled member matrix has its arb product /
determinant inside ours; Gauss-Seidel and the Hansen-Sengupta step never
lose a solution, computed exactly in arb; a ``proved`` Newton step is
checked for a zero (arb residual) inside a box inside the original.  Hand
cases follow the contractor checklist: entire, consistent, unbounded,
point, inconsistent -> empty.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, arb_mat, ctx
from hypothesis import HealthCheck, assume, event, given, note, settings
from hypothesis import strategies as st

from ampt_cli import interval as iv
from ampt_cli.interval import Interval

PREC = 256
INF = math.inf
# explicit per-test settings (a loaded profile would leak into other modules' tests)
PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])



# ------------------------------------------------------------------ exact helpers
def frac(a: arb) -> Fraction:
    m, e = a.man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def ball_bounds(b: arb) -> tuple[Fraction, Fraction]:
    assert b.is_finite(), b
    return frac(b.lower()), frac(b.upper())


def inside(lo: float, hi: float, b: arb) -> bool:
    """The whole ball lies in [lo, hi] (exact comparison)."""
    a, c = ball_bounds(b)
    return (lo == -INF or Fraction(lo) <= a) and (hi == INF or c <= Fraction(hi))


def certainly_outside(lo: float, hi: float, b: arb) -> bool:
    """The whole ball lies outside [lo, hi], or [lo, hi] is empty."""
    if math.isnan(lo):
        return True
    a, c = ball_bounds(b)
    return (hi != INF and a > Fraction(hi)) or (lo != -INF and c < Fraction(lo))


def outward(b: arb) -> tuple[float, float]:
    """The tightest float interval containing the ball."""
    a, c = ball_bounds(b)
    lo, hi = float(a), float(c)
    if Fraction(lo) > a:
        lo = math.nextafter(lo, -INF)
    if Fraction(hi) < c:
        hi = math.nextafter(hi, INF)
    return lo, hi


def amat(m: np.ndarray) -> arb_mat:
    return arb_mat([[arb(float(v)) for v in row] for row in m])


def avec(v: np.ndarray) -> arb_mat:
    return arb_mat([[arb(float(t))] for t in v])


# ------------------------------------------------------------------ strategies
moderate = st.one_of(st.floats(-10.0, 10.0), st.integers(-5, 5).map(float), st.floats(-1e3, 1e3))
radius_rel = st.sampled_from([0.0, 1e-15, 1e-9, 1e-6, 1e-3, 0.05, 0.3])


@st.composite
def interval_matrix(draw, shape):
    """(center, lo, hi) float arrays: center ± radius, radius relative to |center| (or absolute)."""
    c = np.array(draw(st.lists(moderate, min_size=int(np.prod(shape)), max_size=int(np.prod(shape))))).reshape(shape)
    rel = draw(radius_rel)
    r = rel * (np.abs(c) + draw(st.sampled_from([0.0, 1e-3, 1.0])))
    return c, c - r, c + r


def members(rng, lo, hi, count):
    """Vertices and uniform samples of the box [lo, hi] (float arrays, inside by construction)."""
    out = [lo, hi]
    for _ in range(count):
        pick = rng.integers(0, 3, lo.shape)
        u = rng.uniform(0.0, 1.0, lo.shape)
        s = np.where(pick == 0, lo, np.where(pick == 1, hi, np.clip(lo + u * (hi - lo), lo, hi)))
        out.append(s)
    return out


# ------------------------------------------------------------------ products and determinants
@pytest.mark.parametrize("n", [2, 3])
@PROPERTY
@given(data=st.data(), batch=st.integers(1, 3), seed=st.integers(0, 2**32 - 1))
def test_det_contains_member_determinants(n, data, batch, seed):
    c, lo, hi = data.draw(interval_matrix((batch, n, n)))
    m = Interval(lo, hi)
    d = iv.det2(m) if n == 2 else iv.det3(m)
    assert d.shape == (batch,)
    rng = np.random.default_rng(seed)
    with ctx.workprec(PREC):
        for b in range(batch):
            for s in members(rng, lo[b], hi[b], 6):
                ref = amat(s).det()
                assert inside(float(d.lo[b]), float(d.hi[b]), ref), (
                    f"det of {s.tolist()} = {ref} not in [{d.lo[b]}, {d.hi[b]}]"
                )


@PROPERTY
@given(
    data=st.data(), n=st.integers(1, 3), k=st.integers(1, 3), m_cols=st.integers(1, 3), batch=st.integers(1, 3),
    seed=st.integers(0, 2**32 - 1),
)
def test_matvec_matmul_contain_member_products(data, n, k, m_cols, batch, seed):
    _, alo, ahi = data.draw(interval_matrix((batch, n, k)))
    _, blo, bhi = data.draw(interval_matrix((batch, k, m_cols)))
    _, vlo, vhi = data.draw(interval_matrix((batch, k)))
    mv = iv.matvec(Interval(alo, ahi), Interval(vlo, vhi))
    mm = iv.matmul(Interval(alo, ahi), Interval(blo, bhi))
    assert mv.shape == (batch, n) and mm.shape == (batch, n, m_cols)
    rng = np.random.default_rng(seed)
    with ctx.workprec(PREC):
        for b in range(batch):
            samples = zip(members(rng, alo[b], ahi[b], 4), members(rng, blo[b], bhi[b], 4), members(rng, vlo[b], vhi[b], 4))
            for sa, sb, sv in samples:
                pv = amat(sa) * avec(sv)
                pm = amat(sa) * amat(sb)
                for i in range(n):
                    assert inside(float(mv.lo[b, i]), float(mv.hi[b, i]), pv[i, 0]), ("matvec", b, i)
                    for j in range(m_cols):
                        assert inside(float(mm.lo[b, i, j]), float(mm.hi[b, i, j]), pm[i, j]), ("matmul", b, i, j)


# ------------------------------------------------------------------ Gauss-Seidel never loses a solution
@st.composite
def linear_system(draw, n):
    """A regular point matrix A0, a box, a solution x* in the box."""
    a0 = np.array(draw(st.lists(st.floats(-10.0, 10.0), min_size=n * n, max_size=n * n))).reshape(n, n)
    a0 = a0 + np.eye(n) * draw(st.sampled_from([0.0, 1.0, 5.0]))
    with np.errstate(all="ignore"):
        assume(np.all(np.isfinite(a0)) and abs(np.linalg.det(a0)) > 1e-6 and np.linalg.cond(a0) < 1e8)
    centre = np.array(draw(st.lists(st.floats(-100.0, 100.0), min_size=n, max_size=n)))
    half = np.array(draw(st.lists(st.sampled_from([1e-9, 1e-4, 0.1, 1.0, 10.0, 1e3]), min_size=n, max_size=n)))
    lo, hi = centre - half, centre + half
    u = np.array(draw(st.lists(st.floats(0.0, 1.0), min_size=n, max_size=n)))
    x_star = np.clip(lo + u * (hi - lo), lo, hi)
    return a0, lo, hi, x_star


def r_enclosure(a0: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A0 x computed in arb, rounded outward to floats."""
    with ctx.workprec(PREC):
        p = amat(a0) * avec(x)
        pairs = [outward(p[i, 0]) for i in range(a0.shape[0])]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def assert_keeps(out_lo, out_hi, x, what):
    for i, v in enumerate(x):
        assert out_lo[i] <= v <= out_hi[i], f"{what}: component {i} = {v!r} lost, result [{out_lo[i]!r}, {out_hi[i]!r}]"


@pytest.mark.parametrize("n", [2, 3])
@PROPERTY
@given(
    data=st.data(), rel=st.sampled_from([0.0, 1e-12, 1e-6, 1e-3, 0.02]), precondition=st.booleans(),
    sweeps=st.integers(1, 3), seed=st.integers(0, 2**32 - 1),
)
def test_gauss_seidel_never_loses_a_solution(n, data, rel, precondition, sweeps, seed):
    a0, lo, hi, x_star = data.draw(linear_system(n))
    rad = rel * (np.abs(a0) + 1e-3)
    A = Interval(a0 - rad, a0 + rad)
    r_lo, r_hi = r_enclosure(a0, x_star)
    box = Interval(lo, hi)
    with np.errstate(all="ignore"):
        out = iv.gauss_seidel(A, Interval(r_lo, r_hi), box, precondition=precondition, sweeps=sweeps)
    assert out.shape == (n,)
    note(f"A0={a0.tolist()} x*={x_star.tolist()} box=[{lo.tolist()}, {hi.tolist()}] out=[{out.lo}, {out.hi}]")
    assert_keeps(out.lo, out.hi, x_star, "x*")
    assert np.all(out.lo >= lo) and np.all(out.hi <= hi), "result leaves the box"
    # members A' of A and r' of [r]: their exact solution, if in the box, must be kept
    rng = np.random.default_rng(seed)
    with ctx.workprec(PREC):
        for a1 in members(rng, a0 - rad, a0 + rad, 4):
            r1 = np.where(rng.integers(0, 2, n) == 0, r_lo, r_hi)
            try:
                sol = amat(a1).solve(avec(r1))
            except ZeroDivisionError:
                continue
            xs = [sol[i, 0] for i in range(n)]
            if not all(s.is_finite() for s in xs) or not all(inside(lo[i], hi[i], xs[i]) for i in range(n)):
                continue
            event("member solution in the box")
            for i in range(n):
                assert not certainly_outside(float(out.lo[i]), float(out.hi[i]), xs[i]), (
                    f"member solution component {i} = {xs[i]} lost: [{out.lo[i]!r}, {out.hi[i]!r}]"
                )


@PROPERTY
@given(data=st.data(), rel=st.sampled_from([0.0, 1e-9, 1e-3]))
def test_gauss_seidel_batch_matches_single(data, rel):
    """A batch of systems gives, row by row, what each system gives alone."""
    systems = [data.draw(linear_system(2)) for _ in range(3)]
    a0 = np.stack([s[0] for s in systems])
    rad = rel * (np.abs(a0) + 1e-3)
    rs = [r_enclosure(s[0], s[3]) for s in systems]
    A = Interval(a0 - rad, a0 + rad)
    r = Interval(np.stack([p[0] for p in rs]), np.stack([p[1] for p in rs]))
    box = Interval(np.stack([s[1] for s in systems]), np.stack([s[2] for s in systems]))
    with np.errstate(all="ignore"):
        out = iv.gauss_seidel(A, r, box)
        for b, s in enumerate(systems):
            one = iv.gauss_seidel(A[b], r[b], box[b])
            assert np.array_equal(one.lo, out.lo[b], equal_nan=True)
            assert np.array_equal(one.hi, out.hi[b], equal_nan=True)
            assert_keeps(out.lo[b], out.hi[b], s[3], f"x* of system {b}")


# ------------------------------------------------------------------ Newton step
def F_arb(a0, c, r, x) -> list[arb]:
    """F(x) = A0 x + c sin(x) - r, in arb (r a float vector)."""
    n = len(x)
    ax = amat(a0) * avec(x)
    return [ax[i, 0] + arb(c) * arb(float(x[i])).sin() - arb(float(r[i])) for i in range(n)]


def interval_model(a0, c, r, box, xm):
    """f_mid and the Jacobian over the box with our interval ops (the test checks the contractor, not these)."""
    n = a0.shape[0]
    A = iv.as_interval(a0)
    f_mid = iv.sub(iv.add(iv.matvec(A, iv.as_interval(xm)), iv.scale(iv.sin(iv.as_interval(xm)), c)), r)
    dcos = iv.scale(iv.cos(box), c)
    jl, jh = np.array(a0, dtype=float), np.array(a0, dtype=float)
    for i in range(n):
        d = iv.add(iv.as_interval(a0[i, i]), dcos[..., i])
        jl[i, i], jh[i, i] = float(d.lo), float(d.hi)
    return f_mid, Interval(jl, jh)


@pytest.mark.parametrize("n", [2, 3])
@PROPERTY
@given(
    data=st.data(), c=st.sampled_from([0.0, 0.1, -0.5, 1.0, 3.0]),
    width=st.sampled_from([1e-8, 1e-4, 1e-2, 0.3, 2.0]), sweeps=st.integers(1, 2),
)
def test_newton_step_keeps_the_zero(n, data, c, width, sweeps):
    a0, _, _, x_star = data.draw(linear_system(n))
    # r = A0 x* + c sin(x*), enclosed in arb: x* is an exact zero of F for some r' in [r]
    with ctx.workprec(PREC):
        vals = F_arb(a0, c, np.zeros(n), x_star)
        pairs = [outward(v) for v in vals]
    r_lo, r_hi = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    u = np.array(data.draw(st.lists(st.floats(0.0, 1.0), min_size=2 * n, max_size=2 * n)))
    lo, hi = x_star - u[:n] * width, x_star + u[n:] * width
    box = Interval(lo, hi)
    xm = iv.mid(box)
    with np.errstate(all="ignore"):
        f_mid, jac = interval_model(a0, c, Interval(r_lo, r_hi), box, xm)
        out, proved = iv.newton_step(f_mid, jac, box, xm, sweeps=sweeps)
    note(f"A0={a0.tolist()} c={c} x*={x_star.tolist()} box=[{lo.tolist()}, {hi.tolist()}]")
    note(f"-> [{out.lo}, {out.hi}] proved={proved}")
    assert_keeps(out.lo, out.hi, x_star, "zero x*")
    assert np.all(out.lo >= lo) and np.all(out.hi <= hi), "result leaves the box"
    event(f"proved={bool(proved)}, contracted={bool(np.any(iv.width(out) < 0.5 * iv.width(box)))}")
    if bool(proved):
        # a zero of F for sampled r' in [r]: float Newton from x*, residual and location checked in arb
        for r1 in (r_lo, r_hi, 0.5 * (r_lo + r_hi)):
            x = x_star.copy()
            for _ in range(30):
                fx = a0 @ x + c * np.sin(x) - r1
                x = x - np.linalg.solve(a0 + np.diag(c * np.cos(x)), fx)
            scale = np.abs(a0) @ np.abs(x) + abs(c) + np.abs(r1) + 1.0
            with ctx.workprec(PREC):
                res = F_arb(a0, c, r1, x)
                for i in range(n):
                    b_lo, b_hi = ball_bounds(res[i])
                    assert max(abs(b_lo), abs(b_hi)) <= Fraction(1e-10) * Fraction(float(scale[i])), "no zero nearby"
            tol = 1e-9 * (1.0 + np.abs(x))
            assert np.all(x >= out.lo - tol) and np.all(x <= out.hi + tol), (
                f"proved box [{out.lo}, {out.hi}] misses the zero {x} of r' = {r1}"
            )


def test_newton_inconsistent_is_empty():
    """F(x) = x - 10 has no zero in [0, 1]^2."""
    box = Interval(np.zeros(2), np.ones(2))
    xm = iv.mid(box)
    f_mid = iv.sub(iv.as_interval(xm), iv.as_interval(np.full(2, 10.0)))
    jac = iv.as_interval(np.eye(2))
    out, proved = iv.newton_step(f_mid, jac, box, xm)
    assert np.all(iv.is_empty(out)) and not bool(proved)


def test_newton_proves_a_simple_zero():
    box = Interval(np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    xm = iv.mid(box)
    f_mid = iv.sub(iv.as_interval(xm), Interval(np.array([0.25, -0.5])))  # F(x) = x - (0.25, -0.5)
    out, proved = iv.newton_step(f_mid, iv.as_interval(np.eye(2)), box, xm)
    assert bool(proved)
    assert out.lo[0] <= 0.25 <= out.hi[0] and out.lo[1] <= -0.5 <= out.hi[1]
    assert np.all(iv.width(out) < 1e-12)


def test_newton_singular_jacobian_keeps_everything():
    box = Interval(np.array([-1.0, -1.0]), np.array([1.0, 1.0]))
    xm = iv.mid(box)
    jac = Interval(np.array([[-1.0, 0.0], [0.0, 1.0]]), np.array([[1.0, 0.0], [0.0, 1.0]]))
    f_mid = Interval(np.array([0.0, 0.0]))  # zeros of the member F(x) = (0 x0, x1): all x0
    out, proved = iv.newton_step(f_mid, jac, box, xm)
    assert out.lo[0] == -1.0 and out.hi[0] == 1.0 and out.lo[1] <= 0.0 <= out.hi[1]
    assert not bool(proved)


# ------------------------------------------------------------------ contractor checklist (codac style)
A2 = np.array([[2.0, 1.0], [1.0, 3.0]])
X2 = np.array([1.0, -2.0])  # exact: A2 @ X2 = [0, -5]


def _r2():
    lo, hi = r_enclosure(A2, X2)
    return Interval(lo, hi)


@pytest.mark.parametrize("precondition", [True, False])
def test_gauss_seidel_entire_box_keeps_the_solution(precondition):
    out = iv.gauss_seidel(iv.as_interval(A2), _r2(), iv.entire((2,)), precondition=precondition)
    assert_keeps(out.lo, out.hi, X2, "entire")


@pytest.mark.parametrize("precondition", [True, False])
def test_gauss_seidel_consistent_box_contracts_around_the_solution(precondition):
    box = Interval(np.array([-10.0, -10.0]), np.array([10.0, 10.0]))
    out = iv.gauss_seidel(iv.as_interval(A2), _r2(), box, precondition=precondition, sweeps=5)
    assert_keeps(out.lo, out.hi, X2, "consistent")
    assert np.all(iv.width(out) < 20.0)


def test_gauss_seidel_unbounded_box():
    box = Interval(np.array([0.0, -INF]), np.array([INF, 0.0]))
    out = iv.gauss_seidel(iv.as_interval(A2), _r2(), box)
    assert_keeps(out.lo, out.hi, X2, "unbounded")


def test_gauss_seidel_point_box():
    box = iv.as_interval(X2)
    out = iv.gauss_seidel(iv.as_interval(A2), _r2(), box)
    assert_keeps(out.lo, out.hi, X2, "point")
    assert np.array_equal(out.lo, X2) and np.array_equal(out.hi, X2)


def test_gauss_seidel_point_box_stays_a_point_interval_object():
    """The result must not alias the caller's arrays (in-place updates happen on a copy)."""
    x = X2.copy()
    iv.gauss_seidel(iv.as_interval(A2), _r2(), iv.as_interval(x))
    assert np.array_equal(x, X2)


@pytest.mark.parametrize("precondition", [True, False])
def test_gauss_seidel_inconsistent_is_empty(precondition):
    box = Interval(np.zeros(2), np.ones(2))
    r = Interval(np.array([10.0, 10.0]), np.array([11.0, 11.0]))
    out = iv.gauss_seidel(iv.as_interval(np.eye(2)), r, box, precondition=precondition)
    assert np.all(iv.is_empty(out))


def test_gauss_seidel_batch_empty_row_only():
    box = Interval(np.array([[0.0, 0.0], [0.0, 0.0]]), np.array([[1.0, 1.0], [1.0, 1.0]]))
    r = Interval(np.array([[10.0, 10.0], [0.5, 0.5]]))
    out = iv.gauss_seidel(iv.as_interval(np.eye(2)), r, box)
    assert list(np.any(iv.is_empty(out), axis=-1)) == [True, False]
    assert np.all(out.lo[1] <= 0.5) and np.all(out.hi[1] >= 0.5)


def test_gauss_seidel_zero_diagonal_keeps_everything():
    """1x1, no preconditioning: a = [-1, 1], r = 0 -> every x solves a' x = 0 with a' = 0."""
    a = Interval(np.array([[-1.0]]), np.array([[1.0]]))
    box = Interval(np.array([-5.0]), np.array([5.0]))
    for precondition in (False, True):
        out = iv.gauss_seidel(a, Interval(np.array([0.0])), box, precondition=precondition)
        assert out.lo[0] == -5.0 and out.hi[0] == 5.0


def test_point_inverse_falls_back_to_identity():
    m = np.array([[[1.0, 2.0], [2.0, 4.0]], [[np.nan, 0.0], [0.0, 1.0]], [[2.0, 0.0], [0.0, 4.0]]])
    inv = iv.point_inverse(m)
    assert np.array_equal(inv[0], np.eye(2)) and np.array_equal(inv[1], np.eye(2))
    assert np.allclose(inv[2], np.diag([0.5, 0.25]))
