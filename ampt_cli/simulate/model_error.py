"""How far the identified model (eq. 39) is from the simulated truth.

Along the true motion (true geometry ξ, true x, ẋ, ẍ, q, q̇, q̈, the torque
command τ as logged) and with the *identified* dynamic parameters, the
residual of the DDM-acc model is

    r = mp ẍ − Jinvᵀ (τ − ZZ q̈ − Fs·sgn(q̇) − Off)        (N)

and the joint-torque error that explains it is e_τ = Jinv⁻ᵀ r (N·m), i.e.
e_τ = mp J ᵀ ẍ + ZZ q̈ + Fs sgn(q̇) + Off − τ.

sgn is the model's sign, taken as the set [−1, 1] where |q̇i| is not larger
than ``velocity_tolerance`` (the encoder's velocity resolution εq/ts: the
tracker cannot tell the sign there either).  Each figure below is the
smallest over the admissible signs, instant by instant: per joint for e_τ
(max(0, |e0,i| − Fs,i) for a free sign), for |r·n| and for |r| (a 2-D
box-constrained least squares).

Reported (all maxima over the controller instants):

* ``torque_percent``: max |e_τ,i| / τmax · 100 where |sin φ| > 0.2 (away
  from the Type 2 locus): the smallest ετ (% of τmax) covering the model
  error there;
* ``uncontrolled_force``: max |r·n| (N) where |sin φ| <= 0.2, n the unit
  right singular vector of A of its smallest singular value (A n = 0 at
  the singularity: the direction the actuators cannot push; away from it,
  the direction they push least);
* ``max_residual``: max |r| (N) over all instants.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.robots.fivebar import point as fp

__all__ = ["SIN_SPLIT", "residuals", "model_error"]

SIN_SPLIT = 0.2


def _min_norm(r0: np.ndarray, K: np.ndarray, free: np.ndarray) -> np.ndarray:
    """min over s in [−1, 1]^free of |r0 + Σ K_i s_i| (one instant; K rows are the K_i)."""
    idx = [i for i in range(len(free)) if free[i]]
    if not idx:
        return r0

    def best_1d(base, k):
        kk = float(k @ k)
        t = 0.0 if kk == 0.0 else min(1.0, max(-1.0, -float(k @ base) / kk))
        return base + t * k

    if len(idx) == 1:
        return best_1d(r0, K[idx[0]])
    G = K @ K.T
    with np.errstate(all="ignore"):
        t = np.linalg.solve(G, -(K @ r0)) if abs(np.linalg.det(G)) > 1e-300 else np.array([np.inf, np.inf])
    if np.all(np.abs(t) <= 1.0):
        return r0 + t @ K
    cands = [best_1d(r0 + sgn * K[j], K[1 - j]) for j in (0, 1) for sgn in (-1.0, 1.0)]
    return min(cands, key=lambda c: float(c @ c))


def residuals(x, acc, q, qd, qdd, tau, xi, dyn, velocity_tolerance: float):
    """Per-instant residuals, each minimised over the admissible signs.

    Returns
    -------
    r : (N, 2) residual of smallest norm (N)
    e_tau : (N, 2) joint-torque error, |e_tau,i| smallest per joint (N·m)
    along : (N,) smallest |r·n| (N)
    sin : (N,) sin φ of the distal links
    """
    x, acc, q, qd, qdd, tau = (np.asarray(a, dtype=np.float64) for a in (x, acc, q, qd, qdd, tau))
    dyn = np.asarray(dyn, dtype=np.float64)
    zz, mp, fs, off = dyn[0:2], dyn[2], dyn[3:5], dyn[5:7]
    Ji = fp.jinv(x, q, xi)
    free = ~(np.abs(qd) > velocity_tolerance)
    sgn = np.where(free, 0.0, np.sign(qd))
    base = tau - zz * qdd - off - fs * sgn  # torque left for the platform, free signs at 0
    r0 = mp * acc - np.einsum("...ki,...k->...i", Ji, base)
    JiT = np.swapaxes(Ji, -1, -2)
    with np.errstate(all="ignore"):
        g = np.linalg.solve(JiT, (mp * acc)[..., None])[..., 0]  # mp Jᵀ ẍ
    e0 = g - base
    e_tau = np.where(free, np.sign(e0) * np.maximum(np.abs(e0) - fs, 0.0), e0)
    n = fp.null_direction(x, q, xi)
    c0 = np.einsum("...i,...i->...", r0, n)
    c = np.abs(np.einsum("...ki,...i->...k", Ji, n)) * fs  # sensitivity of r·n to each sign
    along = np.maximum(np.abs(c0) - np.sum(np.where(free, c, 0.0), axis=-1), 0.0)
    r = r0.copy()
    for k in np.nonzero(np.any(free, axis=-1))[0]:
        r[k] = _min_norm(r0[k], fs[:, None] * Ji[k], free[k])
    sin = fp.sin_distal(x, q, xi)
    return r, e_tau, along, sin


def model_error(x, acc, q, qd, qdd, tau, xi, dyn, tau_max: float, velocity_tolerance: float,
                sin_split: float = SIN_SPLIT) -> dict:
    """The figures (a), (b), (c) of the module docstring, as a JSON-ready dict."""
    r, e_tau, along, sin = residuals(x, acc, q, qd, qdd, tau, xi, dyn, velocity_tolerance)
    away = np.abs(sin) > sin_split
    near = ~away
    rn = np.hypot(r[..., 0], r[..., 1])
    pct = float(np.max(np.abs(e_tau[away])) / tau_max * 100.0) if np.any(away) else None
    unc = float(np.max(along[near])) if np.any(near) else None
    return {
        "torque_percent": pct,
        "uncontrolled_force": unc,
        "max_residual": float(np.max(rn)) if rn.size else None,
        "sin_split": float(sin_split),
        "velocity_tolerance": float(velocity_tolerance),
        "instants_away": int(np.count_nonzero(away)),
        "instants_near": int(np.count_nonzero(near)),
    }
