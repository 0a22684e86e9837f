"""Columns parsed at disk speed give what float() gives, and name the first bad line."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.check import columns
from robtest.check.columns import field_counts, read_table, split_fields, split_lines
from robtest.errors import LogFormatError


def test_doubles_are_the_ones_float_reads():
    rng = np.random.default_rng(0)
    values = np.concatenate([rng.normal(0, 1000, 5000),
                             rng.uniform(-1, 1, 5000) * 10.0 ** rng.integers(-300, 300, 5000)])
    texts = [repr(float(v)) for v in values] + [f"{v:.4f}" for v in values[:2000]] + \
        [f"{v:.17e}" for v in values[:2000]] + ["+3", " 7.5 ", ".5", "5.", "1E+05"]
    data = ("v\n" + "\n".join(texts) + "\n").encode()
    parsed, numbers = read_table(split_lines(data), 0, None, 1, ["v"], [0], "log")
    expected = np.array([float(t) for t in texts])
    assert np.array_equal(parsed[0], expected)  # bit for bit
    np.testing.assert_array_equal(numbers, np.arange(2, len(texts) + 2))


@pytest.mark.parametrize("text, message", [
    ("1_000", None),           # float() reads it: so does the reader
    ("१", None),               # a Devanagari digit one, for float()
    ("1.5e", "not a number: '1.5e'"),
    ("True", "not a number: 'True'"),
    ("NA", "not a number: 'NA'"),
    ("", "not a number: ''"),
    ("nan", "not a finite number: 'nan'"),
    ("-Infinity", "not a finite number: '-Infinity'"),
    ("1e400", "not a finite number: '1e400'"),
])
def test_a_value_means_what_float_says(text, message):
    data = f"t,x\n0,1\n0.01,{text}\n0.02,3\n".encode()
    lines = split_lines(data)
    if message is None:
        values, _ = read_table(lines, 0, ",", 2, ["t", "x"], [0, 1], "log")
        assert values[1][1] == float(text)
    else:
        with pytest.raises(LogFormatError, match=f"^log:3: column x: {message}$"):
            read_table(lines, 0, ",", 2, ["t", "x"], [0, 1], "log")


def big_log(rows):
    t = np.arange(rows) * 0.01
    body = "\n".join(f"{a:.2f},{a * 3:.4f},{a:.1f},7" for a in t.tolist())
    return "t,x,y,z\n" + body + "\n"


@pytest.mark.parametrize("bad, message", [
    ("1.23,4.5,6", "expected 4 fields as in the header, got 3"),
    ("1.23,4.5,6,7,8", "expected 4 fields as in the header, got 5"),
    ("1.23,oops,6,7", "column x: not a number: 'oops'"),
    ("1.23,4,6,inf", "column z: not a finite number: 'inf'"),
])
def test_the_line_of_a_bad_row_far_into_a_long_log(monkeypatch, bad, message):
    monkeypatch.setattr(columns, "CHUNK_BYTES", 4096)  # many chunks: their seams are crossed
    lines = big_log(30000).splitlines()
    lines[24000] = bad
    data = ("\n".join(lines) + "\n").encode()
    with pytest.raises(LogFormatError, match=f"^big.csv:24001: {message}$"):
        read_table(split_lines(data), 0, ",", 4, list("txyz"), [0, 1, 2, 3], "big.csv")


def test_the_first_problem_in_the_file_wins():
    lines = big_log(200).splitlines()
    lines[150] = "1,2,3"          # a wrong count later
    lines[90] = "0.9,zz,1,7"      # a bad value earlier
    data = ("\n".join(lines) + "\n").encode()
    with pytest.raises(LogFormatError, match="^log:91: column x: not a number: 'zz'$"):
        read_table(split_lines(data), 0, ",", 4, list("txyz"), [0, 1, 2, 3], "log")
    lines[90] = "0.9,1,1,7,extra"
    data = ("\n".join(lines) + "\n").encode()
    with pytest.raises(LogFormatError, match="^log:91: expected 4 fields"):
        read_table(split_lines(data), 0, ",", 4, list("txyz"), [0, 1, 2, 3], "log")


def test_line_ends_comments_blanks_and_indented_comments():
    data = b"# head\r\n\r\nt x\r\n  # indented note\r\n 0  1\r\n\t\r\n0.5 2\r3 4"
    lines = split_lines(data)
    values, numbers = read_table(lines, 2, None, 2, ["t", "x"], [0, 1], "log")
    assert np.column_stack(values).tolist() == [[0.0, 1.0], [0.5, 2.0], [3.0, 4.0]]
    assert numbers.tolist() == [5, 7, 8]


def test_a_delimiter_longer_than_one_byte():
    data = "t::x::y\n0::1::2\n1::2::3\n2::5\n".encode()
    lines = split_lines(data)
    with pytest.raises(LogFormatError, match="^log:4: expected 3 fields as in the header, got 2$"):
        read_table(lines, 0, "::", 3, ["t", "y"], [0, 2], "log")
    values, _ = read_table(split_lines(b"t\xc2\xa7x\n0\xc2\xa71\n"), 0, "\u00a7", 2, ["t", "x"],
                           [0, 1], "log")
    assert np.column_stack(values).tolist() == [[0.0, 1.0]]


fields_text = st.lists(
    st.lists(st.sampled_from(["1", "2.5", "", " ", "x", "\t"]), min_size=0, max_size=6),
    min_size=1, max_size=30)


@settings(max_examples=150, deadline=None)
@given(fields_text, st.sampled_from([",", ";", None]))
def test_field_counts_agree_with_splitting_line_by_line(rows, delimiter):
    joiner = delimiter or " "
    text = "\n".join(joiner.join(r) for r in rows) + "\n"
    lines = split_lines(text.encode())
    wanted = np.arange(len(lines))
    counts = field_counts(lines, wanted, delimiter)
    expected = [len(split_fields(lines.text(i), delimiter)) for i in wanted.tolist()]
    assert counts.tolist() == expected


def outcome(data):
    try:
        values, numbers = read_table(split_lines(data), 0, ",", 3, ["t", "x", "y"], [0, 1, 2],
                                     "log")
        return np.column_stack(values).tolist(), numbers.tolist()
    except LogFormatError as exc:
        return str(exc)


row = st.one_of(
    st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)).map(
        lambda r: ",".join(repr(v) for v in r)),
    st.sampled_from(["1,2", "1,2,3,4", "1,,3", "1,2,x", "# note", "", "  ", "1,2,nan", " 1,2,3"]))


@settings(max_examples=300, deadline=None)
@given(st.lists(row, min_size=1, max_size=40))
def test_the_quick_path_whole_or_in_parts_says_what_the_line_by_line_one_says(rows):
    data = ("t,x,y\n" + "\n".join(rows) + "\n").encode()
    quick = outcome(data)
    with pytest.MonkeyPatch.context() as patch:
        in_parts(patch, size=16)
        assert outcome(data) == quick
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(columns, "_regular_table", lambda *args: None)
        assert outcome(data) == quick


def in_parts(patch, size=64):
    """Cut even a small file into four parts read side by side."""
    patch.setattr(columns, "MIN_PART_BYTES", size)
    patch.setattr(columns, "MAX_PARSE_PARTS", 4)
    patch.setattr(columns.os, "cpu_count", lambda: 4)


def test_a_regular_table_read_in_parts_is_the_table_read_whole(monkeypatch):
    data = ("# a note\n\n" + big_log(3000)).encode()
    lines = split_lines(data)
    wanted = (list("zt") + ["x"], [3, 0, 1])
    whole = read_table(lines, 2, ",", 4, *wanted, "log")
    grouped = read_table(lines, 2, ",", 4, *wanted, "log", widths=[1, 2])
    in_parts(monkeypatch, size=len(data) // 8)
    assert len(columns._cuts(data, lines.start_of(3))) == 5
    parts, _ = columns._regular_table(lines, 2, ",", 4, [3, 0, 1])
    assert len(parts) == 4  # the quick path, in four parts
    for widths, expected in ((None, whole), ([1, 2], grouped), ([3], None)):
        got = read_table(lines, 2, ",", 4, *wanted, "log", widths=widths)
        if expected is None:  # one group of every column: the table itself
            expected = ([np.column_stack(whole[0])], whole[1])
        assert [g.shape for g in got[0]] == [e.shape for e in expected[0]]
        for g, e in zip(got[0] + [got[1]], expected[0] + [expected[1]]):
            assert np.array_equal(g, e)
    assert whole[1].tolist() == list(range(4, 3004))
    assert np.array_equal(grouped[0][1], np.column_stack(whole[0][1:]))


@pytest.mark.parametrize("bad, message", [
    ("", None),                                              # a blank line is skipped...
    ("# pause", None),                                       # ... a comment too
    ("1.23,4.5,6", "expected 4 fields as in the header, got 3"),
    ("1.23,4.5,6,7,8", "expected 4 fields as in the header, got 5"),
])
def test_a_part_that_is_not_regular_is_read_line_by_line(monkeypatch, bad, message):
    lines = big_log(3000).splitlines()
    lines[2500] = bad
    if bad == "1.23,4.5,6":
        lines[2600] += ",9"  # the delimiters' count is right: the short line is found by its NaN
    data = ("\n".join(lines) + "\n").encode()
    in_parts(monkeypatch, size=len(data) // 8)
    assert columns._regular_table(split_lines(data), 0, ",", 4, [0, 1, 2, 3]) is None
    if message is None:
        _, numbers = read_table(split_lines(data), 0, ",", 4, list("txyz"), [0, 1, 2, 3], "log")
        assert len(numbers) == 2999 and 2501 not in numbers.tolist()
    else:
        with pytest.raises(LogFormatError, match=f"^log:2501: {message}$"):
            read_table(split_lines(data), 0, ",", 4, list("txyz"), [0, 1, 2, 3], "log")
