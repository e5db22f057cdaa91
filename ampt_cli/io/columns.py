"""Which columns are time, joints and torques, and their values.

Names come from ``[log]`` (``time``, ``joints``, ``torques``), possibly
replaced by overrides (``{"time": "t", "joints": [...], "torques": [...]}``).
A name is matched exactly, else ignoring case and surrounding spaces.
Tables without names (header-less CSV, MAT matrices) are mapped by position:
time, then the joints, then the torques (the order of the configuration).

When the header repeats the time column (Simulation Data Inspector export),
each time column serves the signals to its right; the time columns serving
the selected signals must be equal, else the signals were not sampled
together and the log is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..config.schema import LogSettings
from ..errors import InputError, LogError
from .table import Column, Table

__all__ = ["Wanted", "Selected", "wanted_columns", "select_columns"]

_OVERRIDE_KEYS = ("time", "joints", "torques", "mat_var")


@dataclass(frozen=True)
class Wanted:
    """The configured column names and the key that names each (for messages)."""

    time: str
    joints: tuple[str, ...]
    torques: tuple[str, ...]
    keys: tuple[str, ...]  # "log.time", "log.joints[0]", ..., "override torques[1]"

    @property
    def names(self) -> tuple[str, ...]:
        """``(time, *joints, *torques)``."""
        return (self.time, *self.joints, *self.torques)


@dataclass(frozen=True)
class Selected:
    """Raw values of the selected columns (before units), all finite.

    ``time`` is ``(N,)``; ``signals`` are ``(N,)`` arrays, joints then
    torques; ``labels`` name each signal's column for messages.
    ``time_index`` and ``indices`` are the table columns they came from;
    ``by_position`` is True when the table was mapped by position (no
    names, or names that do not fit).
    """

    time: np.ndarray
    signals: tuple[np.ndarray, ...]
    labels: tuple[str, ...]
    time_label: str
    time_index: int = 0
    indices: tuple[int, ...] = ()
    by_position: bool = False


def _names(value: object, what: str, count: int) -> tuple[str, ...]:
    if isinstance(value, str) or not all(isinstance(v, str) for v in value):  # type: ignore[union-attr]
        raise InputError(f"override {what}: expected a list of column names, got {value!r}")
    names = tuple(value)  # type: ignore[arg-type]
    if len(names) != count:
        raise InputError(f"override {what}: {len(names)} names given, log.{what} has {count}")
    return names


def wanted_columns(log: LogSettings, overrides: Mapping[str, object] | None = None) -> Wanted:
    """Resolve the column names from ``log`` and ``overrides``."""
    overrides = dict(overrides or {})
    unknown = sorted(set(overrides) - set(_OVERRIDE_KEYS))
    if unknown:
        raise InputError(f"unknown override {unknown[0]!r}; known: {', '.join(_OVERRIDE_KEYS)}")
    time, tkey = log.time, "log.time"
    if overrides.get("time") is not None:
        if not isinstance(overrides["time"], str):
            raise InputError(f"override time: expected a column name, got {overrides['time']!r}")
        time, tkey = overrides["time"], "override time"
    groups = []
    for what, default in (("joints", log.joints), ("torques", log.torques)):
        if overrides.get(what) is not None:
            groups.append((_names(overrides[what], what, len(default)), f"override {what}"))
        else:
            groups.append((tuple(default), f"log.{what}"))
    keys = [tkey]
    for names, prefix in groups:
        keys += [f"{prefix}[{i}]" for i in range(len(names))]
    return Wanted(time, groups[0][0], groups[1][0], tuple(keys))


def _find(names: tuple[str, ...], name: str) -> list[int]:
    exact = [i for i, n in enumerate(names) if n == name]
    if exact:
        return exact
    folded = name.strip().casefold()
    return [i for i, n in enumerate(names) if n.strip().casefold() == folded]


def _available(names: tuple[str, ...]) -> str:
    shown = ", ".join(names[:30])
    return shown + (f", ... ({len(names)} columns)" if len(names) > 30 else "")


def _by_name(table: Table, wanted: Wanted, soft: bool) -> tuple[list[int], list[int]] | None:
    """``(time indices, signal indices)``, or None (soft names that do not fit)."""
    names = table.names
    assert names is not None
    src = table.source
    if soft:
        time_idx = [0]
    else:
        time_idx = _find(names, wanted.time)
        if not time_idx:
            raise LogError(
                f"{src}: column {wanted.time!r} not found ({wanted.keys[0]}); available: {_available(names)}"
            )
    signal_idx = []
    for name, key in zip(wanted.names[1:], wanted.keys[1:]):
        hits = [i for i in _find(names, name) if not soft or i > 0]
        if len(hits) != 1:
            if soft:
                return None
            if not hits:
                from ampt_cli.config.poses import other_robot_hint  # a 3-RPR log with the DexTAR config, ...

                raise LogError(f"{src}: column {name!r} not found ({key}); available: {_available(names)}"
                               + other_robot_hint(names, wanted.names))
            raise LogError(f"{src}: column {name!r} appears {len(hits)} times ({key}): rename the duplicates")
        signal_idx.append(hits[0])
    return time_idx, signal_idx


def _positional(table: Table, wanted: Wanted) -> tuple[list[int], list[int]]:
    need = len(wanted.names)
    if table.n_columns < need:
        raise LogError(
            f"{table.source}: {table.layout} has {table.n_columns} {table.unit}, expected at least "
            f"{need}: {', '.join(wanted.names)} (time first, then log.joints, then log.torques)"
        )
    return [0], list(range(1, need))


def _first_bad(table: Table, cols: list[tuple[str, Column]]) -> None:
    """Raise on the earliest cell (over all columns) that is not a finite number."""
    worst: tuple[int, int, str] | None = None
    for order, (label, col) in enumerate(cols):
        bad = ~np.isfinite(col.values)
        if not bad.any():
            continue
        i = int(np.argmax(bad))
        if col.problem is not None and col.problem[0] == i:
            what = col.problem[1]
        else:
            what = "value is NaN" if np.isnan(col.values[i]) else f"value is infinite ({col.values[i]})"
        if worst is None or (i, order) < worst[:2]:
            worst = (i, order, f"{table.row_label(i)}, {label}: {what}")
    if worst is not None:
        raise LogError(f"{table.source}: {worst[2]}")


def _same_time(table: Table, times: list[tuple[str, Column]]) -> None:
    ref_label, ref = times[0]
    for label, col in times[1:]:
        a, b = ref.values, col.values
        differ = ~((a == b) | (np.isnan(a) & np.isnan(b)))
        if differ.any():
            i = int(np.argmax(differ))
            raise LogError(
                f"{table.source}: the signals are not sampled together: time {ref_label} and {label} "
                f"differ at {table.row_label(i)} ({a[i]:.9g} vs {b[i]:.9g}): export signals of one rate"
            )


def select_columns(table: Table, wanted: Wanted) -> Selected:
    """Map ``table`` to time / joints / torques and convert them to float64.

    Raises
    ------
    LogError
        Missing or duplicated column, too few positional columns, no data
        rows, time columns that differ, or a cell that is not a finite number
        (the earliest one, naming its row and column).
    """
    if table.n_rows == 0:
        raise LogError(f"{table.source}: no data rows")
    found = None
    if table.names is not None:
        found = _by_name(table, wanted, table.soft_names)
    named = found is not None
    time_idx, signal_idx = found if found is not None else _positional(table, wanted)

    def label(j: int, k: int) -> str:
        text = table.column_label(j)
        return text if named and not table.soft_names else f"{text} ({wanted.names[k]})"

    if len(time_idx) > 1:  # SDI: the time column to the left of each signal serves it
        serving = sorted({max([t for t in time_idx if t < j], default=time_idx[0]) for j in signal_idx})
    else:
        serving = time_idx
    times = [(label(t, 0), table.column(t)) for t in serving]
    if len(times) > 1:
        _same_time(table, times)
    signals = [(label(j, k + 1), table.column(j)) for k, j in enumerate(signal_idx)]
    _first_bad(table, times[:1] + signals)
    return Selected(
        time=times[0][1].values,
        signals=tuple(c.values for _, c in signals),
        labels=tuple(lab for lab, _ in signals),
        time_label=times[0][0],
        time_index=serving[0],
        indices=tuple(signal_idx),
        by_position=not named,
    )
