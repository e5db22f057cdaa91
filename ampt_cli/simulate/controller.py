"""Computed-torque control in pose coordinates with the identified model.

At each control instant (1 kHz) the controller reads the *true* state
(x, ẋ) of the simulated robot (a simplification: a real controller would
estimate it from its encoders; it keeps the simulated assembly mode out of
the controller's hands) and computes, with the nominal geometry and the
identified dynamic parameters (the model of eq. 38 written in x):

    a = ẍd + Kd (ẋd − ẋ) + Kp (xd − x)
    w = M(x) a + h(x, ẋ),   M = mp I + Jinvᵀ ZZ Jinv,   h = Jinvᵀ ZZ B⁻¹ b
    τ' = argmin |Jinvᵀ τ' − w|² + λ² |τ'|²,   λ = dls_damping·‖Jinv‖_F/√2
    τ  = clip(τ' + Fs tanh(q̇d / ωc) + Off, −τmax, τmax)

with q̇d = Jinv ẋd.  The damped least-squares solve keeps the torques
bounded near det A = 0, where Jinvᵀ loses rank: the component of w along
the uncontrolled direction is then left to momentum.  Friction is
compensated from the desired joint velocity (no feedback through the
stiff dry-friction term).  The torque is held for the whole control
period (zero-order hold).
"""

from __future__ import annotations

import numpy as np

from ampt_cli.robots.fivebar import point as fp
from ampt_cli.simulate.settings import SimSettings

__all__ = ["ComputedTorque"]


class ComputedTorque:
    """The controller; call it with the state and the desired motion."""

    def __init__(self, xi_nom, dyn_id, working, s: SimSettings, tau_max: float):
        self.xi = np.asarray(xi_nom, dtype=np.float64)
        dyn = np.asarray(dyn_id, dtype=np.float64)
        self.zz, self.mp, self.fs, self.off = dyn[0:2], float(dyn[2]), dyn[3:5], dyn[5:7]
        self.working = tuple(working)
        self.kp, self.kd = s.kp, s.kd
        self.dls = s.dls_damping
        self.omega_c = s.friction_comp_omega
        self.tau_max = float(tau_max)

    def __call__(self, x, v, xd, vd, ad):
        """Torque command (2,) and whether it saturated."""
        xi = self.xi
        q = fp.ik(x, xi, self.working)
        Ji = fp.jinv(x, q, xi)
        qd = Ji @ v
        qdd0 = fp.rhs_b(x, v, q, qd, xi) / fp.b_diag(x, q, xi)
        M = self.mp * np.eye(2) + Ji.T @ (self.zz[:, None] * Ji)
        h = Ji.T @ (self.zz * qdd0)
        a = ad + self.kd * (vd - v) + self.kp * (xd - x)
        w = M @ a + h
        lam2 = self.dls * self.dls * float(np.sum(Ji * Ji)) / 2.0
        tau_p = np.linalg.solve(Ji @ Ji.T + lam2 * np.eye(2), Ji @ w)
        qd_des = Ji @ vd
        tau = tau_p + self.fs * np.tanh(qd_des / self.omega_c) + self.off
        sat = bool(np.any(np.abs(tau) > self.tau_max))
        return np.clip(tau, -self.tau_max, self.tau_max), sat
