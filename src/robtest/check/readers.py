"""Execution logs read into a :class:`~.trace.Trace` (s, mm).

Contract: every reader returns a trace whose times are strictly increasing
and whose positions are finite, converted to seconds and millimetres, or
raises :class:`~robtest.errors.LogFormatError` naming the file and line (1 =
the file's first line). Time is taken relative to the first sample. A time
step longer than :data:`GAP_FACTOR` times the median step is not an error
but a warning carried by the trace.

Formats (:data:`LOG_FORMATS`):

- ``csv``: a header line then one sample per line; a time column and three
  position columns named by the user (default ``t``, ``x``, ``y``, ``z``:
  what ``robtest simulate`` writes; names match ignoring case when no exact
  match exists), lengths in ``mm`` or ``m``, times in ``s`` or ``ms``.
  The delimiter is the given one, else the first of ``,`` ``;`` tab found in
  the header, else runs of spaces. Blank lines and lines starting with ``#``
  are skipped.
- ``rtde``: Universal Robots' RTDE ``record.py`` output: space-delimited, a
  ``timestamp`` column (s) and ``actual_TCP_pose_0`` .. ``_2`` (m); other
  columns are ignored.

- ``abb``: the text a common RAPID logger writes on the controller, one
  sample a line: ``# 0 <date> <time> <t> x y z q1 q2 q3 q4`` (``t`` s from
  its clock, position mm from ``CRobT``), optionally followed on the same
  line or the next by ``# 1 <t> j1 ... j6`` (joints, ignored). Fields may be
  separated by spaces or commas.

``auto`` picks ``abb`` when the first non-blank line starts with ``# 0``,
``rtde`` when the header has ``timestamp`` and an ``actual_TCP_pose_``
column, else ``csv``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LogFormatError
from .trace import Trace

__all__ = ["CsvLayout", "LOG_FORMATS", "GAP_FACTOR", "read_log", "read_log_text"]

#: A step longer than this many median steps is reported as a gap.
GAP_FACTOR = 3.0
#: Gaps listed one by one before the rest are only counted.
GAPS_LISTED = 5

LENGTH_UNITS_MM = {"mm": 1.0, "m": 1000.0}
TIME_UNITS_S = {"s": 1.0, "ms": 0.001}

RTDE_TIME = "timestamp"
RTDE_POSITION = ("actual_TCP_pose_0", "actual_TCP_pose_1", "actual_TCP_pose_2")


@dataclass(frozen=True)
class CsvLayout:
    """Where a generic CSV keeps time and position, and in which units.

    ``delimiter`` None means: guess from the header (see the module docstring).
    """

    time_column: str = "t"
    position_columns: tuple[str, str, str] = ("x", "y", "z")
    length_unit: str = "mm"
    time_unit: str = "s"
    delimiter: str | None = None


def read_log(path: str | Path, fmt: str = "auto", layout: CsvLayout | None = None) -> Trace:
    """Read an execution log.

    Parameters
    ----------
    path : str or Path
    fmt : {"auto", "csv", "rtde"}
    layout : CsvLayout, optional
        For ``csv`` (giving one makes ``auto`` mean ``csv``).

    Returns
    -------
    Trace
        Times relative to the first sample, s; positions, mm.

    Raises
    ------
    LogFormatError
        Unreadable file, unknown format, missing column, wrong number of
        fields, a value that is not a finite number, time not increasing,
        fewer than two samples.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise LogFormatError(f"{p}: no such file") from None
    except OSError as exc:
        raise LogFormatError(f"{p}: cannot read ({exc.strerror})") from None
    return read_log_text(text, str(p), fmt, layout)


def read_log_text(text: str, source: str = "log", fmt: str = "auto",
                  layout: CsvLayout | None = None) -> Trace:
    r""":func:`read_log` from the log's text; ``source`` names it in messages.

    Examples
    --------
    >>> trace = read_log_text("time;X;Y;Z\n1000;0.1;0;0.3\n1010;0.2;0;0.3\n",
    ...                       layout=CsvLayout("time", ("X", "Y", "Z"), "m", "ms"))
    >>> trace.times_s.tolist(), trace.positions_mm[1].tolist()
    ([0.0, 0.01], [200.0, 0.0, 300.0])
    """
    lines = text.splitlines()
    if fmt == "auto" and layout is None and _is_abb_record(_first_text(lines)):
        fmt = "abb"
    header_no = 0 if fmt == "abb" else _header_line(lines, source)
    if fmt == "auto":
        fmt = "csv" if layout is not None else _detect(lines[header_no - 1])
    if fmt not in LOG_FORMATS:
        raise LogFormatError(f"{source}: unknown log format {fmt!r} "
                             f"(one of auto, {', '.join(LOG_FORMATS)})")
    return LOG_FORMATS[fmt](lines, header_no, source, layout)


def _first_text(lines: list[str]) -> str:
    return next((line for line in lines if line.strip()), "")


def _is_abb_record(line: str) -> bool:
    fields = line.replace("#", " # ").split()
    return fields[:2] == ["#", "0"]


def _header_line(lines: list[str], source: str) -> int:
    for number, line in enumerate(lines, start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            return number
    raise LogFormatError(f"{source}: empty log (no header line)")


def _split(line: str, delimiter: str | None) -> list[str]:
    if delimiter is None or delimiter.isspace():
        return line.split()
    return [field.strip() for field in line.split(delimiter)]


def _guess_delimiter(header: str) -> str | None:
    for candidate in (",", ";", "\t"):
        if candidate in header:
            return candidate
    return None


def _detect(header: str) -> str:
    names = set(_split(header, _guess_delimiter(header)))
    # Any pose column is enough to call it RTDE: a missing one is then named as such.
    if RTDE_TIME in names and any(n.startswith("actual_TCP_pose_") for n in names):
        return "rtde"
    return "csv"


def _column(names: list[str], wanted: str, source: str, number: int) -> int:
    if wanted in names:
        if names.count(wanted) > 1:
            raise LogFormatError(f"{source}:{number}: column {wanted!r} appears twice")
        return names.index(wanted)
    folded = [n.lower() for n in names]
    if folded.count(wanted.lower()) == 1:
        return folded.index(wanted.lower())
    return -1


def _columns(names, wanted, source, number, hint) -> list[int]:
    found = [_column(names, w, source, number) for w in wanted]
    missing = [w for w, i in zip(wanted, found) if i < 0]
    if missing:
        raise LogFormatError(
            f"{source}:{number}: missing column(s) {', '.join(missing)}; the header has "
            f"{', '.join(names) or 'nothing'}{hint}"
        )
    return found


def _samples(lines, header_no, source, delimiter, wanted, hint) -> tuple[np.ndarray, list[int]]:
    """The numbers of columns ``wanted`` on every data line, and those lines' numbers."""
    names = _split(lines[header_no - 1], delimiter)
    index = _columns(names, wanted, source, header_no, hint)
    rows: list[list[float]] = []
    numbers: list[int] = []
    for number in range(header_no + 1, len(lines) + 1):
        line = lines[number - 1]
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = _split(line, delimiter)
        if len(fields) != len(names):
            raise LogFormatError(f"{source}:{number}: expected {len(names)} fields as in the "
                                 f"header, got {len(fields)}")
        rows.append([_sample_value(fields[i], f"{source}:{number}: column {column}")
                     for column, i in zip(wanted, index)])
        numbers.append(number)
    if len(rows) < 2:
        raise LogFormatError(f"{source}: {len(rows)} sample(s); a log needs at least 2")
    return np.array(rows, dtype=float), numbers


def _trace(data: np.ndarray, numbers: list[int], source: str, time_scale: float,
           length_scale: float) -> Trace:
    # Relative to the first sample before scaling: a controller clock at
    # 73212.504 s keeps its milliseconds.
    times = (data[:, 0] - data[0, 0]) * time_scale
    steps = np.diff(times)
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise LogFormatError(
            f"{source}:{numbers[i]}: time {data[i, 0]:g} is not after {data[i - 1, 0]:g} "
            f"on line {numbers[i - 1]}; times must increase"
        )
    median = float(np.median(steps))
    gaps = np.flatnonzero(steps > GAP_FACTOR * median)
    warnings = [
        f"{source}:{numbers[i + 1]}: gap of {steps[i]:.3f} s after t = "
        f"{times[i]:.3f} s ({steps[i] / median:.0f} sampling periods of "
        f"{median * 1000:.3g} ms)"
        for i in gaps[:GAPS_LISTED].tolist()
    ]
    if gaps.size > GAPS_LISTED:
        warnings.append(f"{source}: {gaps.size - GAPS_LISTED} more gap(s)")
    return Trace(times, data[:, 1:4] * length_scale, source, tuple(warnings))


def read_csv_lines(lines, header_no, source, layout: CsvLayout | None) -> Trace:
    """The ``csv`` format (see the module docstring)."""
    layout = layout or CsvLayout()
    if layout.length_unit not in LENGTH_UNITS_MM:
        raise LogFormatError(f"{source}: unknown length unit {layout.length_unit!r} (mm or m)")
    if layout.time_unit not in TIME_UNITS_S:
        raise LogFormatError(f"{source}: unknown time unit {layout.time_unit!r} (s or ms)")
    delimiter = layout.delimiter or _guess_delimiter(lines[header_no - 1])
    wanted = [layout.time_column, *layout.position_columns]
    hint = ("; name the columns (robtest check --time-column T --columns X,Y,Z) "
            "or give the format (--format rtde)")
    data, numbers = _samples(lines, header_no, source, delimiter, wanted, hint)
    return _trace(data, numbers, source, TIME_UNITS_S[layout.time_unit],
                  LENGTH_UNITS_MM[layout.length_unit])


def read_rtde_lines(lines, header_no, source, layout: CsvLayout | None = None) -> Trace:
    """The ``rtde`` format (see the module docstring); ``layout`` is ignored."""
    delimiter = _guess_delimiter(lines[header_no - 1])
    data, numbers = _samples(lines, header_no, source, delimiter,
                             [RTDE_TIME, *RTDE_POSITION], " (a UR RTDE recording)")
    return _trace(data, numbers, source, 1.0, 1000.0)


def read_abb_lines(lines, header_no, source, layout: CsvLayout | None = None) -> Trace:
    """The ``abb`` format (see the module docstring); ``layout`` is ignored."""
    rows: list[list[float]] = []
    numbers: list[int] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        records = [r.replace(",", " ").split() for r in line.split("#")[1:]]
        if line.split("#")[0].strip() or not records:
            raise LogFormatError(f"{source}:{number}: expected '# 0 <date> <time> <t> x y z "
                                 f"q1 q2 q3 q4' or '# 1 <t> j1 ... j6'")
        for record in records:
            if record[:1] == ["1"]:
                continue
            if record[:1] != ["0"] or len(record) < 7:
                raise LogFormatError(f"{source}:{number}: expected '# 0 <date> <time> <t> x y z "
                                     f"q1 q2 q3 q4', got '#{' '.join(record)}'")
            rows.append([_sample_value(text, f"{source}:{number}: {column}")
                         for column, text in zip(("t", "x", "y", "z"), record[3:7])])
            numbers.append(number)
    if len(rows) < 2:
        raise LogFormatError(f"{source}: {len(rows)} sample(s); a log needs at least 2")
    return _trace(np.array(rows, dtype=float), numbers, source, 1.0, 1.0)


#: Log format name -> reader of (lines, header line number, source, layout).
LOG_FORMATS = {"csv": read_csv_lines, "rtde": read_rtde_lines, "abb": read_abb_lines}


def _sample_value(text: str, where: str) -> float:
    """``text`` as a finite float; LogFormatError naming ``where`` otherwise."""
    try:
        value = float(text)
    except ValueError:
        raise LogFormatError(f"{where}: not a number: {text!r}") from None
    if not math.isfinite(value):
        raise LogFormatError(f"{where}: not a finite number: {text!r}")
    return value
