"""The interface between the tracker and a robot model.

The tracker is generic: everything robot-specific goes through the
:class:`RobotModel` protocol below, over batches of interval boxes.  Shapes
use ``n`` = pose dimension, ``m`` = number of active joints, ``p`` = number
of geometric parameters ξ; ``...`` are batch axes (runs, cells).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from ampt_cli.interval import Interval

__all__ = ["RobotModel", "pose_names", "pose_scale", "pose_units", "joint_unit", "effort_unit"]


@runtime_checkable
class RobotModel(Protocol):
    """What a parallel robot provides to the tracker.

    Attributes
    ----------
    n_pose, n_joint : int
        Dimensions of x and q.
    param_names : tuple of str
        Names of the geometric parameters ξ, in their array order.
    params : Interval (p,)
        The geometric parameter box (Table I for the DexTAR).
    tau_max : float
        Largest torque magnitude of the actuators (N·m).
    zz : ndarray (m,)
        Joint-side inertias, for reporting the torque-equivalent of the
        joint-acceleration error.
    """

    n_pose: int
    n_joint: int
    param_names: tuple[str, ...]
    params: Interval
    tau_max: float
    zz: np.ndarray

    # -- interval models (Section II of the paper) ----------------------
    def lce(self, x: Interval, q: Interval, xi: Interval) -> Interval:
        """Loop-closure equations f(x, q, ξ), eq. (5) / (36): ``(..., n)``."""

    def jac_x(self, x: Interval, q: Interval, xi: Interval) -> Interval:
        """A = ∂f/∂x, ``(..., n, n)`` (eq. 6)."""

    def jac_q(self, x: Interval, q: Interval, xi: Interval) -> Interval:
        """B = ∂f/∂q, ``(..., n, m)`` (eq. 6)."""

    def jac_q_dot(self, x: Interval, q: Interval, xi: Interval, dq: Interval) -> Interval:
        """B·dq, ``(..., n)`` (robots with a sparse B do it cheaper than a matvec)."""

    def lce_sensitivity(self, x: Interval, q: Interval, xi: Interval, dq: Interval, dxi: Interval) -> Interval:
        """B·dq + (∂f/∂ξ)·dξ over the boxes, ``(..., n)`` (the centred form's linear terms)."""

    def fkm2_rhs(self, x: Interval, v: Interval, q: Interval, qd: Interval, xi: Interval) -> Interval:
        """b of FKM2, A ẍ + B q̈ = b (eq. 7): ``(..., n)``."""

    def ddm_acc(
        self, x: Interval, q: Interval, qd: Interval, qdd: Interval, tau: Interval, xi: Interval, platform_force: float
    ) -> Interval:
        """ẍ from the direct dynamic model that stays finite at Type 2 singularities (eq. 39)."""

    def hc4_lce(self, x: Interval, q: Interval, xi: Interval) -> Interval:
        """Forward-backward contraction of the pose box with f = 0 (HC4revise)."""

    def assembly_mode(self, x: Interval, q: Interval, xi: Interval) -> np.ndarray:
        """Sign of det A over each box: +1, -1, or 0 when its enclosure contains 0."""

    def near_type1(self, x: Interval, q: Interval, xi: Interval) -> np.ndarray:
        """True where B's enclosure contains a singular matrix (Type 1 proximity)."""

    def in_workspace(self, x: Interval, xi: Interval) -> np.ndarray:
        """False where the pose box lies certainly outside the reachable workspace."""

    # -- point (float) models, used by the simulator and the baselines ----
    def fk_point(self, q: np.ndarray, xi: np.ndarray, mode: int) -> np.ndarray:
        """Closed-form forward kinematics in assembly mode ``mode``."""

    def ik_point(self, x: np.ndarray, xi: np.ndarray, working: tuple[int, ...]) -> np.ndarray:
        """Inverse kinematics for the leg working modes ``working``."""

    def idm_point(
        self, x: np.ndarray, acc: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, xi: np.ndarray
    ) -> np.ndarray:
        """Inverse dynamic model (eq. 38): joint torques of a point motion."""


# -- optional attributes, with the five-bar's values as defaults ------------------------------------
# A robot may also give ``pose_names`` (step-table columns), ``pose_scale`` (m per unit of each pose
# coordinate, for widths), ``pose_units``, ``joint_unit``, ``effort_unit`` and
# ``platform_bounds(force, moment)``; the functions below read them for the reports.
# Optional analysis members, which the tracker never calls (the five-bar has them, the 3-RPR not):
# ``jac_params(x, q, xi)`` (∂f/∂ξ, ``(..., n, p)``; the contraction's centred form uses
# ``lce_sensitivity``) and ``ddm_vel(x, v, q, qd, tau, xi, platform_force)`` (ẍ with q̈ eliminated
# through FKM2, Appendix A; ``ampt model accel`` reports it where a robot has it).


def pose_names(robot) -> tuple[str, ...]:
    """The names of the pose coordinates in the step table (``robot.pose_names``; default x, y)."""
    return tuple(getattr(robot, "pose_names", ("x", "y")))


def pose_scale(robot) -> np.ndarray:
    """m per unit of each pose coordinate (``robot.pose_scale``; 1 for every coordinate by default)."""
    s = getattr(robot, "pose_scale", None)
    return np.ones(robot.n_pose) if s is None else np.asarray(s, dtype=np.float64)


def pose_units(robot) -> tuple[str, ...]:
    """The unit of each pose coordinate (``robot.pose_units``; m for every one by default)."""
    return tuple(getattr(robot, "pose_units", ("m",) * robot.n_pose))


def joint_unit(robot) -> str:
    """The unit of the actuated joints (``robot.joint_unit``; rad by default)."""
    return str(getattr(robot, "joint_unit", "rad"))


def effort_unit(robot) -> str:
    """The unit of the actuator efforts (``robot.effort_unit``; N·m by default)."""
    return str(getattr(robot, "effort_unit", "N·m"))
