"""The program section's vocabulary, borrowed from RAPID: one table, one conversion for all.

Contract: values are ABB's predefined data (RAPID reference manual,
``speeddata`` and ``zonedata``): the TCP speed of ``vN`` is N mm/s; the TCP
zone radius of ``zN`` is N mm, except ``z0`` (0.3 mm) and ``fine`` (0, a stop
point). ``vmax`` depends on the robot, so it has no value here. The scene
validates names against these tables; the emitters and the simulator convert
with :func:`speed_mm_s` and :func:`zone_radius_mm`, each raising the error of
its caller's context (an :class:`~robtest.errors.EmitError` for a program,
a :class:`~robtest.errors.PlanFileError` for a result file).
:func:`move_settings` says which speed and zone each move of a path takes:
the program's defaults, overridden by its ``moves`` entries.
"""

from __future__ import annotations

import math

from ..errors import RobtestError

__all__ = [
    "setting_paths",
    "PREDEFINED_SPEEDS_MM_S",
    "ZONE_RADII_MM",
    "VMAX",
    "ORIENTATION_SPEED_DEG_S",
    "is_predefined_speed",
    "speed_mm_s",
    "zone_radius_mm",
    "move_settings",
]

#: speeddata name -> TCP speed in mm/s (v_ori 500 deg/s, v_leax 5000 mm/s, v_reax 1000 deg/s).
PREDEFINED_SPEEDS_MM_S: dict[str, float] = {
    f"v{n}": float(n)
    for n in (5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800,
              1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000)
}

#: The orientation speed (speeddata's ``v_ori``) of every predefined speeddata, deg/s; a speed
#: given in mm/s keeps it.
ORIENTATION_SPEED_DEG_S = 500.0

#: The speeddata name of the robot's own maximum speed.
VMAX = "vmax"

#: zonedata name -> TCP zone radius in mm (``fine`` is a stop point).
ZONE_RADII_MM: dict[str, float] = {
    "fine": 0.0,
    "z0": 0.3,
    **{f"z{n}": float(n) for n in (1, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150, 200)},
}


def is_predefined_speed(speed) -> bool:
    """True when ``speed`` is a predefined speeddata name (``v5`` ... ``v7000`` or ``vmax``)."""
    return isinstance(speed, str) and (speed in PREDEFINED_SPEEDS_MM_S or speed == VMAX)


def speed_mm_s(speed, error: type[RobtestError] = RobtestError) -> float:
    """The TCP speed in mm/s of a program's ``speed`` setting.

    Parameters
    ----------
    speed : str or float
        A speeddata name (``"v1000"``) or a number of mm/s (> 0).
    error : type
        The error to raise, that of the caller's context.

    Returns
    -------
    float
        mm/s.

    Raises
    ------
    error
        Unknown name, ``vmax`` (its value depends on the robot: give a number),
        or a number that is not finite and > 0.

    Examples
    --------
    >>> speed_mm_s("v500"), speed_mm_s(250)
    (500.0, 250.0)
    """
    if isinstance(speed, str):
        if speed in PREDEFINED_SPEEDS_MM_S:
            return PREDEFINED_SPEEDS_MM_S[speed]
        if speed == VMAX:
            raise error(
                "program.speed: vmax depends on the robot and has no value in mm/s; "
                "give the speed as a number of mm/s or a speeddata name v5 ... v7000"
            )
        raise error(f"program.speed: unknown speeddata {speed!r} (v5 ... v7000, vmax, or mm/s)")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)):
        raise error(f"program.speed: expected a speeddata name or mm/s, got {speed!r}")
    value = float(speed)
    if not (math.isfinite(value) and value > 0):
        raise error(f"program.speed: must be > 0 mm/s, got {speed!r}")
    return value


def zone_radius_mm(zone: str, error: type[RobtestError] = RobtestError) -> float:
    """The TCP zone radius in mm of a zonedata name (0 for ``fine``).

    Raises
    ------
    error
        ``zone`` is not one of :data:`ZONE_RADII_MM`.

    Examples
    --------
    >>> zone_radius_mm("z10"), zone_radius_mm("fine")
    (10.0, 0.0)
    """
    try:
        return ZONE_RADII_MM[zone]
    except (KeyError, TypeError):
        raise error(
            f"program.zone: unknown zonedata {zone!r} (fine, z0, z1, z5, z10 ... z200)"
        ) from None


def setting_paths(program) -> tuple[list[tuple[tuple, object]], list[tuple[tuple, object]]]:
    """Every speed and every zone a program section gives, each with its path in the scene.

    Examples
    --------
    >>> from robtest.scene.model import MoveSetting, ProgramSpec
    >>> speeds, zones = setting_paths(ProgramSpec(moves=(MoveSetting("b", speed="v200"),)))
    >>> speeds
    [(('program', 'speed'), 'v1000'), (('program', 'moves', 0, 'speed'), 'v200')]
    >>> zones
    [(('program', 'zone'), 'fine')]
    """
    speeds = [(("program", "speed"), program.speed)]
    zones = [(("program", "zone"), program.zone)]
    for i, move in enumerate(program.moves):
        if move.speed is not None:
            speeds.append((("program", "moves", i, "speed"), move.speed))
        if move.zone is not None:
            zones.append((("program", "moves", i, "zone"), move.zone))
    return speeds, zones


def move_settings(program, path) -> list[tuple[str | float, str]]:
    """``(speed, zone)`` of each move of ``path`` (move k arrives at ``path[k]``; k >= 1).

    A setting given by an entry of ``program.moves`` naming both ends of the
    move wins over one given by an entry naming only its ``to``, which wins
    over ``program.speed`` and ``program.zone``. The zone is the one at the point the move arrives
    at; programs end at rest whatever the last move's zone says.

    Parameters
    ----------
    program : ProgramSpec
    path : sequence of str
        Point names in order.

    Returns
    -------
    list of (speed, zone)
        ``len(path) - 1`` pairs, for moves 1 .. len(path) - 1.

    Examples
    --------
    >>> from robtest.scene.model import MoveSetting, ProgramSpec
    >>> program = ProgramSpec(moves=(MoveSetting("b", speed="v200"), MoveSetting("b", "c", zone="z10")))
    >>> move_settings(program, ["a", "b", "c", "b"])
    [('v200', 'fine'), ('v1000', 'fine'), ('v200', 'z10')]
    """
    by_pair = {(m.from_, m.to): m for m in program.moves if m.from_ is not None}
    by_end = {m.to: m for m in program.moves if m.from_ is None}
    out = []
    for before, name in zip(path[:-1], path[1:]):
        speed, zone = program.speed, program.zone
        for setting in (by_end.get(name), by_pair.get((before, name))):
            if setting is not None:
                speed = speed if setting.speed is None else setting.speed
                zone = zone if setting.zone is None else setting.zone
        out.append((speed, zone))
    return out
