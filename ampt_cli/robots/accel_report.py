"""Width of the acceleration enclosures of one pose and velocity box (``ampt model accel``).

The tracker bounds ẍ with FKM2 ∩ DDM-acc (eq. 28).  This module evaluates,
for one pose box of width W centred at a pose and one velocity box of width
V, the enclosure each model gives alone and their intersection, with the
joint and torque domains a recording would give there:

- q: the point inverse kinematics at the centre (nominal geometry, the
  configured working modes) plus the encoder error ``e`` (eq. 33);
- q̇: Jinv ẋ at the centres plus (e − e) / (2 ts) (eq. 34);
- q̈: the joint acceleration of a zero pose acceleration, B⁻¹ b (FKM2; 0 at
  rest), plus the second-difference error (e/ts − 2e/ts + e/ts) / ts, i.e.
  ±4 εq / ts² = ±46.2 rad/s² for the DexTAR (eq. 35);
- τ: the inverse dynamic model (eq. 38) of that motion (ẍ = 0) at the
  centres, plus ±ετ (``uncertainty.torque_percent`` % of τmax);
- ξ: the whole geometric box (Table I); the platform force bound of the
  configuration.

The models compared (Appendix A of the paper):

``DDM-acc``  eq. (39), needs q̈: finite at Type 2 singularities.
``DDM-vel``  q̈ eliminated through FKM2: sharp on tight boxes, but the pose
             and velocity boxes occur many times and its enclosure explodes
             as they widen.
``FKM2``     A ẍ = b − B q̈ solved alone by interval Gauss-Seidel from the
             box ±``FKM2_START`` m/s²: unbounded where A may be singular.
``intersection``  all three (FKM2 contracting the DDM-acc ∩ DDM-vel box).

An enclosure is reported *unbounded* when Gauss-Seidel could not bring it
strictly inside its starting box (the models then prove no finite bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ampt_cli.config import load_config
from ampt_cli.config.schema import Config
from ampt_cli.errors import InputError
from ampt_cli.interval import Interval, div, gauss_seidel, interior, intersect, matvec, mid, mul, scale, sub
from ampt_cli.joints import encoder_error_for, torque_bound
from ampt_cli.robots import make_robot

__all__ = ["AccelRow", "AccelReport", "accel_report", "MODELS", "FKM2_START", "DDM_VEL_START"]

MODELS = ("DDM-acc", "DDM-vel", "FKM2", "intersection")
FKM2_START = 1e6  # m/s², starting box of the FKM2 solve
DDM_VEL_START = 1e4  # m/s², starting box of FiveBar.ddm_vel (its default ``guess``)
_SWEEPS = 20  # Gauss-Seidel sweeps of the FKM2 solve


@dataclass(frozen=True)
class AccelRow:
    """One model's enclosure of ẍ (m/s²); ``lo``/``hi`` are None when unbounded."""

    model: str
    lo: tuple[float, ...] | None
    hi: tuple[float, ...] | None
    status: str  # "bounded", "unbounded", "empty" or "not available" (the robot has no such model)

    @property
    def widths(self) -> tuple[float, ...] | None:
        if self.lo is None or self.hi is None:
            return None
        return tuple(h - lo for lo, h in zip(self.lo, self.hi))

    def to_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "status": self.status,
            "lo": None if self.lo is None else list(self.lo),
            "hi": None if self.hi is None else list(self.hi),
            "width": None if self.widths is None else list(self.widths),
        }


@dataclass(frozen=True)
class AccelReport:
    """The inputs (boxes, joint and torque domains) and one row per model."""

    config: str
    at: tuple[float, ...]
    pose_width: float
    velocity: tuple[float, ...]
    vel_width: float
    tau_percent: float
    platform_force: float
    domains: dict[str, Any]
    rows: tuple[AccelRow, ...] = field(default_factory=tuple)
    platform_moment: float = 0.0
    units: dict[str, Any] = field(default_factory=dict)

    def row(self, model: str) -> AccelRow:
        for r in self.rows:
            if r.model == model:
                return r
        raise KeyError(model)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (no infinities: an unbounded width is ``null``)."""
        return {
            "config": self.config,
            "at": list(self.at),
            "pose_width": self.pose_width,
            "velocity": list(self.velocity),
            "vel_width": self.vel_width,
            "tau_percent": self.tau_percent,
            "platform_force": self.platform_force,
            "platform_moment": self.platform_moment,
            "units": self.units,
            "domains": self.domains,
            "models": [r.to_dict() for r in self.rows],
        }


def _row(model: str, box: Interval, start: float | None = None) -> AccelRow:
    if np.any(np.isnan(box.lo)):
        return AccelRow(model, None, None, "empty")
    finite = np.all(np.isfinite(box.lo)) and np.all(np.isfinite(box.hi))
    if start is not None:
        finite = finite and bool(np.all(interior(box, Interval(-start, start))))
    if not finite:
        return AccelRow(model, None, None, "unbounded")
    return AccelRow(model, tuple(float(v) for v in box.lo), tuple(float(v) for v in box.hi), "bounded")


def _fkm2(robot, x, v, q, qd, qdd, xi, start: Interval) -> tuple[Interval, bool]:
    """A ẍ = b − B q̈ by Gauss-Seidel from ``start``; proved when the first sweep lands inside it."""
    a = robot.jac_x(x, q, xi)
    rhs = robot.fkm2_rhs(x, v, q, qd, xi) - matvec(robot.jac_q(x, q, xi), qdd)
    box = gauss_seidel(a, rhs, start)
    proved = bool(np.all(interior(box, start)))
    for _ in range(_SWEEPS - 1):
        box = gauss_seidel(a, rhs, box)
    return box, proved


def _numbers(text_or_seq, option: str, names: tuple[str, ...]) -> tuple[float, ...]:
    vals = tuple(float(v) for v in text_or_seq)
    if len(vals) != len(names) or not all(math.isfinite(v) for v in vals):
        raise InputError(f"{option}: expected {len(names)} finite numbers {','.join(n.upper() for n in names)} "
                         "(one per pose coordinate)")
    return vals


def accel_report(
    at: tuple[float, ...],
    pose_width: float,
    vel_width: float,
    config: str | Path | Config = "configs/dextar.toml",
    velocity: tuple[float, ...] | None = None,
    tau_percent: float | None = None,
) -> AccelReport:
    """Enclosures of ẍ from DDM-acc, DDM-vel, FKM2 and their intersection.

    Parameters
    ----------
    at : one number per pose coordinate
        Centre of the pose box ((x, y) m for the five-bar; (x, y, φ) m, m,
        rad for the 3-RPR).
    pose_width : float
        Width W of the pose box (m) along each translation; along a
        rotation W divided by the robot's ``pose_scale`` (the platform
        radius: the points of the platform move by W).
    vel_width : float
        Width V of the velocity box (m/s), the same way.
    config : path or Config
        Robot set-up (geometry, dynamics, encoder, sampling, uncertainties).
    velocity : one number per pose coordinate, optional
        Centre of the velocity box (default: at rest).
    tau_percent : float, optional
        ετ in % of τmax (default: ``uncertainty.torque_percent``).

    Raises
    ------
    InputError
        A width is negative, the centre is out of reach of a leg, or a
        number is not finite.
    """
    from ampt_cli.robots.base import effort_unit, joint_unit, pose_names, pose_scale, pose_units

    cfg = config if isinstance(config, Config) else load_config(config)
    robot = make_robot(cfg.robot)
    names = pose_names(robot)
    at = _numbers(at, "--at", names)
    velocity = _numbers((0.0,) * robot.n_pose if velocity is None else velocity, "--velocity", names)
    for name, w in (("--pose-width", pose_width), ("--vel-width", vel_width)):
        if not (math.isfinite(w) and w >= 0):
            raise InputError(f"{name}: {w} is not a width >= 0")
    tau_percent = cfg.uncertainty.torque_percent if tau_percent is None else float(tau_percent)
    if not (math.isfinite(tau_percent) and tau_percent >= 0):
        raise InputError(f"--tau: {tau_percent} is not a percentage >= 0")

    # the centre's joints, rates and torques from the point models (robot-generic:
    # ik_point and idm_point of the protocol, Jinv = -B⁻¹A from point-width boxes)
    nominal = np.asarray(getattr(robot, "nominal", mid(robot.params)), dtype=np.float64)
    xc, vc = np.array(at), np.array(velocity)
    with np.errstate(all="ignore"):
        qc = np.asarray(robot.ik_point(xc, nominal, robot.working_modes), dtype=np.float64)
    if not np.all(np.isfinite(qc)):
        raise InputError(f"--at: ({', '.join(f'{v:g}' for v in at)}) is out of reach of a leg (nominal geometry)")
    a_c = mid(robot.jac_x(Interval(xc), Interval(qc), Interval(nominal)))
    b_c = mid(robot.jac_q(Interval(xc), Interval(qc), Interval(nominal)))
    zero = np.zeros(robot.n_joint)
    with np.errstate(all="ignore"):
        singular = not np.all(np.isfinite(b_c)) or abs(np.linalg.det(b_c)) < 1e-300
        qdc = zero if singular else -np.linalg.solve(b_c, a_c @ vc)
        # zero pose acceleration: q̈ = B⁻¹ b (FKM2), and the IDM torque of that motion
        rhs_c = mid(robot.fkm2_rhs(Interval(xc), Interval(vc), Interval(qc), Interval(qdc), Interval(nominal)))
        qddc = zero if singular else np.linalg.solve(b_c, rhs_c)
        tauc = np.asarray(robot.idm_point(xc, np.zeros(robot.n_pose), qc, qdc, qddc, nominal), dtype=np.float64)
    if singular or not np.all(np.isfinite(qdc)) or not np.all(np.isfinite(qddc)) or not np.all(np.isfinite(tauc)):
        raise InputError(f"--at: ({', '.join(f'{v:g}' for v in at)}) is a Type 1 singularity (B singular)")
    det_c = float(np.linalg.det(a_c))

    # joint and torque domains of a recording (eqs. 33-35), with the actual ts enclosure
    e = encoder_error_for(cfg.encoder)
    ts = Interval(*cfg.sampling.period)
    inv_ts = div(1.0, ts)
    qd_err = div(sub(e, e), scale(ts, 2.0))
    qdd_err = div(mul(e, inv_ts) - mul(e, scale(inv_ts, 2.0)) + mul(e, inv_ts), ts)
    eps_tau = torque_bound(tau_percent, robot.tau_max)
    point = lambda a: Interval(np.asarray(a, dtype=np.float64))  # noqa: E731
    q = point(qc) + e
    qd = point(qdc) + qd_err
    qdd = point(qddc) + qdd_err
    tau = point(tauc) + eps_tau
    # boxes of width W and V around the centres (rounded outward)
    scale_ = pose_scale(robot)  # a rotation's width: W over the platform radius
    x = Interval(xc, xc) + Interval(-0.5 * pose_width / scale_, 0.5 * pose_width / scale_)
    v = Interval(vc, vc) + Interval(-0.5 * vel_width / scale_, 0.5 * vel_width / scale_)
    xi = robot.params
    pf = float(cfg.uncertainty.platform_force[1])
    pm = float(cfg.uncertainty.platform_moment[1])
    bounds = getattr(robot, "platform_bounds", None)
    eps_w = np.asarray(bounds(pf, pm) if bounds is not None else [pf] * robot.n_pose, dtype=np.float64)

    acc = robot.ddm_acc(x, q, qd, qdd, tau, xi, eps_w if bounds is not None else pf)
    has_vel = hasattr(robot, "ddm_vel")
    vel = robot.ddm_vel(x, v, q, qd, tau, xi, pf) if has_vel else None
    big = Interval(np.full(robot.n_pose, -FKM2_START), np.full(robot.n_pose, FKM2_START))
    fk2, fk2_proved = _fkm2(robot, x, v, q, qd, qdd, xi, big)
    vel_row = _row("DDM-vel", vel, DDM_VEL_START) if has_vel else AccelRow("DDM-vel", None, None, "not available")
    # DDM-vel encloses the solutions inside ±DDM_VEL_START only: it may cut the
    # DDM-acc box when that box lies inside its starting box
    acc_inside = bool(np.all(interior(acc, Interval(-DDM_VEL_START, DDM_VEL_START))))
    start = intersect(acc, vel) if acc_inside and vel_row.status in ("bounded", "empty") else acc
    if np.any(np.isnan(start.lo)):
        both = start
    else:
        both, _ = _fkm2(robot, x, v, q, qd, qdd, xi, start)
    fk2_row = _row("FKM2", fk2) if fk2_proved else AccelRow("FKM2", None, None, "unbounded")
    if np.any(np.isnan(fk2.lo)):
        fk2_row = AccelRow("FKM2", None, None, "empty")
    rows = (_row("DDM-acc", acc), vel_row, fk2_row, _row("intersection", both))

    def listed(iv: Interval) -> dict[str, list[float]]:
        return {"lo": [float(t) for t in iv.lo], "hi": [float(t) for t in iv.hi]}

    domains = {
        "q": listed(q),
        "qd": listed(qd),
        "qdd": listed(qdd),
        "tau": listed(tau),
        "eps_q": float(max(-e.lo, e.hi)),
        "eps_qd": float(qd_err.hi),
        "eps_qdd": float(qdd_err.hi),
        "eps_tau": float(eps_tau.hi),
        "det_A": det_c,
        "assembly_mode": int(robot.assembly_mode(x, q, xi)),
        "near_type1": bool(robot.near_type1(x, q, xi)),
    }
    units = {"pose": dict(zip(names, pose_units(robot))), "joint": joint_unit(robot), "effort": effort_unit(robot)}
    return AccelReport(
        config=cfg.source,
        at=at,
        pose_width=float(pose_width),
        velocity=velocity,
        vel_width=float(vel_width),
        tau_percent=tau_percent,
        platform_force=pf,
        domains=domains,
        rows=rows,
        platform_moment=pm,
        units=units,
    )
