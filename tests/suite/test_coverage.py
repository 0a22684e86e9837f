"""Coverage items: each kind against an independent count from the cost matrix, and zones
against dense sampling of every move."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from oracle import enumerate_trajectories, random_graph, random_grouped_graph
from suite_oracle import item_weights, items_of
from robtest.errors import SuiteError
from robtest.graph.build import build_graph
from robtest.scene.load import scene_from_dict
from robtest.suite.coverage import coverage_of

KINDS = ("moves", "directed-moves", "points", "configurations")


def _label_key(cover, k, graph):
    """The oracle's key of item k."""
    if cover.kind == "points":
        return graph.point_names.index(cover.labels[k])
    if cover.kind == "configurations":
        return graph.names.index(cover.labels[k])
    a, b = (int(v) for v in cover.ends[k])
    return (a, b) if cover.directed else frozenset((a, b))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(6))
def test_items_and_weights_match_a_count_from_the_costs(kind, seed):
    rng = np.random.default_rng(seed)
    if seed % 2:
        graph = random_grouped_graph(rng, 5, max_nodes=3, density=0.6, symmetric=seed % 3 == 0, inside=True)
    else:
        graph = random_graph(rng, 6, density=0.6, symmetric=seed % 4 == 0)
    cover = coverage_of(kind, graph)
    expected = item_weights(graph.cost, kind, graph.groups)
    got = {_label_key(cover, k, graph): w for k, w in enumerate(cover.weights.tolist())}
    assert got == pytest.approx(expected)
    assert cover.size == len(expected) and cover.total == pytest.approx(sum(expected.values()))
    for path, _ in itertools.islice(enumerate_trajectories(graph.cost, groups=graph.groups), 0, None, 7):
        mine = {_label_key(cover, k, graph) for k in cover.items_of(path).tolist()}
        assert mine == set(items_of(path, kind, graph.groups))


def test_a_move_and_its_reverse_are_one_segment_but_two_directed_moves():
    cost = np.array([[np.nan, 5.0, 1.0], [3.0, np.nan, np.nan], [1.0, np.nan, np.nan]])
    from oracle import graph_from_costs

    graph = graph_from_costs(cost)
    moves = coverage_of("moves", graph)
    assert moves.labels == ("p0 - p1", "p0 - p2") and moves.weights.tolist() == [3.0, 1.0]
    assert moves.items_of([0, 1]).tolist() == moves.items_of([1, 0]).tolist() == [0]
    directed = coverage_of("directed-moves", graph)
    assert directed.labels == ("p0 -> p1", "p0 -> p2", "p1 -> p0", "p2 -> p0")
    assert directed.items_of([1, 0, 2]).tolist() == [1, 2]


def _cell(zones, clearance=0.0):
    points = [{"name": f"q{k}", "at": at} for k, at in enumerate(
        [[-400, -300, 0], [400, -300, 0], [400, 300, 0], [-400, 300, 0], [0, 0, 300], [0, -450, -200]])]
    return scene_from_dict({"robtest": 1, "workspace": {"sphere": {"center": [0, 0, 0], "radius": 2000}},
                            "zones": zones, "clearance": clearance, "points": points})


def _dense_distance(a, b, zone):
    """Distance from the segment a-b to a sphere or axis-aligned box, by 20,001 samples."""
    t = np.linspace(0.0, 1.0, 20_001)[:, None]
    p = np.asarray(a, float) + t * (np.asarray(b, float) - np.asarray(a, float))
    if "sphere" in zone:
        s = zone["sphere"]
        return float(np.max([0.0, np.min(np.linalg.norm(p - s["center"], axis=1)) - s["radius"]]))
    lo, hi = np.array(zone["box"]["min"], float), np.array(zone["box"]["max"], float)
    gap = np.maximum(np.maximum(lo - p, p - hi), 0.0)
    return float(np.min(np.linalg.norm(gap, axis=1)))


def test_zone_items_are_the_moves_passing_near_a_zone_by_dense_sampling():
    zones = [{"name": "ball", "sphere": {"center": [0, -100, 0], "radius": 80}},
             {"name": "crate", "box": {"min": [150, 100, -50], "max": [300, 180, 50]}}]
    scene = _cell(zones, clearance=5.0)
    graph = build_graph(scene)
    near = 60.0
    cover = coverage_of("zones", graph, scene, near)
    moves = coverage_of("moves", graph)
    expected, per_zone = set(), {z["name"]: set() for z in zones}
    for k, (a, b) in enumerate(moves.ends.tolist()):
        for zone in zones:
            d = _dense_distance(scene.points[a].at, scene.points[b].at, zone)
            assert abs(d - near) > 1e-3, "a move this close to the limit cannot be judged by sampling"
            if d <= near:
                expected.add(moves.labels[k])
                per_zone[zone["name"]].add(moves.labels[k])
    assert set(cover.labels) == expected and 0 < len(expected) < moves.size
    for name, items in cover.near.items():
        assert {cover.labels[i] for i in items.tolist()} == per_zone[name]
    # the same weights as the moves, and arcs map to the kept items only
    for label, w in zip(cover.labels, cover.weights.tolist()):
        assert w == moves.weights[moves.labels.index(label)]
    kept = cover.arc_item[cover.arc_item >= 0]
    assert set(kept.tolist()) == set(range(cover.size))


def test_zones_asked_of_a_scene_without_zones_or_too_far_are_refused():
    scene = _cell([])
    with pytest.raises(SuiteError, match="the scene has no zones"):
        coverage_of("zones", build_graph(scene), scene, 50.0)
    far = _cell([{"name": "far", "sphere": {"center": [0, 0, -1500], "radius": 10}}])
    with pytest.raises(SuiteError, match="no reachable move passes within 5 mm of a zone"):
        coverage_of("zones", build_graph(far), far, 5.0)
    with pytest.raises(SuiteError, match="unknown coverage 'lines'"):
        coverage_of("lines", build_graph(far))
