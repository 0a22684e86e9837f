"""Numeric columns of a text log, parsed at disk speed, bad values found by line.

Contract:

- A file is bytes cut into lines at ``\\n`` (``\\r\\n`` and a lone ``\\r``
  end a line too, as :meth:`str.splitlines` has it); line 1 is the first.
  A line is *skipped* when it is blank or its first non-blank character is
  ``#``.
- :func:`read_table` returns, for every data line (not skipped) after a
  header line, the values of the wanted columns as ``float64`` and the
  line's number. Numbers are what Python's :class:`float` reads (pandas'
  C parser gives the same doubles; anything it does not read as a number is
  read again by :class:`float`, one field at a time).
- A problem raises :class:`~robtest.errors.LogFormatError` for the first
  line, in file order, that has one, with the words of the line-by-line
  rules (:func:`line_problem`): a number of fields other than the header's,
  a value that is not a number, a value that is not finite.

The lines' structure (where each line starts, which are skipped, how many
fields each has) is found with numpy over the bytes; the numbers are parsed
by pandas, so no Python code runs per line unless a line needs a message. A
regular file (every line after the header a data line with every field a
number) is parsed in parts side by side, one per core, and proved regular
part by part (:func:`_regular_table`); the result is the same as one parse.
"""

from __future__ import annotations

import csv
import io
import math
import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from functools import cached_property

import numpy as np

from ..errors import LogFormatError

__all__ = ["Lines", "split_lines", "read_table", "parse_rows", "field_counts", "line_problem",
           "value_problem", "split_fields", "guess_delimiter", "CHUNK_BYTES"]

#: Bytes scanned at once when counting fields: bounds the temporary masks.
CHUNK_BYTES = 1 << 24
#: A regular table is parsed in parts side by side, one per core, up to this many...
MAX_PARSE_PARTS = 4
#: ... each of at least this many bytes.
MIN_PART_BYTES = 1 << 22
#: What :meth:`str.split` without arguments splits on, as bytes.
_SPACE = np.zeros(256, dtype=bool)
_SPACE[[9, 10, 11, 12, 13, 28, 29, 30, 31, 32]] = True
#: A byte no log uses, standing in for a delimiter longer than one byte.
_STAND_IN = b"\x1f"
#: Lines looked at from the file's start for its header, before a pass over all.
HEAD_LINES = 200


class Lines:
    """The lines of a file: where each is, found when first asked (a pass over the bytes).

    Attributes
    ----------
    data : bytes
        The file, line ends turned into ``\\n``.
    starts, ends : (n,) int64
        Offset of each line's first byte and of the byte after its last
        (its ``\\n`` excluded).
    skipped : (n,) bool
        Blank, or a ``#`` comment.
    """

    def __init__(self, data: bytes, starts: np.ndarray | None = None,
                 ends: np.ndarray | None = None, skipped: np.ndarray | None = None):
        if b"\r" in data:
            data = data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")
        self.data = data
        if starts is not None:
            self.__dict__.update(starts=starts, ends=ends, skipped=skipped)

    @cached_property
    def starts(self) -> np.ndarray:
        self._split()
        return self.__dict__["starts"]

    @cached_property
    def ends(self) -> np.ndarray:
        self._split()
        return self.__dict__["ends"]

    @cached_property
    def skipped(self) -> np.ndarray:
        self._split()
        return self.__dict__["skipped"]

    def _split(self) -> None:
        data = self.data
        buffer = np.frombuffer(data, dtype=np.uint8)
        breaks = np.flatnonzero(buffer == 10)
        ends = breaks if data.endswith(b"\n") or not data else np.append(breaks, len(data))
        starts = np.concatenate([[0], breaks + 1])[: len(ends)].astype(np.int64)
        ends = ends.astype(np.int64)
        empty = starts >= ends
        first = buffer[np.minimum(starts, max(len(data) - 1, 0))] if len(data) else starts
        first = np.where(empty, 32, first)
        skipped = empty | (first == ord("#"))
        # A line that starts with blanks needs a look at what follows them (rare).
        for i in np.flatnonzero(~empty & _SPACE[first]).tolist():
            rest = data[starts[i]:ends[i]].lstrip()
            skipped[i] = not rest or rest.startswith(b"#")
        self.__dict__.update(starts=starts, ends=ends, skipped=skipped)

    def __len__(self) -> int:
        return int(self.starts.shape[0])

    def text(self, index: int) -> str:
        """Line ``index`` (0-based) as text."""
        return self.data[self.starts[index]:self.ends[index]].decode("utf-8", "replace")

    @cached_property
    def _head(self) -> list[bytes]:
        lines, offset = [], 0
        while len(lines) < HEAD_LINES and offset < len(self.data):
            end = self.data.find(b"\n", offset)
            end = len(self.data) if end < 0 else end
            lines.append(self.data[offset:end])
            offset = end + 1
        return lines

    def head(self) -> list[bytes]:
        """The first HEAD_LINES lines (fewer if the file has fewer), not a pass over all."""
        return self._head

    def first_data_line(self) -> int | None:
        """Index of the first line neither blank nor a comment (None: the file has none)."""
        for i, line in enumerate(self.head()):
            rest = line.lstrip()
            if rest and not rest.startswith(b"#"):
                return i
        if len(self.head()) < HEAD_LINES:
            return None
        rows = np.flatnonzero(~self.skipped)
        return int(rows[0]) if rows.size else None

    def start_of(self, index: int) -> int | None:
        """Where line ``index`` (0-based) starts, found from the file's start (None: no such line)."""
        offset = 0
        for _ in range(index):
            offset = self.data.find(b"\n", offset) + 1
            if offset == 0:
                return None
        return offset


def split_lines(data: bytes) -> Lines:
    r"""Cut ``data`` into lines and mark the skipped ones.

    Examples
    --------
    >>> lines = split_lines(b"# note\nt,x\n\n  \n1,2\r\n3,4")
    >>> len(lines), lines.skipped.tolist(), lines.text(4)
    (6, [True, False, True, True, False, False], '1,2')
    """
    return Lines(data)


def split_fields(line: str, delimiter: str | None) -> list[str]:
    """The fields of one line: by ``delimiter`` (each stripped), or by runs of blanks."""
    if delimiter is None or delimiter.isspace():
        return line.split()
    return [field.strip() for field in line.split(delimiter)]


def guess_delimiter(header: str) -> str | None:
    """The first of ``,`` ``;`` tab found in the header, else None (runs of blanks)."""
    for candidate in (",", ";", "\t"):
        if candidate in header:
            return candidate
    return None


def line_problem(line: str, delimiter: str | None, fields: int, columns, indices,
                 where: str) -> str | None:
    """What is wrong with one data line, in the words every reader uses; None if nothing.

    ``columns`` names the wanted fields (for messages), ``indices`` their
    places in the line, ``where`` is ``file:line``.
    """
    values = split_fields(line, delimiter)
    if len(values) != fields:
        return f"{where}: expected {fields} fields as in the header, got {len(values)}"
    for column, i in zip(columns, indices):
        problem = value_problem(values[i], f"{where}: column {column}")
        if problem:
            return problem
    return None


def value_problem(text: str, where: str) -> str | None:
    """Why ``text`` is not a finite number (None when it is one)."""
    try:
        value = float(text)
    except ValueError:
        return f"{where}: not a number: {text!r}"
    if not math.isfinite(value):
        return f"{where}: not a finite number: {text!r}"
    return None


def field_counts(lines: Lines, rows: np.ndarray, delimiter: str | None) -> np.ndarray:
    """How many fields each line of ``rows`` has, as :func:`split_fields` counts them."""
    data = lines.data
    by_delimiter = delimiter is not None and not delimiter.isspace()
    if by_delimiter and len(delimiter.encode()) > 1:
        data = data.replace(delimiter.encode(), _STAND_IN)
        lines = split_lines(data)
    if by_delimiter:
        marker = (delimiter.encode() if len(delimiter.encode()) == 1 else _STAND_IN)[0]
    buffer = np.frombuffer(data, dtype=np.uint8)
    offsets = np.int32 if len(buffer) < 2**31 - 1 else np.int64
    parts = []
    for lo in range(0, len(buffer), CHUNK_BYTES):
        block = buffer[lo:lo + CHUNK_BYTES]
        if by_delimiter:
            hits = np.flatnonzero(block == marker)
        else:
            # A field starts where a non-blank byte follows a blank one (or the file's start).
            solid = ~_SPACE[block]
            before = not _SPACE[buffer[lo - 1]] if lo else False
            hits = np.flatnonzero(solid & ~np.concatenate([[before], solid[:-1]]))
        parts.append((hits + lo).astype(offsets))
    hits = np.concatenate(parts) if parts else np.empty(0, dtype=offsets)
    # The same integer type on both sides, or numpy converts the whole array per call.
    counts = (np.searchsorted(hits, lines.ends[rows].astype(offsets))
              - np.searchsorted(hits, lines.starts[rows].astype(offsets)))
    return counts + 1 if by_delimiter else counts  # n delimiters separate n + 1 fields


def read_table(lines: Lines, header: int, delimiter: str | None, fields: int,
               columns: list[str], indices: list[int], source: str,
               widths: list[int] | None = None) -> tuple[list[np.ndarray], np.ndarray]:
    """The wanted columns of every data line after line ``header`` (0-based).

    Parameters
    ----------
    lines : Lines
    header : int
        Index of the header line; data lines are the non-skipped ones after it.
    delimiter : str or None
        None: fields are separated by runs of blanks.
    fields : int
        How many fields every data line must have.
    columns : list of str
        Names of the wanted fields, for messages.
    indices : list of int
        Their places in a line (0-based).
    source : str
        The file's name, for messages.
    widths : list of int, optional
        The wanted columns in groups of these sizes (their sum is
        ``len(indices)``), each returned as one ``(k, width)`` array.

    Returns
    -------
    values : list of (k,) float, or of (k, width) float with ``widths``
        Each wanted column or group (views where the parser allows).
    numbers : (k,) int
        The file line number (1-based) of each row.

    Raises
    ------
    LogFormatError
        The first line with a problem (see the module docstring).

    Examples
    --------
    >>> lines = split_lines(b"t;x;note\\n0;1.5;a\\n# pause\\n0.01;2;b\\n")
    >>> values, numbers = read_table(lines, 0, ";", 3, ["t", "x"], [0, 1], "log")
    >>> [v.tolist() for v in values], numbers.tolist()
    ([[0.0, 0.01], [1.5, 2.0]], [2, 4])
    """
    fast = _regular_table(lines, header, delimiter, fields, indices)
    if fast is not None:
        return _grouped(fast[0], widths), fast[1]
    rows = np.flatnonzero(~lines.skipped)
    rows = rows[rows > header]
    counts = field_counts(lines, rows, delimiter)
    wrong = np.flatnonzero(counts != fields)
    # Everything before the first line with a wrong count is parsed: a bad value
    # there comes first in the file.
    good = rows[: wrong[0]] if wrong.size else rows
    values, bad_row = parse_rows(lines, good, delimiter, fields, indices)
    if bad_row is None and not wrong.size:
        return _grouped([list(values.T)], widths), good + 1
    index = int(good[bad_row]) if bad_row is not None else int(rows[wrong[0]])
    where = f"{source}:{index + 1}"
    problem = line_problem(lines.text(index), delimiter, fields, columns, indices, where)
    if problem is None:
        raise RuntimeError(f"{where}: the parser flagged a line float() reads: a bug")
    raise LogFormatError(problem)


def _regular_table(lines: Lines, header: int, delimiter: str | None, fields: int,
                   indices: list[int]) -> tuple[list[list[np.ndarray]], np.ndarray] | None:
    """The table's parts (each a list of its ``indices`` columns) and the rows' line
    numbers, when every line after the header is a data line with every field right.

    Proved without a look at each line, in parts side by side (one per core,
    cut at line breaks): pandas reads as many rows as the part has lines
    (none is lost or merged), every field it read is a finite number (so no
    line is blank, a comment or short: a missing field is NaN, a '#' is text),
    and the delimiter appears (fields - 1) times per row in all (so, none
    being short, none is long). None when any of that does not hold: then the
    lines are looked at one by one (by numpy) to name the first bad one.
    """
    if delimiter is None or delimiter.isspace() or len(delimiter.encode()) != 1:
        return None
    offset = lines.start_of(header + 1)
    if offset is None or offset >= len(lines.data):
        return None
    wanted = sorted(set(indices) | {fields - 1})
    cuts = _cuts(lines.data, offset)

    def part(lo: int, hi: int) -> list[np.ndarray] | None:
        return _regular_part(lines.data, lo, hi, delimiter, fields, wanted, indices,
                             header if lo == offset else None)

    with _quiet_pandas():  # the warnings filter is global: set once, for every thread
        if len(cuts) == 2:
            parts = [part(offset, len(lines.data))]
        else:
            with ThreadPoolExecutor(max_workers=len(cuts) - 1) as pool:
                parts = list(pool.map(part, cuts[:-1], cuts[1:]))
    if any(p is None for p in parts):
        return None
    count = sum(len(p[0]) for p in parts)
    return parts, np.arange(header + 2, header + 2 + count)


def _grouped(parts: list[list[np.ndarray]], widths: list[int] | None) -> list[np.ndarray]:
    """The parts' columns end to end, in groups of ``widths`` (each alone without).

    One part's lone columns are returned as they are (views of pandas' block,
    no copy); else each is copied once into its place, and each part let go
    once copied (what the readers hold is then the parts or the result,
    about one table, not both plus a joined copy).
    """
    if widths is None:
        if len(parts) == 1:
            return parts[0]
        return [group[:, 0] for group in _grouped(parts, [1] * len(parts[0]))]
    count = sum(len(p[0]) for p in parts)
    if len(parts) == 1 and all(w == 1 for w in widths):
        return [column[:, None] for column in parts[0]]
    out = [np.empty((count, w)) for w in widths]
    slots = [(group, c) for group, w in enumerate(widths) for c in range(w)]
    at = 0
    for k in range(len(parts)):
        part, parts[k] = parts[k], None
        n = len(part[0])
        for (group, c), values in zip(slots, part):
            out[group][at:at + n, c] = values
        at += n
        del part
    return out


def _cuts(data: bytes, offset: int) -> list[int]:
    """Where to cut ``data[offset:]`` into parts read side by side: at line breaks, one per core.

    A small file is one part: threads would cost more than they save.
    """
    parts = min(os.cpu_count() or 1, MAX_PARSE_PARTS, (len(data) - offset) // MIN_PART_BYTES)
    cuts = [offset]
    for k in range(1, max(parts, 1)):
        at = data.find(b"\n", offset + k * (len(data) - offset) // parts) + 1
        if at <= cuts[-1] or at >= len(data):
            break
        cuts.append(at)
    return cuts + [len(data)]


def _regular_part(data: bytes, lo: int, hi: int, delimiter: str, fields: int,
                  wanted: list[int], indices: list[int],
                  header: int | None) -> list[np.ndarray] | None:
    """The ``indices`` columns of the lines in ``data[lo:hi]``, or None when they are not regular.

    Regular: as many rows as lines, every ``wanted`` field a finite number,
    ``fields - 1`` delimiters a row. With ``header`` the part is read from the
    file's start (``lo`` is where the line after the header starts).
    """
    buffer = np.frombuffer(data, dtype=np.uint8)
    breaks = delimiters = 0
    mark = delimiter.encode()[0]
    for at in range(lo, hi, CHUNK_BYTES):  # numpy's counts run outside the GIL, unlike bytes'
        block = buffer[at:min(at + CHUNK_BYTES, hi)]
        breaks += int(np.count_nonzero(block == 10))
        delimiters += int(np.count_nonzero(block == mark))
    lines = breaks + (data[hi - 1] != 10)
    try:
        frame = _read(_Span(data, 0 if header is not None else lo, hi), delimiter, fields,
                      wanted, header=header)
    except ValueError:  # pandas' ParserError: a line has more fields (and another fewer)
        return None
    if (frame is None or len(frame) != lines or delimiters != (fields - 1) * lines
            or not all(kind in "iuf" for kind in frame.dtypes.map(lambda d: d.kind))):
        return None
    values = [frame[i].to_numpy(dtype=np.float64) for i in indices]
    last = frame[fields - 1].to_numpy(float)
    if not all(np.isfinite(column).all() for column in values + [last]):
        return None
    return values


def parse_rows(lines: Lines, rows: np.ndarray, delimiter: str | None, fields: int,
               indices: list[int]) -> tuple[np.ndarray, int | None]:
    """The wanted fields of lines ``rows`` as numbers, and the first row that has a bad one.

    Every line of ``rows`` must have at least ``max(indices) + 1`` fields (and
    at most ``fields``). Returns ``(values, bad)``: ``values`` ``(len(rows),
    len(indices)) float``, NaN where a field is not a number; ``bad`` the
    first position in ``rows`` holding a field that is not a finite number
    as :class:`float` reads it, or None.
    """
    frame = _parse(lines, rows, delimiter, fields, indices)
    if frame is None:
        return np.empty((0, len(indices))), None
    frame = frame[indices]  # pandas keeps the file's order of the columns: put them in ours
    if all(kind in "iuf" for kind in frame.dtypes.map(lambda d: d.kind)):
        out = frame.to_numpy(dtype=np.float64)
    else:
        out = np.empty((len(rows), len(indices)))
        for n in range(len(indices)):
            column = frame.iloc[:, n].to_numpy()
            if column.dtype.kind in "iuf":
                out[:, n] = column
            elif column.dtype.kind == "b":  # "True" is no number, whatever pandas makes of it
                out[:, n] = math.nan
            else:
                out[:, n] = _python_floats(column)
    if np.isfinite(out).all():
        return out, None
    return out, int(np.flatnonzero(~np.isfinite(out).all(axis=1))[0])


def _parse(lines: Lines, rows: np.ndarray, delimiter: str | None, fields: int,
           indices: list[int]):
    """The wanted columns of ``rows`` as pandas reads them (numbers, or text it could not read).

    Returns a DataFrame whose columns are ``indices``, or None for no rows.
    """
    if rows.size == 0:
        return None
    keep = np.zeros(len(lines), dtype=bool)
    keep[rows] = True
    last = int(rows[-1])
    data = lines.data
    sep = r"\s+"
    if delimiter is not None and not delimiter.isspace():
        if len(delimiter.encode()) > 1:
            data = data.replace(delimiter.encode(), _STAND_IN)
            sep = _STAND_IN.decode()
        else:
            sep = delimiter
    with _quiet_pandas():
        return _read(data, sep, fields, sorted(set(indices)),
                     skiprows=np.flatnonzero(~keep[:last + 1]).tolist(), nrows=rows.size)


class _Span(io.RawIOBase):
    """``data[lo:hi]`` read as a file, not copied (a part of a large log is read in place)."""

    def __init__(self, data: bytes, lo: int, hi: int):
        super().__init__()
        self.view = memoryview(data)[lo:hi]
        self.at = 0

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        n = min(len(buffer), len(self.view) - self.at)
        buffer[:n] = self.view[self.at:self.at + n]
        self.at += n
        return n


def _read(data: bytes | _Span, sep: str, fields: int, usecols: list[int], *,
          header: int | None = None, skiprows=None, nrows=None):
    """pandas' C parser over ``data``: columns ``usecols`` of ``fields``, numbers or text.

    ``header``: the lines before it are skipped and the data starts on the
    line after it (a third faster than skipping as many rows); else
    ``skiprows`` says which lines are not data. Called within
    :func:`_quiet_pandas`.
    """
    import pandas as pd  # a quarter of a second to import: only when a log is read

    return pd.read_csv(
        # usecols of every column: a third slower than none
        data if isinstance(data, _Span) else io.BytesIO(data), sep=sep, header=header,
        names=list(range(fields)),
        usecols=None if len(usecols) == fields else usecols,
        skiprows=skiprows, nrows=nrows, engine="c", na_filter=False,
        quoting=csv.QUOTE_NONE, encoding="utf-8", encoding_errors="replace",
        skip_blank_lines=False, index_col=False,
    )


@contextmanager
def _quiet_pandas():
    """pandas' warnings about what robtest looks at itself, silenced."""
    import pandas as pd

    with warnings.catch_warnings():
        # A column of numbers and text: its chunks differ in type; float() sorts them out.
        warnings.simplefilter("ignore", pd.errors.DtypeWarning)
        # A line with more fields than the header: the lines are then looked at one by one.
        warnings.simplefilter("ignore", pd.errors.ParserWarning)
        yield


def _python_floats(column: np.ndarray) -> np.ndarray:
    """``float()`` of each text value; NaN where it fails (the caller names the line)."""
    out = np.empty(len(column))
    for i, text in enumerate(column.tolist()):
        try:
            out[i] = float(text)
        except (TypeError, ValueError):
            out[i] = math.nan
    return out
