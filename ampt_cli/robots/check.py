"""A robot checked on numbers: the shapes of its members and its equations against its own loop closure.

:func:`check_robot` evaluates a built robot (``registry.make_robot``) at a few
points near a pose it can reach (the centre of the configuration's start
box): every protocol member on a batch of boxes must give the shapes of
docs/robot-model.md, and the equations must agree with finite differences of
the loop closure ``lce`` (A = ∂f/∂x, B = ∂f/∂q, the centred form's B·dq +
∂f/∂ξ·dξ, b of FKM2 = the second derivative of f along the motion), the
point inverse kinematics must close the loop and the direct dynamic model
must give back the acceleration whose torques the point IDM gives.  Each
failure is one :class:`~ampt_cli.errors.RobotPluginError` line naming the
robot, the member and the point.  ``ampt config check`` runs it; it takes a
few hundredths of a second (the numpy interval core, point boxes).
"""

from __future__ import annotations

import numpy as np

from ampt_cli.errors import RobotPluginError
from ampt_cli.interval import Interval

__all__ = ["check_robot"]

_H = 1e-6  # finite-difference step (m, rad)
_RTOL = 1e-4  # agreement asked of a derivative, relative to the largest entry it is compared with
_OFFSETS = (0.0, 1e-3, -1e-3)  # the sample points: the start pose and two moved by 1 mm / mrad along every axis


def _pt(a) -> Interval:
    a = np.asarray(a, dtype=np.float64)
    return Interval(a.copy(), a.copy())


def _mid(iv: Interval) -> np.ndarray:
    return 0.5 * (np.asarray(iv.lo) + np.asarray(iv.hi))


def _fmt(a) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in np.ravel(a)) + ")"


class _Checker:
    def __init__(self, kind: str, robot):
        self.kind, self.r = kind, robot
        self.n, self.m = int(robot.n_pose), int(robot.n_joint)
        self.xi = _mid(robot.params)

    def fail(self, what: str) -> RobotPluginError:
        from ampt_cli.robots.registry import describe

        return RobotPluginError(f"{describe(self.kind)}: {what} (docs/robot-model.md, 'Adding a robot')")

    def call(self, name: str, *args):
        try:
            return getattr(self.r, name)(*args)
        except RobotPluginError:
            raise
        except Exception as exc:  # noqa: BLE001 - a plugin's bug, of any type, is one line
            raise self.fail(f"{name} raised {type(exc).__name__}: {exc}") from None

    def shape(self, name: str, out, want: tuple) -> None:
        got = tuple(np.shape(out.lo if isinstance(out, Interval) else out))
        if got != want:
            raise self.fail(f"{name} returns shape {got} (expected {want})")

    # -- shapes, on a batch of two small boxes ----------------------------------------------------
    def shapes(self, x: np.ndarray, q: np.ndarray) -> None:
        n, m, k = self.n, self.m, 2
        w = np.array([1e-4, 2e-4])[:, None]
        X = Interval(x - w * np.ones(n), x + w * np.ones(n))
        Q = Interval(np.broadcast_to(q, (k, m)).copy(), np.broadcast_to(q, (k, m)).copy())
        P = self.r.params
        V = _pt(np.zeros((k, n)))
        QD = _pt(np.full((k, m), 0.1))
        TAU = _pt(np.zeros((k, m)))
        for name, args, want in (
            ("lce", (X, Q, P), (k, n)), ("jac_x", (X, Q, P), (k, n, n)), ("jac_q", (X, Q, P), (k, n, m)),
            ("jac_q_dot", (X, Q, P, QD), (k, n)), ("lce_sensitivity", (X, Q, P, QD, _pt(np.zeros(len(self.xi)))), (k, n)),
            ("fkm2_rhs", (X, V, Q, QD, P), (k, n)), ("ddm_acc", (X, Q, QD, QD, TAU, P, 0.0), (k, n)),
            ("hc4_lce", (X, Q, P), (k, n)), ("assembly_mode", (X, Q, P), (k,)), ("near_type1", (X, Q, P), (k,)),
            ("in_workspace", (X, P), (k,)),
        ):
            self.shape(name, self.call(name, *args), want)
        self.shape("ik_point", self.call("ik_point", x[0], self.xi), (m,))
        mode = int(np.asarray(self.call("assembly_mode", X, Q, P))[0]) or 1
        self.shape("fk_point", self.call("fk_point", q, self.xi, mode), (n,))
        self.shape("idm_point", self.call("idm_point", x[0], np.zeros(n), q, np.zeros(m), np.zeros(m), self.xi), (m,))

    # -- point evaluations of the interval members ----------------------------------------------
    def f(self, x, q, xi=None) -> np.ndarray:
        return _mid(self.call("lce", _pt(x), _pt(q), _pt(self.xi if xi is None else xi)))

    def agree(self, name: str, got, want, at: str) -> None:
        got, want = np.asarray(got, float), np.asarray(want, float)
        tol = _RTOL * max(1.0, float(np.max(np.abs(want)))) if np.all(np.isfinite(want)) else np.inf
        if not np.all(np.isfinite(got)) or np.max(np.abs(got - want)) > tol:
            raise self.fail(f"{name} disagrees with finite differences of lce at {at}: {_fmt(got)} against "
                            f"{_fmt(want)}")

    def derivatives(self, x: np.ndarray, q: np.ndarray, rng) -> None:
        n, m, h, xi = self.n, self.m, _H, self.xi
        at = f"x = {_fmt(x)}, q = {_fmt(q)}"
        f0 = self.f(x, q)
        if np.max(np.abs(f0)) > 1e-8:
            raise self.fail(f"lce is {_fmt(f0)} at {at}, q = ik_point(x) (expected 0: the loop closes there)")
        a = _mid(self.call("jac_x", _pt(x), _pt(q), _pt(xi)))
        fd = np.stack([(self.f(x + h * e, q) - self.f(x - h * e, q)) / (2 * h) for e in np.eye(n)], axis=-1)
        self.agree("jac_x (A)", a, fd, at)
        b = _mid(self.call("jac_q", _pt(x), _pt(q), _pt(xi)))
        fd = np.stack([(self.f(x, q + h * e) - self.f(x, q - h * e)) / (2 * h) for e in np.eye(m)], axis=-1)
        self.agree("jac_q (B)", b, fd, at)
        dq, dxi = rng.standard_normal(m), rng.standard_normal(len(xi))
        sens = _mid(self.call("lce_sensitivity", _pt(x), _pt(q), _pt(xi), _pt(dq), _pt(dxi)))
        fd = (self.f(x, q + h * dq, xi + h * dxi) - self.f(x, q - h * dq, xi - h * dxi)) / (2 * h)
        self.agree("lce_sensitivity (B dq + df/dxi dxi)", sens, fd, at)
        # b of FKM2: f(x(t), q(t)) = 0 along a motion gives A ẍ + B q̈ = -(ẋ, q̇)ᵀ H (ẋ, q̇) = b, for any (ẋ, q̇)
        v, qd = 0.1 * rng.standard_normal(n), rng.standard_normal(m)
        hh = 1e-4
        fd = -(self.f(x + hh * v, q + hh * qd) - 2 * f0 + self.f(x - hh * v, q - hh * qd)) / hh**2
        rhs = _mid(self.call("fkm2_rhs", _pt(x), _pt(v), _pt(q), _pt(qd), _pt(xi)))
        if not np.all(np.isfinite(rhs)) or np.max(np.abs(rhs - fd)) > 1e-3 * max(1.0, float(np.max(np.abs(fd)))):
            raise self.fail(f"fkm2_rhs (b) disagrees with the second derivative of lce along a motion at {at}: "
                            f"{_fmt(rhs)} against {_fmt(fd)}")
        # the direct dynamic model gives back the acceleration of the point IDM's torques
        qd = -np.linalg.solve(b, a @ v)
        acc = rng.standard_normal(n)
        bq = _mid(self.call("fkm2_rhs", _pt(x), _pt(v), _pt(q), _pt(qd), _pt(xi)))
        qdd = np.linalg.solve(b, bq - a @ acc)
        tau = np.asarray(self.call("idm_point", x, acc, q, qd, qdd, xi), float)
        got = self.call("ddm_acc", _pt(x), _pt(q), _pt(qd), _pt(qdd), _pt(tau), _pt(xi), 0.0)
        slack = 1e-6 * max(1.0, float(np.max(np.abs(acc))))
        if not (np.all(got.lo <= acc + slack) and np.all(acc - slack <= got.hi)):
            raise self.fail(f"ddm_acc does not enclose the acceleration {_fmt(acc)} of the torques idm_point gives "
                            f"at {at}: [{_fmt(got.lo)}, {_fmt(got.hi)}]")
        # the point forward kinematics closes the loop too
        mode = int(np.asarray(self.call("assembly_mode", _pt(x), _pt(q), _pt(xi))))
        if mode:
            xf = np.asarray(self.call("fk_point", q, xi, mode), float)
            res = self.f(xf, q) if np.all(np.isfinite(xf)) else np.full(self.n, np.nan)
            if not np.all(np.abs(res) <= 1e-8):
                raise self.fail(f"fk_point(q, xi, {mode}) = {_fmt(xf)} does not close the loop (lce = {_fmt(res)}) "
                                f"at q = {_fmt(q)}")


def check_robot(kind: str, robot, pose) -> int:
    """Check ``robot`` (of config key ``kind``) near ``pose (n,)``, a pose it reaches; raises ``RobotPluginError``.

    The sample points are ``pose`` and ``pose`` moved by ±1 mm (mrad) along
    every coordinate, with the joints of the point inverse kinematics at the
    midpoint of the parameter box; a point where the inverse kinematics has
    no solution is skipped (none left: that is the error).  Returns the
    number of points checked.
    """
    c = _Checker(kind, robot)
    pose = np.asarray(pose, dtype=np.float64)
    rng = np.random.default_rng(20)
    points = []
    for off in _OFFSETS:
        x = pose + off
        q = np.asarray(c.call("ik_point", x, c.xi), float)
        if q.shape == (c.m,) and np.all(np.isfinite(q)):
            points.append((x, q))
    if not points:
        raise c.fail(f"ik_point gives no joints near the start pose {_fmt(pose)} (expected a pose the robot reaches)")
    x, q = points[0]
    c.shapes(np.stack([x, x]), q)
    for x, q in points:
        c.derivatives(x, q, rng)
    return len(points)
