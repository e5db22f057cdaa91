"""What ``ampt stream`` writes: JSON Lines, a live view on a terminal, and the ``--on-change`` command.

One JSON object per tracked step (:func:`step_object` of the record :func:`step_record` builds) and a last one with
``"final": true`` holding the keys of ``summary.json``.  A mode change is
announced on the step that certifies it (``mode_change``) and, with
``--on-change CMD``, by running ``CMD`` in the background with the new mode in
its environment (``AMPT_MODE``, ``AMPT_PREVIOUS_MODE``, ``AMPT_TIME``,
``AMPT_STEP``): the tracker never waits for it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from typing import IO, Any

__all__ = ["JSON_KEYS", "step_record", "step_object", "JsonLines", "OnChange", "LiveView"]


JSON_KEYS = ("step", "time", "mode", "pose", "velocity", "boxes", "refuted", "latency_ms", "mode_change")
"""The keys of a step's JSON line, in order (``mode_change`` only on the step that certifies a change)."""


def step_record(row: dict, names: tuple[str, ...], latency_ms: float, change: dict | None) -> dict:
    """Give one step's row the keys of its JSON line (in place; returns it): the one record builder.

    ``OnlineTracker.push`` returns these rows and ``ampt stream`` writes their
    :func:`step_object`, so the library and the CLI see the same record:
    the union's hull as ``pose`` / ``velocity`` (lo, hi lists in the pose
    order), ``latency_ms`` and, on the step that certifies a mode change,
    ``mode_change``, besides the columns of the steps table.
    """
    row["pose"] = {"lo": [row[f"{n}_lo"] for n in names], "hi": [row[f"{n}_hi"] for n in names]}
    row["velocity"] = {"lo": [row[f"v{n}_lo"] for n in names], "hi": [row[f"v{n}_hi"] for n in names]}
    row["latency_ms"] = latency_ms
    if change is not None:
        row["mode_change"] = change
    return row


def step_object(row: dict, names: tuple[str, ...] | None = None, latency_ms: float | None = None,
                change: dict | None = None) -> dict[str, Any]:
    """The JSON line of one step: the :data:`JSON_KEYS` of its record (:func:`step_record`)."""
    if "pose" not in row:  # a bare steps-table row
        row = step_record(dict(row), names or (), 0.0 if latency_ms is None else latency_ms, change)
    out = {k: row[k] for k in JSON_KEYS if k in row}
    if latency_ms is not None:
        out["latency_ms"] = latency_ms
    return out


class JsonLines:
    """One JSON object per line, flushed at once (a supervisor reads them as they come)."""

    def __init__(self, stream: IO[str]):
        self.stream = stream

    def write(self, obj: dict) -> None:
        try:
            text = json.dumps(obj, ensure_ascii=False, allow_nan=False, default=_plain)
        except ValueError:  # a NaN or an infinity (a summary with no step): null, as in summary.json
            from ampt_cli.report.atomic import json_clean

            text = json.dumps(json_clean(obj), ensure_ascii=False, allow_nan=False, default=_plain)
        self.stream.write(text + "\n")
        self.stream.flush()


def _plain(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)


class OnChange:
    """Runs a shell command at every certified mode change, in the background."""

    def __init__(self, command: str | None):
        self.command = command
        self.running: list[subprocess.Popen] = []
        self.errors: list[str] = []

    def __call__(self, change: dict, step: int) -> None:
        if not self.command:
            return
        env = dict(os.environ, AMPT_MODE=f"{change['to']:+d}", AMPT_PREVIOUS_MODE=f"{change['from']:+d}",
                   AMPT_TIME=repr(change["time"]), AMPT_STEP=str(step))
        try:
            self.running.append(subprocess.Popen(self.command, shell=True, env=env, stdin=subprocess.DEVNULL,
                                                 stdout=subprocess.DEVNULL, stderr=sys.stderr))
        except OSError as exc:
            self.errors.append(f"--on-change: cannot run {self.command!r} ({exc})")
        self.reap()

    def reap(self) -> None:
        """Forget the commands that have finished (they are not waited for)."""
        self.running = [p for p in self.running if p.poll() is None]


class LiveView:
    """The human view on a terminal (rich): the last step, the certified mode, the changes."""

    def __init__(self, console, names: tuple[str, ...], source: str):
        from rich.live import Live

        self.console = console
        self.names = names
        self.source = source
        self.last: dict | None = None
        self.changes: list[str] = []
        self.reports: list[str] = []
        self.notes: list[str] = []
        self._live = Live(self._render(), console=console, refresh_per_second=8, transient=False)

    def __enter__(self) -> "LiveView":
        self._live.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self._live.update(self._render())
        self._live.__exit__(*exc)

    def step(self, obj: dict) -> None:
        self.last = obj
        if "mode_change" in obj:
            c = obj["mode_change"]
            self.changes.append(f"{c['from']:+d} -> {c['to']:+d} at {c['time']:.3f} s")
        self._live.update(self._render())

    def report(self, line: str) -> None:
        self.reports = (self.reports + [line])[-3:]
        self._live.update(self._render())

    def note(self, line: str) -> None:
        """A status line (``listening on udp ...``, ``ready: ...``): printed above the view, through the live
        console (a line written to the terminal beside it would be erased by the next refresh, and shift the
        view by a line: its title shown twice), and kept in the view's ``input`` row."""
        self.notes = (self.notes + [line])[-2:]
        self._live.console.print(line, markup=False, highlight=False, soft_wrap=True)
        self._live.update(self._render())

    def _render(self):
        from rich.table import Table

        t = Table(title=f"ampt stream: {self.source}", show_header=False)
        for n in self.notes:
            t.add_row("input", n)
        o = self.last
        if o is None:
            t.add_row("waiting", "for the first steps (a step is tracked two samples after its end)")
            return t
        mode = {1: "+1", -1: "-1"}.get(o["mode"], "undecided")
        t.add_row("step", f"{o['step']} at {o['time']:.3f} s")
        t.add_row("mode", mode)
        t.add_row("pose", ", ".join(f"{n} [{a:.5f}, {b:.5f}]" for n, a, b in zip(self.names, o["pose"]["lo"], o["pose"]["hi"])))
        t.add_row("boxes", str(o["boxes"]))
        t.add_row("latency", f"{o['latency_ms']:.2f} ms after the sample that completed the step")
        t.add_row("mode changes", ", ".join(self.changes) or "none")
        for r in self.reports:
            t.add_row("skipped", r)
        return t
