"""Brute-force answers to the maximum-cost trajectory search, for tests only.

Two independent computations, to be cross-checked against each other and
against every solver:

- :func:`enumerate_trajectories` lists every trajectory (trails: no point
  more than ``max_visits`` times, no move twice, fixed start/end) by plain
  recursion; exponential, meant for ``n <= 8``.
- :func:`best_loop_free_cost` is a Held-Karp dynamic programme over subsets
  for loop-free paths (``max_visits = 1``), vectorized with numpy; practical
  to about 15 points.

Neither shares code with a solver or with :mod:`robtest.solve.validate`.
"""

from __future__ import annotations

import math

import numpy as np

from robtest.graph.model import Graph


def random_graph(
    rng: np.random.Generator,
    n: int,
    density: float = 0.75,
    symmetric: bool = False,
    integer_costs: bool = False,
) -> Graph:
    """A random directed graph over ``n`` points, for tests.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of points.
    density : float
        Probability that an ordered pair is an arc.
    symmetric : bool
        Make arcs and costs the same both ways (like distance costs).
    integer_costs : bool
        Draw costs from 1..9 (many ties) instead of uniform in [1, 100).

    Returns
    -------
    Graph
        ``cost`` ``(n, n) float`` with NaN off the arcs; ``blocked_by`` 0
        ("cost") off the arcs.
    """
    if integer_costs:
        cost = rng.integers(1, 10, size=(n, n)).astype(float)
    else:
        cost = rng.uniform(1.0, 100.0, size=(n, n))
    keep = rng.random((n, n)) < density
    if symmetric:
        upper = np.triu(np.ones((n, n), dtype=bool), 1)
        cost = np.where(upper, cost, cost.T)
        keep = np.where(upper, keep, keep.T)
    np.fill_diagonal(keep, False)
    cost = np.where(keep, cost, np.nan)
    return graph_from_costs(cost)


def graph_from_costs(cost: np.ndarray) -> Graph:
    """A :class:`Graph` whose arcs are the finite entries of ``cost`` ``(n, n)``."""
    cost = np.array(cost, dtype=float)
    n = cost.shape[0]
    np.fill_diagonal(cost, np.nan)
    blocked_by = np.where(np.isfinite(cost), -1, 0)
    return Graph(
        names=tuple(f"p{i}" for i in range(n)),
        positions=np.zeros((n, 3)),
        cost=cost,
        blocked_by=blocked_by,
        blockers=("cost",),
    )


def enumerate_trajectories(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
    max_visits: int = 1,
):
    """Yield ``(path, cost)`` for every trajectory of the graph.

    A trajectory is a sequence of one or more points where each consecutive
    pair is an arc (finite ``cost``), each point appears at most
    ``max_visits`` times and each arc at most once. A single point is a
    trajectory of cost 0.

    Parameters
    ----------
    cost : (n, n) float
        NaN where there is no arc.
    start, end : int or None
        Fixed first / last point.
    max_visits : int

    Yields
    ------
    (tuple of int, float)
        The path and its cost (``math.fsum`` of its arcs).
    """
    n = cost.shape[0]
    arcs = [[j for j in range(n) if j != i and math.isfinite(cost[i, j])] for i in range(n)]
    visits = [0] * n
    used: set[tuple[int, int]] = set()
    path: list[int] = []

    def extend():
        u = path[-1]
        if end is None or u == end:
            yield tuple(path), math.fsum(float(cost[a, b]) for a, b in zip(path, path[1:]))
        for v in arcs[u]:
            if visits[v] < max_visits and (u, v) not in used:
                visits[v] += 1
                used.add((u, v))
                path.append(v)
                yield from extend()
                path.pop()
                used.discard((u, v))
                visits[v] -= 1

    for s in range(n) if start is None else [start]:
        visits[s] = 1
        path.append(s)
        yield from extend()
        path.pop()
        visits[s] = 0


def best_by_enumeration(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
    min_cost: float = 0.0,
    max_visits: int = 1,
) -> tuple[float, tuple[int, ...]] | None:
    """The maximum-cost trajectory reaching ``min_cost``, or None if there is none."""
    best = None
    for path, c in enumerate_trajectories(cost, start, end, max_visits):
        if c >= min_cost and (best is None or c > best[0]):
            best = (c, path)
    return best


def best_loop_free_cost(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
) -> float:
    """Cost of the maximum-cost loop-free path, by Held-Karp over subsets.

    ``best[S, j]`` is the largest cost of a path that visits exactly the set
    ``S`` and ends at ``j`` (starting at ``start`` when it is fixed); the
    answer is the largest ``best[S, end]`` over all ``S`` (over all ``j`` for
    a free end), which lets every point be optional.

    Parameters
    ----------
    cost : (n, n) float
        NaN where there is no arc.
    start, end : int or None

    Returns
    -------
    float
        ``-inf`` when no path starts at ``start`` and ends at ``end``.
    """
    n = cost.shape[0]
    weights = np.where(np.isfinite(cost), cost, -np.inf)
    np.fill_diagonal(weights, -np.inf)
    best = np.full((1 << n, n), -np.inf)
    for j in range(n) if start is None else [start]:
        best[1 << j, j] = 0.0
    bits = 1 << np.arange(n)
    for subset in range(1, 1 << n):
        row = best[subset]
        if not np.isfinite(row).any():
            continue
        # reach[k]: best path over `subset` then one move to k
        reach = np.max(row[:, None] + weights, axis=0)
        outside = (subset & bits) == 0
        targets = np.flatnonzero(outside & np.isfinite(reach))
        grown = subset | bits[targets]
        best[grown, targets] = np.maximum(best[grown, targets], reach[targets])
    if end is None:
        return float(best.max())
    return float(best[:, end].max())
