"""The constructive heuristic and its local search: valid paths, fixed ends
kept, points with several nodes placed once, closed loops, never better than
the optimum, and better than insertion alone."""

import numpy as np
import pytest

from oracle import best_loop_free_cost, graph_from_costs, random_graph, random_grouped_graph
from robtest.solve import heuristic
from robtest.solve.heuristic import heuristic_path
from robtest.solve.lpbound import lp_bound
from robtest.solve.model import SearchOptions
from robtest.solve.problem import search_problem
from robtest.solve.validate import check_path, cost_tolerance


def problem(cost, start=None, end=None, groups=None):
    return search_problem(graph_from_costs(cost, groups), SearchOptions(start=start, end=end))


def case(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 12))
    graph = random_graph(rng, n, float(rng.uniform(0.3, 0.95)), symmetric=seed % 2 == 0)
    start = int(rng.integers(n)) if seed % 3 == 1 else None
    end = int(rng.integers(n)) if seed % 4 == 1 else None
    return graph, start, end


@pytest.mark.parametrize("guided", [False, True])
@pytest.mark.parametrize("seed", range(40))
def test_path_is_valid_and_never_beats_the_optimum(seed, guided):
    graph, start, end = case(seed)
    guide = lp_bound(problem(graph.cost, start, end)).flow if guided else None
    path = heuristic_path(problem(graph.cost, start, end), guide=guide)
    best = best_loop_free_cost(graph.cost, start, end)
    if not np.isfinite(best):
        assert path == ()
        return
    assert path, "a trajectory exists but none was returned"
    cost = check_path(graph, path, SearchOptions(start=start, end=end, min_cost=-np.inf))
    assert cost <= best + cost_tolerance(graph.n)


def test_start_equal_end_is_a_closed_loop():
    graph, _, _ = case(5)
    path = heuristic_path(problem(graph.cost, 2, 2))
    assert path[0] == path[-1] == 2 and len(path) > 2
    check_path(graph, path, SearchOptions(start=2, end=2))


def test_an_unreachable_end_gives_no_path():
    nan = np.nan
    cost = np.array([[nan, 1.0, nan], [nan, nan, nan], [nan, nan, nan]])
    assert heuristic_path(problem(cost, 0, 2)) == ()
    assert heuristic_path(problem(cost, 0, 1)) == (0, 1)


def test_local_search_improves_on_insertion_alone():
    rng = np.random.default_rng(7)
    pts = rng.uniform(-1, 1, size=(80, 3))
    cost = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    np.fill_diagonal(cost, np.nan)
    pb = problem(cost)
    w = pb.weights()
    groups = np.arange(w.shape[0])
    inserted = heuristic._insert_greedily(w, groups, heuristic._seed_path(w, groups, pb))
    improved = heuristic._local_search(w, groups, inserted, None)
    tour_cost = lambda t: float(w[t[:-1], t[1:]].sum())
    assert sorted(improved.tolist()) == sorted(inserted.tolist())
    assert tour_cost(improved) > tour_cost(inserted)
    g = graph_from_costs(cost)
    assert check_path(g, improved[1:-1], SearchOptions()) == pytest.approx(tour_cost(improved))


def test_a_step_budget_stops_the_local_search_the_same_way_twice():
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, size=(60, 3))
    cost = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    np.fill_diagonal(cost, np.nan)
    a = heuristic_path(problem(cost), max_steps=5)
    b = heuristic_path(problem(cost), max_steps=5)
    full = heuristic_path(problem(cost))
    g = graph_from_costs(cost)
    assert a == b
    assert check_path(g, full, SearchOptions()) >= check_path(g, a, SearchOptions())


@pytest.mark.parametrize("seed", range(30))
def test_on_grouped_graphs_a_point_is_placed_once_and_the_optimum_never_beaten(seed):
    rng = np.random.default_rng(600 + seed)
    graph = random_grouped_graph(rng, int(rng.integers(2, 9)), max_nodes=4,
                                 density=float(rng.uniform(0.3, 0.9)), symmetric=seed % 2 == 0)
    kind = seed % 4  # free, fixed start, fixed start and end, closed loop
    start = 1 if kind else None
    end = {2: 0, 3: 1}.get(kind)
    options = SearchOptions(start=start, end=end, min_cost=-np.inf)
    pb = search_problem(graph, options)
    best = best_loop_free_cost(graph.cost, start, end, groups=graph.groups)
    for guide in (None, lp_bound(pb).flow):
        path = heuristic_path(pb, guide=guide)
        if path:
            assert check_path(graph, path, options) <= best + cost_tolerance(graph.n)
        elif kind < 2:
            assert not np.isfinite(best)  # with at most a fixed start, a path is always found


def test_a_placed_point_switches_to_its_better_node():
    # p0 = nodes 0, 1; p1 = node 2; p2 = node 3. Tour depot -> 0 -> 2 -> 3 -> depot.
    cost = np.full((4, 4), np.nan)
    cost[0, 2], cost[1, 2], cost[2, 3] = 1.0, 5.0, 1.0
    pb = problem(cost, groups=[0, 0, 1, 2])
    w = pb.weights()
    groups = np.append(pb.groups, pb.n_points)
    tour = np.array([4, 0, 2, 3, 4])
    switched = heuristic._switch_nodes(w, tour, heuristic._Siblings(groups))
    assert switched.tolist() == [4, 1, 2, 3, 4]
    assert heuristic._switch_nodes(w, switched, heuristic._Siblings(groups)) is None
    assert heuristic_path(pb) == (1, 2, 3)


def test_insertion_never_places_a_second_node_of_a_point():
    # every node of p0 (0, 1, 2) gains on its own; only one may be placed
    cost = np.full((4, 4), np.nan)
    for v in (0, 1, 2):
        cost[v, 3] = cost[3, v] = 10.0 + v
    pb = problem(cost, groups=[0, 0, 0, 1])
    path = heuristic_path(pb)
    assert len({0, 1, 2} & set(path)) == 1
    assert pb.path_cost(path) == 12.0  # through node 2, the best of p0's


def test_a_closed_loop_goes_through_one_node_of_the_start():
    cost = np.full((4, 4), np.nan)
    cost[0, 2], cost[2, 0] = 1.0, 1.0  # through node 0 of p0
    cost[1, 3], cost[3, 2], cost[2, 1] = 4.0, 4.0, 4.0  # through node 1: 1 -> 3 -> 2 -> 1
    path = heuristic_path(problem(cost, start=0, end=0, groups=[0, 0, 1, 2]))
    assert path == (1, 3, 2, 1)
    assert heuristic_path(problem(np.full((4, 4), np.nan), start=0, end=0, groups=[0, 0, 1, 2])) == ()


def best_insertion_by_rescanning(w, groups, seed, chain):
    """Greedy insertion as it is defined: at each step every unvisited live
    fragment against every slot of the tour, the best gain taken (first
    fragment, then first slot in tour order, on ties)."""
    n = w.shape[0] - 1
    nxt = {a: b for a, b in zip(seed[:-1], seed[1:])}
    has_pred = np.zeros(n + 1, dtype=bool)
    has_pred[chain[chain >= 0]] = True
    fragments = {}
    for h in range(n):
        if not has_pred[h]:
            members = [h]
            while chain[members[-1]] >= 0:
                members.append(int(chain[members[-1]]))
            fragments[h] = members
    placed = set(groups[seed].tolist())
    in_tour = set(seed)
    while True:
        best = (-np.inf, None, None)
        order = [seed[0]]
        while nxt[order[-1]] != seed[0]:
            order.append(nxt[order[-1]])
        for h, members in fragments.items():
            if h in in_tour or placed & set(groups[members].tolist()):
                continue
            inner = sum(w[u, v] for u, v in zip(members[:-1], members[1:]))
            for s in order:
                g = w[s, h] + inner + w[members[-1], nxt[s]] - w[s, nxt[s]]
                if g > best[0]:
                    best = (g, h, s)
        if not np.isfinite(best[0]):
            break
        _, h, s = best
        members = fragments[h]
        nxt[members[-1]] = nxt[s]
        nxt[s] = h
        for u, v in zip(members[:-1], members[1:]):
            nxt[u] = v
        in_tour.update(members)
        placed.update(groups[members].tolist())
    tour = [seed[0]]
    while nxt[tour[-1]] != seed[0]:
        tour.append(nxt[tour[-1]])
    return tour + [seed[0]]


@pytest.mark.parametrize("slots", [1, 2, 8])
@pytest.mark.parametrize("seed", range(30))
def test_insertion_is_best_insertion_at_every_step(seed, slots, monkeypatch):
    """The kept slot lists give the same insertions as rescanning the whole
    tour, on point and grouped graphs, single nodes and LP fragments, with
    lists short enough to run empty."""
    monkeypatch.setattr(heuristic, "_SLOTS", slots)
    rng = np.random.default_rng(300 + seed)
    if seed % 3 == 2:
        graph = random_grouped_graph(rng, int(rng.integers(4, 12)), max_nodes=3, density=0.8)
    else:
        graph = random_graph(rng, int(rng.integers(4, 30)), float(rng.uniform(0.5, 1.0)),
                             symmetric=seed % 2 == 0)
    pb = search_problem(graph, SearchOptions())
    w = pb.weights()
    groups = np.append(pb.groups, pb.n_points)
    tour = heuristic._seed_path(w, groups, pb)
    chain = np.full(pb.m + 1, -1)
    if seed % 4 >= 2:
        guide = np.where(rng.random((pb.m, pb.m)) < 0.1, 1.0, 0.0)
        chain = heuristic._fragments(w, groups, guide, tour, pb.symmetric)
    found = heuristic._insert_greedily(w, groups, list(tour), chain)
    assert found.tolist() == best_insertion_by_rescanning(w, groups, list(tour), chain)


@pytest.mark.parametrize("seed", range(12))
def test_a_deadline_during_insertion_still_places_the_rest(seed):
    """Past the deadline the points left go in at once: a valid path through
    every point when every move exists, and at least as many points as the
    exact insertion's first steps otherwise."""
    rng = np.random.default_rng(900 + seed)
    density = 1.0 if seed % 2 else 0.7
    if seed % 3 == 2:
        graph = random_grouped_graph(rng, 50, max_nodes=2, density=density)
    else:
        graph = random_graph(rng, 80, density, symmetric=seed % 4 == 0)
    pb = search_problem(graph, SearchOptions())
    w = pb.weights()
    groups = np.append(pb.groups, pb.n_points)
    seed_tour = heuristic._seed_path(w, groups, pb)
    chain = np.full(pb.m + 1, -1)
    if seed % 4 == 3:
        guide = np.where(rng.random((pb.m, pb.m)) < 0.05, 1.0, 0.0)
        chain = heuristic._fragments(w, groups, guide, seed_tour, pb.symmetric)
    rushed = heuristic._insert_greedily(w, groups, list(seed_tour), chain, deadline=0.0)
    path = rushed[1:-1]
    assert check_path(graph, path, SearchOptions()) == pytest.approx(pb.path_cost(path))
    points = len(set(pb.groups[path].tolist()))
    if density == 1.0:
        assert points == pb.n_points
    else:
        assert points > 32
