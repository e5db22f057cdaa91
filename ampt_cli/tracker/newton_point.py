"""The common practice, as a baseline: point Newton on the loop closure.

At every sample k, Newton iterations on f(x, q_k, ξ) = 0 (the LCE, eq. 1 of
the paper / eq. 36 for the five-bar) in the pose alone, started from the
pose found at sample k-1 (at sample 0: the centre of the initial pose box),
with the logged joint angles taken as exact and the nominal geometry.  No
interval, no bound, no certificate: it always returns a pose (the converged
iterate or, when the iterations do not converge, the one of smallest
residual, the previous pose included) and the sign of det A there as its
"mode", and it cannot tell when it is wrong.
Near a Type 2 singularity A is nearly singular and the iterations may jump
to the other assembly mode or stay on a branch the robot has left.

The models are those of the ``RobotModel`` protocol (``lce``, ``jac_x``)
evaluated on point boxes, whose enclosures are a few ulps wide; their
midpoints are the float values.  This module does not go through
``track_batch`` and has its own result, :class:`NewtonOutcome`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ampt_cli.interval import Interval, mid
from ampt_cli.robots.base import RobotModel

__all__ = ["NO_CERTIFICATE", "NewtonOptions", "NewtonOutcome", "newton_solve", "track_newton"]

NO_CERTIFICATE = "no certificate"
"""The newton tracker's verdict: it has none (never success, diverged or empty)."""


@dataclass(frozen=True)
class NewtonOptions:
    """Stopping rule of the iterations at one sample."""

    max_iterations: int = 20
    step_tolerance: float = 1e-12  # m: stop once a Newton step is shorter (infinity norm)


def _pt(a) -> Interval:
    a = np.asarray(a, dtype=np.float64)
    return Interval._unsafe(a, a)


def _eval(robot: RobotModel, x: np.ndarray, q: Interval, xi: Interval):
    """f(x, q, ξ) and A = ∂f/∂x at a point, as floats: ``(n,)``, ``(n, n)``."""
    xb = _pt(x)
    return mid(robot.lce(xb, q, xi)), mid(robot.jac_x(xb, q, xi))


def newton_solve(robot: RobotModel, x0, q, xi, options: NewtonOptions = NewtonOptions()):
    """Newton iterations x ← x - A⁻¹ f(x, q, ξ) from ``x0``.

    Parameters
    ----------
    x0 : (n,) starting pose.
    q : (m,) joint angles (taken as exact).
    xi : (p,) geometry (point).

    Returns
    -------
    x : (n,) the converged iterate; without convergence, the iterate (``x0``
        included) of smallest residual.
    converged : bool, a step was shorter than ``step_tolerance``.
    iterations : int, Newton steps taken.
    residual : float, max |f_i| at ``x``.
    """
    qb, xib = _pt(q), _pt(xi)
    x = np.asarray(x0, dtype=np.float64).copy()
    f, a = _eval(robot, x, qb, xib)
    best, best_res = x, float(np.max(np.abs(f)))
    it = 0
    for it in range(1, options.max_iterations + 1):
        try:
            dx = np.linalg.solve(a, f)
        except np.linalg.LinAlgError:  # A exactly singular
            break
        xn = x - dx
        if not np.all(np.isfinite(xn)):
            break
        fn, an = _eval(robot, xn, qb, xib)
        if not (np.all(np.isfinite(fn)) and np.all(np.isfinite(an))):
            break
        x, f, a = xn, fn, an
        res = float(np.max(np.abs(f)))
        if np.max(np.abs(dx)) < options.step_tolerance:
            return x, True, it, res
        if res < best_res:
            best, best_res = x, res
    return best, False, it, best_res


def _mode(robot: RobotModel, x, q, xi) -> int:
    """sign(det A) at a point (0 only if it is exactly 0)."""
    _, a = _eval(robot, np.asarray(x, float), _pt(q), _pt(xi))
    return int(np.sign(np.linalg.det(a)))


@dataclass
class NewtonOutcome:
    """What the point Newton tracker gives, per sample (a ``RunOutcome`` look-alike)."""

    name: str
    verdict: str = NO_CERTIFICATE
    reason: str = "point Newton iterations from the previous pose: no enclosure, nothing is certified"
    start_mode: int = 0
    final_mode: int = 0  # sign det A at the last pose: a claim, not a certificate
    mode_changes: list[dict[str, Any]] = field(default_factory=list)
    steps: int = 0
    stop_step: int = 0  # the last sample (it never stops early)
    not_converged: int = 0  # samples where the last Newton step was not below the tolerance
    max_residual: float = 0.0
    rows: list[dict[str, Any]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "verdict": self.verdict,
            "reason": self.reason,
            "start_mode": self.start_mode,
            "final_mode": self.final_mode,
            "mode_changes": self.mode_changes,
            "steps": self.steps,
            "stop_step": self.stop_step,
            "not_converged": self.not_converged,
            "max_residual": self.max_residual,
        }


def track_newton(
    robot: RobotModel,
    time: np.ndarray,
    q: np.ndarray,
    x_start,
    *,
    name: str = "",
    xi=None,
    options: NewtonOptions = NewtonOptions(),
) -> NewtonOutcome:
    """Track a recording with point Newton, one solve per sample.

    Parameters
    ----------
    time : (N,) sample times (s).
    q : (N, m) logged joint angles (rad).
    x_start : (n,) first guess at sample 0 (the centre of the initial box).
    xi : (p,) geometry; default the robot's nominal one (``robot.nominal``,
        else the centre of ``robot.params``).

    Returns
    -------
    NewtonOutcome
        ``rows``: one per sample ``k`` (``step`` = k, as the interval
        trackers' step k ends at sample k): ``time``, the pose coordinates
        by name (``x, y``; the 3-RPR also ``phi``), ``mode``, ``iterations``, ``converged``, ``residual``.
    """
    if xi is None:
        xi = getattr(robot, "nominal", None)
        if xi is None:
            xi = mid(robot.params)
    xi = np.asarray(xi, dtype=np.float64)
    from ampt_cli.robots.base import pose_names

    names = pose_names(robot)
    out = NewtonOutcome(name=name)
    x = np.asarray(x_start, dtype=np.float64)
    last = 0
    for k in range(len(time)):
        xk, ok, it, res = newton_solve(robot, x, q[k], xi, options)
        x = xk
        mode = _mode(robot, x, q[k], xi)
        if k == 0:
            out.start_mode = mode
        elif mode != 0 and last != 0 and mode != last:
            out.mode_changes.append({"time": float(time[k]), "step": k, "from": last, "to": mode})
        if mode != 0:
            last = mode
        out.not_converged += int(not ok)
        out.max_residual = max(out.max_residual, res)
        out.rows.append(
            {
                "step": k,
                "time": float(time[k]),
                **{n: float(x[i]) for i, n in enumerate(names)},
                "mode": mode,
                "iterations": it,
                "converged": bool(ok),
                "residual": res,
            }
        )
    out.steps = len(time)
    out.stop_step = len(time) - 1
    out.final_mode = out.rows[-1]["mode"] if out.rows else 0
    return out
