"""The cleaned search instance: one cost form for every solver, options checked
against the graph, ends and closed loops per point, components, restriction."""

from dataclasses import replace

import numpy as np
import pytest

from oracle import graph_from_costs, random_grouped_graph
from robtest.errors import InfeasibleError
from robtest.solve.model import SearchOptions
from robtest.solve.problem import search_problem

N = np.nan


def test_the_cost_is_nan_off_the_arcs_whatever_the_graph_holds():
    g = graph_from_costs(np.array([[N, 1.0, 2.0], [3.0, N, N], [4.0, 5.0, N]]))
    # a blocked pair with a finite cost stays out
    blocked = g.blocked_by.copy()
    blocked[0, 2] = 0
    p = search_problem(replace(g, blocked_by=blocked), SearchOptions())
    assert np.isnan(p.cost[0, 2]) and not p.arcs[0, 2]
    assert np.isnan(np.diag(p.cost)).all() and not np.diag(p.arcs).any()
    assert p.arcs.sum() == 4 and np.isfinite(p.cost[p.arcs]).all()


@pytest.mark.parametrize(
    "options, message",
    [
        (SearchOptions(start=3), "search.start: point index 3 is not in the graph"),
        (SearchOptions(end=-1), "search.end: point index -1"),
        (SearchOptions(max_visits=0), "search.max_visits: must be >= 1, got 0"),
    ],
)
def test_options_outside_the_graph_are_refused(options, message):
    g = graph_from_costs(np.ones((3, 3)))
    with pytest.raises(InfeasibleError, match=message):
        search_problem(g, options)


def test_ends_and_visits_are_per_point():
    g = graph_from_costs(np.ones((4, 4)), groups=[1, 0, 1, 2])
    p = search_problem(g, SearchOptions(start=1, end=2, max_visits=2))
    assert p.start_nodes.tolist() == [True, False, True, False]
    assert p.end_nodes.tolist() == [False, False, False, True]
    assert p.grouped and p.points_present == 3 and not p.closed
    assert p.max_moves == 3 * 2 - 1
    loop = search_problem(g, SearchOptions(start=1, end=1))
    assert loop.closed and loop.max_moves == 3
    with pytest.raises(InfeasibleError, match="point index 3"):
        search_problem(g, SearchOptions(start=3))  # 4 nodes, 3 points


def test_depot_weights_open_the_ends():
    g = graph_from_costs(np.array([[N, 2.0], [N, N]]))
    w = search_problem(g, SearchOptions(start=0)).weights()
    assert w.shape == (3, 3)
    assert w[0, 1] == 2.0 and w[1, 0] == -np.inf
    assert w[2].tolist() == [0.0, -np.inf, -np.inf]  # depot -> only the start
    assert w[:2, 2].tolist() == [0.0, 0.0]  # either may end


def test_components_and_restriction():
    cost = np.full((5, 5), N)
    cost[0, 3], cost[3, 0], cost[1, 2] = 1.0, 2.0, 3.0
    p = search_problem(graph_from_costs(cost, groups=[0, 1, 2, 0, 1]), SearchOptions(start=1))
    parts = p.components()
    assert [c.tolist() for c in parts] == [[0, 3], [1, 2], [4]]
    sub = p.restrict(parts[1])
    assert sub.m == 2 and sub.cost[0, 1] == 3.0 and sub.groups.tolist() == [1, 2]
    assert sub.start_nodes.tolist() == [True, False] and sub.n_points == p.n_points
    assert sub.path_cost([0, 1]) == 3.0


def test_a_point_graph_in_another_node_order_is_not_grouped():
    g = graph_from_costs(np.ones((3, 3)), groups=[2, 0, 1])
    p = search_problem(g, SearchOptions())
    assert not p.grouped and p.points_present == 3


def test_grouped_random_graphs_keep_their_symmetry():
    g = random_grouped_graph(np.random.default_rng(1), 5, symmetric=True)
    p = search_problem(g, SearchOptions())
    assert p.symmetric and g.symmetric
    part = p.components()[0]
    assert p.restrict(part).symmetric
