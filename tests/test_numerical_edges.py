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

from kinematic_logs import TS, WORKING, XI, smooth, write_log
from ampt_cli.pipeline import track_log
from ampt_cli.robots import fivebar_point as fp

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"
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
    p, dp, ddp = smooth(t, 0.1, 0.55)
    p2, dp2, ddp2 = smooth(t, 0.65, 1.1)
    r = 0.165 + (r_far - 0.165) * (p - p2)
    dr = (r_far - 0.165) * (dp - dp2)
    ddr = (r_far - 0.165) * (ddp - ddp2)
    x = a1 + r[:, None] * u
    v = dr[:, None] * u
    acc = ddr[:, None] * u
    log, xs = write_log(tmp_path, "type1", t, x, v, acc, numeric=True)
    s = _check(log, xs, tmp_path)
    assert s["type1_steps"] > 0 or s["verdict"] != "success"


def test_start_on_the_type2_locus(tmp_path):
    """Starts at rest on det A = 0, moves 20 mm up into the +1 mode."""
    t = np.arange(0.0, 0.8, TS)
    y0 = 0.08449  # the nominal locus point on the symmetry axis
    p, dp, ddp = smooth(t, 0.1, 0.6)
    x = np.stack([np.zeros_like(t), y0 + 0.02 * p], -1)
    v = np.stack([np.zeros_like(t), 0.02 * dp], -1)
    a = np.stack([np.zeros_like(t), 0.02 * ddp], -1)
    log, xs = write_log(tmp_path, "onlocus", t, x, v, a, box=0.002)
    s = _check(log, xs, tmp_path)
    assert s["start_mode"] == 0  # a box around the locus cannot be certified


def test_standing_still_for_a_minute(tmp_path):
    t = np.arange(0.0, 60.0, TS)
    x = np.tile([0.09, 0.068], (len(t), 1))
    z = np.zeros_like(x)
    log, xs = write_log(tmp_path, "still", t, x, z, z)
    s = _check(log, xs, tmp_path)
    assert s["verdict"] == "success" and s["final_mode"] == 1


def test_a_joint_that_does_not_move(tmp_path):
    """q1 held, q2 moves: the platform turns about elbow 1."""
    t = np.arange(0.0, 0.8, TS)
    q_home = fp.ik(np.array([0.09, 0.068]), XI, WORKING)
    p, dp, ddp = smooth(t, 0.1, 0.6)
    q = np.stack([np.full_like(t, q_home[0]), q_home[1] + 0.3 * p], -1)
    x = fp.fk(q, XI, fp.DEXTAR_HOMING_MODE)
    qd = np.stack([np.zeros_like(t), 0.3 * dp], -1)
    qdd = np.stack([np.zeros_like(t), 0.3 * ddp], -1)
    jac = fp.jacobian(x, q, XI)
    v = np.einsum("...ij,...j->...i", jac, qd)
    # ẍ by differentiating ẋ = J q̇ numerically along the exact path (smooth)
    a = np.gradient(v, t, axis=0)
    del qdd
    log, xs = write_log(tmp_path, "onejoint", t, x, v, a)
    s = _check(log, xs, tmp_path)
    assert s["verdict"] in ("success", "diverged")


@pytest.mark.parametrize("bad", ["nan", "inf"])
def test_nan_or_inf_torque_is_a_one_line_error(tmp_path, bad):
    from ampt_cli.errors import LogError

    t = np.arange(0.0, 0.2, TS)
    x = np.tile([0.09, 0.068], (len(t), 1))
    z = np.zeros_like(x)
    log, _ = write_log(tmp_path, "bad", t, x, z, z)
    lines = log.read_text().splitlines()
    cells = lines[5].split(",")
    cells[3] = bad
    lines[5] = ",".join(cells)
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(LogError, match=r"row 6.*tau1"):
        track_log(log, CONFIG)
