"""How far the identified 3-RPR model (eq. 39) is from the simulated truth.

Along the true motion (true geometry ξ, true x, ẋ, ẍ, q, q̇, q̈, the force
command f as logged) and with the *identified* dynamic parameters, the
residual wrench of the DDM is

    r = M ẍ − Jinvᵀ (f − m_a q̈ − F_s·sgn(q̇) − Off),   M = diag(m, m, I_zz)   (N, N, N·m)

and the actuator-force error that explains it is e_f = Jinv⁻ᵀ r (N), i.e.
e_f = Jinv⁻ᵀ M ẍ + m_a q̈ + F_s sgn(q̇) + Off − f.

sgn is the model's sign, taken as the set [−1, 1] where |q̇i| is not larger
than ``velocity_tolerance`` (the encoder's velocity resolution εq/ts: the
tracker cannot tell the sign there either).  Each figure below is the
smallest over the admissible signs, instant by instant: per leg for e_f,
for |r·n|, and for r (bounded least squares in the weighted norm
|r_x|² + |r_y|² + (r_φ/r_p)², r_p the platform radius).

Reported (maxima over the controller instants), ``d`` = the normalised
det A of :func:`ampt_cli.robots.rpr3.point.det_A_normalised`:

* ``force_percent``: max |e_f,i| / f_max · 100 where |d| > ``split`` (away
  from the Type 2 locus): the smallest ετ (% of f_max) covering the model
  error there;
* ``uncontrolled_force``: max |r·n| (N) where |d| <= ``split``, n the unit
  twist of A's smallest singular value (:func:`~ampt_cli.robots.rpr3.point.null_direction`:
  A n = 0 at the singularity, the motion the actuators cannot resist);
* ``platform_force``, ``platform_moment``: max |(r_x, r_y)| (N) and
  max |r_φ| (N·m): the platform-side bound (force, moment) that covers the
  model error everywhere;
* ``max_residual``: max of the weighted norm of r (N).

When the truth's leg wrench L is given (:func:`ampt_cli.simulate.rpr3_dynamics.leg_wrench`:
the rotation of the legs and the rods' transverse motion, which the
identified model leaves out), also:

* ``leg_force``, ``leg_moment``: max |(L_x, L_y)| (N) and max |L_φ| (N·m);
* ``actuator_percent``: ``force_percent`` of the residual without L,
  r + L (what is left for ετ when a platform-side bound covers L: the
  viscous friction and the smooth dry friction's departure from sign).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

from ampt_cli.robots.rpr3 import point as rp

__all__ = ["SPLIT", "residuals", "model_error"]

SPLIT = 0.1
"""|normalised det A| separating "near" the Type 2 locus from "away" (ends of a path are at >= 0.15)."""


def residuals(x, acc, q, qd, qdd, f, xi, dyn, velocity_tolerance: float, extra_wrench=None):
    """Per-instant residuals, each minimised over the admissible signs.

    ``extra_wrench`` (N, N, N·m), if given, is added to M ẍ (the leg wrench L
    for ``actuator_percent``).

    Returns
    -------
    r : (N, 3) residual wrench of smallest weighted norm (N, N, N·m)
    e_f : (N, 3) actuator-force error, |e_f,i| smallest per leg (N)
    along : (N,) smallest |r·n| (N)
    d : (N,) normalised det A
    """
    x, acc, q, qd, qdd, f = (np.asarray(a, dtype=np.float64) for a in (x, acc, q, qd, qdd, f))
    dyn = np.asarray(dyn, dtype=np.float64)
    mp = np.array([dyn[0], dyn[0], dyn[1]])
    ma, fs, off = dyn[2:5], dyn[5:8], dyn[8:11]
    Ji = rp.jinv(x, q, xi)
    free = ~(np.abs(qd) > velocity_tolerance)
    sgn = np.where(free, 0.0, np.sign(qd))
    base = f - ma * qdd - off - fs * sgn  # force left for the platform, free signs at 0
    wrench = mp * acc if extra_wrench is None else mp * acc + np.asarray(extra_wrench, dtype=np.float64)
    r0 = wrench - np.einsum("...ki,...k->...i", Ji, base)
    JiT = np.swapaxes(Ji, -1, -2)
    with np.errstate(all="ignore"):
        g = np.linalg.solve(JiT, wrench[..., None])[..., 0]  # Jinv⁻ᵀ M ẍ
    e0 = g - base
    e_f = np.where(free, np.sign(e0) * np.maximum(np.abs(e0) - fs, 0.0), e0)
    n = rp.null_direction(x, q, xi)
    c0 = np.einsum("...i,...i->...", r0, n)
    c = np.abs(np.einsum("...ki,...i->...k", Ji, n)) * fs  # sensitivity of r·n to each sign
    along = np.maximum(np.abs(c0) - np.sum(np.where(free, c, 0.0), axis=-1), 0.0)
    wt = np.array([1.0, 1.0, 1.0 / float(rp.platform_radius(xi))])
    r = r0.copy()
    for k in np.nonzero(np.any(free, axis=-1))[0]:
        K = JiT[k][:, free[k]] * fs[free[k]]  # r(s) = r0 + K s
        sol = lsq_linear(wt[:, None] * K, -wt * r0[k], bounds=(-1.0, 1.0), method="bvls")
        r[k] = r0[k] + K @ sol.x
    return r, e_f, along, rp.det_A_normalised(x, q, xi)


def model_error(x, acc, q, qd, qdd, f, xi, dyn, f_max: float, velocity_tolerance: float,
                split: float = SPLIT, leg=None) -> dict:
    """The figures of the module docstring, as a JSON-ready dict (``leg``: the leg wrench L, optional)."""
    r, e_f, along, d = residuals(x, acc, q, qd, qdd, f, xi, dyn, velocity_tolerance)
    away = np.abs(d) > split
    near = ~away
    wt = np.array([1.0, 1.0, 1.0 / float(rp.platform_radius(xi))])
    rn = np.sqrt(np.sum((r * wt) ** 2, axis=-1))
    extra = {}
    if leg is not None:
        leg = np.asarray(leg, dtype=np.float64)
        e_act = residuals(x, acc, q, qd, qdd, f, xi, dyn, velocity_tolerance, extra_wrench=leg)[1]
        extra = {
            "actuator_percent": float(np.max(np.abs(e_act[away])) / f_max * 100.0) if np.any(away) else None,
            "leg_force": float(np.max(np.hypot(leg[:, 0], leg[:, 1]))) if len(leg) else None,
            "leg_moment": float(np.max(np.abs(leg[:, 2]))) if len(leg) else None,
        }
    return {
        "force_percent": float(np.max(np.abs(e_f[away])) / f_max * 100.0) if np.any(away) else None,
        "uncontrolled_force": float(np.max(along[near])) if np.any(near) else None,
        "platform_force": float(np.max(np.hypot(r[:, 0], r[:, 1]))) if len(r) else None,
        "platform_moment": float(np.max(np.abs(r[:, 2]))) if len(r) else None,
        "max_residual": float(np.max(rn)) if len(rn) else None,
        "split": float(split),
        "velocity_tolerance": float(velocity_tolerance),
        "instants_away": int(np.count_nonzero(away)),
        "instants_near": int(np.count_nonzero(near)),
        **extra,
    }
