"""Issue 19, "a new user's first hour": every verb takes the same inputs, says what went wrong and what to try next.

One test (or a few) per numbered item of the issue; each failed on the code before the fix.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
DEXTAR = str(ROOT / "configs" / "dextar.toml")
RPR3 = str(ROOT / "configs" / "3rpr.toml")
CROSS = ROOT / "sample_logs" / "cross_a090_v0779.csv"
BOUNCE = ROOT / "sample_logs" / "bounce_a075_v0580.csv"
RPR3_LOG = ROOT / "sample_logs" / "3rpr" / "cross_a090_v0300.csv"
runner = CliRunner()


def _one_error(result, *needles: str) -> str:
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = [ln for ln in result.stderr.splitlines() if not ln.startswith("warning: ")]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: "), lines[0]
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


# --- 1. a wrong-sized start box: one line naming the option, the robot and its coordinates ------------------
@pytest.mark.parametrize("option, value, got", [
    ("--x0", "-0.01,0.0,-0.0065,0.0035", 2),  # the issue's: IndexError, rc 1
    ("--v0", "-1,1,-1,1", 2),  # blamed the pose box
    ("--x0", "-0.01,0.0,-0.0065,0.0035,-1,-0.5,0,1", 4),  # too many: accepted silently
])
def test_a_start_box_of_the_wrong_size_is_one_line(tmp_path, option, value, got):
    r = runner.invoke(app, ["track", str(RPR3_LOG), "-c", RPR3, option, value, "--out", str(tmp_path / "o")])
    assert _one_error(r) == (f"error: {option}: expected 3 LO,HI pairs (x, y, phi) for the 3-RPR, got {got}")


def test_the_five_bar_names_its_two_coordinates(tmp_path):
    r = runner.invoke(app, ["track", str(CROSS), "-c", DEXTAR, "--x0", "0,1,0,1,0,1", "--out", str(tmp_path / "o")])
    _one_error(r, "--x0: expected 2 LO,HI pairs (x, y) for the five-bar, got 3")


def test_the_library_arguments_get_the_same_check():
    from ampt_cli.errors import InputError
    from ampt_cli.pipeline import track_log

    with pytest.raises(InputError, match=r"x0: expected 3 LO,HI pairs \(x, y, phi\) for the 3-RPR, got 2"):
        track_log(RPR3_LOG, RPR3, x0=[(-0.01, 0.0), (-0.0065, 0.0035)])


def _help(*verb: str) -> str:
    """The --help text of a verb on one line, without rich's box."""
    out = runner.invoke(app, [*verb, "--help"], env={"COLUMNS": "200"}).stdout
    return " ".join(out.replace("│", " ").replace("╭", " ").replace("╰", " ").split())


def test_track_help_names_the_coordinates_of_both_robots():
    text = _help("track")
    assert "one LO,HI pair per pose coordinate: x,y for the five-bar, x,y,phi for the 3-RPR" in text
    assert "XLO,XHI,YLO,YHI" not in text


# --- 5. every verb that tracks takes --x0 / --v0 (and --set), written once ---------------------------------
@pytest.mark.parametrize("verb", [
    ["calibrate", str(RPR3_LOG)],
    ["sweep", str(RPR3_LOG), "--out", "{tmp}/s"],
    ["batch", str(RPR3_LOG.parent), "--expect", str(RPR3_LOG.parent / "expect.toml")],
    ["compare", str(RPR3_LOG)],
    ["track", str(RPR3_LOG), "--out", "{tmp}/t"],
    ["stream"],
])
@pytest.mark.parametrize("option", ["--x0", "--v0"])
def test_every_verb_that_tracks_takes_the_start_box(tmp_path, verb, option):
    args = [a.replace("{tmp}", str(tmp_path)) for a in verb] + ["-c", RPR3, option, "0,1"]
    r = runner.invoke(app, args, input="")
    _one_error(r, f"{option}: expected 3 LO,HI pairs (x, y, phi) for the 3-RPR, got 1")


def test_the_options_are_declared_once():
    import inspect

    from ampt_cli.cli import batch_cmd, calibrate_cmd, compare_cmd, options, stream_cmd, sweep_cmd, track_cmd

    for module in (track_cmd, stream_cmd, calibrate_cmd, sweep_cmd, batch_cmd, compare_cmd):
        fn = getattr(module, module.__name__.rsplit(".", 1)[1].removesuffix("_cmd"))
        params = inspect.signature(fn).parameters
        assert params["x0"].default is options.X0_OPTION, module.__name__
        assert params["v0"].default is options.V0_OPTION, module.__name__
        assert params["set_"].default is options.SET_OPTION, module.__name__
    for module in (track_cmd, stream_cmd, batch_cmd, compare_cmd):
        fn = getattr(module, module.__name__.rsplit(".", 1)[1].removesuffix("_cmd"))
        assert inspect.signature(fn).parameters["tau"].default is options.TAU_OPTION, module.__name__


def test_the_start_box_reaches_the_configuration_of_calibrate(monkeypatch):
    """``calibrate --x0`` tracks from that box (the overrides every verb passes on)."""
    from ampt_cli.cli.options import tracking_overrides
    from ampt_cli.config import config_for_log

    over = tracking_overrides(None, None, x0="-0.0031,0.0069,0.0028,0.0128,-0.84,-0.73")
    cfg = config_for_log(RPR3, RPR3_LOG, over)
    assert [round(lo, 4) for lo, _ in cfg.initial.pose] == [-0.0031, 0.0028, -0.84]
    assert cfg.origin("initial", "pose") == "--x0"
