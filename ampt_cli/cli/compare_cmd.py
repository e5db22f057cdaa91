"""``ampt compare LOG``: the paper's tracker next to vmax, amax and point Newton."""

from __future__ import annotations

import json
from contextlib import nullcontext
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from ampt_cli.cli.options import (
    CONFIG_OPTION, DPI_OPTION, JSON_OPTION, PLOT_FORMAT_OPTION, SET_OPTION, TAU_OPTION, V0_OPTION, VAR_OPTION,
    X0_OPTION, run_cli, tracking_overrides,
)

__all__ = ["register", "compare_table", "print_newton_summary"]

_VERDICTS = {
    "success": ("✓ success", "green"),
    "diverged": ("× diverged", "yellow"),
    "empty": ("∅ empty", "dim"),
    "no certificate": ("— no certificate", "magenta"),
}


def _mode(m: int) -> str:
    return {1: "+1", -1: "-1"}.get(int(m), "none")


def _step(step, time) -> str:
    return "never" if step is None else f"{step} ({time:.3f} s)"


def compare_table(data: dict) -> Table:
    """The rich table of ``CompareResult.to_dict()``."""
    truth = data["truth"]
    where = (
        "no truth file"
        if truth is None
        else f"truth: start {_mode(truth['start_mode'])}, final {_mode(truth['final_mode'])}, "
        f"{truth['mode_changes']} mode change(s)"
    )
    b = data["bounds"]
    t = Table(
        title=f"{Path(data['log']).name} ({where}); vmax {b['vmax']:g} m/s, amax {b['amax']:g} m/s², "
        f"ετ {data['tau_percent']:g} %",
        title_justify="left",
    )
    for col, just in (
        ("method", "left"), ("verdict", "left"), ("final mode", "center"), ("right?", "center"),
        ("mode changes", "right"), ("lost truth at", "right"), ("gave up at", "right"), ("largest box", "right"),
    ):
        t.add_column(col, justify=just, no_wrap=True)
    for m in data["methods"]:
        verdict = Text(*_VERDICTS.get(m["verdict"], (m["verdict"], "")))
        right = {None: Text("—", "dim"), True: Text("yes", "green"), False: Text("WRONG", "bold red")}[m["mode_right"]]
        if truth is None or truth["samples"] is None:  # no per-sample truth: not judged
            lost = "—"
        else:
            lost = _step(m["lost_step"], m["lost_time"] or 0.0)
        gave = "—" if m["gave_up_step"] is None else f"{m['gave_up_step']}" + (" (end)" if m["reached_end"] else "")
        width = "—" if m["max_pose_width"] is None else f"{m['max_pose_width'] * 1000:.1f} mm"
        t.add_row(m["method"], verdict, _mode(m["final_mode"]), right, str(len(m["mode_changes"])), lost, gave, width)
    return t


def print_newton_summary(s: dict, files: dict) -> None:
    """``ampt track --method newton``: what the point tracker claims (nothing certified)."""
    t = Table(title=f"{s['name']}: — no certificate (newton)", show_header=False)
    t.add_row("reason", s["reason"])
    t.add_row("start mode (sign det A)", _mode(s["start_mode"]))
    t.add_row("final mode (sign det A)", _mode(s["final_mode"]))
    changes = ", ".join(f"{c['from']:+d}->{c['to']:+d} at {c['time']:.3f} s" for c in s["mode_changes"]) or "none"
    t.add_row("mode changes", changes)
    t.add_row("samples", f"{s['steps']} ({s['not_converged']} without convergence)")
    for w in s["warnings"]:
        t.add_row("warning", w)
    if files:
        t.add_row("files", ", ".join(files.values()))
    Console().print(t)


_LOG_HELP = "Recording: CSV, Parquet or MAT; a <log>.truth.json / .truth.parquet beside it is used."
_VMAX_HELP = "Velocity bound of the vmax tracker (default: baselines.vmax of the config, 1.5)."
_AMAX_HELP = "Acceleration bound of the amax tracker (default: baselines.amax of the config, 60)."
_OUT_HELP = "Folder of the --plot figure (default: <log>.ampt/ next to the log)."
_PLOT_HELP = "Write compare.png (or .pdf, .svg: --plot-format): the four pose tracks over the workspace with the Type 2 locus."


def compare(
    log: Path = typer.Argument(..., metavar="LOG", help=_LOG_HELP),
    config: Path = CONFIG_OPTION,
    vmax: Optional[str] = typer.Option(None, "--vmax", metavar="M/S", help=_VMAX_HELP),
    amax: Optional[str] = typer.Option(None, "--amax", metavar="M/S2", help=_AMAX_HELP),
    tau: Optional[float] = TAU_OPTION,
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    out: Optional[Path] = typer.Option(None, "--out", help=_OUT_HELP),
    plot: bool = typer.Option(False, "--plot", help=_PLOT_HELP),
    dpi: int = DPI_OPTION,
    plot_format: str = PLOT_FORMAT_OPTION,
    json_out: bool = JSON_OPTION,
    set_: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
) -> None:
    """Run dynamics (the paper), vmax, amax and point Newton on LOG side by side (exit 0 once compared)."""
    from ampt_cli.compare import compare_log
    tau_percent = tau
    plot_path = None
    if plot:
        from ampt_cli.report.plots import check_figure_options

        check_figure_options(dpi, plot_format)
        plot_path = (out if out is not None else log.with_name(log.name + ".ampt")) / f"compare.{plot_format}"
    err = Console(stderr=True)
    busy = err.status(f"comparing the methods on {log.name}") if err.is_terminal and not json_out else nullcontext()
    with busy:
        result = compare_log(
            log, config, vmax=vmax, amax=amax, tau_percent=tau_percent, overrides=tracking_overrides(set_, var, x0=x0, v0=v0),
            plot_path=plot_path, plot_dpi=dpi,
        )
    data = result.to_dict()
    if json_out:
        typer.echo(json.dumps(data, indent=2))
        return
    con = Console()
    if not con.is_terminal:  # a file or a pipe: rich would squeeze the table into 80 columns
        con = Console(width=160)
    con.print(compare_table(data))
    if result.files:
        typer.echo("wrote " + ", ".join(result.files.values()))


def register(app: typer.Typer) -> None:
    app.command("compare")(run_cli(compare))
