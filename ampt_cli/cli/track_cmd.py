"""``ampt track LOG``: certify the pose and assembly mode along one recording."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
from rich.text import Text

from ampt_cli.cli.hints import both_modes_remain, next_steps
from ampt_cli.cli.options import (
    CONFIG_OPTION, DPI_OPTION, PLOT_FORMAT_OPTION, SET_OPTION, TAU_OPTION, V0_OPTION, VAR_OPTION, X0_OPTION,
    parse_box, run_cli, tracking_overrides,
)
from ampt_cli.errors import InputError
from ampt_cli.tracker import EXIT_CODES, SYMBOLS

__all__ = ["register", "parse_box"]


def _mode(m: int) -> str:
    return {1: "+1", -1: "-1"}.get(int(m), "undecided")


def track(
    log: Path = typer.Argument(..., metavar="LOG", help="Recording: CSV, Parquet or MAT (v4, v5, v7.3)."),
    config: Path = CONFIG_OPTION,
    out: Optional[Path] = typer.Option(None, "--out", help="Output folder (default: <log>.ampt/ next to the log)."),
    tau: Optional[float] = TAU_OPTION,
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    fmt: str = typer.Option("parquet", "--format", help="Per-step table format: parquet or csv."),
    plot: bool = typer.Option(False, "--plot", help="Also write the figures (boxes, widths, efficiency; orientation beyond x, y)."),
    dpi: int = DPI_OPTION,
    plot_format: str = PLOT_FORMAT_OPTION,
    json_out: bool = typer.Option(False, "--json", help="Print summary.json to stdout instead of the table."),
    set_: Optional[list[str]] = SET_OPTION,
    var: Optional[str] = VAR_OPTION,
    method: str = typer.Option(
        "dynamics",
        "--method",
        help="dynamics (the paper), or a baseline: vmax, amax (bounds: baselines.vmax, baselines.amax "
        "of the config, e.g. --set baselines.vmax=1.0), newton (point Newton, no certificate: exit 3). "
        "See docs/compare.md.",
    ),
) -> None:
    """Track LOG and certify its pose and assembly mode (exit 0 success, 3 diverged, 4 empty)."""
    from ampt_cli.pipeline import track_log

    with_json = json_out
    if fmt not in ("parquet", "csv"):
        raise InputError(f"--format: {fmt!r} is not a table format (expected parquet or csv)")
    out_dir = out if out is not None else log.with_name(log.name + ".ampt")
    console = Console(stderr=True)
    # started at the first step only: a kernel compile before it shows its own spinner (cli/jit_notice.py),
    # and rich runs one live display at a time
    bar = Progress(
        TextColumn("[bold]tracking[/] " + log.name),
        BarColumn(),
        TextColumn("{task.completed}/{task.total} steps"),
        TimeRemainingColumn(),
        console=console,
        transient=True,
        disable=with_json or not console.is_terminal,
    )
    task = None

    def progress(k: int, n: int) -> None:
        nonlocal task
        if task is None:
            bar.start()
            task = bar.add_task("track", total=n)
        bar.update(task, completed=k, total=n)

    from ampt_cli.cli.jit_notice import CompileNotice

    try:
        result = track_log(
            log,
            config,
            method=method,
            tau_percent=tau,
            overrides=tracking_overrides(set_, var, x0=x0, v0=v0),
            out_dir=out_dir,
            fmt=fmt,
            plot=plot,
            dpi=dpi,
            plot_format=plot_format,
            progress=progress,
            on_compile=CompileNotice(),
        )
    finally:
        bar.stop()
    s = result.summary
    if with_json:
        import json

        typer.echo(json.dumps(result.to_dict(), indent=2, default=str))
    elif method == "newton":
        from ampt_cli.cli.compare_cmd import print_newton_summary

        print_newton_summary(s, result.files)
    else:
        _print_summary(s, result.files)
    raise typer.Exit(EXIT_CODES.get(result.verdict, EXIT_CODES["diverged"]))  # newton: nothing certified


def _print_summary(s: dict, files: dict) -> None:
    from rich.table import Table  # not for --json

    out = Console()
    method = f" ({s['method']})" if s.get("method") else ""  # a baseline (ampt_cli/compare.py)
    t = Table(title=f"{s['name']}: {SYMBOLS[s['verdict']]} {s['verdict']}{method}", show_header=False)
    t.add_row("reason", s["reason"] or "-")
    t.add_row("start mode", _mode(s["start_mode"]))
    t.add_row("final mode", _mode(s["final_mode"]))
    changes = ", ".join(f"{c['from']:+d}->{c['to']:+d} at {c['time']:.3f} s" for c in s["mode_changes"]) or "none"
    t.add_row("mode changes", changes)
    t.add_row("undecided steps", str(s["undecided_steps"]))
    both = both_modes_remain(s)
    if both:  # the headline: each mode's box; the hull of both spans the two sides of the locus
        t.add_row("pose box per mode", _branches_line(s))
        t.add_row("hull of both", f"{s['final_pose_width'] * 1000:.2f} mm at the end, largest "
                  f"{s['max_pose_width'] * 1000:.2f} mm (spans the two modes)")
    else:
        t.add_row("largest pose box", f"{s['max_pose_width'] * 1000:.2f} mm (hull of the union)")
        t.add_row("final pose box", f"{s['final_pose_width'] * 1000:.2f} mm (hull of the union)")
    limit = s.get("limit")
    if isinstance(limit, dict) and limit.get("text"):
        t.add_row("limit", Text(str(limit["text"])))
    jt = ", ".join(f"{p:.1f}" for p in s["joint_accel_torque_percent"])
    if "eps_tau_N" in s:  # prismatic actuators
        t.add_row("force bound", f"{s['tau_percent']:g} % of f_max (+ {jt} % from m_a·εq̈, joint-acceleration error)")
    else:
        t.add_row("torque bound", f"{s['tau_percent']:g} % of tau_max (+ {jt} % from ZZ·εq̈, joint-acceleration error)")
    moment = f", moment {s['platform_moment']:g} N·m" if "platform_moment" in s else ""
    t.add_row("platform force", f"{s['platform_force']:g} N{moment}")
    t.add_row("boxes", _boxes_line(s))
    if s.get("refinement"):
        t.add_row("refined", _refined_line(s["refinement"]))
    hint = next_steps(s, s.get("log") or "LOG")
    if hint is not None:
        t.add_row("try next", Text(hint))
    tm = s["timing"]
    ready = (f" (+ {tm['compile_s']:.1f} s compiling the kernels)" if tm.get("compile_s")
             else (f" (+ {tm['load_s']:.2f} s loading the kernels)" if tm.get("load_s") else ""))
    t.add_row("steps", f"{tm['steps']} in {tm['seconds']:.2f} s{ready}")
    for w in s["warnings"]:
        t.add_row("warning", Text(w))
    t.add_row("config", s["config"])  # which file: --config, ./configs/dextar.toml or the shipped copy
    t.add_row("files", ", ".join(files.values()))
    out.print(t)


def _branches_line(s: dict) -> str:
    """Each mode's boxes and width: ``+1: 2.73 mm (1 box), -1: 2.53 mm (1 box), undecided: ...``."""
    parts = []
    for b in s.get("branches", []):
        n = b["boxes"]
        parts.append(f"{_mode(b['mode'])}: {b['pose_width'] * 1000:.2f} mm ({n} box{'es' if n != 1 else ''})")
    return ", ".join(parts)


def _boxes_line(s: dict) -> str:
    """Size of the union and what was refuted, by cause."""
    by_cause: dict[str, int] = {}
    for r in s.get("refutations", []):
        by_cause[r["cause"]] = by_cause.get(r["cause"], 0) + r["boxes"]
    refuted = ", ".join(f"{n} by {c}" for c, n in sorted(by_cause.items())) or "none"
    return f"at most {s.get('boxes_max', 1)} at once; refuted: {refuted}"


def _refined_line(r: dict) -> str:
    """Which refinement pass decided the run (``tracker/refine.py``)."""
    cells = " × ".join(f"{k} {n}" for k, n in r["geometry_branches"].items())
    return (f"pass {r['pass']}: both modes remained with the configured geometry branches; "
            f"decided with {cells} and at most {r['max_boxes']} boxes")


def register(app: typer.Typer) -> None:
    app.command("track")(run_cli(track))
