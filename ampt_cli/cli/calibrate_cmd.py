"""``ampt calibrate LOG``: the ετ range a recording supports (smallest non-empty, success range)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from ampt_cli.cli.model_cmd import parse_pair
from ampt_cli.cli.options import (
    CONFIG_OPTION, JSON_OPTION, SET_OPTION, V0_OPTION, VAR_OPTION, X0_OPTION, run_cli, tracking_overrides,
)
from ampt_cli.cli.sweep_cmd import STYLES
from ampt_cli.sweep.calibrate import DEFAULT_GRID, DEFAULT_RANGE, DEFAULT_TOLERANCE

__all__ = ["register"]


def _verdict(v: str | None) -> Text:
    sym, style = STYLES.get(v or "", ("-", ""))
    return Text(f"{sym} {v}" if v else "-", style)


def _print(data: dict) -> None:
    out = Console()
    t = Table(title=f"{data['log']}: ετ in % of {data.get('effort_max', 'tau_max')}, to ± {data['tolerance']:g}",
              show_header=False,
              title_justify="left")
    m = data["min_not_empty"]
    lo, hi = data["range"]
    if m["tau"] is None:
        t.add_row("not empty from", f"no value up to {hi:g} (empty everywhere: the bounds are too small)")
    elif m["empty_at"] is None and m["tau"] == 0:
        t.add_row("not empty from", "0 (not empty even with no torque uncertainty)")
    elif m["empty_at"] is None:
        t.add_row("not empty from", f"{m['tau']:g} or below (the lowest value scanned is not empty)")
    else:
        t.add_row("not empty from", f"{m['tau']:.4g} (empty at {m['empty_at']:.4g})")
    ranges = data["success_ranges"]
    if not ranges:
        t.add_row("success", f"at no value tracked in [{lo:g}, {hi:g}]")
    for r in ranges:
        below = f"{r['below_verdict']} at {r['below']:.4g}" if r["below"] is not None else "start of the scan"
        above = f"{r['above_verdict']} at {r['above']:.4g}" if r["above"] is not None else "end of the scan"
        t.add_row("success", f"[{r['from']:.4g}, {r['to']:.4g}]  ({below}; {above})")
    if len(ranges) > 1:
        t.add_row("note", "success is not monotone in ετ here: several ranges")
    t.add_row("tracker runs", f"{data['runs']} in {data['rounds']} batch(es), {data['seconds']:.1f} s")
    out.print(t)
    scan = Text()
    for p in data["verdicts"]:
        sym, style = STYLES.get(p["verdict"], ("?", ""))
        scan.append(f"{p['tau_percent']:.4g}", "dim").append(sym + "  ", style)
    out.print(scan)


def calibrate(
    log: Path = typer.Argument(..., metavar="LOG", help="Recording: CSV, Parquet or MAT."),
    config: Path = CONFIG_OPTION,
    tolerance: float = typer.Option(DEFAULT_TOLERANCE, "--tolerance", help="Width of the final brackets, in % of tau_max."),
    range_: str = typer.Option(f"{DEFAULT_RANGE[0]:g},{DEFAULT_RANGE[1]:g}", "--range", metavar="LO,HI", help="ετ range scanned (% of tau_max)."),
    grid: int = typer.Option(DEFAULT_GRID, "--grid", help="Values of the first scan (a finer grid finds narrower verdict islands)."),
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    set_: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """Find the smallest ετ at which LOG is not empty and the ετ range that gives success.

    A coarse scan of --grid values in one batch, then every verdict boundary
    is bisected, several values per round in one batch, until its bracket is
    narrower than --tolerance (success need not be monotone in ετ: every
    boundary found by the scan is refined).  Exit status 0 when some ετ gives
    success, 3 when none does, 4 when every value is empty; 2 for a bad input.
    """
    from ampt_cli.sweep.calibrate import calibrate as run

    lo, hi = parse_pair(range_, "--range")
    console = Console(stderr=True)
    with console.status("calibrating", spinner="dots") as status:
        if as_json or not console.is_terminal:
            status.stop()
        result = run(log, config, tolerance=tolerance, lo=lo, hi=hi, grid=grid, overrides=tracking_overrides(set_, var, x0=x0, v0=v0),
                     on_round=lambda k, n: status.update(f"calibrating: batch {k}, {n} ετ value(s)"))
    data = result.to_dict()
    if as_json:
        typer.echo(json.dumps(data, indent=2, ensure_ascii=False))
    else:
        _print(data)
    if data["success_ranges"]:
        raise typer.Exit(0)
    raise typer.Exit(4 if data["min_not_empty"]["tau"] is None else 3)


def register(app: typer.Typer) -> None:
    """Add the ``calibrate`` verb to the root app."""
    app.command("calibrate")(run_cli(calibrate))
