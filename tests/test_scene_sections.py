"""The program section's names agree with what the emitters and the simulator convert."""

from __future__ import annotations

import pytest

from robtest.emit.motion import PREDEFINED_SPEEDS_MM_S, ZONE_RADII_MM, is_predefined_speed
from robtest.errors import SceneError
from robtest.scene import scene_from_dict
from robtest.scene.sections import SPEED_NAMES, ZONE_NAMES


def test_speed_and_zone_names_are_those_the_emitters_know():
    assert set(SPEED_NAMES) == set(PREDEFINED_SPEEDS_MM_S) | {"vmax"}
    assert all(is_predefined_speed(name) for name in SPEED_NAMES)
    assert set(ZONE_NAMES) == set(ZONE_RADII_MM)


def program(**settings):
    return scene_from_dict(
        {
            "robtest": 1,
            "workspace": {"sphere": {"center": [0, 0, 0], "radius": 10}},
            "points": [{"name": "a", "at": [0, 0, 0]}],
            "program": settings,
        }
    ).program


@pytest.mark.parametrize("speed", ["v5", "v7000", "vmax", 0.5, 250])
def test_speeds_accepted(speed):
    assert program(speed=speed).speed == speed


@pytest.mark.parametrize("zone", ["fine", "z0", "z200"])
def test_zones_accepted(zone):
    assert program(zone=zone).zone == zone


@pytest.mark.parametrize(
    "settings, pattern",
    [
        ({"speed": True}, r"program\.speed: must be a speeddata name \(v5 \.\.\. v7000, vmax\) or a number in mm/s, got true"),
        ({"speed": "fast"}, r"program\.speed: must be a speeddata name .* got 'fast' \(one of v5, "),
        ({"zone": 10}, r"program\.zone: must be a string, got 10"),
        ({"wobj": "1wobj"}, r"program\.wobj: must be an identifier"),
        ({"module": ""}, r"program\.module: must not be empty"),
    ],
)
def test_bad_program_settings(settings, pattern):
    with pytest.raises(SceneError, match=pattern):
        program(**settings)
