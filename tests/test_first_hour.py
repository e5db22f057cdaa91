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

import numpy as np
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


# --- 2. a stream that does not fit the configuration ends at once; wrong-size datagrams are counted ----------
def test_a_header_that_does_not_fit_the_config_ends_the_stream_at_once():
    r = runner.invoke(app, ["stream", "-c", RPR3], input=CROSS.read_text())
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if not ln.startswith("ready:")]
    assert len(lines) == 1, r.stderr  # not one "skipped:" line per sample
    assert lines[0].startswith("error: <stdin>: column 'rho1' not found"), lines[0]
    assert "the stream ends" in lines[0]
    assert "configs/dextar.toml" in lines[0]  # the columns of a five-bar log


def test_a_datagram_of_the_wrong_size_is_reported_once_then_counted():
    from ampt_cli.config import load_config
    from ampt_cli.errors import InputError
    from ampt_cli.stream.run import run_stream

    cfg = load_config(DEXTAR)
    reports: list[str] = []
    float32 = bytes(4 * 5)  # time, q1, q2, tau1, tau2 as float32: 20 bytes where 40 are expected
    items = [(time.perf_counter(), [float32] * 50)]
    with pytest.raises(InputError, match="no sample received"):
        run_stream(cfg, items, packets=True, source="udp 127.0.0.1:9", report=reports.append)
    assert len(reports) == 2, reports
    assert "packet 1: 20 bytes" in reports[0] and '[stream] value_type = "float32"' in reports[0]
    assert "50 of 50 packets had a wrong size" in reports[1]


# --- 3. a last line cut mid-number is dropped with a warning naming file and row ----------------------------
def _cut_copy(tmp_path: Path) -> Path:
    text = CROSS.read_text()
    assert text.endswith("\n")
    cut = tmp_path / CROSS.name
    cut.write_text(text[:-9])  # ...,0.0605 of a longer number, no line break
    (tmp_path / CROSS.with_suffix(".toml").name).write_text(CROSS.with_suffix(".toml").read_text())
    return cut


def test_a_cut_off_last_line_is_dropped_with_a_warning(tmp_path):
    from ampt_cli.config import config_for_log
    from ampt_cli.io import read_recording

    cut = _cut_copy(tmp_path)
    cfg = config_for_log(DEXTAR, CROSS)
    whole = read_recording(CROSS, cfg.log, cfg.sampling, cfg.encoder)
    n_lines = len(CROSS.read_text().splitlines())
    with pytest.warns(Warning, match=rf"row {n_lines}: the last line has no line break"):
        rec = read_recording(cut, cfg.log, cfg.sampling, cfg.encoder)
    assert len(rec.time) == len(whole.time) - 1
    assert any(f"{cut}: row {n_lines}" in w and "dropped" in w for w in rec.warnings)


def test_track_says_so_on_stderr(tmp_path):
    cut = _cut_copy(tmp_path)
    r = runner.invoke(app, ["track", str(cut), "-c", DEXTAR, "--out", str(tmp_path / "o")])
    assert r.exit_code == 0, r.output
    assert any(ln.startswith("warning: ") and "no line break" in ln for ln in r.stderr.splitlines()), r.stderr


def test_a_stream_drops_a_last_line_without_its_break():
    from ampt_cli.config import config_for_log
    from ampt_cli.io.csv_stream import CsvLineReader
    from ampt_cli.errors import LogError

    cfg = config_for_log(DEXTAR, CROSS)
    reader = CsvLineReader(cfg.log, cfg.encoder, "<stdin>")
    lines = CROSS.read_text().splitlines(keepends=True)
    for line in lines[:-1]:
        reader.feed(line)
    with pytest.raises(LogError, match=rf"row {len(lines)}: the last line has no line break"):
        reader.feed(lines[-1][:-5])


# --- 6. the library API: --set's dotted keys, one record shape for push() and the JSON lines ----------------
def test_config_for_log_takes_the_dotted_keys_of_set():
    from ampt_cli.config import config_for_log

    pose = [[-0.001, 0.001], [0.107, 0.113]]
    cfg = config_for_log(DEXTAR, CROSS, {"initial.pose": pose, "tracker": {"kmax": 7}})
    assert [tuple(round(v, 6) for v in b) for b in cfg.initial.pose] == [(-0.001, 0.001), (0.107, 0.113)]
    assert cfg.tracker.kmax == 7
    assert "dotted" in (config_for_log.__doc__ or "") and "initial.pose" in config_for_log.__doc__


def test_push_rows_carry_the_keys_of_the_json_lines():
    from ampt_cli.config import config_for_log
    from ampt_cli.io import read_recording
    from ampt_cli.stream import OnlineTracker
    from ampt_cli.stream.output import JSON_KEYS, step_object

    cfg = config_for_log(DEXTAR, CROSS)
    rec = read_recording(CROSS, cfg.log, cfg.sampling, cfg.encoder)
    tracker = OnlineTracker(cfg, tau_percent=10)
    rows = [row for t, q, tau in zip(rec.time, rec.q, rec.tau) for row in tracker.push(t, q, tau)]
    summary = tracker.close()
    changes = [row["mode_change"] for row in rows if "mode_change" in row]
    assert changes == summary["mode_changes"] and len(changes) == 1
    for row in rows:
        assert set(JSON_KEYS) - {"mode_change"} <= set(row)
        assert set(step_object(row)) == set(JSON_KEYS) & set(row)


# --- 4. "diverged" with both modes: each mode's width as the headline, and what to try next ---------------
@pytest.fixture(scope="module")
def bounce_summary(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("bounce")
    r = runner.invoke(app, ["track", str(BOUNCE), "-c", DEXTAR, "--out", str(out), "--json"])
    assert r.exit_code == 3, r.output
    return json.loads(r.stdout)


def _table(summary: dict, capsys) -> str:
    from ampt_cli.cli.track_cmd import _print_summary

    _print_summary(summary, summary.get("files", {}))
    return " ".join(capsys.readouterr().out.replace("│", " ").split())


def test_both_modes_remaining_shows_each_mode_and_the_next_step(bounce_summary, capsys):
    assert bounce_summary["reason"].startswith("both assembly modes remain consistent")
    # without the tracker's limit: the generic hint
    generic = {k: v for k, v in bounce_summary.items() if k != "limit"}
    text = _table(generic, capsys)
    widths = {b["mode"]: b["pose_width"] * 1000 for b in bounce_summary["branches"]}
    assert f"pose box per mode +1: {widths[1]:.2f} mm" in text
    assert f"-1: {widths[-1]:.2f} mm" in text
    assert "largest pose box" not in text  # the hull is no longer the headline
    # the log's path may be wrapped inside its cell (a long checkout path): compare without the spaces
    assert f"amptcalibrate{bounce_summary['log']}".replace(" ", "") in text.replace(" ", "") and "lower --tau" in text
    # the tracker's own limit (tracker/limit.py) says this close bounce is undecidable, and the hint follows it
    assert bounce_summary["limit"]["kind"] == "undecidable"
    text = _table(bounce_summary, capsys)
    assert "no sound method" in text and "a lower --tau will not" in text


def test_the_tracker_s_limit_is_shown_and_chooses_the_hint(bounce_summary, capsys):
    limit = {"kind": "undecidable", "standoff_mm": 0.4, "separable_mm": 1.2,
             "text": "the turn-back comes 0.4 mm from the locus [x]"}
    text = _table({**bounce_summary, "limit": limit}, capsys)
    assert "limit the turn-back comes 0.4 mm from the locus [x]" in text
    assert "no sound method can tell a crossing from a turn-back" in text
    assert "tighter geometry intervals ([robot.geometry]) or a finer encoder would" in text
    generic = _table({**bounce_summary, "limit": {**limit, "kind": "unknown"}}, capsys)
    assert "ampt calibrate" in generic and "no sound method" not in generic


def test_the_readme_defines_diverged_as_the_table_uses_it():
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert ("no certificate: the boxes grew too wide, a step could not be proved, or both modes remain consistent"
            in readme)


# --- 7. help and argument checks ----------------------------------------------------------------------------
def _verbs() -> list[list[str]]:
    from typer.main import get_command

    root = get_command(app)
    out = []
    for name, cmd in root.commands.items():
        subs = getattr(cmd, "commands", None)  # a group (typer vendors its own click)
        out += [[name, sub] for sub in subs] if subs else [[name]]
    return out


@pytest.mark.parametrize("verb", _verbs(), ids=" ".join)
def test_flags_show_no_bool_placeholder(verb):
    text = _help(*verb)
    assert "<bool>" not in text, text
    assert "--help" in text


def test_flags_still_refuse_a_value():
    r = runner.invoke(app, ["track", str(CROSS), "--plot", "true"])
    assert r.exit_code == 2  # "true" is taken as a second LOG: the flag takes no value, as its help now shows


def test_short_version_flag():
    from ampt_cli import __version__

    r = runner.invoke(app, ["-V"])
    assert r.exit_code == 0 and r.stdout.strip() == f"ampt {__version__}"


@pytest.mark.parametrize("value", ["200", "1e9"])
def test_an_implausible_tau_warns_once(tmp_path, value):
    log = ROOT / "sample_logs" / "inside_v0779.csv"
    r = runner.invoke(app, ["track", str(log), "-c", DEXTAR, "--tau", value, "--out", str(tmp_path / "o")])
    assert r.exit_code in (0, 3, 4), r.output
    warned = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: --tau")]
    assert len(warned) == 1, r.stderr
    assert "more than the torque itself" in warned[0]


def test_a_plausible_tau_does_not_warn(tmp_path):
    r = runner.invoke(app, ["track", str(CROSS), "-c", DEXTAR, "--tau", "30", "--x0", "0,1"])
    assert "warning" not in r.stderr


def test_a_folder_given_as_a_log(tmp_path):
    r = runner.invoke(app, ["track", str(tmp_path)])
    _one_error(r, f"{tmp_path}: is a folder, expected a recording file (.csv, .parquet, .mat)")


# --- 8. the stream's details ----------------------------------------------------------------------------------
def test_the_live_view_prints_status_lines_through_its_console():
    import io

    from rich.console import Console

    from ampt_cli.stream.output import LiveView

    buf = io.StringIO()
    view = LiveView(Console(file=buf, force_terminal=True, width=100), ("x", "y"), "udp 127.0.0.1:5000")
    with view:
        view.note("listening on udp 127.0.0.1:5000")
    out = buf.getvalue()
    assert "listening on udp 127.0.0.1:5000\n" in out  # a line of its own, above the view, not erased by it
    assert out.rstrip().endswith("\x1b[?25h") and "input" in out  # and in the view's last rendering


def _degrees_copy(tmp_path: Path) -> Path:
    import math

    lines = CROSS.read_text().splitlines()
    out = [lines[0], "s,deg,deg,N*m,N*m"]
    for line in lines[1:]:
        t, q1, q2, *tau = line.split(",")
        out.append(",".join([t, repr(math.degrees(float(q1))), repr(math.degrees(float(q2))), *tau]))
    path = tmp_path / CROSS.name
    path.write_text("\n".join(out) + "\n")
    (tmp_path / CROSS.with_suffix(".toml").name).write_text(CROSS.with_suffix(".toml").read_text())
    return path


def test_the_stream_summary_lists_the_unit_conversions_as_track_does(tmp_path):
    from ampt_cli.config import config_for_log
    from ampt_cli.pipeline import track_log
    from ampt_cli.stream.run import run_stream

    log = _degrees_copy(tmp_path)
    tracked = track_log(log, DEXTAR).summary["warnings"]
    assert any("deg" in w and "converted to rad" in w for w in tracked), tracked
    cfg = config_for_log(DEXTAR, log)
    lines = log.read_text().splitlines(keepends=True)
    streamed = run_stream(cfg, [(time.perf_counter(), lines)]).summary["warnings"]
    assert [w for w in tracked if "converted" in w] == [w for w in streamed if "converted" in w]


def test_an_unpaced_input_is_tracked_in_slices_and_latency_starts_at_the_read(monkeypatch):
    """``cat log | ampt stream``: a block of lines read at once is tracked CHUNK samples at a time, each sample
    stamped when it is read, so a step's latency is not the time of the whole block (queueing)."""
    from ampt_cli.config import config_for_log
    from ampt_cli.stream import engine, run

    sizes, stamps = [], []
    push_many = engine.OnlineTracker.push_many

    def spy(self, samples, read_at=None):
        sizes.append(len(samples))
        stamps.append(read_at)
        return push_many(self, samples, read_at)

    monkeypatch.setattr(engine.OnlineTracker, "push_many", spy)
    cfg = config_for_log(DEXTAR, CROSS)
    lines = CROSS.read_text().splitlines(keepends=True)
    steps = []
    run.run_stream(cfg, [(time.perf_counter(), lines)], emit=steps.append)
    assert max(sizes) <= run.CHUNK < len(lines) - 1
    assert all(r is not None and len(r) == n for r, n in zip(stamps, sizes))
    assert steps and all(s["latency_ms"] >= 0 for s in steps)


def test_the_stream_docs_state_what_is_measured():
    doc = " ".join((ROOT / "docs" / "stream.md").read_text().split())
    assert "about a second after start" not in doc
    assert "from the moment the sample that completed the step was read" in doc


# --- 9. a robot with linear actuators is worded as one --------------------------------------------------------
def test_simulate_words_the_3rpr_model_error_in_forces():
    from types import SimpleNamespace

    from ampt_cli.cli.simulate_cmd import _summary

    r = SimpleNamespace(model_error={"force_percent": 2.02, "uncontrolled_force": 0.5}, start_mode=-1,
                        final_mode=1, mode_changes=1, crossing_times=[0.29], files={"log": "x.csv"}, samples=10,
                        duration=0.04)
    assert "model error: 2.02 % of f_max" in _summary(r)


def test_the_sweep_heatmap_and_footer_say_f_max_for_linear_actuators(tmp_path):
    from ampt_cli.cli.sweep_cmd import _footer
    from ampt_cli.sweep import run_sweep

    result = run_sweep([RPR3_LOG], RPR3, "2", tmp_path / "s", workers=1)
    data = result.to_dict()
    assert data["effort_max"] == "f_max"
    assert "ετ in % of f_max" in _footer(data)
    from ampt_cli.sweep.heatmap import heatmap_figure

    fig = heatmap_figure(result.blocks, result.taus, result.verdicts(), data["effort_max"])
    assert any(ax.get_xlabel() == "ετ (% of f_max)" for ax in fig.axes)


def test_config_check_words_the_3rpr_encoder_in_metres():
    from ampt_cli.cli.config_cmd import _table
    from ampt_cli.config import check_config
    from rich.console import Console

    import io

    table = _table(check_config(RPR3))
    buf = io.StringIO()
    Console(file=buf, width=200).print(table)
    text = buf.getvalue()
    assert "2π" not in text and "1/counts_per_m" in text and "% f_max" in text


def test_the_branches_word_an_undecided_mode(capsys, bounce_summary):
    s = {**bounce_summary, "branches": [*bounce_summary["branches"],
                                         {"mode": 0, "boxes": 11, "pose_width": 0.004, "vel_width": 0.1,
                                          "widest_box": 0.001}]}
    text = _table(s, capsys)
    assert "+0" not in text and "undecided: 4.00 mm (11 boxes)" in text


def test_a_3rpr_log_with_the_dextar_config_names_the_3rpr_config(tmp_path):
    r = runner.invoke(app, ["track", str(RPR3_LOG), "-c", DEXTAR, "--out", str(tmp_path / "o")])
    line = _one_error(r, "fits another robot", "--config configs/3rpr.toml")
    assert "got an array of 3" not in line
    bare = tmp_path / RPR3_LOG.name  # without its overlay: the columns say it
    bare.write_text(RPR3_LOG.read_text())
    r = runner.invoke(app, ["track", str(bare), "-c", DEXTAR, "--out", str(tmp_path / "p")])
    _one_error(r, "column 'q1' not found", "fit another robot, the 3-RPR", "--config configs/3rpr.toml")


# --- 11. small things -----------------------------------------------------------------------------------------
def test_the_readme_example_leaves_no_untracked_folder():
    out = subprocess.run(["git", "check-ignore", "-q", "sample_logs/cross_a090_v0779.csv.ampt/steps.parquet"],
                         cwd=ROOT, check=False)
    assert out.returncode == 0  # ignored


def test_the_batch_table_keeps_full_names_off_a_terminal():
    import io

    from rich.console import Console

    from ampt_cli.cli import batch_cmd

    name = "recordings/lab-2026/robot-7/session-12/cross_a090_v0779_with_a_long_descriptive_name.csv"
    data = {"folder": "recordings", "expect": "expect.toml", "cases": [
        {"path": name, "tau_percent": 10.0, "verdict": "success", "final_mode": -1, "expected": "success, -1",
         "status": "pass", "message": "", "error": None}]}
    console = batch_cmd.stdout_console()  # pytest's stdout is not a terminal
    assert not console.is_terminal
    buf = io.StringIO()
    Console(file=buf, width=console.width).print(batch_cmd._table(data))
    assert name in buf.getvalue()


# --- 10. figures ----------------------------------------------------------------------------------------------
def _boxes_fig(out: Path, log: Path, config: str):
    from ampt_cli.config import config_for_log
    from ampt_cli.report import read_boxes, read_steps
    from ampt_cli.report.plots import boxes_figure, read_truth_track
    from ampt_cli.robots import make_robot
    from ampt_cli.robots.base import pose_names

    robot = make_robot(config_for_log(config, log).robot)
    s = json.loads((out / "summary.json").read_text())
    fig = boxes_figure(read_steps(out / "steps.parquet"), robot, s["name"], read_boxes(out / "union.parquet"),
                       read_truth_track(log, pose_names(robot)), s)
    (ax,) = [a for a in fig.axes if a.get_label() != "zoom"]
    return fig, ax


@pytest.fixture(scope="module")
def figures_runs(tmp_path_factory, bounce_summary):
    """The perpendicular five-bar crossing and the 3-RPR crossing, tracked once (the bounce: bounce_summary)."""
    tmp = tmp_path_factory.mktemp("figs")
    runs = {"bounce": (Path(bounce_summary["files"]["summary"]).parent, BOUNCE, DEXTAR)}
    for key, log, config in (("cross", CROSS, DEXTAR), ("rpr3", RPR3_LOG, RPR3)):
        out = tmp / key
        r = runner.invoke(app, ["track", str(log), "-c", config, "--out", str(out)])
        assert r.exit_code == 0, r.output
        runs[key] = (out, log, config)
    return runs


def test_the_boxes_panel_of_a_near_vertical_path_is_not_a_strip(figures_runs):
    from ampt_cli.report.plots import BOXES_MAX_RATIO

    fig, ax = _boxes_fig(*figures_runs["cross"])
    fig.canvas.draw()
    pos = ax.get_position()
    w_in, h_in = pos.width * fig.get_figwidth(), pos.height * fig.get_figheight()
    assert h_in / w_in <= BOXES_MAX_RATIO * 1.01  # was 4: 643 x 742 px for the whole figure


def test_the_zoom_has_a_frame_and_no_leader_lines(figures_runs):
    fig, ax = _boxes_fig(*figures_runs["cross"])
    (zoom,) = [a for a in ax.child_axes if a.get_label() == "zoom"]
    fig.canvas.draw()
    from matplotlib.patches import ConnectionPatch

    connectors = [p for p in ax.findobj(ConnectionPatch) if p.get_visible()]
    assert not connectors
    assert [p for p in ax.patches if p.get_gid() == "zoom_frame"]


def test_one_phi_for_the_legend_and_the_zoom(figures_runs):
    import re

    fig, ax = _boxes_fig(*figures_runs["rpr3"])
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    (locus,) = [t for t in labels if t.startswith("Type 2 locus at φ")]
    (zoom,) = [a for a in ax.child_axes if a.get_label() == "zoom"]
    legend_phi = re.search(r"φ = (-?[\d.]+)", locus).group(1)
    zoom_phi = re.search(r"φ = (-?[\d.]+)", zoom.get_title()).group(1)
    assert legend_phi == zoom_phi
    assert "as in the zoom" in locus


def test_no_zoom_when_it_would_cover_most_of_the_run(figures_runs):
    fig, ax = _boxes_fig(*figures_runs["bounce"])
    assert not [a for a in ax.child_axes if a.get_label() == "zoom"]
    assert ax.get_legend().get_title().get_text().startswith("no zoom: the mode is undecided or")


def test_undecided_boxes_are_faint_outlines(figures_runs):
    fig, ax = _boxes_fig(*figures_runs["rpr3"])
    (grey,) = [c for c in ax.collections if c.get_gid() == "undecided_boxes"]
    assert np.all(grey.get_facecolors()[:, 3] == 0.0)
    assert np.all(grey.get_edgecolors()[:, 3] <= 0.25)


def test_calibrate_words_the_3rpr_bound_in_f_max(capsys):
    from ampt_cli.cli.calibrate_cmd import _print

    data = {"log": "x.csv", "tolerance": 0.5, "effort_max": "f_max", "range": [0, 40],
            "min_not_empty": {"tau": 0, "empty_at": None}, "success_ranges": [], "runs": 1, "rounds": 1,
            "seconds": 0.1, "verdicts": []}
    _print(data)
    assert "ετ in % of f_max" in capsys.readouterr().out


def test_sweep_warns_for_an_implausible_level(tmp_path):
    r = runner.invoke(app, ["sweep", str(tmp_path / "none.csv"), "--tau", "5,250", "--out", str(tmp_path / "s")])
    warned = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: --tau: 250 %")]
    assert len(warned) == 1, r.stderr
