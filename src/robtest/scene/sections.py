"""The ``search``, ``program`` and ``check`` sections of a scene.

Contract: each parser reads its optional section into the matching spec of
:mod:`.model` (defaults for what is absent), reporting every problem:
``search.start``/``end`` must name a point (the same one for both: a closed
loop), ``max_visits`` is an integer >= 1, ``time_limit`` > 0 s, ``min_cost``
>= 0 and at most :data:`~.limits.MAX_COST`; ``program.speed`` is a speeddata
name (``v5`` ... ``v7000``, ``vmax``) or a number > 0 in mm/s, ``zone`` a
zonedata name (``fine``, ``z0`` ... ``z200``), ``module``/``tool``/``wobj``
identifiers (letter first, letters, digits, ``_``, at most 32 characters);
``tool`` and ``wobj`` may instead be frames ``{name, at, orientation}`` (the
TCP in the flange frame; the work object in the scene frame), ``payload``
is ``{mass: kg > 0, cog: [x, y, z] mm}`` and ``moves`` a list of ``{to,
from?, speed?, zone?}`` overrides (``to``/``from`` name points, each pair
at most once, at least one of speed and zone); ``check.max_deviation`` (mm)
and ``max_delay`` (s) >= 0. :func:`program_to_dict` writes a
:class:`~.model.ProgramSpec` back as the result file's ``program``, which
:func:`parse_program` reads.
"""

from __future__ import annotations

import re

import numpy as np

from ..io import rounded
from .fields import Field, describe, did_you_mean
from .limits import MAX_COST, MAX_LENGTH_MM
from .model import DEFAULT_ORIENTATION, CheckSpec, FrameSpec, MoveSetting, Payload, ProgramSpec, SearchSpec
from .program import PREDEFINED_SPEEDS_MM_S, VMAX, ZONE_RADII_MM

__all__ = [
    "parse_search",
    "parse_program",
    "parse_check",
    "program_to_dict",
    "SPEED_NAMES",
    "ZONE_NAMES",
]

#: Predefined speeddata names (TCP speed in mm/s after the ``v``), and ``vmax``.
SPEED_NAMES = tuple(PREDEFINED_SPEEDS_MM_S) + (VMAX,)

#: Predefined zonedata names.
ZONE_NAMES = tuple(ZONE_RADII_MM)

_IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,31}$")


def parse_search(f: Field, names: tuple[str, ...]) -> SearchSpec:
    """The ``search`` section; ``names`` are the scene's point names."""
    default = SearchSpec()
    if f.missing or not f.mapping(optional=("start", "end", "min_cost", "max_visits", "time_limit")):
        return default
    ends = {}
    for key in ("start", "end"):
        name = f.at(key).text(default=None)
        if name is not None and names and name not in names:
            f.at(key).report(f"unknown point {name!r}{did_you_mean(name, names)}")
            name = None
        ends[key] = name
    min_cost = f.at("min_cost").number(minimum=0, maximum=MAX_COST, default=default.min_cost)
    max_visits = f.at("max_visits").integer(minimum=1, default=default.max_visits)
    time_limit = f.at("time_limit").number(above=0, default=default.time_limit_s)
    return SearchSpec(
        start=ends["start"],
        end=ends["end"],
        min_cost=default.min_cost if min_cost is None else min_cost,
        max_visits=default.max_visits if max_visits is None else max_visits,
        time_limit_s=default.time_limit_s if time_limit is None else time_limit,
    )


def parse_program(f: Field, acceleration_key: str = "acceleration", names: tuple[str, ...] = ()) -> ProgramSpec:
    """The ``program`` section (the result file names the acceleration ``acceleration_mm_s2``).

    ``names`` are the scene's point names, which ``moves`` entries must name
    (not checked when empty).
    """
    default = ProgramSpec()
    keys = ("module", "speed", "zone", "tool", "wobj", "orientation", acceleration_key, "payload", "moves")
    if f.missing or not f.mapping(optional=keys):
        return default
    module = _identifier(f.at("module"), default.module)
    tool, tool_frame = _named_frame(f.at("tool"), default.tool)
    wobj, wobj_frame = _named_frame(f.at("wobj"), default.wobj)
    speed = _speed(f.at("speed"), default.speed)
    zone = _named(f.at("zone"), ZONE_NAMES, "zonedata", default.zone)
    orientation = f.at("orientation").quaternion(default=DEFAULT_ORIENTATION)
    acceleration = f.at(acceleration_key).number(above=0, default=default.acceleration_mm_s2)
    return ProgramSpec(
        module=module or default.module,
        speed=default.speed if speed is None else speed,
        zone=zone or default.zone,
        tool=tool or default.tool,
        wobj=wobj,
        orientation=orientation or default.orientation,
        acceleration_mm_s2=acceleration or default.acceleration_mm_s2,
        tool_frame=tool_frame,
        wobj_frame=wobj_frame,
        payload=_payload(f.at("payload")),
        moves=_moves(f.at("moves"), names),
    )


def program_to_dict(program: ProgramSpec) -> dict:
    """The result file's ``program`` of ``program`` (what :func:`parse_program` reads back).

    Examples
    --------
    >>> program_to_dict(ProgramSpec(wobj="table", wobj_frame=FrameSpec((1.0, 2.0, 3.0))))["wobj"]
    {'name': 'table', 'at': [1.0, 2.0, 3.0], 'orientation': [1.0, 0.0, 0.0, 0.0]}
    """
    out = {
        "module": program.module,
        "speed": program.speed,
        "zone": program.zone,
        "tool": _frame_dict(program.tool, program.tool_frame),
    }
    if program.wobj is not None:
        out["wobj"] = _frame_dict(program.wobj, program.wobj_frame)
    out["orientation"] = list(program.orientation)
    out["acceleration_mm_s2"] = rounded(program.acceleration_mm_s2)
    if program.payload is not None:
        out["payload"] = {"mass": program.payload.mass_kg, "cog": list(program.payload.cog_mm)}
    if program.moves:
        out["moves"] = [
            {"to": m.to, **({"from": m.from_} if m.from_ is not None else {}),
             **({"speed": m.speed} if m.speed is not None else {}),
             **({"zone": m.zone} if m.zone is not None else {})}
            for m in program.moves
        ]
    return out


def _frame_dict(name: str, frame: FrameSpec | None):
    if frame is None:
        return name
    return {"name": name, "at": list(frame.at), "orientation": list(frame.orientation)}


def _named_frame(f: Field, default):
    """A name, or ``{name, at, orientation}``: ``(name, FrameSpec or None)``."""
    if not isinstance(f.value, dict):
        return _identifier(f, default), None
    if not f.mapping(optional=("name", "at", "orientation")):
        return None, None
    if "name" not in f.value:
        f.report("a frame needs its name: {name, at, orientation}")
        return None, None
    name = _identifier(f.at("name"), None)
    at = f.at("at").vector(default=np.zeros(3))
    orientation = f.at("orientation").quaternion(default=(1.0, 0.0, 0.0, 0.0))
    if name is None or at is None or orientation is None:
        return name, None
    if not np.all(np.abs(at) <= MAX_LENGTH_MM):
        f.at("at").report(f"coordinates must be within ±{MAX_LENGTH_MM:g} mm")
        return name, None
    return name, FrameSpec(tuple(float(v) for v in at), tuple(float(v) for v in orientation))


#: A payload's bounds: a test cell's tool weighs less than this (the largest arms carry 2.3 t).
MAX_PAYLOAD_KG = 10000.0


def _payload(f: Field) -> Payload | None:
    if f.missing or not f.mapping(required=("mass",), optional=("cog",)):
        return None
    mass = f.at("mass").number(above=0, maximum=MAX_PAYLOAD_KG)
    cog = f.at("cog").vector(default=np.zeros(3))
    if cog is not None and not np.all(np.abs(cog) <= MAX_LENGTH_MM):
        f.at("cog").report(f"coordinates must be within ±{MAX_LENGTH_MM:g} mm")
        cog = None
    if mass is None or cog is None:
        return None
    return Payload(float(mass), tuple(float(v) for v in cog))


def _moves(f: Field, names: tuple[str, ...]) -> tuple[MoveSetting, ...]:
    if f.missing:
        return ()
    if not isinstance(f.value, list):
        f.report(f"must be a list of {{to, from, speed, zone}}, got {describe(f.value)}")
        return ()
    out = []
    first: dict[tuple, int] = {}
    for i, item in enumerate(f.items()):
        if not item.mapping(required=("to",), optional=("from", "speed", "zone")):
            continue
        ends = {}
        for key in ("to", "from"):
            name = item.at(key).text(default=None)
            if name is not None and names and name not in names:
                item.at(key).report(f"unknown point {name!r}{did_you_mean(name, names)}")
                name = None
            ends[key] = name
        speed = _speed(item.at("speed"), None) if not item.at("speed").missing else None
        zone = _named(item.at("zone"), ZONE_NAMES, "zonedata", None)
        if item.at("speed").missing and item.at("zone").missing:
            item.report("gives neither speed nor zone")
            continue
        if ends["to"] is None or (ends["from"] is None and not item.at("from").missing):
            continue
        if (not item.at("speed").missing and speed is None) or (not item.at("zone").missing and zone is None):
            continue
        key = (ends["from"], ends["to"])
        if key in first:
            item.report(f"the move {'to ' + repr(key[1]) if key[0] is None else repr(key[0]) + ' -> ' + repr(key[1])}"
                        f" is already set by moves[{first[key]}]")
            continue
        first[key] = i
        out.append(MoveSetting(to=ends["to"], from_=ends["from"], speed=speed, zone=zone))
    return tuple(out)


def parse_check(f: Field) -> CheckSpec:
    """The ``check`` section."""
    if f.missing or not f.mapping(optional=("max_deviation", "max_delay")):
        return CheckSpec()
    return CheckSpec(
        max_deviation_mm=f.at("max_deviation").number(minimum=0, default=None),
        max_delay_s=f.at("max_delay").number(minimum=0, default=None),
    )


def _identifier(f: Field, default):
    name = f.text(default=default)
    if name is None or f.missing:
        return name
    if not _IDENTIFIER.match(name):
        f.report(
            f"must be an identifier (a letter, then letters, digits or _, at most 32), got {name!r}"
        )
        return None
    return name


def _speed(f: Field, default):
    if isinstance(f.value, (int, float)) and not isinstance(f.value, bool):
        return f.number(above=0)
    if not f.missing and not isinstance(f.value, str):
        f.report(
            f"must be a speeddata name (v5 ... v7000, vmax) or a number in mm/s, got {describe(f.value)}"
        )
        return None
    return _named(f, SPEED_NAMES, "speeddata name or a number in mm/s", default)


def _named(f: Field, choices: tuple[str, ...], what: str, default):
    name = f.text(default=default)
    if name is None or f.missing:
        return name
    if name not in choices:
        hint = did_you_mean(name, choices) or f" (one of {', '.join(choices)})"
        f.report(f"must be a {what}, got {name!r}{hint}")
        return None
    return name
