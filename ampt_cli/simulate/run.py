"""One simulated recording: controller, true dynamics, acquisition, truth.

:func:`run_simulation` returns everything in memory (:class:`SimData`);
:mod:`ampt_cli.simulate.writer` puts it on disk.  The random generator is
seeded once and consumed in a fixed order (true robot, then torque noise),
so a seed determines the recording.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ampt_cli.config.schema import Config
from ampt_cli.errors import ConfigError
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.simulate.acquisition import count_size, quantize
from ampt_cli.simulate.controller import ComputedTorque
from ampt_cli.simulate.dynamics import Integrator, pose_dynamics
from ampt_cli.simulate.model_error import model_error
from ampt_cli.simulate.settings import SimSettings, simulator_settings
from ampt_cli.simulate.trajectory import Trajectory, build_trajectory
from ampt_cli.simulate.truth_robot import TrueRobot, draw_true_robot, identified_dyn, mid, nominal_xi

__all__ = ["SimData", "run_simulation", "mode_crossings"]


@dataclass
class SimData:
    """A simulated recording in memory (arrays at the controller rate unless noted)."""

    kind: str
    seed: int
    alpha_deg: float
    v_sing: float
    settings: SimSettings
    robot: TrueRobot
    trajectory: Trajectory
    log_period: float
    control_period: float
    counts_per_rev: int
    tau_max: float
    time: np.ndarray  # (N,) controller instants
    x: np.ndarray  # (N, 2) true pose
    v: np.ndarray
    acc: np.ndarray  # ẍ just after the instant (under the held torque)
    q: np.ndarray  # tracker joints θ − δ_true
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray  # command (logged)
    tau_applied: np.ndarray  # command + noise (what acts)
    saturated: np.ndarray  # (N,) bool
    mode: np.ndarray  # (N,) int8, sign det A (true geometry)
    log_index: np.ndarray  # indices of the logged instants
    q_log: np.ndarray  # (n, 2) quantised
    crossing_times: list[float] = field(default_factory=list)
    start_mode: int = 0
    final_mode: int = 0
    model_error: dict = field(default_factory=dict)
    substeps: int = 0

    @property
    def t_log(self) -> np.ndarray:
        return np.arange(len(self.log_index)) * self.log_period


def mode_crossings(t, g) -> list[float]:
    """Instants where ``g`` (det A along the motion) changes sign, linearly interpolated."""
    sg = np.sign(g)
    idx = np.nonzero(sg[1:] * sg[:-1] < 0)[0]
    out = []
    for i in idx:
        ga, gb = g[i], g[i + 1]
        out.append(float(t[i] + (t[i + 1] - t[i]) * ga / (ga - gb)))
    return out


def _rates(config: Config, s: SimSettings) -> tuple[float, float, int, int]:
    ts = mid(config.sampling.period)
    tc = s.control_period
    ratio = ts / tc
    if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
        raise ConfigError(f"{config.source}: simulator.control_period: {tc:g} s does not divide the log period "
                          f"sampling.period = {ts:g} s (expected e.g. 0.001 for a 4 ms log)")
    sub = round(tc / s.integrator_step)
    return ts, tc, round(ratio), sub


def run_simulation(kind: str, config: Config, seed: int, alpha_deg: float, v_sing: float,
                   settings: SimSettings | None = None) -> SimData:
    """Simulate one recording of ``kind`` (see :mod:`ampt_cli.simulate.trajectory`)."""
    s = settings or simulator_settings(config)
    ts, tc, ratio, sub = _rates(config, s)
    h = tc / sub
    rng = np.random.default_rng(seed)
    robot = draw_true_robot(config, s, rng)
    xi_nom = nominal_xi(config)
    dyn = identified_dyn(config)
    working = tuple(int(w) for w in config.robot.working_modes)
    tau_max = mid(config.robot.tau_max)
    traj = build_trajectory(kind, s, xi_nom, working, alpha_deg, v_sing)
    n_ctrl = math.ceil(traj.duration / ts - 1e-9) * ratio  # control periods, a whole number of log periods
    t = np.arange(n_ctrl + 1) * tc
    xd, vd, ad = traj(t)
    noise = rng.normal(0.0, s.torque_noise, size=(n_ctrl + 1, 2)) if s.torque_noise > 0 else np.zeros((n_ctrl + 1, 2))
    ctrl = ComputedTorque(xi_nom, dyn, working, s, tau_max)
    integ = Integrator(robot)
    x0 = traj.start
    if not np.all(np.isfinite(fp.ik(x0, robot.xi, robot.working))):
        raise ConfigError(f"{config.source}: simulator: the start pose {list(x0)} is out of reach of the true robot "
                          "(expected a smaller geometry_spread)")
    state = (float(x0[0]), float(x0[1]), 0.0, 0.0)
    X = np.empty((n_ctrl + 1, 2))
    V = np.empty((n_ctrl + 1, 2))
    TAU = np.empty((n_ctrl + 1, 2))
    SAT = np.zeros(n_ctrl + 1, dtype=bool)
    FINE = np.empty((n_ctrl * sub + 1, 2))
    j = 0
    for k in range(n_ctrl + 1):
        x = np.array(state[:2])
        v = np.array(state[2:])
        X[k], V[k] = x, v
        tau, sat = ctrl(x, v, xd[k], vd[k], ad[k])
        TAU[k], SAT[k] = tau, sat
        FINE[j] = x
        j += 1
        if k == n_ctrl:
            break
        applied = tau + noise[k]
        for _ in range(sub):
            state = integ.step(state, applied, h)
            if _ < sub - 1:
                FINE[j] = state[:2]
                j += 1
        if not all(math.isfinite(c) for c in state):
            raise ConfigError(f"{config.source}: simulator: the true robot left its workspace at t = {t[k]:.3f} s "
                              "(expected gentler settings: a_max, gains)")
    applied_all = TAU + noise
    dynres = pose_dynamics(robot, X, V, applied_all)
    g = fp.det_A(X, dynres.q, robot.xi)
    mode = np.sign(g).astype(np.int8)
    t_fine = np.arange(len(FINE)) * h
    qf = fp.ik(FINE, robot.xi, robot.working)
    crossings = mode_crossings(t_fine, fp.det_A(FINE, qf, robot.xi))
    log_index = np.arange(0, n_ctrl + 1, ratio)
    q_log = quantize(dynres.q[log_index], config.encoder.counts_per_rev, s.quantization)
    err = model_error(X, dynres.acc, dynres.q, dynres.qd, dynres.qdd, TAU, robot.xi, dyn, tau_max,
                      velocity_tolerance=count_size(config.encoder.counts_per_rev) / ts)
    nz = mode[mode != 0]
    return SimData(
        kind=kind, seed=seed, alpha_deg=float(alpha_deg), v_sing=float(v_sing), settings=s, robot=robot,
        trajectory=traj, log_period=ts, control_period=tc, counts_per_rev=config.encoder.counts_per_rev,
        tau_max=tau_max, time=t, x=X, v=V, acc=dynres.acc, q=dynres.q, qd=dynres.qd, qdd=dynres.qdd, tau=TAU,
        tau_applied=applied_all, saturated=SAT, mode=mode, log_index=log_index, q_log=q_log,
        crossing_times=crossings, start_mode=int(nz[0]) if nz.size else 0, final_mode=int(nz[-1]) if nz.size else 0,
        model_error=err, substeps=integ.substeps,
    )
