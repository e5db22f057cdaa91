"""``ampt sweep``: grid layout, equality with ``ampt track``, resume, Ctrl-C, Dask (ampt_cli/sweep)."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app
from ampt_cli.config import load_config
from ampt_cli.errors import InputError
from ampt_cli.pipeline import track_log
from ampt_cli.simulate import simulate
from ampt_cli.sweep import parse_taus, run_sweep
from ampt_cli.sweep.plan import Block, LogEntry, layout
from ampt_cli.sweep.results import COLUMNS

runner = CliRunner()
SHORT = {"simulator": {"rest_before": 0.02, "rest_after": 0.02}}  # 40-sample crossings: a fast suite
TAUS = (5.0, 10.0)
COMPARED = ("verdict", "start_mode", "final_mode", "last_certified_mode", "stop_step", "steps",
            "max_pose_width", "max_vel_width", "final_pose_width")


@pytest.fixture(scope="module")
def logs(tmp_path_factory, dextar_toml_path):
    out = tmp_path_factory.mktemp("logs")
    cfg = load_config(dextar_toml_path, overrides=SHORT)
    return [Path(simulate("crossing", cfg, out, f"c{a}", a, a, 0.779).files["log"]) for a in (60, 120)]


@pytest.fixture(scope="module")
def dextar_toml_path():
    return Path(__file__).resolve().parents[1] / "configs" / "dextar.toml"


@pytest.fixture(scope="module")
def singles(logs, dextar_toml_path):
    """``ampt track``'s library twin, run by run: {(log, ετ): summary}."""
    return {(str(p), t): track_log(p, dextar_toml_path, tau_percent=t).summary for p in logs for t in TAUS}




def _same(row: dict, summary: dict) -> None:
    for k in COMPARED:
        assert row[k] == summary[k], (k, row[k], summary[k])
    changes = summary["mode_changes"]
    assert row["detection_time"] == (changes[0]["time"] if changes else None)
    assert row["mode_changes"] == len(changes)


def test_batched_widths_equal_single_runs_exactly(logs, singles, dextar_toml_path, tmp_path):
    result = run_sweep(logs, dextar_toml_path, TAUS, tmp_path / "exact", workers=1, chunk=4)
    for row in result.rows:
        _same(row, singles[(row["recording"], row["tau_percent"])])


def test_parse_taus():
    assert parse_taus("10, 1,2,2") == (1.0, 2.0, 10.0)
    with pytest.raises(InputError, match=r"^--tau: 'x' is not a number \(expected e\.g\. 1,2,5,10\)$"):
        parse_taus("1,x")
    with pytest.raises(InputError, match=r"^--tau: -1 is not a percentage >= 0"):
        parse_taus("-1")


def test_layout_blocks_by_v_sing_rows_by_alpha_no_meta_last():
    e = [LogEntry("b.csv", "b", 90.0, 0.779), LogEntry("a.csv", "a", 30.0, 0.779), LogEntry("z.csv", "z"),
         LogEntry("c.csv", "c", 45.0, 0.584), LogEntry("y.csv", "y", 30.0, None)]
    blocks = layout(e)
    assert [b.v_sing for b in blocks] == [0.584, 0.779, None]
    assert [x.label for x in blocks[1].entries] == ["a", "b"]
    assert [x.label for x in blocks[2].entries] == ["y", "z"]
    assert Block(None, ()).title == "no metadata" and blocks[0].title == "v_sing = 0.584 m/s"


def test_sweep_cli_equals_track_run_by_run_and_reports_a_corrupt_log(logs, singles, dextar_toml_path, tmp_path):
    bad = logs[0].parent / "broken.csv"
    bad.write_text("time,q1,q2,tau1,tau2\n0,1,2\n", encoding="utf-8")
    out = tmp_path / "sweep"
    args = ["sweep", *map(str, logs), str(bad), "--config", str(dextar_toml_path), "--tau", "10,5",
            "--out", str(out), "--workers", "2", "--chunk", "2", "--json"]
    res = runner.invoke(app, args)
    # the corrupt log is one stderr line and exit 2; the others are all tracked
    assert res.exit_code == 2, res.output
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: 1 recording(s) could not be tracked: ")
    assert "broken.csv" in lines[0]
    data = json.loads(res.stdout)
    assert data["taus"] == list(TAUS) and data["tracked"] == 4
    good = [r for r in data["runs"] if r["verdict"] != "error"]
    assert len(good) == 4
    for row in good:
        _same(row, singles[(row["recording"], row["tau_percent"])])
    errs = [r for r in data["runs"] if r["verdict"] == "error"]
    assert [r["recording"] for r in errs] == [str(bad)] * 2 and "broken.csv" in errs[0]["reason"]
    # files: the table as Parquet and CSV, the heat-map, one part per chunk
    table = pq.read_table(out / "results.parquet")
    assert table.column_names == list(COLUMNS) and table.num_rows == 6
    assert (out / "results.csv").read_text().splitlines()[0].replace('"', "").split(",") == list(COLUMNS)
    assert (out / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(list((out / "parts").glob("part-*.parquet"))) == 2
    # grid: one block for v_sing 0.779 with rows by α, the unreadable log in the no-metadata block
    block, rest = data["grid"]
    assert block["v_sing"] == 0.779 and [r["alpha_deg"] for r in block["rows"]] == [60.0, 120.0]
    assert rest["v_sing"] is None and rest["rows"][0]["verdicts"] == ["error", "error"]
    bad.unlink()


def test_interrupt_keeps_finished_runs_and_resume_skips_them(logs, singles, dextar_toml_path, tmp_path):
    out = tmp_path / "sweep"

    def stop_after_first_chunk(done: float) -> None:
        if done >= 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(logs[:1], dextar_toml_path, TAUS, out, workers=1, chunk=1, on_progress=stop_after_first_chunk)
    assert len(list((out / "parts").glob("part-*.parquet"))) == 1
    kept = pq.read_table(out / "results.parquet").to_pylist()
    assert len(kept) == 1 and json.loads((out / "sweep.json").read_text())["interrupted"] is True
    started = []
    result = run_sweep(logs[:1], dextar_toml_path, TAUS, out, workers=1, resume=True,
                       on_start=lambda todo, done: started.append((todo, done)))
    assert started == [(1, 1)] and result.tracked == 1 and result.resumed == 1
    for row in result.rows:
        _same(row, singles[(row["recording"], row["tau_percent"])])
    again = run_sweep(logs[:1], dextar_toml_path, TAUS, out, workers=1, resume=True)
    assert again.tracked == 0 and again.resumed == 2
    fresh = run_sweep(logs[:1], dextar_toml_path, (5.0,), out, workers=1)  # no --resume: start over
    assert fresh.tracked == 1 and len(list((out / "parts").glob("part-*.parquet"))) == 1


@pytest.mark.slow  # end to end through subprocesses (docs/testing.md)
def test_ctrl_c_exits_130_and_keeps_parts(logs, dextar_toml_path, tmp_path):
    out = tmp_path / "sweep"
    ampt = Path(sys.executable).with_name("ampt")
    cmd = [str(ampt), "sweep", *map(str, logs), "-c", str(dextar_toml_path), "--tau", ",".join(map(str, range(1, 31))),
           "--out", str(out), "--workers", "2", "--chunk", "1"]
    # a suite started in the background (`pytest &`) ignores SIGINT, and the child would inherit that
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        # after the first part: a cold numba cache compiles for a minute or two first, and a Ctrl-C then
        # can land in llvmlite's ctypes callback, which prints it and carries on (numba's, not ours)
        deadline = time.monotonic() + 300
        while not list((out / "parts").glob("part-*.parquet")) and time.monotonic() < deadline:
            if proc.poll() is not None:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "interrupted"
    parts = list((out / "parts").glob("part-*.parquet"))
    assert 1 <= len(parts) < 60
    assert pq.read_table(out / "results.parquet").num_rows == len(parts)


def test_dask_results_equal_local(logs, dextar_toml_path, tmp_path):
    distributed = pytest.importorskip("distributed")
    local = run_sweep(logs[:1], dextar_toml_path, TAUS, tmp_path / "local", workers=1)
    with distributed.LocalCluster(n_workers=1, processes=False, host="127.0.0.1", protocol="tcp",
                                  dashboard_address=None) as cluster:
        remote = run_sweep(logs[:1], dextar_toml_path, TAUS, tmp_path / "dask", scheduler=cluster.scheduler_address)
    drop = ("seconds", "chunk")
    assert [{k: v for k, v in r.items() if k not in drop} for r in remote.rows] == [
        {k: v for k, v in r.items() if k not in drop} for r in local.rows
    ]


def test_missing_dask_is_one_line(logs, dextar_toml_path, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    res = runner.invoke(app, ["sweep", str(logs[0]), "-c", str(dextar_toml_path), "--tau", "5", "--out",
                              str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:1"])
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [
        "error: --scheduler: dask.distributed is not installed (expected: pip install 'ampt[dask]')"
    ]


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--tau", "1,x"], "error: --tau: 'x' is not a number (expected e.g. 1,2,5,10)"),
        (["--workers", "0"], "error: --workers: 0 is not a number of processes >= 1"),
        (["--chunk", "0"], "error: --chunk: 0 is not a number of runs >= 1"),
    ],
)
def test_bad_input_is_one_line_exit_2(logs, dextar_toml_path, tmp_path, extra, message):
    res = runner.invoke(app, ["sweep", str(logs[0]), "-c", str(dextar_toml_path), "--out", str(tmp_path), *extra])
    assert res.exit_code == 2 and res.stderr.splitlines() == [message]


def test_bad_main_config_stops_everything(logs, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[robot]\nkind = "sixbar"\n', encoding="utf-8")
    res = runner.invoke(app, ["sweep", str(logs[0]), "-c", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and len(res.stderr.splitlines()) == 1 and "robot.kind" in res.stderr


def test_help():
    res = runner.invoke(app, ["sweep", "--help"])
    assert res.exit_code == 0 and "--tau" in res.stdout and "--resume" in res.stdout and "--scheduler" in res.stdout

