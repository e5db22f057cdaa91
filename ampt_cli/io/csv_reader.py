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
* **Header-less** (first non-blank row entirely numeric, the QUARC layout):
  column 1 is time, then the joints and the torques in the order of the
  configuration (``log.joints`` then ``log.torques``); further columns are
  ignored.

Row numbers in messages are *lines of the file*, 1-based, counting the
header, the metadata rows and blank lines: ``row 2`` is the first sample
after a one-line header.  Blank rows (and rows of empty cells) are skipped.
The delimiter is the most frequent of ``,`` ``;`` tab in the first row
(default ``,``); with ``;`` a decimal comma is accepted.  Text is UTF-8 (BOM
allowed), UTF-16 with a BOM, or else Latin-1 when it has no control bytes;
content with NUL or control bytes is not a CSV file.

Tokenising uses the standard :mod:`csv` module rather than ``pandas.read_csv``
because every message must name the exact line of the file (pandas renumbers
rows once blank lines, metadata rows or quoted line breaks are involved).
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from ..errors import LogError
from .table import Column, Table, parse_cells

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
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        if len(data.translate(None, _CONTROL)) != len(data):
            raise _not_csv(source, f"binary content (undecodable byte at offset {exc.start})") from None
        return data.decode("latin-1")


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


def read_csv_table(path: str | os.PathLike[str], source: str, utf16: bool = False) -> Table:
    """Read a CSV file into a :class:`~ampt_cli.io.table.Table` (see module doc)."""
    text = _decode(Path(path).read_bytes(), source, utf16)
    delimiter = _sniff(text)
    rows = _rows(text, source, delimiter)
    decimal_comma = delimiter == ";"
    if not rows:
        raise LogError(f"{source}: the file is empty (no rows)")
    first_line, first = rows[0]
    headerless = all(_is_number(c, decimal_comma) for c in first)
    if headerless:
        names: tuple[str, ...] | None = None
        data = rows
        what = "the first row"
    else:
        names = tuple(first)
        data = rows[1:]
        while data and not any(_is_number(c, decimal_comma) for c in data[0][1]):
            data = data[1:]  # SDI metadata rows: type, units, interpolation, ...
        if not data:
            raise LogError(
                f"{source}: header only: no data rows after the header (row {first_line})"
            )
        what = "the header"
    width = len(first)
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

    def column_label(j: int) -> str:
        if names is None:
            return f"column {j + 1}"
        if names.count(names[j]) > 1:  # repeated SDI time columns
            return f"column {j + 1} ({names[j]!r})"
        return f"column {names[j]!r}"

    return Table(
        source=source,
        names=names,
        n_rows=len(table_rows),
        n_columns=width,
        column=column,
        column_label=column_label,
        row_label=lambda i: f"row {lines[i]}",
        layout="the header-less CSV",
        unit="columns",
    )
