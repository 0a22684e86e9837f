"""The plan picture: written, of the fixed size, not blank, deterministic, free of metadata."""

from __future__ import annotations

import io
import struct

import numpy as np
import pytest

from robtest.emit.picture import DPI, FIGURE_SIZE_IN, _hull_2d, plan_picture
from robtest.graph.model import Graph
from robtest.plan import Plan, Waypoint
from robtest.scene.model import (Box, Capsule, Cylinder, Implicit, Point, ProgramSpec, Scene, SearchSpec,
                                 Sphere, Zone)

TRAJECTORY_RGB = (220, 20, 60)  # matplotlib's "crimson"


def every_shape_scene() -> Scene:
    c, s = np.cos(np.pi / 8), np.sin(np.pi / 8)
    rotation = np.array([[c * c - s * s, -2 * c * s, 0], [2 * c * s, c * c - s * s, 0], [0, 0, 1.0]])
    zones = (
        Zone("robot", Cylinder(np.array([0, 0, -100.0]), np.array([0, 0, 400.0]), 150.0)),
        Zone("cabinet", Box(np.array([-500, 450, 250.0]), np.array([120, 170, 250.0]), rotation)),
        Zone("lamp", Sphere(np.array([150, 650, 850.0]), 120.0)),
        Zone("pipe", Capsule(np.array([-900, -650, 600.0]), np.array([900, -650, 600.0]), 45.0)),
        Zone("blob", Implicit(("x^2 + y^2 < 100^2",), np.array([[300, 500], [-100, 100], [700, 900.0]]))),
    )
    at = np.array([[500, -250, 250], [650, 0, 300], [500, 250, 250], [-100, 700, 400], [-600, 100, 500],
                   [100, -500, 800], [0, 300, 1100.0]])
    names = tuple(f"p{10 * (k + 1)}" for k in range(len(at)))
    cost = np.linalg.norm(at[:, None] - at[None], axis=2)
    np.fill_diagonal(cost, np.nan)
    return Scene(name="every-shape", workspace=Sphere(np.array([0, 0, 300.0]), 1100.0), zones=zones,
                 clearance=10.0, points=tuple(Point(n, a) for n, a in zip(names, at)), cost=cost)


def graph_of(scene: Scene, blocked_pairs=((0, 4), (2, 5))) -> Graph:
    n = len(scene.points)
    blocked_by = -np.ones((n, n), int)
    np.fill_diagonal(blocked_by, 0)
    for i, j in blocked_pairs:
        blocked_by[i, j] = blocked_by[j, i] = 1
    cost = np.where(blocked_by < 0, scene.cost, np.nan)
    return Graph(scene.names, scene.positions, cost, blocked_by, ("workspace", "robot"))


def plan_of(scene: Scene, path) -> Plan:
    by = {p.name: p for p in scene.points}
    return Plan(scene=scene.name, status="optimal" if path else "infeasible", cost=1000.0 if path else None,
                bound=1000.0 if path else None, path=tuple(path),
                waypoints=tuple(Waypoint(n, tuple(by[n].at)) for n in path), program=ProgramSpec(),
                search=SearchSpec(), graph_points=len(scene.points), graph_arcs=38, graph_density=0.9)


def png_size(png: bytes) -> tuple[int, int]:
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert png[12:16] == b"IHDR"
    return struct.unpack(">II", png[16:24])


def pixels(png: bytes) -> np.ndarray:
    import matplotlib.image

    rgba = matplotlib.image.imread(io.BytesIO(png), format="png")
    return np.round(rgba[..., :3] * 255).astype(int)


@pytest.fixture(scope="module")
def picture() -> bytes:
    scene = every_shape_scene()
    return plan_picture(scene, graph_of(scene), plan_of(scene, ["p10", "p20", "p60", "p50", "p70"]))


def test_picture_is_a_png_of_the_fixed_size(picture):
    assert png_size(picture) == (int(FIGURE_SIZE_IN[0] * DPI), int(FIGURE_SIZE_IN[1] * DPI))


def test_picture_is_not_blank_and_shows_the_trajectory(picture):
    rgb = pixels(picture)
    colours = np.unique(rgb.reshape(-1, 3), axis=0)
    assert len(colours) > 200  # zones, moves, labels, anti-aliasing: far from a blank canvas
    not_white = np.any(rgb < 245, axis=2).mean()
    assert 0.05 < not_white < 0.6
    crimson = np.all(np.abs(rgb - TRAJECTORY_RGB) <= 12, axis=2).sum()
    assert crimson > 1000  # the bold trajectory in three views


def test_without_a_trajectory_there_is_no_trajectory_colour():
    scene = every_shape_scene()
    png = plan_picture(scene, graph_of(scene), plan_of(scene, []))
    rgb = pixels(png)
    crimson = np.all(np.abs(rgb - TRAJECTORY_RGB) <= 12, axis=2).sum()
    assert crimson < 400  # only the legend's sample line remains
    assert png_size(png) == png_size(plan_picture(scene, graph_of(scene), plan_of(scene, ["p10", "p20"])))


def test_picture_is_deterministic_and_has_no_metadata(picture):
    scene = every_shape_scene()
    again = plan_picture(scene, graph_of(scene), plan_of(scene, ["p10", "p20", "p60", "p50", "p70"]))
    assert again == picture
    assert b"matplotlib" not in picture.lower() and b"tEXt" not in picture and b"tIME" not in picture


def test_user_style_settings_do_not_change_the_picture(picture):
    import matplotlib

    scene = every_shape_scene()
    with matplotlib.rc_context({"lines.linewidth": 7, "figure.facecolor": "black", "font.size": 20}):
        styled = plan_picture(scene, graph_of(scene), plan_of(scene, ["p10", "p20", "p60", "p50", "p70"]))
    assert styled == picture


def test_projection_hull_against_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(30):
        pts = rng.normal(size=(40, 2))
        hull = _hull_2d(pts)
        # every point is inside or on every hull edge (counter-clockwise: left of or on each edge)
        edges = np.roll(hull, -1, axis=0) - hull
        rel = pts[:, None, :] - hull[None, :, :]
        cross = edges[None, :, 0] * rel[..., 1] - edges[None, :, 1] * rel[..., 0]
        assert np.all(cross >= -1e-8)  # vertices are rounded to 1e-9
        # and every hull vertex is one of the points
        assert all(np.any(np.all(np.isclose(pts, v), axis=1)) for v in hull)
