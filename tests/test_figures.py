"""The figures compared with the paper's Figs. 3-5 and Table III: their structure, not their pixels.

``boxes``: a legend with the modes, the Type 2 locus, the truth, start, end
and the time the final mode became certain; a zoomed inset (the main axes'
child, labelled "zoom") around the crossing, or the widest box without one;
the true path drawn only when ``<log>.truth.parquet`` is beside the log;
limits fitted to the data at equal aspect.  ``widths``: the success and
divergence widths and the mode changes.  The heat-map: rows are recording
names, Table III holds the crossings, the rest in a panel of its own.
``--dpi`` and ``--plot-format`` for track, compare and sweep.  Both robots.
"""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ampt_cli.cli import app
from ampt_cli.config import config_for_log
from ampt_cli.report import read_boxes, read_steps
from ampt_cli.report.plots import WIDTHS_SIZE, read_truth_track, run_figures
from ampt_cli.robots import make_robot
from ampt_cli.sweep.heatmap import heatmap_figure, heatmap_panels
from ampt_cli.sweep.plan import LogEntry, layout
from ampt_cli.robots.base import pose_names

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "sample_logs"
CONFIG = ROOT / "configs" / "dextar.toml"
RPR3_CONFIG = ROOT / "configs" / "3rpr.toml"
runner = CliRunner()


def _copy(dst: Path, src_dir: Path, name: str, truth: bool) -> Path:
    dst.mkdir(parents=True, exist_ok=True)
    for f in src_dir.glob(f"{name}.*"):
        if truth or ".truth" not in f.name:
            shutil.copy(f, dst / f.name)
    return dst / f"{name}.csv"


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def _track(log: Path, out: Path, config: Path, *extra: str) -> dict:
    r = runner.invoke(app, ["track", str(log), "--config", str(config), "--out", str(out), "--plot", *extra])
    assert r.exit_code in (0, 3), r.output
    return json.loads((out / "summary.json").read_text())


def _figures(out: Path, log: Path, config: Path, truth_log: Path | None):
    cfg = config_for_log(config, log, None)
    robot = make_robot(cfg.robot)
    s = json.loads((out / "summary.json").read_text())
    figs = run_figures(read_steps(out / "steps.parquet"), robot, s["name"], read_boxes(out / "union.parquet"),
                       truth=read_truth_track(truth_log, pose_names(robot)),
                       success_width=cfg.tracker.success_width, diverged_width=cfg.tracker.diverged_width, summary=s)
    return figs, s


def _legend_labels(ax) -> list[str]:
    leg = ax.get_legend()
    assert leg is not None, "no legend on the boxes axes"
    return [t.get_text() for t in leg.get_texts()]


def _main_axes(fig):
    (ax,) = [a for a in fig.axes if a.get_label() != "zoom"]
    return ax


def _has_truth(ax) -> bool:
    return any(line.get_gid() == "truth" for line in ax.get_lines())


@pytest.fixture(scope="module")
def crossing(tmp_path_factory):
    """The perpendicular five-bar crossing, tracked once with --plot --dpi 50 (its truth beside it)."""
    tmp = tmp_path_factory.mktemp("crossing")
    log = _copy(tmp / "logs", SAMPLES, "cross_a090_v0779", truth=True)
    out = tmp / "out"
    s = _track(log, out, CONFIG, "--dpi", "50")
    return log, out, s


def test_boxes_has_legend_inset_truth_and_fitted_limits(crossing):
    log, out, s = crossing
    figs, _ = _figures(out, log, CONFIG, log)
    fig = figs["boxes"]
    ax = _main_axes(fig)
    labels = _legend_labels(ax)
    for want in ("mode +1", "mode −1", "undecided", "Type 2 locus", "truth"):
        assert want in labels, labels
    assert any(t.startswith("start") for t in labels) and any(t.startswith("end") for t in labels)
    change = s["mode_changes"][0]
    assert f"mode −1 certain at {change['time']:.3f} s" in labels  # when the final mode became certain
    notes = [c for c in ax.get_children() if getattr(c, "get_gid", lambda: None)() == "certain_note"]
    assert notes and f"{change['time']:.3f} s" in notes[0].get_text()
    # the zoomed inset around the crossing
    (zoom,) = [a for a in ax.child_axes if a.get_label() == "zoom"]
    assert "undecided or changing" in zoom.get_title()
    zx, zy = zoom.get_xlim(), zoom.get_ylim()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 <= zx[0] < zx[1] <= x1 and y0 <= zy[0] < zy[1] <= y1
    assert (zy[1] - zy[0]) < 0.7 * (y1 - y0)  # it zooms
    assert _has_truth(ax) and _has_truth(zoom)
    # limits fitted to the data: the track fills the long side, and the axes box has the limits' aspect
    steps = read_steps(out / "steps.parquet")
    data_h = np.nanmax(steps["y_hi"]) - np.nanmin(steps["y_lo"])
    assert data_h > 0.75 * (y1 - y0)
    fig.canvas.draw()
    pos = ax.get_position()
    w_in, h_in = pos.width * fig.get_figwidth(), pos.height * fig.get_figheight()
    assert h_in / w_in == pytest.approx((y1 - y0) / (x1 - x0), rel=0.03)


def test_truth_drawn_only_when_the_truth_file_is_beside_the_log(crossing, tmp_path):
    log, out, _ = crossing
    bare = _copy(tmp_path / "bare", SAMPLES, "cross_a090_v0779", truth=False)
    assert read_truth_track(bare) is None
    figs, _ = _figures(out, bare, CONFIG, bare)
    ax = _main_axes(figs["boxes"])
    assert not _has_truth(ax) and "truth" not in _legend_labels(ax)
    shutil.copy(SAMPLES / "cross_a090_v0779.truth.parquet", tmp_path / "bare")
    figs, _ = _figures(out, bare, CONFIG, bare)
    assert _has_truth(_main_axes(figs["boxes"]))


def test_widths_draws_success_and_divergence_widths_and_mode_changes(crossing):
    log, out, s = crossing
    figs, _ = _figures(out, log, CONFIG, log)
    a1, a2 = figs["widths"].axes[:2]
    by_gid = {line.get_gid(): line for line in a1.get_lines() if line.get_gid()}
    assert set(by_gid) >= {"success_width", "diverged_width", "mode_change"}
    assert by_gid["success_width"].get_ydata()[0] == pytest.approx(5.0)  # mm: tracker.success_width 0.005 m
    assert by_gid["diverged_width"].get_ydata()[0] == pytest.approx(50.0)
    assert by_gid["mode_change"].get_xdata()[0] == pytest.approx(s["mode_changes"][0]["time"])
    labels = [t.get_text() for t in a1.get_legend().get_texts()]
    assert "success width 5 mm" in labels and "divergence width 50 mm" in labels
    assert any(line.get_gid() == "mode_change" for line in a2.get_lines())


def test_dpi_sets_the_png_size(crossing):
    _, out, _ = crossing
    assert _png_size(out / "widths.png") == (int(WIDTHS_SIZE[0] * 50), int(WIDTHS_SIZE[1] * 50))


def test_no_crossing_zooms_on_the_widest_box_and_mode_certain_from_the_start(tmp_path):
    log = _copy(tmp_path / "logs", SAMPLES, "inside_v0779", truth=True)
    out = tmp_path / "out"
    s = _track(log, out, CONFIG, "--plot-format", "svg")
    assert s["verdict"] == "success" and not s["mode_changes"]
    for name in ("boxes", "widths", "efficiency"):
        assert "<svg" in (out / f"{name}.svg").read_text(encoding="utf-8")[:2000]
        assert not (out / f"{name}.png").exists()
    figs, _ = _figures(out, log, CONFIG, log)
    ax = _main_axes(figs["boxes"])
    (zoom,) = ax.child_axes
    assert zoom.get_title().startswith("zoom: the widest box")
    notes = [c for c in ax.get_children() if getattr(c, "get_gid", lambda: None)() == "certain_note"]
    assert notes and "from the start" in notes[0].get_text()
    assert not [line for line in figs["widths"].axes[0].get_lines() if line.get_gid() == "mode_change"]


@pytest.mark.slow  # a 3-RPR track with figures (docs/testing.md)
def test_3rpr_figures_use_its_pose_names_units_and_truth(tmp_path):
    log = _copy(tmp_path / "logs", SAMPLES / "3rpr", "cross_a090_v0300", truth=True)
    out = tmp_path / "out"
    s = _track(log, out, RPR3_CONFIG, "--plot-format", "pdf")
    assert (out / "orientation.pdf").read_bytes()[:4] == b"%PDF" and (out / "boxes.pdf").exists()
    figs, _ = _figures(out, log, RPR3_CONFIG, log)
    ax = _main_axes(figs["boxes"])
    assert ax.get_xlabel() == "x (m)" and ax.get_ylabel() == "y (m)"
    labels = _legend_labels(ax)
    assert "truth" in labels and any(t.startswith("Type 2 locus at φ") for t in labels)
    if s["mode_changes"]:
        assert [a for a in ax.child_axes if a.get_label() == "zoom"]
    o = figs["orientation"].axes[0]
    assert o.get_ylabel() == "φ (rad)" and _has_truth(o)


def test_bad_figure_options_are_one_line_errors(tmp_path):
    log = _copy(tmp_path, SAMPLES, "inside_v0779", truth=False)
    r = runner.invoke(app, ["track", str(log), "--config", str(CONFIG), "--plot", "--plot-format", "gif"])
    assert r.exit_code == 2 and "--plot-format: 'gif' is not a figure format" in r.output
    r = runner.invoke(app, ["track", str(log), "--config", str(CONFIG), "--plot", "--dpi", "0"])
    assert r.exit_code == 2 and "--dpi" in r.output


@pytest.mark.slow  # compare with figures in three formats (docs/testing.md)
def test_compare_plot_format_and_truth_over_the_boxes(tmp_path):
    log = _copy(tmp_path / "logs", SAMPLES, "cross_a090_v0779", truth=True)
    r = runner.invoke(app, ["compare", str(log), "--config", str(CONFIG), "--plot", "--plot-format", "pdf",
                            "--out", str(tmp_path / "o"), "--json"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "o" / "compare.pdf").read_bytes()[:4] == b"%PDF"
    from ampt_cli.compare import compare_log
    from ampt_cli.report.compare_plot import tracks_figure

    result = compare_log(log, CONFIG, methods=("dynamics", "newton"))
    robot = make_robot(config_for_log(CONFIG, log, None).robot)
    fig = tracks_figure([(m.method, m.rows, m.certified) for m in result.methods], robot, "t", result.truth)
    for ax in fig.axes:
        truth = [line for line in ax.get_lines() if line.get_gid() == "truth"]
        assert truth and all(truth[0].get_zorder() > c.get_zorder() for c in ax.collections)


# -- the heat-map ------------------------------------------------------------------------------------

def _entries(names: list[str], folder: Path = SAMPLES) -> list[LogEntry]:
    out = []
    for n in names:
        meta = {}
        for line in (folder / f"{n}.toml").read_text().splitlines():
            if line.startswith(("alpha_deg", "v_sing")):
                k, v = line.split("=")
                meta[k.strip()] = float(v)
        out.append(LogEntry(str(folder / f"{n}.csv"), n, meta.get("alpha_deg"), meta.get("v_sing")))
    return out


def test_heatmap_rows_are_names_table3_holds_crossings_the_rest_apart():
    names = ["cross_a090_v0779", "crossback_a090_v0779", "inside_v0779", "cross_a030_v0584", "bounce_a075_v0580"]
    entries = _entries(names) + [LogEntry("elsewhere/run7.csv", "run7")]  # no metadata, no listing
    taus = (1.0, 10.0)
    verdicts = {(e.path, t): "success" for e in entries for t in taus}
    fig = heatmap_figure(layout(entries), taus, verdicts)
    grid = [a for a in fig.axes if a.get_label() == "table3"]
    (outside,) = [a for a in fig.axes if a.get_label() == "outside"]
    rows = lambda ax: [t.get_text() for t in ax.get_yticklabels()]  # noqa: E731
    assert [rows(a) for a in grid] == [["cross_a030_v0584"], ["cross_a090_v0779"]]
    assert [a.get_title(loc="left") for a in grid] == ["Table III: v_sing = 0.584 m/s", "Table III: v_sing = 0.779 m/s"]
    assert rows(outside) == ["bounce_a075_v0580", "crossback_a090_v0779", "inside_v0779", "run7"]
    assert "outside the Table III grid" in outside.get_title(loc="left")


def test_heatmap_writes_v_sing_as_the_listing_does(tmp_path):
    for n in ("a", "b"):
        (tmp_path / f"{n}.csv").write_text("")
    (tmp_path / "manifest.csv").write_text("name,kind,alpha_deg,v_sing\na,crossing,30.0,0.5840\nb,crossing,45,0.5840\n")
    entries = [LogEntry(str(tmp_path / "a.csv"), "a", 30.0, 0.584), LogEntry(str(tmp_path / "b.csv"), "b", 45.0, 0.584)]
    (panel,) = heatmap_panels(layout(entries))
    assert panel.title == "Table III: v_sing = 0.5840 m/s" and panel.notes == ("α 30°", "α 45°")
    unlisted = LogEntry(str(tmp_path / "c.csv"), "c", 30.0, 0.7794213)
    (panel,) = heatmap_panels(layout([unlisted]))
    assert panel.title == "Table III: v_sing = 0.7794213 m/s"  # not rounded to 0.779421


def test_sweep_dpi_and_svg(tmp_path):
    log = _copy(tmp_path / "logs", SAMPLES, "inside_v0779", truth=True)
    out = tmp_path / "sw"
    r = runner.invoke(app, ["sweep", str(log), "--config", str(CONFIG), "--tau", "10", "--out", str(out),
                            "--workers", "1", "--plot-format", "svg", "--json"])
    assert r.exit_code == 0, r.output
    assert "<svg" in (out / "heatmap.svg").read_text(encoding="utf-8")[:2000]
    assert json.loads(r.stdout)["files"]["heatmap"] == str(out / "heatmap.svg")
    r = runner.invoke(app, ["sweep", str(log), "--config", str(CONFIG), "--tau", "10", "--out", str(tmp_path / "p"),
                            "--workers", "1", "--dpi", "40", "--json"])
    assert r.exit_code == 0, r.output
    fig = heatmap_figure(layout(_entries(["inside_v0779"], log.parent)), (10.0,), {})
    w, h = fig.get_size_inches() * 40
    assert _png_size(tmp_path / "p" / "heatmap.png") == (int(round(w)), int(round(h)))
