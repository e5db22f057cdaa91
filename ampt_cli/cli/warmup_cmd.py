"""``ampt warmup``: compile the robots' kernels ahead of time (once per machine, ampt and numba version)."""

from __future__ import annotations

from typing import Optional

import typer

from ampt_cli.cli.options import run_cli
from ampt_cli.errors import InputError

__all__ = ["register"]


def warmup(
    robot: Optional[str] = typer.Option(None, "--robot", help="The robot whose kernels to compile: fivebar, 3rpr or "
                                        "an installed plugin's kind (default: the robot of configs/dextar.toml, the five-bar)."),
    all_: bool = typer.Option(False, "--all", help="Every robot's kernels."),
    parallel: bool = typer.Option(False, "--parallel", help="Also the batch kernels of ampt sweep / batch / calibrate."),
) -> None:
    """Compile the robots' kernels now, so that the first ampt track does not wait (a new machine, ampt or numba)."""
    from ampt_cli.cli.jit_notice import CompileNotice
    from ampt_cli.robots.registry import kinds as registered
    from ampt_cli.tracker.warmup import warm_robots

    if robot is not None and all_:
        raise InputError("--robot and --all: give one of them")
    known = registered()  # the built-in robots and the installed plugins (robots/registry.py)
    if robot is not None and robot not in known:
        raise InputError(f"--robot: {robot!r} is not a robot (expected one of: {', '.join(known)})")
    kinds = known if all_ else (robot or "fivebar",)
    for load in warm_robots(kinds, parallel=parallel, notice=CompileNotice()):
        how = "compiled" if load.compiled else "already cached, loaded"
        typer.echo(f"{load.robot}: {how} in {load.seconds:.1f} s ({load.where})")


def register(app: typer.Typer) -> None:
    app.command("warmup")(run_cli(warmup))
