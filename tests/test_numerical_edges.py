"""Numerical edges: a defensible verdict and no exception.

Recordings made kinematically (exact inverse kinematics of a smooth path,
torques from the identified inverse dynamic model, truncating encoders), so
the true pose is known:

- a move through a Type 1 singularity (leg 1 fully stretched);
- a start on the Type 2 locus;
- a robot standing still for a minute;
- a joint that does not move at all.

Every recording satisfies the hypotheses of a certificate (exact
kinematics, torques from the identified model, encoder error within one
count, the config's bounds), so the true state is never refuted: no run may
end ``empty``, a certified mode must be the true one, the true pose must lie
in every box.  Each test then asserts the verdict its physics forces:

- standing still or one joint held, far from both singularities: the joints
  alone pin the pose to well under the success width, so ``success`` in the
  true mode (+1);
- at rest on the Type 2 locus, the other assembly mode of the same joints is
  an equally good explanation of every sample: no step before the motion
  may be certified, and a final certificate can only be the mode moved into;
- at the Type 1 singularity the stretched leg's joint acceleration grows as
  (t1 − t)^(−1/2): a run may stop there (``diverged``, never because both
  modes remain: the other mode's pose is centimetres away), and a run that
  gets past the stretched pose must have flagged it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from kinematic_logs import TS, WORKING, XI, smooth, write_log
from ampt_cli.pipeline import track_log
from ampt_cli.robots.fivebar import point as fp

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"
SUCCESS_WIDTH = 0.005  # configs/dextar.toml [tracker] success_width (m)
BOTH_MODES = "both assembly modes"  # the reason of a run that ends with a branch of each mode


def _check(log: Path, x: np.ndarray, tmp: Path):
    """Track ``log``; the properties every recording here must satisfy. Returns (summary, steps)."""
    res = track_log(log, CONFIG, out_dir=tmp / (log.stem + ".out"))
    s = res.summary
    # the hypotheses hold, so the truth is never refuted: `empty` would be a soundness failure
    assert s["verdict"] in ("success", "diverged"), (s["verdict"], s["reason"])
    steps = pd.read_parquet(tmp / (log.stem + ".out") / "steps.parquet")
    k = steps["step"].to_numpy()
    assert np.all((steps.x_lo <= x[k, 0]) & (x[k, 0] <= steps.x_hi)), "true x outside a box"
    assert np.all((steps.y_lo <= x[k, 1]) & (x[k, 1] <= steps.y_hi)), "true y outside a box"
    q = fp.ik(x[k], XI, WORKING)
    true_mode = np.sign(fp.det_A(x[k], q, XI))
    certified = steps["mode"].to_numpy() != 0
    assert np.all(steps["mode"].to_numpy()[certified] == true_mode[certified]), "wrong mode certified"
    if s["verdict"] == "success":
        end = fp.ik(x[-1:], XI, WORKING)
        assert s["final_mode"] == np.sign(fp.det_A(x[-1:], end, XI))[0], "success in a mode the robot is not in"
        assert s["final_pose_width"] <= SUCCESS_WIDTH
    return s, steps


def _true_margins(x: np.ndarray) -> tuple[float, float]:
    """Along the true path: min |det A| and min |B_ii| (point model), how far from Type 2 and Type 1."""
    q = fp.ik(x, XI, WORKING)
    return float(np.min(np.abs(fp.det_A(x, q, XI)))), float(np.min(np.abs(fp.b_diag(x, q, XI))))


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
    q = fp.ik(xs, XI, WORKING)
    stretched = np.abs(fp.b_diag(xs, q, XI)[:, 0]) < 1e-12  # leg 1 exactly stretched: B_11 = 0
    assert stretched.any()
    s, steps = _check(log, xs, tmp_path)
    # the path stays far from Type 2 (det A >= 0.02) and the other mode's pose of the same joints is
    # centimetres away, outside the initial box: a stop is never "both assembly modes remain"
    other = fp.fk(q[:1], XI, -1)[0]
    assert np.hypot(*(other - xs[0])) > 0.02 and _true_margins(xs)[0] > 0.02
    assert BOTH_MODES not in s["reason"]
    assert s["final_mode"] in (0, 1) and s["start_mode"] == 1
    # a run that tracked a step where the truth is stretched holds B_11 = 0 in that box: near_type1
    # errs on the safe side, so those steps must be flagged
    reached = np.isin(np.flatnonzero(stretched), steps["step"].to_numpy()).any()
    if reached:
        assert s["type1_steps"] > 0, "tracked through the stretched pose without flagging Type 1"
    else:  # it stopped on the way in, where the stretched leg's q̈ grows without bound
        assert s["verdict"] == "diverged" and s["stop_time"] <= t[stretched][0] + TS


def test_start_on_the_type2_locus(tmp_path):
    """Starts at rest on det A = 0, moves 20 mm up into the +1 mode."""
    t = np.arange(0.0, 0.8, TS)
    y0 = 0.08449  # the nominal locus point on the symmetry axis
    p, dp, ddp = smooth(t, 0.1, 0.6)
    x = np.stack([np.zeros_like(t), y0 + 0.02 * p], -1)
    v = np.stack([np.zeros_like(t), 0.02 * dp], -1)
    a = np.stack([np.zeros_like(t), 0.02 * ddp], -1)
    log, xs = write_log(tmp_path, "onlocus", t, x, v, a, box=0.002)
    # at rest on the locus the two assembly modes of the same joints coincide (both inside the
    # initial box): each is consistent with every sample before the motion starts (same joints, zero
    # velocity, the same torques), so no step before t = 0.1 s can be certified
    q0 = fp.ik(xs[:1], XI, WORKING)
    for mode in (-1, 1):
        assert np.all(np.abs(fp.fk(q0, XI, mode)[0] - xs[0]) < 0.002)
    s, steps = _check(log, xs, tmp_path)
    assert s["start_mode"] == 0  # a box around the locus cannot be certified
    at_rest = steps["time"].to_numpy() < 0.1
    assert at_rest.any() and np.all(steps["mode"].to_numpy()[at_rest] == 0), "certified a mode while at rest on the locus"
    assert s["undecided_steps"] >= int(at_rest.sum())
    # it moves 20 mm into the +1 mode: a certificate can only be +1 (checked by _check), never -1
    assert s["final_mode"] in (0, 1) and s["last_certified_mode"] in (0, 1, None)


def test_standing_still_for_a_minute(tmp_path):
    t = np.arange(0.0, 60.0, TS)
    x = np.tile([0.09, 0.068], (len(t), 1))
    z = np.zeros_like(x)
    log, xs = write_log(tmp_path, "still", t, x, z, z)
    s, _ = _check(log, xs, tmp_path)
    # (0.09, 0.068) m, the homing pose in mode +1: far from both singularities, so the joints alone
    # pin the pose within the success width at every sample, however long the robot stays
    det_margin, b_margin = _true_margins(xs)
    assert det_margin > 0.02 and b_margin > 0.005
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
    # the path stays as far from both singularities as the standing-still pose, so the joints pin the
    # pose as tightly; joint 1 at rest only widens the dynamics (dry friction in [-Fs, Fs]), not the
    # kinematics: success in the true mode +1
    det_margin, b_margin = _true_margins(xs)
    assert det_margin > 0.02 and b_margin > 0.005
    s, _ = _check(log, xs, tmp_path)
    assert s["verdict"] == "success" and s["final_mode"] == 1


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
