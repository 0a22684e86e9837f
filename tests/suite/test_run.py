"""A suite of a scene: every figure of the Suite recomputed from the trajectories' point names and
the graph's cost matrix alone, the quality against the enumerated optimum, until-covered on a
14-point cell, and located refusals before any graph is built."""

from __future__ import annotations

import itertools
import math
from importlib.resources import files

import pytest

from oracle import best_by_enumeration
from robtest.errors import SceneError
from robtest.scene.load import load_scene, scene_from_dict
from robtest.scene.model import SearchSpec, SuiteSpec
from robtest.solve import SearchOptions
from robtest.solve.validate import check_path
from robtest.suite import suite_scene

EXAMPLES = files("robtest") / "examples"


@pytest.fixture(scope="module")
def fig3():
    return load_scene(EXAMPLES / "fig3.yaml")


@pytest.fixture(scope="module")
def fig3_suite(fig3):
    return suite_scene(fig3, SuiteSpec(trajectories=3, time_limit_s=5), deterministic=True)


def _segments(graph):
    """Unordered point pairs with an arc, each with its cheapest cost either way."""
    names = graph.point_names
    out = {}
    for i, j in itertools.permutations(range(graph.n_points), 2):
        if math.isfinite(graph.cost[i, j]):
            key = frozenset((names[i], names[j]))
            out[key] = min(out.get(key, math.inf), float(graph.cost[i, j]))
    return out


def _moves_of(path):
    return {frozenset(pair) for pair in zip(path, path[1:])}


def test_every_figure_is_what_the_trajectories_cover(fig3_suite):
    suite, graph = fig3_suite
    segments = _segments(graph)
    index = {name: k for k, name in enumerate(graph.point_names)}
    covered, weight = set(), 0.0
    for plan, added in zip(suite.trajectories, suite.added):
        nodes = [index[p] for p in plan.path]
        cost = math.fsum(float(graph.cost[a, b]) for a, b in zip(nodes, nodes[1:]))
        assert plan.cost == pytest.approx(cost, abs=1e-9) and added.cost == pytest.approx(cost, abs=1e-9)
        check_path(graph, nodes, SearchOptions(min_cost=suite.quality.threshold))
        new = _moves_of(plan.path) - covered
        assert added.moves == added.items == len(new)
        assert added.weight == pytest.approx(math.fsum(segments[m] for m in new))
        assert added.moves > 0  # each adds something to those before it
        covered |= new
        weight += added.weight
        # each trajectory is a result file of its own, its waypoints the scene's points
        assert [w.name for w in plan.waypoints] == list(plan.path)
        assert plan.bound >= plan.cost
    c = suite.coverage
    assert c.moves == len(covered) and c.reachable == len(segments)
    assert c.weight == pytest.approx(math.fsum(segments[m] for m in covered))
    assert c.weight_reachable == pytest.approx(math.fsum(segments.values()))
    assert c.moves <= c.bound and c.weight <= c.weight_bound + 1e-6
    assert [p.module for p in (t.program for t in suite.trajectories)] == [
        f"trajectories_test_{k}" for k in (1, 2, 3)]


def test_quality_is_against_the_enumerated_optimum(fig3_suite):
    suite, graph = fig3_suite
    optimum = best_by_enumeration(graph.cost)[0]
    q = suite.quality
    assert q.reference == "optimum" and q.value == pytest.approx(optimum)
    assert q.threshold == pytest.approx(0.9 * optimum)
    for plan, added in zip(suite.trajectories, suite.added):
        assert added.quality == pytest.approx(plan.cost / optimum)
        assert plan.cost >= 0.9 * optimum - 1e-6


def test_diversity_is_recomputed_from_the_paths(fig3_suite):
    suite, _ = fig3_suite
    moves = [_moves_of(p.path) for p in suite.trajectories]
    for pair in suite.diversity.pairs:
        a, b = moves[pair.a - 1], moves[pair.b - 1]
        assert pair.shared == len(a & b)
        assert pair.share == pytest.approx(len(a & b) / min(len(a), len(b)))
        assert pair.distance == pytest.approx(1 - len(a & b) / len(a | b))
    assert len(suite.diversity.pairs) == 3


def test_until_covered_covers_every_reachable_move_of_the_cell():
    cell = load_scene(EXAMPLES / "cell.yaml")
    suite, graph = suite_scene(cell, SuiteSpec(until_covered=1.0, time_limit_s=10), deterministic=True)
    segments = _segments(graph)
    covered = set().union(*(_moves_of(p.path) for p in suite.trajectories))
    assert covered == set(segments)
    u = suite.until_covered
    assert u.reached and u.count == len(suite.trajectories) and u.covered_share == 1.0
    assert u.lower_bound is not None and u.count >= u.lower_bound
    # the default quality with until_covered is 0: every move, whatever it costs
    assert suite.settings.min_quality == 0.0
    # no trajectory is redundant: each covers a move no other does
    for k, plan in enumerate(suite.trajectories):
        others = set().union(*(_moves_of(p.path) for j, p in enumerate(suite.trajectories) if j != k))
        assert _moves_of(plan.path) - others


def test_bad_requests_are_refused_before_the_graph_is_built(fig3, monkeypatch):
    def no_graph(*args, **kwargs):
        raise AssertionError("built the graph although the request was refused")

    monkeypatch.setattr("robtest.graph.build.build_graph", no_graph)
    with pytest.raises(SceneError, match="search.start: unknown point 'p99'|p99"):
        suite_scene(fig3, SuiteSpec(trajectories=2), SearchSpec(start="p99"))
    bare = scene_from_dict({"robtest": 1, "workspace": {"sphere": {"center": [0, 0, 0], "radius": 100}},
                            "points": [{"name": "a", "at": [0, 0, 0]}, {"name": "b", "at": [10, 0, 0]}]})
    with pytest.raises(SceneError, match="zones needs zones in the scene"):
        suite_scene(bare, SuiteSpec(cover="zones"))


def test_deterministic_suites_are_the_same_dict(fig3):
    spec = SuiteSpec(trajectories=2, time_limit_s=3)
    one = suite_scene(fig3, spec, deterministic=True)[0].to_dict(deterministic=True)
    two = suite_scene(fig3, spec, deterministic=True)[0].to_dict(deterministic=True)
    assert one == two
    assert one["time"] == {"reach_s": 0.0, "solve_s": 0.0, "total_s": 0.0} and "stats" not in one
