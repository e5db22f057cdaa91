"""Fuzzing the readers: whatever the bytes, read_recording returns or raises LogError.

Random files (with and without a format's magic bytes) and mutations of
valid CSV, Parquet and MAT files (byte flips, truncation, line deletion, cell
replacement).  Any other exception is a bug.
"""

from __future__ import annotations

import os
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import io_fixtures as fx
from ampt_cli.config.schema import LogSettings
from ampt_cli.errors import LogError
from ampt_cli.io import Recording, read_recording
from ampt_cli.io.detect import HDF5_SIGNATURE

N_ROWS = 40
LOG = LogSettings(min_samples=5)
FUZZ = settings(
    max_examples=int(os.environ.get("AMPT_FUZZ_EXAMPLES", "150")),  # raise it for a long run
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module")
def valid(workdir):
    data = fx.samples(N_ROWS)
    structure = {"time": data[:, 0], "signals": {"values": data[:, 1:], "label": "q1,q2,tau1,tau2"}}
    return {
        "csv": fx.write_csv(workdir / "valid.csv", data).read_bytes(),
        "parquet": fx.write_parquet(workdir / "valid.parquet", data).read_bytes(),
        "mat5": fx.write_mat(workdir / "valid5.mat", {"data": data.T}).read_bytes(),
        "mat4": fx.write_mat(workdir / "valid4.mat", {"data": data.T}, fmt="4").read_bytes(),
        "mat5s": fx.write_mat(workdir / "valid5s.mat", {"simout": structure}).read_bytes(),
    }


def check(path) -> None:
    """The property: a sound Recording, or a one-line LogError naming the file."""
    try:
        rec = read_recording(path, LOG, fx.SAMPLING, fx.ENCODER, tau_max=0.5)
    except LogError as err:
        text = str(err)
        assert "\n" not in text and text.startswith(str(path))
        return
    assert isinstance(rec, Recording)
    n = rec.time.size
    assert n >= LOG.min_samples
    assert rec.q.shape == (n, 2) and rec.tau.shape == (n, 2)
    assert np.all(np.diff(rec.time) > 0)
    assert np.isfinite(rec.q).all() and np.isfinite(rec.tau).all()


def write(workdir, name: str, data: bytes):
    path = workdir / name
    path.write_bytes(data)
    return path


_SUFFIX = st.sampled_from(["f.csv", "f.parquet", "f.mat", "f"])

_PREFIX = st.sampled_from(
    [
        b"",
        b"PAR1",
        b"MATLAB 5.0 MAT-file, Platform: GLNXA64".ljust(124, b" ") + b"\x00\x01IM",
        b"MATLAB 7.3 MAT-file".ljust(512, b"\x00"),
        HDF5_SIGNATURE,
        struct.pack("<5i", 0, 5, 40, 0, 5) + b"data\x00",  # MAT v4 header, random payload
        b"time,q1,q2,tau1,tau2\n",
    ]
)


@FUZZ
@given(prefix=_PREFIX, body=st.binary(max_size=1500), suffix=_SUFFIX, par1_end=st.booleans())
def test_random_bytes(workdir, prefix, body, suffix, par1_end):
    data = prefix + body + (b"PAR1" if par1_end and prefix == b"PAR1" else b"")
    check(write(workdir, suffix, data))


def _flip(data: bytes, flips: list[tuple[int, int]]) -> bytes:
    out = bytearray(data)
    for pos, byte in flips:
        out[pos % len(out)] = byte
    return bytes(out)


_FLIPS = st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), min_size=1, max_size=8)


@FUZZ
@given(kind=st.sampled_from(["csv", "parquet", "mat5", "mat4", "mat5s"]), flips=_FLIPS, name=_SUFFIX)
def test_byte_flips(workdir, valid, kind, flips, name):
    check(write(workdir, name, _flip(valid[kind], flips)))


@FUZZ
@given(kind=st.sampled_from(["csv", "parquet", "mat5", "mat4", "mat5s"]), cut=st.floats(0, 1))
def test_truncation(workdir, valid, kind, cut):
    data = valid[kind]
    check(write(workdir, "f." + kind[:3], data[: int(cut * len(data))]))


_CELLS = st.one_of(
    st.sampled_from(
        ["", "nan", "inf", "-inf", "abc", "1e999", "-0", "0x10", "１２", '"', ",", ";", "\t", "  ", "1,5"]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.text(max_size=6),
)


@FUZZ
@given(
    deletions=st.lists(st.integers(0, N_ROWS), max_size=5),
    replacements=st.lists(st.tuples(st.integers(0, N_ROWS), st.integers(0, 5), _CELLS), max_size=5),
    duplicate=st.lists(st.integers(0, N_ROWS), max_size=3),
)
def test_csv_line_and_cell_mutations(workdir, valid, deletions, replacements, duplicate):
    rows = valid["csv"].decode().splitlines()
    for i in duplicate:
        rows.insert(i % len(rows), rows[i % len(rows)])
    for i in sorted(set(deletions), reverse=True):
        if rows:
            del rows[i % len(rows)]
    for i, j, text in replacements:
        if rows:
            cells = rows[i % len(rows)].split(",")
            cells[j % len(cells)] = text
            rows[i % len(rows)] = ",".join(cells)
    check(write(workdir, "f.csv", ("\n".join(rows) + "\n").encode("utf-8", "surrogatepass")))


@FUZZ
@given(
    replacements=st.lists(st.tuples(st.integers(0, N_ROWS), st.integers(0, 5), _CELLS), max_size=4),
    deletions=st.lists(st.integers(0, N_ROWS), max_size=3),
    sep=st.sampled_from([",", ";", "\t"]),
)
def test_csv_fast_path_agrees_with_exact_path(valid, replacements, deletions, sep):
    from ampt_cli.io.csv_reader import _exact_table, _fast_table

    rows = [r.replace(",", sep) for r in valid["csv"].decode().splitlines()]
    for i in sorted(set(deletions), reverse=True):
        del rows[i % len(rows)]
    for i, j, text in replacements:
        cells = rows[i % len(rows)].split(sep)
        cells[j % len(cells)] = text
        rows[i % len(rows)] = sep.join(cells)
    text = "\n".join(rows) + "\n"
    dc = sep == ";"
    fast = _fast_table(text, "f.csv", sep, dc)
    if fast is None:
        return
    exact = _exact_table(text, "f.csv", sep, dc)
    assert (fast.names, fast.n_rows, fast.n_columns) == (exact.names, exact.n_rows, exact.n_columns)
    for j in range(fast.n_columns):
        a, b = fast.column(j), exact.column(j)
        assert b.problem is None
        np.testing.assert_array_equal(a.values, b.values)
    assert [fast.row_label(i) for i in range(fast.n_rows)] == [exact.row_label(i) for i in range(exact.n_rows)]
