"""The per-step table, written in chunks as the run goes.

Rows are buffered and flushed every ``chunk`` rows through pyarrow's
``ParquetWriter`` (or appended to a CSV), so a long recording is tracked in
bounded memory; the file appears under its final name only when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ampt_cli.report.atomic import atomic_path

__all__ = ["StepWriter", "STEP_COLUMNS", "read_steps"]

STEP_COLUMNS = {
    "step": pa.int64(),
    "time": pa.float64(),
    "x_lo": pa.float64(),
    "x_hi": pa.float64(),
    "y_lo": pa.float64(),
    "y_hi": pa.float64(),
    "vx_lo": pa.float64(),
    "vx_hi": pa.float64(),
    "vy_lo": pa.float64(),
    "vy_hi": pa.float64(),
    "xw_lo": pa.float64(),
    "xw_hi": pa.float64(),
    "yw_lo": pa.float64(),
    "yw_hi": pa.float64(),
    "vxw_lo": pa.float64(),
    "vxw_hi": pa.float64(),
    "vyw_lo": pa.float64(),
    "vyw_hi": pa.float64(),
    "pred_pose_width": pa.float64(),
    "pred_vel_width": pa.float64(),
    "pose_width": pa.float64(),
    "vel_width": pa.float64(),
    "pose_efficiency": pa.float64(),
    "vel_efficiency": pa.float64(),
    "mode": pa.int8(),
    "unique": pa.bool_(),
    "cells": pa.int32(),
    "near_type1": pa.bool_(),
    "flow_iterations": pa.int32(),
}
_SCHEMA = pa.schema(list(STEP_COLUMNS.items()))


class StepWriter:
    """Context manager: ``with StepWriter(path, "parquet") as w: w.add(rows)``."""

    def __init__(self, path: str | os.PathLike[str], fmt: str = "parquet", chunk: int = 4096):
        if fmt not in ("parquet", "csv"):
            raise ValueError(f"unknown table format {fmt!r}")
        self.path = Path(path)
        self.fmt = fmt
        self.chunk = chunk
        self._rows: list[dict] = []
        self._ctx = None
        self._writer = None

    def __enter__(self) -> "StepWriter":
        self._ctx = atomic_path(self.path)
        tmp = self._ctx.__enter__()
        if self.fmt == "parquet":
            self._writer = pq.ParquetWriter(tmp, _SCHEMA)
        else:
            self._writer = pacsv.CSVWriter(str(tmp), _SCHEMA)
        return self

    def add(self, rows: list[dict]) -> None:
        self._rows.extend(rows)
        if len(self._rows) >= self.chunk:
            self._flush()

    def _flush(self) -> None:
        if self._rows:
            table = pa.Table.from_pylist(self._rows, schema=_SCHEMA)
            self._writer.write_table(table)
            self._rows = []

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None:
                self._flush()
        finally:
            self._writer.close()
        return bool(self._ctx.__exit__(exc_type, exc, tb))


def read_steps(path: str | os.PathLike[str], columns: list[str] | None = None) -> dict:
    """A written step table as ``{column: ndarray}`` (Parquet or CSV by suffix)."""
    path = Path(path)
    if path.suffix == ".csv":
        table = pacsv.read_csv(path, convert_options=pacsv.ConvertOptions(column_types=_SCHEMA))
        if columns:
            table = table.select(columns)
    else:
        table = pq.read_table(path, columns=columns)
    return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}

