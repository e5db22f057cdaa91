"""The baseline trackers: vmax (eq. 2), amax (eqs. 3-4) and point Newton.

- the crude boxes of vmax / amax enclose every motion that respects the
  bound, at t_k and over the whole step (hypothesis);
- on the shipped sample logs (whose true motion respects the default
  bounds, checked first) the vmax and amax boxes contain the true pose and
  velocity at every step where they did not stop, the 1 kHz truth lies in
  their whole-step boxes, and no wrong mode is ever certified;
- point Newton converges to the closed-form FK pose of its mode, and its
  verdict is always "no certificate".
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ampt_cli.config import config_for_log
from ampt_cli.interval import Interval
from ampt_cli.io import read_recording
from ampt_cli.pipeline import prepare_run
from ampt_cli.robots.fivebar import point as fp
from ampt_cli.robots import make_robot
from ampt_cli.tracker import TrackOptions, track_batch
from ampt_cli.tracker.baselines import amax_crude, check_bound, vmax_crude
from ampt_cli.tracker.newton_point import NO_CERTIFICATE, newton_solve, track_newton

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "dextar.toml"
LOGS = sorted(p for p in (ROOT / "sample_logs").glob("*.csv") if p.name != "manifest.csv")
VMAX, AMAX = 1.5, 60.0  # the [baselines] defaults


# -- crude boxes ---------------------------------------------------------------
def _motion(draw_a, x0, v0, h, n=64):
    """x(t), v(t) on a grid of [0, h] under a piecewise-constant acceleration."""
    dt = h / n
    xs, vs = [x0.copy()], [v0.copy()]
    x, v = x0.copy(), v0.copy()
    for a in draw_a:
        x = x + v * dt + 0.5 * a * dt * dt
        v = v + a * dt
        xs.append(x)
        vs.append(v)
    return np.array(xs), np.array(vs)


def _inside(box: Interval, pts: np.ndarray) -> bool:
    return bool(np.all((box.lo[0] <= pts) & (pts <= box.hi[0])))


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    h=st.floats(1e-4, 1e-2),
    bound=st.floats(0.5, 100.0),
)
def test_amax_crude_boxes_hold_every_bounded_motion(seed, h, bound):
    rng = np.random.default_rng(seed)
    x0c, v0c = rng.uniform(-0.1, 0.1, 2), rng.uniform(-1, 1, 2)
    rx, rv = rng.uniform(0, 1e-3, 2), rng.uniform(0, 0.1, 2)
    x = Interval((x0c - rx)[None], (x0c + rx)[None])
    v = Interval((v0c - rv)[None], (v0c + rv)[None])
    hb = Interval(np.array([h]))
    x_whole, v_whole, x_end, v_end = amax_crude(x, v, hb, bound)
    for _ in range(4):  # starts anywhere in the boxes, |a_i| <= bound, bang-bang included
        start_x = rng.uniform(x.lo[0], x.hi[0])
        start_v = rng.uniform(v.lo[0], v.hi[0])
        acc = rng.choice([-bound, bound, 0.0], size=(64, 2)) * rng.uniform(0.0, 1.0, (64, 1)) ** 0.2
        xs, vs = _motion(acc, start_x, start_v, h)
        assert _inside(x_whole, xs) and _inside(v_whole, vs)
        assert _inside(x_end, xs[-1:]) and _inside(v_end, vs[-1:])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), h=st.floats(1e-4, 1e-2), bound=st.floats(0.1, 5.0))
def test_vmax_crude_box_holds_every_bounded_motion(seed, h, bound):
    rng = np.random.default_rng(seed)
    c, r = rng.uniform(-0.1, 0.1, 2), rng.uniform(0, 1e-3, 2)
    x = Interval((c - r)[None], (c + r)[None])
    x_whole, v_whole, x_end, _ = vmax_crude(x, Interval(np.array([h])), bound)
    vel = rng.uniform(-bound, bound, (64, 2))
    xs = rng.uniform(x.lo[0], x.hi[0]) + np.cumsum(vel * h / 64, axis=0)
    assert _inside(x_whole, xs) and _inside(x_end, xs[-1:])
    assert _inside(v_whole, vel)


def test_amax_pose_box_is_taylor_with_remainder():
    """A point start: the box is exactly x + h v ± amax h²/2 (up to outward rounding)."""
    x = Interval(np.array([[0.01, 0.1]]))
    v = Interval(np.array([[0.5, -0.2]]))
    _, _, x_end, v_end = amax_crude(x, v, Interval(np.array([0.004])), 60.0)
    np.testing.assert_allclose(x_end.lo[0], [0.01 + 0.002 - 4.8e-4, 0.1 - 0.0008 - 4.8e-4], rtol=1e-12)
    np.testing.assert_allclose(v_end.hi[0], [0.5 + 0.24, -0.2 + 0.24], rtol=1e-12)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_a_bound_must_be_positive_and_finite(bad):
    with pytest.raises(ValueError, match="vmax must be a finite bound > 0"):
        check_bound(bad, "vmax")


def test_unknown_method_is_refused_by_the_tracker():
    cfg = config_for_log(CONFIG, LOGS[0])
    robot = make_robot(cfg.robot)
    rec = read_recording(LOGS[0], cfg.log, cfg.sampling, cfg.encoder)
    spec = prepare_run(rec, cfg, robot)
    with pytest.raises(ValueError, match="no interval step for method 'newton'"):
        track_batch(robot, [spec], TrackOptions(method="newton"))


# -- the sample logs -------------------------------------------------------------
@pytest.fixture(scope="module")
def sample_runs():
    """vmax and amax on every sample log, one batch per method."""
    cfg = config_for_log(CONFIG, LOGS[0])
    robot = make_robot(cfg.robot)
    specs = []
    for log in LOGS:
        c = config_for_log(CONFIG, log)
        rec = read_recording(log, c.log, c.sampling, c.encoder)
        specs.append(prepare_run(rec, c, robot))
    base = TrackOptions.from_settings(cfg.tracker, robot.param_names)
    return {
        m: track_batch(robot, specs, dataclasses.replace(base, method=m, vmax=VMAX, amax=AMAX)) for m in ("vmax", "amax")
    }


def _truth(log: Path):
    base = log.with_suffix("")
    return pd.read_parquet(f"{base}.truth.parquet"), pd.read_parquet(f"{base}.truth-fine.parquet")


@pytest.mark.parametrize("log", LOGS, ids=lambda p: p.stem)
def test_sample_motion_respects_the_default_bounds(log):
    _, fine = _truth(log)
    assert np.abs(fine[["vx", "vy"]].to_numpy()).max() < VMAX
    assert np.abs(fine[["ax", "ay"]].to_numpy()).max() < AMAX


@pytest.mark.parametrize("method", ["vmax", "amax"])
@pytest.mark.parametrize("index", range(len(LOGS)), ids=[p.stem for p in LOGS])
def test_baseline_boxes_contain_the_truth(sample_runs, method, index):
    log = LOGS[index]
    out = sample_runs[method][index]
    truth, fine = _truth(log)
    by_time = {round(t, 9): i for i, t in enumerate(truth.time.to_numpy())}
    ft = fine.time.to_numpy()
    assert out.rows, f"{method} tracked no step of {log.stem}"
    for row in out.rows:
        i = by_time[round(row["time"], 9)]
        tr = truth.iloc[i]
        for c in ("x", "y", "vx", "vy"):
            assert row[f"{c}_lo"] <= tr[c] <= row[f"{c}_hi"], f"{method} {log.stem} step {row['step']}: true {c} outside"
        sel = fine[(ft >= truth.time.iloc[i - 1] - 1e-9) & (ft <= row["time"] + 1e-9)]
        for c, lo, hi in (("x", "xw_lo", "xw_hi"), ("y", "yw_lo", "yw_hi"), ("vx", "vxw_lo", "vxw_hi"), ("vy", "vyw_lo", "vyw_hi")):
            vals = sel[c].to_numpy()
            assert np.all((row[lo] <= vals) & (vals <= row[hi])), f"{method} {log.stem} step {row['step']}: 1 kHz {c}"
        if row["mode"] != 0:
            assert row["mode"] == tr["mode"], f"{method} {log.stem} step {row['step']}: wrong mode certified"
    d = out.to_dict()
    assert d["final_mode"] in (0, int(truth["mode"].iloc[-1]))


def test_vmax_cannot_separate_the_modes_at_a_crossing(sample_runs):
    """The paper's point about eq. 2: once both assembly modes are in the crude
    box near the singularity, the contraction keeps both; no mode after it."""
    i = [p.stem for p in LOGS].index("cross_a090_v0779")
    d = sample_runs["vmax"][i].to_dict()
    assert d["verdict"] == "diverged" and d["final_mode"] == 0


# -- point Newton ------------------------------------------------------------------
def test_newton_converges_to_the_fk_pose_of_its_mode():
    cfg = config_for_log(CONFIG, LOGS[0])
    robot = make_robot(cfg.robot)
    xi = robot.nominal
    x_true = np.array([0.03, 0.12])
    q = fp.ik(x_true, xi, (1, -1))
    x, ok, iterations, res = newton_solve(robot, x_true + [0.004, -0.003], q, xi)
    assert ok and iterations < 10 and res < 1e-15
    np.testing.assert_allclose(x, x_true, atol=1e-12)
    mode = int(np.sign(fp.det_A(x, q, xi)))
    np.testing.assert_allclose(fp.fk(q, xi, mode), x, atol=1e-12)


def test_newton_tracker_has_no_verdict_and_follows_the_inside_log():
    log = ROOT / "sample_logs" / "inside_v0779.csv"
    cfg = config_for_log(CONFIG, log)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    start = np.array([0.5 * (lo + hi) for lo, hi in cfg.initial.pose])
    out = track_newton(robot, rec.time, rec.q, start, name="inside")
    assert out.verdict == NO_CERTIFICATE and out.steps == len(rec.time) == len(out.rows)
    truth, _ = _truth(log)
    err = np.hypot([r["x"] for r in out.rows] - truth.x.to_numpy(), [r["y"] for r in out.rows] - truth.y.to_numpy())
    # away from the singularity: only the nominal-geometry error (below 1 mm here)
    assert err.max() < 1e-3 and out.mode_changes == [] and out.final_mode == 1
    json.dumps(out.to_dict(), allow_nan=False)
