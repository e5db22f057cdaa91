"""Computed-force control of the 3-RPR in pose coordinates with the identified model.

At each control instant (1 kHz) the controller reads the *true* state
(x, ẋ) (a simplification, as for the five-bar: a real controller would
estimate it from its encoders) and computes, with the nominal geometry
and the identified dynamics (eq. 38 written in x, ρ̈ = Jinv ẍ + B⁻¹ b):

    a  = ẍd + Kd (ẋd − ẋ) + Kp (xd − x)
    w  = M a + h,   M = diag(m, m, I_zz) + Jinvᵀ m_a Jinv,   h = Jinvᵀ m_a B⁻¹ b
    f' = argmin |W (Jinvᵀ f' − w)|² + λ² |f'|²,   W = diag(1, 1, 1/r_p),
         λ = dls_damping·‖W Jinvᵀ‖_F/√3
    f  = clip(f' + F_s tanh(ρ̇d / v_c) + Off, −f_max, f_max)

with ρ̇d = Jinv ẋd.  W makes the moment row a force at the platform radius
r_p, so the least squares weigh N against N.  The damped solve keeps the
forces bounded near det A = 0, where Jinvᵀ loses rank: the component of w
along the uncontrolled direction is left to momentum, which is what lets
the robot cross a Type 2 singularity at speed.  Friction is compensated
from the desired leg velocity (no feedback through the stiff dry friction).
The force is held for the control period (zero-order hold).
"""

from __future__ import annotations

import numpy as np

from ampt_cli.robots.rpr3 import point as rp
from ampt_cli.simulate.rpr3_setup import Rpr3SimSettings

__all__ = ["ComputedForce"]


class ComputedForce:
    """The controller; call it with the state and the desired motion."""

    def __init__(self, xi_nom, dyn_id, s: Rpr3SimSettings, f_max: float):
        self.xi = np.asarray(xi_nom, dtype=np.float64)
        dyn = np.asarray(dyn_id, dtype=np.float64)
        self.mp = np.diag([dyn[0], dyn[0], dyn[1]])
        self.ma, self.fs, self.off = dyn[2:5], dyn[5:8], dyn[8:11]
        self.kp, self.kd = s.kp, s.kd
        self.dls = s.dls_damping
        self.v_c = s.friction_comp_velocity
        self.f_max = float(f_max)
        self.w2 = np.array([1.0, 1.0, 1.0 / float(rp.platform_radius(self.xi)) ** 2])  # diag of W²

    def __call__(self, x, v, xd, vd, ad):
        """Force command (3,) and whether it saturated."""
        xi = self.xi
        q = rp.ik(x, xi)
        Ji = rp.jinv(x, q, xi)
        qd = Ji @ v
        qdd0 = rp.joint_acceleration(x, v, np.zeros(3), q, qd, xi)  # B⁻¹ b: ρ̈ when ẍ = 0
        M = self.mp + Ji.T @ (self.ma[:, None] * Ji)
        h = Ji.T @ (self.ma * qdd0)
        a = ad + self.kd * (vd - v) + self.kp * (xd - x)
        w = M @ a + h
        JW = Ji * self.w2  # Ji W²: (Jinvᵀ)ᵀ W²
        lam2 = self.dls * self.dls * float(np.sum(Ji * JW)) / 3.0
        f = np.linalg.solve(JW @ Ji.T + lam2 * np.eye(3), JW @ w)
        f = f + self.fs * np.tanh((Ji @ vd) / self.v_c) + self.off
        sat = bool(np.any(np.abs(f) > self.f_max))
        return np.clip(f, -self.f_max, self.f_max), sat
