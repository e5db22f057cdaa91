"""Dropped samples (``sampling.max_gap``): accepted isolated gaps, sound widened domains, truth inside.

The recordings are simulated (``ampt_cli.simulate.simulate``, the session's
``recordings`` fixture); a sample is deleted from the log and from the truth
beside it, and the gap log is tracked as a user would.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import io_fixtures as fx
from sim_cases import read_truth
from test_tracker_soundness import _assert_truth_inside
from ampt_cli.config import config_for_log
from ampt_cli.config.schema import SamplingSettings
from ampt_cli.errors import LogError
from ampt_cli.interval import Interval
from ampt_cli.io import read_recording
from ampt_cli.joints import encoder_error, joint_domains
from ampt_cli.joints.gaps import accel_resolution, affected_steps
from ampt_cli.pipeline import prepare_run
from ampt_cli.robots import make_robot
from ampt_cli.robots.base import pose_names
from ampt_cli.tracker import TrackOptions, track_batch

CONFIG = Path(__file__).resolve().parent.parent / "configs" / "dextar.toml"


def _drop(log: Path, out: Path, rows: list[int]) -> Path:
    """A copy of ``log`` (its overlay and its truth files) without the samples ``rows`` (0-based)."""
    out.mkdir(parents=True, exist_ok=True)
    name = f"{log.stem}-gap{rows[0]}"
    data = pd.read_csv(log)
    data.drop(index=rows).to_csv(out / f"{name}.csv", index=False)  # pandas writes round-trip floats
    shutil.copy(log.with_suffix(".toml"), out / f"{name}.toml")
    truth, fine, _ = read_truth(log)
    truth.drop(index=rows).to_parquet(out / f"{name}.truth.parquet")
    fine.to_parquet(out / f"{name}.truth-fine.parquet")
    shutil.copy(log.with_name(f"{log.stem}.truth.json"), out / f"{name}.truth.json")
    return out / f"{name}.csv"


# --------------------------------------------------------------------------- reading
def _gap_log(tmp_path: Path, missing: list[int], **sampling) -> tuple[Path, SamplingSettings]:
    data = np.delete(fx.samples(), missing, axis=0)
    return fx.write_csv(tmp_path / "run.csv", data), SamplingSettings(period=(fx.PERIOD, fx.PERIOD), **sampling)


def test_a_dropped_sample_is_refused_by_default_with_the_key_to_set(tmp_path):
    path, sampling = _gap_log(tmp_path, [100])
    with pytest.raises(LogError) as info:
        read_recording(path, fx.LOG, sampling, fx.ENCODER)
    assert str(info.value) == (
        f"{path}: row 102: sample period 8 ms differs from the median 4 ms by more than 5 % "
        "(sampling.jitter_tolerance): 1 sample missing? (sampling.max_gap = 1: set it to 2 to track across the gap)"
    )


def test_gaps_up_to_max_gap_are_accepted_and_reported_with_their_times(tmp_path):
    path, sampling = _gap_log(tmp_path, [100, 160, 161], max_gap=3)
    rec = read_recording(path, fx.LOG, sampling, fx.ENCODER)
    assert rec.gaps == ((100, 1), (159, 2))
    assert rec.warnings == (
        "2 gaps in the sampling (sampling.max_gap = 3): 1 sample missing before 0.404 s (row 102), "
        "2 samples missing before 0.648 s (row 161); the joint domains of the steps around them are widened",
    )


def test_a_gap_longer_than_max_gap_is_refused(tmp_path):
    path, sampling = _gap_log(tmp_path, [100, 101, 102], max_gap=3)
    with pytest.raises(LogError, match=r"row 102: sample period 16 ms .*3 samples missing\? \(sampling.max_gap = 3: set it to 4"):
        read_recording(path, fx.LOG, sampling, fx.ENCODER)


def test_gaps_too_close_together_are_refused(tmp_path):
    path, sampling = _gap_log(tmp_path, [100, 104], max_gap=3)
    with pytest.raises(LogError) as info:
        read_recording(path, fx.LOG, sampling, fx.ENCODER)
    assert str(info.value) == (
        f"{path}: row 105: a second gap only 3 samples after the one before row 102 (expected isolated gaps, "
        "at least 5 samples apart: sampling.max_gap accepts isolated dropped samples, not a lower sampling rate)"
    )


def test_a_joint_jump_across_a_gap_is_judged_by_the_time_it_took(tmp_path):
    data = fx.samples()
    data[101:, 1] += 0.3  # 0.3 rad more between samples 100 and 102 (8 ms): 40 rad/s, under 50 rad/s
    path = fx.write_csv(tmp_path / "run.csv", np.delete(data, [101], axis=0))
    rec = read_recording(path, fx.LOG, SamplingSettings(period=(fx.PERIOD, fx.PERIOD), max_gap=2), fx.ENCODER)
    assert rec.gaps == ((101, 1),)
    with pytest.raises(LogError, match=r"row 103, column 'q1': the joint angle jumps by 0\.2876 rad in 8 ms, 35\.95 rad/s "
                                         r"\(more than log\.max_joint_speed = 30 rad/s\)"):
        read_recording(path, dataclasses.replace(fx.LOG, max_joint_speed=30.0),
                       SamplingSettings(period=(fx.PERIOD, fx.PERIOD), max_gap=2), fx.ENCODER)


# --------------------------------------------------------------------------- domains
E = encoder_error(34000, "pm1")


def _domains(log: Path, rows: list[int], gaps):
    data = pd.read_csv(log).drop(index=rows)
    t, q, tau = data.time.to_numpy(), data[["q1", "q2"]].to_numpy(), data[["tau1", "tau2"]].to_numpy()
    return t, joint_domains(t, q, tau, E, Interval(0.0), 1, gaps=gaps, period=0.004)


@pytest.mark.parametrize("name", ["crossing90", "bounce75"])
def test_widened_domains_hold_the_true_joint_motion_and_the_blind_ones_do_not(recordings, name):
    """At every step around a deleted sample the 1 kHz truth is inside q, q̇, q̈ over the step and q̇ at
    its end; the same recording without the widening loses q̇ (so the check can fail)."""
    log = recordings / f"{name}.csv"
    _, fine, _ = read_truth(log)
    ft = fine.time.to_numpy()
    n = len(pd.read_csv(log))
    blind_misses = 0
    for missing in (1, 2):
        for i in range(4, n - 6, 3):
            rows = list(range(i, i + missing))
            t, dom = _domains(log, rows, ((i, missing),))
            _, blind = _domains(log, rows, ())
            for f in ("q_step", "qd_step", "qdd_step", "qd_end"):  # never tighter than before
                a, b = getattr(dom, f), getattr(blind, f)
                assert np.all(a.lo <= b.lo) and np.all(a.hi >= b.hi), f
            for j in np.flatnonzero(affected_steps(len(t), ((i, missing),), np.arange(1, len(t) - 2))):
                tk = dom.time[j]
                inside = (ft >= tk - dom.h.hi[j] - 1e-9) & (ft <= tk + 1e-9)
                end = int(np.argmin(np.abs(ft - tk)))
                for m in (0, 1):
                    for col, d, b in (("q", dom.q_step, blind.q_step), ("qd", dom.qd_step, blind.qd_step),
                                      ("qdd", dom.qdd_step, blind.qdd_step)):
                        v = fine[f"{col}{m + 1}"].to_numpy()[inside]
                        assert np.all((d.lo[j, m] <= v) & (v <= d.hi[j, m])), (name, rows, j, col)
                        if col == "qd":
                            blind_misses += int(np.any((v < b.lo[j, m]) | (v > b.hi[j, m])))
                    v = fine[f"qd{m + 1}"].to_numpy()[end]
                    assert dom.qd_end.lo[j, m] <= v <= dom.qd_end.hi[j, m], (name, rows, j, "qd_end")
    assert blind_misses > 0, "the deleted samples never mattered: the test would not see a missing widening"


def test_the_acceleration_resolution_is_eq35():
    """εq̈ = 4 εq / ts² for the paper's ± one count reading: 46.2 rad/s² for DexTAR."""
    assert accel_resolution(E, 0.004) == pytest.approx(4 * 2 * np.pi / 34000 / 0.004**2, rel=1e-12)
    assert accel_resolution(E, 0.004) >= 4 * 2 * np.pi / 34000 / 0.004**2


def test_domains_without_gaps_are_unchanged(recordings):
    log = recordings / "crossing90.csv"
    _, a = _domains(log, [], ())
    _, b = _domains(log, [], ((0, 0),))
    for f in ("q_step", "qd_step", "qdd_step", "qd_end", "tau_step"):
        np.testing.assert_array_equal(getattr(a, f).lo, getattr(b, f).lo)
        np.testing.assert_array_equal(getattr(a, f).hi, getattr(b, f).hi)


# --------------------------------------------------------------------------- tracking
@pytest.mark.parametrize("name, rows", [("crossing90", [38]), ("crossing90", [50, 51]), ("bounce75", [60])])
def test_truth_stays_inside_the_boxes_across_a_deleted_sample(recordings, tmp_path, name, rows):
    """crossing90 loses the sample at its crossing (0.152 s, the singularity at 0.158 s), then two after it."""
    log = _drop(recordings / f"{name}.csv", tmp_path, rows)
    cfg = config_for_log(CONFIG, log, {"sampling": {"max_gap": 3}})
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    assert rec.gaps == ((rows[0], len(rows)),) and "missing before" in rec.warnings[-1]
    options = TrackOptions.from_settings(cfg.tracker, robot.param_names)
    (outcome,) = track_batch(robot, [prepare_run(rec, cfg, robot, tau_percent=10)], options)
    truth = pd.read_parquet(log.with_name(f"{log.stem}.truth.parquet")).reset_index(drop=True)
    fine = pd.read_parquet(log.with_name(f"{log.stem}.truth-fine.parquet"))
    assert outcome.rows[-1]["time"] > rec.time[rows[0]] + 0.02, "the run stopped before the gap: nothing checked there"
    _assert_truth_inside(outcome, pose_names(robot), truth, fine)
    _, _, doc = read_truth(recordings / f"{name}.csv")
    assert outcome.final_mode in (0, doc["final_mode"])  # never a wrong certificate


def test_the_gap_warning_reaches_summary_json(recordings, tmp_path):
    from ampt_cli.pipeline import track_log

    log = _drop(recordings / "crossing90.csv", tmp_path, [50])
    result = track_log(log, CONFIG, overrides={"sampling": {"max_gap": 2}}, out_dir=tmp_path / "o")
    import json

    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert any("1 sample missing before" in w and "(row 52)" in w for w in summary["warnings"])
    assert result.summary["warnings"] == summary["warnings"]
