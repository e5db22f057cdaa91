"""Point (float64) models of the planar five-bar (DexTAR), batched.

Pure numpy functions; every argument may carry leading batch axes that
broadcast against each other.  Shapes: pose ``x`` and joints ``q`` are
``(..., 2)``, ξ is ``(..., 7)`` in the order :data:`XI_NAMES`, the dynamic
parameters are ``(..., 7)`` in the order :data:`DYN_NAMES`.  The interval
model (``robots/fivebar/model.py``) wraps the same formulas.

Conventions (docs/architecture.md): motors at A1 = (−d/2, 0) and
A2 = (+d/2, 0), s1 = +1, s2 = −1, proximal angle θi = qi + δi,

    ui = x + si d/2 − ℓi1 cos θi,   vi = y − ℓi1 sin θi        (eq. 36)
    fi = ui² + vi² − ℓi2²,
    A row i = 2 (ui, vi),   B = diag(2 ℓi1 (ui sin θi − vi cos θi)),

so (ui, vi) is the distal link i, from elbow Ci to the platform P.

Modes of the DexTAR
-------------------
* Leg working modes, sign(B_ii): ``(+1, −1)`` (:data:`DEXTAR_WORKING_MODES`),
  elbows outward.  On the Type 2 locus point (0, 0.0844) m the elbows are
  C1 ≈ (−0.09, 0.0844) and C2 ≈ (+0.09, 0.0844): u1 = +0.09, v1 = 0 and
  sin θ1 > 0 give B11 > 0; u2 = −0.09, v2 = 0 give B22 < 0.  At the homing
  pose (0.09, 0.068) m the same signs give q ≈ (0.856, 0.000) rad (elbow 1
  at (0, 0.068), elbow 2 at (0.149, 0)).
* Assembly mode, sign(det A): ``+1`` at the homing pose
  (:data:`DEXTAR_HOMING_MODE`).  With these working modes the Type 2 locus
  is an arch over the motors whose top is (0, 0.0845) m (horizontal tangent
  there); det A > 0 outside the arch (homing side, e.g. (0, 0.11) m) and
  det A < 0 under it (e.g. (0, 0.06) m).

det A = 4 (u1 v2 − v1 u2) = 4 ℓ12 ℓ22 sin φ, φ the angle from distal link 1
to distal link 2; :func:`sin_distal` returns sin φ, the normalised
determinant used to measure the distance to a Type 2 singularity.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "XI_NAMES",
    "DYN_NAMES",
    "DEXTAR_WORKING_MODES",
    "DEXTAR_HOMING_POSE",
    "DEXTAR_HOMING_MODE",
    "DEXTAR_LOCUS_POINT",
    "distal_vectors",
    "elbows",
    "lce",
    "jac_A",
    "jac_B",
    "rhs_b",
    "det_A",
    "sin_distal",
    "b_diag",
    "jinv",
    "jacobian",
    "fk",
    "ik",
    "joint_velocity",
    "joint_acceleration",
    "idm",
    "ddm_acc_point",
    "mass_matrix",
    "det_A_gradient",
    "type2_locus_tangent",
    "null_direction",
]

from ampt_cli.robots.fivebar.spec import DYN_NAMES  # noqa: E402 - the layout is the spec's
from ampt_cli.robots.fivebar.spec import PARAM_NAMES as XI_NAMES  # noqa: E402

DEXTAR_WORKING_MODES = (1, -1)
"""sign(B_11), sign(B_22) of the DexTAR (elbows outward)."""
DEXTAR_HOMING_POSE = (0.09, 0.068)
DEXTAR_HOMING_MODE = 1
"""sign(det A) at the homing pose with the nominal geometry."""
DEXTAR_LOCUS_POINT = (0.0, 0.0844)

_S = np.array([1.0, -1.0])  # s1, s2


def _xi(xi):
    xi = np.asarray(xi, dtype=np.float64)
    l1 = xi[..., 0:2]  # (..., 2): l11, l21
    l2 = xi[..., 2:4]  # l12, l22
    d = xi[..., 4:5]
    delta = xi[..., 5:7]
    return l1, l2, d, delta


def _uv(x, q, xi):
    """(u, v, cos θ, sin θ, ℓ1, ℓ2), each ``(..., 2)`` (one entry per leg)."""
    x = np.asarray(x, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    l1, l2, d, delta = _xi(xi)
    th = q + delta
    c, s = np.cos(th), np.sin(th)
    u = x[..., 0:1] + _S * d / 2.0 - l1 * c
    v = x[..., 1:2] - l1 * s
    return u, v, c, s, l1, l2


def distal_vectors(x, q, xi):
    """Distal link vectors (ui, vi) = P − Ci, ``(..., 2 legs, 2)``."""
    u, v, *_ = _uv(x, q, xi)
    return np.stack([u, v], axis=-1)


def elbows(q, xi):
    """Elbow positions Ci = Ai + ℓi1 (cos θi, sin θi), ``(..., 2 legs, 2)``."""
    l1, _, d, delta = _xi(xi)
    th = np.asarray(q, dtype=np.float64) + delta
    cx = -_S * d / 2.0 + l1 * np.cos(th)
    cy = l1 * np.sin(th)
    return np.stack([cx, cy], axis=-1)


def lce(x, q, xi):
    """Loop-closure equations f(x, q, ξ), eq. (36): ``(..., 2)``."""
    u, v, _, _, _, l2 = _uv(x, q, xi)
    return u * u + v * v - l2 * l2


def jac_A(x, q, xi):
    """A = ∂f/∂x, ``(..., 2, 2)``; row i = 2 (ui, vi) (eq. 6)."""
    u, v, *_ = _uv(x, q, xi)
    return 2.0 * np.stack([u, v], axis=-1)


def b_diag(x, q, xi):
    """Diagonal of B = ∂f/∂q, ``(..., 2)``: 2 ℓi1 (ui sin θi − vi cos θi)."""
    u, v, c, s, l1, _ = _uv(x, q, xi)
    return 2.0 * l1 * (u * s - v * c)


def jac_B(x, q, xi):
    """B = ∂f/∂q as a diagonal matrix, ``(..., 2, 2)`` (eq. 6)."""
    bd = b_diag(x, q, xi)
    out = np.zeros(bd.shape + (2,))
    out[..., 0, 0] = bd[..., 0]
    out[..., 1, 1] = bd[..., 1]
    return out


def rhs_b(x, v, q, qd, xi):
    """b of FKM2, A ẍ + B q̈ = b with b = −(Ȧ ẋ + Ḃ q̇) (eq. 7), ``(..., 2)``.

    bi = −2 (u̇i² + v̇i²) − 2 ℓi1 q̇i² (ui cos θi + vi sin θi) with
    u̇i = ẋ + ℓi1 sin θi q̇i and v̇i = ẏ − ℓi1 cos θi q̇i (checked against
    finite differences in tests/test_fivebar_point.py).
    """
    u, w, c, s, l1, _ = _uv(x, q, xi)
    v = np.asarray(v, dtype=np.float64)
    qd = np.asarray(qd, dtype=np.float64)
    ud = v[..., 0:1] + l1 * s * qd
    wd = v[..., 1:2] - l1 * c * qd
    return -2.0 * (ud * ud + wd * wd) - 2.0 * l1 * qd * qd * (u * c + w * s)


def det_A(x, q, xi):
    """det A = 4 (u1 v2 − v1 u2), ``(...)``; its sign is the assembly mode."""
    u, v, *_ = _uv(x, q, xi)
    return 4.0 * (u[..., 0] * v[..., 1] - v[..., 0] * u[..., 1])


def sin_distal(x, q, xi):
    """Normalised det A: det A / (|A row 1| |A row 2|) = sin φ, ``(...)``.

    φ is the angle between the distal links; |sin φ| is the distance to the
    Type 2 locus used by the simulator (away from it: |sin φ| > 0.2).
    """
    u, v, *_ = _uv(x, q, xi)
    n = np.hypot(u, v)
    return (u[..., 0] * v[..., 1] - v[..., 0] * u[..., 1]) / (n[..., 0] * n[..., 1])


def _inv2(m):
    """Inverse of ``(..., 2, 2)`` matrices (closed form; inf/NaN if singular)."""
    a, b, c, d = m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1]
    det = a * d - b * c
    out = np.empty(np.shape(m))
    out[..., 0, 0] = d / det
    out[..., 0, 1] = -b / det
    out[..., 1, 0] = -c / det
    out[..., 1, 1] = a / det
    return out


def _mv(m, v):
    return np.einsum("...ij,...j->...i", m, v)


def _mtv(m, v):
    return np.einsum("...ji,...j->...i", m, v)


def jinv(x, q, xi):
    """Jinv = −B⁻¹ A, ``(..., 2, 2)``: q̇ = Jinv ẋ (eq. 6). Finite at Type 2."""
    A = jac_A(x, q, xi)
    bd = b_diag(x, q, xi)
    return -A / bd[..., :, None]


def jacobian(x, q, xi):
    """J = −A⁻¹ B, ``(..., 2, 2)``: ẋ = J q̇ (eq. 6). Infinite at Type 2."""
    return -_inv2(jac_A(x, q, xi)) @ jac_B(x, q, xi)


def fk(q, xi, mode):
    """Closed-form forward kinematics in assembly mode ``mode`` = sign(det A).

    The platform is the intersection of the circles of radii ℓ12, ℓ22 about
    the elbows C1, C2: P = C1 + a ê + mode·h ê⊥, with ê = (C2 − C1)/D,
    ê⊥ = ê turned by +90°, a = (ℓ12² − ℓ22² + D²)/(2D), h = √(ℓ12² − a²);
    then det A = 4 mode h D, so the sign of det A is ``mode``.

    Parameters
    ----------
    q : (..., 2) joint angles (rad).
    xi : (..., 7) geometry.
    mode : int or (...) array of ±1.

    Returns
    -------
    (..., 2) pose (m); NaN where the circles do not meet.
    """
    _, l2, _, _ = _xi(xi)
    C = elbows(q, xi)
    e = C[..., 1, :] - C[..., 0, :]
    D = np.hypot(e[..., 0], e[..., 1])
    l12, l22 = l2[..., 0], l2[..., 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        a = (l12 * l12 - l22 * l22 + D * D) / (2.0 * D)
        h2 = l12 * l12 - a * a
        h = np.sqrt(np.where(h2 >= 0.0, h2, np.nan))
        ex, ey = e[..., 0] / D, e[..., 1] / D
    m = np.asarray(mode, dtype=np.float64)
    px = C[..., 0, 0] + a * ex - m * h * ey
    py = C[..., 0, 1] + a * ey + m * h * ex
    return np.stack([px, py], axis=-1)


def ik(x, xi, working=DEXTAR_WORKING_MODES):
    """Inverse kinematics for the leg working modes ``working`` = sign(B_ii).

    With (px, py) = P − Ai, r = |P − Ai|, φ = atan2(py, px):
    θi = φ + σi arccos((r² + ℓi1² − ℓi2²)/(2 ℓi1 r)), since
    ui sin θi − vi cos θi = r sin(θi − φ) has the sign σi.

    Returns
    -------
    (..., 2) joints q = θ − δ (rad), NaN where P is out of reach of a leg.
    """
    x = np.asarray(x, dtype=np.float64)
    l1, l2, d, delta = _xi(xi)
    px = x[..., 0:1] + _S * d / 2.0
    py = x[..., 1:2] + 0.0 * px
    r2 = px * px + py * py
    r = np.sqrt(r2)
    with np.errstate(invalid="ignore", divide="ignore"):
        c = (r2 + l1 * l1 - l2 * l2) / (2.0 * l1 * r)
        c = np.where(np.abs(c) <= 1.0, c, np.nan)
        th = np.arctan2(py, px) + np.asarray(working, dtype=np.float64) * np.arccos(c)
    return th - delta


def joint_velocity(x, v, q, xi):
    """q̇ = Jinv ẋ (FKM1, eq. 6), ``(..., 2)``."""
    return _mv(jinv(x, q, xi), v)


def joint_acceleration(x, v, acc, q, qd, xi):
    """q̈ = B⁻¹ (b − A ẍ) (FKM2, eq. 7), ``(..., 2)``."""
    A = jac_A(x, q, xi)
    return (rhs_b(x, v, q, qd, xi) - _mv(A, acc)) / b_diag(x, q, xi)


def _dyn(dyn):
    dyn = np.asarray(dyn, dtype=np.float64)
    return dyn[..., 0:2], dyn[..., 2], dyn[..., 3:5], dyn[..., 5:7]


def idm(x, acc, q, qd, qdd, dyn, xi):
    """Identified inverse dynamic model, eq. (38), ``(..., 2)`` torques (N·m).

    τ = ZZ q̈ + Fs sign(q̇) + Off + mp Jᵀ ẍ, J = −A⁻¹B (undefined at Type 2).
    """
    zz, mp, fs, off = _dyn(dyn)
    J = jacobian(x, q, xi)
    return zz * qdd + fs * np.sign(qd) + off + mp[..., None] * _mtv(J, acc)


def ddm_acc_point(x, q, qd, qdd, tau, dyn, xi):
    """Direct dynamic model with joint accelerations, eq. (39), ``(..., 2)``.

    ẍ = (1/mp) Jinvᵀ (τ − ZZ q̈ − Fs sign(q̇) − Off); finite at Type 2.
    """
    zz, mp, fs, off = _dyn(dyn)
    t = np.asarray(tau, dtype=np.float64) - zz * qdd - fs * np.sign(qd) - off
    return _mtv(jinv(x, q, xi), t) / mp[..., None]


def mass_matrix(x, xi, dyn, working=DEXTAR_WORKING_MODES, q=None):
    """Pose-space mass matrix of the identified model, ``(..., 2, 2)``.

    M(x) = mp I + Jinvᵀ ZZ Jinv with q = ik(x) (or ``q`` if given): the
    kinetic energy ½ mp |ẋ|² + ½ q̇ᵀ ZZ q̇ written in ẋ.  Regular at Type 2
    singularities (Jinv stays finite there).
    """
    if q is None:
        q = ik(x, xi, working)
    zz, mp, _, _ = _dyn(dyn)
    Ji = jinv(x, q, xi)
    M = np.einsum("...ki,...k,...kj->...ij", Ji, zz, Ji)
    M = M + mp[..., None, None] * np.eye(2)
    return M


def det_A_gradient(x, xi, working=DEXTAR_WORKING_MODES):
    """Gradient of g(x) = det A(x, ik(x), ξ) in the pose, ``(..., 2)``.

    d/dx of 4 (u1 v2 − v1 u2) with dui/dx = e_x + ℓi1 sin θi Jinv_i and
    dvi/dx = e_y − ℓi1 cos θi Jinv_i (row i of Jinv is ∂qi/∂x).
    """
    q = ik(x, xi, working)
    u, v, c, s, l1, _ = _uv(x, q, xi)
    Ji = jinv(x, q, xi)  # (..., leg, coord)
    eye = np.eye(2)
    du = eye[0] + (l1 * s)[..., None] * Ji  # (..., leg, coord)
    dv = eye[1] - (l1 * c)[..., None] * Ji
    g = (du[..., 0, :] * v[..., 1, None] + u[..., 0, None] * dv[..., 1, :]
         - dv[..., 0, :] * u[..., 1, None] - v[..., 0, None] * du[..., 1, :])
    return 4.0 * g


def type2_locus_tangent(x, xi, working=DEXTAR_WORKING_MODES):
    """Unit tangent of the level curve of det A(x, ik(x)) through x, ``(..., 2)``.

    The gradient of :func:`det_A_gradient` turned by +90°: t = (−g_y, g_x)/|g|.
    On the Type 2 locus (det A = 0) this is the locus tangent.
    """
    g = det_A_gradient(x, xi, working)
    n = np.hypot(g[..., 0], g[..., 1])[..., None]
    return np.stack([-g[..., 1], g[..., 0]], axis=-1) / n


def null_direction(x, q, xi):
    """Unit right singular vector of A for its smallest singular value, ``(..., 2)``.

    At a Type 2 singularity A n = 0: n is the direction the actuators cannot
    push (orthogonal to the common direction of the distal links when they
    are collinear).  Its sign is arbitrary; it is fixed by n_y >= 0 (only
    |r·n| is used).
    """
    A = jac_A(x, q, xi)
    _, _, vt = np.linalg.svd(A)
    n = vt[..., 1, :]
    flip = np.where(n[..., 1] < 0.0, -1.0, 1.0)
    return n * flip[..., None]
