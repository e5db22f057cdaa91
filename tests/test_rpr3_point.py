"""Point models of the planar 3-RPR (ampt_cli/robots/rpr3/point.py)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from ampt_cli.robots.rpr3 import point as rp

ROOT = Path(__file__).resolve().parents[1]
NOMINAL = rp.zwc_nominal_xi()
HALF = np.array([1e-5] * 12 + [2e-5] * 3)  # the intervals of configs/3rpr.toml (a calibrated set-up: ±10 µm, ±20 µm)
DYN = np.array([0.6, 1.66e-3, 0.205, 0.198, 0.202, 2.05, 1.95, 2.10, 0.21, 0.18, 0.19])


def _geometries(rng, n, spread=None):
    """Random geometries: inside the configuration's intervals, or nominal ± ``spread`` m (generic robots)."""
    if spread is None:
        return NOMINAL + HALF * rng.uniform(-1.0, 1.0, size=(n, 15))
    out = NOMINAL + rng.uniform(-spread, spread, size=(n, 15))
    out[:, 12:] = rng.uniform(-0.01, 0.01, size=(n, 3))
    return out


def _poses(rng, n, xi, min_det=0.02):
    """Random poses of the lab workspace (legs 0.05-0.3 m) with |normalised det A| >= ``min_det``."""
    out = []
    while len(out) < n:
        x = np.array([rng.uniform(-0.08, 0.2), rng.uniform(-0.1, 0.15), rng.uniform(-np.pi, np.pi)])
        rho = rp.ik(x, xi) + xi[12:15]
        if np.all((rho > 0.05) & (rho < 0.3)) and abs(rp.det_A_normalised(x, None, xi)) >= min_det:
            out.append(x)
    return np.array(out)


def _motion(t, x0, amp, freq, phase):
    """A smooth pose path x(t) = x0 + amp sin(freq t + phase) and its two derivatives."""
    arg = freq * np.asarray(t)[..., None] + phase
    return x0 + amp * np.sin(arg), amp * freq * np.cos(arg), -amp * freq * freq * np.sin(arg)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_geometry_of_the_literature_robot_and_the_shipped_configuration():
    a = NOMINAL[0:6].reshape(3, 2)
    b = NOMINAL[6:12].reshape(3, 2)
    np.testing.assert_allclose(a, np.array(rp.ZWC_BASE) * 0.01, atol=1e-15)
    sides = [np.hypot(*(b[1] - b[0])), np.hypot(*(b[2] - b[1])), np.hypot(*(b[0] - b[2]))]
    np.testing.assert_allclose(sides, np.array(rp.ZWC_SIDES) * 0.01, rtol=1e-13)
    np.testing.assert_allclose(b.mean(axis=0), 0.0, atol=1e-16)  # P at the centroid
    assert _cross(b[1] - b[0], b[2] - b[0]) > 0 and _cross(a[1] - a[0], a[2] - a[0]) > 0  # both counter-clockwise
    with open(ROOT / "configs" / "3rpr.toml", "rb") as f:
        tables = tomllib.load(f)
    robot = tables["robot"]
    assert robot["kind"] == "3rpr" and set(robot["geometry"]) == set(rp.XI_NAMES) == set(robot["nominal"])
    assert set(robot["dynamics"]) == set(rp.DYN_NAMES)
    nom = np.array([robot["nominal"][k] for k in rp.XI_NAMES])
    box = np.array([robot["geometry"][k] for k in rp.XI_NAMES])
    np.testing.assert_allclose(nom, NOMINAL, atol=5e-7)  # the published values, to the µm
    np.testing.assert_allclose(box[:, 1] - box[:, 0], 2 * HALF, rtol=1e-9)
    np.testing.assert_allclose(0.5 * (box[:, 0] + box[:, 1]), nom, atol=1e-12)
    d = robot["dynamics"]
    np.testing.assert_allclose(d["izz"], d["m"] * sum(s * s for s in np.array(rp.ZWC_SIDES) * 0.01) / 36, rtol=3e-3)
    assert tables["tracker"]["pose_split"] == [2, 2, 2] and len(tables["initial"]["pose"]) == 3


def test_A_and_B_match_central_differences_of_the_loop_closure():
    rng = np.random.default_rng(1)
    for xi in _geometries(rng, 6):
        X = _poses(rng, 20, xi, min_det=0.0)
        Q = rp.ik(X, xi) + rng.normal(scale=0.01, size=(20, 3))  # A, B are partials: any (x, q)
        A, B = rp.jac_A(X, Q, xi), rp.jac_B(X, Q, xi)
        for j, h in enumerate((1e-6, 1e-6, 1e-6)):
            e = np.zeros(3)
            e[j] = h
            dfx = (rp.lce(X + e, Q, xi) - rp.lce(X - e, Q, xi)) / (2 * h)
            dfq = (rp.lce(X, Q + e, xi) - rp.lce(X, Q - e, xi)) / (2 * h)
            assert _rel(A[:, :, j], dfx) < 1e-6
            assert _rel(B[:, :, j], dfq) < 1e-6
        np.testing.assert_array_equal(B, np.einsum("...i,ij->...ij", rp.b_diag(X, Q, xi), np.eye(3)))


def test_fkm1_and_fkm2_hold_along_random_trajectories():
    rng = np.random.default_rng(2)
    h = 1e-5  # s: truncation of the differences ~1e-9 relative, rounding ~1e-6 m/s² on q̈
    for xi in _geometries(rng, 6):
        x0 = _poses(rng, 1, xi, min_det=0.1)[0]
        amp = np.array([0.01, 0.01, 0.1]) * rng.uniform(0.5, 1.0, size=3)
        freq = rng.uniform(10, 30, size=3)
        ph = rng.uniform(0, 2 * np.pi, size=3)
        t = np.linspace(0.0, 0.2, 9)
        x, v, a = _motion(t, x0, amp, freq, ph)
        xp, xm = _motion(t + h, x0, amp, freq, ph)[0], _motion(t - h, x0, amp, freq, ph)[0]
        q, qp, qm = rp.ik(x, xi), rp.ik(xp, xi), rp.ik(xm, xi)
        qd = (qp - qm) / (2 * h)
        qdd = (qp - 2 * q + qm) / h**2
        assert _rel(rp.joint_velocity(x, v, q, xi), qd) < 1e-6  # FKM1: q̇ = Jinv ẋ
        b = rp.rhs_b(x, v, q, qd, xi)
        assert np.max(np.abs(b)) > 1e-3  # a motion that exercises b
        # b = −(Ȧ ẋ + Ḃ q̇) with Ȧ, Ḃ by central differences along the motion
        Ad = (rp.jac_A(xp, qp, xi) - rp.jac_A(xm, qm, xi)) / (2 * h)
        Bd = (rp.jac_B(xp, qp, xi) - rp.jac_B(xm, qm, xi)) / (2 * h)
        b_fd = -(np.einsum("...ij,...j->...i", Ad, v) + np.einsum("...ij,...j->...i", Bd, qd))
        assert _rel(b, b_fd) < 1e-6
        # FKM2 with q̈ by central differences: A ẍ + B q̈ = b
        lhs = np.einsum("...ij,...j->...i", rp.jac_A(x, q, xi), a) + rp.b_diag(x, q, xi) * qdd
        assert _rel(lhs, b) < 1e-5  # second differences of q: rounding ~1e-6 m/s² of terms ~1 m/s²
        np.testing.assert_allclose(rp.joint_acceleration(x, v, a, q, qd, xi), qdd, rtol=1e-5, atol=1e-6)


def test_jinv_rows_are_the_unit_leg_wrenches_and_invert_the_jacobian():
    rng = np.random.default_rng(3)
    xi = _geometries(rng, 1)[0]
    X = _poses(rng, 12, xi, min_det=0.05).reshape(3, 4, 3)
    q = rp.ik(X, xi)
    assert q.shape == (3, 4, 3)
    Ji = rp.jinv(X, q, xi)
    w = rp.leg_vectors(X, xi)
    u = w / np.linalg.norm(w, axis=-1, keepdims=True)
    rb = np.einsum("...ij,kj->...ki", rp.rot(X[..., 2]), xi[6:12].reshape(3, 2))
    np.testing.assert_allclose(Ji[..., 0:2], u, atol=1e-13)
    np.testing.assert_allclose(Ji[..., 2], rb[..., 0] * u[..., 1] - rb[..., 1] * u[..., 0], atol=1e-13)
    prod = Ji @ rp.jacobian(X, q, xi)
    np.testing.assert_allclose(prod, np.broadcast_to(np.eye(3), prod.shape), atol=1e-9)
    xis = np.broadcast_to(xi, (3, 4, 15))  # ξ batched like the poses
    np.testing.assert_allclose(rp.lce(X, q, xis), 0.0, atol=1e-16)


def _scan_roots(q, xi, n=20000):
    """Independent forward kinematics by a scan over φ (the brute force the fk tests compare with).

    For each φ, B1 is on the circle (A1, ρ1) and on the circle of leg 2 moved by
    R(φ)(b1 − b2): two branches of circle intersections; the roots are the sign
    changes of g = |B3 − A3|² − ρ3² along each branch.  Returns the φ of each
    sign change (to 2π/n).
    """
    a = xi[0:6].reshape(3, 2)
    b = xi[6:12].reshape(3, 2)
    rho = q + xi[12:15]
    phi = np.linspace(-np.pi, np.pi, n + 1)
    R = rp.rot(phi)
    c2 = a[1] + np.einsum("kij,j->ki", R, b[0] - b[1])  # centre of B1's second circle
    d = c2 - a[0]
    D = np.hypot(d[:, 0], d[:, 1])
    al = (rho[0] ** 2 - rho[1] ** 2 + D * D) / (2 * D)
    h2 = rho[0] ** 2 - al * al
    roots = []
    for sgn in (-1.0, 1.0):
        hh = np.sqrt(np.where(h2 >= 0, h2, np.nan))
        e = d / D[:, None]
        B1 = a[0] + al[:, None] * e + sgn * hh[:, None] * np.stack([-e[:, 1], e[:, 0]], axis=-1)
        B3 = B1 + np.einsum("kij,j->ki", R, b[2] - b[0])
        g = np.sum((B3 - a[2]) ** 2, axis=-1) - rho[2] ** 2
        s = np.sign(g)
        k = np.nonzero(np.isfinite(g[1:]) & np.isfinite(g[:-1]) & (s[1:] * s[:-1] < 0))[0]
        roots.extend(0.5 * (phi[k] + phi[k + 1]))
    return np.array(roots)


@pytest.mark.parametrize("spread", [None, 0.02])
def test_fk_returns_every_solution_each_consistent_with_ik(spread):
    rng = np.random.default_rng(4 if spread is None else 5)
    xis = _geometries(rng, 8, spread)
    counts = []
    for xi in xis:
        X = _poses(rng, 25, xi, min_det=0.0)
        q = rp.ik(X, xi)
        sols = rp.fk(q, xi)
        assert sols.shape == (25, rp.N_SOLUTIONS, 3)
        ok = np.isfinite(sols[..., 0])
        n = ok.sum(axis=-1)
        counts.extend(n.tolist())
        assert np.all(n % 2 == 0) and np.all(n >= 2)  # real roots of a real trigonometric polynomial pair up
        assert np.all(np.isfinite(sols[ok]).all(axis=-1))
        assert np.all(~ok[..., 1:] | ok[..., :-1])  # valid solutions first
        # every solution satisfies the inverse kinematics to 1e-12 m
        back = rp.ik(sols, xi[None, None, :])
        assert np.max(np.abs(np.where(ok[..., None], back - q[:, None, :], 0.0))) <= 1e-12
        # the pose that gave q is one of them
        dist = np.where(ok, rp.pose_distance(sols, X[:, None, :], rp.platform_radius(xi)), np.inf)
        assert np.max(np.min(dist, axis=-1)) < 1e-9
        # none missed: every sign change found by a fine scan over φ is a solution
        for k in range(0, 25, 5):
            phis = _scan_roots(q[k], xi)
            assert len(phis) <= n[k]
            for ph in phis:
                gap = np.abs(np.angle(np.exp(1j * (sols[k, : n[k], 2] - ph))))
                assert np.min(gap) < 4 * np.pi / 20000
    assert {2, 4, 6} <= set(counts)  # the samples reach up to six assembly modes


def test_fk_separates_close_solutions_near_a_type2_singularity():
    # two solutions coalesce at the Type 2 locus: just off it they are close but distinct
    xs = _locus_point(np.array([0.0, -0.03, -np.pi / 4]), NOMINAL)
    g = rp.det_A_gradient(xs, NOMINAL)
    for eps in (1e-3, 1e-5):
        x = xs.copy()
        x[:2] += eps * g[:2] / np.hypot(*g[:2])
        q = rp.ik(x, NOMINAL)
        sols = rp.fk(q, NOMINAL)
        ok = np.isfinite(sols[:, 0])
        near = rp.pose_distance(sols[ok], x, rp.platform_radius(NOMINAL))
        assert np.min(near) < 1e-9
        assert np.sort(near)[1] < 20 * eps  # its partner, on the other side of the locus
        signs = np.sign(rp.det_A(sols[ok][np.argsort(near)[:2]], None, NOMINAL))
        assert signs[0] == -signs[1]


def test_fk_mode_returns_the_solution_of_that_aspect_nearest_the_reference():
    rng = np.random.default_rng(6)
    xi = _geometries(rng, 1)[0]
    X = _poses(rng, 40, xi, min_det=0.01)
    q = rp.ik(X, xi)
    mode = np.sign(rp.det_A(X, None, xi))
    back = rp.fk_mode(q, xi, mode, near=X + rng.normal(scale=1e-3, size=X.shape))
    np.testing.assert_allclose(back, X, atol=1e-10)
    other = rp.fk_mode(q, xi, -mode, near=X)
    has = np.all(np.isfinite(other), axis=-1)
    assert np.all(np.sign(rp.det_A(other[has], None, xi)) == -mode[has])
    assert np.max(np.abs(rp.lce(other[has], q[has], xi))) < 1e-14
    default = rp.fk_mode(q, xi, mode)  # no reference: smallest |φ| of that aspect
    sols = rp.fk(q, xi)
    same = np.sign(rp.det_A(sols, None, xi[None, None, :])) == mode[:, None]
    best = np.min(np.where(same, np.abs(sols[..., 2]), np.inf), axis=-1)
    np.testing.assert_allclose(np.abs(default[:, 2]), best, atol=1e-12)


def _locus_point(x0, xi):
    x = x0.copy()
    for _ in range(30):
        g = rp.det_A_gradient(x, xi)[:2]
        x[:2] -= rp.det_A(x, None, xi) / float(g @ g) * g
    return x


def test_type2_locus_has_concurrent_leg_lines_and_the_aspect_flips_across_it():
    rng = np.random.default_rng(7)
    for xi in _geometries(rng, 4):
        for start in ([0.0, -0.03, -np.pi / 4], [0.05, 0.12, 1.8], [0.15, -0.02, 0.5]):
            xs = _locus_point(np.array(start), xi)
            assert abs(rp.det_A_normalised(xs, None, xi)) < 1e-12
            # the three leg lines meet in one point (or are parallel): line 3 passes through lines 1 ∩ 2
            B = xs[:2] + np.einsum("ij,kj->ki", rp.rot(xs[2]), xi[6:12].reshape(3, 2))
            u = rp.leg_vectors(xs, xi)
            u = u / np.linalg.norm(u, axis=-1, keepdims=True)
            M = np.array([[u[0, 0], -u[1, 0]], [u[0, 1], -u[1, 1]]])
            t = np.linalg.solve(M, B[1] - B[0])
            c = B[0] + t[0] * u[0]
            assert abs(_cross(u[2], c - B[2])) < 1e-9 * max(1.0, abs(t[0]))
            n = rp.null_direction(xs, None, xi)
            assert np.max(np.abs(rp.jac_A(xs, None, xi) @ n)) < 1e-10
            rs = rp.platform_radius(xi)
            assert abs(np.hypot(n[0], n[1]) ** 2 + (rs * n[2]) ** 2 - 1.0) < 1e-12
            g = rp.det_A_gradient(xs, xi)
            step = 1e-4 * g / np.linalg.norm(g)
            assert np.sign(rp.det_A(xs + step, None, xi)) == -np.sign(rp.det_A(xs - step, None, xi)) == 1


def test_normalised_det_is_bounded_and_invariant_and_its_gradient_is_right():
    rng = np.random.default_rng(8)
    xi = _geometries(rng, 1, 0.02)[0]
    X = _poses(rng, 200, xi, min_det=0.0)
    d = rp.det_A_normalised(X, None, xi)
    assert np.all(np.abs(d) <= 1.0) and np.max(np.abs(d)) > 0.2
    # det A = 8 ρ1 ρ2 ρ3 det[u_i, (R b_i) × u_i]: moments about another point give the same value
    w = rp.leg_vectors(X, xi)
    rho = np.linalg.norm(w, axis=-1)
    u = w / rho[..., None]
    B = X[:, None, :2] + np.einsum("nij,kj->nki", rp.rot(X[:, 2]), xi[6:12].reshape(3, 2))
    o = np.array([0.3, -0.7])
    mom = (B[..., 0] - o[0]) * u[..., 1] - (B[..., 1] - o[1]) * u[..., 0]
    plk = np.concatenate([u, mom[..., None]], axis=-1)
    np.testing.assert_allclose(rp.det_A(X, None, xi), 8 * np.prod(rho, -1) * np.linalg.det(plk), rtol=1e-9,
                               atol=1e-15)
    g = rp.det_A_gradient(X[:20], xi)
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-7
        fd = (rp.det_A(X[:20] + e, None, xi) - rp.det_A(X[:20] - e, None, xi)) / 2e-7
        assert _rel(g[:, j], fd) < 1e-6
    t = rp.type2_tangent(X[:20], xi)
    np.testing.assert_allclose(np.einsum("...i,...i->...", t, g[:, :2]), 0.0, atol=1e-15)


def test_type2_field_is_a_conic_whose_zero_contour_is_the_locus():
    gx, gy = np.meshgrid(np.linspace(-0.1, 0.25, 71), np.linspace(-0.1, 0.2, 61))
    phi = -np.pi / 4
    F = rp.type2_field(gx, gy, phi, NOMINAL)
    assert F.shape == gx.shape
    x = np.stack([gx, gy, np.full_like(gx, phi)], axis=-1)
    np.testing.assert_allclose(F, rp.det_A_normalised(x, None, NOMINAL), rtol=1e-14)
    flips = np.nonzero(np.sign(F[:, 1:]) != np.sign(F[:, :-1]))
    assert len(flips[0]) > 10
    for i, j in zip(*flips):  # a root of det A on each grid edge where the field changes sign
        lo, hi = x[i, j].copy(), x[i, j + 1].copy()
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            same = np.sign(rp.det_A(mid, None, NOMINAL)) == np.sign(rp.det_A(lo, None, NOMINAL))
            lo, hi = (mid, hi) if same else (lo, mid)
        assert abs(rp.det_A_normalised(lo, None, NOMINAL)) < 1e-9
    # det A is quadratic in P at fixed φ: its third differences along a line vanish
    s = np.linspace(-0.1, 0.1, 9)[:, None]
    line = np.array([0.02, 0.01, phi]) + s * np.array([0.6, 0.8, 0.0])
    d3 = np.diff(rp.det_A(line, None, NOMINAL), 3)
    assert np.max(np.abs(d3)) < 1e-12 * np.max(np.abs(rp.det_A(line, None, NOMINAL)))


def test_idm_inverts_ddm_where_jinv_is_regular():
    rng = np.random.default_rng(9)
    for xi in _geometries(rng, 5):
        X = _poses(rng, 30, xi, min_det=0.05)
        v = rng.normal(scale=[0.3, 0.3, 3.0], size=X.shape)
        a = rng.normal(scale=[10.0, 10.0, 100.0], size=X.shape)
        q = rp.ik(X, xi)
        qd = rp.joint_velocity(X, v, q, xi)
        qdd = rp.joint_acceleration(X, v, a, q, qd, xi)
        f = rp.idm(X, a, q, qd, qdd, DYN, xi)
        np.testing.assert_allclose(rp.ddm_acc_point(X, q, qd, qdd, f, DYN, xi), a, rtol=1e-9, atol=1e-9)
        # and the other way round, from random forces
        f2 = rng.normal(scale=20.0, size=X.shape)
        acc = rp.ddm_acc_point(X, q, qd, qdd, f2, DYN, xi)
        np.testing.assert_allclose(rp.idm(X, acc, q, qd, qdd, DYN, xi), f2, rtol=1e-9, atol=1e-9)
    # the dynamic model in words: a unit push of leg 1 alone, at rest, moves P along u1 and turns it by (R b1) × u1
    x = _poses(rng, 1, NOMINAL, min_det=0.1)[0]
    q = rp.ik(x, NOMINAL)
    dyn = DYN.copy()
    dyn[5:] = 0.0
    acc = rp.ddm_acc_point(x, q, np.zeros(3), np.zeros(3), np.array([1.0, 0.0, 0.0]), dyn, NOMINAL)
    Ji = rp.jinv(x, q, NOMINAL)
    np.testing.assert_allclose(acc, Ji[0] / np.array([dyn[0], dyn[0], dyn[1]]), rtol=1e-12)


def test_mass_matrix_is_the_kinetic_energy_and_regular_on_the_locus():
    rng = np.random.default_rng(10)
    X = _poses(rng, 10, NOMINAL, min_det=0.0)
    v = rng.normal(size=X.shape)
    q = rp.ik(X, NOMINAL)
    qd = rp.joint_velocity(X, v, q, NOMINAL)
    M = rp.mass_matrix(X, q, NOMINAL, DYN)
    T = 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)
    expect = 0.5 * DYN[0] * np.sum(v[:, :2] ** 2, -1) + 0.5 * DYN[1] * v[:, 2] ** 2 + 0.5 * np.sum(DYN[2:5] * qd**2, -1)
    np.testing.assert_allclose(T, expect, rtol=1e-12)
    xs = _locus_point(np.array([0.0, -0.03, -np.pi / 4]), NOMINAL)
    Ms = rp.mass_matrix(xs, rp.ik(xs, NOMINAL), NOMINAL, DYN)
    assert np.all(np.linalg.eigvalsh(Ms) >= min(DYN[0], DYN[1]) * (1 - 1e-12))
