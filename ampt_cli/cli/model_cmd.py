"""``ampt model``: look inside the robot model (``ampt model accel``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from ampt_cli.cli.options import CONFIG_OPTION, JSON_OPTION, run_cli
from ampt_cli.errors import InputError

__all__ = ["register", "model_app", "parse_pair"]

model_app = typer.Typer(help="Inspect the robot model of a configuration.", no_args_is_help=True)


def parse_pair(text: str, option: str) -> tuple[float, float]:
    """``"X,Y"`` -> ``(X, Y)``; one-line :class:`InputError` otherwise."""
    parts = text.split(",")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"{option}: {text!r} is not two numbers X,Y") from None
    if len(vals) != 2:
        raise InputError(f"{option}: {text!r} has {len(vals)} numbers (expected two: X,Y)")
    return vals  # type: ignore[return-value]


def _fmt(width: float | None, status: str) -> str:
    if status != "bounded" or width is None:
        return status
    return f"{width:.4g}"


def _heading(data: dict) -> str:
    x, y = data["at"]
    vx, vy = data["velocity"]
    return (
        f"[bold]ẍ enclosure widths (m/s²)[/] at ({x:g}, {y:g}) m: pose box {data['pose_width'] * 1000:g} mm wide, "
        f"velocity box {data['vel_width']:g} m/s wide around ({vx:g}, {vy:g}) m/s"
    )


def _table(data: dict) -> Table:
    t = Table()
    t.add_column("model", no_wrap=True)
    t.add_column("x width", justify="right", no_wrap=True)
    t.add_column("y width", justify="right", no_wrap=True)
    for row in data["models"]:
        w = row["width"] or [None, None]
        t.add_row(row["model"], _fmt(w[0], row["status"]), _fmt(w[1], row["status"]))
    return t


def _footer(data: dict) -> str:
    d = data["domains"]
    mode = {1: "+1", -1: "-1"}.get(d["assembly_mode"], "undecided (the box may hold a Type 2 singularity)")
    return (
        f"domains: q ± {d['eps_q']:.3g} rad, q̇ ± {d['eps_qd']:.3g} rad/s, q̈ ± {d['eps_qdd']:.3g} rad/s², "
        f"τ ± {d['eps_tau']:.3g} N·m ({data['tau_percent']:g} % of τmax), platform force {data['platform_force']:g} N\n"
        f"assembly mode over the box: {mode}{'; near a Type 1 singularity' if d['near_type1'] else ''}"
    )


@model_app.command("accel")
@run_cli
def accel(
    at: str = typer.Option(..., "--at", metavar="X,Y", help="Centre of the pose box (m)."),
    pose_width: float = typer.Option(..., "--pose-width", metavar="W", help="Width of the pose box in x and y (m)."),
    vel_width: float = typer.Option(..., "--vel-width", metavar="V", help="Width of the velocity box (m/s)."),
    config: Path = CONFIG_OPTION,
    velocity: str = typer.Option("0,0", "--velocity", metavar="VX,VY", help="Centre of the velocity box (m/s)."),
    tau: Optional[float] = typer.Option(None, "--tau", metavar="P", help="Torque uncertainty in % of tau_max (overrides the config)."),
    as_json: bool = JSON_OPTION,
) -> None:
    """Width of the acceleration enclosure from DDM-acc, DDM-vel, FKM2 and their intersection.

    The joint and torque domains are those a recording would give at the box
    centre (encoder error, eqs. 33-35; IDM torque at zero acceleration ± ετ).
    Near the Type 2 singularity FKM2 alone is unbounded and DDM-vel widens
    much faster than DDM-acc with the box width (Appendix A of the paper).
    """
    from ampt_cli.robots.accel_report import accel_report

    result = accel_report(
        parse_pair(at, "--at"),
        pose_width,
        vel_width,
        config=config,
        velocity=parse_pair(velocity, "--velocity"),
        tau_percent=tau,
    )
    data = result.to_dict()
    if as_json:
        typer.echo(json.dumps(data, indent=2, ensure_ascii=False))
        return
    out = Console()
    out.print(_heading(data))
    out.print(_table(data))
    out.print(_footer(data))


def register(app: typer.Typer) -> None:
    """Add the ``model`` sub-command group to the root app."""
    app.add_typer(model_app, name="model")
