"""Reading a file a user named, within limits: a regular file of at most N bytes.

Contract: :func:`read_file_text` returns the text of a file (and
:func:`read_file_bytes` its bytes, for binary formats such as STL), or None
and why it cannot be read, in words that hold no byte of the file (the name of a
file given by mistake, say ``/proc/self/environ``, must not print its
content). It never blocks and never reads more than ``max_bytes + 1``
bytes: a FIFO, a device (``/dev/zero``, ``/dev/urandom``), a socket or a
folder is refused before reading, a file that grows while read is cut and
refused. Text is UTF-8 (a byte-order mark is dropped) or, where a format
allows it, Latin-1; a NUL byte means it is not a text file.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path

from .limits import format_bytes

__all__ = ["read_file_text", "read_file_bytes", "FileAccess"]

#: What a file that is not a regular one is, by its stat mode.
_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (a named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)

_CHUNK = 1 << 20


@dataclass(frozen=True)
class FileAccess:
    """How a scene reads the files it names: relative names resolve against
    ``base_dir`` (None: the current folder); files beyond ``max_bytes`` are refused."""

    base_dir: Path | None
    max_bytes: int

    def resolve(self, name: str) -> Path:
        """The path of the file a scene names ``name``."""
        path = Path(name).expanduser()
        if not path.is_absolute() and self.base_dir is not None:
            path = Path(self.base_dir) / path
        return path


def read_file_text(
    path: str | Path, max_bytes: int, encodings: tuple[str, ...] = ("utf-8-sig",)
) -> tuple[str | None, str | None]:
    """``(text, None)``, or ``(None, why)`` when the file cannot be read as text.

    Parameters
    ----------
    path : str or Path
    max_bytes : int
        Larger files are refused (the message names the limit).
    encodings : tuple of str
        Tried in order; the first that decodes the whole file wins.

    Returns
    -------
    (str, None) or (None, str)
        ``why`` is a short phrase without the file's name: ``no such file``,
        ``is a folder, not a file``, ``is a FIFO (a named pipe), not a
        regular file``, ``is larger than the limit of 64.0 MiB``, ``not a
        UTF-8 text file``, ``not a text file (it holds NUL bytes)``,
        ``cannot read (Permission denied)``.

    Examples
    --------
    >>> read_file_text("/dev/zero", 1000)
    (None, 'is a character device, not a regular file')
    >>> read_file_text("/no/such/file", 1000)
    (None, 'no such file')
    """
    data, why = read_file_bytes(path, max_bytes)
    if data is None:
        return None, why
    if b"\x00" in data:
        return None, "not a text file (it holds NUL bytes)"
    for encoding in encodings:
        try:
            return data.decode(encoding), None
        except UnicodeDecodeError:
            continue
    return None, "not a UTF-8 text file"


def read_file_bytes(path: str | Path, max_bytes: int) -> tuple[bytes | None, str | None]:
    """``(data, None)``, or ``(None, why)`` when the file cannot be read (the rules of
    :func:`read_file_text`, for any bytes: an execution log, a result file).

    Parameters
    ----------
    path : str or Path
    max_bytes : int
        Larger files are refused (the message names the limit).

    Returns
    -------
    (bytes, None) or (None, str)
        ``why`` as for :func:`read_file_text`, without the text encodings' reasons.

    Examples
    --------
    >>> read_file_bytes("/dev/zero", 1000)
    (None, 'is a character device, not a regular file')
    """
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer; it changes
        # nothing for a regular file.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        return None, "no such file"
    except IsADirectoryError:
        return None, "is a folder, not a file"
    except OSError as exc:
        return None, f"cannot read ({exc.strerror})"
    try:
        status = os.fstat(fd)
        mode = status.st_mode
        if not stat.S_ISREG(mode):
            kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
            if kind == "a folder":
                return None, "is a folder, not a file"
            return None, f"is {kind}, not a regular file"
        data = _read_at_most(fd, max_bytes + 1, status.st_size)
    except OSError as exc:
        return None, f"cannot read ({exc.strerror})"
    finally:
        os.close(fd)
    if len(data) > max_bytes:
        return None, f"is larger than the limit of {format_bytes(max_bytes)}"
    return data, None


def _read_at_most(fd: int, limit: int, size: int) -> bytes:
    """Up to ``limit`` bytes of ``fd``, whose size is said to be ``size``.

    The said size is read at once (one copy, not chunks joined: 70 ms less
    for a log of 80 MB), and then on to the end: a file that grows, and the
    files in /proc, whose size is said to be 0, are read whole all the same.
    """
    chunks = []
    left = limit
    while left > 0:
        chunk = os.read(fd, min(left, max(_CHUNK, size + 1) if not chunks else _CHUNK))
        if not chunk:
            break
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)
