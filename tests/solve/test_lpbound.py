"""The LP bound and reduced-cost arc elimination against brute force, on point
graphs, grouped graphs and closed loops; its budgets (rounds, work, clock)."""

import copy

import numpy as np
import pytest

from oracle import (
    best_by_enumeration,
    best_loop_free_cost,
    enumerate_trajectories,
    graph_from_costs,
    random_graph,
    random_grouped_graph,
)
from robtest.solve.lpbound import lp_bound, simple_bound
from robtest.solve.model import SearchOptions
from robtest.solve.problem import search_problem


def problem(graph, start=None, end=None, max_visits=1):
    return search_problem(graph, SearchOptions(start=start, end=end, max_visits=max_visits))


def case(seed):
    """A seeded (graph, start, end): point or grouped graphs, free or fixed
    ends, or a closed loop (start == end)."""
    rng = np.random.default_rng(2000 + seed)
    if seed % 2:
        graph = random_grouped_graph(rng, int(rng.integers(3, 6)), max_nodes=2,
                                     density=float(rng.uniform(0.3, 0.95)), symmetric=seed % 4 == 1)
    else:
        graph = random_graph(rng, int(rng.integers(3, 9)), float(rng.uniform(0.3, 0.95)),
                             symmetric=seed % 4 == 0, integer_costs=seed % 5 == 0)
    n = graph.n_points
    kind = seed % 5
    start = int(rng.integers(n)) if kind in (1, 3, 4) else None
    end = start if kind == 4 else int(rng.integers(n)) if kind in (2, 3) else None
    return graph, start, end


@pytest.mark.parametrize("seed", range(50))
def test_bound_is_never_below_the_optimum(seed):
    graph, start, end = case(seed)
    best = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    lp = lp_bound(problem(graph, start, end))
    if np.isfinite(best):
        assert lp.bound >= best - 1e-6
        assert simple_bound(problem(graph, start, end)) >= best - 1e-6


@pytest.mark.parametrize("seed", range(50))
def test_elimination_keeps_every_arc_of_an_optimal_path(seed):
    graph, start, end = case(seed)
    found = best_by_enumeration(graph.cost, start, end, groups=graph.groups)
    if found is None:
        return
    best, path = found
    keep = lp_bound(problem(graph, start, end)).useful_arcs(best)
    for a, b in zip(path[:-1], path[1:]):
        assert keep[a, b], f"arc {a}->{b} of an optimal path was ruled out"


@pytest.mark.parametrize("seed", range(30))
def test_elimination_only_rules_out_arcs_that_cannot_reach_the_threshold(seed):
    """Every arc ruled out at a threshold is in no trajectory costing that much."""
    graph, start, end = case(seed)
    found = best_by_enumeration(graph.cost, start, end, groups=graph.groups)
    if found is None:
        return
    threshold = found[0] * 0.9
    keep = lp_bound(problem(graph, start, end)).useful_arcs(threshold)
    ruled_out = list(zip(*np.nonzero(graph.arcs & ~keep)))
    through = _best_through(graph, start, end)
    for a, b in ruled_out:
        best = through.get((int(a), int(b)))
        assert best is None or best < threshold + 1e-6, (a, b, best, threshold)


def _best_through(graph, start, end):
    """Best cost of a loop-free trajectory through each arc, by enumeration."""
    best = {}
    for path, value in enumerate_trajectories(graph.cost, start, end, 1, graph.groups):
        for arc in zip(path[:-1], path[1:]):
            best[arc] = max(best.get(arc, -np.inf), value)
    return best


def test_some_arcs_are_ruled_out_at_all():
    """The elimination test above is not vacuous: on a larger graph most arcs go."""
    graph = random_graph(np.random.default_rng(4), 8, 0.9)
    best, _ = best_by_enumeration(graph.cost)
    keep = lp_bound(problem(graph)).useful_arcs(best)
    assert keep.sum() < graph.n_arcs


def test_a_point_of_several_nodes_counts_once_in_the_lp():
    """Without its point row the LP would take both nodes of p0 (bound 20)."""
    cost = np.full((3, 3), np.nan)
    cost[0, 2], cost[2, 1] = 10.0, 10.0
    grouped = graph_from_costs(cost, groups=[0, 0, 1])
    assert lp_bound(problem(grouped)).bound == pytest.approx(10.0)
    assert lp_bound(problem(graph_from_costs(cost))).bound == pytest.approx(20.0)


@pytest.mark.parametrize("seed", range(8))
def test_simple_bound_covers_repeated_visits(seed):
    rng = np.random.default_rng(seed)
    graph = random_grouped_graph(rng, 4, max_nodes=2, density=0.6) if seed % 2 else random_graph(rng, 5, 0.6)
    for start, end in ((None, None), (1, 1)):
        best = best_by_enumeration(graph.cost, start, end, max_visits=2, groups=graph.groups)
        if best is not None:
            assert simple_bound(problem(graph, start, end, max_visits=2)) >= best[0] - 1e-9


def test_a_clock_that_has_run_out_still_gives_a_valid_bound():
    graph = random_graph(np.random.default_rng(1), 8, 0.8)
    lp = lp_bound(problem(graph), deadline=0.0)  # long past: the first round only, with a tiny GLOP limit
    assert lp.bound >= best_loop_free_cost(graph.cost) - 1e-6


def test_a_work_budget_stops_the_rounds_the_same_way_every_time():
    graph = random_graph(np.random.default_rng(2), 40, 0.9, symmetric=True)
    full = lp_bound(problem(graph))
    assert full.rounds > 1 and full.work > 0
    first = lp_bound(problem(graph), max_work=full.work / 2, deterministic=True)
    again = lp_bound(problem(graph), max_work=full.work / 2, deterministic=True)
    assert 1 <= first.rounds < full.rounds and first.work <= full.work / 2
    assert (first.bound, first.rounds, first.work) == (again.bound, again.rounds, again.work)
    assert first.bound >= full.bound - 1e-6  # fewer rounds, never a better bound than the full LP's
    one = lp_bound(problem(graph), max_work=1.0)
    assert one.rounds == 1  # the first round always runs


def random_parts(seed):
    """The Lagrangian parts of random multipliers on a case's graph, and its best cost."""
    from robtest.solve.lpbound import _layout, _loop_free, _Parts

    graph, start, end = case(seed)
    p = _loop_free(problem(graph, start, end))
    layout = _layout(p)
    rng = np.random.default_rng(seed)
    c = np.where(p.arcs, p.cost, 0.0)
    members = rng.random(p.m) < 0.5
    cuts = [(members, int(np.flatnonzero(members)[0]))] if members.any() else []
    size = 2 * p.m + len(layout.ends) + layout.multi.size + len(cuts)
    duals = rng.normal(0.0, float(np.nanmax(np.abs(graph.cost))), size)
    best = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    return _Parts.of(c, p.arcs, layout, cuts, duals), best


@pytest.mark.parametrize("seed", range(40))
def test_descent_only_lowers_a_bound_that_stays_valid(seed):
    parts, best = random_parts(seed)
    before = parts.value()
    parts.descend()
    assert parts.value() <= before + 1e-9 * max(1.0, abs(before))
    if np.isfinite(best):
        assert parts.value() >= best - 1e-6


@pytest.mark.parametrize("seed", range(40))
def test_a_descent_step_puts_every_multiplier_at_its_best(seed):
    """After a step on one side, moving any one node's multiplier of that side
    by any amount (here a spread of them) never lowers the value."""
    parts, _ = random_parts(seed)
    for out in (True, False):
        parts._step(out)
        lowest = parts.value()
        for i in range(parts.reduced.shape[0]):
            for t in (-10.0, -1.0, -1e-3, 1e-3, 1.0, 10.0):
                moved = copy.deepcopy(parts)
                if out:
                    moved.reduced[i, :] -= t
                    moved.e_rc[i] -= t
                else:
                    moved.reduced[:, i] -= t
                    moved.s_rc[i] -= t
                moved.y_rc[i] += t
                assert moved.value() >= lowest - 1e-9 * max(1.0, abs(lowest)), (out, i, t)


def test_the_first_round_bound_is_near_the_converged_one():
    """The first LP holds each point's 16 best arcs only: its own multipliers
    leave many arcs with a large positive reduced cost (1.8% above the
    converged bound at 200 points); the descent brings it within 0.4%."""
    from robtest.bench.instances import paper_scene
    from robtest.graph.build import build_graph
    from robtest.scene.load import scene_from_dict

    graph = build_graph(scene_from_dict(paper_scene(200, 1)))
    converged = lp_bound(problem(graph)).bound
    first = lp_bound(problem(graph), max_rounds=1).bound
    assert converged <= first <= 1.01 * converged


def test_a_descent_past_its_deadline_still_makes_one_sweep():
    """A round that ends at the deadline still gets its bound descended once
    (its raw bound may be thousands of times the optimum)."""
    for seed in range(10):
        parts, _ = random_parts(seed)
        before = parts.value()
        parts.descend(deadline=0.0)
        assert parts.value() < before
