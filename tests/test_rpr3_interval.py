"""Soundness of the interval 3-RPR (``robots/rpr3/equations.py`` via ``robots/rpr3.py``) against references.

Three references, none of them the equations under test:

* the independent float64 point model ``robots/rpr3/point.py`` (itself
  checked against finite differences in ``tests/test_rpr3_point.py``): for
  random boxes around the shipped configs/3rpr.toml workspace (P within a few
  cm of the Type 2 crossing point (0, -0.03) m, φ within ±0.3 rad of -45°;
  pose widths 1 µm to 5 mm, φ widths 1 µrad to 0.05 rad; joints from the
  point inverse kinematics plus small boxes; ξ the whole geometry box, random
  sub-boxes of it, and wider boxes up to nominal ± 1 mm), every interval
  member of ``RPR3`` (numpy backend) contains the point value at random
  points of the boxes, the two extreme corners and random vertices included;
  ``hc4_lce`` keeps every consistent point (poses from the inverse and the
  forward kinematics) and never empties a box that holds one;
  ``assembly_mode`` agrees with sign(det A) wherever it answers ±1;
* the compiled backend (``bind(rpr3.equations, "numba")``, the functions
  ``tracker/generic_hooks.py`` calls) gives the numpy backend's bounds bit
  for bit, with ``fast = rounds_to_nearest()`` and with ``fast = False``, as
  ``interval/jit.py`` claims when numpy's sin / cos are the C library's
  (checked at run time; else only enclosure of the point values is checked);
* arb (python-flint, 200 bits): at degenerate (point) boxes, an own arb
  transcription of the formulas of docs/robot-model.md ("The planar 3-RPR")
  from the exact float inputs; the interval result must contain the whole
  arb ball (exact comparisons with ``fractions.Fraction``), and be no wider
  than a few ulps of its terms.  This is the check of the outward rounding,
  run again in every CPU rounding mode (``fast`` off, and forced on).

Then property-based variants (hypothesis) of the lce and ddm_acc checks, and
mutation tests: copies of the equations module with one formula broken each
must make the checks above fail (a check that cannot fail is a defect).

Seeded numpy generators for the batch tests: every test builds a few hundred
boxes at once and evaluates the interval model once on the whole batch.
"""

from __future__ import annotations

import copy
import math
import types
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ampt_cli.config import load_config
from ampt_cli.interval import Interval, width
from ampt_cli.robots import make_robot
from ampt_cli.robots.rpr3 import equations as eqs
from ampt_cli.robots.rpr3 import point as rp
from ampt_cli.robots.rpr3.model import RPR3

REPO_ROOT = Path(__file__).resolve().parents[1]
CONFIG = REPO_ROOT / "configs" / "3rpr.toml"
N_BOX = 300  # boxes per test
N_PT = 24  # points per box: the two extreme corners, 6 random vertices, uniform ones
CENTRE = np.array([0.0, -0.03, -0.785398])  # the simulator's crossing point: on the Type 2 locus
SPAN = np.array([0.04, 0.04, 0.3])  # pose centres within ± SPAN of it
PROPERTY = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def robot() -> RPR3:
    return _robot()


_ROBOT: list = []


def _robot() -> RPR3:
    if not _ROBOT:
        _ROBOT.append(make_robot(load_config(CONFIG).robot))
    return _ROBOT[0]


# -- random boxes and points --------------------------------------------------
def _box(lo, hi) -> Interval:
    return Interval(np.asarray(lo, float), np.asarray(hi, float))


def _points(rng, box: Interval, m: int = N_PT) -> np.ndarray:
    """``m`` points of each box, ``(m,) + box.shape``: the two extreme corners, random vertices, then uniform."""
    u = rng.uniform(size=(m,) + box.shape)
    u[0] = 0.0
    if m > 1:
        u[1] = 1.0
    k = min(m, 8)
    if k > 2:
        u[2:k] = rng.integers(0, 2, size=(k - 2,) + box.shape)  # each coordinate at one of its ends
    return np.clip(box.lo + (box.hi - box.lo) * u, box.lo, box.hi)  # rounding may step out


def _log_uniform(rng, lo, hi, size) -> np.ndarray:
    return np.exp(rng.uniform(np.log(lo), np.log(hi), size))


def _around(rng, centre, w_min, w_max) -> Interval:
    """Boxes of widths log-uniform in [w_min, w_max] per component, containing ``centre`` off-centre."""
    centre = np.asarray(centre, float)
    w = _log_uniform(rng, w_min, w_max, centre.shape)
    f = rng.uniform(size=centre.shape)  # share of the width below the centre
    return _box(centre - f * w, centre + (1.0 - f) * w)


def _pose_centres(rng, n) -> np.ndarray:
    return CENTRE + SPAN * rng.uniform(-1.0, 1.0, (n, 3))


def _pose_boxes(rng, c) -> Interval:
    n = c.shape[0]
    w = np.concatenate([_log_uniform(rng, 1e-6, 5e-3, (n, 2)), _log_uniform(rng, 1e-6, 0.05, (n, 1))], axis=-1)
    f = rng.uniform(size=c.shape)
    return _box(c - f * w, c + (1.0 - f) * w)


def _xi_boxes(rng, robot, n) -> Interval:
    """ξ boxes: a quarter the whole geometry box, a third sub-boxes of it, the rest wider (up to ±1 mm)."""
    lo, hi = robot.params.lo, robot.params.hi
    a = lo + (hi - lo) * rng.uniform(size=(n, 15))
    b = lo + (hi - lo) * rng.uniform(size=(n, 15))
    out_lo, out_hi = np.minimum(a, b), np.maximum(a, b)
    kind = rng.uniform(size=(n, 1))
    whole = kind < 0.25
    wide = kind >= 0.6
    half = _log_uniform(rng, 1e-5, 1e-3, (n, 15))  # nominal ± up to 1 mm, off-centre
    f = rng.uniform(size=(n, 15))
    w_lo, w_hi = robot.nominal - 2 * f * half, robot.nominal + 2 * (1 - f) * half
    out_lo = np.where(whole, lo, np.where(wide, w_lo, out_lo))
    out_hi = np.where(whole, hi, np.where(wide, w_hi, out_hi))
    return _box(out_lo, out_hi)


def _mid(box: Interval) -> np.ndarray:
    return 0.5 * (box.lo + box.hi)


def _qd_boxes(rng, n) -> Interval:
    """Joint-rate boxes: half of one sign, the others straddling or touching 0 (sign(q̇) = [-1, 1])."""
    c = rng.uniform(-0.3, 0.3, (n, 3))
    w = _log_uniform(rng, 1e-6, 0.02, (n, 3))
    lo = np.where(c >= 0, np.abs(c) + 1e-6, c - w - 1e-6)
    hi = np.where(c >= 0, np.abs(c) + w + 1e-6, c - 1e-6)  # strictly one sign
    kind = rng.integers(0, 6, (n, 3))
    z = _log_uniform(rng, 1e-6, 5e-3, (n, 3))
    lo = np.where(kind == 1, -z * rng.uniform(size=(n, 3)), lo)  # straddling 0
    hi = np.where(kind == 1, z, hi)
    lo = np.where(kind == 2, 0.0, lo)  # [0, c]
    hi = np.where(kind == 2, z, hi)
    lo = np.where(kind == 3, -z, lo)  # [-c, 0]
    hi = np.where(kind == 3, 0.0, hi)
    return _box(lo, hi)


def _dyn_boxes(rng, robot, n, rel=0.05) -> Interval:
    """Dynamic parameter boxes: the robot's own for a third, boxes of up to ± ``rel`` around it for the rest."""
    d = robot.dyn_box
    half = _log_uniform(rng, 1e-6, rel, (n, 11)) * np.abs(_mid(d))
    f = rng.uniform(size=(n, 11))
    own = rng.uniform(size=(n, 1)) < 1 / 3
    lo = np.where(own, d.lo, np.minimum(d.lo, _mid(d) - 2 * f * half))
    hi = np.where(own, d.hi, np.maximum(d.hi, _mid(d) + 2 * (1 - f) * half))
    return _box(lo, hi)


def _setup(rng, robot, n=N_BOX) -> dict:
    """A batch of boxes (one row per box) for every input of the models."""
    c = _pose_centres(rng, n)
    x = _pose_boxes(rng, c)
    xi = _xi_boxes(rng, robot, n)
    q = _around(rng, rp.ik(c, _mid(xi)), 1e-6, 1e-3)
    v = _around(rng, np.concatenate([rng.uniform(-0.3, 0.3, (n, 2)), rng.uniform(-2, 2, (n, 1))], -1),
                1e-6, 0.05)
    qd = _qd_boxes(rng, n)
    qdd = _around(rng, rng.uniform(-5.0, 5.0, (n, 3)), 1e-6, 0.5)  # εq̈ = 0.25 m/s²
    tau = _around(rng, rng.uniform(-20.0, 20.0, (n, 3)), 1e-6, 2.0)  # ετ = 1 N
    # the centred form's increments: boxes minus their midpoints (as in the tracker), or any small boxes
    dq = _around(rng, rng.uniform(-1e-4, 1e-4, (n, 3)), 1e-7, 2e-4)
    dxi = _around(rng, rng.uniform(-1e-5, 1e-5, (n, 15)), 1e-7, 2e-5)
    sym = rng.uniform(size=(n, 1)) < 0.5
    dq = _box(np.where(sym, q.lo - _mid(q), dq.lo), np.where(sym, q.hi - _mid(q), dq.hi))
    dxi = _box(np.where(sym, xi.lo - _mid(xi), dxi.lo), np.where(sym, xi.hi - _mid(xi), dxi.hi))
    return dict(c=c, x=x, xi=xi, q=q, v=v, qd=qd, qdd=qdd, tau=tau, dq=dq, dxi=dxi,
                dyn=_dyn_boxes(rng, robot, n))


def _with_dyn(robot, dyn: Interval):
    """A shallow copy of the robot whose dynamic parameter box is the batch ``dyn`` ``(n, 11)``."""
    r = copy.copy(robot)
    r.dyn_box = dyn
    return r


def _assert_members(iv: Interval, pts: np.ndarray, what: str, tol=0.0) -> int:
    """Every finite point value lies in the interval (batch rows aligned); returns the count checked."""
    pts = np.asarray(pts, float)
    finite = np.isfinite(pts)
    with np.errstate(invalid="ignore"):
        inside = (iv.lo - tol <= pts) & (pts <= iv.hi + tol)
    bad = finite & ~inside
    if bad.any():
        idx = np.argwhere(bad)[0]
        box_idx = tuple(idx[1:])
        raise AssertionError(
            f"{what}: {int(bad.sum())} of {int(finite.sum())} point values outside the enclosure; "
            f"first at point {idx[0]}, entry {box_idx}: {pts[tuple(idx)]!r} not in "
            f"[{iv.lo[box_idx]!r}, {iv.hi[box_idx]!r}]"
        )
    return int(finite.sum())


# -- kinematic models -----------------------------------------------------------
def _sens_point(x, q, xi, dq, dxi) -> np.ndarray:
    """B dq + (∂f/∂ξ) dξ at a point, from the point LCE alone.

    f is a quadratic polynomial of (q, ξ) at a fixed pose, so its central
    difference is exact: f(q + dq, ξ + dξ) − f(q − dq, ξ − dξ) = 2 ∇f · (dq, dξ)
    (up to the rounding of the two values, :data:`SENS_TOL`).
    """
    return 0.5 * (rp.lce(x, q + dq, xi + dxi) - rp.lce(x, q - dq, xi - dxi))


SENS_TOL = 1e-16  # m²: a few ulps of f ± ~0.1 m² (the sensitivities themselves are 1e-9 .. 1e-4 m²)


def check_kinematics(robot, rng, b) -> dict:
    """lce, A, B, B·dq, the centred form's linear terms and b of FKM2 at random points of the boxes."""
    x, q, xi, v, qd, dq, dxi = (b[k] for k in ("x", "q", "xi", "v", "qd", "dq", "dxi"))
    xs, qs, xis, vs, qds = _points(rng, x), _points(rng, q), _points(rng, xi), _points(rng, v), _points(rng, qd)
    dqs, dxis = _points(rng, dq), _points(rng, dxi)
    n = {}
    n["lce"] = _assert_members(robot.lce(x, q, xi), rp.lce(xs, qs, xis), "lce")
    n["jac_x"] = _assert_members(robot.jac_x(x, q, xi), rp.jac_A(xs, qs, xis), "jac_x (A)")
    n["jac_q"] = _assert_members(robot.jac_q(x, q, xi), rp.jac_B(xs, qs, xis), "jac_q (B)")
    n["jac_q_dot"] = _assert_members(robot.jac_q_dot(x, q, xi, dq), rp.b_diag(xs, qs, xis) * dqs, "jac_q_dot (B dq)")
    n["lce_sensitivity"] = _assert_members(
        robot.lce_sensitivity(x, q, xi, dq, dxi), _sens_point(xs, qs, xis, dqs, dxis), "lce_sensitivity",
        tol=SENS_TOL)
    n["fkm2_rhs"] = _assert_members(robot.fkm2_rhs(x, v, q, qd, xi), rp.rhs_b(xs, vs, qs, qds, xis), "fkm2_rhs (b)")
    return n


@pytest.mark.parametrize("seed", [1, 2])
def test_kinematic_enclosures_contain_point_values(robot, seed):
    rng = np.random.default_rng(seed)
    b = _setup(rng, robot)
    n = check_kinematics(robot, rng, b)
    per = {"lce": 3, "jac_x": 9, "jac_q": 9, "jac_q_dot": 3, "lce_sensitivity": 3, "fkm2_rhs": 3}
    for k, m in per.items():
        assert n[k] == N_PT * N_BOX * m, k  # every point value is finite and checked
    # not vacuous: the enclosures are informative (finite, and not much wider than the point spread)
    got = robot.lce(b["x"], b["q"], b["xi"])
    assert np.all(np.isfinite(got.lo) & np.isfinite(got.hi))
    spread = np.ptp(rp.lce(_points(rng, b["x"]), _points(rng, b["q"]), _points(rng, b["xi"])), axis=0)
    assert np.median(width(got) / np.maximum(spread, 1e-300)) < 5.0


def test_lce_sensitivity_point_reference_is_exact(robot):
    """The central-difference reference of the sensitivity is the gradient product (here on point boxes)."""
    rng = np.random.default_rng(13)
    b = _setup(rng, robot, 100)
    x, q, xi, dq, dxi = (_points(rng, b[k], 1)[0] for k in ("x", "q", "xi", "dq", "dxi"))
    got = robot.lce_sensitivity(Interval(x), Interval(q), Interval(xi), Interval(dq), Interval(dxi))
    ref = _sens_point(x, q, xi, dq, dxi)
    _assert_members(got, ref[None], "lce_sensitivity at points", tol=SENS_TOL)
    assert np.max(width(got)) < 1e-16


# -- dynamic models -------------------------------------------------------------
def _eps(robot, force, moment, n) -> np.ndarray:
    return np.broadcast_to(np.asarray(robot.platform_bounds(force, moment), float), (n, 3)).copy()


def check_ddm_acc(robot, rng, b, force=0.75, moment=0.04, m=N_PT) -> int:
    """Eq. (39) at random points, friction with np.sign(q̇), plus a platform wrench |w_j| <= ε_j."""
    n = b["x"].shape[0]
    eps = _eps(robot, force, moment, n)
    r = _with_dyn(robot, b["dyn"])
    got = r.ddm_acc(b["x"], b["q"], b["qd"], b["qdd"], b["tau"], b["xi"], eps)
    pts = {k: _points(rng, b[k], m) for k in ("x", "q", "qd", "qdd", "tau", "xi", "dyn")}
    w = rng.uniform(-1.0, 1.0, (m, n, 3))
    w[0], w[1] = -1.0, 1.0  # the extreme wrenches
    w = w * eps
    ref = rp.ddm_acc_point(pts["x"], pts["q"], pts["qd"], pts["qdd"], pts["tau"], pts["dyn"], pts["xi"])
    mass = np.stack([pts["dyn"][..., 0], pts["dyn"][..., 0], pts["dyn"][..., 1]], axis=-1)
    ref = ref + w / mass
    count = _assert_members(got, ref, f"ddm_acc, platform bounds {force} N, {moment} N·m")
    assert count == ref.size
    assert np.all(np.isfinite(got.lo) & np.isfinite(got.hi))  # finite everywhere (Type 2 included)
    return count


@pytest.mark.parametrize("force, moment", [(0.0, 0.0), (0.75, 0.04)])
def test_ddm_acc_contains_eq39_at_points(robot, force, moment):
    rng = np.random.default_rng(5)
    b = _setup(rng, robot)
    check_ddm_acc(robot, rng, b, force, moment)


def test_ddm_acc_platform_bounds_per_coordinate(robot):
    """[force, force, moment]: the moment bound acts on φ̈ only, through I_zz; a scalar bound is one for all."""
    rng = np.random.default_rng(14)
    b = _setup(rng, robot, 50)
    thin = {k: _around(rng, _mid(b[k]), 1e-12, 1e-11) for k in ("x", "q", "qd", "qdd", "tau", "xi")}
    args = [thin[k] for k in ("x", "q", "qd", "qdd", "tau", "xi")]
    w0 = width(robot.ddm_acc(*args, 0.0))
    w1 = width(robot.ddm_acc(*args, _eps(robot, 0.75, 0.04, 50)))
    m, izz = _mid(robot.dyn_box)[0:2]
    np.testing.assert_allclose(w1 - w0, np.array([1.5 / m, 1.5 / m, 0.08 / izz]) + 0 * w0, rtol=1e-9)
    w2 = width(robot.ddm_acc(*args, 0.04))
    np.testing.assert_allclose(w2 - w0, np.array([0.08 / m, 0.08 / m, 0.08 / izz]) + 0 * w0, rtol=1e-9)


def test_ddm_acc_friction_sign(robot):
    """q̇ boxes holding or touching 0 cover both friction directions; one-signed boxes only theirs."""
    rng = np.random.default_rng(6)
    n = 120
    b = _setup(rng, robot, n)
    thin = {k: _around(rng, _mid(b[k]), 1e-12, 1e-11) for k in ("x", "q", "qdd", "tau", "xi")}
    sign = rng.choice([-1.0, 1.0], (n, 3))
    mag = _log_uniform(rng, 1e-6, 0.3, (n, 3))
    for name, qd in (
        ("zero", Interval(np.zeros((n, 3)))),
        ("touching", _box(np.minimum(0.0, sign * mag), np.maximum(0.0, sign * mag))),
        ("straddling", _box(-mag, mag)),
        ("one sign", _box(sign * mag * np.where(sign > 0, 1.0, 2.0), sign * mag * np.where(sign > 0, 2.0, 1.0))),
    ):
        got = robot.ddm_acc(thin["x"], thin["q"], qd, thin["qdd"], thin["tau"], thin["xi"], 0.0)
        pts = {k: _points(rng, thin[k], 8) for k in thin}
        dyn = _points(rng, robot.dyn_box, 8 * n).reshape(8, n, 11)
        qds = _points(rng, qd, 8)
        _assert_members(got, rp.ddm_acc_point(pts["x"], pts["q"], qds, pts["qdd"], pts["tau"], dyn, pts["xi"]),
                        f"ddm_acc, q̇ {name}")
        # the other friction directions: every sign vector must be a member iff the q̇ box allows it
        c = {k: _mid(thin[k]) for k in thin}
        for s in np.array(np.meshgrid([-1.0, 1.0], [-1.0, 1.0], [-1.0, 1.0])).reshape(3, -1).T:
            qd_s = np.broadcast_to(s * 1e-3, (n, 3))  # rates of those signs (only the sign counts)
            ref = rp.ddm_acc_point(c["x"], c["q"], qd_s, c["qdd"], c["tau"], _mid(robot.dyn_box), c["xi"])
            allowed = np.all((qd.lo < 0) & (s < 0) | (qd.hi > 0) & (s > 0) | (qd.lo <= 0) & (qd.hi >= 0), axis=-1)
            with np.errstate(invalid="ignore"):
                inside = np.all((got.lo <= ref) & (ref <= got.hi), axis=-1)
            assert np.all(inside[allowed]), f"q̇ {name}: an allowed friction direction is not covered"
            if name == "one sign":
                assert not np.any(inside[~allowed]), "q̇ of one sign: the opposite friction is not excluded"


# -- contractor and predicates ------------------------------------------------------
def _consistent(rng, robot, n, m=N_PT, w_max=5e-3):
    """Pose and ξ boxes with consistent points (p, ik(p, ξ), ξ) and the hull of their joints (+ slack)."""
    c = _pose_centres(rng, n)
    x = _pose_boxes(rng, c)
    if w_max < 5e-3:
        x = _box(c - (c - x.lo) * w_max / 5e-3, c + (x.hi - c) * w_max / 5e-3)
    xi = _xi_boxes(rng, robot, n)
    ps, xis = _points(rng, x, m), _points(rng, xi, m)
    qs = rp.ik(ps, xis)
    pad = _log_uniform(rng, 1e-7, 1e-3, (n, 3)) * (rng.uniform(size=(n, 1)) < 0.8)  # an encoder count, more
    q = _box(qs.min(axis=0) - pad, qs.max(axis=0) + pad)
    return x, q, xi, ps, qs, xis


def _inflate(box: Interval, factor: float) -> Interval:
    m, r = _mid(box), 0.5 * (box.hi - box.lo)
    return _box(np.minimum(box.lo, m - factor * r), np.maximum(box.hi, m + factor * r))


def check_hc4_keeps(robot, x, q, xi, ps, what) -> Interval:
    """hc4_lce keeps every consistent pose ``ps (m, n, 3)`` of the boxes (NaN rows: none), never enlarges."""
    out = robot.hc4_lce(x, q, xi)
    _assert_members(out, ps, what)
    held = np.any(np.all(np.isfinite(ps), axis=-1), axis=0)
    assert not np.any(np.isnan(out.lo[held])), f"{what}: a box holding a consistent point was emptied"
    live = ~np.isnan(out.lo)
    assert np.all((out.lo >= x.lo)[live]) and np.all((out.hi <= x.hi)[live]), f"{what}: enlarged"
    phi_live = live[..., 2]
    assert np.all(out.lo[..., 2][phi_live] == x.lo[..., 2][phi_live])  # φ is left to Newton
    assert np.all(out.hi[..., 2][phi_live] == x.hi[..., 2][phi_live])
    return out


@pytest.mark.parametrize("seed", [8, 9])
def test_hc4_lce_keeps_every_consistent_point(robot, seed):
    rng = np.random.default_rng(seed)
    x, q, xi, ps, qs, xis = _consistent(rng, robot, N_BOX)
    assert np.max(np.abs(rp.lce(ps, qs, xis))) < 1e-15  # f = 0 at the reference points
    shrunk = []
    for factor in (1.0, 4.0, 50.0):  # the box itself, and wider ones that hc4 must cut
        xb = _inflate(x, factor)
        out = check_hc4_keeps(robot, xb, q, xi, ps, f"hc4_lce, pose box x{factor}")
        check_hc4_keeps(robot, out, q, xi, ps, f"hc4_lce applied twice, x{factor}")
        shrunk.append(np.mean(np.any(width(out[..., :2]) < 0.99 * width(xb[..., :2]), axis=-1)))
    assert shrunk[-1] > 0.5  # the contractor does contract


def test_hc4_lce_keeps_the_extreme_consistent_poses(robot):
    """Poses from the forward kinematics at vertices of the joint and ξ boxes.

    They lie on the boundary of the consistent set, where the backward
    projections are tight; the pose box is twice the hull of the solutions
    nearest the centre, and every forward-kinematics solution inside it
    (nearest or not) must be kept.
    """
    rng = np.random.default_rng(12)
    n, m = 200, 24
    c = _pose_centres(rng, n)
    xi = _xi_boxes(rng, robot, n)
    q = _around(rng, rp.ik(c, _mid(xi)), 1e-5, 2e-3)
    qs = _points(rng, q, m)
    xis = _points(rng, xi, m)
    sols = rp.fk(qs, xis)  # (m, n, 6, 3)
    assert np.all(np.abs(rp.lce(sols, qs[..., None, :], xis[..., None, :]))[np.isfinite(sols[..., 0])] < 1e-12)
    d = rp.pose_distance(sols, c[None, :, None, :], rp.platform_radius(xis)[..., None])
    k = np.argmin(np.where(np.isfinite(d), d, np.inf), axis=-1)
    near = np.take_along_axis(sols, k[..., None, None], axis=-2)[..., 0, :]  # (m, n, 3)
    ok = np.isfinite(near[..., 0]) & (np.take_along_axis(d, k[..., None], -1)[..., 0] < 0.02)
    lo = np.where(ok[..., None], near, np.inf).min(axis=0)
    hi = np.where(ok[..., None], near, -np.inf).max(axis=0)
    keep = np.all(np.isfinite(lo), axis=-1)
    assert keep.mean() > 0.9
    hull = _box(np.where(keep[:, None], lo, 0.0), np.where(keep[:, None], hi, 1e-3))
    for factor, least in ((2.0, 0.3), (4.0, 0.8)):
        # (x, y) inflated, φ the hull of the solutions: HC4 leaves φ alone, and the legs' annuli over a
        # wider φ range are too thick to cut a box of this size
        wide = _inflate(hull, factor)
        x = _box(np.concatenate([wide.lo[:, :2], hull.lo[:, 2:]], 1),
                 np.concatenate([wide.hi[:, :2], hull.hi[:, 2:]], 1))
        inside = np.all((x.lo[None, :, None] <= sols) & (sols <= x.hi[None, :, None]), axis=-1)  # (m, n, 6)
        inside &= keep[None, :, None]
        ps = np.where(inside[..., None], sols, np.nan).transpose(0, 2, 1, 3).reshape(m * 6, n, 3)
        out = check_hc4_keeps(robot, x, q, xi, ps, f"hc4_lce at the extreme poses, (x, y) x{factor}")
        cut = np.any(width(out[..., :2]) < 0.99 * width(x[..., :2]), axis=-1)
        assert np.mean(cut[keep]) > least  # the projections are active


def test_hc4_lce_empties_inconsistent_boxes(robot):
    """A pose box 2 cm from every point consistent with the joints is emptied (all coordinates NaN)."""
    c = CENTRE.copy()
    q = rp.ik(c, robot.nominal)
    out = robot.hc4_lce(_box(c + [0.02, 0.02, 0.0], c + [0.021, 0.021, 1e-3]), Interval(q - 1e-4, q + 1e-4),
                        robot.params)
    assert np.all(np.isnan(out.lo)) and np.all(np.isnan(out.hi))


def check_assembly_mode(robot, rng, x, q, xi) -> np.ndarray:
    mode = robot.assembly_mode(x, q, xi)
    assert mode.dtype == np.int8 and set(np.unique(mode)) <= {-1, 0, 1}
    det = rp.det_A(_points(rng, x), _points(rng, q), _points(rng, xi))
    assert np.all(det[:, mode == 1] > 0), "assembly_mode +1 where a point has det A <= 0"
    assert np.all(det[:, mode == -1] < 0), "assembly_mode -1 where a point has det A >= 0"
    return mode


def test_assembly_mode_agrees_with_the_sign_of_det_a(robot):
    rng = np.random.default_rng(10)
    x, q, xi, _, _, _ = _consistent(rng, robot, 2 * N_BOX, w_max=2e-3)
    mode = check_assembly_mode(robot, rng, x, q, xi)
    # both aspects are met around the crossing point, and most small boxes are decided
    assert np.sum(mode == 1) > 20 and np.sum(mode == -1) > 20 and np.sum(mode == 0) > 5
    assert np.mean(mode != 0) > 0.5


def _locus_y(x0, phi, xi, lo=-0.06, hi=0.0) -> float:
    """y where det A(x0, y, φ) = 0, by bisection."""
    g = lambda y: float(rp.det_A(np.array([x0, y, phi]), None, xi))  # noqa: E731
    g_lo = g(lo)
    assert g_lo * g(hi) < 0, "no Type 2 point in the bracket"
    for _ in range(80):
        m = 0.5 * (lo + hi)
        if g(m) * g_lo > 0:
            lo, g_lo = m, g(m)
        else:
            hi = m
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("x0", [-0.02, 0.0, 0.02])
def test_assembly_mode_flips_across_the_type2_locus(robot, x0):
    phi = CENTRE[2]
    ys = _locus_y(x0, phi, robot.nominal)
    sides = {}
    for dy in (-5e-3, -2e-3, 2e-3, 5e-3):
        c = np.array([x0, ys + dy, phi])
        x = _box(c - [1e-4, 1e-4, 1e-4], c + [1e-4, 1e-4, 1e-4])
        q = Interval(rp.ik(c, robot.nominal) - 1e-6, rp.ik(c, robot.nominal) + 1e-6)
        m = int(robot.assembly_mode(x, q, robot.params))
        assert m == int(np.sign(rp.det_A(c, None, robot.nominal))), f"dy = {dy}"
        sides.setdefault(np.sign(dy), set()).add(m)
    assert len(sides[-1.0]) == 1 and len(sides[1.0]) == 1 and sides[-1.0] != sides[1.0]
    c = np.array([x0, ys, phi])
    x = _box(c - 1e-3, c + 1e-3)
    assert int(robot.assembly_mode(x, Interval(rp.ik(c, robot.nominal)), robot.params)) == 0  # straddles


def test_near_type1_agrees_with_points(robot):
    rng = np.random.default_rng(15)
    b = _setup(rng, robot)
    q = b["q"]
    # a third of the boxes get a leg whose length may vanish (q_i near -δ_i, i.e. near 0)
    leg = rng.integers(0, 3, N_BOX)
    at_zero = rng.uniform(size=N_BOX) < 1 / 3
    lo, hi = q.lo.copy(), q.hi.copy()
    z = _log_uniform(rng, 1e-6, 1e-3, N_BOX)
    rows = np.flatnonzero(at_zero)
    lo[rows, leg[rows]] = -z[rows] * rng.uniform(size=rows.size)
    hi[rows, leg[rows]] = z[rows] * rng.uniform(size=rows.size)
    q = _box(lo, hi)
    t1 = robot.near_type1(b["x"], q, b["xi"])
    assert t1.dtype == bool and t1.shape == (N_BOX,)
    bd = rp.b_diag(_points(rng, b["x"]), _points(rng, q), _points(rng, b["xi"]))
    # where it answers False no B_ii may vanish: each keeps one sign over the box (negative in the workspace)
    same_sign = np.all(np.all(bd > 0, axis=0) | np.all(bd < 0, axis=0), axis=-1)
    assert np.all(same_sign[~t1])
    assert np.all(bd[:, ~t1 & ~at_zero] < 0)
    # exact: True iff some ρ_i = q_i + δ_i box holds 0
    rho_lo, rho_hi = q.lo + b["xi"].lo[:, 12:], q.hi + b["xi"].hi[:, 12:]
    may = np.any((rho_lo <= 0) & (rho_hi >= 0), axis=-1)
    assert np.all(t1[may])
    assert np.all(~t1[~at_zero])  # legs of 0.05-0.3 m: never near Type 1 in the workspace
    assert np.array_equal(t1, may)
    assert t1.sum() > 50


def test_in_workspace_never_rejects_a_reachable_box(robot):
    """No stroke limits are modelled: every box (all reachable by some leg lengths) is inside."""
    rng = np.random.default_rng(11)
    b = _setup(rng, robot)
    inside = robot.in_workspace(b["x"], b["xi"])
    assert inside.dtype == bool and inside.shape == (N_BOX,) and np.all(inside)
    assert np.all(np.isfinite(rp.ik(_points(rng, b["x"]), _points(rng, b["xi"]))))  # reachable indeed
    assert bool(robot.in_workspace(_box([0.3, 0.3, 1.0], [0.31, 0.31, 1.1]), robot.params))


# -- the compiled backend (numba) ---------------------------------------------------------
def _libm_trig_is_numpys() -> bool:
    """The bit-for-bit claim of interval/jit.py needs numpy's float64 sin / cos to be the C library's."""
    from numba import njit

    probe = np.random.default_rng(0).uniform(-7, 7, 20000)

    @njit
    def trig(a):
        out = np.empty((2, a.size))
        for i in range(a.size):
            out[0, i] = math.sin(a[i])
            out[1, i] = math.cos(a[i])
        return out

    o = trig(probe)
    return bool(np.array_equal(o[0], np.sin(probe)) and np.array_equal(o[1], np.cos(probe)))


def _compiled_sources() -> list[Path]:
    """The files whose code the compiled equations carry: their own, and what they inline or call."""
    from ampt_cli.interval import jit, jit_ops
    from ampt_cli.robots import equations

    return [Path(m.__file__) for m in (eqs, equations, jit_ops, jit)]


def _refresh_stale_cache(ns) -> None:
    """Recompile the bound functions when a file they inline changed since they were cached.

    numba's disk cache checks only the file of each cached function
    (robots/rpr3/equations.py); the code of ``interval/jit_ops.py`` (inlined) and of
    ``interval/jit.py`` (linked in) is not checked, so without this the tests
    below could compare the numpy backend with stale compiled code.
    """
    import hashlib

    digest = hashlib.sha256(b"".join(p.read_bytes() for p in _compiled_sources())).hexdigest()
    disp = [v for v in vars(ns).values() if hasattr(v, "_cache")]
    try:
        marker = Path(disp[0]._cache.cache_path) / "test_rpr3_interval.sources.sha256"
        if marker.is_file() and marker.read_text().strip() == digest:
            return
        for d in disp:
            if d.overloads:
                d.recompile()  # flushes its cache too
            else:
                d._cache.flush()
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(digest + "\n")
    except (OSError, AttributeError, IndexError):  # no writable cache: nothing stale to fear
        pass


@pytest.fixture(scope="module")
def nb():
    pytest.importorskip("numba")
    from ampt_cli.robots.equations import bind

    ns = bind(eqs, "numba")
    _refresh_stale_cache(ns)
    return ns


@pytest.fixture(scope="module")
def same_trig():
    pytest.importorskip("numba")
    return _libm_trig_is_numpys()


def _rows(box: Interval) -> list:
    """The rows of a ``(n, k)`` batch as tuples of ``(lo, hi)`` float pairs (the compiled backend's intervals)."""
    return [tuple(zip(lo, hi)) for lo, hi in zip(box.lo.tolist(), box.hi.tolist())]


def _stack(res) -> Interval:
    """Compiled results, one tuple of ``(lo, hi)`` (or of rows of them) per box, as a batch."""
    a = np.array(res, dtype=float)  # (n, k, 2) or (n, k, k, 2)
    return Interval._unsafe(a[..., 0].copy(), a[..., 1].copy())


def _compiled(nb, b, fast, eps, dyn=None) -> dict:
    """Every compiled equation over the rows of the batch ``b``."""
    x, q, xi, v, qd, qdd, tau, dq, dxi = (_rows(b[k]) for k in ("x", "q", "xi", "v", "qd", "qdd", "tau", "dq", "dxi"))
    dyn = _rows(b["dyn"] if dyn is None else dyn)
    e = [tuple((-float(a), float(a)) for a in row) for row in eps]
    n = len(x)
    q = [nb.joints(q[i], xi[i], fast) for i in range(n)]  # the joint terms, as the compiled step passes them
    xr = x  # the pose itself, for in_workspace
    x = [nb.pose_terms(x[i], xi[i], fast) for i in range(n)]  # the pose terms, as the compiled step passes them
    out = {
        "lce": _stack([nb.lce(x[i], q[i], xi[i], fast) for i in range(n)]),
        "jac_x": _stack([nb.jac_x_rows(x[i], q[i], xi[i], fast) for i in range(n)]),
        "b_diag": _stack([nb.b_diag(x[i], q[i], xi[i], fast) for i in range(n)]),
        "jac_q_dot": _stack([nb.jac_q_dot(x[i], q[i], xi[i], dq[i], fast) for i in range(n)]),
        "lce_sensitivity": _stack([nb.lce_sensitivity(x[i], q[i], xi[i], dq[i], dxi[i], fast) for i in range(n)]),
        "fkm2_rhs": _stack([nb.fkm2_rhs(x[i], v[i], q[i], qd[i], xi[i], fast) for i in range(n)]),
        "ddm_acc": _stack([nb.ddm_acc(x[i], q[i], qd[i], qdd[i], tau[i], xi[i], dyn[i], e[i], fast)
                           for i in range(n)]),
        "hc4": _stack([nb.hc4(x[i], q[i], xi[i], fast) for i in range(n)]),
        "near_type1": np.array([nb.near_type1(x[i], q[i], xi[i], fast) for i in range(n)]),
        "in_workspace": np.array([nb.in_workspace(xr[i], xi[i], fast) for i in range(n)]),
    }
    return out


def _numpy(robot, b, eps) -> dict:
    x, q, xi = b["x"], b["q"], b["xi"]
    r = _with_dyn(robot, b["dyn"])
    hc4 = robot.eq.hc4(*robot._args(x, q, xi), None)  # the raw pass (hc4_lce then empties a whole dead row)
    return {
        "lce": robot.lce(x, q, xi),
        "jac_x": robot.jac_x(x, q, xi),
        "b_diag": robot._vec(robot.eq.b_diag(*robot._args(x, q, xi), None)),
        "jac_q_dot": robot.jac_q_dot(x, q, xi, b["dq"]),
        "lce_sensitivity": robot.lce_sensitivity(x, q, xi, b["dq"], b["dxi"]),
        "fkm2_rhs": robot.fkm2_rhs(x, b["v"], q, b["qd"], xi),
        "ddm_acc": r.ddm_acc(x, q, b["qd"], b["qdd"], b["tau"], xi, eps),
        "hc4": robot._vec(hc4),
        "near_type1": robot.near_type1(x, q, xi),
        "in_workspace": robot.in_workspace(x, xi),
    }


def _hc4_batch(rng, robot, n):
    """Boxes for the contractor: consistent ones, inflated ones it cuts, and some it empties."""
    x, q, xi, ps, _, _ = _consistent(rng, robot, n)
    x = _inflate(x, rng.choice([1.0, 4.0, 50.0], (n, 1)))
    far = rng.uniform(size=n) < 0.2
    shift = np.where(far[:, None], [0.02, -0.02, 0.0], 0.0)
    return _box(x.lo + shift, x.hi + shift), q, xi, np.where(far[None, :, None], np.nan, ps)


@pytest.mark.parametrize("seed", [21, 22])
def test_compiled_equations_match_numpy_bit_for_bit(robot, nb, same_trig, seed):
    from ampt_cli.interval.jit import rounds_to_nearest

    rng = np.random.default_rng(seed)
    n = 200
    b = _setup(rng, robot, n)
    # half the rows get the contractor's boxes (so that HC4's projections cut and sometimes empty)
    hx, hq, hxi, hps = _hc4_batch(rng, robot, n)
    half = np.arange(n) < n // 2
    for k, new in (("x", hx), ("q", hq), ("xi", hxi)):
        b[k] = _box(np.where(half[:, None], new.lo, b[k].lo), np.where(half[:, None], new.hi, b[k].hi))
    eps = _eps(robot, 0.75, 0.04, n) * (rng.uniform(size=(n, 1)) < 0.8)
    ref = _numpy(robot, b, eps)
    assert np.any(np.isnan(ref["hc4"].lo)) and not np.all(np.isnan(ref["hc4"].lo))
    fast = rounds_to_nearest()
    assert fast, "the tests run in round-to-nearest"
    for flag in (fast, False):
        got = _compiled(nb, b, flag, eps)
        for name, r in ref.items():
            g = got[name]
            if isinstance(r, np.ndarray):
                assert np.array_equal(g, r), f"{name} (fast={flag})"
                continue
            assert g.shape == r.shape, name
            if same_trig or name in ("b_diag", "jac_q_dot"):  # these two take no sin / cos
                assert np.array_equal(g.lo, r.lo, equal_nan=True) and np.array_equal(g.hi, r.hi, equal_nan=True), (
                    f"{name} (fast={flag}): compiled bounds differ from numpy's")
            else:  # libm's sin / cos differ from numpy's here: compare as enclosures only
                assert np.array_equal(np.isnan(g.lo), np.isnan(r.lo)), name
    # and the compiled results enclose the point values (independently of the numpy backend)
    got = _compiled(nb, b, fast, eps)
    sub = {k: b[k] for k in ("x", "q", "xi", "v", "qd", "dq", "dxi")}
    xs, qs, xis, vs, qds, dqs, dxis = (_points(rng, sub[k], 8) for k in ("x", "q", "xi", "v", "qd", "dq", "dxi"))
    _assert_members(got["lce"], rp.lce(xs, qs, xis), "compiled lce")
    _assert_members(got["jac_x"], rp.jac_A(xs, qs, xis), "compiled A")
    _assert_members(got["b_diag"], rp.b_diag(xs, qs, xis), "compiled B")
    _assert_members(got["jac_q_dot"], rp.b_diag(xs, qs, xis) * dqs, "compiled B dq")
    _assert_members(got["lce_sensitivity"], _sens_point(xs, qs, xis, dqs, dxis), "compiled sensitivity", SENS_TOL)
    _assert_members(got["fkm2_rhs"], rp.rhs_b(xs, vs, qs, qds, xis), "compiled b")
    dead = np.any(np.isnan(got["hc4"].lo), axis=-1)
    kept = np.where(half[None, :, None], hps, np.nan)
    _assert_members(got["hc4"], kept, "compiled hc4")
    assert not np.any(dead[np.any(np.isfinite(kept[..., 0]), axis=0)])
    np.testing.assert_array_equal(dead, np.any(np.isnan(robot.hc4_lce(b["x"], b["q"], b["xi"]).lo), axis=-1))


def test_compiled_ddm_acc_encloses_points(robot, nb):
    from ampt_cli.interval.jit import rounds_to_nearest

    rng = np.random.default_rng(23)
    n = 200
    b = _setup(rng, robot, n)
    eps = _eps(robot, 0.75, 0.04, n)
    got = _compiled(nb, b, rounds_to_nearest(), eps)["ddm_acc"]
    pts = {k: _points(rng, b[k], 8) for k in ("x", "q", "qd", "qdd", "tau", "xi", "dyn")}
    w = rng.uniform(-1.0, 1.0, (8, n, 3)) * eps
    mass = np.stack([pts["dyn"][..., 0], pts["dyn"][..., 0], pts["dyn"][..., 1]], axis=-1)
    ref = rp.ddm_acc_point(pts["x"], pts["q"], pts["qd"], pts["qdd"], pts["tau"], pts["dyn"], pts["xi"]) + w / mass
    _assert_members(got, ref, "compiled ddm_acc")


# -- arb: the rigour of the outward rounding ------------------------------------------------
ARB_PREC = 200
N_ARB = 30


def _frac(a) -> Fraction:
    m, e = a.man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def _arb_model(x, v, q, qd, qdd, tau, xi, dyn):
    """lce, A, b (FKM2) and ẍ of eq. (39) without the platform wrench, in arb, from docs/robot-model.md.

    Written from the documented formulas, not from the module under test:
    w_i = P + R(φ) b_i − A_i, f_i = w_i·w_i − ρ_i², ρ_i = q_i + δ_i;
    A row i = 2 (w_ix, w_iy, w_i·R' b_i), R' b = (−(R b)_y, (R b)_x);
    b_i = −2 (|ẇ_i|² − φ̇² w_i·R b_i − ρ̇_i²), ẇ_i = ṗ + φ̇ R' b_i, ρ̇ = q̇;
    M ẍ = Jinvᵀ f', Jinv = −B⁻¹ A, B = diag(−2 ρ_i),
    f'_i = τ_i − m_a,i ρ̈_i − F_s,i sign(ρ̇_i) − Off_i (τ the actuator forces).

    Returns the arb values and, per value, a float scale: a bound of the sum
    of the magnitudes of its terms, against which a point box's width is the
    rounding error (cancellation makes the value itself no yardstick).
    """
    from flint import arb

    X, Y, PH = (arb(float(t)) for t in x)
    vx, vy, w = (arb(float(t)) for t in v)
    c, s = PH.cos(), PH.sin()
    m, izz = arb(float(dyn[0])), arb(float(dyn[1]))
    f, A, bb, jinv, fp = [], [], [], [], []
    sc = {"lce": [], "A": [], "b": [], "acc": []}
    jinv_sc, fp_sc = [], []
    for i in range(3):
        ax, ay = arb(float(xi[2 * i])), arb(float(xi[2 * i + 1]))
        bx, by = arb(float(xi[6 + 2 * i])), arb(float(xi[7 + 2 * i]))
        rho = arb(float(q[i])) + arb(float(xi[12 + i]))
        rbx, rby = c * bx - s * by, s * bx + c * by
        dbx, dby = -rby, rbx  # R' b
        wx, wy = X + rbx - ax, Y + rby - ay
        f.append(wx * wx + wy * wy - rho * rho)
        row = [2 * wx, 2 * wy, 2 * (wx * dbx + wy * dby)]
        A.append(row)
        wdx, wdy = vx + w * dbx, vy + w * dby
        rd = arb(float(qd[i]))
        bb.append(-2 * (wdx * wdx + wdy * wdy - w * w * (wx * rbx + wy * rby) - rd * rd))
        bii = -2 * rho
        jinv.append([-a / bii for a in row])
        sgn = (float(qd[i]) > 0) - (float(qd[i]) < 0)
        fp.append(arb(float(tau[i])) - arb(float(dyn[2 + i])) * arb(float(qdd[i])) - arb(float(dyn[5 + i])) * sgn
                  - arb(float(dyn[8 + i])))
        # magnitudes (floats): |c|, |s| <= 1
        nb_ = abs(xi[6 + 2 * i]) + abs(xi[7 + 2 * i])
        nw = abs(x[0]) + abs(x[1]) + abs(xi[2 * i]) + abs(xi[2 * i + 1]) + nb_
        r_ = abs(q[i]) + abs(xi[12 + i])
        sc["lce"].append(2 * nw * nw + r_ * r_)
        a_sc = [2 * nw, 2 * nw, 4 * nw * nb_]
        sc["A"].append(a_sc)
        sc["b"].append(2 * (2 * (abs(v[0]) + abs(v[1]) + abs(v[2]) * nb_) ** 2 + v[2] ** 2 * nw * nb_ + qd[i] ** 2))
        jinv_sc.append([a_ / (2 * float(rho.mid())) for a_ in a_sc])
        fp_sc.append(abs(tau[i]) + abs(dyn[2 + i] * qdd[i]) + abs(dyn[5 + i]) + abs(dyn[8 + i]))
    mass = (m, m, izz)
    acc = [(jinv[0][j] * fp[0] + jinv[1][j] * fp[1] + jinv[2][j] * fp[2]) / mass[j] for j in range(3)]
    ms = (dyn[0], dyn[0], dyn[1])
    sc["acc"] = [sum(jinv_sc[i][j] * fp_sc[i] for i in range(3)) / ms[j] for j in range(3)]
    return f, A, bb, acc, mass, sc


class _ArbCheck:
    """Rigorous containment of arb balls in float intervals, and a record of balls wider than the interval."""

    def __init__(self):
        self.checked = 0
        self.wide = []
        self.rel = {}  # quantity -> widths of the point-box results relative to their scale

    def inside(self, lo: float, hi: float, lower, upper, what: str, scale=None):
        """Every value of the ball [lower, upper] (arb, exact ends) lies in [lo, hi] (floats)."""
        assert math.isfinite(lo) and math.isfinite(hi), f"{what}: not finite [{lo}, {hi}]"
        L, U = _frac(lower), _frac(upper)
        if U - L > Fraction(hi) - Fraction(lo):  # the reference is too coarse to test the enclosure fully
            mid = (L + U) / 2
            assert Fraction(lo) <= mid <= Fraction(hi), f"{what}: arb midpoint {float(mid)!r} not in [{lo!r}, {hi!r}]"
            self.wide.append(what)
        else:
            assert Fraction(lo) <= L and U <= Fraction(hi), (
                f"{what}: [{lo!r}, {hi!r}] does not contain the exact value in [{float(L)!r}, {float(U)!r}]")
        self.checked += 1
        if scale is not None:
            self.rel.setdefault(what.split()[1].split("[")[0], []).append((hi - lo) / scale)

    def ball(self, lo, hi, b, what, scale=None):
        self.inside(lo, hi, b.lower(), b.upper(), what, scale)


def _arb_points(rng, robot, n):
    """Point inputs: poses, joints by the inverse kinematics (or off it), rates, ξ and dynamics in their boxes."""
    b = _setup(rng, robot, n)
    pts = {k: _points(rng, b[k], 3)[2] for k in ("x", "q", "xi", "v", "qdd", "tau", "dyn")}  # random vertices
    pts["x"] = _pose_centres(rng, n)
    pts["q"] = np.where(rng.uniform(size=(n, 1)) < 0.5, rp.ik(pts["x"], pts["xi"]), pts["q"])
    qd = rng.uniform(-0.3, 0.3, (n, 3))
    pts["qd"] = np.where(np.abs(qd) < 1e-3, 1e-3, qd)
    return pts


def _arb_run(check, results, pts, eps, label):
    """Compare interval results ``results`` (numpy-batch-shaped dicts) with the arb model at every point."""
    from flint import arb, ctx

    n = pts["x"].shape[0]
    with ctx.workprec(ARB_PREC):
        for i in range(n):
            f, A, bb, acc, mass, sc = _arb_model(*(pts[k][i] for k in ("x", "v", "q", "qd", "qdd", "tau", "xi", "dyn")))
            for j in range(3):
                r = results["lce"]
                check.ball(r.lo[i, j], r.hi[i, j], f[j], f"{label} lce[{j}] at point {i}", sc["lce"][j])
                r = results["fkm2_rhs"]
                check.ball(r.lo[i, j], r.hi[i, j], bb[j], f"{label} b[{j}] at point {i}", sc["b"][j])
                for k in range(3):
                    r = results["jac_x"]
                    check.ball(r.lo[i, j, k], r.hi[i, j, k], A[j][k], f"{label} A[{j},{k}] at point {i}",
                               sc["A"][j][k])
                r = results["ddm_acc0"]
                check.ball(r.lo[i, j], r.hi[i, j], acc[j], f"{label} ddm_acc[{j}] at point {i} (ε = 0)", sc["acc"][j])
                r = results["ddm_acc"]
                e = arb(float(eps[i, j])) / mass[j]  # the platform wrench |w_j| <= ε_j: ẍ_j ± ε_j / M_jj
                check.inside(r.lo[i, j], r.hi[i, j], (acc[j] - e).lower(), (acc[j] + e).upper(),
                             f"{label} ddm_acc[{j}] at point {i} (ε = {eps[i, j]})")
                # and no wider than that: ε_j / M_jj on each side, plus the rounding
                over = (r.hi[i, j] - r.lo[i, j]) - 2 * float((arb(float(eps[i, j])) / mass[j]).mid())
                assert abs(over) < 1e-11 * (sc["acc"][j] + 1.0), f"{label} ddm_acc[{j}] at point {i}: width"


def _arb_inputs(robot, seed):
    rng = np.random.default_rng(seed)
    pts = _arb_points(rng, robot, N_ARB)
    box = {k: Interval(v) for k, v in pts.items()}
    box["dq"] = Interval(np.zeros((N_ARB, 3)))
    box["dxi"] = Interval(np.zeros((N_ARB, 15)))
    return pts, box, _eps(robot, 0.75, 0.04, N_ARB)


def _point_box_results(robot, nb, box, eps, fast) -> dict:
    """lce, A, b, ddm_acc with and without the platform bounds on point boxes: numpy and compiled."""
    r = _with_dyn(robot, box["dyn"])
    args = (box["x"], box["q"], box["qd"], box["qdd"], box["tau"], box["xi"])
    numpy_res = {
        "lce": robot.lce(box["x"], box["q"], box["xi"]),
        "jac_x": robot.jac_x(box["x"], box["q"], box["xi"]),
        "fkm2_rhs": robot.fkm2_rhs(box["x"], box["v"], box["q"], box["qd"], box["xi"]),
        "ddm_acc": r.ddm_acc(*args, eps),
        "ddm_acc0": r.ddm_acc(*args, 0.0),
    }
    comp = _compiled(nb, box, fast, eps)
    comp["ddm_acc0"] = _compiled(nb, box, fast, 0 * eps)["ddm_acc"]
    return {"numpy": numpy_res, "numba": comp}


def _arb_check_all(results, pts, eps) -> "_ArbCheck":
    check = _ArbCheck()
    for label, res in results.items():
        _arb_run(check, res, pts, eps, label)
    assert check.checked == len(results) * N_ARB * 3 * (1 + 1 + 3 + 2)
    if check.wide:
        warnings.warn(f"{len(check.wide)} arb balls wider than the interval (midpoint checked): {check.wide[:5]}")
    # tight as well as sound: on point boxes the width is the rounding error, a few ulps of the terms' scale
    for what, rel in check.rel.items():
        assert max(rel) < 2.0**-46, (what, np.percentile(rel, [50, 90, 100]))
    return check


def test_arb_point_boxes(robot, nb):
    """Degenerate boxes: the interval results contain the exact values (arb, 200 bits), both backends."""
    from ampt_cli.interval.jit import rounds_to_nearest

    pts, box, eps = _arb_inputs(robot, 31)
    _arb_check_all(_point_box_results(robot, nb, box, eps, rounds_to_nearest()), pts, eps)


def test_arb_point_boxes_in_every_rounding_mode(rounding, robot, nb):
    """The same in each CPU rounding mode (conftest's ``rounding``): ``fast`` as the probe says, and forced on.

    Off round-to-nearest the probe fails and the primitives take the
    ``nextafter`` path; the fast formula forced on must stay outward anyway
    (interval/jit.py).  The arb comparisons run in round-to-nearest.
    """
    from ampt_cli.interval.jit import rounds_to_nearest
    from fenv import LIBM, MODES

    pts, box, eps = _arb_inputs(robot, 32)
    probe = rounds_to_nearest()
    assert probe == (rounding == "nearest")
    results = {}
    for fast in {probe, True}:
        for label, res in _point_box_results(robot, nb, box, eps, fast).items():
            results[f"{label}(fast={fast})"] = res
    mode = LIBM.fegetround()
    LIBM.fesetround(MODES["nearest"])
    try:
        _arb_check_all(results, pts, eps)
    finally:
        LIBM.fesetround(mode)


# -- property-based variants (hypothesis) --------------------------------------------------
unit = st.floats(0.0, 1.0)
ends = st.one_of(st.sampled_from([0.0, 1.0]), unit)  # a point of a box: an end, or anywhere


@st.composite
def boxes(draw, k, centre, w_lo, w_hi):
    """A box of ``k`` coordinates around ``centre`` (widths log-uniform in [w_lo, w_hi]) and a point of it."""
    c = np.asarray(centre, float)
    w = np.array([math.exp(draw(st.floats(math.log(w_lo), math.log(w_hi)))) for _ in range(k)])
    f = np.array([draw(unit) for _ in range(k)])
    lo, hi = c - f * w, c + (1.0 - f) * w
    u = np.array([draw(ends) for _ in range(k)])
    p = np.clip(lo + (hi - lo) * u, lo, hi)
    return Interval(lo, hi), p


@st.composite
def xi_box(draw):
    r = _robot()
    kind = draw(st.sampled_from(["whole", "sub", "wide", "nominal"]))
    lo, hi = r.params.lo, r.params.hi
    if kind == "whole":
        blo, bhi = lo, hi
    elif kind == "nominal":
        blo = bhi = r.nominal
    else:
        a = np.array([draw(unit) for _ in range(15)])
        b = np.array([draw(unit) for _ in range(15)])
        if kind == "sub":
            blo, bhi = lo + (hi - lo) * np.minimum(a, b), lo + (hi - lo) * np.maximum(a, b)
        else:  # up to nominal ± 1 mm
            half = draw(st.floats(1e-5, 1e-3))
            blo, bhi = r.nominal - 2 * half * a, r.nominal + 2 * half * b
    u = np.array([draw(ends) for _ in range(15)])
    return Interval(blo, bhi), np.clip(blo + (bhi - blo) * u, blo, bhi)


@st.composite
def pose_case(draw):
    """Pose, joint and ξ boxes with a point of each."""
    c = CENTRE + SPAN * np.array([draw(st.floats(-1.0, 1.0)) for _ in range(3)])
    x, xp = draw(boxes(2, c[:2], 1e-6, 5e-3))
    phi, php = draw(boxes(1, c[2:], 1e-6, 0.05))
    x = Interval(np.concatenate([x.lo, phi.lo]), np.concatenate([x.hi, phi.hi]))
    xp = np.concatenate([xp, php])
    xi, xip = draw(xi_box())
    q, qp = draw(boxes(3, rp.ik(c, 0.5 * (xi.lo + xi.hi)), 1e-6, 1e-3))
    return x, xp, q, qp, xi, xip


@pytest.mark.slow  # hypothesis search; the seeded enclosure tests of the same models stay fast (docs/testing.md)
@PROPERTY
@given(pose_case())
def test_property_lce(robot, nb, case):
    from ampt_cli.interval.jit import rounds_to_nearest

    x, xp, q, qp, xi, xip = case
    got = robot.lce(x, q, xi)
    _assert_members(got, rp.lce(xp, qp, xip), "lce (hypothesis)")
    fast = rounds_to_nearest()
    xit = _rows(xi[None])[0]
    comp = _stack([nb.lce(nb.pose_terms(_rows(x[None])[0], xit, fast), nb.joints(_rows(q[None])[0], xit, fast), xit,
                          fast)])[0]
    _assert_members(comp, rp.lce(xp, qp, xip), "compiled lce (hypothesis)")
    if _same_trig_cached():
        assert np.array_equal(comp.lo, got.lo) and np.array_equal(comp.hi, got.hi)


@st.composite
def qd_box(draw):
    kind = draw(st.sampled_from(["pos", "neg", "straddle", "touch", "zero"]))
    lo, hi = [], []
    for _ in range(3):
        a = math.exp(draw(st.floats(math.log(1e-6), math.log(0.3))))
        b = math.exp(draw(st.floats(math.log(1e-6), math.log(0.3))))
        a, b = min(a, b), max(a, b)
        k = kind if kind != "touch" else draw(st.sampled_from(["lo", "hi"]))
        lo.append({"pos": a, "neg": -b, "straddle": -a, "lo": 0.0, "hi": -a, "zero": 0.0}[k])
        hi.append({"pos": b, "neg": -a, "straddle": b, "lo": a, "hi": 0.0, "zero": 0.0}[k])
    box = Interval(np.array(lo), np.array(hi))
    u = np.array([draw(ends) for _ in range(3)])
    return box, np.clip(box.lo + (box.hi - box.lo) * u, box.lo, box.hi)


@st.composite
def ddm_case(draw):
    x, xp, q, qp, xi, xip = draw(pose_case())
    qd, qdp = draw(qd_box())
    qdd, qddp = draw(boxes(3, [draw(st.floats(-5.0, 5.0)) for _ in range(3)], 1e-6, 0.5))
    tau, taup = draw(boxes(3, [draw(st.floats(-20.0, 20.0)) for _ in range(3)], 1e-6, 2.0))
    d = _robot().dyn_box
    rel = draw(st.sampled_from([0.0, 1e-4, 0.05]))
    dyn = Interval(np.minimum(d.lo, _mid(d) * (1 - rel)), np.maximum(d.hi, _mid(d) * (1 + rel)))
    dynp = np.clip(dyn.lo + (dyn.hi - dyn.lo) * np.array([draw(ends) for _ in range(11)]), dyn.lo, dyn.hi)
    force, moment = draw(st.sampled_from([(0.0, 0.0), (0.75, 0.04), (2.0, 0.1)]))
    w = np.array([draw(st.floats(-1.0, 1.0)) for _ in range(3)])
    return dict(x=x, q=q, qd=qd, qdd=qdd, tau=tau, xi=xi, dyn=dyn), \
        dict(x=xp, q=qp, qd=qdp, qdd=qddp, tau=taup, xi=xip, dyn=dynp), (force, moment), w


_TRIG: list = []


def _same_trig_cached() -> bool:
    if not _TRIG:
        _TRIG.append(_libm_trig_is_numpys())
    return _TRIG[0]


@pytest.mark.slow  # hypothesis search; the seeded enclosure tests of the same models stay fast (docs/testing.md)
@PROPERTY
@given(ddm_case())
def test_property_ddm_acc(robot, nb, case):
    from ampt_cli.interval.jit import rounds_to_nearest

    b, p, (force, moment), w = case
    eps = np.array(robot.platform_bounds(force, moment))
    got = _with_dyn(robot, b["dyn"]).ddm_acc(b["x"], b["q"], b["qd"], b["qdd"], b["tau"], b["xi"], eps)
    dyn = p["dyn"]
    ref = rp.ddm_acc_point(p["x"], p["q"], p["qd"], p["qdd"], p["tau"], dyn, p["xi"])
    ref = ref + w * eps / np.array([dyn[0], dyn[0], dyn[1]])
    _assert_members(got, ref, "ddm_acc (hypothesis)")
    rows = {k: _rows(v[None])[0] for k, v in b.items()}
    e = tuple((-float(a), float(a)) for a in eps)
    fast = rounds_to_nearest()
    qt = nb.joints(rows["q"], rows["xi"], fast)
    xt = nb.pose_terms(rows["x"], rows["xi"], fast)
    comp = _stack([nb.ddm_acc(xt, qt, rows["qd"], rows["qdd"], rows["tau"], rows["xi"], rows["dyn"], e, fast)])[0]
    _assert_members(comp, ref, "compiled ddm_acc (hypothesis)")
    if _same_trig_cached():
        assert np.array_equal(comp.lo, got.lo) and np.array_equal(comp.hi, got.hi)


# -- the checks can fail: broken copies of the equations ------------------------------------------
MUTANTS = {
    # name: (text in robots/rpr3/equations.py, its broken replacement, the check that must catch it)
    "A: sign of the third column": ("t = sub(mul(py, rbx, f), mul(px, rby, f), f)",
                                    "t = sub(mul(px, rby, f), mul(py, rbx, f), f)", "kinematics"),
    "joint terms: ρ1 without δ1": ("r0 = add(q[0], xi[12], f)", "r0 = q[0]", "kinematics"),
    "R(φ): sin sign": ("return sub(mul(c, bx, f), mul(s, by, f), f), add(mul(s, bx, f), mul(c, by, f), f)",
                       "return add(mul(c, bx, f), mul(s, by, f), f), sub(mul(s, bx, f), mul(c, by, f), f)",
                       "kinematics"),
    "b: φ̇² term dropped": ("t = sub(t, mul(sqr(v[2], f), wrb, f), f)", "t = t", "kinematics"),
    "sensitivity: ∂f/∂b_y sign": ("gby = scale(sub(mul(wy, c, f), mul(wx, s, f), f), 2.0, f)",
                                 "gby = scale(sub(mul(wx, s, f), mul(wy, c, f), f), 2.0, f)", "kinematics"),
    "ddm: I_zz replaced by m": ("return dyn[0], dyn[0], dyn[1]", "return dyn[0], dyn[0], dyn[0]", "ddm"),
    "ddm: friction sign flipped": ("w = sub(w, mul(joint_friction(dyn)[i], sign(qd[i]), f), f)",
                                   "w = add(w, mul(joint_friction(dyn)[i], sign(qd[i]), f), f)", "ddm"),
    "ddm: platform bound dropped": ("t = add(neg(t), e, f)", "t = neg(t)", "ddm"),
    "hc4: x update with + (Rb)_x": ("X = intersect(X, add(sub(wx, rbx, f), xi[2 * i], f))",
                                    "X = intersect(X, add(add(wx, rbx, f), xi[2 * i], f))", "hc4"),
    "hc4: positive root only": ("wx = sqr_rev(uu, wx, f)", "wx = intersect(wx, sqrt(uu, f))", "hc4"),
}


def _mutant_robot(robot, old: str, new: str):
    src = Path(eqs.__file__).read_text(encoding="utf-8")
    assert src.count(old) == 1, f"mutation anchor not found once: {old!r}"
    mod = types.ModuleType("ampt_cli.robots.rpr3mutant_equations")
    mod.__file__ = "<mutant>"
    exec(compile(src.replace(old, new), "<rpr3 mutant>", "exec"), mod.__dict__)
    from ampt_cli.robots.equations import _BOUND, bind

    _BOUND.pop((mod.__name__, "numpy"), None)
    r = copy.copy(robot)
    r.eq = bind(mod, "numpy")
    _BOUND.pop((mod.__name__, "numpy"), None)
    return r


@pytest.mark.parametrize("name", list(MUTANTS))
def test_a_broken_formula_is_caught(robot, name):
    old, new, which = MUTANTS[name]
    mutant = _mutant_robot(robot, old, new)
    rng = np.random.default_rng(41)
    with pytest.raises(AssertionError):
        if which == "kinematics":
            check_kinematics(mutant, rng, _setup(rng, robot, 100))
        elif which == "ddm":
            check_ddm_acc(mutant, rng, _setup(rng, robot, 100))
        else:
            x, q, xi, ps, _, _ = _consistent(rng, robot, 100)
            check_hc4_keeps(mutant, _inflate(x, 4.0), q, xi, ps, "mutant hc4")
    # and the same checks pass on the unbroken model with the same draws
    rng = np.random.default_rng(41)
    if which == "kinematics":
        check_kinematics(robot, rng, _setup(rng, robot, 100))
    elif which == "ddm":
        check_ddm_acc(robot, rng, _setup(rng, robot, 100))
    else:
        x, q, xi, ps, _, _ = _consistent(rng, robot, 100)
        check_hc4_keeps(robot, _inflate(x, 4.0), q, xi, ps, "hc4")
