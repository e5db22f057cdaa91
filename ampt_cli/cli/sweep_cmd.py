"""``ampt sweep LOGS... --tau 1,2,5``: every (recording, ετ) pair, as the paper's Table III."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn, TimeRemainingColumn
from rich.table import Table
from rich.text import Text

from ampt_cli.cli.options import (
    CONFIG_OPTION, DPI_OPTION, JSON_OPTION, PLOT_FORMAT_OPTION, SET_OPTION, V0_OPTION, VAR_OPTION, X0_OPTION, run_cli,
    tracking_overrides,
)
from ampt_cli.errors import InputError

__all__ = ["register", "grid_tables", "STYLES"]

STYLES = {"success": ("✓", "green"), "diverged": ("×", "yellow"), "empty": ("∅", "dim"), "error": ("!", "bold red")}
_PAPER = "1,2,5,10,15,20,25,30"


class RunsPerSecond(ProgressColumn):
    """Runs per second, from rich's speed estimate."""

    def render(self, task) -> Text:
        return Text("-- runs/s" if not task.speed else f"{task.speed:.2f} runs/s")


def grid_tables(data: dict) -> list[Table]:
    """One rich table per block of ``SweepResult.to_dict()['grid']``."""
    tables = []
    for block in data["grid"]:
        t = Table(title=block["title"], title_justify="left")
        t.add_column("α (deg)", justify="right", no_wrap=True)
        t.add_column("recording", no_wrap=True)
        for tau in data["taus"]:
            t.add_column(f"{tau:g}", justify="center", no_wrap=True, min_width=len(f"{tau:g}"))
        for row in block["rows"]:
            alpha = "-" if row["alpha_deg"] is None else f"{row['alpha_deg']:g}"
            cells = [Text(*STYLES[v]) if v in STYLES else Text("·", "dim") for v in row["verdicts"]]
            t.add_row(alpha, row["name"], *cells)
        tables.append(t)
    return tables


def _footer(data: dict) -> str:
    counts = ", ".join(f"{n} {STYLES.get(v, ('?',))[0]} {v}" for v, n in sorted(data["counts"].items()))
    rate = data["runs_per_second"]
    where = data["scheduler"] or f"{data['workers']} worker(s)"
    return (
        f"columns: ετ in % of {data.get('effort_max', 'τmax').replace('τmax', 'tau_max')}; ✓ success, × diverged, ∅ empty, ! unreadable\n"
        f"{data['tracked']} run(s) tracked in {data['seconds']:.1f} s"
        + (f" ({rate:.2f} runs/s, {where}, chunks of {data['chunk_size']})" if rate else "")
        + (f", {data['resumed']} resumed" if data["resumed"] else "")
        + f": {counts or 'nothing to run'}\n"
        + "wrote " + ", ".join(data["files"].values())
    )


def sweep(
    logs: list[Path] = typer.Argument(..., metavar="LOGS...", help="Recordings (CSV, Parquet, MAT) or folders of them."),
    config: Path = CONFIG_OPTION,
    tau: str = typer.Option(_PAPER, "--tau", metavar="P,P,...", help="ετ levels in % of tau_max (the paper's by default)."),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder: results.parquet/.csv, heatmap.png (or .pdf, .svg), parts/."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", help="Local processes (default: all cores)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS", help="Send the chunks to this Dask scheduler instead (needs ampt\\[dask])."),
    resume: bool = typer.Option(False, "--resume", help="Skip the runs already saved in --out (after an interruption)."),
    chunk: Optional[int] = typer.Option(None, "--chunk", help="Runs per batch (default: eight chunks per worker, at most 64)."),
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    set_: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
    as_json: bool = JSON_OPTION,
    dpi: int = DPI_OPTION,
    plot_format: str = PLOT_FORMAT_OPTION,
) -> None:
    """Track every (recording, ετ) pair and show the grid of verdicts ✓ × ∅.

    Rows are grouped by the \\[meta] alpha_deg / v_sing of each log's overlay
    (one block per v_sing, rows α, columns ετ); logs without them come last,
    by name.  Runs are tracked in batches spread over --workers processes;
    Ctrl-C keeps the finished chunks (exit 130) and --resume continues.
    Exit status 0, or 2 with one line on stderr for a bad input or a
    recording that could not be read (the others are still tracked).
    """
    from ampt_cli.sweep import run_sweep

    if workers is not None and workers < 1:
        raise InputError(f"--workers: {workers} is not a number of processes >= 1")
    from ampt_cli.cli.options import warn_tau

    for level in tau.split(","):  # the levels themselves are parsed (and refused) by run_sweep
        try:
            warn_tau(float(level))
        except ValueError:
            pass
    if chunk is not None and chunk < 1:
        raise InputError(f"--chunk: {chunk} is not a number of runs >= 1")
    console = Console(stderr=True)
    with Progress(
        TextColumn("[bold]sweep[/]"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs"),
        RunsPerSecond(),
        TimeRemainingColumn(),
        console=console,
        transient=True,
        disable=as_json or not console.is_terminal,
    ) as bar:
        task = bar.add_task("sweep", total=None)
        result = run_sweep(
            logs,
            config,
            tau,
            out,
            workers=workers,
            scheduler=scheduler,
            resume=resume,
            chunk=chunk,
            overrides=tracking_overrides(set_, var, x0=x0, v0=v0),
            on_start=lambda todo, done: bar.update(task, total=todo, completed=0),
            on_progress=lambda done: bar.update(task, completed=done),
            plot_dpi=dpi,
            plot_format=plot_format,
        )
    data = result.to_dict()
    if as_json:
        typer.echo(json.dumps(data, indent=2, ensure_ascii=False, default=str))
    else:
        stdout = Console()
        for t in grid_tables(data):
            stdout.print(t)
        stdout.print(_footer(data), highlight=False)
    errors = data["errors"]
    if errors:
        more = f" (and {len(errors) - 1} more, see {data['files']['csv']})" if len(errors) > 1 else ""
        raise InputError(f"{len(errors)} recording(s) could not be tracked: {errors[0]['error']}{more}")


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` verb to the root app."""
    app.command("sweep")(run_cli(sweep))
