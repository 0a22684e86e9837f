"""The cloud of named points: an inline list, or a file through a registry of sources.

Contract: :func:`parse_points` reads ``points`` (a list of ``{name, at,
orientation?}``, or a mapping with exactly one key of :data:`POINT_SOURCES`:
``{csv: FILE}``, ``{rapid: FILE.mod}``, with the options of
:data:`SOURCE_OPTIONS`: ``{rapid: FILE.mod, strict: true}``) into :class:`PointEntry` items, each
able to report a problem at its own location (scene path, or file and line);
:func:`unique_points` then reports repeated names. Orientations are unit
quaternions ``(w, x, y, z)`` or None; coordinates are within
:data:`~.limits.MAX_LENGTH_MM`. Files are read within a
:class:`~.limits.ReadLimits`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import SceneError
from .csvfiles import quoted_cell, read_csv_rows, resolve_file
from .fields import Field, checked_quaternion, describe, format_number, unknown_key_message
from .limits import DEFAULT_LIMITS, MAX_LENGTH_MM, ReadLimits
from .model import Point
from .yamlsource import format_path

__all__ = [
    "PointEntry",
    "POINT_SOURCES",
    "SOURCE_OPTIONS",
    "parse_points",
    "unique_points",
    "CSV_POSITION",
    "CSV_ORIENTATION",
]

#: Columns of a points CSV: required position, optional orientation (all four or none).
CSV_POSITION = ("name", "x", "y", "z")
CSV_ORIENTATION = ("qw", "qx", "qy", "qz")

_RAPID_LINE = re.compile(r"^line (\d+): (.*)$", re.DOTALL)


@dataclass
class PointEntry:
    """A point with where it was written: ``report(message)`` adds a problem there.

    ``usable`` is False when the point has a name but a bad position or
    orientation (already reported): its name still counts, so that a cost
    table or ``search.start`` naming it is not reported as well.
    """

    point: Point
    where: str
    report: Callable[[str], None]
    usable: bool = True


PointSource = Callable[[Field, "Path | None", ReadLimits], "list[PointEntry] | None"]

_NOWHERE = np.full(3, np.nan)


def points_from_list(f: Field) -> list[PointEntry]:
    """The inline list ``[{name, at, orientation?}, ...]``."""
    entries = []
    for item in f.items():
        if not item.mapping(required=("name", "at"), optional=("orientation",)):
            continue
        name = item.at("name").text()
        at = item.at("at").vector()
        orientation = item.at("orientation").quaternion(default=None)
        if name is None:
            continue
        usable = at is not None and (orientation is not None or "orientation" not in item.value)
        point = Point(name, at if usable else _NOWHERE, orientation)
        entries.append(PointEntry(point, format_path(item.path), item.report, usable))
    return entries


def points_from_csv(f: Field, base_dir: Path | None, limits: ReadLimits = DEFAULT_LIMITS) -> list[PointEntry] | None:
    """A CSV file with header ``name,x,y,z`` and optionally ``qw,qx,qy,qz``."""
    path = resolve_file(f, base_dir)
    if path is None:
        return None
    table = read_csv_rows(f, path, CSV_POSITION, CSV_ORIENTATION, limits)
    if table is None:
        return None
    header, rows = table
    problems = f.problems
    file = str(path)
    oriented = [c for c in CSV_ORIENTATION if c in header]
    if oriented and len(oriented) != len(CSV_ORIENTATION):
        missing = [c for c in CSV_ORIENTATION if c not in header]
        problems.add_in_file(
            file, header.line, f"header: orientation needs all of qw,qx,qy,qz, missing {','.join(missing)}"
        )
        return None
    entries = []
    for line, row in rows:
        def report(message, line=line):
            problems.add_in_file(file, line, message)

        name = row["name"]
        if not name:
            report("name: must not be empty")
            continue
        if len(name) > limits.max_string_chars:
            report(f"name: a string of {len(name)} characters, beyond the limit of {limits.max_string_chars}")
            continue
        at = _csv_numbers(row, ("x", "y", "z"), report)
        orientation = None
        usable = at is not None
        if oriented and any(row[c] for c in CSV_ORIENTATION):
            q = _csv_numbers(row, CSV_ORIENTATION, report)
            orientation = None if q is None else checked_quaternion(q, lambda m: report(f"{name}: {m}"))
            usable = usable and orientation is not None
        point = Point(name, at if usable else _NOWHERE, orientation)
        entries.append(PointEntry(point, f"{file}:{line}", report, usable))
    return entries


def points_from_rapid(f: Field, base_dir: Path | None, limits: ReadLimits = DEFAULT_LIMITS,
                      strict: bool = False) -> list[PointEntry] | None:
    """The robtargets of a RAPID module (via :mod:`robtest.scene.rapid`), in the world frame.

    Targets the module gives no value, or computes in a way robtest cannot
    evaluate, are left out with a warning each (problems with ``strict``);
    each point keeps its confdata as the configuration it wants.
    """
    path = resolve_file(f, base_dir)
    if path is None:
        return None
    from .rapid import read_module_text, read_rapid_module

    text, why = read_module_text(path, limits.max_file_bytes)
    if text is None:
        f.report(f"{why}: {path}")
        return None
    try:
        module = read_rapid_module(text, source=str(path), strict=strict)
    except SceneError as exc:
        # the reader words its problems "line N: ..." under the file's name
        for problem in exc.problems:
            match = _RAPID_LINE.match(problem)
            if match:
                f.problems.add_in_file(str(path), int(match[1]), match[2])
            else:
                f.problems.add_in_file(str(path), None, problem)
        return None
    problems = f.problems
    for line, message in module.skipped:
        problems.warn_in_file(str(path), line, message)
    entries = []
    for name, at, orientation, line, config in module.targets:  # orientation: unit (w, x, y, z), checked there
        def report(message, line=line):
            problems.add_in_file(str(path), line, message)

        point = Point(name, np.asarray(at, dtype=float), tuple(float(v) for v in orientation), config)
        entries.append(PointEntry(point, f"{path}:{line}", report))
    return entries


#: Point sources: the key of ``points: {KEY: FILE}`` -> its reader.
POINT_SOURCES: dict[str, PointSource] = {
    "csv": points_from_csv,
    "rapid": points_from_rapid,
}

#: Options a source takes beside its file (``points: {rapid: FILE, strict: true}``): key -> default.
SOURCE_OPTIONS: dict[str, dict[str, bool]] = {
    "csv": {},
    "rapid": {"strict": False},
}


def parse_points(f: Field, base_dir: Path | None, limits: ReadLimits = DEFAULT_LIMITS) -> list[PointEntry]:
    """Every point of the scene, in order, as written (see :func:`unique_points`)."""
    if f.missing:
        f.report("required, missing")
        return []
    known = len(f.problems.items)
    if isinstance(f.value, list):
        entries = points_from_list(f)
    elif isinstance(f.value, dict):
        sources = [key for key in f.value if key in POINT_SOURCES]
        options = SOURCE_OPTIONS[sources[0]] if len(sources) == 1 else {}
        keys = [key for key in f.value if key not in options]
        if len(keys) != 1 or keys[0] not in POINT_SOURCES:
            for key in keys:
                if key not in POINT_SOURCES:
                    f.at(key).report(unknown_key_message(key, tuple(POINT_SOURCES) + tuple(options)))
            if not keys or all(k in POINT_SOURCES for k in keys):
                f.report(f"must name exactly one source of {', '.join(POINT_SOURCES)}, got {len(keys)}")
            return []
        given = {}
        for key, default in options.items():
            value = f.at(key).value
            if f.at(key).missing:
                value = default
            elif not isinstance(value, bool):
                f.at(key).report(f"must be true or false, got {describe(value)}")
                return []
            given[key] = value
        entries = POINT_SOURCES[keys[0]](f.at(keys[0]), base_dir, limits, **given) or []
    else:
        f.report(
            "must be a list of {name, at} or a mapping {csv: FILE} / {rapid: FILE}, "
            f"got {describe(f.value)}"
        )
        return []
    if not entries and len(f.problems.items) == known:  # not when every point was wrong
        f.report("no points: at least one is required")
    for entry in entries:
        if entry.usable and not np.all(np.abs(entry.point.at) <= MAX_LENGTH_MM):
            at = ", ".join(format_number(v) for v in entry.point.at)
            entry.report(
                f"point {entry.point.name!r}: coordinates must be within "
                f"±{format_number(MAX_LENGTH_MM)} mm (1 km), got [{at}]"
            )
            entry.point = Point(entry.point.name, _NOWHERE, entry.point.orientation)
            entry.usable = False
    return entries


def unique_points(entries: list[PointEntry]) -> list[PointEntry]:
    """``entries`` without repeated names, each repetition reported (the first is kept)."""
    first: dict[str, PointEntry] = {}
    kept = []
    for entry in entries:
        seen = first.get(entry.point.name)
        if seen is not None:
            entry.report(f"duplicate point name {entry.point.name!r} (first at {seen.where})")
            continue
        first[entry.point.name] = entry
        kept.append(entry)
    return kept


def _csv_numbers(row: dict[str, str], columns, report) -> np.ndarray | None:
    values = []
    for column in columns:
        text = row[column]
        try:
            value = float(text)
        except ValueError:
            report(f"{column}: must be a number, got {quoted_cell(text)}")
            return None
        if not math.isfinite(value):
            report(f"{column}: must be a finite number, got {quoted_cell(text)}")
            return None
        values.append(value)
    return np.array(values, dtype=float)
