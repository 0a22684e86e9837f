"""Typed, located access to a scene's plain data, collecting every problem.

Contract: a :class:`Field` is one value of the scene with its path; its
readers (:meth:`Field.number`, :meth:`Field.vector`, ...) return the checked
value, or None after adding a located problem to the shared
:class:`Problems`. Nothing raises until :meth:`Problems.raise_if_any`, so a
scene's problems are all reported at once. A value that is absent reads as
its default, or as None with a "required" problem when it has no default.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import SceneError
from ..tolerances import QUATERNION_NORM_TOLERANCE
from .files import FileAccess, read_file_bytes
from .limits import MAX_FILE_BYTES
from .yamlsource import format_path

__all__ = [
    "MISSING",
    "Problems",
    "Field",
    "describe",
    "format_number",
    "unknown_key_message",
    "did_you_mean",
    "checked_quaternion",
]



class _Missing:
    def __repr__(self) -> str:
        return "MISSING"


#: The value of a key the user did not write.
MISSING: Any = _Missing()


def describe(value) -> str:
    """How a wrong value is shown in a message: ``true``, ``'abc'``, ``a list``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."  # a message, not a dump


@dataclass
class Problems:
    """Every problem of one scene, each located as ``file:line: path: message``.

    ``file`` names the scene in messages (None for data not read from a
    file); ``lines`` maps paths to 1-based lines (empty without a file).
    They are raised in reading order: the scene file first, then each other
    file in the order it was first named, by line (ties keep the order found).
    """

    file: str | None = None
    lines: dict[tuple, int] = field(default_factory=dict)
    items: list[str] = field(default_factory=list)
    #: What was read but left out, located as problems are; never raised.
    warnings: list[str] = field(default_factory=list)
    _places: list[tuple[str | None, int]] = field(default_factory=list, repr=False)

    def add(self, path: tuple, message: str) -> None:
        """Add ``message`` about the value at ``path`` (the nearest known line is used)."""
        line = self._line(path)
        where = "" if self.file is None else f"{self.file}:{line}: " if line else f"{self.file}: "
        self._append(self.file, line, f"{where}{format_path(path)}: {message}")

    def add_in_file(self, file: str, line: int | None, message: str) -> None:
        """Add a problem located in another file (a CSV table, a RAPID module), or in the scene's."""
        where = f"{file}:{line}" if line is not None else file
        self._append(file, line, f"{where}: {message}")

    def warn_in_file(self, file: str, line: int | None, message: str) -> None:
        """Add a warning located in another file (``file:line: message``)."""
        self.warnings.append(f"{file}:{line}: {message}" if line is not None else f"{file}: {message}")

    def _append(self, file: str | None, line: int | None, text: str) -> None:
        self.items.append(text)
        self._places.append((file, line or 0))

    def _line(self, path: tuple) -> int | None:
        for end in range(len(path), -1, -1):
            line = self.lines.get(path[:end])
            if line is not None:
                return line
        return None

    def raise_if_any(self) -> None:
        """Raise one :class:`SceneError` holding every problem, if there are any."""
        if not self.items:
            return
        if len(self._places) != len(self.items):  # appended to by hand: keep that order
            raise SceneError(self.items)
        rank = {self.file: 0}
        for file, _ in self._places:
            rank.setdefault(file, len(rank))
        order = sorted(range(len(self.items)), key=lambda i: (rank[self._places[i][0]], self._places[i][1]))
        raise SceneError([self.items[i] for i in order])


@dataclass
class Field:
    """The value at ``path`` in the scene (``MISSING`` when the user did not write it).

    It is the :class:`robtest.shapes.FieldReader` the shape parsers read through.
    ``files`` says how the files the scene names are read (its folder and
    size limit; the current folder and the default limit when None).
    """

    value: Any
    path: tuple
    problems: Problems
    files: FileAccess | None = None

    # How values are shown in messages, for the parsers given a Field (the
    # shapes' parsers, which do not import this module).
    @staticmethod
    def describe(value) -> str:
        """:func:`describe` (module level): how a wrong value is shown in a message."""
        return describe(value)

    @staticmethod
    def format_number(value: float) -> str:
        """:func:`format_number` (module level): a number as shown in a message."""
        return format_number(value)

    @property
    def missing(self) -> bool:
        return self.value is MISSING

    def report(self, message: str) -> None:
        """Add a problem about this value."""
        self.problems.add(self.path, message)

    def at(self, key) -> "Field":
        """The child ``key`` of a mapping or index of a list (``MISSING`` if absent)."""
        if isinstance(self.value, dict):
            value = self.value.get(key, MISSING)
        elif isinstance(self.value, list) and isinstance(key, int) and 0 <= key < len(self.value):
            value = self.value[key]
        else:
            value = MISSING
        return Field(value, self.path + (key,), self.problems, self.files)

    def items(self) -> list["Field"]:
        """The elements of a list, as fields (empty when not a list)."""
        if not isinstance(self.value, list):
            return []
        return [self.at(i) for i in range(len(self.value))]

    def mapping(self, required: tuple[str, ...] = (), optional: tuple[str, ...] = ()) -> bool:
        """Check this is a mapping with every ``required`` key and no key beyond ``optional``.

        Unknown keys are reported with the closest allowed key, when close.
        Returns False when the value is not a mapping at all.
        """
        if self.missing:
            return False
        if not isinstance(self.value, dict):
            self.report(f"must be a mapping, got {describe(self.value)}")
            return False
        allowed = tuple(required) + tuple(optional)
        for key in self.value:
            if key not in allowed:
                self.at(key).report(unknown_key_message(key, allowed))
        for key in required:
            if key not in self.value:
                self.at(key).report("required, missing")
        return True

    def _absent(self, default):
        if default is MISSING:
            self.report("required, missing")
        return None if default is MISSING else default

    def number(
        self,
        *,
        minimum: float | None = None,
        above: float | None = None,
        maximum: float | None = None,
        default=MISSING,
    ):
        """A finite number (bool is not one), ``>= minimum``, ``> above`` and ``<= maximum`` when given."""
        if self.missing:
            return self._absent(default)
        value = self.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.report(f"must be a number, got {describe(value)}")
            return None
        try:
            value = float(value)
        except OverflowError:  # an integer beyond any float
            value = math.inf
        if not math.isfinite(value):
            self.report(f"must be a finite number, got {describe(self.value)}")
            return None
        if minimum is not None and value < minimum:
            self.report(f"must be >= {format_number(minimum)}, got {format_number(value)}")
            return None
        if above is not None and value <= above:
            self.report(f"must be > {format_number(above)}, got {format_number(value)}")
            return None
        if maximum is not None and value > maximum:
            self.report(f"must be <= {format_number(maximum)}, got {format_number(value)}")
            return None
        return value

    def integer(self, *, minimum: int | None = None, maximum: int | None = None, default=MISSING):
        """An integer (``3.0`` is accepted, ``3.5`` and ``true`` are not), ``>= minimum``, ``<= maximum``."""
        if self.missing:
            return self._absent(default)
        value = self.value
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            self.report(f"must be an integer, got {describe(self.value)}")
            return None
        if minimum is not None and value < minimum:
            self.report(f"must be an integer >= {minimum}, got {value}")
            return None
        if maximum is not None and value > maximum:
            self.report(f"must be <= {maximum}, got {value}")
            return None
        return value

    def text(self, *, default=MISSING, nonempty: bool = True):
        """A string (a number is not silently turned into one: quote it)."""
        if self.missing:
            return self._absent(default)
        if not isinstance(self.value, str):
            hint = " (quote it)" if isinstance(self.value, (int, float, bool)) else ""
            self.report(f"must be a string, got {describe(self.value)}{hint}")
            return None
        if nonempty and not self.value.strip():
            self.report("must not be empty")
            return None
        return self.value

    def vector(self, size: int = 3, *, default=MISSING):
        """A list of ``size`` finite numbers, as a ``(size,) float`` array."""
        if self.missing:
            return self._absent(default)
        if not isinstance(self.value, list) or len(self.value) != size:
            self.report(f"must be a list of {size} numbers, got {describe(self.value)}")
            return None
        if all(type(v) is float and math.isfinite(v) or type(v) is int and -1e308 < v < 1e308
               for v in self.value):  # bool is no number
            return np.array(self.value, dtype=float)  # the usual case, at once (a plan has 100,000)
        values = [item.number() for item in self.items()]
        if any(v is None for v in values):
            return None
        return np.array(values, dtype=float)

    def file_bytes(self) -> tuple[str, bytes] | None:
        """``(name, data)`` of the file this string names, or None after reporting why it cannot be read.

        The name resolves against the scene's folder; the file is read within
        the scene's size limit (:class:`~.files.FileAccess`).
        """
        name = self.text()
        if name is None:
            return None
        files = self.files or FileAccess(None, MAX_FILE_BYTES)
        path = files.resolve(name)
        data, why = read_file_bytes(path, files.max_bytes)
        if data is None:
            self.report(f"{why}: {path}")
            return None
        return name, data

    def quaternion(self, *, default=MISSING):
        """A unit quaternion ``[w, x, y, z]``, normalised; its norm must be within 1e-3 of 1."""
        if self.missing:
            return self._absent(default)
        q = self.vector(4)
        if q is None:
            return None
        return checked_quaternion(q, self.report)


def checked_quaternion(q: np.ndarray, report) -> tuple[float, float, float, float] | None:
    """``q`` ``(4,) float`` normalised, or None after ``report(message)`` when its norm is off."""
    with np.errstate(over="ignore"):  # a huge component: the norm is inf, and reported
        norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        report(
            f"quaternion [w, x, y, z] must have norm 1 (within {QUATERNION_NORM_TOLERANCE:g}), "
            f"got norm {norm:.6g}"
        )
        return None
    w, x, y, z = (float(v) for v in q / norm)
    return (w, x, y, z)


def did_you_mean(word, choices) -> str:
    """`` (did you mean 'radius'?)`` when one of ``choices`` is close to ``word``, else ``""``."""
    close = difflib.get_close_matches(str(word), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_key_message(key, allowed, what: str = "key") -> str:
    """``unknown key 'radus' (did you mean 'radius'?)``, with the allowed keys when none is close."""
    hint = did_you_mean(key, allowed)
    if hint:
        return f"unknown {what} {str(key)!r}{hint}"
    return f"unknown {what} {str(key)!r} (allowed: {', '.join(map(str, allowed))})"


def format_number(value: float) -> str:
    """``5`` for 5.0, ``0.25`` for 0.25: as short as it is exact."""
    value = float(value)
    return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)
