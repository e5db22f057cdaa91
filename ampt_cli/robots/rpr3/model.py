"""The planar 3-RPR (three actuated prismatic legs) as a ``RobotModel``, from its equations written once.

Equations: ``robots/rpr3/equations.py`` (docs/robot-model.md, "3-RPR");
numpy side: ``robots/generic.EquationsRobot``; compiled step:
``tracker/generic_hooks.py``.  Pose x = (x, y, φ) (m, m, rad), joints = the
three leg lengths as read (m), forces in N.  The assembly mode certified is
the aspect, sign(det A).
"""

from __future__ import annotations

import numpy as np

from ampt_cli.robots.generic import EquationsRobot, box_of
from ampt_cli.robots.rpr3 import equations as eqs
from ampt_cli.robots.rpr3 import point as rp
from ampt_cli.robots.rpr3.spec import DYN_NAMES, PARAM_NAMES, SPEC

__all__ = ["RPR3", "PARAM_NAMES", "DYN_NAMES"]


class RPR3(EquationsRobot):
    """Interval models of the planar 3-RPR, satisfying ``robots.base.RobotModel``.

    Parameters
    ----------
    geometry, nominal : dict name -> (lo, hi)
        Enclosures of ξ (:data:`PARAM_NAMES`) and of its nominal values.
    dynamics : dict name -> (lo, hi)
        Enclosures of :data:`DYN_NAMES`.
    tau_max : (lo, hi)
        The actuator force limit (N).
    """

    EQUATIONS_MODULE = eqs
    SPEC = SPEC

    def __init__(self, geometry, dynamics, tau_max, nominal=None, working_modes=()):
        super().__init__()
        self.params = box_of(geometry, PARAM_NAMES)
        self.dyn_box = box_of(dynamics, DYN_NAMES)
        self.tau_max = float(tau_max[1])
        ma = self.dyn_part(self.eq.joint_inertia)  # the joint-side inertias: moving masses
        self.zz = 0.5 * (ma.lo + ma.hi)
        self.dyn_point = 0.5 * (self.dyn_box.lo + self.dyn_box.hi)
        nominal = nominal or {n: (0.5 * (a + b), 0.5 * (a + b)) for n, (a, b) in geometry.items()}
        self.nominal = np.array([0.5 * (nominal[n][0] + nominal[n][1]) for n in PARAM_NAMES])
        self.working_modes = tuple(working_modes)
        b = self.nominal[6:12].reshape(3, 2)
        # a rotation dφ moves the platform points by |b| dφ: widths in φ weigh the mean platform radius (m/rad)
        self.pose_scale = np.array([1.0, 1.0, float(np.mean(np.hypot(b[:, 0], b[:, 1])))])

    @classmethod
    def from_settings(cls, robot) -> "RPR3":
        """Build from ``config.schema.RobotSettings``."""
        return cls(robot.geometry, robot.dynamics, robot.tau_max, robot.nominal, robot.working_modes)

    def platform_bounds(self, force: float, moment: float) -> list[float]:
        """The platform-side bound of each pose coordinate: force (N) on x, y; moment (N·m) on φ."""
        return [force, force, moment]

    def type2_field(self, gx, gy, rest=(-0.785398,)):
        """Normalised det A over a grid of (x, y) at the orientation ``rest[0]`` (rad), nominal geometry.

        Its zero contour is the Type 2 locus at that orientation (a conic).
        """
        return rp.type2_field(gx, gy, float(rest[0]), self.nominal)

    # -- point models (robots/rpr3/point.py) ----------------------------------------------------------
    def fk_point(self, q, xi, mode, near=None):
        return rp.fk_mode(q, xi, mode, near)

    def ik_point(self, x, xi, working=None):
        return rp.ik(x, xi)

    def idm_point(self, x, acc, q, qd, qdd, xi):
        return rp.idm(x, acc, q, qd, qdd, self.dyn_point, xi)
