"""``read_recording``: a log file (CSV, Parquet, MAT v4/v5/v7.3) to a Recording.

Pipeline: :func:`~ampt_cli.io.detect.detect_format` (by content) -> a reader
(:mod:`csv_reader`, after :mod:`compressed` for a compressed CSV,
:mod:`parquet_reader`, :mod:`mat_reader`, :mod:`hdf5_reader`) returning a
:class:`~ampt_cli.io.table.Table` -> :func:`~ampt_cli.io.columns.select_columns`
(names or positions, finite values) -> :mod:`logged_units` (a units row) ->
:mod:`checks` on the sampling (gaps) -> :mod:`units` (joints to rad or m) ->
joint checks (range, speed) -> warnings.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..config.schema import EncoderSettings, LogSettings, SamplingSettings
from ..errors import InputError, LogError
from . import checks
from .columns import Wanted, select_columns, wanted_columns
from .compressed import decompress
from .csv_reader import read_csv_table
from .detect import COMPRESSED, detect_format, inner_format
from .table import Table
from .logged_units import apply_logged_units
from .units import check_units, joint_to_si, joint_unit, si_unit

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
        Joint angles in rad (revolute joints, converted from
        ``log.angle_unit``) or joint positions in m (prismatic joints, from
        ``log.length_unit``), counters unwrapped, columns in the order of
        ``log.joints``.
    tau : (N, n_torques) float64
        Actuator torques in N·m (revolute) or forces in N (prismatic),
        columns in the order of ``log.torques``.
    period : float
        Median sample period (s).
    warnings : tuple of str
        Problems that do not stop the analysis: saturated effort, columns
        taken by position, units converted from a units row, dropped samples.
    format : str
        The reader used: ``"csv"``, ``"parquet"``, ``"mat4"``, ``"mat5"``,
        ``"mat73"`` or ``"hdf5"``; a compressed CSV is ``"csv+gzip"``,
        ``"csv+bz2"``, ``"csv+xz"`` or ``"csv+zip"``.
    gaps : tuple of (int, int)
        Accepted gaps (``sampling.max_gap``): ``(i, n)`` for n samples missing
        before the 0-based sample i.  The joint domains widen around them
        (:mod:`ampt_cli.joints.gaps`).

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
    gaps: tuple[tuple[int, int], ...] = ()


def _read_table(
    path: str | os.PathLike[str], source: str, fmt: str, wanted: Wanted, mat_var: str | None, log: LogSettings
) -> Table:
    n_signals = len(wanted.joints) + len(wanted.torques)
    if fmt == "empty":
        raise LogError(f"{source}: the file is empty")
    if fmt in COMPRESSED:
        data, inner_source = decompress(path, source, fmt)
        inner = inner_format(data)
        if inner not in ("csv", "csv-utf16"):
            raise LogError(
                f"{inner_source}: the {fmt} file holds a {inner} file, not a CSV "
                "(expected a compressed CSV: decompress it and track the file itself)"
            )
        if not data.strip():
            raise LogError(f"{inner_source}: the file is empty")
        return read_csv_table(None, inner_source, utf16=inner == "csv-utf16", header=log.header, data=data)
    if fmt == "parquet":
        from .parquet_reader import read_parquet_table  # pyarrow.parquet: for Parquet files only

        return read_parquet_table(path, source)
    if fmt in ("mat73", "hdf5"):
        from .hdf5_reader import read_hdf5_table  # h5py: for MAT v7.3 files only

        return read_hdf5_table(path, source, n_signals, mat_var, wanted.names, log.yout_columns)
    if fmt in ("mat4", "mat5"):
        from .mat_reader import read_mat_table  # scipy: imported for MAT files only

        return read_mat_table(path, source, int(fmt[-1]), n_signals, mat_var, wanted.names, log.yout_columns)
    return read_csv_table(path, source, utf16=fmt == "csv-utf16", header=log.header)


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
        CSV (plain, or compressed: gzip, bzip2, xz, a zip holding one CSV),
        Parquet, MAT v4 / v5 / v7.3 or HDF5 file; the format is taken from
        the content, not the extension (layouts: docs/log-formats.md).
    log, sampling, encoder
        ``[log]``, ``[sampling]`` and ``[encoder]`` of the configuration.
    overrides : dict, optional
        ``{"time": name, "joints": [names], "torques": [names]}`` replace
        the names of ``log``; ``{"mat_var": name}`` picks the MAT variable
        (over ``log.mat_var``).
    tau_max : float, optional
        Effort limit (N·m, or N for prismatic actuators) for the saturation
        warning (none when omitted).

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
        Unknown ``log.angle_unit`` / ``log.length_unit`` / ``log.torque_unit``
        (for the joint kind) or bad counter settings.
    InputError
        Unknown or malformed ``overrides``.
    """
    source = os.fspath(path)
    source = source if isinstance(source, str) else os.fsdecode(source)
    check_units(log, encoder)
    wanted = wanted_columns(log, overrides)
    mat_var = (overrides or {}).get("mat_var", log.mat_var)
    if mat_var is not None and not isinstance(mat_var, str):
        raise InputError(f"override mat_var: expected a variable name, got {mat_var!r}")
    if not os.path.isfile(path):
        what = "is a folder, expected a recording file (.csv, .parquet, .mat)" if os.path.isdir(path) else "no such recording file"
        raise LogError(f"{source}: {what}")
    try:
        fmt = detect_format(path)
    except OSError as exc:  # unreadable: permissions, I/O error
        raise LogError(f"{source}: cannot read the file: {exc.strerror or exc}") from None
    table = _read_table(path, source, fmt, wanted, mat_var, log)
    source = table.source  # "logs.zip (run.csv)" for a zip member
    selected = select_columns(table, wanted)
    nj = len(wanted.joints)
    t, converted, warnings = apply_logged_units(
        table.units, selected.time_index, selected.indices, selected.time, selected.signals, selected.labels,
        selected.time_label, nj, log, source,
    )
    checks.check_count(t.size, log.min_samples, source)
    checks.check_time(t, source, table.row_label, selected.time_label)
    period = checks.check_period(t, sampling, source)
    gaps = checks.find_gaps(t, period, sampling.jitter_tolerance, sampling.max_gap, source, table.row_label)
    joint_labels = selected.labels[:nj]
    q = [
        c.values.astype(np.float64, copy=True) if c.in_si else joint_to_si(c.values, log, encoder, source, lab, table.row_label)
        for c, lab in zip(converted[:nj], joint_labels)
    ]
    units = [si_unit(log) if c.in_si else joint_unit(log) for c in converted[:nj]]
    checks.check_joints(q, joint_labels, units, log.counter_bits, source, table.row_label, t, log.max_joint_speed,
                        log.joint_kind)
    tau = [c.values for c in converted[nj:]]
    checks.check_efforts(tau, selected.labels[nj:], source, table.row_label, log.joint_kind)
    if selected.by_position:
        warnings.insert(0, f"columns taken by position: {', '.join(wanted.names)}")
    gap_line = checks.gap_warning(gaps, t, table.row_label, sampling.max_gap)
    if gap_line is not None:
        warnings.append(gap_line)
    warnings += checks.saturation_warnings(tau, wanted.torques, tau_max, log.joint_kind)
    if table.notes:  # a cut-off last line, dropped: said on stderr too (every verb)
        import warnings as _warnings

        from ..errors import AmptWarning

        for note in table.notes:
            _warnings.warn(note, AmptWarning, stacklevel=2)
        warnings = [*table.notes, *warnings]
    n = t.size
    return Recording(
        path=os.fsdecode(os.fspath(path)),
        time=_frozen(t),
        q=_frozen(np.column_stack(q) if q else np.empty((n, 0))),
        tau=_frozen(np.column_stack(tau) if tau else np.empty((n, 0))),
        period=period,
        warnings=tuple(warnings),
        format=f"csv+{fmt}" if fmt in COMPRESSED else fmt.replace("csv-utf16", "csv"),
        gaps=gaps,
    )
