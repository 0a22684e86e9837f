"""The program section's vocabulary, borrowed from RAPID: one table for all.

Contract: values are ABB's predefined data (RAPID reference manual,
``speeddata`` and ``zonedata``): the TCP speed of ``vN`` is N mm/s; the TCP
zone radius of ``zN`` is N mm, except ``z0`` (0.3 mm) and ``fine`` (0, a stop
point). ``vmax`` depends on the robot, so it has no value here. The scene
validates names against these tables; emitters and the simulator convert
with them.
"""

from __future__ import annotations

__all__ = ["PREDEFINED_SPEEDS_MM_S", "ZONE_RADII_MM", "VMAX"]

#: speeddata name -> TCP speed in mm/s (v_ori 500 deg/s, v_leax 5000 mm/s, v_reax 1000 deg/s).
PREDEFINED_SPEEDS_MM_S: dict[str, float] = {
    f"v{n}": float(n)
    for n in (5, 10, 20, 30, 40, 50, 60, 80, 100, 150, 200, 300, 400, 500, 600, 800,
              1000, 1500, 2000, 2500, 3000, 4000, 5000, 6000, 7000)
}

#: The speeddata name of the robot's own maximum speed.
VMAX = "vmax"

#: zonedata name -> TCP zone radius in mm (``fine`` is a stop point).
ZONE_RADII_MM: dict[str, float] = {
    "fine": 0.0,
    "z0": 0.3,
    **{f"z{n}": float(n) for n in (1, 5, 10, 15, 20, 30, 40, 50, 60, 80, 100, 150, 200)},
}
