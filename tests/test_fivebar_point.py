"""Point models of the five-bar (ampt_cli/robots/fivebar/point.py)."""

from __future__ import annotations

import numpy as np

from ampt_cli.robots.fivebar import point as fp

NOMINAL = np.array([0.090, 0.090, 0.090, 0.090, 0.118, 0.0, 0.0])
BOX = np.array([
    [0.089902, 0.090068], [0.089921, 0.090091], [0.090019, 0.090201], [0.089899, 0.090059],
    [0.117956, 0.118192], [-0.004, 0.004], [-0.004, 0.004],
])
W = fp.DEXTAR_WORKING_MODES
DYN = np.array([1.34e-2, 1.42e-2, 0.524, 0.534, 0.555, 5.19e-2, 5.48e-2])


def _geometries(rng, n):
    return BOX[:, 0] + (BOX[:, 1] - BOX[:, 0]) * rng.uniform(size=(n, 7))


def _poses(rng, n, xi, min_sin=0.05, min_type1=0.1):
    """Random reachable poses, clear of both singularity types."""
    out = []
    while len(out) < n:
        x = np.array([rng.uniform(-0.12, 0.12), rng.uniform(0.01, 0.17)])
        q = fp.ik(x, xi, W)
        if not np.all(np.isfinite(q)):
            continue
        s = abs(fp.sin_distal(x, q, xi))
        t1 = np.min(np.abs(fp.b_diag(x, q, xi)) / (2 * xi[0:2] * xi[2:4]))
        if s > min_sin and t1 > min_type1:
            out.append(x)
    return np.array(out)


def _motion(t, x0, amp, freq, phase):
    """A smooth pose path x(t) = x0 + amp sin(freq t + phase), and its derivatives."""
    arg = freq * np.asarray(t)[..., None] + phase
    return (x0 + amp * np.sin(arg), amp * freq * np.cos(arg), -amp * freq * freq * np.sin(arg))


def test_dextar_modes_at_locus_point_and_homing():
    x = np.array(fp.DEXTAR_LOCUS_POINT)
    q = fp.ik(x, NOMINAL, W)
    C = fp.elbows(q, NOMINAL)
    np.testing.assert_allclose(C, [[-0.09, 0.0844], [0.09, 0.0844]], atol=2e-4)  # elbows outward
    assert np.array_equal(np.sign(fp.b_diag(x, q, NOMINAL)), W)
    home = np.array(fp.DEXTAR_HOMING_POSE)
    qh = fp.ik(home, NOMINAL, W)
    assert np.array_equal(np.sign(fp.b_diag(home, qh, NOMINAL)), [1, -1])
    assert np.sign(fp.det_A(home, qh, NOMINAL)) == fp.DEXTAR_HOMING_MODE == 1


def test_lce_vanishes_at_ik_and_fk_inverts_ik_in_both_modes():
    rng = np.random.default_rng(1)
    seen = set()
    for xi in _geometries(rng, 20):
        X = _poses(rng, 20, xi)
        q = fp.ik(X, xi, W)
        assert np.max(np.abs(fp.lce(X, q, xi))) < 1e-15
        mode = np.sign(fp.det_A(X, q, xi))
        seen.update(mode.tolist())
        np.testing.assert_allclose(fp.fk(q, xi, mode), X, atol=1e-12)
        other = fp.fk(q, xi, -mode)  # the other assembly mode: a different solution of the LCE
        ok = np.all(np.isfinite(other), axis=-1)
        assert np.max(np.abs(fp.lce(other[ok], q[ok], xi))) < 1e-15
        assert np.all(np.sign(fp.det_A(other[ok], q[ok], xi)) == -mode[ok])
    assert seen == {-1.0, 1.0}


def test_fk_nan_where_circles_do_not_meet():
    x = fp.fk(np.array([np.pi, 0.0]), NOMINAL, 1)  # elbows 0.298 m apart > l12 + l22
    assert np.all(np.isnan(x))
    assert np.all(np.isnan(fp.ik(np.array([0.0, 0.5]), NOMINAL, W)))


def test_jacobians_match_finite_differences():
    rng = np.random.default_rng(2)
    h = 1e-6
    for xi in _geometries(rng, 5):
        X = _poses(rng, 10, xi)
        Q = fp.ik(X, xi, W) + rng.normal(scale=0.05, size=(10, 2))  # A, B are partials: any (x, q)
        A = fp.jac_A(X, Q, xi)
        B = fp.jac_B(X, Q, xi)
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            dfx = (fp.lce(X + e, Q, xi) - fp.lce(X - e, Q, xi)) / (2 * h)
            dfq = (fp.lce(X, Q + e, xi) - fp.lce(X, Q - e, xi)) / (2 * h)
            np.testing.assert_allclose(A[:, :, j], dfx, atol=1e-9)
            np.testing.assert_allclose(B[:, :, j], dfq, atol=1e-9)


def test_rhs_b_matches_finite_differences_along_smooth_motions():
    rng = np.random.default_rng(3)
    h = 1e-4
    for xi in _geometries(rng, 5):
        x0 = _poses(rng, 1, xi, min_sin=0.4, min_type1=0.4)[0]
        amp = rng.uniform(0.005, 0.01, size=2)
        freq = rng.uniform(10, 30, size=2)
        ph = rng.uniform(0, 2 * np.pi, size=2)
        t = np.linspace(0.0, 0.1, 7)
        x, v, a = _motion(t, x0, amp, freq, ph)
        q = fp.ik(x, xi, W)
        # joint derivatives of q(t) = ik(x(t)) by central differences
        qp = fp.ik(_motion(t + h, x0, amp, freq, ph)[0], xi, W)
        qm = fp.ik(_motion(t - h, x0, amp, freq, ph)[0], xi, W)
        qd = (qp - qm) / (2 * h)
        qdd = (qp - 2 * q + qm) / h**2
        np.testing.assert_allclose(qd, fp.joint_velocity(x, v, q, xi), rtol=1e-5)
        b = fp.rhs_b(x, v, q, qd, xi)
        assert np.max(np.abs(b)) > 1e-2  # a motion that exercises b
        lhs = np.einsum("...ij,...j->...i", fp.jac_A(x, q, xi), a) + fp.b_diag(x, q, xi) * qdd
        np.testing.assert_allclose(lhs, b, atol=1e-5)  # FD of q̈: ~1e-6 of the terms A ẍ ~ 1
        # b = −(Ȧ ẋ + Ḃ q̇) with Ȧ, Ḃ by central differences along the motion
        xp, xm = _motion(t + h, x0, amp, freq, ph)[0], _motion(t - h, x0, amp, freq, ph)[0]
        Ad = (fp.jac_A(xp, qp, xi) - fp.jac_A(xm, qm, xi)) / (2 * h)
        Bd = (fp.jac_B(xp, qp, xi) - fp.jac_B(xm, qm, xi)) / (2 * h)
        b_fd = -(np.einsum("...ij,...j->...i", Ad, v) + np.einsum("...ij,...j->...i", Bd, qd))
        np.testing.assert_allclose(b, b_fd, rtol=1e-5, atol=1e-7)


def test_det_A_changes_sign_across_the_locus_near_the_symmetric_point():
    for dy in (0.002, 0.005, 0.01):
        up = np.array([0.0, 0.0844 + dy])
        down = np.array([0.0, 0.0844 - dy])
        su = np.sign(fp.det_A(up, fp.ik(up, NOMINAL, W), NOMINAL))
        sd = np.sign(fp.det_A(down, fp.ik(down, NOMINAL, W), NOMINAL))
        assert su == 1 and sd == -1
    # the locus through x = 0 at y_s = sqrt(l1^2 - (l2 - d/2)^2)
    ys = np.sqrt(0.09**2 - (0.09 - 0.059) ** 2)
    x = np.array([0.0, ys])
    assert abs(fp.sin_distal(x, fp.ik(x, NOMINAL, W), NOMINAL)) < 1e-12
    n = fp.null_direction(x, fp.ik(x, NOMINAL, W), NOMINAL)
    np.testing.assert_allclose(np.abs(n), [0.0, 1.0], atol=1e-9)
    np.testing.assert_allclose(fp.jac_A(x, fp.ik(x, NOMINAL, W), NOMINAL) @ n, 0.0, atol=1e-12)


def test_det_A_gradient_and_locus_tangent():
    rng = np.random.default_rng(4)
    xi = _geometries(rng, 1)[0]
    X = _poses(rng, 10, xi, min_sin=0.0)
    g = fp.det_A_gradient(X, xi, W)
    h = 1e-7

    def detx(P):
        return fp.det_A(P, fp.ik(P, xi, W), xi)

    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        np.testing.assert_allclose(g[:, j], (detx(X + e) - detx(X - e)) / (2 * h), rtol=1e-5, atol=1e-9)
    t = fp.type2_locus_tangent(X, xi, W)
    np.testing.assert_allclose(np.einsum("...i,...i->...", t, g), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(t[:, 0], t[:, 1]), 1.0)
    ys = np.sqrt(0.09**2 - (0.09 - 0.059) ** 2)
    np.testing.assert_allclose(np.abs(fp.type2_locus_tangent(np.array([0.0, ys]), NOMINAL, W)), [1.0, 0.0], atol=1e-12)


def test_jinv_inverts_jacobian_and_batches():
    rng = np.random.default_rng(5)
    xi = _geometries(rng, 1)[0]
    X = _poses(rng, 12, xi, min_sin=0.2, min_type1=0.2).reshape(3, 4, 2)
    q = fp.ik(X, xi, W)
    assert q.shape == (3, 4, 2)
    prod = fp.jinv(X, q, xi) @ fp.jacobian(X, q, xi)
    np.testing.assert_allclose(prod, np.broadcast_to(np.eye(2), prod.shape), atol=1e-10)
    # ξ batched like the poses
    xis = np.broadcast_to(xi, (3, 4, 7))
    np.testing.assert_allclose(fp.lce(X, q, xis), 0.0, atol=1e-15)


def test_idm_and_ddm_acc_agree_away_from_type1():
    rng = np.random.default_rng(6)
    for xi in _geometries(rng, 5):
        X = _poses(rng, 20, xi, min_sin=0.1, min_type1=0.2)
        v = rng.normal(scale=0.5, size=X.shape)
        a = rng.normal(scale=10.0, size=X.shape)
        q = fp.ik(X, xi, W)
        qd = fp.joint_velocity(X, v, q, xi)
        qdd = fp.joint_acceleration(X, v, a, q, qd, xi)
        tau = fp.idm(X, a, q, qd, qdd, DYN, xi)
        back = fp.ddm_acc_point(X, q, qd, qdd, tau, DYN, xi)
        np.testing.assert_allclose(back, a, rtol=1e-9, atol=1e-9)


def test_mass_matrix_is_the_kinetic_energy_and_regular_at_type2():
    rng = np.random.default_rng(7)
    xi = NOMINAL
    X = _poses(rng, 10, xi, min_sin=0.05)
    v = rng.normal(size=X.shape)
    q = fp.ik(X, xi, W)
    qd = fp.joint_velocity(X, v, q, xi)
    M = fp.mass_matrix(X, xi, DYN, W)
    T = 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)
    np.testing.assert_allclose(T, 0.5 * DYN[2] * np.sum(v * v, -1) + 0.5 * np.sum(DYN[0:2] * qd * qd, -1))
    ys = np.sqrt(0.09**2 - (0.09 - 0.059) ** 2)
    Ms = fp.mass_matrix(np.array([0.0, ys]), xi, DYN, W)
    assert np.all(np.isfinite(Ms)) and np.all(np.linalg.eigvalsh(Ms) >= DYN[2] * (1 - 1e-12))
