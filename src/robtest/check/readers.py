"""Execution logs read into a :class:`~.trace.Trace` (s, mm, degrees).

Contract: every reader returns a trace whose times are strictly increasing
and whose values are finite, converted to seconds, millimetres and degrees
(:mod:`.units` says how each unit was decided, and the trace carries it),
or raises :class:`~robtest.errors.LogFormatError` naming the file and line
(1 = the file's first line) and, for a value, its column. Time is taken
relative to the first sample. A time step longer than :data:`GAP_FACTOR`
times the median step is not an error but a warning carried by the trace.
Quaternions must have norm 1 within :data:`QUATERNION_TOLERANCE`; they are
then normalised. Columns are parsed at disk speed (:mod:`.columns`).

Formats (:data:`LOG_FORMATS`):

- ``csv``: a header line then one sample per line. A time column (given,
  else the first of ``t``, ``time``, ``timestamp`` there), TCP position
  columns (given, else ``x``, ``y``, ``z``), joint columns (given, else
  ``j1`` .. ``j6`` when all are there) and TCP orientation columns (given,
  else ``qw``, ``qx``, ``qy``, ``qz`` when all are there); names match
  ignoring case when no exact match exists. Positions or joints must be
  there. The delimiter is the given one, else the first of ``,`` ``;`` tab
  found in the header, else runs of blanks. Blank lines and lines starting
  with ``#`` are skipped. A header of exactly robtest's columns (``t,x,y,z``,
  then optionally ``qw,qx,qy,qz`` and ``j1..j6``, comma-separated) is
  robtest's own log: s, mm, degrees.
- ``rtde``: Universal Robots' RTDE ``record.py`` output: a ``timestamp``
  column (s), ``actual_TCP_pose_0`` .. ``_2`` (position, m), ``_3`` .. ``_5``
  (orientation, a rotation vector, rad) and ``actual_q_0`` .. ``_5``
  (joints, rad); the pose's position or the joints must be there, other
  columns are ignored.
- ``abb``: the text a common RAPID logger writes on the controller:
  ``# 0 <date> <time> <t> x y z q1 q2 q3 q4`` (``t`` s from its clock,
  position mm from ``CRobT``, the quaternion optional) and ``# 1 <t> j1 ...
  j6`` (``CJointT``, degrees), on the same line or on lines of their own;
  fields separated by spaces or commas. When both kinds are there, each
  Cartesian record is paired with the joint record of the same ``t``; a
  log of joint records alone is read too.

- ``abb_mpe``: abb_motion_program_exec's joint log (``timestamp,cmd_num,J1..J6``,
  s and degrees fixed by the library; :mod:`.abb_mpe_log`). ``auto`` reads it
  as ``csv``, detecting the units.

``auto`` picks ``abb`` when the first non-blank line is a ``# 0`` or ``# 1``
record, ``rtde`` when the header has ``timestamp`` and an
``actual_TCP_pose_`` or ``actual_q_`` column, else ``csv``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LogFormatError
from ..tolerances import MAX_LENGTH_MM
from .columns import (
    CHUNK_BYTES,
    Lines,
    guess_delimiter,
    parse_rows,
    read_table,
    split_fields,
    split_lines,
    value_problem,
)
from .trace import JOINT_COLUMNS, ORIENTATION_COLUMNS, Trace
from .units import (
    ANGLE_UNITS_DEG,
    LENGTH_UNITS_MM,
    TIME_UNITS_S,
    LogUnits,
    Units,
    detect_angle,
    detect_length,
    detect_time,
    quaternions_from_rotation_vectors,
    unit_in_name,
)

__all__ = ["CsvLayout", "LOG_FORMATS", "GAP_FACTOR", "QUATERNION_TOLERANCE", "read_log",
           "read_log_text", "read_log_bytes", "LENGTH_UNITS_MM", "TIME_UNITS_S",
           "ANGLE_UNITS_DEG"]

#: A step longer than this many median steps is reported as a gap.
GAP_FACTOR = 3.0
#: Gaps listed one by one before the rest are only counted.
GAPS_LISTED = 5
#: How far from 1 a logged quaternion's norm may be (logs round to a few decimals).
QUATERNION_TOLERANCE = 5e-3

TIME_NAMES = ("t", "time", "timestamp")
ROBTEST_COLUMNS = ("t", "x", "y", "z")
RTDE_TIME = "timestamp"
RTDE_POSITION = ("actual_TCP_pose_0", "actual_TCP_pose_1", "actual_TCP_pose_2")
RTDE_ROTATION = ("actual_TCP_pose_3", "actual_TCP_pose_4", "actual_TCP_pose_5")
RTDE_JOINTS = tuple(f"actual_q_{i}" for i in range(6))


@dataclass(frozen=True)
class CsvLayout:
    """Where a generic CSV keeps time, pose and joints, and in which units.

    None means: the defaults of the module docstring (columns found by name,
    the delimiter guessed from the header, units fixed by the format, named
    by the columns or detected).
    """

    time_column: str | None = None
    position_columns: tuple[str, str, str] | None = None
    length_unit: str | None = None
    time_unit: str | None = None
    delimiter: str | None = None
    joint_columns: tuple[str, ...] | None = None
    orientation_columns: tuple[str, str, str, str] | None = None
    angle_unit: str | None = None


def read_log(path: str | Path, fmt: str = "auto", layout: CsvLayout | None = None,
             units: Units | None = None) -> Trace:
    """Read an execution log.

    Parameters
    ----------
    path : str or Path
    fmt : {"auto", "csv", "rtde", "abb"}
    layout : CsvLayout, optional
        For ``csv`` (giving one makes ``auto`` mean ``csv``).
    units : Units, optional
        Declared units (``--units``); they win over the format's.

    Returns
    -------
    Trace
        Times relative to the first sample, s; positions, mm; joints, degrees.

    Raises
    ------
    LogFormatError
        Unreadable file, unknown format, missing column, wrong number of
        fields, a value that is not a finite number, time not increasing,
        fewer than two samples, a unit that cannot be told.
    """
    from ..limits import memory_limit
    from ..scene.files import read_file_bytes

    p = Path(path)
    # a pipe, a device or a file growing for ever is refused, never waited for or read whole
    data, why = read_file_bytes(p, memory_limit()[0])
    if data is None:
        raise LogFormatError(f"{p}: {why}")
    return read_log_bytes(data, str(p), fmt, layout, units)


def read_log_text(text: str, source: str = "log", fmt: str = "auto",
                  layout: CsvLayout | None = None, units: Units | None = None) -> Trace:
    r""":func:`read_log` from the log's text; ``source`` names it in messages.

    Examples
    --------
    >>> trace = read_log_text("time;X;Y;Z\n1000;0.1;0;0.3\n1010;0.2;0;0.3\n",
    ...                       layout=CsvLayout("time", ("X", "Y", "Z"), "m", "ms"))
    >>> trace.times_s.tolist(), trace.positions_mm[1].tolist()
    ([0.0, 0.01], [200.0, 0.0, 300.0])
    """
    return read_log_bytes(text.encode("utf-8"), source, fmt, layout, units)


def read_log_bytes(data: bytes, source: str = "log", fmt: str = "auto",
                   layout: CsvLayout | None = None, units: Units | None = None) -> Trace:
    """:func:`read_log` from the log's bytes; ``source`` names it in messages."""
    declared = _declared(layout, units, source)
    lines = split_lines(data)
    if fmt == "auto" and layout is None and _is_abb_record(_first_text(lines)):
        fmt = "abb"
    header_no = 0 if fmt == "abb" else _header_line(lines, source)
    if fmt == "auto":
        fmt = "csv" if layout is not None else _detect(_line(lines, header_no))
    if fmt not in LOG_FORMATS:
        raise LogFormatError(f"{source}: unknown log format {fmt!r} "
                             f"(one of auto, {', '.join(LOG_FORMATS)})")
    return LOG_FORMATS[fmt](lines, header_no, source, layout, declared)


def _declared(layout: CsvLayout | None, units: Units | None, source: str) -> Units:
    """The declared units, from ``--units`` and the layout's own unit fields."""
    units = units or Units()
    tables = {"length": LENGTH_UNITS_MM, "angle": ANGLE_UNITS_DEG, "time": TIME_UNITS_S}
    found = {}
    for quantity, table in tables.items():
        given = getattr(units, quantity)
        old = getattr(layout, f"{quantity}_unit", None) if layout is not None else None
        for value in (given, old):
            if value is not None and value not in table:
                raise LogFormatError(f"{source}: unknown {quantity} unit {value!r} "
                                     f"({' or '.join(table)})")
        if given is not None and old is not None and given != old:
            raise LogFormatError(f"{source}: {quantity} unit declared twice: {given} and {old}")
        found[quantity] = given if given is not None else old
    return Units(**found)


def _first_text(lines: Lines) -> str:
    for line in lines.head():
        if line.strip():
            return line.decode("utf-8", "replace")
    return ""


def _is_abb_record(line: str) -> bool:
    fields = line.replace("#", " # ").split()
    return fields[:2] in (["#", "0"], ["#", "1"])


def _header_line(lines: Lines, source: str) -> int:
    """The 1-based number of the first line that is neither blank nor a comment."""
    first = lines.first_data_line()
    if first is None:
        raise LogFormatError(f"{source}: empty log (no header line)")
    return first + 1


def _line(lines: Lines, number: int) -> str:
    """Line ``number`` (1-based) of a file's first lines, or of any (a pass over the file)."""
    head = lines.head()
    if number <= len(head):
        return head[number - 1].decode("utf-8", "replace")
    return lines.text(number - 1)


def _detect(header: str) -> str:
    names = set(split_fields(header, guess_delimiter(header)))
    # Any pose or joint column is enough to call it RTDE: a missing one is then named.
    if RTDE_TIME in names and any(n.startswith(("actual_TCP_pose_", "actual_q_"))
                                  for n in names):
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


def _optional(names, wanted, source, number) -> list[int] | None:
    """Places of all ``wanted`` columns, or None when any is missing."""
    found = [_column(names, w, source, number) for w in wanted]
    return None if min(found) < 0 else found


@dataclass(frozen=True)
class _Groups:
    """Where each quantity's columns are (None: not in this log), and their names."""

    time: list[int]
    positions: list[int] | None
    orientations: list[int] | None
    joints: list[int] | None
    names: list[str]


def _read_groups(lines: Lines, header_no: int, source: str, delimiter: str | None,
                 groups: _Groups) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The values of every group's columns on every data line, and the lines' numbers."""
    order = [(key, getattr(groups, key)) for key in ("time", "positions", "orientations",
                                                     "joints")]
    indices = [i for _, places in order if places for i in places]
    wanted = [groups.names[i] for i in indices]
    present = [(key, places) for key, places in order if places]
    values, numbers = read_table(lines, header_no - 1, delimiter, len(groups.names), wanted,
                                 indices, source, widths=[len(places) for _, places in present])
    if len(numbers) < 2:
        raise LogFormatError(f"{source}: {len(numbers)} sample(s); a log needs at least 2")
    return {key: group for (key, _), group in zip(present, values)}, numbers


def _times(raw: np.ndarray, numbers: np.ndarray, source: str, scale: float) -> tuple[
        np.ndarray, tuple[str, ...]]:
    """Sample times relative to the first, s, and the gap warnings."""
    # Relative to the first sample before scaling: a controller clock at
    # 73212.504 s keeps its milliseconds.
    times = (raw - raw[0]) * scale
    steps = np.diff(times)
    lost = np.flatnonzero(~(steps > 0))  # a first time so far away that the rest become one
    if lost.size or not np.isfinite(times[-1]):
        i = int(lost[0]) + 1 if lost.size else len(times) - 1
        raise LogFormatError(
            f"{source}:{numbers[i]}: time {raw[i]:g} cannot be told from the time {raw[i - 1]:g} on line "
            f"{numbers[i - 1]} counted from the first sample's {raw[0]:g}; the log's times span too much")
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
    return times, tuple(warnings)


def _increasing(raw: np.ndarray, numbers: np.ndarray, source: str) -> None:
    bad = np.flatnonzero(np.diff(raw) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise LogFormatError(
            f"{source}:{numbers[i]}: time {raw[i]:g} is not after {raw[i - 1]:g} "
            f"on line {numbers[i - 1]}; times must increase"
        )


def _unit(quantity: str, declared: Units, fixed: tuple[str, str] | None, names: list[str],
          detect, values: np.ndarray, source: str) -> tuple[str, str]:
    """One unit and how it was decided: declared, the format, column names, detection."""
    given = getattr(declared, quantity)
    words = {"length": "lengths", "angle": "joint angles", "time": "times"}[quantity]
    if given is not None:
        return given, f"{words} in {given}: declared"
    if fixed is not None:
        return fixed[0], f"{words} in {fixed[0]}: {fixed[1]}"
    named = unit_in_name(names, quantity, source)
    if named is not None:
        return named, f"{words} in {named}: named by the columns ({', '.join(names)})"
    return detect(values, source)


def _quaternions(values: np.ndarray, numbers: np.ndarray, source: str) -> np.ndarray:
    norms = np.linalg.norm(values, axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_TOLERANCE)
    if bad.size:
        i = int(bad[0])
        raise LogFormatError(f"{source}:{numbers[i]}: the quaternion "
                             f"{', '.join(f'{v:g}' for v in values[i])} has norm "
                             f"{norms[i]:.4g}, not 1")
    return values / norms[:, None]


def _trace(values: dict[str, np.ndarray], numbers: np.ndarray, source: str,
           declared: Units, fixed: dict[str, tuple[str, str]], names: dict[str, list[str]],
           rotation_vectors: bool = False) -> Trace:
    """Convert the groups read to a trace, each unit decided and said."""
    how = []
    _increasing(values["time"][:, 0], numbers, source)
    time_unit, said = _unit("time", declared, fixed.get("time"), names.get("time", []),
                            detect_time, values["time"][:, 0], source)
    how.append(said)
    times, warnings = _times(values["time"][:, 0], numbers, source, TIME_UNITS_S[time_unit])
    positions = length_unit = None
    if "positions" in values:
        length_unit, said = _unit("length", declared, fixed.get("length"),
                                  names.get("positions", []), detect_length, values["positions"],
                                  source)
        how.append(said)
        scale = LENGTH_UNITS_MM[length_unit]
        positions = values["positions"] * scale if scale != 1.0 else values["positions"]
        # Two reductions, no temporary: the far sample is looked for only when there is one.
        if positions.max() > MAX_LENGTH_MM or positions.min() < -MAX_LENGTH_MM:
            # as in a scene: beyond it no distance of the verdicts is a number
            i = int(np.flatnonzero(np.any(np.abs(positions) > MAX_LENGTH_MM, axis=1))[0])
            raise LogFormatError(f"{source}:{numbers[i]}: position {positions[i].tolist()} mm is beyond "
                                 f"±{MAX_LENGTH_MM:g} mm (the log read in {length_unit}); a TCP log stays inside the cell")
    joints = angle_unit = None
    if "joints" in values or rotation_vectors and "orientations" in values:
        angle_values = values.get("joints", np.empty((0, 6)))
        angle_unit, said = _unit("angle", declared, fixed.get("angle"),
                                 names.get("joints", []), detect_angle, angle_values, source)
        how.append(said)
        if "joints" in values:
            joints = values["joints"] * ANGLE_UNITS_DEG[angle_unit]
    orientations = None
    if "orientations" in values:
        if rotation_vectors:
            radians = values["orientations"] * (ANGLE_UNITS_DEG[angle_unit] * np.pi / 180.0)
            orientations = quaternions_from_rotation_vectors(radians)
        else:
            orientations = _quaternions(values["orientations"], numbers, source)
    units = LogUnits(time_unit, length_unit, angle_unit, tuple(how))
    return Trace(times, positions, source, warnings, joints, orientations, units)


ROBTEST_FORMAT = "robtest's own log"


def read_csv_lines(lines: Lines, header_no: int, source: str, layout: CsvLayout | None,
                   declared: Units | None = None) -> Trace:
    """The ``csv`` format (see the module docstring)."""
    layout = layout or CsvLayout()
    declared = declared or _declared(layout, None, source)
    header = _line(lines, header_no)
    delimiter = layout.delimiter or guess_delimiter(header)
    names = split_fields(header, delimiter)
    hint = ("; name the columns (robtest check --time-column T --columns X,Y,Z "
            "--joint-columns J1,...,J6) or give the format (--format rtde)")
    if layout.time_column is not None:
        time = _columns(names, [layout.time_column], source, header_no, hint)
    else:
        time = next(([i] for i in (_column(names, w, source, header_no) for w in TIME_NAMES)
                     if i >= 0), None)
        if time is None:
            _columns(names, ["t"], source, header_no, hint)  # raises, naming it
    joints = _group(names, layout.joint_columns, JOINT_COLUMNS, source, header_no, hint)
    orientations = _group(names, layout.orientation_columns, ORIENTATION_COLUMNS, source,
                          header_no, hint)
    if layout.position_columns is not None or joints is None:
        positions = _columns(names, list(layout.position_columns or ("x", "y", "z")), source,
                             header_no, hint)
    else:
        positions = _optional(names, ["x", "y", "z"], source, header_no)
    groups = _Groups(time, positions, orientations, joints, names)
    values, numbers = _read_groups(lines, header_no, source, delimiter, groups)
    fixed = {}
    if delimiter == "," and _is_robtest_header(names):
        fixed = {"time": ("s", ROBTEST_FORMAT), "length": ("mm", ROBTEST_FORMAT),
                 "angle": ("deg", ROBTEST_FORMAT)}
    column_names = {key: [names[i] for i in places] for key, places in
                    (("time", time), ("positions", positions), ("joints", joints)) if places}
    return _trace(values, numbers, source, declared, fixed, column_names)


def _group(names, given, default, source, number, hint) -> list[int] | None:
    """Places of a group of columns: the given names (required) or the default (if all there)."""
    if given is not None:
        return _columns(names, list(given), source, number, hint)
    return _optional(names, list(default), source, number)


def _is_robtest_header(names: list[str]) -> bool:
    rest = names[4:]
    if names[:4] != list(ROBTEST_COLUMNS):
        return False
    if rest[:4] == list(ORIENTATION_COLUMNS):
        rest = rest[4:]
    return rest in ([], list(JOINT_COLUMNS))


RTDE_FORMAT = "UR RTDE recordings are SI (the recording does not say; RTDE's interface is)"


def read_rtde_lines(lines: Lines, header_no: int, source: str, layout: CsvLayout | None = None,
                    declared: Units | None = None) -> Trace:
    """The ``rtde`` format (see the module docstring); ``layout`` is ignored."""
    declared = declared or Units()
    header = _line(lines, header_no)
    delimiter = guess_delimiter(header)
    names = split_fields(header, delimiter)
    hint = " (a UR RTDE recording)"
    time = _columns(names, [RTDE_TIME], source, header_no, hint)
    joints = _optional(names, list(RTDE_JOINTS), source, header_no)
    if joints is None or any(n.startswith("actual_TCP_pose_") for n in names):
        positions = _columns(names, list(RTDE_POSITION), source, header_no, hint)
    else:
        positions = None
    rotation = _optional(names, list(RTDE_ROTATION), source, header_no)
    groups = _Groups(time, positions, rotation, joints, names)
    values, numbers = _read_groups(lines, header_no, source, delimiter, groups)
    fixed = {"time": ("s", RTDE_FORMAT), "length": ("m", RTDE_FORMAT),
             "angle": ("rad", RTDE_FORMAT)}
    return _trace(values, numbers, source, declared, fixed, {}, rotation_vectors=True)


ABB_RECORD = "'# 0 <date> <time> <t> x y z q1 q2 q3 q4'"
ABB_JOINT_RECORD = "'# 1 <t> j1 ... j6'"
ABB_LINE = f"expected {ABB_RECORD} or {ABB_JOINT_RECORD}"
ABB_FORMAT = "the ABB RAPID logger writes CRobT (mm) and CJointT (degrees)"
#: Fields of an ABB Cartesian record, counted from its "0": t, x, y, z, q1 .. q4.
ABB_TXYZ = [3, 4, 5, 6]
ABB_QUATERNION = [7, 8, 9, 10]
#: Fields of an ABB joint record, counted from its "1": t, j1 .. j6.
ABB_JOINT_FIELDS = [1, 2, 3, 4, 5, 6, 7]
#: Byte -> does it separate the fields of ABB records (blanks, and '#').
_ABB_SEPARATOR = np.zeros(256, dtype=bool)
_ABB_SEPARATOR[[9, 10, 11, 12, 13, 32, ord("#")]] = True
_HASH_TO_NEWLINE = bytes.maketrans(b"#", b"\n")


def _abb_line_problem(line: str, where: str) -> str | None:
    """What is wrong with one line of an ABB log, record by record; None if nothing."""
    records = [r.replace(",", " ").split() for r in line.split("#")[1:]]
    if line.split("#")[0].strip() or not records:
        return f"{where}: {ABB_LINE}"
    for record in records:
        if record[:1] == ["1"]:
            if len(record) < 8:
                return f"{where}: expected {ABB_JOINT_RECORD}, got '#{' '.join(record)}'"
            for column, text in zip(("t", *JOINT_COLUMNS), record[1:8]):
                problem = value_problem(text, f"{where}: {column}")
                if problem:
                    return problem
            continue
        if record[:1] != ["0"] or len(record) < 7:
            return f"{where}: expected {ABB_RECORD}, got '#{' '.join(record)}'"
        for column, text in zip(("t", "x", "y", "z", "q1", "q2", "q3", "q4"), record[3:11]):
            problem = value_problem(text, f"{where}: {column}")
            if problem:
                return problem
    return None


def _abb_records(lines: Lines) -> dict[str, np.ndarray]:
    """Every ``#`` record of an ABB log: its line, its kind, its field count, the bytes.

    ``kind`` is the record's first field when that is ``0`` or ``1``, else -1.
    """
    data = lines.data.replace(b",", b" ")  # same length: offsets hold
    buffer = np.frombuffer(data, dtype=np.uint8)
    marks = np.flatnonzero(buffer == ord("#"))
    line = np.searchsorted(lines.starts, marks, side="right") - 1
    starts = marks + 1
    ends = np.minimum(np.append(marks[1:], len(data)), lines.ends[line])
    fields = np.zeros(len(marks), dtype=np.int64)
    first = np.full(len(marks), len(data), dtype=np.int64)
    for lo in range(0, len(buffer), CHUNK_BYTES):
        block = buffer[lo:lo + CHUNK_BYTES]
        solid = ~_ABB_SEPARATOR[block]
        before = not _ABB_SEPARATOR[buffer[lo - 1]] if lo else False
        hits = np.flatnonzero(solid & ~np.concatenate([[before], solid[:-1]])) + lo
        owner = np.searchsorted(starts, hits, side="right") - 1
        inside = owner >= 0
        inside[inside] = hits[inside] < ends[owner[inside]]  # not text after the record's line
        hits, owner = hits[inside], owner[inside]
        fields += np.bincount(owner, minlength=len(marks))
        owners, at = np.unique(owner, return_index=True)
        first[owners] = np.minimum(first[owners], hits[at])
    if not len(data):
        return {"line": line, "kind": fields, "fields": fields, "data": data}
    head = buffer[np.minimum(first, len(data) - 1)]
    alone = (first + 1 >= ends) | _ABB_SEPARATOR[buffer[np.minimum(first + 1, len(data) - 1)]]
    kind = np.where((fields > 0) & alone & (head == ord("0")), 0,
                    np.where((fields > 0) & alone & (head == ord("1")), 1, -1))
    return {"line": line, "kind": kind, "fields": fields, "data": data}


def _abb_numbers(records: dict, chosen: np.ndarray,
                 indices: list[int]) -> tuple[np.ndarray, int | None]:
    """Fields ``indices`` (counted from the record's kind) of records ``chosen``.

    Returns the values and the first of ``chosen`` holding a field that is
    not a finite number (None when all are).
    """
    if not chosen.size:
        return np.empty((0, len(indices))), None
    # '#' -> newline puts each record on a line of its own: record i (all
    # records counted) is then line line[i] + i + 1 of the new text.
    split = split_lines(records["data"].translate(_HASH_TO_NEWLINE))
    rows = records["line"][chosen] + chosen + 1
    width = int(records["fields"][chosen].max())
    return parse_rows(split, rows, None, width, indices)


def read_abb_lines(lines: Lines, header_no: int, source: str, layout: CsvLayout | None = None,
                   declared: Units | None = None) -> Trace:
    """The ``abb`` format (see the module docstring); ``layout`` is ignored."""
    declared = declared or Units()
    records = _abb_records(lines)
    line, kind, fields = records["line"], records["kind"], records["fields"]
    # The first line that breaks the format, found without reading a number.
    not_records = np.flatnonzero(~lines.skipped)
    short = ((kind == 0) & (fields < 7)) | ((kind == 1) & (fields < 8))
    broken = np.flatnonzero((kind < 0) | short)
    stop = min(int(not_records[0]) if not_records.size else len(lines),
               int(line[broken[0]]) if broken.size else len(lines))
    cartesian = np.flatnonzero((kind == 0) & (line < stop))
    joint = np.flatnonzero((kind == 1) & (line < stop))
    with_quaternion = bool(cartesian.size) and bool(np.all(fields[cartesian] >= 11))
    pose, bad_pose = _abb_numbers(records, cartesian,
                                  ABB_TXYZ + (ABB_QUATERNION if with_quaternion else []))
    angles, bad_joint = _abb_numbers(records, joint, ABB_JOINT_FIELDS)
    for chosen, bad in ((cartesian, bad_pose), (joint, bad_joint)):
        if bad is not None:
            stop = min(stop, int(line[chosen[bad]]))
    if stop < len(lines):
        where = f"{source}:{stop + 1}"
        raise LogFormatError(_abb_line_problem(lines.text(stop), where) or f"{where}: {ABB_LINE}")
    values: dict[str, np.ndarray] = {}
    if cartesian.size:
        numbers = line[cartesian] + 1
        values = {"time": pose[:, :1], "positions": pose[:, 1:4]}
        if with_quaternion:
            values["orientations"] = pose[:, 4:8]
        if joint.size:
            values["joints"] = _paired_joints(pose[:, 0], angles, line[joint] + 1, numbers,
                                              source)
    else:
        numbers = line[joint] + 1
        values = {"time": angles[:, :1], "joints": angles[:, 1:]}
    if len(numbers) < 2:
        raise LogFormatError(f"{source}: {len(numbers)} sample(s); a log needs at least 2")
    fixed = {"time": ("s", ABB_FORMAT), "length": ("mm", ABB_FORMAT),
             "angle": ("deg", ABB_FORMAT)}
    return _trace(values, numbers, source, declared, fixed, {})


def _paired_joints(times: np.ndarray, angles: np.ndarray, joint_numbers: np.ndarray,
                   numbers: np.ndarray, source: str) -> np.ndarray:
    """The joint record of each Cartesian record's time (the logger writes both per sample)."""
    if len(angles) == len(times) and np.array_equal(angles[:, 0], times):
        return angles[:, 1:]
    order = np.argsort(angles[:, 0], kind="stable")
    at = np.clip(np.searchsorted(angles[order, 0], times), 0, len(angles) - 1)
    found = angles[order[at], 0] == times
    if not found.all():
        i = int(np.flatnonzero(~found)[0])
        raise LogFormatError(f"{source}:{numbers[i]}: no joint record at t = {times[i]:g} "
                             f"(joint records are paired with Cartesian ones by time)")
    if len(angles) != len(times):
        extra = np.setdiff1d(np.arange(len(angles)), order[at])
        raise LogFormatError(f"{source}:{joint_numbers[extra[0]]}: a joint record at t = "
                             f"{angles[extra[0], 0]:g} that no Cartesian record has")
    return angles[order[at], 1:]


#: Log format name -> reader of (lines, header line number, source, layout, declared units).
def read_abb_mpe(lines: Lines, header_no: int, source: str, layout: CsvLayout | None = None,
                 declared: Units | None = None) -> Trace:
    """The ``abb_mpe`` format: abb_motion_program_exec's joint log (:mod:`.abb_mpe_log`)."""
    from .abb_mpe_log import read_abb_mpe_lines

    return read_abb_mpe_lines(lines, header_no, source, layout, declared)


LOG_FORMATS = {"csv": read_csv_lines, "rtde": read_rtde_lines, "abb": read_abb_lines, "abb_mpe": read_abb_mpe}
