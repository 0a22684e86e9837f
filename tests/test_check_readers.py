"""Log readers: real-format files, auto-detection, units, and every malformed case."""

from pathlib import Path

import numpy as np
import pytest

from robtest.check.readers import CsvLayout, read_log, read_log_text
from robtest.check.trace import Trace, csv_from_trace
from robtest.errors import LogFormatError

LOGS = Path(__file__).parent / "data" / "logs"


def test_simulate_csv_round_trip():
    rng = np.random.default_rng(0)
    trace = Trace(np.arange(50) * 0.01, rng.uniform(-900, 900, (50, 3)))
    back = read_log_text(csv_from_trace(trace), "sim.csv")
    np.testing.assert_allclose(back.times_s, trace.times_s, atol=1e-6)
    np.testing.assert_allclose(back.positions_mm, trace.positions_mm, atol=1e-4)
    assert back.warnings == ()


def test_ur_rtde_recording_is_detected_and_converted():
    trace = read_log(LOGS / "ur-rtde-record.csv")
    assert len(trace) == 8
    # Time from the first sample (controller uptime 73212.504 s); metres to mm.
    np.testing.assert_allclose(trace.times_s, np.arange(8) * 0.128, atol=1e-9)
    np.testing.assert_allclose(trace.positions_mm[0], [0.0, 0.0, 300.0])
    np.testing.assert_allclose(trace.positions_mm[1], [16.384, 0.0, 300.0])


def test_generic_csv_with_named_columns_and_units():
    layout = CsvLayout(time_column="time_ms", position_columns=("X_m", "Y_m", "Z_m"),
                       length_unit="m", time_unit="ms")
    trace = read_log(LOGS / "generic-semicolon-m-ms.csv", layout=layout)
    rtde = read_log(LOGS / "ur-rtde-record.csv")
    np.testing.assert_allclose(trace.times_s, rtde.times_s, atol=1e-9)
    np.testing.assert_allclose(trace.positions_mm, rtde.positions_mm, atol=1e-9)


@pytest.mark.parametrize("delimiter", [",", ";", "\t", " ", "  "])
def test_any_delimiter_is_found_from_the_header(delimiter):
    text = delimiter.join(["t", "x", "y", "z"]) + "\n" + "\n".join(
        delimiter.join(str(v) for v in (i * 0.01, i, 2 * i, 3)) for i in range(5))
    trace = read_log_text(text)
    np.testing.assert_allclose(trace.positions_mm[:, 1], [0, 2, 4, 6, 8])


def test_explicit_delimiter_and_case_insensitive_names():
    text = "T|X|Y|Z\n0|1|2|3\n0.01|1|2|4\n"
    trace = read_log_text(text, layout=CsvLayout(delimiter="|"))
    np.testing.assert_allclose(trace.positions_mm[-1], [1, 2, 4])


def header_rows(*rows, header="t,x,y,z"):
    return "\n".join([header, *rows]) + "\n"


GOOD = ["0.00,0,0,0", "0.01,1,0,0", "0.02,2,0,0"]


@pytest.mark.parametrize("text, message", [
    ("", "empty log"),
    ("# only a comment\n\n", "empty log"),
    (header_rows(*GOOD, header="t,x,y"), r"log:1: missing column\(s\) z; the header has t, x, y"),
    (header_rows(*GOOD, header="time,a,b,c"), r"missing column\(s\) t, x, y, z"),
    (header_rows("0.00,0,0,0", "0.01,1,0"), "log:3: expected 4 fields as in the header, got 3"),
    (header_rows("0.00,0,0,0", "0.01,1,abc,0"), "log:3: column y: not a number: 'abc'"),
    (header_rows("0.00,0,0,0", "0.01,nan,0,0"), "log:3: column x: not a finite number: 'nan'"),
    (header_rows("0.00,0,0,0", "0.01,inf,0,0"), "log:3: column x: not a finite number"),
    (header_rows("0.00,0,0,0", "0.02,1,0,0", "0.01,2,0,0"),
     "log:4: time 0.01 is not after 0.02 on line 3; times must increase"),
    (header_rows("0.00,0,0,0", "0.00,1,0,0"), "log:3: time 0 is not after 0 on line 2"),
    (header_rows("0.00,0,0,0"), r"1 sample\(s\); a log needs at least 2"),
    (header_rows(*GOOD, header="t,x,x,y,z"), "column 'x' appears twice"),
])
def test_malformed_logs_name_the_line(text, message):
    with pytest.raises(LogFormatError, match=message):
        read_log_text(text, "log")


def test_comment_and_blank_lines_keep_the_file_line_numbers():
    text = "# robot log\n\nt,x,y,z\n0,0,0,0\n\n# pause\n0.01,1,0,0\n0.02,oops,0,0\n"
    with pytest.raises(LogFormatError, match=r"log:8: column x: not a number: 'oops'"):
        read_log_text(text, "log")


def test_rtde_missing_pose_column():
    text = "timestamp actual_TCP_pose_0 actual_TCP_pose_1\n0 0 0\n0.008 0 0\n"
    for fmt in ("auto", "rtde"):
        with pytest.raises(LogFormatError,
                           match=r"log:1: missing column\(s\) actual_TCP_pose_2.*UR RTDE"):
            read_log_text(text, "log", fmt=fmt)


def test_unknown_format_and_units():
    with pytest.raises(LogFormatError, match="unknown log format 'kuka'"):
        read_log_text(header_rows(*GOOD), fmt="kuka")
    with pytest.raises(LogFormatError, match="unknown length unit 'cm'"):
        read_log_text(header_rows(*GOOD), layout=CsvLayout(length_unit="cm"))
    with pytest.raises(LogFormatError, match="unknown time unit 'min'"):
        read_log_text(header_rows(*GOOD), layout=CsvLayout(time_unit="min"))


def test_missing_file():
    with pytest.raises(LogFormatError, match="no-such.csv: no such file"):
        read_log(LOGS / "no-such.csv")


def test_gaps_are_warnings_with_their_line():
    times = [0.00, 0.01, 0.02, 0.03, 0.25, 0.26, 0.27]
    text = header_rows(*[f"{t},{i},0,0" for i, t in enumerate(times)])
    trace = read_log_text(text, "log")
    assert len(trace) == 7
    assert len(trace.warnings) == 1
    assert trace.warnings[0].startswith("log:6: gap of 0.220 s after t = 0.030 s (22 sampling")


def test_many_gaps_are_summarised():
    times = np.cumsum([0.0] + [0.01, 0.01, 0.01, 0.1] * 8)
    text = header_rows(*[f"{t:.3f},0,0,0" for t in times])
    warnings = read_log_text(text, "log").warnings
    assert len(warnings) == 6 and warnings[-1] == "log: 3 more gap(s)"


def test_abb_rapid_logger_is_detected():
    trace = read_log(LOGS / "abb-rapid-logger.txt")
    assert len(trace) == 8
    np.testing.assert_allclose(trace.times_s, np.arange(8) * 0.13, atol=1e-9)
    np.testing.assert_allclose(trace.positions_mm[1], [16.9, 0.0, 300.0])


def test_abb_records_on_separate_lines():
    text = ("# 0 2019-03-05 10:11:12 0.00 1.0 2.0 3.0 0 1 0 0\n# 1 0.00 0 0 0 0 90 0\n"
            "# 0 2019-03-05 10:11:12 0.01 1.5 2.0 3.0 0 1 0 0\n# 1 0.01 0 0 0 0 90 0\n")
    trace = read_log_text(text, "abb.txt")
    np.testing.assert_allclose(trace.positions_mm, [[1, 2, 3], [1.5, 2, 3]])


@pytest.mark.parametrize("bad_line, message", [
    ("# 0 2019-03-05 10:11:13 0.01 1.0 2.0", r"abb.txt:2: expected '# 0 <date>"),
    ("# 0 2019-03-05 10:11:13 0.01 1.0 two 3.0 0 1 0 0", "abb.txt:2: y: not a number: 'two'"),
    ("# 0 2019-03-05 10:11:13 0.01 1.0 nan 3.0 0 1 0 0", "abb.txt:2: y: not a finite number"),
    ("0.01 1.0 2.0 3.0", r"abb.txt:2: expected '# 0"),
    ("# 0 2019-03-05 10:11:13 0.00 1.0 2.0 3.0 0 1 0 0", "abb.txt:2: time 0 is not after 0"),
])
def test_malformed_abb_logs_name_the_line(bad_line, message):
    text = "# 0 2019-03-05 10:11:12 0.00 1.0 2.0 3.0 0 1 0 0\n" + bad_line + "\n"
    with pytest.raises(LogFormatError, match=message):
        read_log_text(text, "abb.txt")
