"""The DexTAR planar five-bar (Section IV of the paper) as a ``RobotModel``, from its equations written once.

Pose x = (x, y) m, active joints q = (q1, q2) rad, proximal angles
θi = qi + δi.  Parameters ξ = (l11, l21, l12, l22, d, delta1, delta2).  Motors
at A1 = (-d/2, 0), A2 = (+d/2, 0), s1 = +1, s2 = -1.  With
ui = x + si d/2 - l_i1 cos θi and vi = y - l_i1 sin θi (eq. 36):

    fi = ui² + vi² - l_i2²

The interval models (loop closure, A, B, FKM2, DDM-acc, HC4, ...) are the
equations of ``robots/fivebar/equations.py``: on batches of intervals through
``robots/generic.EquationsRobot`` (the numpy reference), compiled into the
robot-agnostic step of ``tracker/generic_hooks.py`` (the production path), one
source for both.  This module adds what only the five-bar has: ∂f/∂ξ, the
DDM-vel model of Appendix A (``ampt model accel``), the Type 2 field of the
plots and the point models.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval import Interval, as_interval, div, gauss_seidel, matmul, matvec, mul, scale, sign, stack
from ampt_cli.robots.fivebar import equations as eqs
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.robots.fivebar.spec import DYN_NAMES, PARAM_NAMES, SPEC
from ampt_cli.robots.generic import EquationsRobot, box_of

__all__ = ["FiveBar", "PARAM_NAMES", "DYN_NAMES"]

class FiveBar(EquationsRobot):
    """Interval models of the five-bar, satisfying ``robots.base.RobotModel``.

    Parameters
    ----------
    geometry : dict name -> (lo, hi)
        Enclosures of ξ (Table I).
    dynamics : dict name -> (lo, hi)
        Enclosures of the identified dynamic parameters (Table II).
    tau_max : (lo, hi)
        Actuator torque limit (N·m).
    working_modes : tuple of int
        Sign of B_ii per leg, for point inverse kinematics.
    nominal : dict name -> (lo, hi), optional
        Nominal geometry (point models).
    """

    EQUATIONS_MODULE = eqs
    SPEC = SPEC

    def __init__(self, geometry, dynamics, tau_max, working_modes=(1, 1), nominal=None):
        super().__init__()
        self.params = box_of(geometry, PARAM_NAMES)
        self.dyn_box = box_of(dynamics, DYN_NAMES)
        self.zz_box = self.dyn_part(self.eq.joint_inertia)
        self.mp_box = self.dyn_part(self.eq.platform_mass)[0]
        self.fs_box = self.dyn_part(self.eq.joint_friction)
        self.off_box = self.dyn_part(self.eq.joint_offset)
        self.zz = 0.5 * (self.zz_box.lo + self.zz_box.hi)
        self.dyn_point = 0.5 * (self.dyn_box.lo + self.dyn_box.hi)
        self.tau_max = float(tau_max[1])
        self.working_modes = tuple(int(w) for w in working_modes)
        nominal = nominal or {n: (0.5 * (a + b), 0.5 * (a + b)) for n, (a, b) in geometry.items()}
        self.nominal = np.array([0.5 * (nominal[n][0] + nominal[n][1]) for n in PARAM_NAMES])

    @classmethod
    def from_settings(cls, robot) -> "FiveBar":
        """Build from ``config.schema.RobotSettings``."""
        return cls(robot.geometry, robot.dynamics, robot.tau_max, robot.working_modes, robot.nominal)

    # -- what only the five-bar has (numpy, on the equations' legs) -----------------------------------
    def _legs(self, x, q, xi):
        """ui, vi, cos θi, sin θi, l_i1 and x + si d/2 per leg, each ``(..., 2)`` (``equations.leg``)."""
        xt, qt, xit = self._args(x, q, xi)
        legs = [self.eq.leg(xt, qt, xit, i, None) for i in range(2)]
        return tuple(stack([legs[0][k], legs[1][k]], axis=-1) for k in range(6))

    def _bd(self, x, q, xi) -> Interval:
        """The diagonal of B, ``(..., 2)`` (``equations.b_diag``)."""
        return self._vec(self.eq.b_diag(*self._args(x, q, xi), None))

    def jac_params(self, x, q, xi) -> Interval:
        """∂f/∂ξ, ``(..., 2, 7)``: l_i1, l_i2, d and δi enter leg i only."""
        xi = as_interval(xi)
        u, v, c, s, l1, px = self._legs(x, q, xi)
        bd = self._bd(x, q, xi)
        # ∂f/∂l_i1 = -2 (ui cos θi + vi sin θi) = -2 ((x + si d/2) cos θi + y sin θi - l_i1)
        y = as_interval(x)[..., 1:2]
        dl1 = scale(mul(px, c) + mul(y, s) - l1, -2.0)
        dl2 = scale(xi[..., 2:4], -2.0)
        dd = stack([u[..., 0], -u[..., 1]])  # ∂fi/∂d = si ui
        zero = Interval._unsafe(np.zeros(dd.shape[:-1]), np.zeros(dd.shape[:-1]))
        row1 = [dl1[..., 0], zero, dl2[..., 0], zero, dd[..., 0], bd[..., 0], zero]
        row2 = [zero, dl1[..., 1], zero, dl2[..., 1], dd[..., 1], zero, bd[..., 1]]
        return stack([stack(row1), stack(row2)], axis=-2)

    def ddm_vel(self, x, v, q, qd, tau, xi, platform_force, guess: float = 1e4) -> Interval:
        """ẍ with q̈ eliminated through FKM2 (Appendix A)::

            (mp I + Jinvᵀ ZZ Jinv) ẍ = Jinvᵀ (τ - ZZ B⁻¹ b - Fs sign q̇ - Off) ± εw

        solved by preconditioned Gauss-Seidel inside ``±guess`` m/s².
        """
        a = self.jac_x(x, q, xi)
        bd = self._bd(x, q, xi)
        b = self.fkm2_rhs(x, v, q, qd, xi)
        jinv = -div(a, bd[..., :, None])  # (..., i, j) = -A_ij / B_ii
        w = as_interval(tau) - mul(self.zz_box, div(b, bd)) - mul(self.fs_box, sign(qd)) - self.off_box
        jt = jinv.swapaxes(-1, -2)
        rhs = matvec(jt, w) + Interval(-platform_force, platform_force)
        zz_jinv = mul(self.zz_box[..., :, None], jinv)
        mass = matmul(jt, zz_jinv)
        eye = np.eye(2)
        mass = mass + Interval._unsafe(eye * self.mp_box.lo, eye * self.mp_box.hi)
        box = Interval(np.full(rhs.shape, -guess), np.full(rhs.shape, guess))
        for _ in range(4):
            box = gauss_seidel(mass, rhs, box)
        return box

    def platform_bounds(self, force: float, moment: float) -> list[float]:
        """The platform-side bound of each pose coordinate: the force (N) on x and y."""
        return [force, force]

    # -- point models (floats; robots/fivebar/point.py) -------------------
    def fk_point(self, q, xi, mode):
        return fp.fk(q, xi, mode)

    def mode_gap_point(self, q, xi):
        """Half the distance of the two assembly solutions (m), ``(...)``; 0 past the fold (no solution)."""
        d = 0.5 * np.linalg.norm(fp.fk(q, xi, 1) - fp.fk(q, xi, -1), axis=-1)
        return np.where(np.isfinite(d), d, 0.0)

    def ik_point(self, x, xi, working=None):
        return fp.ik(x, xi, self.working_modes if working is None else working)

    def idm_point(self, x, acc, q, qd, qdd, xi):
        return fp.idm(x, acc, q, qd, qdd, self.dyn_point, xi)

    def type2_field(self, gx, gy, rest=()):
        """sin of the angle between the distal links over a grid (NaN where
        unreachable), nominal geometry: its zero contour is the Type 2 locus.
        ``rest``: the pose coordinates after x, y (the five-bar has none)."""
        pts = np.stack([np.asarray(gx, float), np.asarray(gy, float)], axis=-1)
        with np.errstate(all="ignore"):
            q = fp.ik(pts, self.nominal, self.working_modes)
            return fp.sin_distal(pts, q, self.nominal)

