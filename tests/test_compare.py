"""``ampt compare`` and its library twin ``compare.compare_logs`` / ``compare_log``.

- on the shipped sample logs (with truth beside them) the certified methods
  (dynamics, vmax, amax) never claim a wrong final mode and never lose the
  true pose at a sample;
- what newton claims on the bounce and crossing recordings is recorded
  (``record_property`` and a JSON artifact), not asserted;
- the CLI: ``--json`` equals ``to_dict()``, the table, ``--plot``, help, and
  one stderr line with exit 2 for every bad input; ``track --method``.
"""

from __future__ import annotations

import json
import shutil
from decimal import Decimal
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ampt_cli import compare as compare_mod
from ampt_cli.cli import app
from ampt_cli.compare import LOST_DISTANCE, compare_log, compare_logs, load_truth
from ampt_cli.config import load_config
from ampt_cli.errors import InputError

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "dextar.toml"
SAMPLES = ROOT / "sample_logs"
LOGS = sorted(p for p in SAMPLES.glob("*.csv") if p.name != "manifest.csv")
CERTIFIED = ("dynamics", "vmax", "amax")

runner = CliRunner()


@pytest.fixture(scope="module")
def results():
    """Every method on every sample log (the interval methods batch the logs)."""
    return {Path(r.log).stem: r for r in compare_logs(LOGS, CONFIG)}


# -- the sample logs ---------------------------------------------------------------
@pytest.mark.parametrize("name", [p.stem for p in LOGS])
def test_certified_methods_never_claim_a_wrong_final_mode(results, name):
    r = results[name]
    assert r.truth is not None and r.truth.x is not None, f"{name}: no truth beside the sample log"
    assert [m.method for m in r.methods] == ["dynamics", "vmax", "amax", "newton"]
    for method in CERTIFIED:
        m = r.method(method)
        assert m.mode_right is not False, f"{name}: {method} certified the wrong final mode"
        if m.verdict == "success":
            assert m.mode_right is True and m.final_mode == r.truth.final_mode
        else:
            assert m.final_mode == 0 and m.gave_up_step == m.stop_step
        assert m.lost_step is None, f"{name}: {method} lost the true pose at step {m.lost_step} ({m.lost_why})"


def test_the_paper_method_certifies_the_perpendicular_crossings(results):
    for name in ("cross_a090_v0779", "crossback_a090_v0779"):
        m = results[name].method("dynamics")
        assert m.verdict == "success" and m.mode_right is True, name


def test_newton_never_stops_and_claims_a_mode(results):
    for name, r in results.items():
        m = r.method("newton")
        assert m.verdict == "no certificate" and m.gave_up_step is None and m.max_pose_width is None
        assert m.final_mode in (1, -1) and m.mode_right is (m.final_mode == r.truth.final_mode)
        assert m.to_dict()["reached_end"] is True


def test_record_what_newton_claims(results, record_property, tmp_path):
    """Not an assertion on the outcome: what the common practice says on the
    recordings where the mode is at stake (bounce, crossings)."""
    claims = {}
    for name, r in results.items():
        if name.startswith(("bounce", "cross")):
            m = r.method("newton")
            claims[name] = {
                "truth_final_mode": r.truth.final_mode,
                "truth_mode_changes": r.truth.mode_changes,
                "final_mode": m.final_mode,
                "mode_right": m.mode_right,
                "claimed_mode_changes": len(m.mode_changes),
                "lost_step": m.lost_step,
                "lost_why": m.lost_why,
            }
            record_property(f"newton_{name}", json.dumps(claims[name]))
    artifact = tmp_path / "newton_claims.json"
    artifact.write_text(json.dumps(claims, indent=2))
    print(f"\nnewton claims ({artifact}):\n{json.dumps(claims, indent=2)}")
    assert set(claims) >= {"bounce_a075_v0580", "cross_a090_v0779"}


def test_newton_lost_rule_is_distance_or_mode(results):
    m = results["cross_a090_v0779"].method("newton")
    assert m.lost_step is not None
    row = next(r for r in m.rows if r["step"] == m.lost_step)
    assert "wrong mode" in m.lost_why or "mm from the true pose" in m.lost_why
    assert LOST_DISTANCE == 1e-3 and row["time"] == m.lost_time


def test_to_dict_is_strict_json(results):
    for r in results.values():
        text = json.dumps(r.to_dict(), allow_nan=False)
        assert json.loads(text)["truth"]["final_mode"] == r.truth.final_mode


def test_without_truth_nothing_is_judged(tmp_path):
    for ext in (".csv", ".toml"):
        shutil.copy(SAMPLES / f"inside_v0779{ext}", tmp_path / f"inside{ext}")
    r = compare_log(tmp_path / "inside.csv", CONFIG, methods=("vmax", "newton"))
    assert r.truth is None and r.to_dict()["truth"] is None
    assert all(m.mode_right is None and m.lost_step is None for m in r.methods)


def test_a_json_truth_judges_the_mode_only(tmp_path, monkeypatch):
    for ext in (".csv", ".toml", ".truth.json"):
        shutil.copy(SAMPLES / f"inside_v0779{ext}", tmp_path / f"inside{ext}")
    r = compare_log(tmp_path / "inside.csv", CONFIG, methods=("newton",))
    m = r.method("newton")
    assert r.truth.x is None and m.mode_right is True and m.lost_step is None
    monkeypatch.setattr(compare_mod, "compare_log", lambda *a, **k: r)
    res = runner.invoke(app, ["compare", str(tmp_path / "inside.csv")])
    row = next(line for line in res.stdout.splitlines() if line.startswith("│ newton "))
    assert "yes" in row and "never" not in row  # the lost column is not judged


def test_a_bad_truth_file_is_one_line(tmp_path):
    (tmp_path / "run.truth.json").write_text('{"start_mode": 1}')
    with pytest.raises(InputError) as err:
        load_truth(tmp_path / "run.csv")
    assert str(err.value).startswith(f"{tmp_path / 'run.truth.json'}: not a truth file with start_mode and final_mode")


def test_baselines_config_section():
    cfg = load_config(CONFIG, overrides={"baselines": {"vmax": Decimal("1.0")}})
    assert cfg.baselines.vmax[0] <= 1.0 <= cfg.baselines.vmax[1] and cfg.baselines.amax == (60.0, 60.0)
    doc = (ROOT / "docs" / "configuration.md").read_text(encoding="utf-8")
    assert "[baselines]" in doc and "`vmax`" in doc and "`amax`" in doc


# -- the CLI ---------------------------------------------------------------------------
def test_cli_json_equals_to_dict(results, monkeypatch):
    r = results["bounce_a075_v0580"]
    monkeypatch.setattr(compare_mod, "compare_log", lambda *a, **k: r)
    res = runner.invoke(app, ["compare", str(SAMPLES / "bounce_a075_v0580.csv"), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout) == json.loads(json.dumps(r.to_dict()))


@pytest.mark.slow  # every method with figures (docs/testing.md)
def test_cli_real_run_with_plot(results, tmp_path):
    log = SAMPLES / "inside_v0779.csv"
    res = runner.invoke(app, ["compare", str(log), "--config", str(CONFIG), "--json", "--plot", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout)
    # the batched fixture and this single run agree up to rounding (batch composition
    # changes the last bits of some interval results)
    ref = results["inside_v0779"].to_dict()
    pick = ("method", "verdict", "final_mode", "mode_right", "mode_changes", "stop_step", "lost_step")
    assert [[m[k] for k in pick] for m in data["methods"]] == [[m[k] for k in pick] for m in ref["methods"]]
    for m, n in zip(data["methods"], ref["methods"]):
        assert (m["max_pose_width"] is None) == (n["max_pose_width"] is None)
        if m["max_pose_width"] is not None:
            assert m["max_pose_width"] == pytest.approx(n["max_pose_width"], rel=1e-6)
    png = Path(data["files"]["plot"])
    assert png == tmp_path / "compare.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_table(results, monkeypatch):
    monkeypatch.setattr(compare_mod, "compare_log", lambda *a, **k: results["cross_a090_v0779"])
    res = runner.invoke(app, ["compare", str(SAMPLES / "cross_a090_v0779.csv")])
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert "truth: start +1, final -1, 1 mode change(s)" in res.stdout
    for method in ("dynamics", "vmax", "amax", "newton"):
        assert any(line.startswith(f"│ {method} ") for line in lines), method
    assert "✓ success" in res.stdout and "no certificate" in res.stdout


def test_help():
    for verb, option in (("compare", "--vmax"), ("compare", "--plot"), ("track", "--method")):
        res = runner.invoke(app, [verb, "--help"])
        assert res.exit_code == 0 and option in res.stdout, (verb, option)
    assert "compare" in runner.invoke(app, ["--help"]).stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["--vmax", "abc"], "error: --vmax: 'abc' is not a number (expected a bound > 0 m/s)"),
        (["--vmax", "0"], "error: --vmax: '0' is not a bound > 0 m/s"),
        (["--amax", "-3"], "error: --amax: '-3' is not a bound > 0 m/s^2"),
        (["--tau", "x"], "error: ampt compare: Invalid value for '--tau': Input should be a valid number, unable to "
                         "parse string as a number (see ampt compare --help)"),  # the shared --tau (cli/options.py)
        (["--set", "baselines.vmx=1"], "error: command line: baselines.vmx: unknown key (expected one of: vmax, amax)"),
        (["--set", "baselines.amax=0"], "error: command line: baselines.amax: 0 is not positive (expected an acceleration > 0 m/s^2)"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, message):
    res = runner.invoke(app, ["compare", str(SAMPLES / "inside_v0779.csv"), *args])
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.splitlines() == [message]


def test_missing_log_is_one_line(tmp_path):
    for verb in (["compare"], ["track"], ["track", "--method", "newton"]):
        res = runner.invoke(app, [*verb, str(tmp_path / "nope.csv")])
        assert res.exit_code == 2
        assert res.stderr.splitlines() == [f"error: {tmp_path / 'nope.csv'}: no such recording file"]


def test_track_unknown_method_is_one_line():
    res = runner.invoke(app, ["track", str(SAMPLES / "inside_v0779.csv"), "--method", "kalman"])
    assert res.exit_code == 2
    assert res.stderr.splitlines() == [
        "error: --method: 'kalman' is not a method (expected one of: dynamics, vmax, amax, newton)"
    ]


def test_track_method_newton_and_vmax(tmp_path):
    log = SAMPLES / "inside_v0779.csv"
    res = runner.invoke(app, ["track", str(log), "--method", "newton", "--out", str(tmp_path / "n"), "--json"])
    assert res.exit_code == 3, res.output  # nothing certified
    s = json.loads(res.stdout)
    assert s["verdict"] == "no certificate" and s["method"] == "newton" and s["final_mode"] == 1
    assert json.loads((tmp_path / "n" / "summary.json").read_text())["verdict"] == "no certificate"
    assert (tmp_path / "n" / "steps.parquet").exists()
    res = runner.invoke(
        app, ["track", str(log), "--method", "vmax", "--out", str(tmp_path / "v"), "--set", "baselines.vmax=1.0"]
    )
    assert res.exit_code == 0, res.output
    s = json.loads((tmp_path / "v" / "summary.json").read_text())
    assert s["verdict"] == "success" and s["method"] == "vmax" and s["vmax"] == pytest.approx(1.0)
