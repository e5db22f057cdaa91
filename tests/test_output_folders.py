"""An output folder holds one consistent result; a closed stdout is exit 141 (ampt_cli/report/outdir.py, cli/main.py).

Reusing a folder must not leave the files of an earlier run next to the new
ones (figures of another method, ``union.parquet`` of a run that wrote none,
an old ``sweep.json``), and must never remove a file ampt did not write.
A reader that closes the pipe (``ampt sweep ... | head -1``) ends the
command quietly with the shell's 141, not 1 (``batch``'s mismatch).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app
from ampt_cli.report.outdir import MANIFEST, claim
from ampt_cli.sweep import run_sweep

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "dextar.toml"
AMPT = Path(sys.executable).with_name("ampt")  # the installed command, as a shell runs it
runner = CliRunner()


@pytest.fixture
def log(tmp_path: Path) -> Path:
    """The shortest shipped recording (90 steps) with its overlay, in a scratch folder."""
    for suffix in (".csv", ".toml"):
        shutil.copy(ROOT / "sample_logs" / f"inside_v0779{suffix}", tmp_path / f"inside_v0779{suffix}")
    return tmp_path / "inside_v0779.csv"


def _track(log: Path, out: Path, *args: str):
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--out", str(out), "--json", *args])
    assert r.exit_code in (0, 3, 4), r.output
    return json.loads(r.stdout)


def _names(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


def _listed(summary: dict) -> set[str]:
    return {Path(f).name for f in summary["files"].values()}


@pytest.mark.slow  # two full tracks with figures (docs/testing.md)
def test_second_track_leaves_nothing_of_the_first(log, tmp_path):
    out = tmp_path / "D"
    first = _track(log, out, "--plot")
    assert {"boxes.png", "widths.png", "union.parquet"} <= _listed(first)
    (out / "notes.txt").write_text("the user's own file\n")
    second = _track(log, out, "--method", "newton")  # no union, no figure
    assert second["method"] == "newton"
    assert _names(out) == _listed(second) | {"notes.txt", MANIFEST}, "a file of the first run was left"
    assert not list(out.glob("*.png")) and not (out / "union.parquet").exists()
    third = _track(log, out, "--method", "vmax", "--format", "csv")
    assert _names(out) == _listed(third) | {"notes.txt", MANIFEST} and "steps.parquet" not in _names(out)
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["method"] == "vmax" and (out / "notes.txt").read_text() == "the user's own file\n"
    manifest = json.loads((out / MANIFEST).read_text())["outputs"]["track"]
    assert manifest["complete"] and set(manifest["files"]) == _listed(third)


def test_folder_written_before_the_manifest_loses_only_ampt_names(log, tmp_path):
    out = tmp_path / "D"
    _track(log, out, "--plot")
    (out / MANIFEST).unlink()  # as an older ampt left it
    (out / "notes.txt").write_text("mine\n")
    (out / "my-boxes.png").write_bytes(b"not ampt's")
    (out / "sub").mkdir()
    (out / "sub" / "boxes.png").write_bytes(b"not ampt's either")
    second = _track(log, out)  # no --plot
    assert _names(out) == _listed(second) | {"notes.txt", "my-boxes.png", "sub", MANIFEST}
    assert (out / "sub" / "boxes.png").exists()


def test_failed_run_keeps_the_previous_result(log, tmp_path):
    out = tmp_path / "D"
    first = _track(log, out, "--plot")
    before = _names(out)
    # the initial box holds no pose of the first sample: found once tracking has started
    r = runner.invoke(app, ["track", str(log), "-c", str(CONFIG), "--out", str(out), "--x0", "0.09,0.1,0.05,0.06"])
    assert r.exit_code == 2
    assert _names(out) == before and json.loads((out / "summary.json").read_text())["verdict"] == first["verdict"]
    second = _track(log, out)  # the next complete run still cleans the first one's figures
    assert _names(out) == _listed(second) | {MANIFEST}


@pytest.mark.slow  # track and compare with figures (docs/testing.md)
def test_track_and_compare_keep_each_others_files(log, tmp_path):
    out = tmp_path / "D"
    _track(log, out, "--method", "newton")
    r = runner.invoke(app, ["compare", str(log), "-c", str(CONFIG), "--out", str(out), "--plot"])
    assert r.exit_code == 0, r.output
    assert {"compare.png", "steps.parquet", "summary.json"} <= _names(out)
    second = _track(log, out)
    assert _names(out) == _listed(second) | {"compare.png", MANIFEST}
    assert set(json.loads((out / MANIFEST).read_text())["outputs"]) == {"track", "compare"}


def test_manifest_names_outside_the_folder_are_never_removed(tmp_path):
    out = tmp_path / "D"
    out.mkdir()
    (tmp_path / "outside.txt").write_text("x")
    (out / "sub").mkdir()
    (out / "sub" / "inner.txt").write_text("x")
    (out / "old.png").write_text("x")
    listed = ["../outside.txt", str(tmp_path / "outside.txt"), "sub/inner.txt", "sub", ".", "old.png"]
    (out / MANIFEST).write_text(json.dumps({"outputs": {"track": {"files": listed}}}))
    claim(out, "track").commit([])
    assert (tmp_path / "outside.txt").exists() and (out / "sub" / "inner.txt").exists()
    assert not (out / "old.png").exists()  # the one name that is a file of the folder


def test_sweep_rerun_drops_the_old_results_at_its_start(log, tmp_path):
    out = tmp_path / "S"
    first = run_sweep([log], CONFIG, (5.0,), out, workers=1)
    assert {"sweep.json", "heatmap.png", "results.parquet"} <= {Path(f).name for f in first.files.values()}
    (out / "notes.txt").write_text("mine\n")

    def stop(todo, done):
        raise KeyboardInterrupt  # Ctrl-C before any run finished

    with pytest.raises(KeyboardInterrupt):
        run_sweep([log], CONFIG, (10.0,), out, workers=1, on_start=stop)
    left = _names(out)
    assert not left & {"sweep.json", "heatmap.png", "results.parquet", "results.csv"}, left
    assert "notes.txt" in left and not list((out / "parts").iterdir())
    again = run_sweep([log], CONFIG, (10.0,), out, workers=1)
    assert json.loads((out / "sweep.json").read_text())["taus"] == [10.0] and again.tracked == 1


def test_sweep_over_a_legacy_folder_replaces_its_files(log, tmp_path):
    out = tmp_path / "S"
    out.mkdir()
    (out / "sweep.json").write_text('{"taus": [99]}')
    (out / "heatmap.pdf").write_text("old figure")  # a name ampt writes, not rewritten by this run
    r = runner.invoke(app, ["sweep", str(log), "-c", str(CONFIG), "--tau", "5", "-j", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert json.loads((out / "sweep.json").read_text())["taus"] == [5.0]
    assert not (out / "heatmap.pdf").exists() and (out / "heatmap.png").exists()


def test_sweep_resume_still_resumes(log, tmp_path):
    out = tmp_path / "S"
    run_sweep([log], CONFIG, (5.0,), out, workers=1)
    parts = sorted((out / "parts").iterdir())
    result = run_sweep([log], CONFIG, (5.0, 10.0), out, workers=1, resume=True)
    assert result.resumed == 1 and result.tracked == 1
    assert set(parts) <= set((out / "parts").iterdir())
    assert json.loads((out / "sweep.json").read_text())["taus"] == [5.0, 10.0]


# --- a reader that closes the pipe -------------------------------------------------------------

def _closed_stdout(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """Run ampt with a stdout whose reader has gone before anything is written."""
    proc = subprocess.Popen([str(AMPT), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=cwd)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    return subprocess.CompletedProcess(args, proc.wait(timeout=300), "", err)


@pytest.mark.parametrize("verb", [  # each a subprocess: the fast tier keeps one (docs/testing.md)
    v if v == "track-table" else pytest.param(v, marks=pytest.mark.slow)
    for v in ["version", "track-json", "track-table", "sweep", "batch"]
])
def test_closed_stdout_is_exit_141_without_a_word(verb, log, tmp_path):
    args = {
        "version": ["--version"],
        "track-json": ["track", str(log), "-c", str(CONFIG), "--json"],
        "track-table": ["track", str(log), "-c", str(CONFIG)],
        "sweep": ["sweep", str(log), "-c", str(CONFIG), "--tau", "5,10", "-j", "1", "--out", str(tmp_path / "S")],
        # every recording matches its expectation: without the pipe this would be exit 0
        "batch": ["batch", str(ROOT / "sample_logs"), "-c", str(CONFIG), "--expect",
                  str(ROOT / "sample_logs" / "expect.toml"), "-j", "1"],
    }[verb]
    res = _closed_stdout(args, tmp_path)
    assert res.returncode == 141, res.stderr
    assert res.stderr == "", res.stderr


@pytest.mark.slow  # end to end through subprocesses (docs/testing.md)
def test_head_minus_one_on_a_stream(log, tmp_path):
    """``ampt stream < log | head -1``: one line read, the pipe closed, later steps end the command."""
    lines = log.read_text().splitlines(keepends=True)
    proc = subprocess.Popen([str(AMPT), "stream", "-c", str(CONFIG), "--overlay", str(log.with_suffix(".toml"))],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdin.write("".join(lines[:20]).encode())
    proc.stdin.flush()
    first = json.loads(proc.stdout.readline())
    assert "step" in first and "final" not in first
    proc.stdout.close()  # head -1 is done
    try:
        proc.stdin.write("".join(lines[20:]).encode())
        proc.stdin.close()
    except BrokenPipeError:  # it may already have gone at the next step
        pass
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 141, err
    assert "Traceback" not in err and "error" not in err, err
