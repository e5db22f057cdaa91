"""A robot model from equations written once: the numpy side of the ``RobotModel`` protocol.

:class:`EquationsRobot` evaluates a robot's equations module
(``robots/equations.py``) on batches of intervals, component by component
(the equations take and return tuples of intervals; the batch and cell axes
broadcast), and stacks the results into the ``(..., n)`` / ``(..., n, n)``
arrays the generic tracker (``tracker/step.py``, ``tracker/contraction.py``)
expects.  Its ``compiled_hooks`` are the same equations compiled into the
robot-agnostic step of ``tracker/generic_hooks.py``.  A subclass gives the
parameter boxes, the platform-side bounds and the point models.
"""

from __future__ import annotations

import numpy as np

from ampt_cli.interval import Interval, as_interval, det2, det3, stack

__all__ = ["EquationsRobot", "box_of"]


def box_of(bounds: dict, names) -> Interval:
    """The interval vector of ``bounds[name] = (lo, hi)`` in the order ``names``."""
    lo = np.array([bounds[n][0] for n in names], dtype=np.float64)
    hi = np.array([bounds[n][1] for n in names], dtype=np.float64)
    return Interval(lo, hi)


def _split(a, k: int) -> tuple:
    a = as_interval(a)
    return tuple(a[..., i] for i in range(k))


class EquationsRobot:
    """The protocol methods of ``robots.base.RobotModel`` over an equations module ``EQUATIONS_MODULE``.

    ``SPEC`` (``robots/spec.RobotSpec``) gives the names and units of the
    pose, joints and efforts (``pose_names``, ``pose_units``, ``joint_unit``,
    ``effort_unit``).
    """

    EQUATIONS_MODULE = None  # set by the subclass
    SPEC = None  # set by the subclass: its robots/<name>/spec.py SPEC

    def __init__(self):
        from ampt_cli.robots.equations import bind

        self.eq = bind(self.EQUATIONS_MODULE, "numpy")
        self.n_pose = self.EQUATIONS_MODULE.N_POSE
        self.n_joint = self.EQUATIONS_MODULE.N_JOINT
        self.param_names = self.EQUATIONS_MODULE.PARAM_NAMES
        self._p = len(self.param_names)
        if self.SPEC is not None:
            self.pose_names = tuple(self.SPEC.pose_names)
            self.pose_units = tuple(self.SPEC.pose_units)
            self.joint_unit = self.SPEC.joint_unit
            self.effort_unit = self.SPEC.effort_unit

    # -- batches <-> tuples --------------------------------------------------------------
    def _args(self, x, q, xi):
        """Pose terms (``pose_terms``), joint terms (``joints``), each computed once per call, and parameter tuples."""
        xit = _split(xi, self._p)
        return (self.eq.pose_terms(_split(x, self.n_pose), xit, None), self.eq.joints(_split(q, self.n_joint), xit, None),
                xit)

    @staticmethod
    def _vec(t) -> Interval:
        return stack(list(t), axis=-1)

    def _dyn(self):
        return tuple(self.dyn_box[..., i] for i in range(self.dyn_box.shape[-1]))

    def dyn_part(self, accessor) -> Interval:
        """The dynamic parameters an equations accessor picks (``joint_inertia``, ``platform_mass``, ...), stacked."""
        return self._vec(accessor(self._dyn()))

    # -- interval models ---------------------------------------------------------------------
    def lce(self, x, q, xi) -> Interval:
        return self._vec(self.eq.lce(*self._args(x, q, xi), None))

    def jac_x(self, x, q, xi) -> Interval:
        rows = self.eq.jac_x_rows(*self._args(x, q, xi), None)
        return stack([stack(list(r), axis=-1) for r in rows], axis=-2)

    def jac_q(self, x, q, xi) -> Interval:
        xt, qt, xit = self._args(x, q, xi)
        bd = self.eq.b_diag(xt, qt, xit, None)
        zero = Interval._unsafe(np.zeros(np.shape(bd[0].lo)), np.zeros(np.shape(bd[0].lo)))
        k = self.n_joint
        return stack([stack([bd[i] if i == j else zero for j in range(k)], axis=-1) for i in range(k)], axis=-2)

    def jac_q_dot(self, x, q, xi, dq) -> Interval:
        xt, qt, xit = self._args(x, q, xi)
        return self._vec(self.eq.jac_q_dot(xt, qt, xit, _split(dq, self.n_joint), None))

    def lce_sensitivity(self, x, q, xi, dq, dxi) -> Interval:
        xt, qt, xit = self._args(x, q, xi)
        return self._vec(self.eq.lce_sensitivity(xt, qt, xit, _split(dq, self.n_joint), _split(dxi, self._p), None))

    def fkm2_rhs(self, x, v, q, qd, xi) -> Interval:
        xt, qt, xit = self._args(x, q, xi)
        return self._vec(self.eq.fkm2_rhs(xt, _split(v, self.n_pose), qt, _split(qd, self.n_joint), xit, None))

    def ddm_acc(self, x, q, qd, qdd, tau, xi, platform_force) -> Interval:
        """ẍ from the direct dynamic model; ``platform_force``: the bound of each coordinate (``(..., n)``)."""
        xt, qt, xit = self._args(x, q, xi)
        e = np.asarray(platform_force, dtype=np.float64)
        if e.ndim == 0 or e.shape[-1] != self.n_pose:  # one bound for every coordinate
            e = np.repeat(e[..., None] if e.ndim else e.reshape(1), self.n_pose, axis=-1)
        eps = tuple(Interval._unsafe(-e[..., i], e[..., i].copy()) for i in range(self.n_pose))
        m = self.n_joint
        return self._vec(self.eq.ddm_acc(xt, qt, _split(qd, m), _split(qdd, m), _split(tau, m), xit, self._dyn(), eps,
                                         None))

    def hc4_lce(self, x, q, xi) -> Interval:
        out = self._vec(self.eq.hc4(*self._args(x, q, xi), None))
        dead = np.any(np.isnan(out.lo), axis=-1)
        out.lo[dead] = np.nan
        out.hi[dead] = np.nan
        return out

    def assembly_mode(self, x, q, xi) -> np.ndarray:
        a = self.jac_x(x, q, xi)
        det = det2(a) if self.n_pose == 2 else det3(a)
        return np.where(det.lo > 0, 1, np.where(det.hi < 0, -1, 0)).astype(np.int8)

    def near_type1(self, x, q, xi) -> np.ndarray:
        return np.asarray(self.eq.near_type1(*self._args(x, q, xi), None))

    def in_workspace(self, x, xi) -> np.ndarray:
        x = as_interval(x)
        ok = self.eq.in_workspace(_split(x, self.n_pose), _split(xi, self._p), None)
        return np.broadcast_to(np.asarray(ok, dtype=bool), x.shape[:-1]).copy()

    # -- the compiled step -------------------------------------------------------------------
    @property
    def compiled_hooks(self):
        """The robot-agnostic compiled step (``tracker/generic_hooks.py``) on these equations; None without numba."""
        try:
            from ampt_cli.tracker.generic_hooks import build_hooks

            return build_hooks(self.EQUATIONS_MODULE)
        except ImportError:  # numba missing: the numpy reference only
            return None

    def dyn_array(self) -> np.ndarray:
        return np.array([self.dyn_box.lo, self.dyn_box.hi], dtype=np.float64)
