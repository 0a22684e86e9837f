"""What robtest may compute: a memory limit checked before allocating, by estimate.

Contract: before it allocates what grows with its input (the ``n x n``
arrays of a graph and its search, the samples of a simulated log, the rows
of a log), a command estimates the bytes it needs and calls
:func:`require_memory`, which raises :class:`~robtest.errors.LimitError`
(exit status 2, nothing written) when the estimate exceeds the memory
limit: the message names the estimate, the limit and the options to change.
The limit is the one :func:`memory_budget` sets (``robtest --max-memory``)
or by default :data:`MEMORY_FRACTION` of this machine's memory (its
container's when lower, :func:`machine_memory_bytes`). Estimates are
measured peaks per unit of work, kept as the constants below.
"""

from __future__ import annotations

import math
import os
import re
import stat
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from .errors import LimitError

__all__ = [
    "MEMORY_FRACTION",
    "GRAPH_PAIR_BYTES",
    "PLAN_PAIR_BYTES",
    "SAMPLE_BYTES",
    "ARM_SAMPLE_BYTES",
    "LOG_ROW_BYTES",
    "SCENE_ITEM_BYTES",
    "machine_memory_bytes",
    "memory_limit",
    "memory_budget",
    "require_memory",
    "parse_size",
    "format_bytes",
    "log_rows",
    "require_disk",
    "MAX_WORKERS",
]

#: The most threads or processes a run may be asked for (``--workers``, ``-j``, a campaign's
#: ``workers``): more is a slip, which the solver would meet with a crash, a cluster with a
#: swarm of processes.
MAX_WORKERS = 256

#: Share of this machine's memory a command may plan to use by default.
MEMORY_FRACTION = 0.5

#: Bytes per ordered pair of points at the peak of building a graph, its
#: scene's cost matrix included (measured: 22 at 2,000 and 3,000 points).
GRAPH_PAIR_BYTES = 24

#: Bytes per ordered pair of points at the peak of a plan: the graph and the
#: search's models (measured with CP-SAT: 69-73 at 1,000 and 2,000 points).
PLAN_PAIR_BYTES = 80

#: Bytes per sample of a simulated log at its peak: times, positions, the
#: faults' temporaries and the CSV text (measured: 340, with or without faults).
SAMPLE_BYTES = 400

#: The same with the plan's arm: poses, joints, orientations, IK and the wider
#: CSV rows (measured: 1,170-1,230 on the bundled IRB 2400 cell at 1 and 4 ms).
ARM_SAMPLE_BYTES = 1500

#: Bytes per point or zone of a random scene (``robtest random``) with its YAML
#: text (measured: 3,000 a point at 100,000 points, 4,700 a zone).
SCENE_ITEM_BYTES = 5000

#: Bytes per row of an execution log while it is read and judged (measured for
#: 2,000,000 rows: 220 with the TCP's 4 columns, 570 with 14, pose and joints, read in
#: parts on 2 cores; a row of text is 25-130 bytes).
LOG_ROW_BYTES = 600

#: Where a cgroup (a container) may cap the memory below the machine's.
_CGROUP_LIMITS = ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes")

_budget: ContextVar[int | None] = ContextVar("robtest_memory_budget", default=None)


def machine_memory_bytes() -> int:
    """The memory this process may use: the machine's, or its container's limit when lower.

    Examples
    --------
    >>> machine_memory_bytes() > 2**20
    True
    """
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # a platform without these names
        total = 8 * 2**30
    for name in _CGROUP_LIMITS:
        try:
            text = Path(name).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return total


def memory_limit() -> tuple[int, str]:
    """The memory limit in bytes, and how a message names it.

    Examples
    --------
    >>> with memory_budget(2**30):
    ...     memory_limit()
    (1073741824, 'the memory limit 1.0 GiB (--max-memory)')
    """
    chosen = _budget.get()
    if chosen is not None:
        return chosen, f"the memory limit {format_bytes(chosen)} (--max-memory)"
    machine = machine_memory_bytes()
    limit = int(machine * MEMORY_FRACTION)
    return limit, (f"the memory limit {format_bytes(limit)} ({MEMORY_FRACTION:.0%} of this "
                   f"machine's {format_bytes(machine)})")


@contextmanager
def memory_budget(limit_bytes: int | None) -> Iterator[None]:
    """Within the block, :func:`memory_limit` is ``limit_bytes`` (None: the default)."""
    token = _budget.set(limit_bytes)
    try:
        yield
    finally:
        _budget.reset(token)


def require_memory(needed_bytes: float, what: str, change: str) -> None:
    """Raise LimitError unless ``needed_bytes`` fits the memory limit.

    Parameters
    ----------
    needed_bytes : float
        The estimate (may be inf).
    what : str
        What needs it: ``"the graph of 20000 points (400,000,000 pairs)"``.
    change : str
        What the user can change besides the limit: ``"use fewer points"``.

    Raises
    ------
    LimitError
        The estimate is above the limit.

    Examples
    --------
    >>> with memory_budget(2**20):
    ...     require_memory(3 * 2**20, "the log", "use a longer --period-ms")
    Traceback (most recent call last):
    ...
    robtest.errors.LimitError: the log needs about 3.0 MiB, above the memory limit 1.0 MiB (--max-memory): use a longer --period-ms, or set --max-memory (for example --max-memory 4M)
    """
    limit, named = memory_limit()
    if needed_bytes <= limit:
        return
    if not needed_bytes < 2**60:  # an exabyte, or inf: no limit would help
        raise LimitError(f"{what} needs more memory than any machine has: {change}")
    raise LimitError(f"{what} needs about {format_bytes(needed_bytes)}, above {named}: {change}, "
                     f"or set --max-memory (for example --max-memory {_suggested(needed_bytes)})")


def _suggested(needed: float) -> str:
    for unit, size in (("T", 2**40), ("G", 2**30), ("M", 2**20)):
        if needed >= size:
            return f"{math.ceil(needed * 1.25 / size)}{unit}"
    return "1M"


_SIZE = re.compile(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([a-zA-Z%]*)\s*")
_UNITS = {"": 1, "b": 1, "k": 2**10, "kb": 2**10, "kib": 2**10, "m": 2**20, "mb": 2**20,
          "mib": 2**20, "g": 2**30, "gb": 2**30, "gib": 2**30, "t": 2**40, "tb": 2**40, "tib": 2**40}


def parse_size(text: str) -> int:
    """``--max-memory``: bytes from ``4G``, ``512M``, ``1.5GiB``, ``2e9`` or ``80%`` (of this machine).

    Units are binary (``1K`` = 1024 bytes).

    Raises
    ------
    ValueError
        Not a size, or not above 0.

    Examples
    --------
    >>> parse_size("4G"), parse_size("1.5 MiB"), parse_size("1000")
    (4294967296, 1572864, 1000)
    """
    match = _SIZE.fullmatch(text)
    unit = match.group(2).lower() if match else None
    if match is None or (unit not in _UNITS and unit != "%"):
        raise ValueError(f"expected a size such as 4G, 512M or 50%, got {text!r}")
    value = float(match.group(1))
    size = value / 100 * machine_memory_bytes() if unit == "%" else value * _UNITS[unit]
    if not (math.isfinite(size) and size >= 1):
        raise ValueError(f"must be at least 1 byte, got {text!r}")
    return int(size)


def format_bytes(count: float) -> str:
    """``1.5 GiB``, ``12.0 MiB``, ``512 bytes``.

    Examples
    --------
    >>> format_bytes(3 * 2**29), format_bytes(100)
    ('1.5 GiB', '100 bytes')
    """
    for unit, size in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if count >= size:
            return f"{count / size:.1f} {unit}"
    return f"{int(count)} bytes"


def require_disk(path: str | Path, needed_bytes: float, what: str) -> None:
    """Raise LimitError when the file system of ``path`` (a file to write) has less free space.

    Raises
    ------
    LimitError
        ``needed_bytes`` is more than the free space.
    """
    folder = Path(path).parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent  # an output folder that will be created
    try:
        info = os.statvfs(folder)
    except (OSError, AttributeError):
        return  # writing will say what is wrong
    free = info.f_bavail * info.f_frsize
    if needed_bytes > free:
        raise LimitError(f"{what} needs about {format_bytes(needed_bytes)}, and {folder} has "
                         f"{format_bytes(free)} free: free some space or write it elsewhere")


#: Bytes of a log's head read to measure its rows' length.
_LOG_HEAD = 1 << 16


def log_rows(path: str | Path) -> float:
    """About how many rows the log at ``path`` has (0 if it cannot be sized).

    Counted from the file's size and the length of its first rows; what is
    not a regular file (a pipe) is left to the reader.
    """
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            return 0.0  # a pipe or a device: opening it here could wait for ever
        with open(path, "rb") as fh:
            head = fh.read(_LOG_HEAD)
    except OSError:
        return 0.0  # the reader says why it cannot read it
    size = info.st_size
    if not head:
        return 0.0
    lines = head.count(b"\n") or 1
    return size / (len(head) / lines)
