"""The DexTAR five-bar's interval models, written once (docs/robot-model.md; the paper's eqs. 36-39).

Two legs from the motor axes A1 = (−d/2, 0), A2 = (d/2, 0); θi = qi + δi;
elbow Ei = Ai + l_i1 (cos θi, sin θi); pose x = (x, y), the platform point
P at the distal links' junction.  With ui = x + si d/2 − l_i1 cos θi,
vi = y − l_i1 sin θi (s1 = +1, s2 = −1):

    f_i = ui² + vi² − l_i2²                                          (eq. 36)
    A_i = 2 (ui, vi)                                                  (∂f/∂x)
    B_ii = 2 l_i1 (ui sin θi − vi cos θi) = 2 l_i1 ((x + si d/2) sin θi − y cos θi)
    b_i = −2 (u̇i² + v̇i²) − 2 l_i1 q̇i² (ui cos θi + vi sin θi),
          u̇i = ẋ + l_i1 sin θi q̇i,  v̇i = ẏ − l_i1 cos θi q̇i           (FKM2, eq. 7)
    mp ẍ = Jinvᵀ (τ − ZZ q̈ − Fs sign q̇ − Off) ± εw,  Jinv = −B⁻¹A        (eq. 39)

Written against the uniform interval API of ``interval/ops.py``, bound per
backend by ``robots/equations.py`` (see ``robots/rpr3/equations.py``); the
parameter layout is ``spec.py``'s, and the dynamic parameters are read through
:func:`platform_mass`, :func:`joint_inertia`, :func:`joint_friction` and
:func:`joint_offset` only.
"""

from __future__ import annotations

# the uniform interval API: placeholders, bound per backend by robots/equations.py
add = sub = mul = div = sqr = sqrt = scale = neg = cos = sin = sign = None
intersect = hull = sqr_rev = mul_rev = point = make = possibly_zero = lo = hi = None

from ampt_cli.robots.fivebar.spec import DYN_NAMES, N_JOINT, N_POSE, PARAM_NAMES  # noqa: E402,F401 - the layout
EQUATIONS = (
    "joints", "pose_terms", "leg", "lce", "jac_x_rows", "b_diag", "jac_q_dot", "b_times", "lce_sensitivity",
    "fkm2_rhs", "ddm_acc", "ddm_acc_with", "hc4", "near_type1", "b_singular", "in_workspace", "pose_tuple", "joint_tuple", "param_tuple", "dyn_tuple",
    "platform_mass", "joint_inertia", "joint_friction", "joint_offset",
)
"""The functions a backend binds (helpers included)."""


def joints(q, xi, f):
    """The joint terms every equation below reads, computed once per joint box and parameter cell.

    ``(q1, q2, cos θ1, sin θ1, cos θ2, sin θ2, l11 cos θ1, l11 sin θ1, l21 cos θ2, l21 sin θ2, d/2, l12², l22²)``
    with θi = qi + δi: what depends on the joints and the parameters only,
    reused over every pose cell, Newton iteration and Picard inflation (the
    compiled step spent most of its time recomputing interval cosines).  The
    same operations as before, done once: the same floats.
    """
    t0 = add(q[0], xi[5], f)
    t1 = add(q[1], xi[6], f)
    c0, s0, c1, s1 = cos(t0, f), sin(t0, f), cos(t1, f), sin(t1, f)
    return (q[0], q[1], c0, s0, c1, s1, mul(xi[0], c0, f), mul(xi[0], s0, f), mul(xi[1], c1, f), mul(xi[1], s1, f),
            scale(xi[4], 0.5, f), sqr(xi[2], f), sqr(xi[3], f))


def pose_terms(x, xi, f):
    """The pose terms the equations read, once per pose box: the pose itself (the five-bar's depend on the joints)."""
    return x


def leg(x, q, xi, i, f):
    """Leg i: ``(u, v, cos θ, sin θ, l_i1, x + si d/2)``; ``q`` the joint terms of :func:`joints`."""
    px = add(x[0], q[10], f) if i == 0 else sub(x[0], q[10], f)
    u = sub(px, q[6 + 2 * i], f)
    v = sub(x[1], q[7 + 2 * i], f)
    return u, v, q[2 + 2 * i], q[3 + 2 * i], xi[i], px


def lce(x, q, xi, f):
    """f(x, q, ξ), eq. (36)."""
    return _lce_leg(x, q, xi, 0, f), _lce_leg(x, q, xi, 1, f)


def _lce_leg(x, q, xi, i, f):
    u, v, _, _, _, _ = leg(x, q, xi, i, f)
    return sub(add(sqr(u, f), sqr(v, f), f), q[11 + i], f)


def jac_x_rows(x, q, xi, f):
    """A = ∂f/∂x: row i = 2 (ui, vi)."""
    return _a_row(x, q, xi, 0, f), _a_row(x, q, xi, 1, f)


def _a_row(x, q, xi, i, f):
    u, v, _, _, _, _ = leg(x, q, xi, i, f)
    return scale(u, 2.0, f), scale(v, 2.0, f)


def _b_leg(x, c, s, l1, px, f):
    # ui sin θi − vi cos θi = (x + si d/2) sin θi − y cos θi
    return scale(mul(l1, sub(mul(px, s, f), mul(x[1], c, f), f), f), 2.0, f)


def b_diag(x, q, xi, f):
    """The diagonal of B = ∂f/∂q: 2 l_i1 (ui sin θi − vi cos θi)."""
    _, _, c0, s0, l10, px0 = leg(x, q, xi, 0, f)
    _, _, c1, s1, l11, px1 = leg(x, q, xi, 1, f)
    return _b_leg(x, c0, s0, l10, px0, f), _b_leg(x, c1, s1, l11, px1, f)


def jac_q_dot(x, q, xi, dq, f):
    """B·dq (B diagonal)."""
    return b_times(b_diag(x, q, xi, f), dq, f)


def b_times(bd, dq, f):
    """B·dq from B's diagonal ``bd`` (:func:`b_diag`): the compiled step computes ``bd`` once for its uses."""
    return mul(bd[0], dq[0], f), mul(bd[1], dq[1], f)


def lce_sensitivity(x, q, xi, dq, dxi, f):
    """B·dq + (∂f/∂ξ)·dξ over the boxes: B_ii (dq_i + dδ_i) + ∂f_i/∂l_i1 dl_i1 + ∂f_i/∂l_i2 dl_i2 + si ui dd."""
    return _sens_leg(x, q, xi, dq, dxi, 0, f), _sens_leg(x, q, xi, dq, dxi, 1, f)


def _sens_leg(x, q, xi, dq, dxi, i, f):
    u, v, c, s, l1, px = leg(x, q, xi, i, f)
    bd = _b_leg(x, c, s, l1, px, f)
    dl1 = scale(sub(add(mul(px, c, f), mul(x[1], s, f), f), l1, f), -2.0, f)  # −2 (ui cos θi + vi sin θi)
    dl2 = scale(xi[2 + i], -2.0, f)
    dd = u if i == 0 else neg(u)  # ∂fi/∂d = si ui
    t = add(mul(bd, add(dq[i], dxi[5 + i], f), f), mul(dl1, dxi[i], f), f)
    t = add(t, mul(dl2, dxi[2 + i], f), f)
    return add(t, mul(dd, dxi[4], f), f)


def fkm2_rhs(x, v, q, qd, xi, f):
    """b of FKM2 (eq. 7), A ẍ + B q̈ = b."""
    return _rhs_leg(x, v, q, qd, xi, 0, f), _rhs_leg(x, v, q, qd, xi, 1, f)


def _rhs_leg(x, v, q, qd, xi, i, f):
    _, _, c, s, l1, px = leg(x, q, xi, i, f)
    du = add(v[0], mul(mul(l1, s, f), qd[i], f), f)
    dv = sub(v[1], mul(mul(l1, c, f), qd[i], f), f)
    proj = sub(add(mul(px, c, f), mul(x[1], s, f), f), l1, f)  # ui cos θi + vi sin θi
    t = add(add(sqr(du, f), sqr(dv, f), f), mul(mul(l1, sqr(qd[i], f), f), proj, f), f)
    return scale(t, -2.0, f)


# -- the dynamic layout (DYN_NAMES): the only functions that index ``dyn`` ---------------------------
def platform_mass(dyn):
    """The platform's mass per pose coordinate (kg): mp on x and y."""
    return dyn[2], dyn[2]


def joint_inertia(dyn):
    """The joint-side inertias ZZi (kg·m²)."""
    return dyn[0], dyn[1]


def joint_friction(dyn):
    """The dry frictions Fs_i (N·m)."""
    return dyn[3], dyn[4]


def joint_offset(dyn):
    """The effort offsets Off_i (N·m)."""
    return dyn[5], dyn[6]


def ddm_acc(x, q, qd, qdd, tau, xi, dyn, eps, f):
    """ẍ = (1/mp) Jinvᵀ (τ − ZZ q̈ − Fs sign q̇ − Off) ± εw/mp, eq. (39); ``eps``: the bound per coordinate (N)."""
    return ddm_acc_with(jac_x_rows(x, q, xi, f), b_diag(x, q, xi, f), qd, qdd, tau, dyn, eps, f)


def ddm_acc_with(rows, bd, qd, qdd, tau, dyn, eps, f):
    """:func:`ddm_acc` from A's rows and B's diagonal (:func:`jac_x_rows`, :func:`b_diag`), which the compiled
    step has computed for FKM2 already."""
    g0 = div(_effort(qd, qdd, tau, dyn, 0, f), bd[0], f)
    g1 = div(_effort(qd, qdd, tau, dyn, 1, f), bd[1], f)
    mass = platform_mass(dyn)
    return _acc(rows, g0, g1, eps[0], mass[0], 0, f), _acc(rows, g0, g1, eps[1], mass[1], 1, f)


def _effort(qd, qdd, tau, dyn, i, f):
    """τ_i − ZZ_i q̈_i − Fs_i sign(q̇_i) − Off_i."""
    w = sub(tau[i], mul(joint_inertia(dyn)[i], qdd[i], f), f)
    w = sub(w, mul(joint_friction(dyn)[i], sign(qd[i]), f), f)
    return sub(w, joint_offset(dyn)[i], f)


def _acc(rows, g0, g1, e, mass, j, f):
    t = neg(add(mul(rows[0][j], g0, f), mul(rows[1][j], g1, f), f))
    return div(add(t, e, f), mass, f)


def hc4(x, q, xi, f):
    """One forward-backward pass (HC4revise) of each f_i = 0 onto the pose.

    Backward: ui² ∈ l_i2² − vi², vi² ∈ l_i2² − ui², then
    x ∈ ui − si d/2 + l_i1 cos θi and y ∈ vi + l_i1 sin θi.
    """
    X, Y = x[0], x[1]
    for i in range(2):
        u, v, c, s, l1, _ = leg((X, Y), q, xi, i, f)
        l2sq = q[11 + i]
        uu = intersect(sqr(u, f), sub(l2sq, sqr(v, f), f))
        vv = intersect(sqr(v, f), sub(l2sq, uu, f))
        u = sqr_rev(uu, u, f)
        v = sqr_rev(vv, v, f)
        half_d = scale(xi[4], 0.5 if i == 0 else -0.5, f)
        X = intersect(X, add(sub(u, half_d, f), mul(l1, c, f), f))
        Y = intersect(Y, add(v, mul(l1, s, f), f))
    return X, Y


def near_type1(x, q, xi, f):
    """Whether some B_ii may vanish (a leg possibly fully stretched or folded)."""
    return b_singular(b_diag(x, q, xi, f))


def b_singular(bd):
    """:func:`near_type1` from B's diagonal ``bd``."""
    return possibly_zero(bd[0]) | possibly_zero(bd[1])


def in_workspace(x, xi, f):
    """False where the box is certainly out of reach of a leg: |l_i1 − l_i2| <= |P − A_i| <= l_i1 + l_i2."""
    return _reach(x, xi, 0, f) & _reach(x, xi, 1, f)


def _reach(x, xi, i, f):
    dx = add(x[0], scale(xi[4], 0.5 if i == 0 else -0.5, f), f)
    dist = sqrt(add(sqr(dx, f), sqr(x[1], f), f), f)
    return lo(dist) <= hi(add(xi[i], xi[2 + i], f))


# -- tuples from arrays (the compiled backend: arrays of (lo, hi) rows) ---------------------------
def pose_tuple(a):
    return make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1])


def joint_tuple(a):
    return make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1])


def param_tuple(a):
    return (make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1]), make(a[3, 0], a[3, 1]),
            make(a[4, 0], a[4, 1]), make(a[5, 0], a[5, 1]), make(a[6, 0], a[6, 1]))


def dyn_tuple(a):
    return (make(a[0, 0], a[0, 1]), make(a[1, 0], a[1, 1]), make(a[2, 0], a[2, 1]), make(a[3, 0], a[3, 1]),
            make(a[4, 0], a[4, 1]), make(a[5, 0], a[5, 1]), make(a[6, 0], a[6, 1]))
