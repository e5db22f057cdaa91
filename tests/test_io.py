"""Reading recordings (ampt_cli.io): every format read back equal, every bad input named."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from scipy.io.matlab import MatlabObject, MatlabOpaque

import io_fixtures as fx
from ampt_cli.config.schema import EncoderSettings, LogSettings, SamplingSettings
from ampt_cli.errors import ConfigError, InputError, LogError
from ampt_cli.io import Recording, detect_format, read_recording, unwrap_counts
from ampt_cli.io.mat_reader import classify_variable

T, Q, TAU = fx.motion()


def read(path, log=fx.LOG, sampling=fx.SAMPLING, encoder=fx.ENCODER, **kw) -> Recording:
    return read_recording(path, log, sampling, encoder, **kw)


POSITION = "columns taken by position: time, q1, q2, tau1, tau2"
HEADERLESS = LogSettings(header=False)


def assert_motion(rec: Recording, t=T, q=Q, tau=TAU, by_position: bool = False) -> None:
    np.testing.assert_array_equal(rec.time, t)
    np.testing.assert_array_equal(rec.q, q)
    np.testing.assert_array_equal(rec.tau, tau)
    assert rec.q.dtype == np.float64 and rec.q.shape == (t.size, 2)
    assert rec.period == pytest.approx(fx.PERIOD, rel=1e-9)
    assert rec.warnings == ((POSITION,) if by_position else ())


def error(path, **kw) -> str:
    with pytest.raises(LogError) as info:
        read(path, **kw)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(str(path) + ":")
    return text


def lines(path) -> list[str]:
    return path.read_text().splitlines()


def put_lines(path, rows: list[str]):
    path.write_text("\n".join(rows) + "\n")
    return path


# --------------------------------------------------------------------- formats


def test_csv_with_header(tmp_path):
    rec = read(fx.write_csv(tmp_path / "run.csv"))
    assert_motion(rec)
    assert rec.path == str(tmp_path / "run.csv") and rec.format == "csv"


def test_csv_columns_in_any_order_with_extras(tmp_path):
    data = fx.samples()
    extra = np.full((fx.N, 1), 7.0)
    order = [3, 0, 4, 2, 1]
    table = np.column_stack([data[:, order], extra])
    names = tuple(fx.NAMES[j] for j in order) + ("current",)
    assert_motion(read(fx.write_csv(tmp_path / "run.csv", table, header=names)))


def test_csv_names_match_ignoring_case_and_spaces(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", header=("Time", " Q1", "q2 ", "TAU1", "tau2"))
    assert_motion(read(path))


def test_csv_without_header_is_time_joints_torques(tmp_path):
    assert_motion(read(fx.write_csv(tmp_path / "run.csv", header=None), log=HEADERLESS), by_position=True)


def test_csv_without_header_extra_columns_ignored(tmp_path):
    data = np.column_stack([fx.samples(), np.ones(fx.N)])
    assert_motion(read(fx.write_csv(tmp_path / "run.csv", data, header=None), log=HEADERLESS), by_position=True)


def test_sdi_csv_with_metadata_rows_and_two_time_columns(tmp_path):
    assert_motion(read(fx.write_sdi_csv(tmp_path / "sdi.csv")))


def test_csv_semicolon_decimal_comma(tmp_path):
    text = fx.csv_text(fx.samples(), sep=";").replace(".", ",")
    rec = read(fx.write_text(tmp_path / "run.csv", text))
    assert_motion(rec)


def test_csv_tab_separated_utf16(tmp_path):
    text = fx.csv_text(fx.samples(), sep="\t")
    assert_motion(read(fx.write_text(tmp_path / "run.csv", text, encoding="utf-16")))


def test_csv_latin1_units_row(tmp_path):
    """A Latin-1 export whose units row says degrees: decoded, and the angles converted (with a warning)."""
    data = fx.samples()
    data[:, 1:3] = np.rad2deg(data[:, 1:3])
    text = fx.csv_text(data, meta=("s,°,°,N*m,N*m",))
    path = tmp_path / "run.csv"
    path.write_bytes(text.encode("latin-1"))
    rec = read(path)
    np.testing.assert_allclose(rec.q, Q, rtol=1e-15, atol=1e-16)
    assert rec.warnings == (
        "column 'q1' is in ° (units row), log.angle_unit is rad: converted to rad",
        "column 'q2' is in ° (units row), log.angle_unit is rad: converted to rad",
    )


def test_csv_blank_lines_and_crlf(tmp_path):
    text = fx.csv_text(fx.samples()).replace("\n", "\r\n")
    text = text.replace("\r\n", "\r\n\r\n", 3)
    assert_motion(read(fx.write_text(tmp_path / "run.csv", text)))


def test_parquet(tmp_path):
    rec = read(fx.write_parquet(tmp_path / "run.parquet"))
    assert_motion(rec)
    assert rec.format == "parquet"


def test_parquet_int_and_text_columns(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    counts = np.round(Q / (2 * np.pi) * 4096).astype(np.int32)
    table = pa.table(
        {"time": [repr(float(x)) for x in T], "q1": counts[:, 0], "q2": counts[:, 1],
         "tau1": TAU[:, 0], "tau2": TAU[:, 1]}
    )
    pq.write_table(table, tmp_path / "run.parquet")
    rec = read(tmp_path / "run.parquet", log=LogSettings(angle_unit="counts"))
    np.testing.assert_array_equal(rec.time, T)
    np.testing.assert_allclose(rec.q, counts * 2 * np.pi / 4096)


def test_mat_v4_quarc_matrix(tmp_path):
    path = fx.write_mat(tmp_path / "run.mat", {"data": fx.samples().T}, fmt="4")
    assert detect_format(path) == "mat4"
    assert_motion(read(path), by_position=True)


@pytest.mark.parametrize("layout", ["quarc", "workspace"])
def test_mat_v5_matrix_either_orientation(tmp_path, layout):
    m = fx.samples().T if layout == "quarc" else fx.samples()
    path = fx.write_mat(tmp_path / "run.mat", {"data": m})
    assert detect_format(path) == "mat5"
    assert_motion(read(path), by_position=True)


def test_mat_v5_compressed_structure_with_time(tmp_path):
    s = {"time": T[:, None], "signals": {"values": np.column_stack([Q, TAU]), "label": "", "dimensions": 4}}
    path = tmp_path / "run.mat"
    scipy.io.savemat(path, {"simout": s, "tout": T[:, None]}, do_compression=True)
    assert_motion(read(path), by_position=True)


def test_mat_v5_structure_labels_pick_columns_by_name(tmp_path):
    signals = np.array(
        [{"values": TAU[:, 1], "label": "tau2"}, {"values": Q[:, 0], "label": "q1"},
         {"values": TAU[:, 0], "label": "tau1"}, {"values": Q[:, 1], "label": "q2"}],
        dtype=object,
    ).reshape(1, 4)
    path = fx.write_mat(tmp_path / "run.mat", {"logs": {"time": T, "signals": signals}})
    assert_motion(read(path))


def test_mat_v5_structure_without_time(tmp_path):
    s = {"time": np.zeros((0, 0)), "signals": {"values": np.column_stack([Q, TAU])}}
    text = error(fx.write_mat(tmp_path / "run.mat", {"simout": s}))
    assert "'simout'" in text and '"Structure with time"' in text


@pytest.mark.parametrize("layout", ["quarc", "workspace"])
def test_mat_v73_via_h5py(tmp_path, layout):
    m = fx.samples().T if layout == "quarc" else fx.samples()
    path = fx.write_mat73(tmp_path / "run.mat", {"data": m})
    assert path.read_bytes()[:19] == b"MATLAB 7.3 MAT-file"
    assert scipy.io.matlab.matfile_version(str(path)) == (2, 0)
    rec = read(path)
    assert_motion(rec, by_position=True)
    assert rec.format == "mat73"


def test_mat_v73_structure_with_labels(tmp_path):
    s = {"time": T, "signals": {"values": np.column_stack([TAU, Q]), "label": "tau1,tau2,q1,q2"}}
    assert_motion(read(fx.write_mat73(tmp_path / "run.mat", {"simout": s})))


def test_mat_orientation_short_log_prefers_longer_time_axis(tmp_path):
    m = fx.samples(12).T  # 5 x 12: first column (t0, q1, q2, tau1, tau2) may also increase
    m[:, 0] = [0.0, 0.1, 0.2, 0.3, 0.4]
    t, q, tau = fx.motion(12)
    q[0], tau[0] = [0.1, 0.2], [0.3, 0.4]
    assert_motion(read(fx.write_mat(tmp_path / "run.mat", {"data": m})), t, q, tau, by_position=True)


def test_mat_picks_the_variable_with_time(tmp_path):
    variables = {"gains": np.array([[1.0, 3.0], [2.0, 0.5]]), "data": fx.samples().T, "name": "run 7"}
    assert_motion(read(fx.write_mat(tmp_path / "run.mat", variables)), by_position=True)


def test_mat_several_logs_need_mat_var(tmp_path):
    path = fx.write_mat(tmp_path / "run.mat", {"a": fx.samples().T, "b": fx.samples()})
    text = error(path)
    assert "several variables could be the log (a, b): name one with log.mat_var (--var NAME)" in text
    assert_motion(read(path, overrides={"mat_var": "b"}), by_position=True)
    assert_motion(read(path, log=LogSettings(mat_var="a")), by_position=True)
    text = error(path, overrides={"mat_var": "c"})
    assert "variable 'c' not found (log.mat_var, --var); variables: a, b" in text


def test_mat_without_time_row_or_column(tmp_path):
    m = fx.samples().T[::-1]  # time is now the last row
    text = error(fx.write_mat(tmp_path / "run.mat", {"data": m}))
    assert "variable 'data' (5×250)" in text
    assert "no time row or column found (expected one strictly increasing row or column" in text


def test_mat_too_few_signals(tmp_path):
    text = error(fx.write_mat(tmp_path / "run.mat", {"data": fx.samples()[:, :3].T}))
    assert "matrix 'data' has 3 rows, expected at least 5: time, q1, q2, tau1, tau2" in text


def test_mat_v5_timeseries_object(tmp_path):
    st = np.zeros((1, 1), dtype=[("Time", "O"), ("Data", "O")])
    st[0, 0]["Time"], st[0, 0]["Data"] = T, Q
    path = fx.write_mat(tmp_path / "run.mat", {"ts": MatlabObject(st, "timeseries")})
    text = error(path)
    assert "variable 'ts' is a MATLAB" in text
    assert 'To File block in "Array" format' in text and '"Structure with time"' in text


def test_mat_v5_opaque_object_is_rejected():
    opaque = MatlabOpaque(np.zeros((1,), dtype=[("s0", "O"), ("s1", "O"), ("s2", "O"), ("arr", "O")]))
    c = classify_variable("ts", opaque, "opaque")
    assert c.kind == "object" and c.samples is None


def test_mat_v73_timeseries_object(tmp_path):
    text = error(fx.write_mat73(tmp_path / "run.mat", {}, objects=("ts",)))
    assert "variable 'ts' is a MATLAB timeseries object" in text and '"Array"' in text


def test_mat_v73_object_beside_a_log_is_ignored(tmp_path):
    assert_motion(read(fx.write_mat73(tmp_path / "run.mat", {"data": fx.samples().T}, objects=("ts",))), by_position=True)


# ---------------------------------------------------------- content, not name


def test_parquet_named_csv_is_read_as_parquet(tmp_path):
    path = fx.write_parquet(tmp_path / "run.csv")
    assert detect_format(path) == "parquet"
    assert_motion(read(path))


def test_mat_named_csv_and_csv_named_mat(tmp_path):
    assert_motion(read(fx.write_mat(tmp_path / "run.csv", {"data": fx.samples().T})), by_position=True)
    assert_motion(read(fx.write_mat(tmp_path / "v4.csv", {"data": fx.samples().T}, fmt="4")), by_position=True)
    assert_motion(read(fx.write_csv(tmp_path / "run.mat")))


def test_binary_file_named_csv(tmp_path):
    path = tmp_path / "run.csv"
    path.write_bytes(bytes(range(256)) * 4)
    assert "not a text CSV file" in error(path)


def test_undecodable_file_named_csv(tmp_path):
    path = tmp_path / "run.csv"
    path.write_bytes(b"time,q1\x01\xff\xfe,q2\n1,2,3\n")
    assert "not a text CSV file" in error(path)


def test_truncated_parquet(tmp_path):
    path = fx.write_parquet(tmp_path / "run.parquet")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    text = error(path)
    assert "truncated or corrupt Parquet file" in text


def test_corrupt_parquet_footer(tmp_path):
    path = fx.write_parquet(tmp_path / "run.parquet")
    data = bytearray(path.read_bytes())
    data[-40:-8] = b"\xff" * 32
    path.write_bytes(bytes(data))
    assert "truncated or corrupt Parquet file" in error(path)


def test_unreadable_mat(tmp_path):
    path = fx.write_mat(tmp_path / "run.mat", {"data": fx.samples().T})
    path.write_bytes(path.read_bytes()[:300])
    assert "unreadable MAT v5 file" in error(path)


# ------------------------------------------------------------- column mapping


def test_missing_column_names_config_key_and_available(tmp_path):
    data = fx.samples()[:, [0, 1, 3, 4]]
    path = fx.write_csv(tmp_path / "run.csv", data, header=("time", "q1", "tau1", "tau2"))
    assert error(path) == f"{path}: column 'q2' not found (log.joints[1]); available: time, q1, tau1, tau2"


def test_missing_time_column(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", header=("t", "q1", "q2", "tau1", "tau2"))
    assert "column 'time' not found (log.time); available: t, q1" in error(path)
    assert_motion(read(path, overrides={"time": "t"}))


def test_overrides_replace_names(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", header=("t", "a", "b", "c", "d"))
    rec = read(path, overrides={"time": "t", "joints": ["a", "b"], "torques": ("c", "d")})
    assert_motion(rec)
    text = error(path, overrides={"time": "t", "joints": ["a", "x"], "torques": ("c", "d")})
    assert "column 'x' not found (override joints[1])" in text


def test_bad_overrides(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv")
    with pytest.raises(InputError, match="unknown override 'colour'"):
        read(path, overrides={"colour": "red"})
    with pytest.raises(InputError, match="3 names given, log.joints has 2"):
        read(path, overrides={"joints": ["a", "b", "c"]})


def test_duplicate_signal_column(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", header=("time", "q1", "q1", "tau1", "tau2"))
    assert "column 'q1' appears 2 times (log.joints[0])" in error(path)


def test_headerless_too_few_columns(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", fx.samples()[:, :4], header=None)
    text = error(path, log=HEADERLESS)
    assert "the header-less CSV has 4 columns, expected at least 5: time, q1, q2, tau1, tau2" in text


def test_sdi_time_columns_differ(tmp_path):
    t2 = T.copy()
    t2[40:] += 0.001
    text = error(fx.write_sdi_csv(tmp_path / "sdi.csv", time2=t2))
    assert "the signals are not sampled together" in text
    assert "row 46" in text  # header + 4 metadata rows + 41st sample


def test_unknown_units_are_config_errors(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv")
    with pytest.raises(ConfigError, match="log.angle_unit = 'grad'"):
        read(path, log=LogSettings(angle_unit="grad"))
    with pytest.raises(ConfigError, match="log.torque_unit"):
        read(path, log=LogSettings(torque_unit="mNm"))
    for unit in ("N*m", "N.m", "Nm"):
        assert_motion(read(path, log=LogSettings(torque_unit=unit)))


# ---------------------------------------------------------------- bad values


def test_non_numeric_text_names_row_column_and_text(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv")
    rows = lines(path)
    cells = rows[6].split(",")
    cells[2] = "oops"
    rows[6] = ",".join(cells)
    assert error(put_lines(path, rows)) == f"{path}: row 7, column 'q2': non-numeric text 'oops'"


def test_text_in_unused_column_is_ignored(tmp_path):
    data = fx.samples()
    path = fx.write_csv(tmp_path / "run.csv", np.column_stack([data, np.ones(fx.N)]), header=fx.NAMES + ("note",))
    rows = lines(path)
    rows[3] = rows[3].rsplit(",", 1)[0] + ",hello"
    assert_motion(read(put_lines(path, rows)))


def test_row_numbers_count_header_metadata_and_blank_lines(tmp_path):
    path = fx.write_sdi_csv(tmp_path / "sdi.csv")
    rows = lines(path)
    rows.insert(8, "")  # a blank line before the 4th sample
    cells = rows[10].split(",")
    cells[4] = "x"
    rows[10] = ",".join(cells)  # line 11 of the file
    assert error(put_lines(path, rows)).endswith("row 11, column 'tau1': non-numeric text 'x'")


def test_headerless_row_numbers_start_at_one(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", header=None)
    rows = lines(path)
    rows[0] = rows[0].replace(rows[0].split(",")[3], "nan", 1)
    text = error(put_lines(path, rows), log=HEADERLESS)
    assert text.endswith("row 1, column 4 (tau1): value is NaN")


@pytest.mark.parametrize(
    ("cell", "message"),
    [("nan", "value is NaN"), ("NaN", "value is NaN"), ("inf", "value is infinite (inf)"),
     ("-Infinity", "value is infinite (-inf)"), ("", "empty cell")],
)
def test_nan_inf_and_empty_cells(tmp_path, cell, message):
    path = fx.write_csv(tmp_path / "run.csv")
    rows = lines(path)
    cells = rows[20].split(",")
    cells[1] = cell
    rows[20] = ",".join(cells)
    assert error(put_lines(path, rows)) == f"{path}: row 21, column 'q1': {message}"


def test_earliest_bad_cell_is_reported(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv")
    rows = lines(path)
    rows[30] = rows[30].replace(rows[30].split(",")[1], "a", 1)
    c = rows[10].split(",")
    c[4] = "b"
    rows[10] = ",".join(c)
    assert error(put_lines(path, rows)).endswith("row 11, column 'tau2': non-numeric text 'b'")


def test_nan_in_parquet_and_mat(tmp_path):
    data = fx.samples()
    data[9, 3] = np.nan
    assert error(fx.write_parquet(tmp_path / "run.parquet", data)).endswith("row 10, column 'tau1': value is NaN")
    text = error(fx.write_mat(tmp_path / "run.mat", {"data": data.T}))
    assert text.endswith("sample 10, row 4 of 'data' (tau1): value is NaN")


def test_null_in_parquet(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = {n: fx.samples()[:, j].tolist() for j, n in enumerate(fx.NAMES)}
    cols["q2"][4] = None
    pq.write_table(pa.table(cols), tmp_path / "run.parquet")
    assert error(tmp_path / "run.parquet").endswith("row 5, column 'q2': missing value (null)")


def test_ragged_row(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv")
    rows = lines(path)
    rows[5] += ",1.0"
    assert error(put_lines(path, rows)) == f"{path}: row 6 has 6 cells, the header has 5"


# ------------------------------------------------------------ empty and short


def test_empty_file(tmp_path):
    path = tmp_path / "run.csv"
    path.write_bytes(b"")
    assert error(path) == f"{path}: the file is empty"
    path.write_text("\n  \n\n")
    assert "the file is empty" in error(path)


def test_header_only(tmp_path):
    path = fx.write_text(tmp_path / "run.csv", "time,q1,q2,tau1,tau2\n")
    assert error(path) == f"{path}: header only: no data rows after the header (row 1)"
    path = fx.write_text(tmp_path / "sdi.csv", "time,q1,q2,tau1,tau2\ns,rad,rad,N*m,N*m\n")
    assert "header only" in error(path)


def test_too_few_samples(tmp_path):
    path = fx.write_csv(tmp_path / "run.csv", fx.samples(5))
    assert error(path) == f"{path}: only 5 samples, at least 10 needed (log.min_samples)"
    assert read(path, log=LogSettings(min_samples=5)).time.size == 5


def test_empty_parquet(tmp_path):
    path = fx.write_parquet(tmp_path / "run.parquet", fx.samples()[:0])
    assert error(path) == f"{path}: no data rows"


# ------------------------------------------------------------------- sampling


def test_time_goes_back(tmp_path):
    data = fx.samples()
    data[50, 0] = data[48, 0]
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert text.startswith(f"{tmp_path / 'run.csv'}: row 52, column 'time': time goes back (0.192 s after 0.196 s)")


def test_time_repeats(tmp_path):
    data = fx.samples()
    data[50, 0] = data[49, 0]
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert "row 52, column 'time': time repeats (0.196 s after 0.196 s)" in text


def test_jitter_names_the_row(tmp_path):
    data = fx.samples()
    data[100:, 0] += 0.001
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert text == (
        f"{tmp_path / 'run.csv'}: row 102: sample period 5 ms differs from the median 4 ms "
        "by more than 5 % (sampling.jitter_tolerance)"
    )


def test_dropped_sample(tmp_path):
    data = np.delete(fx.samples(), 100, axis=0)
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert "row 102: sample period 8 ms" in text and "1 sample missing?" in text


def test_period_differs_from_config(tmp_path):
    t, q, tau = fx.motion(period=0.008)
    path = fx.write_csv(tmp_path / "run.csv", np.column_stack([t, q, tau]))
    assert error(path) == (
        f"{path}: the log is sampled at 8 ms, the config says 4 ms (sampling.period, tolerance 5 %)"
    )
    rec = read(path, sampling=SamplingSettings(period=(0.008, 0.008)))
    assert rec.period == pytest.approx(0.008)


def test_time_in_milliseconds_hint(tmp_path):
    data = fx.samples()
    data[:, 0] *= 1000
    assert "is the time column in milliseconds?" in error(fx.write_csv(tmp_path / "run.csv", data))


# --------------------------------------------------------------------- angles


def test_degrees(tmp_path):
    data = fx.samples()
    data[:, 1:3] = np.rad2deg(data[:, 1:3])
    rec = read(fx.write_csv(tmp_path / "run.csv", data), log=LogSettings(angle_unit="deg"))
    np.testing.assert_allclose(rec.q, Q, rtol=1e-15, atol=1e-16)


def test_degrees_logged_as_rad_large_values(tmp_path):
    data = fx.samples()
    data[:, 1] = 100 + np.rad2deg(data[:, 1])
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert "row 2, column 'q1': angle 100 rad is more than four turns" in text
    assert 'angles look like degrees: set log.angle_unit = "deg"' in text


def test_degrees_logged_as_rad_jump(tmp_path):
    data = fx.samples()
    data[:, 1] = np.rad2deg(0.3 * np.sin(2 * np.pi * 5 * T))  # ±17 "rad", steps up to 2.2 per sample
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert "the joint angle jumps by" in text and "angles look like degrees" in text


def test_angle_jump(tmp_path):
    data = fx.samples()
    data[120:, 2] += 2.0
    text = error(fx.write_csv(tmp_path / "run.csv", data))
    assert text.startswith(f"{tmp_path / 'run.csv'}: row 122, column 'q2': the joint angle jumps by 1.99")
    assert "rad in 4 ms, 498.2 rad/s (more than log.max_joint_speed = 50 rad/s)" in text
    assert text.endswith("or a counter reset (re-homing)? a reset cannot be undone: cut the log before this row")


def _counts(q: np.ndarray, cpr: int) -> np.ndarray:
    return np.round(q * cpr / (2 * np.pi))


@pytest.mark.parametrize("signed", [False, True])
def test_counts_unwrap_16_bit(tmp_path, signed):
    cpr = 4096
    q = np.column_stack([np.linspace(0, 150, fx.N), np.linspace(3, -120, fx.N)])  # > 16 turns
    true = _counts(q, cpr)
    wrapped = np.mod(true, 2**16)
    if signed:
        wrapped = np.where(wrapped >= 2**15, wrapped - 2**16, wrapped)
    wrapped_q = wrapped.copy()
    if not signed:  # make the start of the unsigned log equal to its unwrapped value
        true = true + np.where(true[0] < 0, 2**16, 0)
    data = np.column_stack([T, wrapped_q, TAU])
    log = LogSettings(angle_unit="counts", counter_bits=16, max_joint_speed=200)  # > 16 turns in 1 s
    rec = read(fx.write_csv(tmp_path / "run.csv", data), log=log, encoder=EncoderSettings(counts_per_rev=cpr))
    assert np.ptp(wrapped_q[:, 0]) > 2**15  # the log really wraps
    np.testing.assert_allclose(rec.q, true * 2 * np.pi / cpr, rtol=0, atol=1e-12)


def test_unwrap_counts_function():
    raw = np.array([65530, 65535, 3, 10, 65534, 65520], dtype=float)
    np.testing.assert_array_equal(unwrap_counts(raw, 16), [65530, 65535, 65539, 65546, 65534, 65520])


def test_counts_without_counter_bits_hint(tmp_path):
    data = np.column_stack([T, np.mod(_counts(np.column_stack([np.linspace(0, 150, fx.N)] * 2), 4096), 2**16), TAU])
    text = error(fx.write_csv(tmp_path / "run.csv", data), log=LogSettings(angle_unit="counts"))
    assert "the joint angle jumps by" in text and "set log.counter_bits" in text


def test_counts_outside_counter_range(tmp_path):
    data = np.column_stack([T, np.full((fx.N, 2), 70000.0), TAU])
    text = error(fx.write_csv(tmp_path / "run.csv", data), log=LogSettings(angle_unit="counts", counter_bits=16))
    assert "row 2, column 'q1': count 70000 is outside the 16-bit unsigned counter range [0, 65536)" in text


# ----------------------------------------------------------------- warnings


def test_saturated_torque_is_a_warning(tmp_path):
    data = fx.samples()
    data[:, 3] = np.clip(16 * data[:, 3], -8, 8)
    rec = read(fx.write_csv(tmp_path / "run.csv", data), tau_max=8.0)
    n = int(np.count_nonzero(np.abs(data[:, 3]) >= 8 * 0.999))
    assert n > 1
    assert rec.warnings == (
        f"torque tau1 saturated at ±8 N·m in {n} samples: the dynamic bound is unreliable there",
    )
    assert read(fx.write_csv(tmp_path / "ok.csv"), tau_max=8.0).warnings == ()


def test_recording_is_read_only(tmp_path):
    rec = read(fx.write_csv(tmp_path / "run.csv"))
    with pytest.raises(ValueError):
        rec.q[0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        rec.period = 1.0  # type: ignore[misc]


# --------------------------------------------- damaged files never crash scipy


def _v5(variables, compress=False) -> bytes:
    import io

    f = io.BytesIO()
    scipy.io.savemat(f, variables, do_compression=compress)
    return f.getvalue()


def test_mat5_unknown_data_type_is_an_error_not_a_crash(tmp_path):
    # scipy's compiled reader indexes its type table with this byte unchecked (segfault)
    data = bytearray(_v5({"data": fx.samples(20).T}))
    assert data[176] == 9  # the miDOUBLE tag of the values
    data[176] = 90
    path = tmp_path / "run.mat"
    path.write_bytes(bytes(data))
    assert "unreadable MAT v5 file (unknown or misplaced data type 90 at byte 176)" in error(path)


def test_mat5_complex_flag_without_imaginary_part(tmp_path):
    s = {"time": T, "signals": {"values": np.column_stack([Q, TAU])}}
    data = bytearray(_v5({"simout": s}))
    pos = data.index(b"time\x00") + 32  # names (16 bytes), matrix tag, flags tag: the flags
    assert data[pos:pos + 4] == bytes([6, 0, 0, 0])  # class double
    data[pos + 1] = 0x08  # complex bit, no imaginary element follows
    path = tmp_path / "run.mat"
    path.write_bytes(bytes(data))
    assert "unreadable MAT v5 file (matrix at byte" in error(path)


_VALID_V5 = {
    "numeric": {"a": np.arange(6.0).reshape(2, 3), "i8": np.arange(5, dtype=np.int8), "b": np.array([True, False])},
    "complex": {"c": np.arange(4.0) + 1j},
    "empty": {"e": np.zeros((0, 3)), "s": "", "c": np.empty((0,), dtype=object)},
    "char": {"s": "hello", "u": "héllo ° ∑", "sa": np.array(["ab", "cd"])},
    "cell": {"cell": np.array([1, "a", np.zeros(3), {"x": 1}], dtype=object)},
    "struct": {"s": {"time": T, "signals": {"values": Q, "label": "q"}, "empty": np.array([])}},
    "struct array": {"sa": np.array([{"a": 1, "b": "x"}, {"a": 2, "b": "y"}], dtype=object)},
    "empty struct": {"es": {}},
}


@pytest.mark.parametrize("compress", [False, True])
@pytest.mark.parametrize("name", list(_VALID_V5))
def test_mat5_check_accepts_what_scipy_writes(name, compress):
    import scipy.sparse

    from ampt_cli.io.mat5_check import mat5_problem

    variables = dict(_VALID_V5[name])
    if name == "numeric":
        variables["sp"] = scipy.sparse.csc_matrix(np.eye(4) * (1 + 2j))
        st = np.zeros((1, 1), dtype=[("Time", "O"), ("Data", "O")])
        st[0, 0]["Time"], st[0, 0]["Data"] = T, Q
        variables["obj"] = MatlabObject(st, "timeseries")
    assert mat5_problem(_v5(variables, compress)) is None


def test_mat5_check_accepts_scipy_test_files():
    import glob
    import os

    from ampt_cli.io.mat5_check import mat5_problem

    folder = os.path.join(os.path.dirname(scipy.io.matlab.__file__), "tests", "data")
    files = [f for f in glob.glob(os.path.join(folder, "*.mat")) if "corrupt" not in f and "bad" not in f]
    if not files:
        pytest.skip("scipy test data not installed")
    checked = 0
    for f in files:
        try:
            if scipy.io.matlab.matfile_version(f)[0] != 1:
                continue
            scipy.io.loadmat(f)
        except Exception:
            continue  # files scipy itself refuses
        with open(f, "rb") as fh:
            assert mat5_problem(fh.read()) is None, f
        checked += 1
    assert checked > 20


def test_huge_time_gap_does_not_overflow(tmp_path):
    data = fx.samples()
    data[-1, 0] = 1.7e308
    assert "sample period" in error(fx.write_csv(tmp_path / "run.csv", data))


def test_angle_overflowing_in_conversion(tmp_path):
    data = np.column_stack([T, np.full((fx.N, 2), 1.5e308), TAU])
    log = LogSettings(angle_unit="counts")
    text = error(fx.write_csv(tmp_path / "run.csv", data), log=log, encoder=EncoderSettings(counts_per_rev=1))
    assert "row 2, column 'q1': the angle overflows when converted to rad" in text


def test_csv_fast_and_exact_paths_agree(tmp_path, monkeypatch):
    from ampt_cli.io import csv_reader
    from ampt_cli.io.csv_reader import _fast_table, read_csv_table

    monkeypatch.setattr(csv_reader, "_PANDAS_MIN_ROWS", 0)  # the pandas path from the first row on
    rng = np.random.default_rng(7)
    data = rng.standard_normal((400, 5)) * 10.0 ** rng.integers(-300, 300, (400, 5))
    text = fx.csv_text(data, meta=("s,rad,rad,N*m,N*m",)).replace("\n", "\r\n", 7)
    fast = _fast_table(text, "x.csv", ",", False)
    assert fast is not None
    assert _fast_table(text.replace("q1", '"q1"'), "x.csv", ",", False) is not None  # quoted names
    lines = text.split("\n")
    lines[10] = ",".join(f'"{c}"' for c in lines[10].split(","))
    quoted = "\n".join(lines)  # a quoted data row sends the file to the exact path
    assert _fast_table(quoted, "x.csv", ",", False) is None
    exact = read_csv_table(fx.write_text(tmp_path / "x.csv", quoted), "x.csv")
    assert exact.names == fast.names and exact.n_rows == fast.n_rows == 400
    for j in range(5):
        np.testing.assert_array_equal(fast.column(j).values, exact.column(j).values)
        np.testing.assert_array_equal(fast.column(j).values, data[:, j])
    assert [fast.row_label(i) for i in (0, 5, 399)] == [exact.row_label(i) for i in (0, 5, 399)]
    assert fast.row_label(0) == "row 3"
    monkeypatch.setattr(csv_reader, "_PANDAS_MIN_ROWS", 401)  # a short file: the exact path, same values
    assert _fast_table(text, "x.csv", ",", False) is None


def test_missing_file_and_folder_are_one_line_log_errors(tmp_path):
    from ampt_cli.config import load_config
    from ampt_cli.errors import LogError

    cfg = load_config(Path(__file__).resolve().parent.parent / "configs" / "dextar.toml")
    with pytest.raises(LogError, match=r"nope\.csv: no such recording file$"):
        read_recording(tmp_path / "nope.csv", cfg.log, cfg.sampling, cfg.encoder)
    with pytest.raises(LogError, match=r"is a folder, expected a recording file \(\.csv, \.parquet, \.mat\)$"):
        read_recording(tmp_path, cfg.log, cfg.sampling, cfg.encoder)
