"""A CSV log read line by line (``ampt stream``), with the rules ``read_recording`` applies to a file.

The header block (the names row, the metadata rows after it, a units row)
is read by the batch CSV reader itself (:func:`~ampt_cli.io.csv_reader.read_csv_table`)
on the lines seen up to the first data row, and the columns are chosen by
:func:`~ampt_cli.io.columns.select_columns`, so a stream takes the same
columns as ``ampt track`` would from the same file.  Every later line is cut
with the same delimiter (and decimal comma), and its values converted by the
same functions (units row: :mod:`ampt_cli.io.logged_units`; joint unit, rad
or m, and counter unwrapping: :mod:`ampt_cli.io.units`, carried from line to
line), so each sample has the floats the batch reader gives it.

The checks on one sample's values (a joint overflowing in its conversion,
an angle beyond four turns, a length beyond 50 m, a counter outside its
range) are the batch reader's; those that need the whole recording (the
median period, the jitter, a joint's speed) are the online tracker's, sample
by sample (``stream/engine.py``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..config.schema import EncoderSettings, LogSettings
from ..errors import LogError
from . import checks
from . import csv_reader as _csv
from .columns import _by_name, _positional, select_columns, wanted_columns
from .logged_units import apply_logged_units
from .units import _check_range, check_units, counts_to_si, joint_to_si, joint_unit, si_unit, unwrap_counts

__all__ = ["Sample", "CsvLineReader", "convert_values", "HeaderMismatch"]


class HeaderMismatch(LogError):
    """The stream's header block does not fit the configuration (a column missing, too few columns):
    no later line can be read either, so the stream ends at once (``ampt stream``: one line, exit 2)."""


@dataclass(frozen=True)
class Sample:
    """One logged sample in SI units: time (s), joints (rad or m), efforts (N·m or N); ``row`` as the file numbers it."""

    row: int
    time: float
    q: np.ndarray
    tau: np.ndarray


@dataclass
class _Unwrap:
    """Counter unwrapping carried across lines: the last raw count and its unwrapped value, per joint,
    and the smallest and largest raw count so far (the batch reader checks a whole column's range)."""

    last_raw: list = field(default_factory=list)
    last_unwrapped: list = field(default_factory=list)
    extremes: list = field(default_factory=list)


def _check_stream_range(raw: float, j: int, unwrap: _Unwrap, bits: int, source: str, label: str, row: int) -> None:
    """The batch reader's counter-range rule, one sample at a time.

    The batch reader takes a column with a negative count as a signed
    counter: a negative count and one of 2**(bits-1) or more in the same
    column fit no counter of that width, whichever came first.
    """
    _check_range(np.array([raw]), bits, source, label, lambda i: f"row {row}")
    lo, hi = unwrap.extremes[j] if len(unwrap.extremes) > j else (raw, raw)
    half = 2.0 ** (bits - 1)
    if min(lo, raw) < 0 and max(hi, raw) >= half:
        other = hi if raw < 0 else lo
        raise LogError(f"{source}: row {row}, {label}: count {raw:.15g} after {other:.15g} earlier: no {bits}-bit "
                       f"counter holds both, signed [{-half:.15g}, {half:.15g}) or unsigned [0, {2 * half:.15g}) "
                       "(log.counter_bits)")


def _joints(converted, labels, log: LogSettings, encoder: EncoderSettings, source: str, row: int,
            unwrap: _Unwrap) -> list[float]:
    q = []
    for j, (c, lab) in enumerate(zip(converted, labels)):
        if c.in_si:
            q.append(float(c.values[0]))
            continue
        if joint_unit(log) == "counts" and log.counter_bits > 0:
            raw = c.values.astype(np.float64)
            _check_stream_range(float(raw[0]), j, unwrap, log.counter_bits, source, lab, row)
            if len(unwrap.extremes) > j:
                lo, hi = unwrap.extremes[j]
                unwrap.extremes[j] = (min(lo, raw[0]), max(hi, raw[0]))
            else:
                unwrap.extremes.append((raw[0], raw[0]))
            if len(unwrap.last_raw) > j:
                u = unwrap_counts(np.array([unwrap.last_raw[j], raw[0]]), log.counter_bits)
                value = u[1] - u[0] + unwrap.last_unwrapped[j]  # a whole number of counts: exact
                unwrap.last_raw[j], unwrap.last_unwrapped[j] = raw[0], value
            else:
                value = float(unwrap_counts(raw, log.counter_bits)[0])
                unwrap.last_raw.append(raw[0])
                unwrap.last_unwrapped.append(value)
            q.append(float(counts_to_si(np.array([value], dtype=np.float64), log, encoder)[0]))
            continue
        q.append(float(joint_to_si(c.values, log, encoder, source, lab, lambda i: f"row {row}")[0]))
    return q


def convert_values(t: float, joints: list[float], torques: list[float], units, time_index, indices, labels,
                   time_label, log: LogSettings, encoder: EncoderSettings, source: str, row: int,
                   unwrap: _Unwrap, notes: list[str] | None = None) -> Sample:
    """One row's selected values in SI units, by the batch reader's own conversions.

    ``notes`` receives the warnings of the conversion (a units row's ``deg -> rad``), as ``read_recording``
    lists them for a file.
    """
    nj = len(joints)
    signals = tuple(np.array([v], dtype=np.float64) for v in (*joints, *torques))
    tt, converted, said = apply_logged_units(units, time_index, indices, np.array([t], dtype=np.float64), signals,
                                             labels, time_label, nj, log, source)
    if notes is not None:
        notes.extend(w for w in said if w not in notes)
    saved = (list(unwrap.last_raw), list(unwrap.last_unwrapped), list(unwrap.extremes))
    here = lambda i: f"row {row}"  # noqa: E731
    try:
        q = _joints(converted[:nj], labels[:nj], log, encoder, source, row, unwrap)
        # the batch reader's checks on each sample's values (the speed is the online tracker's)
        units = [si_unit(log) if c.in_si else joint_unit(log) for c in converted[:nj]]
        checks.check_joint_values([np.array([v]) for v in q], labels[:nj], units, source, here, log.joint_kind)
        checks.check_efforts([c.values for c in converted[nj:]], labels[nj:], source, here, log.joint_kind)
    except LogError:  # a refused line leaves the reader unchanged
        unwrap.last_raw, unwrap.last_unwrapped, unwrap.extremes = saved
        raise
    tau = [float(c.values[0]) for c in converted[nj:]]
    return Sample(row, float(tt[0]), np.array(q), np.array(tau))


class CsvLineReader:
    """Feed lines of a CSV log; get the samples they hold.

    ``feed(line)`` returns a list of :class:`Sample` (empty until the first
    data row, which releases it) and raises :class:`~ampt_cli.errors.LogError`
    for a line that cannot be used (the reader is unchanged then: the caller
    may report it and go on with the next line).
    """

    def __init__(self, log: LogSettings, encoder: EncoderSettings, source: str = "<stdin>", overrides=None):
        check_units(log, encoder)
        self.log, self.encoder, self.source = log, encoder, source
        self.wanted = wanted_columns(log, overrides)
        self._head: list[str] = []  # lines up to the first data row
        self._line = 0
        self._ready = False
        self._unwrap = _Unwrap()
        self.warnings: list[str] = []

    @property
    def ready(self) -> bool:
        """The header block is read: the columns are known."""
        return self._ready

    def feed(self, line: str) -> list[Sample]:
        self._line += 1
        if self._line > 1 and not line.endswith(("\n", "\r")) and line.strip(" \t,;"):
            # the sources give every line with its break but a last one cut off (end of input, or --follow
            # stopped mid-write): a number cut off is not data (docs/log-formats.md), as in a file
            raise LogError(f"{self.source}: row {self._line}: the last line has no line break "
                           f"({line[:40]!r}): cut off mid-write? dropped, not tracked")
        line = line.rstrip("\r\n")
        if not self._ready:
            self._head.append(line)
            if not line.strip(" \t,;"):
                return []
            cells = _csv._cells(line, _csv._sniff("\n".join(self._head)))
            if not self.log.header:
                return self._start()
            if sum(1 for s in self._head if s.strip(" \t,;")) == 1:
                return []  # the names row
            if not any(_csv._is_number(c, _csv._sniff(self._head[0]) == ";") for c in cells):
                return []  # a metadata row (type, units, ...)
            return self._start()
        if not line.strip(" \t" + self._delim):
            return []
        return [self._sample(_csv._cells(line, self._delim), self._line)]

    def _start(self) -> list[Sample]:
        """Read the header block with the batch reader; the first data row is its one row."""
        text = "\n".join(self._head) + "\n"
        table = _csv.read_csv_table(None, self.source, header=self.log.header, data=text.encode("utf-8"))
        try:  # the header against the configuration's columns: a mismatch holds for every later line too
            found = _by_name(table, self.wanted, table.soft_names) if table.names is not None else None
            if found is None:
                _positional(table, self.wanted)
        except LogError as exc:
            raise HeaderMismatch(f"{exc} (the header does not fit the configuration's [log] columns: "
                                 "the stream ends)") from None
        sel = select_columns(table, self.wanted)
        self._delim = _csv._sniff(text)
        self._dc = self._delim == ";"
        self._units = table.units
        self._sel = sel
        self._width = table.width if hasattr(table, "width") else None
        self._ready = True
        if sel.by_position:
            self.warnings.append(f"columns taken by position: {', '.join(self.wanted.names)}")
        nj = len(self.wanted.joints)
        t = float(sel.time[0])
        vals = [float(s[0]) for s in sel.signals]
        return [convert_values(t, vals[:nj], vals[nj:], self._units, sel.time_index, sel.indices, sel.labels,
                               sel.time_label, self.log, self.encoder, self.source, self._line, self._unwrap,
                               self.warnings)]  # the unit conversions, once: the summary's warnings

    def _number(self, cells: list[str], j: int, label: str, row: int) -> float:
        if j >= len(cells):
            raise LogError(f"{self.source}: row {row}: {len(cells)} columns, no column {label!r} "
                           f"(expected {j + 1} or more, as in the header); line skipped")
        cell = cells[j]
        try:
            v = float(cell.replace(",", ".") if self._dc else cell)
        except ValueError:
            raise LogError(f"{self.source}: row {row}, column {label!r}: {cell!r} is not a number; line skipped") from None
        if not np.isfinite(v):
            raise LogError(f"{self.source}: row {row}, column {label!r}: {cell} is not a finite number; line skipped")
        return v

    def _sample(self, cells: list[str], row: int) -> Sample:
        sel = self._sel
        nj = len(self.wanted.joints)
        t = self._number(cells, sel.time_index, sel.time_label, row)
        vals = [self._number(cells, j, lab, row) for j, lab in zip(sel.indices, sel.labels)]
        return convert_values(t, vals[:nj], vals[nj:], self._units, sel.time_index, sel.indices, sel.labels,
                              sel.time_label, self.log, self.encoder, self.source, row, self._unwrap)
