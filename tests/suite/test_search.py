"""The suite search against brute force: every trajectory valid and good enough, the covered
weight the enumerated optimum on small graphs and never above the stated bound, until-covered
counts no fewer than the fewest possible, and the same suite twice in deterministic mode."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from oracle import best_by_enumeration, graph_from_costs, random_graph, random_grouped_graph
from suite_oracle import best_count, best_suite, item_weights, items_of
from robtest.solve import SearchOptions
from robtest.solve.validate import check_path
from robtest.suite.coverage import coverage_of
from robtest.suite.search import SuiteRequest, search_suite

KINDS = ("moves", "directed-moves", "points", "configurations")


def _case(seed):
    """A small graph (5 or 6 points, some with two configurations) and its fixed ends."""
    rng = np.random.default_rng(300 + seed)
    if seed % 3 == 2:
        return random_grouped_graph(rng, 4, max_nodes=2, density=0.7, symmetric=seed % 2 == 0), None, None
    n = int(rng.integers(5, 7))
    graph = random_graph(rng, n, density=0.65, symmetric=seed % 2 == 0)
    start = 0 if seed % 4 == 1 else None
    end = n - 1 if seed % 5 == 3 else None
    return graph, start, end


def _covered(paths, kind, groups):
    """The oracle's items of ``paths`` and their weight, from the cost matrix alone."""
    union = frozenset().union(*(items_of(p, kind, groups) for p in paths)) if paths else frozenset()
    return union


def _path_cost(cost, path):
    return math.fsum(float(cost[a, b]) for a, b in zip(path, path[1:]))


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(6))
def test_k_trajectories_are_valid_good_enough_and_cover_the_enumerated_optimum(kind, seed):
    graph, start, end = _case(seed)
    options = SearchOptions(start=start, end=end)
    best = best_by_enumeration(graph.cost, start, end, groups=graph.groups)
    assert best is not None
    optimum = best[0]
    weights = item_weights(graph.cost, kind, graph.groups)
    cover = coverage_of(kind, graph)
    for k in (1, 2, 3):
        found = search_suite(graph, cover, options,
                             SuiteRequest(trajectories=k, min_quality=0.9, time_limit_s=10, deterministic=True))
        # the reference is the optimum, and the threshold 90% of it
        assert found.reference.kind == "optimum"
        assert found.reference.value == pytest.approx(optimum, abs=1e-6)
        assert found.reference.threshold == pytest.approx(0.9 * optimum, abs=1e-6)
        assert 1 <= len(found.paths) <= k
        for path in found.paths:
            # the solver-agnostic validator, with the threshold as min_cost
            check_path(graph, path, replace(options, min_cost=found.reference.threshold))
            assert _path_cost(graph.cost, path) >= 0.9 * optimum - 1e-3 * len(path)
        union = _covered(found.paths, kind, graph.groups)
        weight = math.fsum(weights[item] for item in union)
        expected, _, _ = best_suite(graph.cost, k, kind, 0.9 * optimum - 1e-3 * graph.n, start, end,
                                    groups=graph.groups)
        assert weight <= found.bound.weight + 1e-6 and len(union) <= found.bound.items
        assert found.status == "optimal"
        assert weight == pytest.approx(expected, abs=1e-3)


@pytest.mark.parametrize("seed", range(4))
def test_without_the_exact_models_the_greedy_suite_stays_valid_and_below_the_optimum(seed):
    graph, start, end = _case(seed)
    options = SearchOptions(start=start, end=end)
    cover = coverage_of("moves", graph)
    request = SuiteRequest(trajectories=3, min_quality=0.8, time_limit_s=5, deterministic=True,
                           exact=False, subproblem_model=False)
    found = search_suite(graph, cover, options, request)
    optimum = best_by_enumeration(graph.cost, start, end, groups=graph.groups)[0]
    threshold = 0.8 * optimum
    weights = item_weights(graph.cost, "moves", graph.groups)
    expected, _, _ = best_suite(graph.cost, 3, "moves", threshold - 1e-6, start, end, groups=graph.groups)
    union = _covered(found.paths, "moves", graph.groups)
    weight = math.fsum(weights[i] for i in union)
    assert found.paths and weight <= expected + 1e-6 <= found.bound.weight + 1e-3
    for path in found.paths:
        check_path(graph, path, replace(options, min_cost=threshold - 1e-6))
    # each trajectory in suite order adds something new
    seen = set()
    for path in found.paths:
        assert items_of(path, "moves", graph.groups) - seen
        seen |= items_of(path, "moves", graph.groups)


@pytest.mark.parametrize("seed", range(3))
def test_revisits_allowed_every_trajectory_still_passes_the_validator(seed):
    rng = np.random.default_rng(seed)
    graph = random_graph(rng, 5, density=0.8, symmetric=True)
    options = SearchOptions(max_visits=2)
    cover = coverage_of("directed-moves", graph)
    found = search_suite(graph, cover, options, SuiteRequest(trajectories=2, min_quality=0.5, time_limit_s=4,
                                                             deterministic=True))
    optimum = best_by_enumeration(graph.cost, max_visits=2)[0]
    assert found.paths
    for path in found.paths:
        check_path(graph, path, replace(options, min_cost=0.5 * optimum - 1e-6))
    union = _covered(found.paths, "directed-moves", graph.groups)
    weight = math.fsum(item_weights(graph.cost, "directed-moves")[i] for i in union)
    assert weight <= found.bound.weight + 1e-6


_UNTIL_CASES = [pytest.param(kind, seed, marks=pytest.mark.slow) if (kind, seed) == ("directed-moves", 4)
                else (kind, seed)  # the brute-force count of that one takes seconds
                for kind in ("moves", "directed-moves", "points") for seed in range(6)]


@pytest.mark.parametrize("kind, seed", _UNTIL_CASES)
def test_until_covered_covers_every_reachable_item_with_no_fewer_than_the_fewest(kind, seed):
    graph, start, end = _case(seed)
    options = SearchOptions(start=start, end=end)
    cover = coverage_of(kind, graph)
    fewest = best_count(graph.cost, kind, 0.0, start, end, groups=graph.groups, most=8)
    found = search_suite(graph, cover, options, SuiteRequest(trajectories=None, until_covered=1.0,
                                                             min_quality=0.0, time_limit_s=5,
                                                             deterministic=True))
    if fewest is None:  # items only an arc into a fixed start (out of a fixed end) covers
        assert found.lower_bound is None or found.stopped is not None
        return
    assert found.lower_bound is not None and found.lower_bound <= fewest <= len(found.paths)
    reachable = set(item_weights(graph.cost, kind, graph.groups))
    assert _covered(found.paths, kind, graph.groups) == reachable
    for path in found.paths:
        check_path(graph, path, options)
    if found.status == "optimal":
        assert len(found.paths) == found.lower_bound == fewest


@pytest.mark.parametrize("share", (0.5, 0.8))
def test_until_a_share_is_covered_the_share_is_reached(share):
    graph, start, end = _case(0)
    cover = coverage_of("moves", graph)
    found = search_suite(graph, cover, SearchOptions(), SuiteRequest(trajectories=None, until_covered=share,
                                                                     min_quality=0.0, time_limit_s=5,
                                                                     deterministic=True))
    reachable = item_weights(graph.cost, "moves")
    covered = _covered(found.paths, "moves", None)
    assert len(covered) >= math.ceil(share * len(reachable) - 1e-9)
    fewest = best_count(graph.cost, "moves", share=share)
    assert found.lower_bound <= fewest <= len(found.paths)


def test_until_covered_keeps_the_quality_asked():
    graph, _, _ = _case(0)
    optimum = best_by_enumeration(graph.cost)[0]
    found = search_suite(graph, coverage_of("moves", graph), SearchOptions(),
                         SuiteRequest(trajectories=None, until_covered=1.0, min_quality=0.7, time_limit_s=5,
                                      deterministic=True))
    assert found.reference.threshold == pytest.approx(0.7 * optimum)
    for path in found.paths:
        assert _path_cost(graph.cost, path) >= 0.7 * optimum - 1e-6
    # moves that no trajectory of that cost uses stay uncovered, and the bound says so
    fewest = best_count(graph.cost, "moves", threshold=0.7 * optimum - 1e-6, share=1.0)
    if fewest is not None and found.stopped is None:
        assert fewest <= len(found.paths)


def test_a_min_cost_above_every_trajectory_is_proved_infeasible():
    graph, _, _ = _case(0)
    optimum = best_by_enumeration(graph.cost)[0]
    found = search_suite(graph, coverage_of("moves", graph), SearchOptions(min_cost=optimum + 1.0),
                         SuiteRequest(trajectories=2, time_limit_s=5, deterministic=True))
    assert found.status == "infeasible" and found.paths == ()


def test_a_complete_graph_is_covered_by_its_hamiltonian_decomposition():
    # K_6 splits into 3 Hamiltonian paths: 3 trajectories cover all 15 segments, none fewer can
    graph = graph_from_costs(np.ones((6, 6)))
    cover = coverage_of("moves", graph)
    found = search_suite(graph, cover, SearchOptions(), SuiteRequest(trajectories=3, min_quality=1.0,
                                                                     time_limit_s=10, deterministic=True))
    assert found.status == "optimal" and len(_covered(found.paths, "moves", None)) == 15
    assert all(len(p) == 6 for p in found.paths)
    until = search_suite(graph, cover, SearchOptions(), SuiteRequest(trajectories=None, until_covered=1.0,
                                                                     min_quality=0.0, time_limit_s=5,
                                                                     deterministic=True))
    assert until.lower_bound == 3 and len(until.paths) >= 3


@pytest.mark.slow
def test_deterministic_mode_gives_the_same_suite():
    rng = np.random.default_rng(7)
    graph = random_graph(rng, 9, density=0.7, symmetric=True)
    cover = coverage_of("moves", graph)
    request = SuiteRequest(trajectories=3, min_quality=0.9, time_limit_s=2, deterministic=True)
    first = search_suite(graph, cover, SearchOptions(), request)
    second = search_suite(graph, cover, SearchOptions(), request)
    assert first.paths == second.paths and first.status == second.status
    assert first.bound == second.bound
