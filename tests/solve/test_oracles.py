"""Every solver against the brute-force oracles, on point graphs and on grouped
graphs (several nodes per point, as an arm's configurations).

Graphs are directed with asymmetric costs and missing arcs; cases mix fixed
start and end points, ``min_cost`` below and above the optimum, and
``max_visits`` 2 (trails). The optimum must equal the enumeration's (and
Held-Karp's when loop-free) within the cost resolution, ``infeasible`` must
agree, and every answer must pass the solver-agnostic :func:`check_solution`.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oracle import (
    best_by_enumeration,
    best_loop_free_cost,
    graph_from_costs,
    random_graph,
    random_grouped_graph,
)
from robtest.solve import SOLVERS, SearchOptions, get_solver
from robtest.solve.cpsat import OURS, PLAIN, CpsatTuning, solve_cpsat
from robtest.solve.heuristic import heuristic_path
from robtest.solve.lpbound import lp_bound, simple_bound
from robtest.solve.problem import search_problem
from robtest.solve.validate import check_path, check_solution, cost_tolerance

#: Every registered solver, and CP-SAT with each lever that changes its code path.
SEARCHES = {name: get_solver(name) for name in sorted(SOLVERS)} | {
    "cpsat-plain": lambda g, o: solve_cpsat(g, o, PLAIN),
    "cpsat-hint-only": lambda g, o: solve_cpsat(g, o, CpsatTuning(lp=False)),
    "cpsat-one-orientation": lambda g, o: solve_cpsat(g, o, CpsatTuning(reversal=True)),
}

#: Deterministic property tests: the same examples on every run.
PROPERTY = settings(
    max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


def random_case(seed: int):
    """A seeded (graph, start, end, max_visits) of point graphs."""
    rng = np.random.default_rng(1000 + seed)
    max_visits = 2 if seed % 3 == 2 else 1
    if max_visits == 2:
        n = int(rng.integers(3, 7))
        density = float(rng.uniform(0.35, 0.65)) if n == 6 else float(rng.uniform(0.4, 0.8))
    else:
        n = int(rng.integers(2, 9))
        density = float(rng.uniform(0.3, 0.95))
    graph = random_graph(rng, n, density, integer_costs=seed % 4 == 0)
    if seed % 7 == 6:  # free moves (cost 0) are allowed and must not confuse a bound
        cost = graph.cost.copy()
        cost[rng.random(cost.shape) < 0.4] = 0.0
        graph = graph_from_costs(np.where(np.isfinite(graph.cost), cost, np.nan))
    kind = seed % 5
    start = int(rng.integers(n)) if kind in (1, 3, 4) else None
    end = int(rng.integers(n)) if kind in (2, 3) else None
    if kind == 4:
        end = start
    return graph, start, end, max_visits


@st.composite
def grouped_cases(draw):
    """(graph, start, end, max_visits): 2-6 points of 1-3 nodes, or up to 4
    points of 1-2 nodes with two visits, directed or symmetric, arcs inside a
    point or not; free ends, a fixed start, end or both, or a closed loop."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    max_visits = draw(st.sampled_from([1, 1, 2]))
    if max_visits == 2:
        n_points, max_nodes = draw(st.integers(2, 4)), 2
        density = draw(st.floats(0.3, 0.6))
    else:
        n_points, max_nodes = draw(st.integers(2, 6)), draw(st.integers(1, 3))
        density = draw(st.floats(0.3, 0.95))
    graph = random_grouped_graph(
        rng, n_points, max_nodes, density,
        symmetric=draw(st.booleans()), integer_costs=draw(st.booleans()), inside=draw(st.booleans()),
    )
    point = st.integers(0, n_points - 1)
    ends = draw(st.sampled_from(["free", "start", "end", "both", "closed"]))
    start = draw(point) if ends in ("start", "both", "closed") else None
    end = draw(point) if ends in ("end", "both") else start if ends == "closed" else None
    return graph, start, end, max_visits


def check_against_enumeration(search, graph, start, end, max_visits, where):
    """``search`` proves the enumeration's optimum at three min_cost levels."""
    groups = graph.groups
    free = best_by_enumeration(graph.cost, start, end, max_visits=max_visits, groups=groups)
    levels = [0.0] if free is None else [0.0, free[0] - 0.01, free[0] + 0.01]
    for min_cost in levels:
        options = SearchOptions(
            start=start, end=end, min_cost=min_cost, max_visits=max_visits,
            time_limit_s=20.0, deterministic=True,
        )
        expected = best_by_enumeration(graph.cost, start, end, min_cost, max_visits, groups)
        solution = search(graph, options)
        here = f"{where}, min_cost {min_cost:.3f}: {solution}"
        cost = check_solution(graph, options, solution)
        if expected is None:
            assert solution.status == "infeasible", here
            continue
        best_cost, best_path = expected
        assert solution.status == "optimal", here
        tol = cost_tolerance(len(best_path) - 1) + cost_tolerance(len(solution.path) - 1)
        assert cost == pytest.approx(best_cost, abs=tol), here
        assert solution.bound >= best_cost - tol, here


# -- the oracles agree -----------------------------------------------------------


@pytest.mark.parametrize("seed", range(60))
def test_enumeration_and_held_karp_agree_on_point_graphs(seed):
    graph, start, end, _ = random_case(seed)
    best = best_by_enumeration(graph.cost, start, end, max_visits=1)
    expected = -np.inf if best is None else best[0]
    assert best_loop_free_cost(graph.cost, start, end) == pytest.approx(expected, abs=1e-9)


@PROPERTY
@given(grouped_cases())
def test_enumeration_and_held_karp_agree_on_grouped_graphs(case):
    graph, start, end, _ = case
    best = best_by_enumeration(graph.cost, start, end, max_visits=1, groups=graph.groups)
    expected = -np.inf if best is None else best[0]
    held_karp = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    assert held_karp == pytest.approx(expected, abs=1e-9)


def test_held_karp_visits_a_point_once_in_one_of_its_nodes():
    # p0 = nodes 0, 1; p1 = node 2. 0 -> 2 -> 1 would visit p0 twice.
    cost = np.full((3, 3), np.nan)
    cost[0, 2], cost[2, 1], cost[1, 2] = 5.0, 7.0, 2.0
    groups = np.array([0, 0, 1])
    assert best_loop_free_cost(cost, groups=groups) == 7.0
    assert best_loop_free_cost(cost) == 12.0  # as three points
    assert best_by_enumeration(cost, groups=groups)[1] == (2, 1)
    assert best_by_enumeration(cost, max_visits=2, groups=groups) == (14.0, (0, 2, 1, 2))


# -- every solver proves the oracles' optimum ------------------------------------


@pytest.mark.parametrize("seed", range(60))
@pytest.mark.parametrize("name", sorted(SOLVERS))
def test_solver_matches_brute_force_on_point_graphs(name, seed):
    graph, start, end, max_visits = random_case(seed)
    check_against_enumeration(SEARCHES[name], graph, start, end, max_visits, f"{name}, seed {seed}")


@pytest.mark.slow
@PROPERTY
@given(grouped_cases(), st.sampled_from(sorted(SEARCHES)))
def test_solver_matches_brute_force_on_grouped_graphs(case, name):
    graph, start, end, max_visits = case
    check_against_enumeration(SEARCHES[name], graph, start, end, max_visits, name)


@pytest.mark.parametrize("name", sorted(SEARCHES))
@pytest.mark.parametrize("seed", range(4))
def test_solver_matches_brute_force_on_grouped_graphs_seeded(name, seed):
    """A few fixed grouped cases in the everyday suite (the property test is slow)."""
    rng = np.random.default_rng(70 + seed)
    graph = random_grouped_graph(rng, 5, max_nodes=3, density=0.7, symmetric=seed % 2 == 0)
    start = 1 if seed % 4 == 1 else None
    end = 3 if seed >= 2 else None
    check_against_enumeration(SEARCHES[name], graph, start, end, 1, f"{name}, seed {seed}")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("name", sorted(SOLVERS))
def test_loop_free_optimum_matches_held_karp_at_twelve_points(name, seed):
    rng = np.random.default_rng(seed)
    graph = random_graph(rng, 12, float(rng.uniform(0.5, 0.9)), symmetric=seed % 2 == 0)
    start = 3 if seed % 4 == 1 else None
    end = 7 if seed % 4 == 3 else None
    options = SearchOptions(start=start, end=end, time_limit_s=60.0, deterministic=True)
    solution = SEARCHES[name](graph, options)
    cost = check_solution(graph, options, solution)
    assert solution.status == "optimal"
    tol = cost_tolerance(2 * graph.n)
    assert cost == pytest.approx(best_loop_free_cost(graph.cost, start, end), abs=tol)


@pytest.mark.parametrize("seed", range(6))
def test_cpsat_matches_held_karp_on_larger_grouped_graphs(seed):
    """Ten points of up to four nodes each: beyond enumeration, within Held-Karp."""
    rng = np.random.default_rng(300 + seed)
    graph = random_grouped_graph(rng, 10, max_nodes=4, density=0.5, symmetric=seed % 2 == 0)
    start = 2 if seed % 3 == 1 else None
    end = 6 if seed % 3 == 2 else None
    options = SearchOptions(start=start, end=end, time_limit_s=60.0, deterministic=True)
    solution = solve_cpsat(graph, options, OURS)
    cost = check_solution(graph, options, solution)
    assert solution.status == "optimal"
    expected = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    assert cost == pytest.approx(expected, abs=cost_tolerance(2 * graph.n_points))


# -- the parts of CP-SAT's search against the oracles ------------------------------


@PROPERTY
@given(grouped_cases())
def test_heuristic_path_is_valid_and_never_beats_the_optimum(case):
    graph, start, end, _ = case
    problem = search_problem(graph, SearchOptions(start=start, end=end))
    for guide in (None, lp_bound(problem).flow):
        path = heuristic_path(problem, guide=guide)
        best = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
        if not path:
            continue  # the heuristic may find nothing; it claims nothing then
        cost = check_path(graph, path, SearchOptions(start=start, end=end, min_cost=-np.inf))
        assert cost <= best + cost_tolerance(graph.n)


@PROPERTY
@given(grouped_cases())
def test_bounds_cover_the_optimum_and_keep_its_arcs(case):
    graph, start, end, max_visits = case
    groups = graph.groups
    problem = search_problem(graph, SearchOptions(start=start, end=end, max_visits=max_visits))
    trail = best_by_enumeration(graph.cost, start, end, max_visits=max_visits, groups=groups)
    if trail is not None:
        assert simple_bound(problem) >= trail[0] - 1e-9
    found = best_by_enumeration(graph.cost, start, end, groups=groups)
    if found is None:
        return
    best, path = found
    lp = lp_bound(search_problem(graph, SearchOptions(start=start, end=end)))
    assert lp.bound >= best - 1e-6
    keep = lp.useful_arcs(best)
    for a, b in zip(path[:-1], path[1:]):
        assert keep[a, b], f"arc {a}->{b} of an optimal path was ruled out"
