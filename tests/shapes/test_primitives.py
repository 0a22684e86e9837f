"""The closed-form kinds: reading them from a scene, degenerate sizes refused, bounds that hold them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from robtest.errors import SceneError
from robtest.geometry.status import FREE, zone_status
from robtest.scene import scene_from_dict
from robtest.shapes import Capsule, Cylinder, Sphere, kind_of
from robtest.tolerances import MIN_AXIS_LENGTH_MM, MIN_BOX_SIDE_MM, MIN_RADIUS_MM
from shape_oracle import surface_points
from shape_strategies import shapes


def scene(zone: dict) -> dict:
    return {
        "robtest": 1,
        "workspace": {"sphere": {"center": [0, 0, 0], "radius": 2000}},
        "zones": [{"name": "z", **zone}],
        "points": [{"name": "p", "at": [1500, 0, 0]}],
    }


def problems_of(zone: dict) -> list[str]:
    with pytest.raises(SceneError) as info:
        scene_from_dict(scene(zone))
    return info.value.problems


def test_each_kind_reads_into_its_shape():
    shapes_read = [
        scene_from_dict(scene(z)).zones[0].shape
        for z in (
            {"sphere": {"center": [1, 2, 3], "radius": 4}},
            {"box": {"min": [0, 0, 0], "max": [2, 4, 6]}},
            {"box": {"center": [0, 0, 0], "size": [2, 4, 6], "orientation": [0, 0, 0, 1]}},
            {"cylinder": {"from": [0, 0, 0], "to": [0, 0, 5], "radius": 1}},
            {"capsule": {"from": [0, 0, 0], "to": [5, 0, 0], "radius": 1}},
        )
    ]
    sphere, box, turned, cylinder, capsule = shapes_read
    assert isinstance(sphere, Sphere) and sphere.radius == 4.0 and sphere.center.tolist() == [1, 2, 3]
    assert box.center.tolist() == [1, 2, 3] and box.half_size.tolist() == [1, 2, 3]
    np.testing.assert_allclose(turned.rotation, np.diag([-1.0, -1.0, 1.0]), atol=1e-15)  # 180 deg about z
    assert isinstance(cylinder, Cylinder) and cylinder.end.tolist() == [0, 0, 5]
    assert isinstance(capsule, Capsule) and capsule.radius == 1.0


# Sizes below the minimum, each with its message: the value and the minimum in it.
TINY = [
    ({"sphere": {"center": [0, 0, 0], "radius": 1e-4}},
     "zones[0].sphere.radius: must be at least 0.001 mm (the smallest radius robtest accepts), got 0.0001"),
    ({"cylinder": {"from": [0, 0, 0], "to": [0, 0, 10], "radius": 1e-300}},
     "zones[0].cylinder.radius: must be at least 0.001 mm (the smallest radius robtest accepts), got 1e-300"),
    ({"box": {"min": [0, 0, 0], "max": [1, 1e-6, 1]}},
     "zones[0].box.max[1]: the box is 1e-06 mm wide along axis 1, less than the smallest side "
     "robtest accepts (0.001 mm)"),
    ({"box": {"center": [0, 0, 0], "size": [1, 1, 5e-4]}},
     "zones[0].box.size[2]: must be at least 0.001 mm (the smallest box side robtest accepts), got 0.0005"),
    # the axis of the issue: shorter than 1e-162 mm, once let moves through
    ({"cylinder": {"from": [0, 0, 0], "to": [0, 0, 1e-163], "radius": 100}},
     "zones[0].cylinder.to: is 1e-163 mm from 'from': the cylinder's axis must be at least 0.001 mm long"),
    ({"capsule": {"from": [100, 100, 100], "to": [100, 100.0002, 100], "radius": 50}},
     "zones[0].capsule.to: is 0.0002 mm from 'from': the capsule's axis must be at least 0.001 mm long"),
]


@pytest.mark.parametrize("zone, message", TINY)
def test_a_shape_below_the_smallest_size_is_refused_with_its_size(zone, message):
    assert problems_of(zone) == [message]


@pytest.mark.parametrize("zone, message", [
    ({"sphere": {"center": [0, 0, 0], "radius": 0}}, "zones[0].sphere.radius: must be > 0, got 0"),
    ({"box": {"min": [0, 0, 0], "max": [1, 0, 1]}},
     "zones[0].box.max[1]: must be > min[1] (0), got 0: the box is empty"),
    ({"box": {"center": [0, 0, 0], "size": [1, -1, 1]}}, "zones[0].box.size[1]: must be > 0, got -1"),
    ({"capsule": {"from": [1, 2, 3], "to": [1, 2, 3], "radius": 5}},
     "zones[0].capsule.to: must differ from 'from': the capsule's axis has length 0"),
])
def test_empty_shapes_keep_their_messages(zone, message):
    assert problems_of(zone) == [message]


def test_the_smallest_sizes_are_accepted():
    for zone in (
        {"sphere": {"center": [0, 0, 0], "radius": MIN_RADIUS_MM}},
        {"box": {"min": [0, 0, 0], "max": [1, MIN_BOX_SIDE_MM, 1]}},
        {"cylinder": {"from": [0, 0, 0], "to": [0, 0, MIN_AXIS_LENGTH_MM], "radius": MIN_RADIUS_MM}},
    ):
        scene_from_dict(scene(zone))


def test_a_short_cylinder_blocks_the_moves_through_it():
    # the smallest axis robtest accepts still stops a move across it
    loaded = scene_from_dict(scene({"cylinder": {"from": [0, 0, 0], "to": [0, 0, MIN_AXIS_LENGTH_MM],
                                                 "radius": 100}}))
    shape = loaded.zones[0].shape
    status = zone_status(shape, np.array([[-500.0, 0, 0.0005], [-500.0, 0, 1.0]]),
                         np.array([[500.0, 0, 0.0005], [500.0, 0, 1.0]]))
    assert status.tolist() == [1, FREE]


@settings(max_examples=80, deadline=None)
@given(shapes(), st.integers(0, 2**32 - 1))
# an axis 1e-9 off y: 1 - w_y^2 rounds to 0, and the caps' extent along y with it (found by this test)
@example(Cylinder(np.array([0.0, -0.5, -1e-9]), np.array([0.0, 0.5, 1e-9]), 1.0), 0)
def test_bounds_hold_the_whole_shape(shape, seed):
    low, high = kind_of(shape).bounds(shape)
    rng = np.random.default_rng(seed)
    on = surface_points(shape, rng, 400)
    assert np.all(on >= low - 1e-9) and np.all(on <= high + 1e-9)
    # and are tight: the extreme surface points of a sphere reach them
    if isinstance(shape, Sphere):
        assert math.isclose(high[0] - low[0], 2 * shape.radius)
