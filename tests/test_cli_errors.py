"""Every bad command line is one stderr line and exit 2: click's usage errors and non-finite numbers."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app

ROOT = Path(__file__).resolve().parent.parent
LOG = str(ROOT / "sample_logs" / "inside_v0779.csv")
CONFIG = str(ROOT / "configs" / "dextar.toml")
runner = CliRunner()


def _one_line(result, *needles: str) -> str:
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: ")
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize(
    "args, needles",
    [
        (["track"], ("ampt track", "Missing argument", "--help")),
        (["track", LOG, "--bogus"], ("No such option: --bogus",)),
        (["track", LOG, "--tau", "abc"], ("'--tau'",)),
        (["frobnicate"], ("No such command 'frobnicate'",)),
        (["config", "check"], ("ampt config check", "Missing argument")),
        (["sweep", LOG], ("Missing option '--out'",)),
        (["batch", "sample_logs"], ("--expect",)),
        (["simulate", "crossing", "--seed", "x"], ("'--seed'",)),
    ],
)
def test_usage_errors_are_one_line(args, needles):
    _one_line(runner.invoke(app, args), *needles)


def test_help_and_version_still_exit_0():
    """The usage-error handling leaves --help and --version alone: exit 0, their text on stdout, no stderr."""
    from ampt_cli import __version__

    res = runner.invoke(app, ["track", "--help"])
    assert res.exit_code == 0 and res.stderr == ""
    assert "Usage: ampt track [OPTIONS]" in res.stdout
    for needle in ("--config", "--tau", "--x0", "--out", "--json", "--method", "log"):
        assert needle in res.stdout, needle
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stderr == ""
    assert res.stdout.strip() == f"ampt {__version__}"


@pytest.mark.parametrize("value", ["inf", "-inf", "nan", "-1"])
def test_track_refuses_a_non_finite_or_negative_tau(tmp_path, value):
    r = runner.invoke(app, ["track", LOG, "-c", CONFIG, f"--tau={value}", "--out", str(tmp_path / "o")])
    _one_line(r, "--tau", "finite percentage >= 0")
    assert not (tmp_path / "o" / "summary.json").exists()


def test_compare_refuses_an_infinite_tau():
    _one_line(runner.invoke(app, ["compare", LOG, "-c", CONFIG, "--tau", "inf"]), "--tau", "finite")


def test_sweep_refuses_an_infinite_tau(tmp_path):
    _one_line(runner.invoke(app, ["sweep", LOG, "-c", CONFIG, "--tau", "1,inf", "-o", str(tmp_path)]), "--tau")


@pytest.mark.parametrize("args, needle", [(["--range", "0,inf"], "--range"), (["--tolerance", "inf"], "--tolerance")])
def test_calibrate_refuses_infinite_bounds(args, needle):
    _one_line(runner.invoke(app, ["calibrate", LOG, "-c", CONFIG, *args]), needle)


def test_track_refuses_an_infinite_initial_box():
    _one_line(runner.invoke(app, ["track", LOG, "-c", CONFIG, "--x0", "0,inf,0,1"]), "--x0", "not finite")
