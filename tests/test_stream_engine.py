"""The online tracker's engine: same rows and verdict as ``ampt track``; its compiled step domains."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ampt_cli.config import config_for_log
from ampt_cli.errors import InputError
from ampt_cli.interval.jit import rounds_to_nearest
from ampt_cli.io import read_recording
from ampt_cli.joints import encoder_error, joint_domains, torque_bound
from ampt_cli.joints.domains_jit import step_domains
from ampt_cli.pipeline import track_log
from ampt_cli.stream import OnlineTracker

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "dextar.toml"
FIELDS = ("h", "q_step", "qd_step", "qdd_step", "tau_step", "q_end", "qd_end")


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(4, 14),
    seed=st.integers(0, 2**31),
    w=st.integers(0, 4),
    reading=st.sampled_from(["pm1", "floor", "round"]),
    span=st.data(),
)
def test_compiled_step_domains_are_the_numpy_ones(n, seed, w, reading, span):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.003, 0.005, n))
    q = np.cumsum(rng.normal(0, 0.01, (n, 2)), axis=0)
    tau = rng.normal(0, 2, (n, 2))
    e = encoder_error(34000, reading)
    eps = torque_bound(float(rng.uniform(0, 30)), 8.0)
    first = span.draw(st.integers(1, n - 3))
    stop = span.draw(st.integers(first + 1, n - 2))
    ref = joint_domains(t, q, tau, e, eps, w, first, stop)
    out = np.empty((stop - first, 2, 13))
    k = step_domains(t, q, tau, float(e.lo), float(e.hi), float(eps.lo), float(eps.hi), w, first, stop,
                     rounds_to_nearest(), out)
    assert k == stop - first
    col = 0
    for f in FIELDS:
        a = getattr(ref, f)
        lo = a.lo.reshape(k, -1)
        hi = a.hi.reshape(k, -1)
        c = lo.shape[1]
        assert np.array_equal(out[:, 0, col:col + c], lo) and np.array_equal(out[:, 1, col:col + c], hi), f
        col += c


@pytest.mark.parametrize("name", ["cross_a090_v0779", "bounce_a075_v0580"])
def test_sample_by_sample_gives_the_rows_and_verdict_of_track(name):
    log = ROOT / "sample_logs" / f"{name}.csv"
    cfg = config_for_log(CONFIG, log, None)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    ref = track_log(log, CONFIG, tau_percent=10)
    tracker = OnlineTracker(cfg, tau_percent=10, keep_rows=True, source=str(log))
    returned = []
    for t, q, tau in zip(rec.time, rec.q, rec.tau):
        returned += tracker.push(t, q, tau)
    summary = tracker.close()
    assert returned == tracker.rows
    extra = ("_boxes", "pose", "velocity", "latency_ms", "mode_change")  # the JSON line's keys (stream.output.step_record)
    strip = lambda r: {k: v for k, v in r.items() if k not in extra}  # noqa: E731
    assert [strip(r) for r in tracker.rows] == ref.outcome.rows
    for key in ("verdict", "reason", "start_mode", "final_mode", "mode_changes", "undecided_steps", "stop_step",
                "max_pose_width", "final_pose_width", "boxes_max", "refutations", "branches"):
        assert summary[key] == ref.summary[key], key


def test_a_step_is_tracked_two_samples_after_its_end():
    log = ROOT / "sample_logs" / "cross_a090_v0779.csv"
    cfg = config_for_log(CONFIG, log, None)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    tracker = OnlineTracker(cfg, tau_percent=10)
    for j, (t, q, tau) in enumerate(zip(rec.time[:30], rec.q[:30], rec.tau[:30])):
        steps = [r["step"] for r in tracker.push(t, q, tau)]
        assert steps == ([j - 2] if j >= 3 else []), j  # step k needs samples up to k + 2


def test_a_time_stamp_going_back_is_refused_and_the_stream_goes_on():
    log = ROOT / "sample_logs" / "cross_a090_v0779.csv"
    cfg = config_for_log(CONFIG, log, None)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    tracker = OnlineTracker(cfg, tau_percent=10, keep_rows=True)
    for j, (t, q, tau) in enumerate(zip(rec.time, rec.q, rec.tau)):
        tracker.push(t, q, tau)
        if j == 20:
            with pytest.raises(InputError, match="goes back"):
                tracker.push(t - 0.002, q, tau)
            with pytest.raises(InputError, match="repeats"):
                tracker.push(t, q, tau)
            with pytest.raises(InputError, match=r"1 joint angle\(s\) and 2 torque\(s\) \(expected 2 of each\)"):
                tracker.push(t + 0.001, q[:1], tau)
    ref = track_log(log, CONFIG, tau_percent=10)
    assert tracker.close()["verdict"] == ref.verdict
    assert len(tracker.rows) == len(ref.outcome.rows)
