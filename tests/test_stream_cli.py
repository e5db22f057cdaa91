"""``ampt stream`` through its three inputs gives the per-step boxes and the verdict of ``ampt track``.

The command runs in a subprocess (as a lab would run it), fed by this test:
standard input, a file written line by line while it is read (``--follow``),
and real UDP datagrams on localhost (``--udp``).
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

from ampt_cli.config import config_for_log, load_config
from ampt_cli.io import read_recording
from ampt_cli.pipeline import track_log
from ampt_cli.stream.packets import PacketLayout

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "dextar.toml"
LOG = ROOT / "sample_logs" / "cross_a090_v0779.csv"
OVERLAY = LOG.with_suffix(".toml")
AMPT = [str(Path(sys.executable).with_name("ampt"))]  # the installed command


@pytest.fixture(scope="module")
def reference():
    return track_log(LOG, CONFIG, tau_percent=10)


def _cmd(*extra) -> list[str]:
    return [*AMPT, "stream", "--config", str(CONFIG), "--overlay", str(OVERLAY), "--tau", "10", *extra]


def _check(lines: list[str], ref) -> dict:
    objs = [json.loads(line) for line in lines if line.strip()]
    final = objs[-1]
    assert final["final"] is True
    steps = objs[:-1]
    assert [o["step"] for o in steps] == [r["step"] for r in ref.outcome.rows]
    for o, r in zip(steps, ref.outcome.rows):
        assert o["pose"] == {"lo": [r["x_lo"], r["y_lo"]], "hi": [r["x_hi"], r["y_hi"]]}
        assert o["velocity"] == {"lo": [r["vx_lo"], r["vy_lo"]], "hi": [r["vx_hi"], r["vy_hi"]]}
        assert o["mode"] == r["mode"] and o["boxes"] == r["boxes"]
        assert o["latency_ms"] >= 0
    for key in ("verdict", "reason", "final_mode", "mode_changes", "boxes_max", "refutations", "branches"):
        assert final[key] == ref.summary[key], key
    changes = [o for o in steps if "mode_change" in o]
    assert [c["mode_change"] for c in changes] == ref.summary["mode_changes"]
    return final


def test_standard_input(reference, tmp_path):
    out = tmp_path / "out"
    res = subprocess.run(_cmd("--out", str(out)), input=LOG.read_text(), capture_output=True, text=True, timeout=300,
                         cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    _check(res.stdout.splitlines(), reference)
    assert (out / "summary.json").exists() and (out / "steps.parquet").exists() and (out / "union.parquet").exists()
    assert not [p for p in out.iterdir() if p.name.startswith(".tmp-")], "a temporary file was left"


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_follow_a_file_written_line_by_line(reference, tmp_path):
    growing = tmp_path / "growing.csv"
    lines = LOG.read_text().splitlines(keepends=True)

    def writer():
        with open(growing, "w", encoding="utf-8") as f:
            for i, line in enumerate(lines):
                if i == len(lines) // 2:  # a line written in two pieces
                    f.write(line[:5])
                    f.flush()
                    time.sleep(0.01)
                    f.write(line[5:])
                else:
                    f.write(line)
                f.flush()
                time.sleep(0.001)

    proc = subprocess.Popen(_cmd("--follow", str(growing), "--idle", "1.5"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    t = threading.Thread(target=writer)
    t.start()
    stdout, stderr = proc.communicate(timeout=300)
    t.join()
    assert proc.returncode == 0, stderr
    _check(stdout.splitlines(), reference)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_udp_datagrams_on_localhost(reference, tmp_path):
    cfg = config_for_log(CONFIG, LOG, None)
    rec = read_recording(LOG, cfg.log, cfg.sampling, cfg.encoder)
    layout = PacketLayout.from_config(load_config(CONFIG))
    port = _free_port()
    proc = subprocess.Popen(_cmd("--udp", f"127.0.0.1:{port}", "--idle", "2"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    first = proc.stderr.readline()  # the listener says when it listens
    assert first.startswith(f"listening on udp 127.0.0.1:{port}"), first
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.sendto(b"\x00" * 7, ("127.0.0.1", port))  # wrong size: reported, skipped
        for t, q, tau in zip(rec.time, rec.q, rec.tau):
            s.sendto(layout.encode(float(t), {"q1": q[0], "q2": q[1], "tau1": tau[0], "tau2": tau[1]}),
                     ("127.0.0.1", port))
            time.sleep(0.0005)  # loopback drops a burst otherwise
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    _check(stdout.splitlines(), reference)
    assert "packet 1: 7 bytes (expected 40" in stderr


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_malformed_lines_are_reported_and_skipped(reference, tmp_path):
    lines = LOG.read_text().splitlines()
    bad = lines[:20] + ["0.077,abc,0.1,0.2,0.3", "not,a,number", lines[19]] + lines[20:]  # text, text, time repeats
    res = subprocess.run(_cmd(), input="\n".join(bad) + "\n", capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    _check(res.stdout.splitlines(), reference)
    err = res.stderr.splitlines()
    assert any("'abc' is not a number" in line for line in err)
    assert any("time repeats" in line for line in err)


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_a_hole_in_the_sampling_ends_the_stream_with_a_summary(tmp_path):
    lines = LOG.read_text().splitlines()
    holed = lines[:40] + lines[45:]  # five samples missing: no sound step across
    res = subprocess.run(_cmd(), input="\n".join(holed) + "\n", capture_output=True, text=True, timeout=300, cwd=tmp_path)
    objs = [json.loads(line) for line in res.stdout.splitlines()]
    assert objs[-1]["final"] is True and objs[-1]["stream"]["samples"] == 39
    assert "the stream ends at the sample before it" in res.stderr
    assert res.returncode in (0, 3)


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_a_stalled_writer_ends_a_follow_after_idle(tmp_path):
    growing = tmp_path / "stalled.csv"
    growing.write_text("\n".join(LOG.read_text().splitlines()[:30]) + "\n")
    t0 = time.perf_counter()
    res = subprocess.run(_cmd("--follow", str(growing), "--idle", "0.5"), capture_output=True, text=True, timeout=120,
                         cwd=tmp_path)
    assert time.perf_counter() - t0 < 60
    objs = [json.loads(line) for line in res.stdout.splitlines()]
    assert objs[-1]["final"] is True and objs[-1]["steps"] == 26  # 29 samples: steps 1 .. 26 (k needs k + 2)
    # the stream ends at rest before the crossing: certified in the start mode at its last step
    assert res.returncode == 0 and objs[-1]["final_mode"] == 1


@pytest.mark.parametrize("args, message", [
    (["--follow", "a.csv", "--udp", "127.0.0.1:1"], "--follow and --udp: one input at a time"),
    (["--udp", "nohost"], "--udp 'nohost': expected HOST:PORT"),
    (["--idle", "0"], "--idle: 0.0 is not a duration > 0 s"),
    (["--format", "xls"], "--format: 'xls' is not a table format"),
])
def test_bad_options_are_one_line_exit_2(tmp_path, args, message):
    res = subprocess.run(_cmd(*args), input="", capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and message in res.stderr


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_on_change_runs_the_command_with_the_new_mode(tmp_path):
    mark = tmp_path / "changes.txt"
    res = subprocess.run(_cmd("--on-change", f'echo "$AMPT_MODE $AMPT_PREVIOUS_MODE $AMPT_STEP" >> {mark}'),
                         input=LOG.read_text(), capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    for _ in range(100):  # the command runs in the background
        if mark.exists() and mark.read_text().strip():
            break
        time.sleep(0.05)
    assert mark.read_text().split() == ["-1", "+1", "43"]


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_stdin_without_any_sample_is_bad_input(tmp_path):
    res = subprocess.run(_cmd(), input="time,q1,q2,tau1,tau2\n", capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 2 and "no sample received" in res.stderr


@pytest.mark.slow  # an ampt stream subprocess; test_standard_input stays fast (docs/testing.md)
def test_a_stream_too_short_for_a_step_ends_in_strict_json(tmp_path):
    """Three samples make no step: the summary's undefined figures are null, never NaN (strict JSON)."""
    head = LOG.read_text().splitlines()[:4]  # the header and the first three samples of the recording
    text = "\n".join(head) + "\n"
    res = subprocess.run(_cmd(), input=text, capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert res.returncode == 3, res.stderr

    def refuse(name):
        raise AssertionError(f"{name} in the JSON output")

    final = json.loads(res.stdout.strip().splitlines()[-1], parse_constant=refuse)
    assert final["final"] is True and final["steps"] == 0 and final["stop_time"] is None
