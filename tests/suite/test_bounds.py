"""The proved bounds hold against brute force, and are met where the arguments are tight."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oracle import graph_from_costs, random_graph, random_grouped_graph
from suite_oracle import best_count, best_suite
from robtest.solve import SearchOptions
from robtest.solve.problem import search_problem
from robtest.suite.bounds import count_lower_bound, cover_bound, point_capacity
from robtest.suite.coverage import coverage_of

KINDS = ("moves", "directed-moves", "points", "configurations")


def _case(seed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(4, 7))
    if seed % 3 == 2:
        return random_grouped_graph(rng, 4, max_nodes=2, density=0.7, symmetric=seed % 2 == 0), None, None
    graph = random_graph(rng, n, density=0.7, symmetric=seed % 2 == 0)
    start = 0 if seed % 4 == 1 else None
    end = n - 1 if seed % 5 == 3 else None
    return graph, start, end


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(8))
def test_no_set_of_k_trajectories_covers_more_than_the_bound(kind, seed):
    graph, start, end = _case(seed)
    options = SearchOptions(start=start, end=end)
    problem = search_problem(graph, options)
    cover = coverage_of(kind, graph)
    for k in (1, 2, 3):
        weight, count, _ = best_suite(graph.cost, k, kind, 0.0, start, end, groups=graph.groups)
        bound = cover_bound(cover, problem, k)
        assert weight <= bound.weight + 1e-9 and count <= bound.items


@pytest.mark.parametrize("seed", range(6))
def test_k_times_the_best_cost_bounds_the_weight_of_moves(seed):
    from oracle import best_by_enumeration

    graph, start, end = _case(seed)
    best = best_by_enumeration(graph.cost, start, end, groups=graph.groups)[0]
    problem = search_problem(graph, SearchOptions(start=start, end=end))
    for kind in ("moves", "directed-moves"):
        cover = coverage_of(kind, graph)
        for k in (1, 2):
            bound = cover_bound(cover, problem, k, single_bound=best)
            assert bound.weight <= k * best + 1e-9
            assert best_suite(graph.cost, k, kind, 0.0, start, end, groups=graph.groups)[0] <= bound.weight + 1e-9


_COUNT_CASES = [pytest.param(kind, seed, marks=pytest.mark.slow) if (kind, seed) in (("directed-moves", 0),
                                                                                  ("directed-moves", 4))
                else (kind, seed)  # the brute-force count of those two takes seconds
                for kind in ("moves", "directed-moves", "points") for seed in range(8)]


@pytest.mark.parametrize("kind, seed", _COUNT_CASES)
def test_the_count_lower_bound_is_at_most_the_fewest_trajectories(kind, seed):
    graph, start, end = _case(seed)
    problem = search_problem(graph, SearchOptions(start=start, end=end))
    cover = coverage_of(kind, graph)
    for share in (1.0, 0.6):
        fewest = best_count(graph.cost, kind, 0.0, start, end, groups=graph.groups, share=share, most=6)
        lower = count_lower_bound(cover, problem, share)
        if lower is None:
            assert fewest is None  # nothing can cover the share
        elif fewest is not None:
            assert lower <= fewest


def test_a_star_needs_half_its_rays_and_a_fixed_start_all_of_them():
    # point 0 joined to 1..6 only: every trajectory covers at most two rays (one from the start)
    n = 7
    cost = np.full((n, n), np.nan)
    cost[0, 1:] = cost[1:, 0] = 1.0
    graph = graph_from_costs(cost)
    cover = coverage_of("moves", graph)
    free = search_problem(graph, SearchOptions())
    assert count_lower_bound(cover, free) == 3 == best_count(cost, "moves")
    # two paths cover at most 4 rays; the degree argument (half the capped sum: (4 + 6) / 2) says 5
    assert cover_bound(cover, free, 2).items == 5 and cover_bound(cover, free, 2).items_by == "degrees"
    fixed = search_problem(graph, SearchOptions(start=0))
    assert point_capacity(fixed)[1][0] == 0 and point_capacity(fixed)[0][0] == 1
    assert count_lower_bound(cover, fixed) == 6 == best_count(cost, "moves", start=0)
    # directed: nothing enters a loop-free path's fixed start, so moves into it stay uncovered
    directed = coverage_of("directed-moves", graph)
    assert count_lower_bound(directed, fixed) is None
    assert best_count(cost, "directed-moves", start=0) is None


def test_a_complete_graph_is_covered_by_half_as_many_paths_as_points():
    # K_n with n even decomposes into n / 2 Hamiltonian paths: the bound is met
    n = 6
    graph = graph_from_costs(np.ones((n, n)))
    cover = coverage_of("moves", graph)
    problem = search_problem(graph, SearchOptions())
    assert count_lower_bound(cover, problem) == n // 2 == best_count(graph.cost, "moves")
    assert cover_bound(cover, problem, 2).items == 2 * (n - 1)


def test_the_lower_bound_on_what_is_still_needed_counts_what_is_covered():
    n = 6
    graph = graph_from_costs(np.ones((n, n)))
    cover = coverage_of("moves", graph)
    problem = search_problem(graph, SearchOptions())
    done = cover.mask_of([0, 1, 2, 3, 4, 5])
    assert count_lower_bound(cover, problem, 1.0, done) == math.ceil((cover.size - 5) / 5)
    assert count_lower_bound(cover, problem, 5 / cover.size, done) == 0
