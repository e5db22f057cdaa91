"""One simulated 3-RPR recording in memory: controller, true dynamics, acquisition, truth.

:func:`run_simulation` returns everything in memory (:class:`Rpr3SimData`);
:mod:`ampt_cli.simulate.rpr3_recording` puts it on disk.  The random
generator is seeded once and consumed in a fixed order (true robot, then
force noise), so a seed determines the recording.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ampt_cli.errors import ConfigError
from ampt_cli.robots.rpr3 import point as rp
from ampt_cli.simulate.acquisition import quantize_counts
from ampt_cli.simulate.rpr3_controller import ComputedForce
from ampt_cli.simulate.rpr3_dynamics import Integrator, leg_wrench, pose_dynamics
from ampt_cli.simulate.rpr3_model_error import model_error
from ampt_cli.simulate.rpr3_setup import Rpr3Setup
from ampt_cli.simulate.rpr3_trajectory import Rpr3Trajectory, build_trajectory
from ampt_cli.simulate.rpr3_truth import Rpr3TrueRobot, draw_true_robot
from ampt_cli.simulate.run import mode_crossings

__all__ = ["Rpr3SimData", "run_simulation"]


@dataclass
class Rpr3SimData:
    """A simulated 3-RPR recording in memory (arrays at the controller rate unless noted)."""

    kind: str
    seed: int
    alpha_deg: float
    v_sing: float
    setup: Rpr3Setup
    robot: Rpr3TrueRobot
    trajectory: Rpr3Trajectory
    log_period: float
    control_period: float
    time: np.ndarray  # (N,) controller instants
    x: np.ndarray  # (N, 3) true pose (x, y, φ)
    v: np.ndarray  # (N, 3)
    acc: np.ndarray  # (N, 3) ẍ just after the instant (under the held force)
    q: np.ndarray  # (N, 3) encoder coordinate ρ − δ_true
    qd: np.ndarray
    qdd: np.ndarray
    f: np.ndarray  # (N, 3) command (logged)
    f_applied: np.ndarray  # command + noise (what acts)
    saturated: np.ndarray  # (N,) bool
    mode: np.ndarray  # (N,) int8, sign det A (true geometry)
    det_norm: np.ndarray  # (N,) normalised det A (true geometry)
    log_index: np.ndarray  # indices of the logged instants
    q_log: np.ndarray  # (n, 3) quantised leg readings (m)
    crossing_times: list[float] = field(default_factory=list)
    start_mode: int = 0
    final_mode: int = 0
    model_error: dict = field(default_factory=dict)
    substeps: int = 0

    @property
    def t_log(self) -> np.ndarray:
        return np.arange(len(self.log_index)) * self.log_period

    @property
    def count(self) -> float:
        """Encoder count εq (m)."""
        return 1.0 / self.setup.counts_per_m


def _rates(setup: Rpr3Setup) -> tuple[float, float, int, int]:
    s = setup.settings
    ts, tc = setup.period, s.control_period
    ratio = ts / tc
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ConfigError(f"{setup.source}: simulator.control_period: {tc:g} s does not divide the log period "
                          f"sampling.period = {ts:g} s (expected e.g. 0.001 for a 4 ms log)")
    return ts, tc, round(ratio), round(tc / s.integrator_step)


def run_simulation(kind: str, setup: Rpr3Setup, seed: int, alpha_deg: float, v_sing: float) -> Rpr3SimData:
    """Simulate one 3-RPR recording of ``kind`` (see :mod:`ampt_cli.simulate.rpr3_trajectory`)."""
    s = setup.settings
    ts, tc, ratio, sub = _rates(setup)
    h = tc / sub
    rng = np.random.default_rng(seed)
    robot = draw_true_robot(setup, rng)
    traj = build_trajectory(kind, s, setup.nominal, alpha_deg, v_sing)
    n_ctrl = math.ceil(traj.duration / ts - 1e-9) * ratio  # a whole number of log periods
    t = np.arange(n_ctrl + 1) * tc
    xd, vd, ad = traj(t)
    noise = rng.normal(0.0, s.force_noise, size=(n_ctrl + 1, 3)) if s.force_noise > 0 else np.zeros((n_ctrl + 1, 3))
    ctrl = ComputedForce(setup.nominal, setup.dynamics, s, setup.f_max)
    integ = Integrator(robot)
    x0 = traj.start
    state = (float(x0[0]), float(x0[1]), float(x0[2]), 0.0, 0.0, 0.0)
    X = np.empty((n_ctrl + 1, 3))
    V = np.empty((n_ctrl + 1, 3))
    F = np.empty((n_ctrl + 1, 3))
    SAT = np.zeros(n_ctrl + 1, dtype=bool)
    FINE = np.empty((n_ctrl * sub + 1, 3))
    j = 0
    for k in range(n_ctrl + 1):
        x = np.array(state[:3])
        v = np.array(state[3:])
        X[k], V[k] = x, v
        F[k], SAT[k] = ctrl(x, v, xd[k], vd[k], ad[k])
        FINE[j] = x
        j += 1
        if k == n_ctrl:
            break
        applied = F[k] + noise[k]
        for i in range(sub):
            state = integ.step(state, applied, h)
            if i < sub - 1:
                FINE[j] = state[:3]
                j += 1
        if not all(math.isfinite(c) for c in state):
            raise ConfigError(f"{setup.source}: simulator: the true robot's motion blew up at t = {t[k]:.3f} s "
                              "(expected gentler settings: a_max, gains)")
    applied_all = F + noise
    dynres = pose_dynamics(robot, X, V, applied_all)
    g = rp.det_A(X, None, robot.xi)
    mode = np.sign(g).astype(np.int8)
    t_fine = np.arange(len(FINE)) * h
    crossings = mode_crossings(t_fine, rp.det_A(FINE, None, robot.xi))
    log_index = np.arange(0, n_ctrl + 1, ratio)
    q_log = quantize_counts(dynres.q[log_index], setup.counts_per_m, s.quantization)
    err = model_error(X, dynres.acc, dynres.q, dynres.qd, dynres.qdd, F, robot.xi, setup.dynamics, setup.f_max,
                      velocity_tolerance=1.0 / setup.counts_per_m / ts, leg=leg_wrench(robot, X, V, dynres.acc))
    nz = mode[mode != 0]
    return Rpr3SimData(
        kind=kind, seed=seed, alpha_deg=float(alpha_deg), v_sing=float(v_sing), setup=setup, robot=robot,
        trajectory=traj, log_period=ts, control_period=tc, time=t, x=X, v=V, acc=dynres.acc, q=dynres.q,
        qd=dynres.qd, qdd=dynres.qdd, f=F, f_applied=applied_all, saturated=SAT, mode=mode,
        det_norm=rp.det_A_normalised(X, None, robot.xi), log_index=log_index, q_log=q_log,
        crossing_times=crossings, start_mode=int(nz[0]) if nz.size else 0, final_mode=int(nz[-1]) if nz.size else 0,
        model_error=err, substeps=integ.substeps,
    )
