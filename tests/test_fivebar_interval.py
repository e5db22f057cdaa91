"""Soundness of the interval five-bar (``robots/fivebar.py``) against the point model.

The reference for every check is ``robots/fivebar/point.py``, written
independently in plain float64: for random boxes in the DexTAR workspace
(poses around (±0.08, 0.04..0.15) m, boxes 0.1-5 mm wide, joints from the
point inverse kinematics with the working modes (1, -1), ξ boxes inside
Table I), the interval result of each model must contain the point value at
random points of the boxes (corners included).  A point value may be NaN or
infinite (division by a vanishing B_ii): such points are skipped, the others
must be members.

Seeded numpy generators, not hypothesis: every test builds a few hundred
boxes at once and evaluates the interval model once on the whole batch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ampt_cli.config import load_config
from ampt_cli.interval import Interval, width
from ampt_cli.robots import make_robot
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.robots.fivebar.model import FiveBar
from ampt_cli.robots.fivebar.spec import symmetric_singular_point


REPO_ROOT = Path(__file__).resolve().parents[1]
WORKING = fp.DEXTAR_WORKING_MODES  # (1, -1)
N_BOX = 300  # boxes per test
N_PT = 24  # points per box (two of them corners)


@pytest.fixture(scope="module")
def robot() -> FiveBar:
    cfg = load_config(REPO_ROOT / "configs" / "dextar.toml")
    return make_robot(cfg.robot)


# -- random boxes and points --------------------------------------------------
def _box(lo, hi) -> Interval:
    return Interval(np.asarray(lo, float), np.asarray(hi, float))


def _points(rng, box: Interval, m: int = N_PT) -> np.ndarray:
    """``m`` points of each box, ``(m,) + box.shape``: the two extreme corners, then uniform."""
    u = rng.uniform(size=(m,) + box.shape)
    u[0] = 0.0
    if m > 1:
        u[1] = 1.0
    return np.clip(box.lo + (box.hi - box.lo) * u, box.lo, box.hi)  # rounding may step out


def _sub_box(rng, lo, hi, n, p_whole=0.3) -> Interval:
    """``n`` random sub-boxes of [lo, hi] (a share ``p_whole`` of them the whole box)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    a = lo + (hi - lo) * rng.uniform(size=(n,) + lo.shape)
    b = lo + (hi - lo) * rng.uniform(size=(n,) + lo.shape)
    whole = rng.uniform(size=(n, 1)) < p_whole
    return _box(np.where(whole, lo, np.minimum(a, b)), np.where(whole, hi, np.maximum(a, b)))


def _pose_centres(rng, robot, n) -> np.ndarray:
    """Reachable poses in the DexTAR workspace (nominal geometry, working modes (1, -1))."""
    out = []
    while len(out) < n:
        c = np.stack([rng.uniform(-0.08, 0.08, 4 * n), rng.uniform(0.04, 0.15, 4 * n)], axis=-1)
        q = fp.ik(c, robot.nominal, WORKING)
        out.extend(c[np.all(np.isfinite(q), axis=-1)])
    return np.array(out[:n])


def _around(rng, centre, w_min, w_max) -> Interval:
    """Boxes of widths in [w_min, w_max] per component, containing ``centre`` off-centre."""
    w = rng.uniform(w_min, w_max, size=np.shape(centre))
    f = rng.uniform(size=np.shape(centre))  # share of the width below the centre
    return _box(centre - f * w, centre + (1.0 - f) * w)


def _setup(rng, robot, n=N_BOX):
    """A batch of boxes (one row per box) for every input of the models."""
    c = _pose_centres(rng, robot, n)
    x = _around(rng, c, 1e-4, 5e-3)
    xi = _sub_box(rng, robot.params.lo, robot.params.hi, n)
    xi_mid = 0.5 * (xi.lo + xi.hi)
    qc = fp.ik(c, xi_mid, WORKING)
    q = _around(rng, np.where(np.isfinite(qc), qc, 0.0), 2e-5, 2e-2)
    v = _around(rng, rng.uniform(-0.5, 0.5, (n, 2)), 0.0, 0.1)
    qd_c = rng.uniform(-3.0, 3.0, (n, 2))
    qd_c[: n // 4] = rng.uniform(-0.05, 0.05, (n // 4, 2))  # boxes around 0: sign(q̇) = [-1, 1]
    qd = _around(rng, qd_c, 0.0, 0.2)
    qdd = _around(rng, rng.uniform(-100.0, 100.0, (n, 2)), 0.0, 92.4)
    tau = _around(rng, rng.uniform(-8.0, 8.0, (n, 2)), 0.0, 3.2)
    return dict(x=x, xi=xi, q=q, v=v, qd=qd, qdd=qdd, tau=tau)


def _dyn_points(rng, robot, shape) -> np.ndarray:
    """Dynamic parameters (zz1, zz2, mp, fs1, fs2, off1, off2) inside the robot's boxes."""
    lo = np.concatenate([robot.zz_box.lo, [robot.mp_box.lo], robot.fs_box.lo, robot.off_box.lo])
    hi = np.concatenate([robot.zz_box.hi, [robot.mp_box.hi], robot.fs_box.hi, robot.off_box.hi])
    return lo + (hi - lo) * rng.uniform(size=tuple(shape) + (7,))


def _assert_members(iv: Interval, pts: np.ndarray, what: str, tol: float = 0.0) -> int:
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
@pytest.mark.parametrize("seed", [1, 2])
def test_kinematic_enclosures_contain_point_values(robot, seed):
    rng = np.random.default_rng(seed)
    b = _setup(rng, robot)
    xs, qs, xis = _points(rng, b["x"]), _points(rng, b["q"]), _points(rng, b["xi"])
    vs, qds = _points(rng, b["v"]), _points(rng, b["qd"])
    n = 0
    n += _assert_members(robot.lce(b["x"], b["q"], b["xi"]), fp.lce(xs, qs, xis), "lce (eq. 36)")
    n += _assert_members(robot.jac_x(b["x"], b["q"], b["xi"]), fp.jac_A(xs, qs, xis), "jac_x (A)")
    n += _assert_members(robot.jac_q(b["x"], b["q"], b["xi"]), fp.jac_B(xs, qs, xis), "jac_q (B)")
    n += _assert_members(
        robot.fkm2_rhs(b["x"], b["v"], b["q"], b["qd"], b["xi"]), fp.rhs_b(xs, vs, qs, qds, xis), "fkm2_rhs (b)"
    )
    assert n > 0.9 * N_PT * N_BOX * (2 + 4 + 4 + 2)


def _lce_fd(x, q, xi, h=1e-7) -> np.ndarray:
    """∂f/∂ξ by central differences of the point LCE, ``(..., 2, 7)``."""
    cols = []
    for j in range(7):
        e = np.zeros(7)
        e[j] = h
        cols.append((fp.lce(x, q, xi + e) - fp.lce(x, q, xi - e)) / (2 * h))
    return np.stack(cols, axis=-1)


def test_jac_params_matches_finite_differences_at_points(robot):
    rng = np.random.default_rng(3)
    b = _setup(rng, robot, 200)
    x, q, xi = _points(rng, b["x"], 1)[0], _points(rng, b["q"], 1)[0], _points(rng, b["xi"], 1)[0]
    jp = robot.jac_params(Interval(x), Interval(q), Interval(xi))
    fd = _lce_fd(x, q, xi)
    # a point box gives a tight enclosure of the exact derivative; central
    # differences of a quadratic-trigonometric f are exact to ~1e-10
    assert np.all(width(jp) < 1e-12)
    _assert_members(jp, fd[None], "jac_params vs finite differences", tol=1e-8)
    # the zero pattern: leg i depends on l_i1, l_i2, d, δi only
    structural_zero = np.array([[0, 1, 0, 1, 0, 0, 1], [1, 0, 1, 0, 0, 1, 0]], bool)
    assert np.all(jp.lo[:, structural_zero] == 0) and np.all(jp.hi[:, structural_zero] == 0)
    assert np.all(np.abs(fd[:, structural_zero]) < 1e-12)


def test_jac_params_encloses_finite_differences_over_boxes(robot):
    rng = np.random.default_rng(4)
    b = _setup(rng, robot)
    xs, qs, xis = _points(rng, b["x"], 8), _points(rng, b["q"], 8), _points(rng, b["xi"], 8)
    jp = robot.jac_params(b["x"], b["q"], b["xi"])
    _assert_members(jp, _lce_fd(xs, qs, xis), "jac_params over boxes", tol=1e-8)


# -- dynamic models -------------------------------------------------------------
def _point_ddm_vel(x, v, q, qd, tau, dyn, xi, force):
    """Point solution of (mp I + Jinvᵀ ZZ Jinv) ẍ = Jinvᵀ (τ − ZZ B⁻¹ b − Fs sign q̇ − Off) + f."""
    zz, mp, fs, off = dyn[..., 0:2], dyn[..., 2], dyn[..., 3:5], dyn[..., 5:7]
    ji = fp.jinv(x, q, xi)
    bd = fp.b_diag(x, q, xi)
    b = fp.rhs_b(x, v, q, qd, xi)
    w = tau - zz * b / bd - fs * np.sign(qd) - off
    rhs = np.einsum("...ki,...k->...i", ji, w) + force
    mass = np.einsum("...ki,...k,...kj->...ij", ji, zz, ji) + mp[..., None, None] * np.eye(2)
    ok = np.all(np.isfinite(mass), axis=(-2, -1)) & np.all(np.isfinite(rhs), axis=-1)
    safe_m = np.where(ok[..., None, None], mass, np.eye(2))
    safe_r = np.where(ok[..., None], rhs, 0.0)
    sol = np.linalg.solve(safe_m, safe_r[..., None])[..., 0]
    return np.where(ok[..., None], sol, np.nan)


@pytest.mark.parametrize("force", [0.0, 0.5])
def test_ddm_acc_contains_eq39_at_points(robot, force):
    """Eq. (39) with Fs·sign(q̇) (np.sign) and a platform force f in [-εw, εw] (0 when εw = 0)."""
    rng = np.random.default_rng(5)
    b = _setup(rng, robot)
    got = robot.ddm_acc(b["x"], b["q"], b["qd"], b["qdd"], b["tau"], b["xi"], force)
    pts = {k: _points(rng, b[k]) for k in ("x", "q", "qd", "qdd", "tau", "xi")}
    dyn = _dyn_points(rng, robot, (N_PT, N_BOX))
    f = rng.uniform(-force, force, (N_PT, N_BOX, 2))
    ref = fp.ddm_acc_point(pts["x"], pts["q"], pts["qd"], pts["qdd"], pts["tau"], dyn, pts["xi"]) + f / dyn[..., 2:3]
    n = _assert_members(got, ref, f"ddm_acc (eq. 39), platform force {force}")
    assert n > 0.9 * ref.size
    bounded = np.all(np.isfinite(got.lo) & np.isfinite(got.hi), axis=-1)
    assert bounded.mean() > 0.9  # the check is not vacuous


def test_ddm_acc_sign_of_zero_velocity(robot):
    """A q̇ box touching or containing 0 covers both friction directions (and sign(0) = 0)."""
    rng = np.random.default_rng(6)
    b = _setup(rng, robot, 100)
    for qd in (Interval(np.zeros((100, 2))), Interval(-1e-3 * np.ones((100, 2)), np.zeros((100, 2)))):
        got = robot.ddm_acc(b["x"], b["q"], qd, b["qdd"], b["tau"], b["xi"], 0.0)
        pts = {k: _points(rng, b[k], 6) for k in ("x", "q", "qdd", "tau", "xi")}
        qds = _points(rng, qd, 6)
        dyn = _dyn_points(rng, robot, (6, 100))
        ref = fp.ddm_acc_point(pts["x"], pts["q"], qds, pts["qdd"], pts["tau"], dyn, pts["xi"])
        _assert_members(got, ref, "ddm_acc with q̇ at 0")


@pytest.mark.parametrize("force", [0.0, 0.5])
def test_ddm_vel_contains_point_solution(robot, force):
    """Appendix A: the point linear system solved with numpy lies in the interval solution."""
    rng = np.random.default_rng(7)
    b = _setup(rng, robot)
    # DDM-vel is only defined where q̇ is consistent with ẋ through FKM1;
    # the interval model takes any boxes, so random ones test it harder
    got = robot.ddm_vel(b["x"], b["v"], b["q"], b["qd"], b["tau"], b["xi"], force)
    pts = {k: _points(rng, b[k]) for k in ("x", "v", "q", "qd", "tau", "xi")}
    dyn = _dyn_points(rng, robot, (N_PT, N_BOX))
    f = rng.uniform(-force, force, (N_PT, N_BOX, 2))
    ref = _point_ddm_vel(pts["x"], pts["v"], pts["q"], pts["qd"], pts["tau"], dyn, pts["xi"], f)
    # ddm_vel encloses the solutions inside its starting box ±1e4 m/s² (documented)
    ref = np.where(np.all(np.abs(ref) < 1e4, axis=-1, keepdims=True), ref, np.nan)
    n = _assert_members(got, ref, f"ddm_vel (Appendix A), platform force {force}")
    assert n > 0.8 * ref.size
    assert np.mean(np.all(width(got) < 1e3, axis=-1)) > 0.5  # mostly informative


# -- contractor and predicates ------------------------------------------------------
def _consistent(rng, robot, n, m=N_PT, w_max=5e-3):
    """Pose and ξ boxes with consistent points (p, ik(p, ξ), ξ) and the hull of their joints."""
    c = _pose_centres(rng, robot, n)
    x = _around(rng, c, 1e-4, w_max)
    xi = _sub_box(rng, robot.params.lo, robot.params.hi, n)
    ps, xis = _points(rng, x, m), _points(rng, xi, m)
    qs = fp.ik(ps, xis, WORKING)
    ok = np.all(np.isfinite(qs), axis=-1)  # (m, n)
    q_lo = np.where(ok[..., None], qs, np.inf).min(axis=0)
    q_hi = np.where(ok[..., None], qs, -np.inf).max(axis=0)
    keep = np.any(ok, axis=0)
    pad = rng.uniform(0.0, 1e-3, q_lo.shape)  # plus some slack (an encoder count, more)
    q = _box(np.where(keep[:, None], q_lo - pad, 0.0), np.where(keep[:, None], q_hi + pad, 0.0))
    return x, q, xi, ps, qs, xis, ok & keep[None, :]


def _inflate(box: Interval, factor: float) -> Interval:
    m, r = 0.5 * (box.lo + box.hi), 0.5 * (box.hi - box.lo)
    return _box(np.minimum(box.lo, m - factor * r), np.maximum(box.hi, m + factor * r))


@pytest.mark.parametrize("seed", [8, 9])
def test_hc4_lce_keeps_every_consistent_point(robot, seed):
    rng = np.random.default_rng(seed)
    x, q, xi, ps, qs, xis, ok = _consistent(rng, robot, N_BOX)
    assert np.all(np.abs(fp.lce(ps, qs, xis))[ok] < 1e-12)  # f = 0 at the reference points
    for factor in (1.0, 4.0):  # the box itself, and a wider one that hc4 must cut
        xb = _inflate(x, factor)
        out = robot.hc4_lce(xb, q, xi)
        p = np.where(ok[..., None], ps, np.nan)
        _assert_members(out, p, f"hc4_lce, pose box x{factor}")
        # never enlarges
        live = ~np.isnan(out.lo)
        assert np.all((out.lo >= xb.lo)[live]) and np.all((out.hi <= xb.hi)[live])
        # a pass applied to its own output still keeps them
        _assert_members(robot.hc4_lce(out, q, xi), p, "hc4_lce applied twice")
    shrunk = width(robot.hc4_lce(_inflate(x, 4.0), q, xi)) < width(_inflate(x, 4.0)) * 0.99
    assert shrunk.any(axis=-1).mean() > 0.3  # the contractor does contract


def test_hc4_lce_keeps_the_extreme_consistent_poses(robot):
    """Poses from the forward kinematics at the corners of the joint and ξ boxes.

    These lie on the boundary of the consistent set, where the backward
    projections of HC4 are tight; a pose box twice the width of their hull
    makes the projections active.
    """
    rng = np.random.default_rng(12)
    n, m = N_BOX, 32
    c = _pose_centres(rng, robot, n)
    xi = _sub_box(rng, robot.params.lo, robot.params.hi, n)
    qc = fp.ik(c, robot.nominal, WORKING)
    q = _around(rng, qc, 1e-4, 1e-2)
    mode = np.sign(fp.det_A(c, qc, robot.nominal))
    corners = rng.integers(0, 2, size=(m, n, 2)).astype(float)
    corners[m // 2 :] = rng.uniform(size=(m - m // 2, n, 2))
    qs = q.lo + (q.hi - q.lo) * corners
    xi_corner = rng.integers(0, 2, size=(m, n, 7)).astype(float)
    xis = np.clip(xi.lo + (xi.hi - xi.lo) * xi_corner, xi.lo, xi.hi)
    qs = np.clip(qs, q.lo, q.hi)
    ps = fp.fk(qs, xis, mode)
    ok = np.all(np.isfinite(ps), axis=-1) & (np.sign(fp.det_A(ps, qs, xis)) == mode)
    assert np.all(np.abs(fp.lce(ps, qs, xis))[ok] < 1e-12)
    lo = np.where(ok[..., None], ps, np.inf).min(axis=0)
    hi = np.where(ok[..., None], ps, -np.inf).max(axis=0)
    keep = np.all(np.isfinite(lo) & np.isfinite(hi), axis=-1)
    x = _inflate(_box(np.where(keep[:, None], lo, 0.0), np.where(keep[:, None], hi, 0.0)), 2.0)
    out = robot.hc4_lce(x, q, xi)
    _assert_members(out, np.where((ok & keep)[..., None], ps, np.nan), "hc4_lce at the extreme poses")
    assert np.mean(np.any(width(out) < 0.99 * width(x), axis=-1)[keep]) > 0.3


def test_hc4_lce_empties_inconsistent_boxes(robot):
    """A pose box far from every point consistent with the joints is emptied."""
    c = np.array([0.0, 0.11])
    q = fp.ik(c, robot.nominal, WORKING)
    out = robot.hc4_lce(_box(c + [0.02, 0.02], c + [0.021, 0.021]), Interval(q - 1e-4, q + 1e-4), robot.params)
    assert np.all(np.isnan(out.lo)) and np.all(np.isnan(out.hi))


def test_assembly_mode_and_near_type1_agree_with_points(robot):
    rng = np.random.default_rng(10)
    x, q, xi, ps, qs, xis, ok = _consistent(rng, robot, N_BOX, w_max=3e-3)
    mode = robot.assembly_mode(x, q, xi)
    det = fp.det_A(_points(rng, x), _points(rng, q), _points(rng, xi))
    assert set(np.unique(mode)) <= {-1, 0, 1}
    assert np.all(det[:, mode == 1] > 0) and np.all(det[:, mode == -1] < 0)
    assert np.mean(mode != 0) > 0.5
    # Type 1: where near_type1 is False, B_ii keeps one sign over the box
    t1 = robot.near_type1(x, q, xi)
    bd = fp.b_diag(_points(rng, x), _points(rng, q), _points(rng, xi))
    same_sign = np.all(bd > 0, axis=0) | np.all(bd < 0, axis=0)  # (n, 2)
    assert np.all(same_sign[~t1])
    assert np.all(np.sign(bd[:, ~t1]) == np.array(WORKING))  # the working modes of the ik
    assert np.mean(~t1) > 0.8


def test_in_workspace_never_rejects_a_reachable_pose(robot):
    rng = np.random.default_rng(11)
    n = 400
    c = np.stack([rng.uniform(-0.3, 0.3, n), rng.uniform(-0.1, 0.3, n)], axis=-1)
    x = _around(rng, c, 1e-4, 2e-2)
    xi = _sub_box(rng, robot.params.lo, robot.params.hi, n)
    inside = robot.in_workspace(x, xi)
    qs = fp.ik(_points(rng, x), _points(rng, xi), WORKING)
    reachable = np.all(np.isfinite(qs), axis=-1)  # (m, n)
    assert np.all(inside[np.any(reachable, axis=0)])
    assert (~inside).sum() > 50  # far boxes are rejected
    # and the DexTAR workspace boxes of the other tests are all inside
    cw = _pose_centres(rng, robot, 100)
    assert np.all(robot.in_workspace(_around(rng, cw, 1e-4, 5e-3), robot.params))
    assert not robot.in_workspace(_box([0.0, 0.25], [0.001, 0.251]), robot.params)


# -- the Type 2 locus through (0, 0.0844) m ---------------------------------------
def _det_on_vertical(robot, x0, y):
    p = np.stack(np.broadcast_arrays(np.float64(x0), np.asarray(y, float)), axis=-1)
    return fp.det_A(p, fp.ik(p, robot.nominal, WORKING), robot.nominal)


def _locus_y(robot, x0, lo=0.06, hi=0.10) -> float:
    """y where det A(x0, y) = 0 (nominal geometry), by bisection."""
    g_lo, g_hi = _det_on_vertical(robot, x0, lo), _det_on_vertical(robot, x0, hi)
    assert g_lo * g_hi < 0, "det A keeps its sign: no Type 2 point in the bracket"
    for _ in range(80):
        m = 0.5 * (lo + hi)
        g = _det_on_vertical(robot, x0, m)
        if g * g_lo > 0:
            lo, g_lo = m, g
        else:
            hi = m
    return 0.5 * (lo + hi)


def _joint_box(robot, x: Interval, xi_point) -> Interval:
    """Hull of the joints of a pose box's corners and centre, plus one encoder count."""
    corners = np.array([[a, b] for a in (x.lo[0], x.hi[0]) for b in (x.lo[1], x.hi[1])])
    pts = np.vstack([corners, 0.5 * (x.lo + x.hi)])
    qs = fp.ik(pts, xi_point, WORKING)
    count = 2 * np.pi / 34000
    return _box(qs.min(axis=0) - count, qs.max(axis=0) + count)


def test_type2_locus_point(robot):
    ys = _locus_y(robot, 0.0)
    assert abs(ys - 0.0844) < 2e-4
    n = robot.nominal
    assert ys == pytest.approx(symmetric_singular_point(n[0], n[2], n[4])[1], abs=1e-9)
    assert abs(fp.sin_distal(np.array([0.0, ys]), fp.ik(np.array([0.0, ys]), n, WORKING), n)) < 1e-9


@pytest.mark.parametrize("x0", [0.0, -0.03, 0.03])
@pytest.mark.parametrize("geometry", ["nominal", "table1"])
def test_assembly_mode_flips_across_the_type2_locus(robot, x0, geometry):
    ys = _locus_y(robot, x0)
    xi = Interval(robot.nominal) if geometry == "nominal" else robot.params
    w = 2e-4  # 0.2 mm boxes
    side_modes = {}
    for dy in (-5e-3, -2e-3, -1e-3, 1e-3, 2e-3, 5e-3):
        c = np.array([x0, ys + dy])
        x = _box(c - w / 2, c + w / 2)
        q = _joint_box(robot, x, robot.nominal)
        m = int(robot.assembly_mode(x, q, xi))
        # the side, from the point model at the box's centre
        point_sign = int(np.sign(fp.sin_distal(c, fp.ik(c, robot.nominal, WORKING), robot.nominal)))
        assert m == point_sign, f"box at dy = {dy * 1000:+.0f} mm: mode {m}, point det A sign {point_sign}"
        side_modes.setdefault(np.sign(dy), set()).add(m)
    assert side_modes[-1.0] == {-1} and side_modes[1.0] == {1}  # under the arch -1, above +1
    # a box straddling the locus is undecided
    for wc in (1e-3, 4e-3):
        c = np.array([x0, ys])
        x = _box(c - wc / 2, c + wc / 2)
        assert int(robot.assembly_mode(x, _joint_box(robot, x, robot.nominal), xi)) == 0


def test_homing_pose_mode(robot):
    c = np.array(fp.DEXTAR_HOMING_POSE)
    x = _box(c - 5e-4, c + 5e-4)
    assert int(robot.assembly_mode(x, _joint_box(robot, x, robot.nominal), robot.params)) == fp.DEXTAR_HOMING_MODE


# -- IDM (eq. 38) against DDM-acc (eq. 39) along a smooth trajectory ------------------
def _trajectory(t):
    """A Lissajous path above the arch: pose, velocity, acceleration (analytic)."""
    w = 2 * np.pi
    cx, cy, ax, ay = 0.0, 0.12, 0.05, 0.015
    x = np.stack([cx + ax * np.cos(w * t), cy + ay * np.sin(2 * w * t)], axis=-1)
    v = np.stack([-ax * w * np.sin(w * t), 2 * w * ay * np.cos(2 * w * t)], axis=-1)
    a = np.stack([-ax * w * w * np.cos(w * t), -4 * w * w * ay * np.sin(2 * w * t)], axis=-1)
    return x, v, a


def test_idm_and_ddm_acc_agree_on_a_trajectory(robot):
    t = np.linspace(0.0, 1.0, 401)[:-1] + 1.234e-4  # no sample exactly at q̇ = 0
    x, v, a = _trajectory(t)
    xi = robot.nominal
    q = fp.ik(x, xi, WORKING)
    qd = fp.joint_velocity(x, v, q, xi)
    qdd = fp.joint_acceleration(x, v, a, q, qd, xi)
    # the path stays away from Type 1 (and from Type 2, where eq. 38 is undefined)
    assert np.all(np.isfinite(q))
    assert np.min(np.abs(fp.b_diag(x, q, xi))) > 0.005
    assert np.min(np.abs(fp.sin_distal(x, q, xi))) > 0.3
    assert np.any(qd[:, 0] > 0) and np.any(qd[:, 0] < 0)  # friction changes direction
    tau = fp.idm(x, a, q, qd, qdd, robot.dyn_point, xi)
    assert np.max(np.abs(tau)) > 0.5  # a real motion, not at rest
    # point-width boxes; the torque widened by 1e-12 N·m for the float rounding of the IDM
    box = lambda p: Interval(p)  # noqa: E731
    got = robot.ddm_acc(box(x), box(q), box(qd), box(qdd), Interval(tau - 1e-12, tau + 1e-12), box(xi), 0.0)
    _assert_members(got, a[None], "ddm_acc(τ = idm(ẍ)) vs ẍ")
    assert np.max(width(got)) < 1e-6
    assert not np.any(robot.near_type1(box(x), box(q), box(xi)))
    # and the point DDM inverts the point IDM
    back = fp.ddm_acc_point(x, q, qd, qdd, tau, robot.dyn_point, xi)
    np.testing.assert_allclose(back, a, rtol=0, atol=1e-9)
    # DDM-vel (q̈ through FKM2) gives the same ẍ on a motion that satisfies FKM2
    got_v = robot.ddm_vel(box(x), box(v), box(q), box(qd), Interval(tau - 1e-12, tau + 1e-12), box(xi), 0.0)
    _assert_members(got_v, a[None], "ddm_vel(τ = idm(ẍ)) vs ẍ")
    assert np.max(width(got_v)) < 1e-6
    # an unmodelled platform force f, |f_j| <= εw, moves ẍ by f / mp: the extreme ones are members
    eps_w = 0.5
    tau_box = Interval(tau - 1e-12, tau + 1e-12)
    got_f = robot.ddm_acc(box(x), box(q), box(qd), box(qdd), tau_box, box(xi), eps_w)
    got_fv = robot.ddm_vel(box(x), box(v), box(q), box(qd), tau_box, box(xi), eps_w)
    mass = fp.mass_matrix(x, xi, robot.dyn_point, WORKING, q=q)
    for f in ([eps_w, eps_w], [-eps_w, eps_w], [eps_w, -eps_w], [-eps_w, -eps_w]):
        f = np.array(f)
        _assert_members(got_f, (a + f / robot.dyn_point[2])[None], f"ddm_acc with platform force {f}")
        _assert_members(got_fv, (a + np.linalg.solve(mass, f))[None], f"ddm_vel with platform force {f}")


# -- Type 1 proximity ------------------------------------------------------------
def _stretched(robot, leg: int, angle: float, folded: bool = False):
    """A pose with leg ``leg`` fully stretched (or folded) and its proximal angle."""
    n = robot.nominal
    s = (1.0, -1.0)[leg]
    a = np.array([-s * n[4] / 2, 0.0])  # A_i
    reach = n[leg] - n[2 + leg] if folded else n[leg] + n[2 + leg]
    p = a + reach * np.array([np.cos(angle), np.sin(angle)])
    return p, angle if not folded else angle + np.pi


@pytest.mark.parametrize("leg, angle", [(0, np.radians(60)), (1, np.radians(120)), (0, np.radians(30))])
def test_near_type1_on_a_stretched_leg(robot, leg, angle):
    p, theta = _stretched(robot, leg, angle)
    x = _box(p - 5e-4, p + 5e-4)
    # the other leg in its working mode where it reaches, the stretched one at θ = φ
    q = fp.ik(p, robot.nominal, WORKING)
    q[leg] = theta
    q = np.where(np.isfinite(q), q, 1.0)
    qb = _box(q - 1e-3, q + 1e-3)
    assert bool(robot.near_type1(x, qb, robot.params))
    assert abs(fp.b_diag(p, q, robot.nominal)[leg]) < 1e-12  # B_ii = 0 there


def test_near_type1_on_a_folded_leg(robot):
    n = robot.nominal
    a1 = np.array([-n[4] / 2, 0.0])  # l11 = l12: folded leg 1 puts P on A1
    x = _box(a1 - 5e-4, a1 + 5e-4)
    assert bool(robot.near_type1(x, _box([1.0, 2.0], [1.01, 2.01]), robot.params))


def test_near_type1_false_away(robot):
    for c in (np.array(fp.DEXTAR_HOMING_POSE), np.array(fp.DEXTAR_LOCUS_POINT), np.array([0.0, 0.12])):
        x = _box(c - 1e-3, c + 1e-3)
        assert not bool(robot.near_type1(x, _joint_box(robot, x, robot.nominal), robot.params))
