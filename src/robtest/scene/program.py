"""The program section's vocabulary, borrowed from RAPID: one table, one conversion for all.

Contract: values are ABB's predefined data (RAPID reference manual,
``speeddata`` and ``zonedata``): the TCP speed of ``vN`` is N mm/s; the TCP
zone radius of ``zN`` is N mm, except ``z0`` (0.3 mm) and ``fine`` (0, a stop
point). ``vmax`` depends on the robot, so it has no value here. The scene
validates names against these tables; the emitters and the simulator convert
with :func:`speed_mm_s` and :func:`zone_radius_mm`, each raising the error of
its caller's context (an :class:`~robtest.errors.EmitError` for a program,
a :class:`~robtest.errors.PlanFileError` for a result file).
"""

from __future__ import annotations

import math

from ..errors import RobtestError

__all__ = [
    "PREDEFINED_SPEEDS_MM_S",
    "ZONE_RADII_MM",
    "VMAX",
    "ORIENTATION_SPEED_DEG_S",
    "is_predefined_speed",
    "speed_mm_s",
    "zone_radius_mm",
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
