"""The two-step tracker (Section III), over a batch of runs at once.

Per step k (from sample k-1 to k), for every run still going:

1. predict: Algorithm 1 on ẍ ∈ [FKM2] ∩ [DDM-acc] (eq. 28) with the step's
   joint and torque domains;
2. contract: sub-paving contraction of the end-of-step boxes with the loop
   closure for [q]_k and FKM1 for [q̇]_k (eqs. 29-32)
(both in ``tracker/step.py``).

A run stops with ``empty`` when the models and bounds contradict each other
(an empty acceleration enclosure, or no surviving cell), with ``diverged``
when no enclosure can be proved or a box grows past the divergence width or
out of the workspace; a stopped run is masked, the others go on.  A run that
reaches its last step is a ``success`` when its final mode is certified and
its final pose box is narrower than the success width, else ``diverged``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ampt_cli.interval import Interval, max_width
from ampt_cli.joints import DomainSource, JointDomains
from ampt_cli.robots.base import RobotModel
from ampt_cli.tracker.contraction import contract_cells
from ampt_cli.tracker.step import StepInput, generic_step
from ampt_cli.tracker.verdict import RunOutcome, StepLog

__all__ = ["RunSpec", "TrackOptions", "track_batch"]

RUNNING, SUCCESS, DIVERGED, EMPTY = 0, 1, 2, 3


@dataclass(frozen=True)
class RunSpec:
    """One run: a recording's step domains and its initial boxes."""

    name: str
    domains: JointDomains | DomainSource
    q0: Interval  # (m,) joint enclosure at sample 0
    x0: Interval  # (n,) initial pose box (m)
    v0: Interval  # (n,) initial velocity box (m/s)
    tau_percent: float = 0.0
    platform_force: float = 0.5


@dataclass(frozen=True)
class TrackOptions:
    """The tracker settings (``config.schema.TrackerSettings``) it needs."""

    kmax: int = 10
    delta: float = 1.1
    epsilon: float = 1e-10
    success_width: float = 0.005
    diverged_width: float = 0.05
    pose_split: tuple[int, ...] = (4, 4)
    param_split: dict[int, int] = field(default_factory=dict)
    newton_iterations: int = 3
    backend: str = "auto"  # "numpy" (reference), "fused" (the robot's compiled step), "auto"
    # the prediction of step 1: "dynamics" (Algorithm 1, the paper), or the
    # baselines of tracker/baselines.py, "vmax" (eq. 2) and "amax" (eqs. 3-4)
    method: str = "dynamics"
    vmax: float = 1.5  # m/s, componentwise pose-velocity bound of "vmax"
    amax: float = 60.0  # m/s², componentwise pose-acceleration bound of "amax"

    @classmethod
    def from_settings(cls, s, param_names) -> "TrackOptions":
        index = {name: i for i, name in enumerate(param_names)}
        return cls(
            kmax=s.kmax,
            delta=s.delta,
            epsilon=s.epsilon,
            success_width=s.success_width,
            diverged_width=s.diverged_width,
            pose_split=tuple(s.pose_split),
            param_split={index[k]: v for k, v in s.param_split.items()},
            newton_iterations=s.newton_iterations,
        )


def _rows(a: Interval, idx) -> Interval:
    return Interval._unsafe(a.lo[idx], a.hi[idx])


class _Steps:
    """A run's step domains, step by step: a ``JointDomains`` as it is, or a
    ``DomainSource`` fetched in chunks so that memory stays flat."""

    CHUNK = 2048

    def __init__(self, domains):
        self.source = domains
        self.lazy = isinstance(domains, DomainSource)
        self.n = domains.n_steps if self.lazy else len(domains.time)
        self.j0, self.part = 0, (None if self.lazy else domains)

    def at(self, k: int) -> tuple[JointDomains, int]:
        """The domains holding step index ``k`` and the row of ``k`` in them."""
        if self.lazy and (self.part is None or not self.j0 <= k < self.j0 + len(self.part.time)):
            self.j0 = k
            self.part = self.source.chunk(k, min(k + self.CHUNK, self.n))
        return self.part, k - self.j0


def _gather(steps: list[_Steps], k: int, attr: str, idx: np.ndarray) -> Interval:
    lo, hi = [], []
    for r in idx:
        part, i = steps[r].at(k)
        a = getattr(part, attr)
        lo.append(a.lo[i])
        hi.append(a.hi[i])
    return Interval._unsafe(np.stack(lo), np.stack(hi))


def _time(steps: list[_Steps], k: int, r: int) -> float:
    part, i = steps[r].at(k)
    return float(part.time[i])


def track_batch(
    robot: RobotModel,
    runs: list[RunSpec],
    options: TrackOptions,
    on_steps: Callable[[int, StepLog], None] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[RunOutcome]:
    """Track every run; returns one :class:`RunOutcome` per run, in order.

    ``on_steps(run_index, log)`` receives each run's per-step rows as they are
    made (for chunked writing); without it they are kept in the outcome.
    """
    nr = len(runs)
    params = robot.params
    stepper = _stepper(robot, options)
    x = Interval._unsafe(np.stack([r.x0.lo for r in runs]), np.stack([r.x0.hi for r in runs]))
    v = Interval._unsafe(np.stack([r.v0.lo for r in runs]), np.stack([r.v0.hi for r in runs]))
    q0 = Interval._unsafe(np.stack([r.q0.lo for r in runs]), np.stack([r.q0.hi for r in runs]))
    outcomes = [RunOutcome(name=r.name, tau_percent=r.tau_percent, platform_force=r.platform_force) for r in runs]
    # the initial box, contracted with the first joint sample (no velocity yet)
    no_qd = Interval._unsafe(np.full(q0.shape, -np.inf), np.full(q0.shape, np.inf))
    start = contract_cells(
        robot, x, v, q0, no_qd, params, options.pose_split, options.param_split, options.newton_iterations
    )
    status = np.full(nr, RUNNING)
    for r in range(nr):
        outcomes[r].start_mode = int(start.mode[r])
        outcomes[r].last_mode = int(start.mode[r])
        if start.alive[r] == 0:
            status[r] = EMPTY
            outcomes[r].stop(
                "empty", 0, 0.0, "the initial pose box holds no pose consistent with the first joint sample"
            )
    x = _keep(start.x, x, status == RUNNING)
    steps = [_Steps(r.domains) for r in runs]
    lengths = np.array([st.n for st in steps])
    kmax_all = int(lengths.max()) if nr else 0
    eps_w = np.array([r.platform_force for r in runs])
    for k in range(kmax_all):
        active = (status == RUNNING) & (k < lengths)
        if not active.any():
            break
        idx = np.flatnonzero(active)
        q = _gather(steps, k, "q_step", idx)
        qd = _gather(steps, k, "qd_step", idx)
        qdd = _gather(steps, k, "qdd_step", idx)
        tau = _gather(steps, k, "tau_step", idx)
        h = _gather(steps, k, "h", idx)
        inp = StepInput(
            x=_rows(x, idx),
            v=_rows(v, idx),
            h=h,
            q=q,
            qd=qd,
            qdd=qdd,
            tau=tau,
            q_end=_gather(steps, k, "q_end", idx),
            qd_end=_gather(steps, k, "qd_end", idx),
            eps_w=eps_w[idx],
        )
        res = stepper(params, inp, options)
        inside = res.inside
        x_pred, v_pred = res.x_pred, res.v_pred
        w_pred_x = max_width(x_pred)
        w_pred_v = max_width(v_pred)
        for j, r in enumerate(idx):
            t = _time(steps, k, r)
            out = outcomes[r]
            if res.empty[j]:
                status[r] = EMPTY
                out.stop("empty", k + 1, t, "the acceleration enclosure is empty: models and bounds disagree")
                continue
            if not res.proved[j]:
                status[r] = DIVERGED
                out.stop("diverged", k + 1, t, f"no enclosure of the step proved in {options.kmax} inflations")
                continue
            if res.alive[j] == 0:
                status[r] = EMPTY
                out.stop("empty", k + 1, t, "no pose is consistent with the measured joints")
                continue
        xn = _keep(res.x, x_pred, np.ones(len(idx), bool))
        vn = _keep(res.v, v_pred, np.ones(len(idx), bool))
        wx = max_width(xn)
        wv = max_width(vn)
        for j, r in enumerate(idx):
            if status[r] != RUNNING:
                continue
            t = _time(steps, k, r)
            out = outcomes[r]
            row = {
                "step": k + 1,
                "time": t,
                "x_lo": xn.lo[j, 0], "x_hi": xn.hi[j, 0], "y_lo": xn.lo[j, 1], "y_hi": xn.hi[j, 1],
                "vx_lo": vn.lo[j, 0], "vx_hi": vn.hi[j, 0], "vy_lo": vn.lo[j, 1], "vy_hi": vn.hi[j, 1],
                # Algorithm 1's enclosure of the whole step [t_{k-1}, t_k]
                "xw_lo": res.x_whole.lo[j, 0], "xw_hi": res.x_whole.hi[j, 0],
                "yw_lo": res.x_whole.lo[j, 1], "yw_hi": res.x_whole.hi[j, 1],
                "vxw_lo": res.v_whole.lo[j, 0], "vxw_hi": res.v_whole.hi[j, 0],
                "vyw_lo": res.v_whole.lo[j, 1], "vyw_hi": res.v_whole.hi[j, 1],
                "pred_pose_width": float(w_pred_x[j]),
                "pred_vel_width": float(w_pred_v[j]),
                "pose_width": float(wx[j]),
                "vel_width": float(wv[j]),
                "pose_efficiency": _efficiency(wx[j], w_pred_x[j]),
                "vel_efficiency": _efficiency(wv[j], w_pred_v[j]),
                "mode": int(res.mode[j]),
                "unique": bool(res.unique[j]),
                "cells": int(res.alive[j]),
                "near_type1": bool(res.near_type1[j]),
                "flow_iterations": int(res.iterations[j]),
            }
            out.record(row, on_steps, r)
            if wx[j] > options.diverged_width or not inside[j]:
                status[r] = DIVERGED
                why = "left the workspace" if not inside[j] else f"pose box wider than {options.diverged_width} m"
                out.stop("diverged", k + 1, t, why)
            elif k == lengths[r] - 1:
                ok = out.last_mode != 0 and res.mode[j] != 0 and wx[j] <= options.success_width
                status[r] = SUCCESS if ok else DIVERGED
                out.stop(
                    "success" if ok else "diverged",
                    k + 1,
                    t,
                    "" if ok else "final mode not certified or final pose box wider than the success width",
                )
        x = _scatter(x, idx, xn)
        v = _scatter(v, idx, vn)
        if progress is not None:
            progress(k + 1, kmax_all)
    for out in outcomes:
        out.finish()
    return outcomes


def _stepper(robot: RobotModel, options: TrackOptions):
    """The step function: the robot's compiled one when asked for and offered;
    a baseline's (``tracker/baselines.py``) when ``options.method`` names one."""
    if options.method != "dynamics":
        from ampt_cli.tracker.baselines import baseline_stepper

        return baseline_stepper(robot, options)
    fused = getattr(robot, "fused_step", None)
    if options.backend == "numpy" or fused is None:
        if options.backend == "fused":
            raise ValueError("this robot model offers no fused step")
        return lambda params, inp, opts: generic_step(robot, params, inp, opts)
    return fused


def _efficiency(after: float, before: float) -> float:
    """Relative width reduction of the contraction (the paper's Fig. 5)."""
    if not np.isfinite(before) or before <= 0:
        return float("nan")
    return float(1.0 - after / before)


def _keep(new: Interval, old: Interval, mask: np.ndarray) -> Interval:
    """``new`` rows where ``mask`` and not empty, else ``old``."""
    m = (mask & ~np.any(np.isnan(new.lo), axis=-1))[:, None]
    return Interval._unsafe(np.where(m, new.lo, old.lo), np.where(m, new.hi, old.hi))


def _scatter(full: Interval, idx: np.ndarray, part: Interval) -> Interval:
    lo, hi = full.lo.copy(), full.hi.copy()
    lo[idx] = part.lo
    hi[idx] = part.hi
    return Interval._unsafe(lo, hi)

