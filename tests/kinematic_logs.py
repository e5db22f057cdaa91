"""Recordings made kinematically for tests: exact inverse kinematics of a
smooth path, torques from the identified inverse dynamic model, truncating
34 000-count encoders, 250 Hz; the true pose is the path itself."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ampt_cli.robots.fivebar import point as fp

XI = np.array([0.09, 0.09, 0.09, 0.09, 0.118, 0.0, 0.0])
DYN = np.array([1.34e-2, 1.42e-2, 0.524, 0.534, 0.555, 5.19e-2, 5.48e-2])
TS = 0.004
COUNT = 2 * np.pi / 34000
WORKING = fp.DEXTAR_WORKING_MODES


def smooth(t: np.ndarray, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """0 -> 1 rest to rest over [t0, t1] (quintic), with its derivatives."""
    d = t1 - t0
    s = np.clip((t - t0) / d, 0.0, 1.0)
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    dp = (30 * s**2 - 60 * s**3 + 30 * s**4) / d
    ddp = (60 * s - 180 * s**2 + 120 * s**3) / d**2
    return p, dp, ddp


def write_log(tmp: Path, name: str, t, x, v, a, box=0.004, numeric=False) -> tuple[Path, np.ndarray]:
    q = fp.ik(x, XI, WORKING)
    assert np.all(np.isfinite(q)), "path out of reach"
    if numeric:  # at a Type 1 singularity Jinv is infinite: differentiate q itself
        qd = np.gradient(q, t, axis=0)
        qdd = np.gradient(qd, t, axis=0)
    else:
        qd = fp.joint_velocity(x, v, q, XI)
        qdd = fp.joint_acceleration(x, v, a, q, qd, XI)
    tau = fp.idm(x, a, q, qd, qdd, DYN, XI)
    ql = np.floor(q / COUNT) * COUNT
    log = tmp / f"{name}.csv"
    pd.DataFrame({"time": t, "q1": ql[:, 0], "q2": ql[:, 1], "tau1": tau[:, 0], "tau2": tau[:, 1]}).to_csv(
        log, index=False, float_format="%.17g"
    )
    log.with_suffix(".toml").write_text(
        f"[initial]\npose = [[{x[0, 0] - box}, {x[0, 0] + box}], [{x[0, 1] - box}, {x[0, 1] + box}]]\n"
        "velocity = [[-0.05, 0.05], [-0.05, 0.05]]\n"
    )
    return log, x
