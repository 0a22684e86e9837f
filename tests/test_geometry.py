"""Vectorized segment-zone distances and verdicts against independent references.

The references here share no code with robtest.geometry: the point-zone
distance is written from each shape's definition (clamp in the box frame,
disc x interval for the cylinder), and the segment distance is its minimum
along t, found by ternary search (the distance to a convex set is convex in t)
and bracketed by dense sampling (the distance is 1-Lipschitz, so sampling
every step mm is within step/2 of the minimum).
"""

from __future__ import annotations

import numpy as np
import pytest

from robtest.geometry.frames import matrix_from_quaternion
from robtest.geometry.scalar import scalar_sq_distance
from robtest.geometry.segments import point_distance, segment_distance
from robtest.geometry.status import BLOCKED, FREE, workspace_status, zone_status
from robtest.scene.model import Box, Capsule, Cylinder, Implicit, Sphere

KINDS = ("sphere", "capsule", "box", "oriented box", "cylinder")


# --- independent references -------------------------------------------------


def ref_point_distance(shape, p: np.ndarray) -> np.ndarray:
    """Distance from points ``(k, 3)`` to ``shape``, from the shape's definition."""
    if isinstance(shape, Sphere):
        return np.maximum(np.linalg.norm(p - shape.center, axis=-1) - shape.radius, 0)
    if isinstance(shape, Capsule):
        axis = shape.end - shape.start
        t = np.clip((p - shape.start) @ axis / (axis @ axis), 0, 1)
        nearest = shape.start + t[..., None] * axis
        return np.maximum(np.linalg.norm(p - nearest, axis=-1) - shape.radius, 0)
    if isinstance(shape, Box):
        local = np.einsum("...i,ij->...j", p - shape.center, shape.rotation)
        clamped = np.clip(local, -shape.half_size, shape.half_size)
        return np.linalg.norm(local - clamped, axis=-1)
    if isinstance(shape, Cylinder):
        axis = shape.end - shape.start
        length = np.linalg.norm(axis)
        along = (p - shape.start) @ (axis / length)
        radial = np.linalg.norm(np.cross(p - shape.start, axis / length), axis=-1)
        return np.hypot(
            np.maximum(radial - shape.radius, 0), np.maximum(np.maximum(-along, along - length), 0)
        )
    raise TypeError(shape)


def ref_depth(shape, p: np.ndarray) -> np.ndarray:
    """How deep points ``(k, 3)`` are inside ``shape`` (negative outside)."""
    if isinstance(shape, Sphere):
        return shape.radius - np.linalg.norm(p - shape.center, axis=-1)
    if isinstance(shape, Capsule):
        axis = shape.end - shape.start
        t = np.clip((p - shape.start) @ axis / (axis @ axis), 0, 1)
        return shape.radius - np.linalg.norm(p - shape.start - t[..., None] * axis, axis=-1)
    if isinstance(shape, Box):
        local = np.einsum("...i,ij->...j", p - shape.center, shape.rotation)
        return np.min(shape.half_size - np.abs(local), axis=-1)
    axis = shape.end - shape.start
    length = np.linalg.norm(axis)
    along = (p - shape.start) @ (axis / length)
    radial = np.linalg.norm(np.cross(p - shape.start, axis / length), axis=-1)
    return np.minimum(np.minimum(shape.radius - radial, along), length - along)


def ref_segment_distance(shape, a: np.ndarray, b: np.ndarray, steps: int = 120) -> np.ndarray:
    """Minimum over t of the point distance along each segment, by ternary search."""
    d = b - a
    lo = np.zeros(len(a))
    hi = np.ones(len(a))

    def f(t):
        return ref_point_distance(shape, a + t[:, None] * d)

    for _ in range(steps):
        x1 = lo + (hi - lo) / 3
        x2 = hi - (hi - lo) / 3
        left = f(x1) <= f(x2)
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
    return np.minimum.reduce([f(lo), f(hi), f(np.zeros(len(a))), f(np.ones(len(a)))])


def sampled_distance(shape, a: np.ndarray, b: np.ndarray, samples: int = 2001):
    """Over evenly spaced points of each segment: (minimum distance, half the
    spacing, maximum depth inside the zone)."""
    t = np.linspace(0, 1, samples)
    out = np.empty(len(a))
    depth = np.empty(len(a))
    for k in range(0, len(a), 64):
        pts = a[k : k + 64, None, :] + t[None, :, None] * (b - a)[k : k + 64, None, :]
        out[k : k + 64] = ref_point_distance(shape, pts).min(axis=1)
        depth[k : k + 64] = ref_depth(shape, pts).max(axis=1)
    half_step = np.linalg.norm(b - a, axis=1) / (samples - 1) / 2
    return out, half_step, depth


# --- random zones and segments of every kind ---------------------------------


def random_unit(rng, n=None):
    v = rng.normal(size=(3,) if n is None else (n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def random_shape(kind: str, rng: np.random.Generator):
    center = rng.uniform(-50, 50, 3)
    if kind == "sphere":
        return Sphere(center, rng.uniform(20, 80))
    if kind == "capsule":
        half = random_unit(rng) * rng.uniform(20, 100)
        return Capsule(center - half, center + half, rng.uniform(10, 50))
    if kind in ("box", "oriented box"):
        rotation = np.eye(3) if kind == "box" else matrix_from_quaternion(rng.normal(size=4))
        return Box(center, rng.uniform(10, 80, 3), rotation)
    half = random_unit(rng) * rng.uniform(20, 100)
    return Cylinder(center - half, center + half, rng.uniform(10, 60))


def surface_points(shape, rng, n: int) -> np.ndarray:
    """Points on the zone's surface (for segments that start on it)."""
    if isinstance(shape, Sphere):
        return shape.center + random_unit(rng, n) * shape.radius
    if isinstance(shape, Capsule):
        t = rng.uniform(0, 1, (n, 1))
        return shape.start + t * (shape.end - shape.start) + random_unit(rng, n) * shape.radius
    if isinstance(shape, Box):
        local = rng.uniform(-1, 1, (n, 3)) * shape.half_size
        face = rng.integers(0, 3, n)
        local[np.arange(n), face] = np.sign(rng.uniform(-1, 1, n)) * shape.half_size[face]
        return shape.center + local @ shape.rotation.T
    axis = shape.end - shape.start
    w = axis / np.linalg.norm(axis)
    radial = np.cross(w, random_unit(rng, n))
    radial /= np.linalg.norm(radial, axis=1, keepdims=True)
    t = rng.uniform(0, 1, (n, 1))
    side = shape.start + t * axis + radial * shape.radius
    cap_t = rng.integers(0, 2, (n, 1)).astype(float)
    cap = shape.start + cap_t * axis + radial * shape.radius * np.sqrt(rng.uniform(0, 1, (n, 1)))
    return np.where(rng.uniform(0, 1, (n, 1)) < 0.5, side, cap)


def parallel_directions(shape, rng, n: int) -> np.ndarray:
    """Directions parallel to a box face or to a cylinder's or capsule's axis."""
    if isinstance(shape, Box):
        local = rng.normal(size=(n, 3))
        local[np.arange(n), rng.integers(0, 3, n)] = 0.0
        return local @ shape.rotation.T
    if isinstance(shape, (Cylinder, Capsule)):
        axis = shape.end - shape.start
        return axis * rng.uniform(-2, 2, (n, 1))
    return random_unit(rng, n) * 100


def random_segments(shape, rng, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A mix: anywhere around the zone, from its surface, parallel, degenerate."""
    k = n // 5
    a = rng.uniform(-250, 250, (n, 3))
    b = rng.uniform(-250, 250, (n, 3))
    a[:k] = surface_points(shape, rng, k)  # start on the surface
    b[k : 2 * k] = surface_points(shape, rng, k)  # end on the surface
    b[2 * k : 3 * k] = a[2 * k : 3 * k] + parallel_directions(shape, rng, k)
    b[3 * k : 3 * k + k // 2] = a[3 * k : 3 * k + k // 2]  # points
    return a, b


# --- property tests ---------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(3))
def test_segment_distance_matches_convex_minimisation(kind, seed):
    rng = np.random.default_rng(100 + seed)
    shape = random_shape(kind, rng)
    a, b = random_segments(shape, rng, 400)
    got = segment_distance(shape, a, b)
    want = ref_segment_distance(shape, a, b)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)


@pytest.mark.parametrize("kind", KINDS)
def test_segment_distance_is_bracketed_by_dense_sampling(kind):
    rng = np.random.default_rng(7)
    shape = random_shape(kind, rng)
    a, b = random_segments(shape, rng, 300)
    got = segment_distance(shape, a, b)
    sampled, half_step, _ = sampled_distance(shape, a, b)
    assert np.all(got <= sampled + 1e-9)
    assert np.all(got >= sampled - half_step - 1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_point_distance_matches_definition(kind):
    rng = np.random.default_rng(11)
    shape = random_shape(kind, rng)
    p = np.concatenate([rng.uniform(-200, 200, (500, 3)), surface_points(shape, rng, 100)])
    np.testing.assert_allclose(point_distance(shape, p), ref_point_distance(shape, p), atol=1e-9)
    assert np.all(point_distance(shape, surface_points(shape, rng, 50)) <= 1e-9)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("clearance", [0.0, 7.5, 30.0])
def test_status_is_distance_within_clearance(kind, clearance):
    rng = np.random.default_rng(int(clearance * 10) + len(kind))
    shape = random_shape(kind, rng)
    a, b = random_segments(shape, rng, 1500)
    want = ref_segment_distance(shape, a, b)
    _, _, depth = sampled_distance(shape, a, b, samples=401)
    status = zone_status(shape, a, b, clearance)
    assert set(np.unique(status)) <= {FREE, BLOCKED}
    # Clear-cut cases only (ties are tested exactly below): farther than the
    # clearance, nearer than it, or (clearance 0) a sampled point inside.
    must_free = want > clearance + 1e-6
    must_block = (want < clearance - 1e-6) | (depth > 1e-6)
    assert (must_free | must_block).mean() > 0.75  # a fifth start or end on the surface
    assert np.all(status[must_free] == FREE)
    assert np.all(status[must_block] == BLOCKED)
    assert must_free.sum() > 100 and must_block.sum() > 100


@pytest.mark.parametrize("kind", KINDS)
def test_segments_from_the_surface_touch(kind):
    rng = np.random.default_rng(13)
    shape = random_shape(kind, rng)
    on = surface_points(shape, rng, 500)
    away = rng.uniform(-250, 250, (500, 3))
    # 1e-6 mm of clearance absorbs the rounding of the surface points themselves
    assert np.all(zone_status(shape, on, away, 1e-6) == BLOCKED)
    assert np.all(zone_status(shape, away, on, 1e-6) == BLOCKED)
    assert np.all(zone_status(shape, on, on, 1e-6) == BLOCKED)


@pytest.mark.parametrize("kind", KINDS)
def test_scalar_baseline_agrees_with_vectorized(kind):
    rng = np.random.default_rng(5)
    shape = random_shape(kind, rng)
    a, b = random_segments(shape, rng, 300)
    vec = segment_distance(shape, a, b) ** 2
    scalar = np.array([scalar_sq_distance(shape, tuple(x), tuple(y)) for x, y in zip(a, b)])
    np.testing.assert_allclose(scalar, vec, rtol=1e-9, atol=1e-9)


# --- exact touching, grazing and rounded corners ------------------------------

UNIT_BOX = Box(np.zeros(3), np.array([100.0, 50.0, 20.0]), np.eye(3))


def _status(shape, a, b, clearance):
    return int(zone_status(shape, np.array([a], float), np.array([b], float), clearance)[0])


@pytest.mark.parametrize(
    "a, b, clearance, expected",
    [
        # parallel to the top face, exactly at the clearance: touching blocks
        ((-300, 0, 30), (300, 0, 30), 10.0, BLOCKED),
        ((-300, 0, 30.001), (300, 0, 30.001), 10.0, FREE),
        # parallel to an edge, 3-4-5 away from it: exactly 5
        ((103, 54, -300), (103, 54, 300), 5.0, BLOCKED),
        ((103, 54, -300), (103, 54, 300), 4.999, FREE),
        # the corner is rounded: 4.9 mm off both faces is 6.93 mm from the edge
        ((104.9, 54.9, -300), (104.9, 54.9, 300), 5.0, FREE),
        # ending on a face, starting on a corner, crossing: blocked without clearance
        ((0, 0, 300), (0, 0, 20), 0.0, BLOCKED),
        ((100, 50, 20), (400, 400, 400), 0.0, BLOCKED),
        ((-500, -10, 0), (500, 10, 0), 0.0, BLOCKED),
        # a point just off a face, and one on it
        ((0, 0, 20.5), (0, 0, 20.5), 0.4, FREE),
        ((0, 0, 20.5), (0, 0, 20.5), 0.5, BLOCKED),
    ],
)
def test_box_touching_and_rounded_corners(a, b, clearance, expected):
    assert _status(UNIT_BOX, a, b, clearance) == expected


ROBOT = Cylinder(np.array([0.0, 0.0, 0.0]), np.array([0.0, 0.0, 400.0]), 30.0)


@pytest.mark.parametrize(
    "a, b, clearance, expected",
    [
        # parallel to the axis at radius + clearance: touching blocks
        ((40, 0, -100), (40, 0, 500), 10.0, BLOCKED),
        ((40.001, 0, -100), (40.001, 0, 500), 10.0, FREE),
        # across above the top cap at exactly the clearance
        ((-300, 0, 410), (300, 0, 410), 10.0, BLOCKED),
        ((-300, 0, 410.001), (300, 0, 410.001), 10.0, FREE),
        # past the rim, 3 out and 4 up: exactly 5 from the rim circle
        ((33, -200, 404), (33, 200, 404), 5.0, BLOCKED),
        ((33, -200, 404), (33, 200, 404), 4.99, FREE),
        # an inflated cylinder would block this one; the real offset is rounded
        ((34.9, -200, 404.9), (34.9, 200, 404.9), 5.0, FREE),
        # along the axis through both caps, and a point on the side
        ((0, 0, -50), (0, 0, 450), 0.0, BLOCKED),
        ((0, 30, 200), (0, 30, 200), 0.0, BLOCKED),
        ((0, 30.5, 200), (0, 30.5, 200), 0.4, FREE),
        # perpendicular to the axis, missing below the bottom cap
        ((-100, 0, -0.5), (100, 0, -0.5), 0.4, FREE),
    ],
)
def test_cylinder_touching_and_rims(a, b, clearance, expected):
    assert _status(ROBOT, a, b, clearance) == expected


@pytest.mark.parametrize(
    "shape, a, b, clearance, expected",
    [
        (Sphere(np.zeros(3), 100.0), (-200, 120, 0), (200, 120, 0), 20.0, BLOCKED),
        (Sphere(np.zeros(3), 100.0), (-200, 120.001, 0), (200, 120.001, 0), 20.0, FREE),
        (Sphere(np.zeros(3), 100.0), (100, 0, 0), (500, 0, 0), 0.0, BLOCKED),
        (Capsule(np.zeros(3), np.array([100.0, 0, 0]), 10.0), (-50, 15, 0), (150, 15, 0), 5.0, BLOCKED),
        (Capsule(np.zeros(3), np.array([100.0, 0, 0]), 10.0), (-50, 15.01, 0), (150, 15.01, 0), 5.0, FREE),
        (Capsule(np.zeros(3), np.array([100.0, 0, 0]), 10.0), (115, 0, -50), (115, 0, 50), 5.0, BLOCKED),
        (Capsule(np.zeros(3), np.array([100.0, 0, 0]), 10.0), (50, -50, 15), (50, 50, 15), 5.0, BLOCKED),
    ],
)
def test_sphere_and_capsule_touching(shape, a, b, clearance, expected):
    assert _status(shape, a, b, clearance) == expected


def test_oriented_box_is_the_rotated_axis_aligned_box():
    rng = np.random.default_rng(3)
    rotation = matrix_from_quaternion([0.9239, 0.0, 0.0, 0.3827])
    center = np.array([10.0, -20.0, 30.0])
    turned = Box(center, UNIT_BOX.half_size, rotation)
    a, b = random_segments(UNIT_BOX, rng, 2000)
    np.testing.assert_allclose(
        segment_distance(turned, center + a @ rotation.T, center + b @ rotation.T),
        segment_distance(UNIT_BOX, a, b),
        atol=1e-9,
    )


def test_workspace_sphere_keeps_segments_with_both_ends_inside():
    ws = Sphere(np.array([0.0, 0.0, 100.0]), 500.0)
    a = np.array([[0, 0, 600], [0, 0, 600], [0, 0, 0], [0, 0, 0]], float)
    b = np.array([[0, 0, -400], [0, 0, -400.001], [499, 0, 100], [400, 0, 401]], float)
    # on the boundary is inside; the chord of a ball never leaves it
    np.testing.assert_array_equal(workspace_status(ws, a, b), [FREE, BLOCKED, FREE, BLOCKED])


def test_registry_names_kinds_without_a_test():
    class Mesh:
        pass

    with pytest.raises(TypeError, match="no zone test registered for a Mesh"):
        zone_status(Mesh(), np.zeros((1, 3)), np.ones((1, 3)), 0.0)


def test_implicit_zone_is_reached_through_the_registry():
    tank = Implicit(("(x/300)^2 + (y/200)^2 + ((z-400)/100)^2 <= 1",), None)
    a = np.array([[-1000.0, 0, 400], [-1000.0, 500, 400]])
    b = np.array([[1000.0, 0, 400], [1000.0, 500, 400]])
    np.testing.assert_array_equal(zone_status(tank, a, b, 0.0), [BLOCKED, FREE])


def test_loading_robtest_keeps_round_to_nearest_arithmetic():
    # Interval libraries may switch the FPU to upward rounding for their own
    # sake; every closed form here (and every cost sum) assumes IEEE
    # round-to-nearest, so loading the scene and geometry must not change it.
    import robtest.scene  # noqa: F401  (loads every zone kind's parser)

    one, tiny = np.array([1.0]), np.array([2.0**-60])
    assert (one + tiny)[0] == 1.0
    assert (-one - tiny)[0] == -1.0


@pytest.mark.parametrize(
    "module",
    [
        "robtest.geometry.frames",
        "robtest.geometry.segments",
        "robtest.geometry.status",
        "robtest.geometry.scalar",
        "robtest.geometry.bounds",
        "robtest.graph.build",
        "robtest.bench.instances",
    ],
)
def test_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0
