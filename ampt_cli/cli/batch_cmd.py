"""``ampt batch DIR --expect FILE``: track a folder of recordings and check each against its expectation."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table
from rich.text import Text

from ampt_cli.cli.options import (
    CONFIG_OPTION, JSON_OPTION, SET_OPTION, TAU_OPTION, V0_OPTION, VAR_OPTION, X0_OPTION, run_cli, tracking_overrides,
)
from ampt_cli.cli.sweep_cmd import STYLES
from ampt_cli.errors import InputError

__all__ = ["register"]

EXIT_MISMATCH = 1
_STATUS = {"pass": ("PASS", "green"), "fail": ("FAIL", "bold red"), "error": ("ERROR", "bold red")}


def _mode(m) -> str:
    return {1: "+1", -1: "-1"}.get(m, "-")


def _table(data: dict) -> Table:
    t = Table(title=f"{data['folder']} against {data['expect']}", title_justify="left")
    for name, justify in (("recording", "left"), ("ετ %", "right"), ("verdict", "left"), ("final", "center"),
                          ("expected", "left"), ("status", "left"), ("detail", "left")):
        t.add_column(name, justify=justify, overflow="fold")
    for c in data["cases"]:
        sym, style = STYLES.get(c["verdict"] or "error", ("?", ""))
        tau = "-" if c["tau_percent"] is None else f"{c['tau_percent']:g}"
        status = Text(*_STATUS[c["status"]])
        detail = c["message"] if c["status"] != "pass" or c["error"] else ""
        t.add_row(c["path"], tau, Text(f"{sym} {c['verdict']}", style), _mode(c["final_mode"]),
                  c["expected"] or "-", status, detail)
    return t


def stdout_console() -> Console:
    """The console of the table: a terminal's width, else wide enough for full names (a CI log, a file).

    Rich would fold the names into 80 columns on a pipe; a log is read by
    searching it, so a name must stay whole on one line.
    """
    out = Console()
    return out if out.is_terminal else Console(width=1000)


def batch(
    folder: Path = typer.Argument(..., metavar="DIR", help="Folder of recordings (searched recursively)."),
    config: Path = CONFIG_OPTION,
    expect: Path = typer.Option(..., "--expect", "-e", help="Expectation file (TOML, \\[\\[expect]] rules; see docs/sweep.md)."),
    junit: Optional[Path] = typer.Option(None, "--junit", metavar="FILE", help="Also write a JUnit XML report there."),
    workers: Optional[int] = typer.Option(None, "--workers", "-j", help="Local processes (default: all cores)."),
    tau: Optional[float] = TAU_OPTION,
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    set_: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """Track every recording under DIR and compare each outcome with its expectation.

    Recordings are the .csv, .parquet and .mat files (truth files, *.toml
    overlays, index.csv / manifest.csv and *.ampt report folders are left
    out); the first \\[\\[expect]] rule whose glob matches a file is its
    expectation.  Exit status 0 when every recording matches, 1 when one
    differs or cannot be read (the others still run), 2 for a bad input.
    """
    from ampt_cli.sweep.batch import run_batch

    if workers is not None and workers < 1:
        raise InputError(f"--workers: {workers} is not a number of processes >= 1")
    console = Console(stderr=True)
    with Progress(TextColumn("[bold]batch[/]"), BarColumn(), MofNCompleteColumn(), TextColumn("runs"),
                  TimeRemainingColumn(), console=console, transient=True,
                  disable=as_json or not console.is_terminal) as bar:
        task = bar.add_task("batch", total=None)
        result = run_batch(
            folder, config, expect, workers=workers, overrides=tracking_overrides(set_, var, x0=x0, v0=v0, tau=tau), junit=junit,
            on_start=lambda n: bar.update(task, total=n, completed=0),
            on_progress=lambda done: bar.update(task, completed=done),
        )
    data = result.to_dict()
    if as_json:
        typer.echo(json.dumps(data, indent=2, ensure_ascii=False, default=str))
    else:
        out = stdout_console()
        out.print(_table(data))
        counts = ", ".join(f"{n} {s}" for s, n in sorted(data["counts"].items()))
        out.print(f"{len(data['cases'])} recording(s) in {data['seconds']:.1f} s: {counts}"
                  + (f"; wrote {data['files']['junit']}" if "junit" in data["files"] else ""), highlight=False)
    if not result.passed:
        raise typer.Exit(EXIT_MISMATCH)


def register(app: typer.Typer) -> None:
    """Add the ``batch`` verb to the root app."""
    app.command("batch")(run_cli(batch))
