"""The joint log of abb_motion_program_exec, as the script robtest exports writes it.

Contract: the format ``abb_mpe`` is a CSV file whose header starts with
``timestamp,cmd_num,J1,J2,J3,J4,J5,J6`` (:data:`LOG_HEADER`, the columns of
the library's ``MotionProgramResultLog``): ``timestamp`` in seconds from the
controller's logger start, ``cmd_num`` the motion command being executed,
``J1`` ... ``J6`` the joints in degrees. These units are the library's
(its documentation states them), so nothing is detected; a log with another
header is not this format. The trace holds times from the first sample and
the joints; ``cmd_num`` is not kept.
"""

from __future__ import annotations

from ..errors import LogFormatError
from .columns import Lines, guess_delimiter, split_fields
from .readers import CsvLayout, read_csv_lines
from .trace import Trace
from .units import Units

__all__ = ["LOG_HEADER", "is_abb_mpe_header", "read_abb_mpe_lines"]

#: The first columns of the library's log.
LOG_HEADER = ("timestamp", "cmd_num", "J1", "J2", "J3", "J4", "J5", "J6")


def is_abb_mpe_header(header: str) -> bool:
    """True when a header line is the library's log header.

    Examples
    --------
    >>> is_abb_mpe_header("timestamp,cmd_num,J1,J2,J3,J4,J5,J6"), is_abb_mpe_header("t,x,y,z")
    (True, False)
    """
    return tuple(split_fields(header, guess_delimiter(header))[:len(LOG_HEADER)]) == LOG_HEADER


def read_abb_mpe_lines(lines: Lines, header_no: int, source: str, layout: CsvLayout | None = None,
                       declared: Units | None = None) -> Trace:
    """The ``abb_mpe`` format (see the module docstring).

    Raises
    ------
    LogFormatError
        The header is not the library's, or a row is broken (as for ``csv``).
    """
    header = lines.head()[header_no - 1].decode("utf-8", "replace") if header_no <= len(lines.head()) \
        else lines.text(header_no - 1)
    if not is_abb_mpe_header(header):
        raise LogFormatError(f"{source}:{header_no}: not an abb_motion_program_exec log "
                             f"(the header must start with {','.join(LOG_HEADER)})")
    declared = declared or Units()
    columns = CsvLayout(time_column="timestamp", joint_columns=LOG_HEADER[2:], delimiter=guess_delimiter(header))
    # the library's units, unless the user declared others (--units wins, as for every format)
    units = Units(time=declared.time or "s", length=declared.length, angle=declared.angle or "deg")
    return read_csv_lines(lines, header_no, source, columns, units)
