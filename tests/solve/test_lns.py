"""CP-SAT relinking of a tour's chains: a valid, better tour that keeps the chains, and with
every node free, the Held-Karp optimum."""

import random

import numpy as np
import pytest
from oracle import best_loop_free_cost, random_graph

from robtest.solve import SearchOptions
from robtest.solve.improve import neighbour_lists
from robtest.solve.lns import Neighbourhoods, relink
from robtest.solve.problem import search_problem


def setup(seed: int, n: int, density: float, symmetric: bool):
    rng = np.random.default_rng(seed)
    graph = random_graph(rng, n, density, symmetric=symmetric)
    problem = search_problem(graph, SearchOptions())
    w = problem.weights()
    groups = np.append(problem.groups, problem.n_points)  # the depot a point of its own
    walk = [0]
    while True:
        nxt = [v for v in range(n) if v not in walk and np.isfinite(w[walk[-1], v])]
        if not nxt:
            break
        walk.append(nxt[0])
    return graph, w, groups, np.array([n, *walk, n])


def value(w, tour) -> float:
    return float(sum(w[a, b] for a, b in zip(tour[:-1], tour[1:])))


@pytest.mark.parametrize("seed", range(6))
def test_with_every_node_free_relinking_finds_the_held_karp_optimum(seed):
    graph, w, groups, tour = setup(seed, 7, 0.7, symmetric=seed % 2 == 0)
    stats: dict = {}
    better = relink(w, tour, tour[1:-1].tolist(), None, groups, 20.0,
                    extra=[v for v in range(7) if v not in tour], stats=stats)
    assert stats["status"] == "OPTIMAL"
    optimum = best_loop_free_cost(graph.cost)
    found = value(w, tour) if better is None else value(w, better)
    assert found == pytest.approx(optimum, abs=1e-3)
    if better is not None:
        assert value(w, better) > value(w, tour)
        inner = better[1:-1].tolist()
        assert len(set(inner)) == len(inner) and better[0] == better[-1] == 7


@pytest.mark.parametrize("seed", range(6))
def test_a_relinked_tour_is_better_and_keeps_every_chain(seed):
    graph, w, groups, tour = setup(50 + seed, 25, 0.8, symmetric=seed % 2 == 1)
    free = Neighbourhoods(w, neighbour_lists(w), random.Random(seed)).pick(tour, 8)
    better = relink(w, tour, free, None, groups, 20.0)
    if better is None:
        return  # the tour was already the best relinking
    assert value(w, better) > value(w, tour)
    assert np.isfinite([w[a, b] for a, b in zip(better[:-1], better[1:])]).all()
    inner = better[1:-1].tolist()
    assert len(set(inner)) == len(inner)
    # each chain of the tour without the free nodes is still a stretch of the new tour
    free_set = set(free)
    chains, current = [], []
    for v in tour[1:-1].tolist():
        if v in free_set:
            chains, current = chains + [current] * bool(current), []
        else:
            current.append(v)
    chains += [current] * bool(current)
    text = "," + ",".join(map(str, better.tolist())) + ","
    for chain in chains:
        forward = "," + ",".join(map(str, chain)) + ","
        backward = "," + ",".join(map(str, chain[::-1])) + ","
        assert forward in text or backward in text
