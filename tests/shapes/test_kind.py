"""The record of a shape kind and its registry; a new kind added with one registration.

The ellipsoid below is a kind robtest does not have: one :func:`register`
call, and the scene loader reads it (with located errors), the placement
checks reject points in or near it, the graph blocks the moves that come
within the clearance of it, and the picture draws it. Its segment test (a
ternary search of the convex distance along the move, the point distance by
bisection on the Lagrange multiplier) is checked against an independent
reference: the distance to densely sampled points of its surface and along
the move.
"""

from __future__ import annotations

import dataclasses
import io
from dataclasses import dataclass

import numpy as np
import pytest

from every_shape import every_shape_scene, graph_of, plan_of
from robtest.emit.outlines import Outline, circle
from robtest.emit.picture import plan_picture
from robtest.errors import SceneError
from robtest.geometry.points import point_distance
from robtest.geometry.status import BLOCKED, FREE, zone_status
from robtest.graph.build import build_graph
from robtest.scene import scene_from_dict
from robtest.scene.model import Zone
from robtest.shapes import (Lazy, ShapeKind, Sphere, kind_named, kind_of, kinds, register, unregister,
                            workspace_kinds, zone_kinds)


# -- the registry -------------------------------------------------------------------


def test_the_built_in_kinds_in_the_order_scenes_list_them():
    assert [kind.name for kind in kinds()] == ["sphere", "box", "cylinder", "capsule", "implicit", "mesh"]
    assert list(zone_kinds()) == ["sphere", "box", "cylinder", "capsule", "implicit", "mesh"]
    assert list(workspace_kinds()) == ["sphere", "implicit"]
    assert kind_named("implicit").method == "interval" and kind_named("box").method == "closed form"
    assert kind_of(Sphere(np.zeros(3), 1.0)) is kind_named("sphere")


def test_every_hook_of_every_kind_resolves_to_a_function():
    for kind in kinds():
        for hook in ("parse", "bounds", "zone_test", "point_distance", "outline",
                     "workspace_test", "segment_sq_distance", "scalar_reference", "surface",
                     "clearance_test", "describe"):
            value = getattr(kind, hook)
            if isinstance(value, Lazy):
                assert callable(value.resolve()), (kind.name, hook)
            else:
                assert value is None or callable(value), (kind.name, hook)


def test_a_kind_is_registered_once():
    with pytest.raises(ValueError, match="registered already"):
        register(dataclasses.replace(kind_named("sphere")))
    with pytest.raises(KeyError):
        unregister("no such kind")
    with pytest.raises(TypeError, match="no shape kind registered for a str"):
        kind_of("sphere")


def test_lazy_hooks_are_named_module_colon_function():
    with pytest.raises(ValueError, match="named 'module:function'"):
        Lazy("robtest.geometry.status.sphere_status")
    with pytest.raises(TypeError, match="hook 'bounds' of kind 'x' is not a function"):
        ShapeKind("x", object, parse=len, bounds=3, zone_test=len, point_distance=len, outline=len)


# -- a new kind: the axis-aligned ellipsoid ---------------------------------------------------


@dataclass(frozen=True, eq=False)
class Ellipsoid:
    """``sum(((p - center) / radii)^2) <= 1``; ``center``, ``radii`` ``(3,) float`` mm."""

    center: np.ndarray
    radii: np.ndarray


def parse_ellipsoid(f):
    if not f.mapping(required=("center", "radii")):
        return None
    center = f.at("center").vector()
    radii = [f.at("radii").at(k).number(above=0) for k in range(3)] if f.at("radii").vector() is not None else None
    if center is None or radii is None or None in radii:
        return None
    return Ellipsoid(center, np.array(radii))


def ellipsoid_point_distance(shape: Ellipsoid, points: np.ndarray) -> np.ndarray:
    """Exact distance (0 inside): the closest point is ``e^2 y / (e^2 + s)`` for the root s >= 0
    of ``sum((e y / (e^2 + s))^2) = 1``, found by bisection (it decreases in s)."""
    y = np.abs(np.asarray(points, float).reshape(-1, 3) - shape.center)
    e2 = shape.radii**2
    inside = np.sum(y**2 / e2, axis=1) <= 1
    lo = np.zeros(len(y))
    hi = np.max(shape.radii) * np.linalg.norm(y, axis=1) + 1.0
    for _ in range(70):  # the root to 2^-70 of its bracket
        s = 0.5 * (lo + hi)
        above = np.sum(e2 * y**2 / (e2 + s[:, None]) ** 2, axis=1) > 1
        lo, hi = np.where(above, s, lo), np.where(above, hi, s)
    closest = e2 * y / (e2 + hi[:, None])
    return np.where(inside, 0.0, np.linalg.norm(y - closest, axis=1))


def ellipsoid_zone_test(shape: Ellipsoid, a, b, clearance: float) -> np.ndarray:
    """BLOCKED where the segment meets the ellipsoid or its distance, convex along it, has a
    minimum <= clearance."""
    # meeting it: the scaled squared norm is a convex quadratic in t, minimised in closed form
    u, v = (a - shape.center) / shape.radii, (b - a) / shape.radii
    vv = np.sum(v * v, axis=1)
    t = np.clip(-np.sum(u * v, axis=1) / np.where(vv > 0, vv, 1.0), 0.0, 1.0)
    meets = np.sum((u + t[:, None] * v) ** 2, axis=1) <= 1
    lo, hi = np.zeros(len(a)), np.ones(len(a))
    along = lambda t: ellipsoid_point_distance(shape, a + t[:, None] * (b - a))  # noqa: E731
    for _ in range(70):  # ternary search: to (2/3)^70 of the move
        t1, t2 = lo + (hi - lo) / 3, hi - (hi - lo) / 3
        left = along(t1) <= along(t2)
        hi, lo = np.where(left, t2, hi), np.where(left, lo, t1)
    nearest = np.minimum.reduce([along(lo), along(np.zeros(len(a))), along(np.ones(len(a)))])
    return np.where(meets | (nearest <= clearance), BLOCKED, FREE).astype(np.int8)


def ellipsoid_outline(shape: Ellipsoid, frame) -> Outline:
    """Its three principal ellipses: lines in 3-D, and their hull is its shadow."""
    lines = []
    for k in range(3):
        unit = circle(np.zeros(3), np.eye(3)[k], 1.0)
        lines.append(shape.center + unit * shape.radii)
    return Outline(tuple(lines), np.vstack(lines))


ELLIPSOID = ShapeKind(
    name="ellipsoid",
    shape_type=Ellipsoid,
    parse=parse_ellipsoid,
    bounds=lambda shape: (shape.center - shape.radii, shape.center + shape.radii),
    zone_test=ellipsoid_zone_test,
    point_distance=ellipsoid_point_distance,
    outline=ellipsoid_outline,
    method="bisection",
)


@pytest.fixture
def ellipsoid_kind():
    register(ELLIPSOID)  # the one registration
    yield ELLIPSOID
    unregister("ellipsoid")


EGG = {"center": [300, -200, 400], "radii": [250, 120, 80]}


def on_surface(shape: Ellipsoid, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    unit = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    return shape.center + unit * shape.radii


def sampled_point_distance(shape: Ellipsoid, q: np.ndarray, n: int = 120) -> tuple[float, float]:
    """Distance from ``q`` to the nearest of surface points sampled by angle, and the sampling's
    largest gap (mm): a coarse grid, then a fine one around its best sample."""
    theta, phi = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(-np.pi, np.pi, 2 * n), indexing="ij")
    d = np.linalg.norm(on_surface(shape, theta, phi) - q, axis=-1)
    k = np.unravel_index(np.argmin(d), d.shape)
    step = np.pi / (n - 1)
    fine = np.linspace(-3 * step, 3 * step, 121)
    theta, phi = np.meshgrid(theta[k] + fine, phi[k] + fine, indexing="ij")
    d = np.linalg.norm(on_surface(shape, theta, phi) - q, axis=-1)
    return float(d.min()), float(np.max(shape.radii) * np.sqrt(2) * (fine[1] - fine[0]))


def test_the_point_distance_against_sampled_surface_points(ellipsoid_kind):
    shape = Ellipsoid(np.array(EGG["center"], float), np.array(EGG["radii"], float))
    rng = np.random.default_rng(1)
    p = rng.uniform(-200, 800, (120, 3)) + [0, -500, 0]
    got = point_distance(shape, p)
    inside = np.sum(((p - shape.center) / shape.radii) ** 2, axis=1) <= 1
    assert np.all(got[inside] == 0) and (~inside).sum() > 80
    for q, distance in zip(p[~inside], got[~inside]):
        sampled, gap = sampled_point_distance(shape, q)
        # no surface point is nearer than the distance; the nearest sample is within the gap
        assert sampled - gap <= distance <= sampled + 1e-9


def scene_with(zone: dict, points, clearance=10.0) -> dict:
    return {
        "robtest": 1,
        "workspace": {"sphere": {"center": [0, 0, 300], "radius": 1200}},
        "zones": [{"name": "egg", **zone}],
        "clearance": clearance,
        "points": [{"name": f"p{k}", "at": list(map(float, at))} for k, at in enumerate(points)],
    }


def test_the_scene_loader_reads_the_new_kind_and_locates_its_errors(ellipsoid_kind):
    scene = scene_from_dict(scene_with({"ellipsoid": EGG}, [[-500, 0, 0]]))
    egg = scene.zones[0].shape
    assert isinstance(egg, Ellipsoid) and egg.radii.tolist() == [250, 120, 80]
    with pytest.raises(SceneError) as info:
        scene_from_dict(scene_with({"ellipsoid": {"center": [0, 0, 0], "radii": [1, 0, 1]}}, [[-500, 0, 0]]))
    assert info.value.problems == ["zones[0].ellipsoid.radii[1]: must be > 0, got 0"]
    with pytest.raises(SceneError, match=r"zones\[0\]\.elipsoid: unknown key 'elipsoid' \(did you mean 'ellipsoid'\?\)"):
        scene_from_dict(scene_with({"elipsoid": EGG}, [[-500, 0, 0]]))
    # a kind without a workspace test is no workspace kind
    data = scene_with({"ellipsoid": EGG}, [[-500, 0, 0]])
    data["workspace"] = {"ellipsoid": EGG}
    with pytest.raises(SceneError, match=r"workspace\.ellipsoid: unknown key"):
        scene_from_dict(data)


def test_the_placement_checks_use_its_point_distance(ellipsoid_kind):
    points = [[-500, 0, 0], [300, -200, 400], [300, -200, 486]]  # far; inside; 6 mm above the top
    with pytest.raises(SceneError) as info:
        scene_from_dict(scene_with({"ellipsoid": EGG}, points))
    assert info.value.problems == [
        "points[1]: point 'p1' is inside zone 'egg'",
        "points[2]: point 'p2' is 6 mm from zone 'egg', within the clearance 10 mm",
    ]
    scene_from_dict(scene_with({"ellipsoid": EGG}, points[::2], clearance=5.9))


def sampled_segment_distance(shape: Ellipsoid, a, b, k: int = 500):
    """The point distance at ``k`` points along each move: its minimum and half the spacing."""
    t = np.linspace(0, 1, k)
    pts = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
    d = ellipsoid_point_distance(shape, pts.reshape(-1, 3)).reshape(len(a), k)
    return d.min(axis=1), np.linalg.norm(b - a, axis=1) / (k - 1) / 2


@pytest.mark.slow
def test_the_graph_blocks_what_the_sampled_reference_says(ellipsoid_kind):
    rng = np.random.default_rng(4)
    shape = Ellipsoid(np.array(EGG["center"], float), np.array(EGG["radii"], float))
    candidates = rng.uniform(-700, 900, (400, 3)) + [0, -200, 300]
    far = (point_distance(shape, candidates) > 12) & (np.linalg.norm(candidates - [0, 0, 300], axis=1) < 1150)
    points = candidates[far][:26]
    scene = scene_from_dict(scene_with({"ellipsoid": EGG}, points))
    graph = build_graph(scene)
    i, j = np.triu_indices(len(points), 1)
    nearest, half_step = sampled_segment_distance(scene.zones[0].shape, points[i], points[j])
    blocked = graph.blocked_by[i, j] == 1
    sure_blocked = nearest < 10.0 - 1e-6  # a sampled point is within the clearance
    sure_free = nearest > 10.0 + half_step + 1e-6  # no point between samples gets that close
    assert np.all(blocked[sure_blocked]) and not np.any(blocked[sure_free])
    assert sure_blocked.sum() > 20 and sure_free.sum() > 100
    assert (sure_blocked | sure_free).mean() > 0.97
    egg = next(s for s in graph.zone_stats if s.name == "egg")
    assert egg.method == "bisection" and egg.blocked == int(blocked.sum())


@pytest.mark.slow
def test_the_picture_draws_it(ellipsoid_kind):
    import matplotlib.image

    scene = every_shape_scene()
    egg = Ellipsoid(np.array([-300.0, -300, 900]), np.array([250.0, 120, 80]))
    with_egg = dataclasses.replace(scene, zones=scene.zones + (Zone("egg", egg),))
    png = plan_picture(with_egg, graph_of(with_egg), plan_of(with_egg, ["p10", "p20"]))
    rgb = np.round(matplotlib.image.imread(io.BytesIO(png), format="png")[..., :3] * 255)
    pink = np.array([227, 119, 194])  # the sixth zone's colour, its line or its 30 % fill
    fill = np.round(0.3 * pink + 0.7 * 255)
    drawn = (np.all(np.abs(rgb - pink) <= 10, axis=2) | np.all(np.abs(rgb - fill) <= 6, axis=2)).sum()
    assert drawn > 2000
    assert zone_status(egg, np.array([[-600.0, -300, 900]]), np.array([[0.0, -300, 900]])).tolist() == [BLOCKED]
