"""``ampt stream``: track a robot while it runs, from a pipe, a growing log or UDP datagrams."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from ampt_cli.cli.options import CONFIG_OPTION, SET_OPTION, TAU_OPTION, V0_OPTION, X0_OPTION, run_cli, tracking_overrides
from ampt_cli.errors import InputError
from ampt_cli.tracker.verdict import EXIT_CODES

__all__ = ["register"]


def stream(
    config: Path = CONFIG_OPTION,
    overlay: Optional[Path] = typer.Option(None, "--overlay", help="A log's overlay TOML (initial boxes, settings) merged over the config."),
    follow: Optional[Path] = typer.Option(None, "--follow", help="Read a CSV file another program is still writing."),
    udp: Optional[str] = typer.Option(None, "--udp", metavar="HOST:PORT", help="Receive one sample per UDP datagram (layout: the stream section of the config)."),
    idle: Optional[float] = typer.Option(None, "--idle", metavar="SECONDS", help="--follow / --udp: end after this long without data (default: stream.idle)."),
    tau: Optional[float] = TAU_OPTION,
    x0: Optional[str] = X0_OPTION,
    v0: Optional[str] = V0_OPTION,
    out: Optional[Path] = typer.Option(None, "--out", help="Also write steps, union and summary.json there when the stream ends."),
    fmt: str = typer.Option("parquet", "--format", help="Table format of --out: parquet or csv."),
    on_change: Optional[str] = typer.Option(None, "--on-change", metavar="CMD", help="Run CMD (in the background) at every certified mode change; AMPT_MODE holds the new mode."),
    set_: Optional[list[str]] = SET_OPTION,
) -> None:
    """Track samples as they arrive: standard input (CSV, header first), --follow FILE or --udp HOST:PORT.

    Writes one JSON object per tracked step on stdout (JSON Lines), then a last
    one with "final": true and the summary; on a terminal, a live view instead.
    A step is tracked when the sample two after its end arrives.  Exit status
    as track: 0 success, 3 diverged, 4 empty, 2 bad input.
    """
    from ampt_cli.config import load_config
    from ampt_cli.stream.output import JsonLines, LiveView
    from ampt_cli.stream.run import run_stream
    from ampt_cli.stream.sources import follow as follow_source
    from ampt_cli.stream.sources import lines_of, parse_address
    from ampt_cli.stream.sources import udp as udp_source

    if follow is not None and udp is not None:
        raise InputError("--follow and --udp: one input at a time (expected one of them, or standard input)")
    if fmt not in ("parquet", "csv"):
        raise InputError(f"--format: {fmt!r} is not a table format (expected parquet or csv)")
    if idle is not None and not idle > 0:
        raise InputError(f"--idle: {idle} is not a duration > 0 s")
    cfg = load_config(config, overlay, overrides=tracking_overrides(set_, x0=x0, v0=v0))
    err = Console(stderr=True)
    wait = cfg.stream.idle if idle is None else idle
    view = None

    def status(line: str) -> None:  # on a terminal through the live view (printed beside it, it would be erased)
        if view is not None:
            view.note(line)
        else:
            err.print(line, markup=False, highlight=False, soft_wrap=True)
    if udp is not None:
        host, port = parse_address(udp)
        def bound(h, p):
            status(f"listening on udp {h}:{p}")

        items, source, packets = udp_source(host, port, wait, on_bound=bound), f"udp {host}:{port}", True
    elif follow is not None:
        items, source, packets = follow_source(follow, wait), str(follow), False
    else:
        items, source, packets = lines_of(sys.stdin), "<stdin>", False

    def ready() -> None:  # a UDP listener says so once bound (after this)
        if not packets:
            what = f"following {source}" if follow is not None else "reading CSV lines from standard input"
            status(f"ready: {what}")
    live = sys.stdout.isatty()
    jsonl = JsonLines(sys.stdout)

    def report(line: str) -> None:
        if view is not None:
            view.report(line)
        else:
            err.print(f"skipped: {line}", markup=False, highlight=False, soft_wrap=True)

    def emit(obj: dict) -> None:
        if view is not None:
            view.step(obj)
        else:
            jsonl.write(obj)

    from ampt_cli.robots import make_robot
    from ampt_cli.robots.base import pose_names

    args = dict(packets=packets, source=source, tau_percent=tau,
                out_dir=out, fmt=fmt, on_change=on_change, emit=emit, report=report, ready=ready)
    if live:
        view = LiveView(Console(), pose_names(make_robot(cfg.robot)), source)
        with view:
            result = run_stream(cfg, items, **args)
    else:
        result = run_stream(cfg, items, **args)
    final = {"final": True, **result.summary}
    if view is None:
        jsonl.write(final)
    else:
        s = result.summary
        Console().print(f"{s['verdict']}: {s['reason'] or 'certified'} (final mode {s['final_mode']:+d}, "
                        f"{s['steps']} steps)", markup=False)
        from ampt_cli.cli.hints import next_steps

        hint = next_steps(s, str(follow) if follow is not None else "LOG")
        if hint is not None:
            Console().print(f"try next: {hint}", markup=False)
    raise typer.Exit(EXIT_CODES.get(result.verdict, EXIT_CODES["diverged"]))


def register(app: typer.Typer) -> None:
    app.command("stream")(run_cli(stream))
