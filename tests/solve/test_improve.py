"""Or-opt local search and iterated local search: never worse, never a missing arc, the same
nodes, no improving reversal left (every one enumerated), repeatable on a work budget."""

import itertools

import numpy as np
import pytest
from oracle import random_graph

from robtest.solve import SearchOptions
from robtest.solve.improve import iterated_local_search, neighbour_lists, or_opt
from robtest.solve.problem import search_problem
from robtest.tolerances import MIN_GAIN


def weights_and_tour(seed: int, n: int, density: float, symmetric: bool):
    """The depot weights of a random graph and a tour through every node that
    the graph allows (a greedy walk, then the depot), or None."""
    rng = np.random.default_rng(seed)
    graph = random_graph(rng, n, density, symmetric=symmetric)
    w = search_problem(graph, SearchOptions()).weights()
    depot = n
    walk = [int(rng.integers(n))]
    while len(walk) < n:
        options = [v for v in range(n) if v not in walk and np.isfinite(w[walk[-1], v])]
        if not options:
            break
        walk.append(max(options, key=lambda v: -w[walk[-1], v]))  # the worst arc: room to improve
    return w, np.array([depot, *walk, depot])


def value(w: np.ndarray, tour) -> float:
    return float(sum(w[a, b] for a, b in zip(tour[:-1], tour[1:])))


def assert_same_nodes_and_arcs(w, before, after):
    assert after[0] == after[-1] == before[0]
    assert sorted(after[1:-1].tolist()) == sorted(before[1:-1].tolist())
    assert np.isfinite([w[a, b] for a, b in zip(after[:-1], after[1:])]).all()


@pytest.mark.parametrize("seed", range(12))
def test_or_opt_never_loses_value_nor_uses_a_missing_arc(seed):
    w, tour = weights_and_tour(seed, 30, 0.6, symmetric=seed % 2 == 0)
    better = or_opt(w, tour)
    assert_same_nodes_and_arcs(w, tour, better)
    assert value(w, better) >= value(w, tour) - 1e-9


def two_opt_moves(tour):
    """Every tour made by reversing one stretch of the cycle's inner nodes."""
    inner = list(tour[1:-1])
    for i, j in itertools.combinations(range(len(inner) + 1), 2):
        yield [tour[0], *inner[:i], *inner[i:j][::-1], *inner[j:], tour[0]]


@pytest.mark.parametrize("seed", range(8))
def test_or_opt_ends_where_no_reversal_improves(seed):
    """Symmetric costs: no 2-opt move improves the result, by enumerating every
    reversal (an improving reversal has a positive first gain from one of its
    ends, so the neighbour lists' gain criterion misses none). Or-opt moves
    are pruned by that criterion (a new arc better than the one it replaces),
    which lets some improving moves by: those are not asserted."""
    w, tour = weights_and_tour(100 + seed, 9, 1.0, symmetric=True)
    best = or_opt(w, tour, neighbour_lists(w, w.shape[0]))
    assert_same_nodes_and_arcs(w, tour, best)
    assert max(value(w, m) for m in two_opt_moves(best)) <= value(w, best) + 10 * MIN_GAIN


@pytest.mark.parametrize("seed", range(6))
def test_iterated_local_search_is_at_least_or_opt_and_repeatable(seed):
    w, tour = weights_and_tour(200 + seed, 40, 0.8, symmetric=seed % 2 == 1)
    lists = neighbour_lists(w)
    local = or_opt(w, tour, lists)
    counts: dict = {}
    kicked = iterated_local_search(w, tour, lists, max_evals=20_000, seed=seed, counts=counts)
    assert_same_nodes_and_arcs(w, tour, kicked)
    assert value(w, kicked) >= value(w, local) - 1e-9
    assert counts["kicks"] > 0
    # a work budget, not the clock: the same tour again
    again = iterated_local_search(w, tour, lists, max_evals=20_000, seed=seed)
    assert again.tolist() == kicked.tolist()
