"""Soundness of the tracker on simulated recordings with ground truth.

- the true pose and velocity lie in every box at every step, and the truth at
  the simulator's 1 kHz rate lies in Algorithm 1's whole-step enclosure, for
  crossing, bounce, inside and cross-back recordings;
- no false positive: on a bounce no mode change is ever reported and no final
  mode other than the true one is certified, at every ετ of the paper;
  on crossings the wrong final mode is never certified;
- a perpendicular crossing at 0.779 m/s with ετ = 10 % is certified in its
  true final mode;
- a recording whose model error is far beyond ετ never ends in a wrong
  certified mode.

The truth files are read only here: the tracker sees the log and overlay.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sim_cases import CASES, read_truth
from ampt_cli.config import config_for_log, load_config
from ampt_cli.io import read_recording
from ampt_cli.pipeline import prepare_run
from ampt_cli.robots import make_robot
from ampt_cli.simulate import simulate
from ampt_cli.tracker import TrackOptions, track_batch

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"
TAUS = (1, 2, 5, 10, 15, 20, 25, 30)


def _track(log: Path, taus, extra=None, backend="fused"):
    cfg = config_for_log(CONFIG, log, extra)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    specs = [prepare_run(rec, cfg, robot, name=f"{log.stem}@{t}", tau_percent=t) for t in taus]
    options = dataclasses.replace(TrackOptions.from_settings(cfg.tracker, robot.param_names), backend=backend)
    return track_batch(robot, specs, options)


def _assert_truth_inside(outcome, truth: pd.DataFrame, fine: pd.DataFrame) -> None:
    by_time = {round(t, 9): i for i, t in enumerate(truth.time.to_numpy())}
    ft = fine.time.to_numpy()
    assert outcome.rows, "no step was tracked"
    for row in outcome.rows:
        i = by_time[round(row["time"], 9)]
        tr = truth.iloc[i]
        for c, lo, hi in (("x", "x_lo", "x_hi"), ("y", "y_lo", "y_hi"), ("vx", "vx_lo", "vx_hi"), ("vy", "vy_lo", "vy_hi")):
            assert row[lo] <= tr[c] <= row[hi], f"{outcome.name} step {row['step']}: true {c} outside its box"
        t0 = truth.time.iloc[i - 1]
        sel = fine[(ft >= t0 - 1e-9) & (ft <= row["time"] + 1e-9)]
        assert len(sel) >= 2
        for c, lo, hi in (
            ("x", "xw_lo", "xw_hi"),
            ("y", "yw_lo", "yw_hi"),
            ("vx", "vxw_lo", "vxw_hi"),
            ("vy", "vyw_lo", "vyw_hi"),
        ):
            v = sel[c].to_numpy()
            assert np.all((row[lo] <= v) & (v <= row[hi])), f"{outcome.name} step {row['step']}: 1 kHz {c} leaves the step enclosure"


@pytest.mark.parametrize("backend", ["numpy", "fused"])  # the reference, and the compiled step
@pytest.mark.parametrize("name", sorted(CASES))
def test_truth_inside_every_box(recordings, name, backend):
    log = recordings / f"{name}.csv"
    truth, fine, doc = read_truth(log)
    (outcome,) = _track(log, [10], backend=backend)
    _assert_truth_inside(outcome, truth, fine)
    # never a certified mode other than the true one at that instant
    modes = dict(zip(np.round(truth.time.to_numpy(), 9), truth["mode"].to_numpy()))
    for row in outcome.rows:
        if row["mode"] != 0:
            assert row["mode"] == modes[round(row["time"], 9)], f"{name}: wrong mode certified at {row['time']}"


def test_bounce_never_a_false_positive(recordings):
    log = recordings / "bounce75.csv"
    _, _, doc = read_truth(log)
    assert doc["start_mode"] == doc["final_mode"]
    for out in _track(log, TAUS):
        assert out.mode_changes == [], f"{out.name}: reported a mode change on a bounce"
        d = out.to_dict()
        assert d["final_mode"] in (0, doc["final_mode"]), f"{out.name}: certified the wrong final mode"


@pytest.mark.parametrize("name", ["crossing90", "crossing45", "crossback"])
def test_crossing_never_certifies_the_wrong_final_mode(recordings, name):
    log = recordings / f"{name}.csv"
    _, _, doc = read_truth(log)
    for out in _track(log, TAUS):
        d = out.to_dict()
        assert d["final_mode"] in (0, doc["final_mode"]), f"{out.name}: certified the wrong final mode"


def test_perpendicular_crossing_succeeds_in_the_true_mode(recordings):
    log = recordings / "crossing90.csv"
    _, _, doc = read_truth(log)
    assert doc["start_mode"] != doc["final_mode"], "the simulated crossing did not cross"
    (out,) = _track(log, [10])
    d = out.to_dict()
    assert d["verdict"] == "success", d["reason"]
    assert d["final_mode"] == doc["final_mode"]
    assert len(d["mode_changes"]) == 1 and d["mode_changes"][0]["to"] == doc["final_mode"]
    # certified after the true crossing, never before
    assert d["mode_changes"][0]["time"] >= doc["crossing_times"][0]


def test_model_error_far_beyond_the_bound_is_never_a_wrong_success(tmp_path):
    """Large unmodeled torque noise (std 1.5 N·m) tracked with ετ = 1 %."""
    cfg = load_config(CONFIG, overrides={"simulator": {"torque_noise": 1.5}})
    simulate("crossing", cfg, tmp_path, "noisy", seed=21, alpha_deg=90.0, v_sing=0.779)
    log = tmp_path / "noisy.csv"
    _, _, doc = read_truth(log)
    (out,) = _track(log, [1])
    d = out.to_dict()
    assert d["verdict"] in ("empty", "diverged") or d["final_mode"] == doc["final_mode"]
    assert d["final_mode"] in (0, doc["final_mode"])
