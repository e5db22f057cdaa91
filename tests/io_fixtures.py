"""Writers of small recordings for the io tests (files go into ``tmp_path``).

The motion is smooth and synthetic: 250 Hz for 1 s,
``q1 = 0.3 sin(2 pi t)``, ``q2 = 0.3 sin(2 pi t + 0.5) + 0.2``,
``tau1 = 0.5 cos(2 pi t)``, ``tau2 = 0.5 cos(2 pi t + 0.5)``.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import scipy.io

from ampt_cli.config.schema import EncoderSettings, LogSettings, SamplingSettings

PERIOD = 0.004
N = 250
NAMES = ("time", "q1", "q2", "tau1", "tau2")

LOG = LogSettings()
SAMPLING = SamplingSettings(period=(PERIOD, PERIOD))
ENCODER = EncoderSettings(counts_per_rev=4096)


def motion(n: int = N, period: float = PERIOD) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t (n,), q (n, 2), tau (n, 2))`` of the synthetic motion."""
    t = np.arange(n) * period
    w = 2 * np.pi * t
    q = np.column_stack([0.3 * np.sin(w), 0.3 * np.sin(w + 0.5) + 0.2])
    tau = np.column_stack([0.5 * np.cos(w), 0.5 * np.cos(w + 0.5)])
    return t, q, tau


def samples(n: int = N) -> np.ndarray:
    """``(n, 5)``: time, q1, q2, tau1, tau2 (the To Workspace N x k layout)."""
    t, q, tau = motion(n)
    return np.column_stack([t, q, tau])


def _cell(x: float) -> str:
    return repr(float(x))


def write_text(path: Path, text: str, encoding: str = "utf-8") -> Path:
    path.write_text(text, encoding=encoding, newline="")
    return path


def csv_text(
    data: np.ndarray,
    header: tuple[str, ...] | None = NAMES,
    sep: str = ",",
    meta: tuple[str, ...] = (),
) -> str:
    """CSV text of ``data`` (rows of samples), exact floats (``repr``)."""
    lines = []
    if header is not None:
        lines.append(sep.join(header))
    lines += list(meta)
    lines += [sep.join(_cell(x) for x in row) for row in data]
    return "\n".join(lines) + "\n"


def write_csv(path: Path, data: np.ndarray | None = None, **kw) -> Path:
    return write_text(path, csv_text(samples() if data is None else data, **kw))


def write_sdi_csv(path: Path, time2: np.ndarray | None = None) -> Path:
    """SDI export: ``time,q1,q2,time,tau1,tau2`` and metadata rows."""
    t, q, tau = motion()
    t2 = t if time2 is None else time2
    data = np.column_stack([t, q, t2, tau])
    meta = (
        "Type,double,double,Type,double,double",
        "s,rad,rad,s,N*m,N*m",
        "linear,linear,linear,linear,zoh,zoh",
        ",model/q1,model/q2,,model/tau1,model/tau2",
    )
    return write_csv(path, data, header=("time", "q1", "q2", "time", "tau1", "tau2"), meta=meta)


def write_parquet(path: Path, data: np.ndarray | None = None, names: tuple[str, ...] = NAMES) -> Path:
    data = samples() if data is None else data
    table = pa.table({name: data[:, j] for j, name in enumerate(names)})
    pq.write_table(table, path)
    return path


def write_mat(path: Path, variables: dict, fmt: str = "5") -> Path:
    """``scipy.io.savemat`` (v4 or v5), written to ``path`` whatever its suffix."""
    with open(path, "wb") as f:
        scipy.io.savemat(f, variables, format=fmt)
    return path


MAT73_HEADER = (
    b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Jan  6 10:00:00 2025 HDF5 schema 1.00 ."
)


def write_mat73(path: Path, variables: dict, objects: tuple[str, ...] = ()) -> Path:
    """A MAT v7.3 file as MATLAB writes it: 512-byte user block, HDF5 after.

    ``variables`` maps names to matrices in MATLAB orientation (stored
    transposed, as MATLAB does) or to dicts ``{"time": ..., "signals":
    {"values": ..., "label": str}}`` (structure with time).  ``objects``
    names fake Simulink timeseries objects (MCOS placeholders).
    """
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, value in variables.items():
            if isinstance(value, dict):
                g = f.create_group(name)
                g.attrs["MATLAB_class"] = np.bytes_(b"struct")
                ds = g.create_dataset("time", data=np.asarray(value["time"], float).reshape(-1, 1).T)
                ds.attrs["MATLAB_class"] = np.bytes_(b"double")
                s = g.create_group("signals")
                s.attrs["MATLAB_class"] = np.bytes_(b"struct")
                ds = s.create_dataset("values", data=np.asarray(value["signals"]["values"], float).T)
                ds.attrs["MATLAB_class"] = np.bytes_(b"double")
                if "label" in value["signals"]:
                    chars = np.array([ord(c) for c in value["signals"]["label"]], dtype=np.uint16)
                    ds = s.create_dataset("label", data=chars.reshape(-1, 1))
                    ds.attrs["MATLAB_class"] = np.bytes_(b"char")
            else:
                ds = f.create_dataset(name, data=np.asarray(value).T)
                ds.attrs["MATLAB_class"] = np.bytes_(b"double")
        for name in objects:
            ds = f.create_dataset(name, data=np.array([[3707764736, 2, 1, 1, 1, 1]], dtype=np.uint32))
            ds.attrs["MATLAB_class"] = np.bytes_(b"timeseries")
            ds.attrs["MATLAB_object_decode"] = np.int32(3)
        if objects:
            f.create_group("#subsystem#")
    header = MAT73_HEADER.ljust(116, b" ") + b"\x00" * 8 + b"\x00\x02" + b"IM"
    with open(path, "r+b") as f:
        f.write(header.ljust(512, b"\x00"))
    return path
