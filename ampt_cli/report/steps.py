"""The per-step table, written in chunks as the run goes.

Rows are buffered and flushed every ``chunk`` rows through pyarrow's
``ParquetWriter`` (or appended to a CSV), so a long recording is tracked in
bounded memory; the file appears under its final name only when complete.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from ampt_cli.refused_imports import refused
from ampt_cli.report.atomic import atomic_path

__all__ = ["StepWriter", "STEP_COLUMNS", "BOX_COLUMNS", "step_columns", "box_columns", "read_steps", "read_boxes"]

def step_columns(names: tuple[str, ...] = ("x", "y")) -> dict[str, pa.DataType]:
    """The per-step table's columns for a robot whose pose coordinates are ``names``.

    Per coordinate n: the hull of the union ``n_lo``/``n_hi``, of its velocity
    ``vn_lo``/``vn_hi``, and the same for the whole set of sub-boxes before
    the union was taken (``nw``, ``vnw``); then the widths, efficiencies and
    flags of the step.
    """
    cols: dict[str, pa.DataType] = {"step": pa.int64(), "time": pa.float64()}
    for w in ("", "w"):
        for p in ("", "v"):
            for n in names:
                cols[f"{p}{n}{w}_lo"] = pa.float64()
                cols[f"{p}{n}{w}_hi"] = pa.float64()
    cols.update({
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
        "boxes": pa.int32(),  # boxes of the union after the step (the columns above are their hull)
        "refuted": pa.int32(),  # boxes refuted during the step
    })
    return cols


def box_columns(names: tuple[str, ...] = ("x", "y")) -> dict[str, pa.DataType]:
    """``union.<fmt>``'s columns: one row per box of the union after each step (set tracking)."""
    cols: dict[str, pa.DataType] = {"step": pa.int64(), "time": pa.float64(), "box": pa.int32(), "mode": pa.int8()}
    for p in ("", "v"):
        for n in names:
            cols[f"{p}{n}_lo"] = pa.float64()
            cols[f"{p}{n}_hi"] = pa.float64()
    return cols


STEP_COLUMNS = step_columns()
"""The five-bar's per-step columns (pose x, y)."""
_SCHEMA = pa.schema(list(STEP_COLUMNS.items()))

BOX_COLUMNS = box_columns()
"""The five-bar's ``union.<fmt>`` columns."""
_BOX_SCHEMA = pa.schema(list(BOX_COLUMNS.items()))


def _arrow_without_pandas() -> None:
    """Keep pyarrow from importing pandas (0.3-0.6 s of a cold ``ampt track``) to build our tables.

    pyarrow tries ``import pandas`` the first time it builds an array, to
    recognise pandas objects among its inputs; ours are lists of floats.  Its
    shim records an import that failed and tries again only where pandas is
    required (``to_pandas``), so one array built while ``pandas`` cannot be
    imported is enough.  Nothing is done when pandas is loaded already.
    """
    with refused("pandas", "to build ampt's tables"):
        pa.array([0.0])


class _Restart(Exception):
    """Closes a table as an interrupted one would be closed: its temporary file goes (``StepWriter.restart``)."""


class _TableWriter:
    """One table written in chunks to a temporary name, renamed when complete."""

    def __init__(self, path: Path, fmt: str, schema: pa.Schema, chunk: int):
        _arrow_without_pandas()
        self.path, self.fmt, self.schema, self.chunk = path, fmt, schema, chunk
        self._rows: list[dict] = []
        self._ctx = atomic_path(path)
        tmp = self._ctx.__enter__()
        if fmt == "parquet":
            self._writer = pq.ParquetWriter(tmp, schema)
        else:
            self._writer = pacsv.CSVWriter(str(tmp), schema)

    def add(self, rows: list[dict]) -> None:
        self._rows.extend(rows)
        if len(self._rows) >= self.chunk:
            self.flush()

    def flush(self) -> None:
        if self._rows:
            self._writer.write_table(pa.Table.from_pylist(self._rows, schema=self.schema))
            self._rows = []

    def close(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None:
                self.flush()
        finally:
            self._writer.close()
        return bool(self._ctx.__exit__(exc_type, exc, tb))


class StepWriter:
    """Context manager: ``with StepWriter(path, "parquet") as w: w.add(rows)``.

    With ``boxes_path`` the boxes of the union that rows carry under
    ``_boxes`` (``track_batch(keep_boxes=True)``) go to that table, one row
    per box (:data:`BOX_COLUMNS`).
    """

    def __init__(self, path: str | os.PathLike[str], fmt: str = "parquet", chunk: int = 4096,
                 boxes_path: str | os.PathLike[str] | None = None, pose_names: tuple[str, ...] = ("x", "y")):
        if fmt not in ("parquet", "csv"):
            raise ValueError(f"unknown table format {fmt!r}")
        self._schema = pa.schema(list(step_columns(tuple(pose_names)).items()))
        self._box_schema = pa.schema(list(box_columns(tuple(pose_names)).items()))
        self._box_values = tuple(self._box_schema.names)[4:]  # after step, time, box, mode
        self.path = Path(path)
        self.boxes_path = Path(boxes_path) if boxes_path is not None else None
        self.fmt = fmt
        self.chunk = chunk
        self._steps: _TableWriter | None = None
        self._boxes: _TableWriter | None = None

    def __enter__(self) -> "StepWriter":
        self._steps = _TableWriter(self.path, self.fmt, self._schema, self.chunk)
        if self.boxes_path is not None:
            try:
                self._boxes = _TableWriter(self.boxes_path, self.fmt, self._box_schema, self.chunk)
            except BaseException:
                self._steps.close(*sys.exc_info())
                raise
        return self

    def add(self, rows: list[dict]) -> None:
        self._steps.add(rows)
        if self._boxes is not None:
            self._boxes.add([
                {"step": row["step"], "time": row["time"], "box": i, **dict(zip(("mode", *self._box_values), b))}
                for row in rows for i, b in enumerate(row.get("_boxes", ()))
            ])

    def restart(self) -> None:
        """Drop every row added so far (a run tracked again, ``tracker/refine.py``): the tables start anew."""
        dropped = _Restart("rows dropped for a run tracked again")
        for table in (self._steps, self._boxes):
            if table is not None:
                table.close(_Restart, dropped, None)  # an exit with an error: the temporary file is removed
        self.__enter__()

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if self._boxes is not None:
                self._boxes.close(exc_type, exc, tb)
        except BaseException:
            self._steps.close(*sys.exc_info())
            raise
        return self._steps.close(exc_type, exc, tb)


def _csv_types(path: Path, known: dict[str, pa.DataType]) -> dict[str, pa.DataType]:
    """Column types of a written CSV table: the known ones, and float64 for any pose bound (``*_lo``, ``*_hi``)."""
    with open(path, encoding="utf-8") as f:
        header = [h.strip().strip('"') for h in f.readline().strip().split(",")]
    return {h: known.get(h, pa.float64() if h.endswith(("_lo", "_hi")) else None) for h in header
            if h in known or h.endswith(("_lo", "_hi"))}


def read_steps(path: str | os.PathLike[str], columns: list[str] | None = None, schema: pa.Schema = _SCHEMA) -> dict:
    """A written step table as ``{column: ndarray}`` (Parquet or CSV by suffix; any robot's pose columns)."""
    path = Path(path)
    if path.suffix == ".csv":
        types = _csv_types(path, dict(zip(schema.names, schema.types)))
        table = pacsv.read_csv(path, convert_options=pacsv.ConvertOptions(column_types=types))
        if columns:
            table = table.select(columns)
    else:
        table = pq.read_table(path, columns=columns)
    return {name: table.column(name).to_numpy(zero_copy_only=False) for name in table.column_names}


def read_boxes(path: str | os.PathLike[str]) -> dict:
    """A written boxes table (:data:`BOX_COLUMNS`) as ``{column: ndarray}``."""
    return read_steps(path, schema=_BOX_SCHEMA)

