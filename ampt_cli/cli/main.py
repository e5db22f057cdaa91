"""The typer application object, global options and error handling."""

from __future__ import annotations

import typer

from ampt_cli import __version__
from ampt_cli.cli.options import STATE

__all__ = ["app"]

app = typer.Typer(
    name="ampt",
    help="Certify the pose and assembly mode of a parallel robot from its encoder and torque logs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"ampt {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Show the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="Show the full traceback of an error instead of one line."),
) -> None:
    """Certify the pose and assembly mode of a parallel robot from its logs."""
    STATE.debug = debug
    # Overflow to inf and NaN (empty) are expected values of the interval
    # core, not events worth a warning on the user's terminal.
    import numpy as np

    np.seterr(all="ignore")
