"""The CP-SAT solver: model semantics on handmade graphs (points and grouped
nodes, closed loops, components), every lever against brute force, honest
statuses, determinism, and valid answers with a bound when time is short."""

import numpy as np
import pytest

from oracle import (
    best_by_enumeration,
    best_loop_free_cost,
    graph_from_costs,
    random_graph,
    random_grouped_graph,
)
from robtest.errors import InfeasibleError
from robtest.solve.cpsat import OURS, PLAIN, CpsatTuning, solve_cpsat
from robtest.solve.model import SearchOptions
from robtest.solve.validate import check_solution, cost_tolerance

NAN = np.nan

#: Every combination of levers that changes the code path.
TUNINGS = {
    "ours": OURS,
    "plain": PLAIN,
    "hint-only": CpsatTuning(lp=False),
    "lp-8-workers": CpsatTuning(reduced_workers=8, reduced_parameters=()),
    "one-orientation": CpsatTuning(reversal=True),
}


def solve(cost, tuning=OURS, groups=None, **options):
    graph = graph_from_costs(np.array(cost, dtype=float), groups)
    opts = SearchOptions(time_limit_s=20.0, **options)
    solution = solve_cpsat(graph, opts, tuning)
    check_solution(graph, opts, solution)
    return solution


TRIANGLE = [[NAN, 1.0, 5.0], [1.0, NAN, 2.0], [5.0, 2.0, NAN]]


@pytest.mark.parametrize("name", TUNINGS)
def test_triangle_optimum_with_every_lever(name):
    s = solve(TRIANGLE, TUNINGS[name])
    assert s.status == "optimal"
    assert s.cost == pytest.approx(7.0)
    assert s.path in ((0, 2, 1), (1, 2, 0))
    assert s.bound >= s.cost


@pytest.mark.parametrize("name", TUNINGS)
def test_min_cost_reachable_and_not(name):
    assert solve(TRIANGLE, TUNINGS[name], min_cost=6.9).status == "optimal"
    s = solve(TRIANGLE, TUNINGS[name], min_cost=7.1)
    assert s.status == "infeasible"
    assert s.path == () and s.cost is None


@pytest.mark.parametrize("name", TUNINGS)
def test_fixed_start_and_end_are_kept(name):
    s = solve(TRIANGLE, TUNINGS[name], start=0, end=1)
    assert s.status == "optimal"
    assert s.path == (0, 2, 1)
    s = solve(TRIANGLE, TUNINGS[name], start=1)
    assert s.path == (1, 2, 0) and s.cost == pytest.approx(7.0)


def test_end_unreachable_from_start_is_infeasible():
    cost = [[NAN, 3.0, NAN], [NAN, NAN, NAN], [4.0, NAN, NAN]]  # 2 -> 0 -> 1, nothing into 2
    for tuning in TUNINGS.values():
        assert solve(cost, tuning, start=0, end=2).status == "infeasible"
        s = solve(cost, tuning, end=1)
        assert s.path == (2, 0, 1) and s.cost == pytest.approx(7.0)


@pytest.mark.parametrize("name", TUNINGS)
@pytest.mark.parametrize("visits", [1, 2])
def test_start_equal_end_is_a_closed_loop(name, visits):
    cost = [[NAN, 4.0, 1.0], [3.0, NAN, 2.0], [1.0, 2.0, NAN]]
    s = solve(cost, TUNINGS[name], start=0, end=0, max_visits=visits)
    assert s.status == "optimal"
    assert s.path[0] == s.path[-1] == 0
    if visits == 1:
        # 0 -> 1 -> 2 -> 0 (4 + 2 + 1) beats 0 -> 1 -> 0 (4 + 3)... equal: 7 either way
        assert s.cost == pytest.approx(7.0)
    assert s.cost == pytest.approx(best_by_enumeration(np.array(cost), 0, 0, 0.0, visits)[0])


def test_a_closed_loop_needs_a_way_back():
    cost = [[NAN, 4.0, NAN], [NAN, NAN, 2.0], [NAN, NAN, NAN]]  # nothing returns to 0
    for tuning in TUNINGS.values():
        assert solve(cost, tuning, start=0, end=0).status == "infeasible"


def test_two_visits_use_a_move_back_but_never_a_move_twice():
    # a <-> b is worth 10 each way; with K = 2 the trail a b a c (or b a b ...) wins
    cost = [[NAN, 10.0, 1.0], [10.0, NAN, NAN], [NAN, NAN, NAN]]
    one = solve(cost, max_visits=1)
    two = solve(cost, max_visits=2)
    assert one.cost == pytest.approx(11.0)
    assert two.cost == pytest.approx(21.0)
    assert two.path == (0, 1, 0, 2)
    assert two.cost == pytest.approx(best_by_enumeration(np.array(cost), max_visits=2)[0])


def test_asymmetric_costs_pick_the_better_direction():
    s = solve([[NAN, 5.0], [1.0, NAN]])
    assert s.path == (0, 1) and s.cost == pytest.approx(5.0)


def test_an_isolated_point_and_negative_costs():
    # point 2 has no arc at all; every move costs less than nothing
    s = solve([[NAN, -1.0, NAN], [-2.0, NAN, NAN], [NAN, NAN, NAN]])
    assert s.status == "optimal" and s.cost == 0.0 and len(s.path) == 1
    # with fixed distinct ends a costly move is the only trajectory; min_cost 0 rules it out
    assert solve([[NAN, -1.0], [NAN, NAN]], start=0, end=1).status == "infeasible"
    s = solve([[NAN, -1.0], [NAN, NAN]], start=0, end=1, min_cost=-5)
    assert s.status == "optimal" and s.cost == pytest.approx(-1.0)


def test_bad_options_raise_located_errors():
    g = graph_from_costs(np.array(TRIANGLE))
    with pytest.raises(InfeasibleError, match="search.start: point index 7"):
        solve_cpsat(g, SearchOptions(start=7))
    with pytest.raises(InfeasibleError, match="max_visits: must be >= 1"):
        solve_cpsat(g, SearchOptions(max_visits=0))


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("name", TUNINGS)
def test_every_lever_proves_the_held_karp_optimum(name, seed):
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(5, 12))
    graph = random_graph(rng, n, float(rng.uniform(0.4, 0.95)), symmetric=seed % 2 == 0,
                         integer_costs=seed % 3 == 0)
    start = int(rng.integers(n)) if seed % 4 == 1 else None
    end = int(rng.integers(n)) if seed % 4 == 2 else None
    options = SearchOptions(start=start, end=end, time_limit_s=30.0)
    s = solve_cpsat(graph, options, TUNINGS[name])
    cost = check_solution(graph, options, s)
    expected = best_loop_free_cost(graph.cost, start, end)
    assert s.status == "optimal"
    assert cost == pytest.approx(expected, abs=cost_tolerance(2 * n))
    assert s.bound >= expected - cost_tolerance(2 * n)


@pytest.mark.parametrize("seed", range(6))
def test_two_visits_prove_the_enumerated_optimum(seed):
    rng = np.random.default_rng(900 + seed)
    graph = random_graph(rng, 5, 0.6, symmetric=seed % 2 == 0)
    options = SearchOptions(max_visits=2, time_limit_s=30.0)
    s = solve_cpsat(graph, options)
    cost = check_solution(graph, options, s)
    best = best_by_enumeration(graph.cost, max_visits=2)
    assert s.status == "optimal"
    assert cost == pytest.approx(best[0], abs=cost_tolerance(10))


def paper_graph(n, seed):
    from robtest.bench.instances import paper_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    return build_graph(scene_from_dict(paper_scene(n, seed), source="test"))


@pytest.mark.slow
def test_deterministic_mode_gives_the_same_answer_twice():
    graph = paper_graph(60, 4)
    options = SearchOptions(time_limit_s=8.0, deterministic=True)
    first = solve_cpsat(graph, options)
    second = solve_cpsat(graph, options)
    check_solution(graph, options, first)
    assert (first.status, first.path, first.cost, first.bound) == (
        second.status, second.path, second.cost, second.bound)


@pytest.mark.slow
def test_deterministic_mode_gives_the_same_solution_twice_at_300_points():
    """Work budgets, not the clock, decide every phase: same LP rounds, same
    stages, same CP-SAT work, same answer (issue 15: two runs once gave
    bounds 488022.853 and 488022.038)."""
    from robtest.bench.instances import random_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    graph = build_graph(scene_from_dict(random_scene(300, 6, seed=2), source="test"))
    options = SearchOptions(time_limit_s=4.0, deterministic=True)
    first, second = solve_cpsat(graph, options), solve_cpsat(graph, options)
    if first.stats.get("clock_cut") or second.stats.get("clock_cut"):
        pytest.skip("the wall clock's safety net ended a run: this machine is over "
                    "DETERMINISTIC_GRACE times slower than the work budgets assume")
    check_solution(graph, options, first)
    assert first == second
    work = ("lp_rounds", "lp_cuts", "stages", "cpsat_arcs", "cpsat_units", "cpsat_status")
    assert [first.stats.get(k) for k in work] == [second.stats.get(k) for k in work]


@pytest.mark.slow
def test_deterministic_mode_ignores_a_clock_that_runs_fast(monkeypatch):
    """At 300 points, a run whose wall clock goes 1.6x faster (a loaded or a
    slower machine, as the search sees it) gives the same answer and does
    the same work: a phase, an LP round or a neighbourhood step sized by the
    wall clock would come out shorter and change the path or the bound."""
    import time

    from robtest.bench.instances import random_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    graph = build_graph(scene_from_dict(random_scene(300, 6, seed=3), source="test"))
    options = SearchOptions(time_limit_s=3.0, deterministic=True)
    first = solve_cpsat(graph, options)
    real = time.perf_counter
    origin = real()
    monkeypatch.setattr(time, "perf_counter", lambda: origin + 1.6 * (real() - origin))
    second = solve_cpsat(graph, options)
    monkeypatch.undo()
    if first.stats.get("clock_cut") or second.stats.get("clock_cut"):
        pytest.skip("the wall clock's safety net ended a run: this machine is over "
                    "DETERMINISTIC_GRACE / 1.6 times slower than the work budgets assume")
    check_solution(graph, options, first)
    assert (first.status, first.path, first.cost, first.bound) == (
        second.status, second.path, second.cost, second.bound)
    work = ("lp_rounds", "lp_cuts", "stages", "cpsat_arcs", "cpsat_units", "work_s",
            "polish_turns", "lns_steps", "lns_found")
    assert [first.stats.get(k) for k in work] == [second.stats.get(k) for k in work]


@pytest.mark.slow
def test_deterministic_mode_with_two_visits_and_eight_workers():
    graph = paper_graph(12, 5)
    options = SearchOptions(time_limit_s=2.0, deterministic=True, max_visits=2, workers=8)
    first, second = solve_cpsat(graph, options), solve_cpsat(graph, options)
    check_solution(graph, options, first)
    assert first.stats["workers"] == 8
    assert (first.status, first.path, first.cost, first.bound) == (
        second.status, second.path, second.cost, second.bound)


def test_progress_reports_never_claim_a_bound_below_the_cost():
    graph = paper_graph(40, 2)
    seen = []
    s = solve_cpsat(graph, SearchOptions(time_limit_s=5.0, on_progress=seen.append))
    assert seen, "no progress was reported"
    for p in seen:
        assert p.elapsed_s >= 0
        if p.cost is not None and p.bound is not None:
            assert p.bound >= p.cost - cost_tolerance(graph.n)
    assert s.bound <= min(p.bound for p in seen if p.bound is not None) + cost_tolerance(graph.n)


@pytest.mark.slow
@pytest.mark.parametrize("n, limit", [(300, 3.0), (1000, 2.0)])
def test_a_short_time_limit_still_gives_a_valid_answer_with_a_bound(n, limit):
    """The time contract's answer: whatever the machine managed, a trajectory
    the validator accepts and a bound that covers it."""
    from robtest.bench.instances import random_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    graph = build_graph(scene_from_dict(random_scene(n, 6, seed=3), source="test"))
    options = SearchOptions(time_limit_s=limit)
    s = solve_cpsat(graph, options)
    assert s.status in ("feasible", "optimal"), s.stats
    cost = check_solution(graph, options, s)
    assert s.bound >= cost


# -- points with several nodes ------------------------------------------------------


def test_a_point_is_visited_in_its_best_node_only():
    # p0 has nodes 0 and 1, p1 node 2: 0 -> 2 (5), 2 -> 1 (7), 1 -> 2 (2)
    cost = [[NAN, NAN, 5.0], [NAN, NAN, 2.0], [NAN, 7.0, NAN]]
    for tuning in TUNINGS.values():
        s = solve(cost, tuning, groups=[0, 0, 1])
        assert s.status == "optimal" and s.path == (2, 1) and s.cost == pytest.approx(7.0)
        # as three points, 0 -> 2 -> 1 would be allowed
        assert solve(cost, tuning).cost == pytest.approx(12.0)
        two = solve(cost, tuning, groups=[0, 0, 1], max_visits=2)
        assert two.cost == pytest.approx(14.0) and two.path == (0, 2, 1, 2)


def test_a_fixed_start_point_may_begin_at_any_of_its_nodes():
    cost = [[NAN, NAN, 5.0], [NAN, NAN, 9.0], [1.0, 1.0, NAN]]
    s = solve(cost, groups=[0, 0, 1], start=0)
    assert s.path == (1, 2) and s.cost == pytest.approx(9.0)
    s = solve(cost, groups=[0, 0, 1], start=1)
    assert s.path[0] == 2 and s.cost == pytest.approx(1.0)


def test_a_closed_loop_returns_to_its_first_node():
    # p0: nodes 0, 1; p1: node 2. 0 -> 2 -> 1 is not a loop (another node of p0).
    cost = [[NAN, NAN, 5.0], [NAN, NAN, 1.0], [2.0, 9.0, NAN]]
    for tuning in TUNINGS.values():
        s = solve(cost, tuning, groups=[0, 0, 1], start=0, end=0)
        assert s.status == "optimal" and s.path == (1, 2, 1) and s.cost == pytest.approx(10.0)


@pytest.mark.parametrize("seed", range(4))
def test_components_are_searched_on_their_own_and_agree_with_held_karp(seed):
    """Two branches of configurations that no move joins: the best of the two."""
    rng = np.random.default_rng(40 + seed)
    a = random_grouped_graph(rng, 6, max_nodes=2, density=0.7)
    b = random_grouped_graph(rng, 6, max_nodes=2, density=0.7)
    m = a.n + b.n
    cost = np.full((m, m), NAN)
    cost[: a.n, : a.n], cost[a.n :, a.n :] = a.cost, b.cost
    graph = graph_from_costs(cost, np.concatenate((a.groups, b.groups)))  # the same 6 points
    options = SearchOptions(time_limit_s=30.0, end=2 if seed % 2 else None)
    s = solve_cpsat(graph, options)
    cost_found = check_solution(graph, options, s)
    assert s.status == "optimal" and s.stats["components"] == 2
    expected = best_loop_free_cost(graph.cost, None, options.end, groups=graph.groups)
    assert cost_found == pytest.approx(expected, abs=cost_tolerance(12))
    plain = solve_cpsat(graph, options, PLAIN)
    assert "components" not in plain.stats and plain.cost == pytest.approx(expected, abs=cost_tolerance(12))


def test_a_component_that_cannot_win_is_not_searched():
    # component {0, 1} worth 100, component {2, 3} worth at most 2
    cost = np.full((4, 4), NAN)
    cost[0, 1], cost[1, 0], cost[2, 3], cost[3, 2] = 100.0, 90.0, 2.0, 1.0
    graph = graph_from_costs(cost)
    s = solve_cpsat(graph, SearchOptions(time_limit_s=10.0))
    assert s.status == "optimal" and s.cost == pytest.approx(100.0)
    assert (s.stats["components"], s.stats["components_searched"]) == (2, 1)
