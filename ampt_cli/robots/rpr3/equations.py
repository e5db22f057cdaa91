"""The planar 3-RPR's interval models, written once (docs/robot-model.md, "3-RPR").

Three actuated prismatic legs from base points A_i to platform points B_i;
pose x = (x, y, φ), P = (x, y) the platform's centre of mass; platform points
b_i in the platform frame, B_i = P + R(φ) b_i; leg lengths ρ_i = q_i + δ_i
(q read by linear encoders, δ their offsets).  Parameters ξ, in the order of
:data:`PARAM_NAMES`.  With (Rb)_i = R(φ) b_i and w_i = P + (Rb)_i − A_i:

    f_i = w_i · w_i − ρ_i²                                       (loop closure)
    A_i = 2 (w_ix, w_iy, (y − a_iy)(Rb)_ix − (x − a_ix)(Rb)_iy)   (∂f/∂x)
    B = diag(−2 ρ_i)                                              (∂f/∂q)
    b_i = −2 (|ẇ_i|² − φ̇² w_i·(Rb)_i − ρ̇_i²),  ẇ_i = (ẋ − φ̇ (Rb)_iy, ẏ + φ̇ (Rb)_ix)
    M ẍ = Jinvᵀ (f − ma ρ̈ − fs sign ρ̇ − off) ± εw,   M = diag(m, m, izz),  Jinv = −B⁻¹A

The third column of A is w_i · R'(φ) b_i with R' b = (−(Rb)_y, (Rb)_x); its
(Rb)_x (Rb)_y terms cancel exactly, which is how it is written (each
quantity occurs once where possible: sharper intervals).

**Written once.**  Every function below uses only the uniform interval API
of ``interval/ops.py`` (``add(a, b, f)``, ``mul``, ``cos``, ...), whose
names are bound when the module is loaded for a backend
(``robots/equations.py``): the numpy backend evaluates them on batches of
:class:`~ampt_cli.interval.Interval` (the reference the generic tracker
uses), the compiled backend on ``(lo, hi)`` tuples inside numba (the
compiled step).  Intervals travel in tuples: a pose ``x`` is ``(x, y, φ)``,
``q`` the three joints, ``xi`` the 15 parameters; ``f`` is the compiled
backend's rounding flag.
"""

from __future__ import annotations

# the uniform interval API: placeholders, bound per backend by robots/equations.py
add = sub = mul = div = sqr = sqrt = scale = neg = cos = sin = sign = None
intersect = hull = sqr_rev = mul_rev = point = make = possibly_zero = None

from ampt_cli.robots.rpr3.spec import DYN_NAMES, N_JOINT, N_POSE, PARAM_NAMES  # noqa: E402,F401 - the layout
EQUATIONS = (
    "joints", "pose_terms", "rotated", "leg", "lce", "jac_x_rows", "b_diag", "jac_q_dot", "b_times",
    "lce_sensitivity", "fkm2_rhs", "ddm_acc", "ddm_acc_with", "hc4", "near_type1", "b_singular", "in_workspace",
    "pose_tuple", "joint_tuple", "param_tuple", "dyn_tuple",
    "platform_mass", "joint_inertia", "joint_friction", "joint_offset",
)
"""The functions a backend binds (helpers included), in dependency order."""


def joints(q, xi, f):
    """The joint terms the equations read, computed once per joint box and parameter cell.

    ``(q1, q2, q3, ρ1, ρ2, ρ3, ρ1², ρ2², ρ3², B11, B22, B33)`` with ρi = qi + δi
    and B_ii = −2 ρi: what depends on the joints and the parameters only (the
    same operations as before, done once: the same floats).
    """
    r0 = add(q[0], xi[12], f)
    r1 = add(q[1], xi[13], f)
    r2 = add(q[2], xi[14], f)
    return (q[0], q[1], q[2], r0, r1, r2, sqr(r0, f), sqr(r1, f), sqr(r2, f),
            scale(r0, -2.0, f), scale(r1, -2.0, f), scale(r2, -2.0, f))


def pose_terms(x, xi, f):
    """The pose terms the equations read, computed once per pose box and parameter cell.

    ``(x, y, φ, (Rb)_1x, (Rb)_1y, (Rb)_2x, (Rb)_2y, (Rb)_3x, (Rb)_3y, cos φ, sin φ)``:
    what depends on the orientation and the platform points only.  Every
    equation below takes these as its ``x`` (the pose is its first three
    entries); before, each computed cos φ and sin φ again per leg (nine to
    twelve interval cosines per call of the step's functions).  The same
    operations, done once: the same floats.
    """
    c = cos(x[2], f)
    s = sin(x[2], f)
    r0 = rotated(c, s, xi, 0, f)
    r1 = rotated(c, s, xi, 1, f)
    r2 = rotated(c, s, xi, 2, f)
    return x[0], x[1], x[2], r0[0], r0[1], r1[0], r1[1], r2[0], r2[1], c, s


def rotated(c, s, xi, i, f):
    """(Rb)_i = R(φ) b_i from c = cos φ, s = sin φ: ``(x, y)`` of platform point i relative to P in the world frame."""
    bx = xi[6 + 2 * i]
    by = xi[7 + 2 * i]
    return sub(mul(c, bx, f), mul(s, by, f), f), add(mul(s, bx, f), mul(c, by, f), f)


def leg(x, xi, i, f):
    """w_i = P + (Rb)_i − A_i, with (Rb)_i and P − A_i: ``(wx, wy, rbx, rby, px, py)``; ``x``: :func:`pose_terms`."""
    rbx = x[3 + 2 * i]
    rby = x[4 + 2 * i]
    px = sub(x[0], xi[2 * i], f)  # x − a_ix
    py = sub(x[1], xi[2 * i + 1], f)
    return add(px, rbx, f), add(py, rby, f), rbx, rby, px, py


def lce(x, q, xi, f):
    """f(x, q, ξ): the three loop-closure residuals (m²)."""
    out0 = _lce_leg(x, q, xi, 0, f)
    out1 = _lce_leg(x, q, xi, 1, f)
    out2 = _lce_leg(x, q, xi, 2, f)
    return out0, out1, out2


def _lce_leg(x, q, xi, i, f):
    wx, wy, _, _, _, _ = leg(x, xi, i, f)
    return sub(add(sqr(wx, f), sqr(wy, f), f), q[6 + i], f)


def jac_x_rows(x, q, xi, f):
    """A = ∂f/∂x, as three rows of three intervals."""
    return _a_row(x, xi, 0, f), _a_row(x, xi, 1, f), _a_row(x, xi, 2, f)


def _a_row(x, xi, i, f):
    wx, wy, rbx, rby, px, py = leg(x, xi, i, f)
    # w · R'b = (y − a_iy)(Rb)_x − (x − a_ix)(Rb)_y: the (Rb)_x (Rb)_y terms cancel
    t = sub(mul(py, rbx, f), mul(px, rby, f), f)
    return scale(wx, 2.0, f), scale(wy, 2.0, f), scale(t, 2.0, f)


def b_diag(x, q, xi, f):
    """The diagonal of B = ∂f/∂q: −2 ρ_i (``x`` unused: the 3-RPR's B depends on the legs only)."""
    return q[9], q[10], q[11]


def jac_q_dot(x, q, xi, dq, f):
    """B·dq (B diagonal)."""
    return b_times(b_diag(x, q, xi, f), dq, f)


def b_times(bd, dq, f):
    """B·dq from B's diagonal ``bd`` (:func:`b_diag`): the compiled step computes ``bd`` once for its uses."""
    return mul(bd[0], dq[0], f), mul(bd[1], dq[1], f), mul(bd[2], dq[2], f)


def lce_sensitivity(x, q, xi, dq, dxi, f):
    """B·dq + (∂f/∂ξ)·dξ over the boxes (the centred form's linear terms).

    Leg i depends on a_i, b_i and δ_i only; ∂f_i/∂δ_i = ∂f_i/∂q_i = −2 ρ_i,
    ∂f_i/∂a_i = −2 w_i, ∂f_i/∂b_i = 2 R(φ)ᵀ w_i.
    """
    return _sens_leg(x, q, xi, dq, dxi, 0, f), _sens_leg(x, q, xi, dq, dxi, 1, f), _sens_leg(x, q, xi, dq, dxi, 2, f)


def _sens_leg(x, q, xi, dq, dxi, i, f):
    wx, wy, _, _, _, _ = leg(x, xi, i, f)
    c = x[9]  # cos φ, sin φ: pose_terms
    s = x[10]
    t = mul(q[9 + i], add(dq[i], dxi[12 + i], f), f)  # −2 ρi (dqi + dδi)
    t = add(t, mul(scale(wx, -2.0, f), dxi[2 * i], f), f)
    t = add(t, mul(scale(wy, -2.0, f), dxi[2 * i + 1], f), f)
    gbx = scale(add(mul(wx, c, f), mul(wy, s, f), f), 2.0, f)  # 2 (Rᵀ w)_x
    gby = scale(sub(mul(wy, c, f), mul(wx, s, f), f), 2.0, f)  # 2 (Rᵀ w)_y
    t = add(t, mul(gbx, dxi[6 + 2 * i], f), f)
    return add(t, mul(gby, dxi[7 + 2 * i], f), f)


def fkm2_rhs(x, v, q, qd, xi, f):
    """b of FKM2, A ẍ + B q̈ = b."""
    return _b_leg(x, v, qd, xi, 0, f), _b_leg(x, v, qd, xi, 1, f), _b_leg(x, v, qd, xi, 2, f)


def _b_leg(x, v, qd, xi, i, f):
    wx, wy, rbx, rby, _, _ = leg(x, xi, i, f)
    dwx = sub(v[0], mul(v[2], rby, f), f)
    dwy = add(v[1], mul(v[2], rbx, f), f)
    t = add(sqr(dwx, f), sqr(dwy, f), f)
    wrb = add(mul(wx, rbx, f), mul(wy, rby, f), f)
    t = sub(t, mul(sqr(v[2], f), wrb, f), f)
    t = sub(t, sqr(qd[i], f), f)
    return scale(t, -2.0, f)


# -- the dynamic layout (DYN_NAMES): the only functions that index ``dyn`` ---------------------------
def platform_mass(dyn):
    """The platform's mass matrix diag(m, m, izz), per pose coordinate (kg, kg, kg·m²)."""
    return dyn[0], dyn[0], dyn[1]


def joint_inertia(dyn):
    """The actuators' moving masses ma_i (kg)."""
    return dyn[2], dyn[3], dyn[4]


def joint_friction(dyn):
    """The dry frictions fs_i (N)."""
    return dyn[5], dyn[6], dyn[7]


def joint_offset(dyn):
    """The force offsets off_i (N)."""
    return dyn[8], dyn[9], dyn[10]


def ddm_acc(x, q, qd, qdd, tau, xi, dyn, eps, f):
    """ẍ from the direct dynamic model, ``M ẍ = Jinvᵀ (τ − ma q̈ − fs sign q̇ − off) ± εw``.

    With B diagonal, (Jinvᵀ w)_j = −Σ_i A_ij w_i / B_ii.  ``dyn`` holds the
    intervals of :data:`DYN_NAMES`; ``eps`` the platform-side bounds of each
    pose coordinate (N, N, N·m).
    """
    return ddm_acc_with(jac_x_rows(x, q, xi, f), b_diag(x, q, xi, f), qd, qdd, tau, dyn, eps, f)


def ddm_acc_with(rows, bd, qd, qdd, tau, dyn, eps, f):
    """:func:`ddm_acc` from A's rows and B's diagonal (:func:`jac_x_rows`, :func:`b_diag`), which the compiled
    step has computed for FKM2 already."""
    g0 = div(_effort(qd, qdd, tau, dyn, 0, f), bd[0], f)
    g1 = div(_effort(qd, qdd, tau, dyn, 1, f), bd[1], f)
    g2 = div(_effort(qd, qdd, tau, dyn, 2, f), bd[2], f)
    mass = platform_mass(dyn)
    return (_acc(rows, g0, g1, g2, eps[0], mass[0], 0, f), _acc(rows, g0, g1, g2, eps[1], mass[1], 1, f),
            _acc(rows, g0, g1, g2, eps[2], mass[2], 2, f))


def _effort(qd, qdd, tau, dyn, i, f):
    """τ_i − ma_i q̈_i − fs_i sign(q̇_i) − off_i."""
    w = sub(tau[i], mul(joint_inertia(dyn)[i], qdd[i], f), f)
    w = sub(w, mul(joint_friction(dyn)[i], sign(qd[i]), f), f)
    return sub(w, joint_offset(dyn)[i], f)


def _acc(rows, g0, g1, g2, e, mass, j, f):
    t = add(add(mul(rows[0][j], g0, f), mul(rows[1][j], g1, f), f), mul(rows[2][j], g2, f), f)
    t = add(neg(t), e, f)
    return div(t, mass, f)


def hc4(x, q, xi, f):
    """One forward-backward pass of each f_i = 0 onto x and y (φ is left to Newton).

    Backward: w_ix² ∈ ρ_i² − w_iy², w_iy² ∈ ρ_i² − w_ix², then
    x ∈ w_ix − (Rb)_ix + a_ix and y ∈ w_iy − (Rb)_iy + a_iy.
    """
    X, Y, PHI = x[0], x[1], x[2]
    for i in range(3):
        # the contracted X, Y with the box's (Rb)_i (pose_terms: they depend on φ only, which is kept)
        wx, wy, rbx, rby, _, _ = leg((X, Y, PHI, x[3], x[4], x[5], x[6], x[7], x[8]), xi, i, f)
        rho2 = q[6 + i]
        uu = intersect(sqr(wx, f), sub(rho2, sqr(wy, f), f))
        vv = intersect(sqr(wy, f), sub(rho2, uu, f))
        wx = sqr_rev(uu, wx, f)
        wy = sqr_rev(vv, wy, f)
        X = intersect(X, add(sub(wx, rbx, f), xi[2 * i], f))
        Y = intersect(Y, add(sub(wy, rby, f), xi[2 * i + 1], f))
    return X, Y, PHI


def near_type1(x, q, xi, f):
    """Whether B may be singular: a leg length that may vanish (a Type 1 singularity)."""
    return b_singular(b_diag(x, q, xi, f))


def b_singular(bd):
    """:func:`near_type1` from B's diagonal ``bd``."""
    return possibly_zero(bd[0]) | possibly_zero(bd[1]) | possibly_zero(bd[2])


def in_workspace(x, xi, f):
    """No stroke limits are modelled: every pose is reachable by some leg lengths."""
    return True


# -- tuples from arrays (the compiled backend: arrays of (lo, hi) rows) ---------------------------
def pose_tuple(a):
    return make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1])


def joint_tuple(a):
    return make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1])


def param_tuple(a):
    return (make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1]), make(a[3, 0], a[3, 1]),
            make(a[4, 0], a[4, 1]), make(a[5, 0], a[5, 1]), make(a[6, 0], a[6, 1]), make(a[7, 0], a[7, 1]),
            make(a[8, 0], a[8, 1]), make(a[9, 0], a[9, 1]), make(a[10, 0], a[10, 1]), make(a[11, 0], a[11, 1]),
            make(a[12, 0], a[12, 1]), make(a[13, 0], a[13, 1]), make(a[14, 0], a[14, 1]))


def dyn_tuple(a):
    return (make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1]), make(a[3, 0], a[3, 1]),
            make(a[4, 0], a[4, 1]), make(a[5, 0], a[5, 1]), make(a[6, 0], a[6, 1]), make(a[7, 0], a[7, 1]),
            make(a[8, 0], a[8, 1]), make(a[9, 0], a[9, 1]), make(a[10, 0], a[10, 1]))
