"""Numerical edges: a defensible verdict and no exception.

Recordings made kinematically (exact inverse kinematics of a smooth path,
torques from the identified inverse dynamic model, truncating encoders), so
the true pose is known:

- a move through a Type 1 singularity (leg 1 fully stretched);
- a start on the Type 2 locus;
- a robot standing still for a minute;
- a joint that does not move at all.

Each must end in one of the three verdicts; a certified mode must be the
true one; the true pose must lie in every box.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ampt_cli.pipeline import track_log
from ampt_cli.robots import fivebar_point as fp

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"
XI = np.array([0.09, 0.09, 0.09, 0.09, 0.118, 0.0, 0.0])
DYN = np.array([1.34e-2, 1.42e-2, 0.524, 0.534, 0.555, 5.19e-2, 5.48e-2])
TS = 0.004
COUNT = 2 * np.pi / 34000
WORKING = fp.DEXTAR_WORKING_MODES


def _smooth(t: np.ndarray, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """0 -> 1 rest to rest over [t0, t1] (quintic), with its derivatives."""
    d = t1 - t0
    s = np.clip((t - t0) / d, 0.0, 1.0)
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    dp = (30 * s**2 - 60 * s**3 + 30 * s**4) / d
    ddp = (60 * s - 180 * s**2 + 120 * s**3) / d**2
    return p, dp, ddp


def _write(tmp: Path, name: str, t, x, v, a, box=0.004, numeric=False) -> tuple[Path, np.ndarray]:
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


def _check(log: Path, x: np.ndarray, tmp: Path):
    res = track_log(log, CONFIG, out_dir=tmp / (log.stem + ".out"))
    s = res.summary
    assert s["verdict"] in ("success", "diverged", "empty")
    steps = pd.read_parquet(tmp / (log.stem + ".out") / "steps.parquet")
    k = steps["step"].to_numpy()
    assert np.all((steps.x_lo <= x[k, 0]) & (x[k, 0] <= steps.x_hi)), "true x outside a box"
    assert np.all((steps.y_lo <= x[k, 1]) & (x[k, 1] <= steps.y_hi)), "true y outside a box"
    q = fp.ik(x[k], XI, WORKING)
    true_mode = np.sign(fp.det_A(x[k], q, XI))
    certified = steps["mode"].to_numpy() != 0
    assert np.all(steps["mode"].to_numpy()[certified] == true_mode[certified]), "wrong mode certified"
    return s


def test_move_through_a_type1_singularity(tmp_path):
    """Leg 1 stretched: the platform reaches |P - A1| = l11 + l12 and comes back."""
    t = np.arange(0.0, 1.2, TS)
    a1 = np.array([-0.059, 0.0])
    u = np.array([np.cos(0.35), np.sin(0.35)])
    r_far = 0.18  # l11 + l12: fully stretched
    p, dp, ddp = _smooth(t, 0.1, 0.55)
    p2, dp2, ddp2 = _smooth(t, 0.65, 1.1)
    r = 0.165 + (r_far - 0.165) * (p - p2)
    dr = (r_far - 0.165) * (dp - dp2)
    ddr = (r_far - 0.165) * (ddp - ddp2)
    x = a1 + r[:, None] * u
    v = dr[:, None] * u
    acc = ddr[:, None] * u
    log, xs = _write(tmp_path, "type1", t, x, v, acc, numeric=True)
    s = _check(log, xs, tmp_path)
    assert s["type1_steps"] > 0 or s["verdict"] != "success"


def test_start_on_the_type2_locus(tmp_path):
    """Starts at rest on det A = 0, moves 20 mm up into the +1 mode."""
    t = np.arange(0.0, 0.8, TS)
    y0 = 0.08449  # the nominal locus point on the symmetry axis
    p, dp, ddp = _smooth(t, 0.1, 0.6)
    x = np.stack([np.zeros_like(t), y0 + 0.02 * p], -1)
    v = np.stack([np.zeros_like(t), 0.02 * dp], -1)
    a = np.stack([np.zeros_like(t), 0.02 * ddp], -1)
    log, xs = _write(tmp_path, "onlocus", t, x, v, a, box=0.002)
    s = _check(log, xs, tmp_path)
    assert s["start_mode"] == 0  # a box around the locus cannot be certified


def test_standing_still_for_a_minute(tmp_path):
    t = np.arange(0.0, 60.0, TS)
    x = np.tile([0.09, 0.068], (len(t), 1))
    z = np.zeros_like(x)
    log, xs = _write(tmp_path, "still", t, x, z, z)
    s = _check(log, xs, tmp_path)
    assert s["verdict"] == "success" and s["final_mode"] == 1


def test_a_joint_that_does_not_move(tmp_path):
    """q1 held, q2 moves: the platform turns about elbow 1."""
    t = np.arange(0.0, 0.8, TS)
    q_home = fp.ik(np.array([0.09, 0.068]), XI, WORKING)
    p, dp, ddp = _smooth(t, 0.1, 0.6)
    q = np.stack([np.full_like(t, q_home[0]), q_home[1] + 0.3 * p], -1)
    x = fp.fk(q, XI, fp.DEXTAR_HOMING_MODE)
    qd = np.stack([np.zeros_like(t), 0.3 * dp], -1)
    qdd = np.stack([np.zeros_like(t), 0.3 * ddp], -1)
    jac = fp.jacobian(x, q, XI)
    v = np.einsum("...ij,...j->...i", jac, qd)
    # ẍ by differentiating ẋ = J q̇ numerically along the exact path (smooth)
    a = np.gradient(v, t, axis=0)
    del qdd
    log, xs = _write(tmp_path, "onejoint", t, x, v, a)
    s = _check(log, xs, tmp_path)
    assert s["verdict"] in ("success", "diverged")


@pytest.mark.parametrize("bad", ["nan", "inf"])
def test_nan_or_inf_torque_is_a_one_line_error(tmp_path, bad):
    from ampt_cli.errors import LogError

    t = np.arange(0.0, 0.2, TS)
    x = np.tile([0.09, 0.068], (len(t), 1))
    z = np.zeros_like(x)
    log, _ = _write(tmp_path, "bad", t, x, z, z)
    lines = log.read_text().splitlines()
    cells = lines[5].split(",")
    cells[3] = bad
    lines[5] = ",".join(cells)
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(LogError, match=r"row 6.*tau1"):
        track_log(log, CONFIG)
