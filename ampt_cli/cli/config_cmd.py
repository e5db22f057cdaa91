"""``ampt config``: inspect configuration files."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from ampt_cli.cli.options import JSON_OPTION, LOG_OVERLAY_OPTION, SET_OPTION, VAR_OPTION, run_cli, with_var
from ampt_cli.config import parse_overrides
from ampt_cli.config.derived import DERIVED_LABELS, ConfigCheck

__all__ = ["register", "config_app"]

config_app = typer.Typer(help="Inspect configuration files.", no_args_is_help=True)


def _fmt(value: object) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, list):
        return ", ".join(_fmt(v) for v in value)
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def _table(check: ConfigCheck) -> Table:
    data = check.to_dict()
    table = Table(title=f"{data['source']} ({data['robot']})", title_justify="left")
    table.add_column("quantity", no_wrap=True)
    table.add_column("value", justify="right", no_wrap=True)
    table.add_column("unit", no_wrap=True)
    table.add_column("meaning")
    for key, value in data["derived"].items():
        shown = f"({_fmt(value)})" if key == "singular_point" and value else _fmt(value)
        table.add_row(key, shown, data["units"][key], data.get("labels", DERIVED_LABELS)[key])
    return table


@config_app.command("check")
@run_cli
def check(
    file: Path = typer.Argument(..., metavar="FILE", help="TOML configuration to validate.", show_default=False),
    log: Optional[Path] = LOG_OVERLAY_OPTION,
    overrides: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
    as_json: bool = JSON_OPTION,
) -> None:
    """Validate a configuration and show the uncertainties it implies.

    With --log, also everything `ampt track LOG` checks before tracking: the
    log's overlay, the recording itself (format, columns, units, sampling) and
    the tracker's inputs.  The robot itself is checked on numbers near the
    start pose: its members' shapes, and its equations against finite
    differences of its loop closure (a plugin's bugs, robots/check.py).  Exit
    status 0 when valid; otherwise one line on stderr and 2.
    """
    from ampt_cli.preflight import check_robot_model, preflight

    checked = preflight(file, log, with_var(parse_overrides(overrides), var))  # what `track` refuses
    points = check_robot_model(checked.config)
    result = ConfigCheck(checked.config)
    if as_json:
        typer.echo(json.dumps({**result.to_dict(), **checked.to_dict()}, indent=2, ensure_ascii=False))
        return
    Console().print(_table(result))
    rec = checked.to_dict()
    if rec:
        gaps = f", {len(rec['gaps'])} gap(s)" if rec["gaps"] else ""
        typer.echo(f"log {rec['log']}: {rec['format']}, {rec['samples']} samples at {rec['period'] * 1000:g} ms{gaps}")
        for w in checked.recording.warnings:
            typer.echo(f"warning: {w}", err=True)
    typer.echo(f"robot {checked.config.robot.kind}: shapes and derivatives agree with its loop closure at {points} "
               "poses near the start box")
    typer.echo("configuration is valid" + (" for this log" if rec else ""))


def register(app: typer.Typer) -> None:
    """Add the ``config`` sub-command group to the root app."""
    app.add_typer(config_app, name="config")
