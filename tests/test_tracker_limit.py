"""``summary.json`` ``limit``: undecidable or missed, when both assembly modes remain (tracker/limit.py).

On the shipped five-bar samples, whose truth is known: the bounce lingers in
the band the geometry intervals cannot separate (undecidable, as the
ceiling oracle finds every close bounce); the crossings rush through it
(missed: the oracle finds them decidable); the move that never comes near
the locus cannot reach it for any geometry of the box (missed,
kinematically). The estimate is a hint: a track that ends with both modes
gets it in summary.json and its text, a success does not.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ampt_cli.config import config_for_log
from ampt_cli.io import read_recording
from ampt_cli.robots import make_robot
from ampt_cli.tracker.limit import tracker_limit

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "sample_logs"


def _limit(config: Path, log: Path) -> dict:
    cfg = config_for_log(config, log)
    robot = make_robot(cfg.robot)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    return tracker_limit(robot, rec.q, rec.period, float(cfg.uncertainty.platform_force[1]))


@pytest.mark.parametrize("name, kind, reach", [
    ("bounce_a075_v0580", "undecidable", True),
    ("cross_a030_v0584", "missed", True),
    ("cross_a090_v0779", "missed", True),
    ("crossback_a090_v0779", "missed", True),
    ("inside_v0779", "missed", False),
])
def test_the_five_bar_samples_are_labelled_as_their_truth_says(name, kind, reach):
    log = SAMPLES / f"{name}.csv"
    truth = json.loads((SAMPLES / f"{name}.truth.json").read_text())
    lim = _limit(ROOT / "configs" / "dextar.toml", log)
    assert lim["kind"] == kind, lim["text"]
    assert lim["reach"] is reach
    # the band the geometry box leaves around the locus: the 9-11 mm of ceiling-findings
    assert 5.0 < lim["separable_mm"] < 30.0
    if truth["kind"] == "bounce":
        assert lim["force_needed_N"] <= 0.5 and "no sound method" in lim["text"]
    elif reach:
        assert lim["force_needed_N"] > 0.5 and "likely decide" in lim["text"]


def test_a_geometry_box_ten_times_tighter_shrinks_the_band():
    log = SAMPLES / "cross_a030_v0584.csv"
    wide = _limit(ROOT / "configs" / "dextar.toml", log)
    cfg = config_for_log(ROOT / "configs" / "dextar.toml", log)
    robot = make_robot(cfg.robot)
    mid = 0.5 * (robot.params.lo + robot.params.hi)
    half = 0.05 * (robot.params.hi - robot.params.lo)
    robot.params = type(robot.params)(mid - half, mid + half)
    rec = read_recording(log, cfg.log, cfg.sampling, cfg.encoder)
    tight = tracker_limit(robot, rec.q, rec.period, 0.5)
    assert tight["separable_mm"] < 0.5 * wide["separable_mm"]


def test_a_robot_without_mode_gap_point_gets_unknown():
    class NoGap:
        params = None

    lim = tracker_limit(NoGap(), np.zeros((5, 2)), 0.004, 0.5)
    assert lim["kind"] == "unknown" and lim["separable_mm"] is None


def test_track_puts_the_limit_in_the_summary_when_both_modes_remain(tmp_path):
    from typer.testing import CliRunner

    from ampt_cli.cli import app

    out = tmp_path / "b"
    res = CliRunner().invoke(app, ["track", str(SAMPLES / "bounce_a075_v0580.csv"), "--config",
                                   str(ROOT / "configs" / "dextar.toml"), "--out", str(out)])
    summary = json.loads((out / "summary.json").read_text())
    assert res.exit_code == 3, res.output
    assert summary["reason"].startswith("both assembly modes remain")
    assert summary["limit"]["kind"] == "undecidable"
    res = CliRunner().invoke(app, ["track", str(SAMPLES / "cross_a090_v0779.csv"), "--config",
                                   str(ROOT / "configs" / "dextar.toml"), "--out", str(tmp_path / "c")])
    summary = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert summary["verdict"] == "success" and "limit" not in summary
