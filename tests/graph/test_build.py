"""The reachability graph: first-blocker labels, mirroring, cost holes, blocks, stats."""

from __future__ import annotations

import numpy as np
import pytest
from shape_oracle import ref_segment_distance

from robtest.bench.instances import random_scene
from robtest.geometry.status import FREE, UNDECIDED
from robtest.graph.build import build_graph, pair_blocks
from robtest.scene.load import load_scene, scene_from_dict
from robtest.scene.model import Point, Scene, Zone
from robtest.shapes import Box, Cylinder, ShapeKind, Sphere, register, unregister

EXAMPLES = "src/robtest/examples"


def make_scene(points, zones, cost=None, clearance=0.0, workspace=None):
    pts = tuple(Point(f"p{k}", np.array(p, float)) for k, p in enumerate(points))
    at = np.array(points, float)
    if cost is None:
        cost = np.linalg.norm(at[:, None] - at[None], axis=2)
        np.fill_diagonal(cost, np.nan)
    workspace = workspace or Sphere(np.zeros(3), 1000.0)
    zones = tuple(Zone(name, shape) for name, shape in zones)
    return Scene("t", workspace, zones, clearance, pts, cost)


WALL = Box(np.zeros(3), np.array([10.0, 300.0, 300.0]), np.eye(3))
POST = Cylinder(np.array([0.0, 0, -300]), np.array([0.0, 0, 300]), 50.0)
LINE = [(-200, 0, 0), (200, 0, 0), (200, 200, 0)]


def test_first_blocker_in_scene_order():
    g = build_graph(make_scene(LINE, [("wall", WALL), ("post", POST)]))
    assert g.blockers == ("workspace", "wall", "post", "cost")
    assert g.blockers[g.blocked_by[0, 1]] == "wall"
    g = build_graph(make_scene(LINE, [("post", POST), ("wall", WALL)]))
    assert g.blockers[g.blocked_by[0, 1]] == "post"
    assert g.blocked_by[1, 2] == -1 and g.cost[1, 2] == pytest.approx(200.0)


def test_workspace_comes_first():
    outside = [(-200, 0, 0), (1200, 0, 0)]  # only a Scene built by hand can hold it
    g = build_graph(make_scene(outside, [("wall", WALL)]))
    assert g.blockers[g.blocked_by[0, 1]] == "workspace"
    assert g.zone_stats[0].blocked == 1 and g.zone_stats[1].blocked == 0


def test_cost_holes_are_directed_and_come_last():
    cost = np.array([[np.nan, np.nan, 5.0], [np.nan, np.nan, 7.0], [5.0, np.nan, np.nan]])
    g = build_graph(make_scene(LINE, [("wall", WALL)], cost=cost))
    name = lambda i, j: g.blockers[g.blocked_by[i, j]] if g.blocked_by[i, j] >= 0 else None  # noqa: E731
    assert name(0, 1) == name(1, 0) == "wall"  # geometry wins over the missing cost
    assert name(1, 2) is None and g.cost[1, 2] == 7.0
    assert name(2, 1) == "cost" and np.isnan(g.cost[2, 1])
    assert [name(k, k) for k in range(3)] == ["cost"] * 3
    assert not g.symmetric
    assert name(0, 2) == "wall"  # crosses the wall too
    assert g.n_arcs == 1 and g.density == pytest.approx(1 / 6)


@pytest.mark.parametrize("seed", [0, 1])
def test_random_scene_graph_matches_pairwise_reference(seed):
    scene = scene_from_dict(random_scene(45, 11, seed), None, "random")
    g = build_graph(scene)
    assert np.array_equal(g.blocked_by, g.blocked_by.T)  # mirrored
    assert g.symmetric
    n = g.n
    i, j = np.triu_indices(n, 1)
    a, b = scene.positions[i], scene.positions[j]
    want = np.full(len(i), -1)
    decided = np.ones(len(i), bool)
    for code, zone in reversed(list(enumerate(scene.zones, start=1))):
        d = ref_segment_distance(zone.shape, a, b, steps=80)
        decided &= np.abs(d - scene.clearance) > 1e-6
        want[d <= scene.clearance] = code
    assert decided.mean() > 0.99
    got = g.blocked_by[i, j]
    np.testing.assert_array_equal(got[decided], want[decided])
    # every arc carries the scene's cost; density is arcs over ordered pairs
    arcs = g.blocked_by < 0
    np.testing.assert_array_equal(g.cost[arcs], scene.cost[arcs])
    assert g.density == pytest.approx(arcs.sum() / (n * (n - 1)))
    assert 0.3 < g.density < 0.95


def test_blocks_and_skipping_do_not_change_the_graph():
    scene = scene_from_dict(random_scene(60, 8, 3), None, "random")
    ref = build_graph(scene)
    for kwargs in ({"block_pairs": 1}, {"block_pairs": 97}, {"skip_blocked": False}):
        g = build_graph(scene, **kwargs)
        np.testing.assert_array_equal(g.blocked_by, ref.blocked_by)
        np.testing.assert_array_equal(g.cost, ref.cost)


@pytest.mark.parametrize("n, block", [(0, 10), (1, 10), (2, 1), (7, 1), (7, 5), (30, 64), (30, 10_000)])
def test_pair_blocks_cover_every_pair_once(n, block):
    pairs = [(int(x), int(y)) for i, j in pair_blocks(n, block) for x, y in zip(i, j)]
    assert sorted(pairs) == [(x, y) for x in range(n) for y in range(x + 1, n)]
    sizes = [len(i) for i, _ in pair_blocks(n, block)]
    assert all(s <= max(block, n - 1) for s in sizes)


def test_zone_stats_count_the_segments_asked():
    scene = scene_from_dict(random_scene(50, 6, 2), None, "random")
    g = build_graph(scene)
    total = 50 * 49 // 2
    asked = total
    for stats in g.zone_stats:
        assert stats.free + stats.blocked + stats.undecided == asked
        asked = stats.free  # the next blocker is asked about what is still free
    g_all = build_graph(scene, skip_blocked=False)
    assert all(s.free + s.blocked + s.undecided == total for s in g_all.zone_stats)
    assert [s.blocked for s in g_all.zone_stats] >= [s.blocked for s in g.zone_stats]


class Fog:
    """A zone kind unknown to robtest, registered by the test below."""


@pytest.fixture
def fog_kind():
    def fog_test(shape, a, b, clearance):
        # undecided where the segment starts left of x = 0
        return np.where(a[:, 0] < 0, UNDECIDED, FREE).astype(np.int8)

    def unused(*args):
        raise AssertionError("the graph does not need this hook")

    register(ShapeKind("fog", Fog, parse=unused, bounds=lambda shape: None, zone_test=fog_test,
                       point_distance=unused, outline=unused, method="interval"))
    yield
    unregister("fog")


def test_registered_kind_with_undecided_segments(fog_kind):
    g = build_graph(make_scene(LINE, [("fog", Fog())]))
    assert g.blockers[g.blocked_by[0, 1]] == "fog"  # undecided counts as blocked
    assert g.blocked_by[1, 2] == -1
    fog = g.zone_stats[1]
    assert (fog.free, fog.blocked, fog.undecided, fog.method) == (1, 0, 2, "interval")
