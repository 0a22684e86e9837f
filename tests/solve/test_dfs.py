"""The revised DFS beyond brute-force agreement: cut searches and their bounds,
grouped nodes, closed loops, determinism, progress."""

import numpy as np
import pytest

from oracle import (
    best_by_enumeration,
    best_loop_free_cost,
    graph_from_costs,
    random_graph,
    random_grouped_graph,
)
from robtest.solve import SearchOptions
from robtest.solve.dfs import solve_dfs
from robtest.solve.validate import check_solution, cost_tolerance


@pytest.mark.parametrize("seed", range(9))
@pytest.mark.parametrize("time_limit_s", [0.002, 0.01, 0.04])
def test_bound_of_a_cut_search_covers_the_optimum(seed, time_limit_s):
    """A deterministic budget too small for a proof: the bound still holds."""
    rng = np.random.default_rng(seed)
    graph = random_graph(rng, 13, float(rng.uniform(0.6, 0.9)), symmetric=seed % 2 == 0)
    start = 2 if seed % 3 == 1 else None
    end = 5 if seed % 3 == 2 else None
    optimum = best_loop_free_cost(graph.cost, start, end)
    options = SearchOptions(start=start, end=end, time_limit_s=time_limit_s, deterministic=True)
    solution = solve_dfs(graph, options)
    cost = check_solution(graph, options, solution)
    tol = cost_tolerance(graph.n)
    assert solution.bound >= optimum - tol
    assert cost <= optimum + tol
    if solution.status == "optimal":
        assert cost == pytest.approx(optimum, abs=tol)


def test_small_budgets_do_cut_the_search():
    """The cases above are not all proved: the cut-search bound is exercised."""
    statuses = set()
    for seed in range(6):
        graph = random_graph(np.random.default_rng(seed), 13, 0.8)
        statuses.add(solve_dfs(graph, SearchOptions(time_limit_s=0.002, deterministic=True)).status)
    assert "feasible" in statuses


@pytest.mark.parametrize("seed", range(4))
def test_bound_of_a_cut_search_with_loops(seed):
    rng = np.random.default_rng(50 + seed)
    graph = random_graph(rng, 6, 0.6, integer_costs=seed % 2 == 0)
    best = best_by_enumeration(graph.cost, max_visits=2)
    for limit in (0.0005, 0.002, 0.01):
        options = SearchOptions(max_visits=2, time_limit_s=limit, deterministic=True)
        solution = solve_dfs(graph, options)
        cost = check_solution(graph, options, solution)
        assert solution.bound >= best[0] - cost_tolerance(12)
        assert cost <= best[0] + cost_tolerance(12)


def test_nothing_found_in_time_is_unknown_with_a_valid_bound():
    statuses = []
    for seed in range(6):
        graph = random_graph(np.random.default_rng(seed), 13, 0.8)
        optimum = best_loop_free_cost(graph.cost)
        options = SearchOptions(min_cost=optimum - 0.01, time_limit_s=0.002, deterministic=True)
        solution = solve_dfs(graph, options)
        check_solution(graph, options, solution)
        statuses.append(solution.status)
        assert solution.bound >= optimum - cost_tolerance(graph.n)
    assert "unknown" in statuses


def test_deterministic_runs_give_the_same_answer():
    graph = random_graph(np.random.default_rng(7), 60, 0.8)
    options = SearchOptions(time_limit_s=0.3, deterministic=True)
    first, second = solve_dfs(graph, options), solve_dfs(graph, options)
    assert first.status == "feasible"
    assert (first.path, first.cost, first.bound, first.stats["moves"]) == (
        second.path,
        second.cost,
        second.bound,
        second.stats["moves"],
    )


@pytest.mark.slow
def test_a_short_time_limit_on_300_points_gives_a_valid_answer_with_a_bound():
    graph = random_graph(np.random.default_rng(3), 300, 0.8, symmetric=True)
    options = SearchOptions(time_limit_s=1.0)
    solution = solve_dfs(graph, options)
    assert solution.status in ("feasible", "optimal")
    cost = check_solution(graph, options, solution)
    assert solution.bound >= cost


def test_progress_reports_every_improvement():
    graph = random_graph(np.random.default_rng(11), 12, 0.8)
    seen = []
    options = SearchOptions(time_limit_s=30.0, on_progress=seen.append)
    solution = solve_dfs(graph, options)
    costs = [p.cost for p in seen if p.cost is not None]
    assert len(costs) >= 2
    assert costs == sorted(costs)
    assert costs[-1] == solution.cost
    times = [p.elapsed_s for p in seen]
    assert times == sorted(times)
    assert seen[-1].bound == solution.bound


@pytest.mark.parametrize("max_visits", [1, 2])
def test_start_equal_to_end_is_a_closed_loop(max_visits):
    graph = random_graph(np.random.default_rng(2), 6, 0.6)
    options = SearchOptions(start=4, end=4, max_visits=max_visits)
    solution = solve_dfs(graph, options)
    cost = check_solution(graph, options, solution)
    assert solution.status == "optimal"
    assert solution.path[0] == solution.path[-1] == 4 and len(solution.path) > 2
    best = best_by_enumeration(graph.cost, 4, 4, max_visits=max_visits)
    assert cost == pytest.approx(best[0], abs=cost_tolerance(12))


def test_min_cost_above_every_trajectory_is_infeasible():
    graph = random_graph(np.random.default_rng(5), 9, 0.7)
    optimum = best_loop_free_cost(graph.cost)
    solution = solve_dfs(graph, SearchOptions(min_cost=optimum + 1.0))
    assert solution.status == "infeasible" and solution.path == () and solution.cost is None


def test_a_single_point_graph():
    graph = random_graph(np.random.default_rng(0), 1, 1.0)
    solution = solve_dfs(graph, SearchOptions())
    assert (solution.status, solution.path, solution.cost, solution.bound) == ("optimal", (0,), 0.0, 0.0)
    assert solve_dfs(graph, SearchOptions(min_cost=1.0)).status == "infeasible"


def test_points_in_another_order_than_their_nodes():
    """One node per point, but node k is not point k (a bound once mixed them up)."""
    cost = np.full((3, 3), np.nan)
    cost[0, 2], cost[2, 1] = 81.5, 93.5
    graph = graph_from_costs(cost, groups=np.array([2, 0, 1]))
    solution = solve_dfs(graph, SearchOptions())
    assert solution.status == "optimal" and solution.path == (0, 2, 1)
    assert solution.cost == pytest.approx(175.0)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("time_limit_s", [0.002, 0.05])
def test_bound_of_a_cut_search_on_grouped_graphs_covers_the_optimum(seed, time_limit_s):
    rng = np.random.default_rng(80 + seed)
    graph = random_grouped_graph(rng, 10, max_nodes=3, density=0.6, symmetric=seed % 2 == 0)
    kind = seed % 3  # free ends, a fixed start, a closed loop through point 4
    start = 4 if kind else None
    end = 4 if kind == 2 else None
    optimum = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    options = SearchOptions(start=start, end=end, time_limit_s=time_limit_s, deterministic=True)
    solution = solve_dfs(graph, options)
    cost = check_solution(graph, options, solution)
    tol = cost_tolerance(graph.n_points + 1)
    if np.isfinite(optimum):
        assert solution.bound >= optimum - tol
        assert cost is None or cost <= optimum + tol
    if solution.status == "optimal":
        assert cost == pytest.approx(optimum, abs=tol)
