"""`ampt track` end to end on a shipped sample log: files, summary keys, exit codes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pyarrow.parquet as pq
from typer.testing import CliRunner

from ampt_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "dextar.toml"
runner = CliRunner()


def _copy(tmp_path: Path, name: str) -> Path:
    for f in (ROOT / "sample_logs").glob(f"{name}.*"):
        if ".truth" not in f.name:  # the tracker must not need the truth
            shutil.copy(f, tmp_path / f.name)
    return tmp_path / f"{name}.csv"


def test_track_writes_table_summary_and_plots(tmp_path):
    log = _copy(tmp_path, "inside_v0779")
    out = tmp_path / "out"
    r = runner.invoke(app, ["track", str(log), "--config", str(CONFIG), "--out", str(out), "--plot"])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    for key in ("verdict", "start_mode", "final_mode", "mode_changes", "tau_percent", "platform_force", "timing"):
        assert key in s
    assert s["verdict"] == "success" and s["final_mode"] in (1, -1)
    assert set(s["timing"]) >= {"steps", "seconds"}
    table = pq.read_table(out / "steps.parquet")
    assert table.num_rows == s["timing"]["steps"]
    for png in ("boxes.png", "widths.png", "efficiency.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(out.glob(".tmp-*")), "a temporary file was left behind"


def test_track_json_equals_summary_file_and_csv_format(tmp_path):
    log = _copy(tmp_path, "inside_v0779")
    out = tmp_path / "o"
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--out", str(out), "--json", "--format", "csv", "--tau", "15"])
    assert r.exit_code == 0
    printed = json.loads(r.stdout)
    on_disk = json.loads((out / "summary.json").read_text())
    assert printed["verdict"] == on_disk["verdict"] and printed["tau_percent"] == 15.0
    assert (out / "steps.csv").exists()


def test_exit_status_follows_the_verdict(tmp_path):
    log = _copy(tmp_path, "bounce_a075_v0580")
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--out", str(tmp_path / "o"), "--json"])
    printed = json.loads(r.stdout)
    verdict = printed["verdict"]
    assert r.exit_code == {"success": 0, "diverged": 3, "empty": 4}[verdict]
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["verdict"] == verdict
    # the bounce stays in +1 (its truth file): a certified final mode can only be +1
    truth = json.loads((ROOT / "sample_logs" / "bounce_a075_v0580.truth.json").read_text())
    assert truth["final_mode"] == 1 and printed["final_mode"] in (0, truth["final_mode"])
    assert verdict != "success" or printed["final_mode"] == truth["final_mode"]


def test_initial_box_off_the_start_pose_is_an_input_error(tmp_path):
    log = _copy(tmp_path, "inside_v0779")
    # within the robot's reach, but not where the first joint sample puts the platform
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--x0", "0.09,0.1,0.05,0.06", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "initial pose box" in lines[0] and "first joint sample" in lines[0]


def test_initial_box_out_of_reach_is_refused_before_tracking(tmp_path):
    log = _copy(tmp_path, "inside_v0779")
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--x0", "0.2,0.21,0.2,0.21", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert r.stderr.splitlines() == ["error: --x0: the box [0.2, 0.21], [0.2, 0.21] m is out of reach of a leg for every "
                                     "geometry of robot.geometry (expected a pose box the robot can reach, around its start pose)"]


def test_bad_box_option_is_one_line(tmp_path):
    log = _copy(tmp_path, "inside_v0779")
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--x0", "0.1,0.05,0,1"])
    assert r.exit_code == 2
    assert r.stderr.strip().count("\n") == 0 and "--x0" in r.stderr
