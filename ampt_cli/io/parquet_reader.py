"""Parquet recordings (pyarrow): columns by name.

Row numbers in messages are 1-based sample numbers (``row 1`` is the first
sample; a Parquet file has no header line).  Numeric columns (integers,
floats, decimals) are cast to float64; ``timestamp`` columns become seconds
since the Unix epoch and ``duration`` columns seconds; any other type is
parsed cell by cell (text numbers are accepted, nulls and text are reported
with their row).
"""

from __future__ import annotations

import os

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from ..errors import LogError
from .detect import PARQUET_MAGIC
from .table import Column, Table, parse_cells

__all__ = ["read_parquet_table"]

_SECONDS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9}


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _corrupt(source: str, why: str) -> LogError:
    return LogError(f"{source}: truncated or corrupt Parquet file ({why})")


def _to_column(arr: pa.ChunkedArray) -> Column:
    kind = arr.type
    try:
        if pa.types.is_timestamp(kind) or pa.types.is_duration(kind):
            scale = _SECONDS[kind.unit]
            arr = pc.multiply(pc.cast(pc.cast(arr, pa.int64()), pa.float64()), scale)
            kind = arr.type
        if pa.types.is_integer(kind) or pa.types.is_floating(kind) or pa.types.is_decimal(kind):
            values = pc.cast(arr, pa.float64(), safe=False)
            nulls = np.asarray(pc.is_null(values).to_numpy(zero_copy_only=False), dtype=bool)
            out = np.asarray(values.to_numpy(zero_copy_only=False), dtype=np.float64)
            if nulls.any():
                first = int(np.argmax(nulls))
                out = out.copy()
                out[nulls] = np.nan
                return Column(out, (first, "missing value (null)"))
            return Column(out)
    except (pa.ArrowException, ValueError, TypeError, OverflowError):
        pass
    return parse_cells(arr.to_pylist())


def read_parquet_table(path: str | os.PathLike[str], source: str) -> Table:
    """Read a Parquet file into a :class:`~ampt_cli.io.table.Table`.

    Raises
    ------
    LogError
        One line naming the file when the footer magic is missing or pyarrow
        cannot decode the file.
    """
    with open(path, "rb") as f:
        f.seek(0, os.SEEK_END)
        size = f.tell()
        f.seek(max(size - 4, 0))
        tail = f.read(4)
    if size < 12 or tail != PARQUET_MAGIC:
        raise _corrupt(source, "no PAR1 footer: the file is cut short")
    try:
        table = pq.read_table(path)
        names = tuple(str(n) for n in table.column_names)
        chunks = [table.column(j) for j in range(table.num_columns)]
    except Exception as exc:  # pyarrow raises ArrowInvalid, OSError, ... on damage
        raise _corrupt(source, _first_line(exc)) from None

    def column(j: int) -> Column:
        try:
            return _to_column(chunks[j])
        except Exception as exc:  # decoding damaged pages lazily
            raise _corrupt(source, f"column {names[j]!r}: {_first_line(exc)}") from None

    return Table(
        source=source,
        names=names,
        n_rows=table.num_rows,
        n_columns=len(names),
        column=column,
        column_label=lambda j: f"column {names[j]!r}",
        row_label=lambda i: f"row {i + 1}",
        layout="the Parquet file",
    )
