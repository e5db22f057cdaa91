"""CSV recordings: QUARC / To-File exports, Simulation Data Inspector exports.

Layouts
-------
* **With a header** (first non-blank row not entirely numeric): columns are
  found by name (any order, extra columns ignored).  A Simulation Data
  Inspector (SDI) export may repeat the ``time`` column, each one for the
  signals to its right (checked in :mod:`ampt_cli.io.columns`), and may carry
  metadata rows (type, units, interpolation, block path) between the names
  and the data: rows *directly after the header* in which no cell is a
  number are skipped.  A row mixing numbers and text is a data row, so a typo
  in the first sample is reported, never skipped.
* **Header-less** (the QUARC layout), only with ``log.header = false``:
  column 1 is time, then the joints and the torques in the order of the
  configuration (``log.joints`` then ``log.torques``); further columns are
  ignored.  With the default ``log.header = true`` a file whose first
  non-blank row is entirely numeric is refused (a header lost in an export
  would otherwise map the columns silently by position); with
  ``header = false`` a first row holding text is refused.
* **Units row**: among the metadata rows, the one whose cells carry the SDI
  ``Unit:`` prefix, or that holds a unit of time (``s``, ``ms``), gives
  the unit of each column (:attr:`Table.units`; applied by
  :mod:`ampt_cli.io.logged_units`).

Row numbers in messages are *lines of the file*, 1-based, counting the
header, the metadata rows and blank lines: ``row 2`` is the first sample
after a one-line header.  Blank rows (and rows of empty cells) are skipped.
The delimiter is the most frequent of ``,`` ``;`` tab in the first row
(default ``,``); with ``;`` a decimal comma is accepted.  Text is UTF-8 (BOM
allowed), UTF-16 with a BOM, or else Latin-1; content with NUL or other
control bytes (anything below 0x20 but tab, line feed, vertical tab, form
feed and carriage return, and 0x7f) is not a CSV file.

Two paths, same values and row numbers.  A plain file of at least
:data:`_PANDAS_MIN_ROWS` data rows (no quotes in the data rows, every cell a
number) is parsed by ``pandas.read_csv`` (C engine,
whose default float parser is correctly rounded, as ``float`` is) once the
header and metadata rows are found and the line of every data row is
recorded.  Anything else (quotes, text, empty cells, NaN, ragged rows) goes
through the standard :mod:`csv` module and
:func:`~ampt_cli.io.table.parse_cells`, which word the exact error.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import os
import re
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from ..errors import LogError
from .table import Column, Table, describe_text, parse_cells

__all__ = ["read_csv_table"]

_CONTROL = bytes(range(0, 9)) + bytes(range(14, 32)) + b"\x7f"


def _not_csv(source: str, why: str) -> LogError:
    ext = os.path.splitext(source)[1].lower()
    named = f" (named {ext}, but not recognised as Parquet, MAT or HDF5 either)" if ext and ext != ".csv" else ""
    return LogError(f"{source}: not a text CSV file: {why}{named}")


def _decode(data: bytes, source: str, utf16: bool) -> str:
    if utf16:
        try:
            return data.decode("utf-16")
        except UnicodeDecodeError as exc:
            raise _not_csv(source, f"invalid UTF-16 at byte {exc.start}") from None
    if b"\x00" in data:
        raise _not_csv(source, f"binary content (NUL byte at offset {data.index(0)})")
    if len(data.translate(None, _CONTROL)) != len(data):
        first = next(i for i, b in enumerate(data) if b in _CONTROL)
        raise _not_csv(source, f"binary content (control byte 0x{data[first]:02x} at offset {first})")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return data.decode("latin-1")  # no control bytes: a Windows / Latin-1 export


def _sniff(text: str) -> str:
    first = next((line for line in text.splitlines() if line.strip()), "")
    counts = {d: first.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=lambda d: counts[d])
    return best if counts[best] else ","


def _is_number(cell: str, decimal_comma: bool = False) -> bool:
    try:
        float(cell.replace(",", ".") if decimal_comma else cell)
    except ValueError:
        return False
    return True


def _rows(text: str, source: str, delimiter: str) -> list[tuple[int, list[str]]]:
    """Non-blank rows as ``(first line number, stripped cells)``."""
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter, skipinitialspace=True)
    rows: list[tuple[int, list[str]]] = []
    last = 0
    try:
        for cells in reader:
            start, last = last + 1, reader.line_num
            cells = [c.strip() for c in cells]
            if any(cells):
                rows.append((start, cells))
    except csv.Error as exc:
        raise LogError(f"{source}: row {last + 1}: unreadable CSV ({exc})") from None
    return rows


_TIME_UNITS = {"s", "sec", "secs", "second", "seconds", "ms", "us", "µs", "μs"}


def _units_row(meta: Sequence[list[str]], width: int) -> tuple[str, ...] | None:
    """The units of each column, from the SDI metadata rows between header and data (or None)."""
    for cells in meta:
        cells = (list(cells) + [""] * width)[:width]
        tagged = [c for c in cells if c[:5].casefold() == "unit:"]
        # untagged: the row holding a unit of time (under the time column, wherever it is)
        if tagged or any(c.strip() in _TIME_UNITS for c in cells):
            return tuple(c[5:].strip() if c[:5].casefold() == "unit:" else c.strip() for c in cells)
    return None


def _layout(
    n: int, cells_of: Callable[[int], list[str]], line_of: Callable[[int], int], source: str, dc: bool,
    header: bool = True,
) -> tuple[tuple[str, ...] | None, int, int, str]:
    """``(names or None, index of the first data row, width, what sets the width)``."""
    if not n:
        raise LogError(f"{source}: the file is empty (no rows)")
    first = cells_of(0)
    numeric = all(_is_number(c, dc) for c in first)
    if numeric and header:
        raise LogError(
            f"{source}: row {line_of(0)}: no header row, the first row is numbers (expected column names "
            "such as time,q1,q2,tau1,tau2; or set log.header = false to take the columns by position: "
            "time, then log.joints, then log.torques)"
        )
    if not header:
        if not numeric:
            bad = next(c for c in first if not _is_number(c, dc))
            raise LogError(
                f"{source}: row {line_of(0)}: text {bad[:40]!r} in the first row, but log.header = false "
                "(expected samples only: remove the header row, or set log.header = true)"
            )
        return None, 0, len(first), "the first row"
    k = 1
    while k < n and not any(_is_number(c, dc) for c in cells_of(k)):
        k += 1  # SDI metadata rows: type, units, interpolation, ...
    if k == n:
        raise LogError(f"{source}: header only: no data rows after the header (row {line_of(0)})")
    return tuple(first), k, len(first), "the header"


def _table(source: str, names: tuple[str, ...] | None, n_rows: int, width: int,
           column: Callable[[int], Column], lines: Sequence[int], units: tuple[str, ...] | None = None) -> Table:
    def column_label(j: int) -> str:
        if names is None:
            return f"column {j + 1}"
        if names.count(names[j]) > 1:  # repeated SDI time columns
            return f"column {j + 1} ({names[j]!r})"
        return f"column {names[j]!r}"

    return Table(
        source=source,
        names=names,
        n_rows=n_rows,
        n_columns=width,
        column=column,
        column_label=column_label,
        row_label=lambda i: f"row {lines[i]}",
        layout="the header-less CSV",
        unit="columns",
        units=units,
    )


_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_ODD_BREAKS = "\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"


def _cells(line: str, delimiter: str) -> list[str]:
    return [c.strip() for c in next(csv.reader([line], delimiter=delimiter, skipinitialspace=True), [])]


_PANDAS_MIN_ROWS = 5000
"""Below this many data rows a plain file takes the exact path too: the same values, no pandas import."""


def _fast_table(text: str, source: str, delimiter: str, dc: bool, header: bool = True) -> Table | None:
    """``pandas.read_csv`` on a plain file (data rows without quotes, all numbers).

    Returns None whenever the file is not that simple (quotes in the data or
    a line break inside quotes, text, empty cells, NaN, ragged rows, pandas
    refusing it): the exact path then reads it and words the error.  Both
    paths give the same values and row numbers.
    """
    if any(c in text for c in _ODD_BREAKS):
        return None
    blank = delimiter + " \t"
    rows = [(i + 1, line) for i, line in enumerate(_LINE_BREAK.split(text)) if line.strip(blank)]
    if not rows:
        return None
    try:
        names, start, width, _ = _layout(
            len(rows), lambda k: _cells(rows[k][1], delimiter), lambda k: rows[k][0], source, dc, header
        )
    except LogError:
        return None
    if any(line.count('"') % 2 for _, line in rows[:start]):
        return None  # a quoted line break in the header: line numbers would differ
    if len(rows) - start < _PANDAS_MIN_ROWS:
        return None  # the exact path, as fast at this size, without pandas' import (0.3-0.6 s)
    body = "\n".join(line for _, line in rows[start:])
    if '"' in body:
        return None
    import pandas as pd

    try:
        frame = pd.read_csv(
            io.StringIO(body),
            sep=delimiter, header=None, dtype=np.float64, na_filter=False, skipinitialspace=True,
            skip_blank_lines=False, decimal="," if dc else ".", engine="c",
        )
        values = frame.to_numpy(dtype=np.float64)
    except Exception:  # anything pandas refuses goes to the exact path
        return None
    n = len(rows) - start
    if values.shape != (n, width) or np.isnan(values).any():
        return None
    lines = [line for line, _ in rows[start:]]
    units = _units_row([_cells(line, delimiter) for _, line in rows[1:start]], width)
    return _table(source, names, n, width, lambda j: Column(values[:, j].copy()), lines, units)


def read_csv_table(
    path: str | os.PathLike[str] | None, source: str, utf16: bool = False, header: bool = True,
    data: bytes | None = None,
) -> Table:
    """Read a CSV file into a :class:`~ampt_cli.io.table.Table` (see module doc).

    ``data`` gives the file's bytes when they come from elsewhere (a
    decompressed ``.csv.gz`` or zip member); ``path`` is then not read.
    ``header`` is ``log.header``.
    """
    raw = data if data is not None else Path(path).read_bytes()  # type: ignore[arg-type]
    text = _decode(raw, source, utf16)
    text, notes = _drop_cut_line(text, source)
    delimiter = _sniff(text)
    decimal_comma = delimiter == ";"
    fast = _fast_table(text, source, delimiter, decimal_comma, header)
    table = fast if fast is not None else _exact_table(text, source, delimiter, decimal_comma, header)
    return dataclasses.replace(table, notes=notes) if notes else table


def _drop_cut_line(text: str, source: str) -> tuple[str, tuple[str, ...]]:
    """Drop a last line without its line break when the file's other lines have one.

    A writer that stopped mid-line (a full disk, a killed logger, a copy cut
    short) leaves ``...,0.0724`` for ``0.072447070``: a number cut off is not
    data, and nothing in the line says where it was cut, so the line is
    dropped with a warning naming the file and the row (docs/log-formats.md).
    A file of one line, or whose lines all lack the break, is left alone.
    """
    if not text or text.endswith(("\n", "\r")) or not _LINE_BREAK.search(text):
        return text, ()
    lines = _LINE_BREAK.split(text)
    if not lines[-1].strip(" \t,;"):
        return text, ()
    cut = len(text) - len(lines[-1])
    note = (f"{source}: row {len(lines)}: the last line has no line break ({describe_text(lines[-1])}): "
            "cut off mid-write? dropped, not tracked")
    return text[:cut], (note,)


def _exact_table(text: str, source: str, delimiter: str, decimal_comma: bool, header: bool = True) -> Table:
    """The :mod:`csv` path: any quoting, exact messages for every bad cell."""
    rows = _rows(text, source, delimiter)
    names, start, width, what = _layout(
        len(rows), lambda k: rows[k][1], lambda k: rows[k][0], source, decimal_comma, header
    )
    data = rows[start:]
    lines = [line for line, _ in data]
    table_rows: list[list[str]] = []
    for line, cells in data:
        if len(cells) > width:
            if any(cells[width:]):
                raise LogError(f"{source}: row {line} has {len(cells)} cells, {what} has {width}")
            cells = cells[:width]
        elif len(cells) < width:
            cells = cells + [""] * (width - len(cells))
        table_rows.append(cells)

    def column(j: int) -> Column:
        return parse_cells([r[j] for r in table_rows], decimal_comma)

    units = _units_row([cells for _, cells in rows[1:start]], width)
    return _table(source, names, len(table_rows), width, column, lines, units)
