"""The program section's speeds and zones as numbers, for the emitters.

Contract: the scene's ``program.speed`` is a RAPID speeddata name (``v5`` ...
``v7000``, ``vmax``) or a number in mm/s, and ``program.zone`` a zonedata name
(``fine``, ``z0`` ... ``z200``); the tables are :mod:`robtest.scene.program`'s.
``vmax`` depends on the robot, so it has no speed here.
"""

from __future__ import annotations

import math

from ..errors import EmitError
from ..scene.program import PREDEFINED_SPEEDS_MM_S, VMAX, ZONE_RADII_MM

__all__ = [
    "PREDEFINED_SPEEDS_MM_S",
    "ZONE_RADII_MM",
    "speed_mm_s",
    "zone_radius_mm",
    "is_predefined_speed",
]


def is_predefined_speed(speed) -> bool:
    """True when ``speed`` is a predefined speeddata name (``v5`` ... ``v7000`` or ``vmax``)."""
    return isinstance(speed, str) and (speed in PREDEFINED_SPEEDS_MM_S or speed == VMAX)


def speed_mm_s(speed) -> float:
    """The TCP speed in mm/s of a program's ``speed`` setting.

    Parameters
    ----------
    speed : str or float
        A speeddata name (``"v1000"``) or a number of mm/s (> 0).

    Returns
    -------
    float
        mm/s.

    Raises
    ------
    EmitError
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
            raise EmitError(
                "program.speed: vmax depends on the robot and has no value in mm/s; "
                "give the speed as a number of mm/s"
            )
        raise EmitError(f"program.speed: unknown speeddata {speed!r} (v5 ... v7000, vmax, or mm/s)")
    if isinstance(speed, bool) or not isinstance(speed, (int, float)):
        raise EmitError(f"program.speed: expected a speeddata name or mm/s, got {speed!r}")
    value = float(speed)
    if not (math.isfinite(value) and value > 0):
        raise EmitError(f"program.speed: must be > 0 mm/s, got {speed!r}")
    return value


def zone_radius_mm(zone: str) -> float:
    """The TCP zone radius in mm of a zonedata name (0 for ``fine``).

    Raises
    ------
    EmitError
        ``zone`` is not one of :data:`ZONE_RADII_MM`.

    Examples
    --------
    >>> zone_radius_mm("z10"), zone_radius_mm("fine")
    (10.0, 0.0)
    """
    try:
        return ZONE_RADII_MM[zone]
    except (KeyError, TypeError):
        raise EmitError(
            f"program.zone: unknown zonedata {zone!r} (fine, z0, z1, z5, z10 ... z200)"
        ) from None
