"""``read_recording``: a log file (CSV, Parquet, MAT v4/v5/v7.3) to a Recording.

Pipeline: :func:`~ampt_cli.io.detect.detect_format` (by content) -> a reader
(:mod:`csv_reader`, :mod:`parquet_reader`, :mod:`mat_reader`,
:mod:`hdf5_reader`) returning a :class:`~ampt_cli.io.table.Table` ->
:func:`~ampt_cli.io.columns.select_columns` (names or positions, finite
values) -> :mod:`checks` on the sampling -> :mod:`units` -> angle checks ->
saturation warnings.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..config.schema import EncoderSettings, LogSettings, SamplingSettings
from ..errors import InputError, LogError
from . import checks
from .columns import select_columns, wanted_columns
from .csv_reader import read_csv_table
from .detect import detect_format
from .hdf5_reader import read_hdf5_table
from .mat_reader import read_mat_table
from .parquet_reader import read_parquet_table
from .table import Table
from .units import angle_to_rad, check_units

__all__ = ["Recording", "read_recording"]


@dataclass(frozen=True, eq=False)
class Recording:
    """A checked recording, in SI units.

    Attributes
    ----------
    path : str
        The file, as given.
    time : (N,) float64
        Seconds, strictly increasing (as logged: no offset removed).
    q : (N, n_joints) float64
        Joint angles in rad (converted from ``log.angle_unit``, counters
        unwrapped), columns in the order of ``log.joints``.
    tau : (N, n_torques) float64
        Joint torques in N·m, columns in the order of ``log.torques``.
    period : float
        Median sample period (s).
    warnings : tuple of str
        Problems that do not stop the analysis (saturated torque).
    format : str
        The reader used: ``"csv"``, ``"parquet"``, ``"mat4"``, ``"mat5"``,
        ``"mat73"`` or ``"hdf5"``.

    The arrays are read-only.  ``eq=False``: recordings compare by identity
    (array fields have no single truth value).
    """

    path: str
    time: np.ndarray
    q: np.ndarray
    tau: np.ndarray
    period: float
    warnings: tuple[str, ...] = ()
    format: str = ""


def _read_table(path: str | os.PathLike[str], source: str, fmt: str, n_signals: int, mat_var: str | None) -> Table:
    if fmt == "empty":
        raise LogError(f"{source}: the file is empty")
    if fmt == "parquet":
        return read_parquet_table(path, source)
    if fmt in ("mat73", "hdf5"):
        return read_hdf5_table(path, source, n_signals, mat_var)
    if fmt in ("mat4", "mat5"):
        return read_mat_table(path, source, int(fmt[-1]), n_signals, mat_var)
    return read_csv_table(path, source, utf16=fmt == "csv-utf16")


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    a.setflags(write=False)
    return a


def read_recording(
    path: str | os.PathLike[str],
    log: LogSettings,
    sampling: SamplingSettings,
    encoder: EncoderSettings,
    overrides: Mapping[str, object] | None = None,
    tau_max: float | None = None,
) -> Recording:
    """Read and check one recording.

    Parameters
    ----------
    path : path-like
        CSV, Parquet, MAT v4 / v5 / v7.3 or HDF5 file; the format is taken
        from the content, not the extension.
    log, sampling, encoder
        ``[log]``, ``[sampling]`` and ``[encoder]`` of the configuration.
    overrides : dict, optional
        ``{"time": name, "joints": [names], "torques": [names]}`` replace
        the names of ``log``; ``{"mat_var": name}`` picks the MAT variable.
    tau_max : float, optional
        Torque limit (N·m) for the saturation warning (none when omitted).

    Returns
    -------
    Recording

    Raises
    ------
    LogError
        One line naming the file and, when it applies, the row and column.
        Rows are numbered as they appear in the file: for a CSV the 1-based
        line, counting the header (and metadata / blank lines), so the first
        sample after a one-line header is ``row 2``; for Parquet the 1-based
        row (``row 1`` = first sample); for MAT files ``sample k`` (1-based).
    ConfigError
        Unknown ``log.angle_unit`` / ``log.torque_unit`` or bad counter settings.
    InputError
        Unknown or malformed ``overrides``.
    """
    source = os.fspath(path)
    source = source if isinstance(source, str) else os.fsdecode(source)
    check_units(log, encoder)
    wanted = wanted_columns(log, overrides)
    mat_var = (overrides or {}).get("mat_var")
    if mat_var is not None and not isinstance(mat_var, str):
        raise InputError(f"override mat_var: expected a variable name, got {mat_var!r}")
    if not os.path.isfile(path):
        what = "is a folder, not a recording file" if os.path.isdir(path) else "no such recording file"
        raise LogError(f"{source}: {what}")
    try:
        fmt = detect_format(path)
    except OSError as exc:  # unreadable: permissions, I/O error
        raise LogError(f"{source}: cannot read the file: {exc.strerror or exc}") from None
    n_signals = len(wanted.joints) + len(wanted.torques)
    table = _read_table(path, source, fmt, n_signals, mat_var)
    selected = select_columns(table, wanted)
    t = selected.time
    checks.check_count(t.size, log.min_samples, source)
    checks.check_time(t, source, table.row_label, selected.time_label)
    period = checks.check_period(t, sampling, source)
    checks.check_jitter(t, period, sampling.jitter_tolerance, source, table.row_label)
    nj = len(wanted.joints)
    joint_labels = selected.labels[:nj]
    q = [
        angle_to_rad(v, log, encoder, source, lab, table.row_label)
        for v, lab in zip(selected.signals[:nj], joint_labels)
    ]
    checks.check_angles(q, joint_labels, log.angle_unit, log.counter_bits, source, table.row_label)
    tau = list(selected.signals[nj:])
    warnings = checks.saturation_warnings(tau, wanted.torques, tau_max)
    n = t.size
    return Recording(
        path=source,
        time=_frozen(t),
        q=_frozen(np.column_stack(q) if q else np.empty((n, 0))),
        tau=_frozen(np.column_stack(tau) if tau else np.empty((n, 0))),
        period=period,
        warnings=tuple(warnings),
        format=fmt.replace("csv-utf16", "csv"),
    )
