"""Brute-force answers to the maximum-cost trajectory search, for tests only.

Two independent computations, to be cross-checked against each other and
against every solver:

- :func:`enumerate_trajectories` lists every trajectory (trails: no point
  more than ``max_visits`` times in all its nodes, no move twice, fixed
  start/end points) by plain recursion; exponential, meant for about 8
  nodes.
- :func:`best_loop_free_cost` is a Held-Karp dynamic programme over subsets
  of points with states (subset, last node) for loop-free paths
  (``max_visits = 1``), vectorized with numpy; practical to about 15 points.

Both take an optional ``groups`` ``(m,) int`` (the point of each node; None:
node k is point k). A start equal to the end asks for closed loops: back to
the first node after at least one move, the return not counted as a visit.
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


def graph_from_costs(cost: np.ndarray, groups=None) -> Graph:
    """A :class:`Graph` whose arcs are the finite entries of ``cost`` ``(m, m)``.

    With ``groups`` ``(m,) int`` node k is a node of point ``groups[k]``
    (points ``p0, p1, ...``; nodes ``p3/0, p3/1, ...``).
    """
    cost = np.array(cost, dtype=float)
    n = cost.shape[0]
    np.fill_diagonal(cost, np.nan)
    blocked_by = np.where(np.isfinite(cost), -1, 0)
    if groups is None:
        return Graph(
            names=tuple(f"p{i}" for i in range(n)),
            positions=np.zeros((n, 3)),
            cost=cost,
            blocked_by=blocked_by,
            blockers=("cost",),
        )
    groups = np.asarray(groups, dtype=np.int64)
    points = tuple(f"p{g}" for g in range(int(groups.max()) + 1 if n else 0))
    seen: dict[int, int] = {}
    names = []
    for g in groups.tolist():
        names.append(f"p{g}/{seen.get(g, 0)}")
        seen[g] = seen.get(g, 0) + 1
    return Graph(
        names=tuple(names),
        positions=np.zeros((n, 3)),
        cost=cost,
        blocked_by=blocked_by,
        blockers=("cost",),
        groups=groups,
        points=points,
    )


def random_grouped_graph(
    rng: np.random.Generator,
    n_points: int,
    max_nodes: int = 3,
    density: float = 0.6,
    symmetric: bool = False,
    integer_costs: bool = False,
    inside: bool = False,
) -> Graph:
    """A random graph whose points have 1..``max_nodes`` nodes each.

    Arcs join nodes of different points with probability ``density`` (and
    nodes of the same point too when ``inside``); costs as
    :func:`random_graph`. Nodes are shuffled so that a point's nodes are
    not contiguous.
    """
    counts = rng.integers(1, max_nodes + 1, size=n_points)
    groups = rng.permutation(np.repeat(np.arange(n_points), counts))
    m = groups.size
    if integer_costs:
        cost = rng.integers(1, 10, size=(m, m)).astype(float)
    else:
        cost = rng.uniform(1.0, 100.0, size=(m, m))
    keep = rng.random((m, m)) < density
    if symmetric:
        upper = np.triu(np.ones((m, m), dtype=bool), 1)
        cost = np.where(upper, cost, cost.T)
        keep = np.where(upper, keep, keep.T)
    if not inside:
        keep &= groups[:, None] != groups[None, :]
    np.fill_diagonal(keep, False)
    return graph_from_costs(np.where(keep, cost, np.nan), groups)


def enumerate_trajectories(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
    max_visits: int = 1,
    groups=None,
):
    """Yield ``(path, cost)`` for every trajectory of the graph.

    A trajectory is a sequence of one or more nodes where each consecutive
    pair is an arc (finite ``cost``), each point appears at most
    ``max_visits`` times (in any of its nodes) and each arc at most once. A
    single node is a trajectory of cost 0. With ``start == end`` a
    trajectory is a closed loop: it ends at its first node, has at least one
    move, and its last node is not counted as a visit.

    Parameters
    ----------
    cost : (m, m) float
        NaN where there is no arc.
    start, end : int or None
        Fixed first / last point.
    max_visits : int
    groups : (m,) int, optional
        The point of each node; None: node k is point k.

    Yields
    ------
    (tuple of int, float)
        The node path and its cost (``math.fsum`` of its arcs).
    """
    n = cost.shape[0]
    point = list(range(n)) if groups is None else [int(g) for g in groups]
    arcs = [[j for j in range(n) if j != i and math.isfinite(cost[i, j])] for i in range(n)]
    visits = [0] * (max(point) + 1 if n else 0)
    used: set[tuple[int, int]] = set()
    path: list[int] = []

    closed = start is not None and start == end

    def value():
        return math.fsum(float(cost[a, b]) for a, b in zip(path, path[1:]))

    def extend():
        u = path[-1]
        if not closed and (end is None or point[u] == end):
            yield tuple(path), value()
        for v in arcs[u]:
            if closed and v == path[0] and (u, v) not in used:
                path.append(v)  # back home: the return is not a visit
                yield tuple(path), value()
                path.pop()
            if visits[point[v]] < max_visits and (u, v) not in used:
                visits[point[v]] += 1
                used.add((u, v))
                path.append(v)
                yield from extend()
                path.pop()
                used.discard((u, v))
                visits[point[v]] -= 1

    for s in range(n):
        if start is not None and point[s] != start:
            continue
        visits[point[s]] = 1
        path.append(s)
        yield from extend()
        path.pop()
        visits[point[s]] = 0


def best_by_enumeration(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
    min_cost: float = 0.0,
    max_visits: int = 1,
    groups=None,
) -> tuple[float, tuple[int, ...]] | None:
    """The maximum-cost trajectory reaching ``min_cost``, or None if there is none."""
    best = None
    for path, c in enumerate_trajectories(cost, start, end, max_visits, groups):
        if c >= min_cost and (best is None or c > best[0]):
            best = (c, path)
    return best


def best_loop_free_cost(
    cost: np.ndarray,
    start: int | None = None,
    end: int | None = None,
    groups=None,
) -> float:
    """Cost of the maximum-cost loop-free path, by Held-Karp over subsets of points.

    ``best[S, j]`` is the largest cost of a path that visits exactly the set
    of points ``S``, each once, and ends at node ``j`` (starting at a node
    of ``start`` when it is fixed); the answer is the largest ``best[S, j]``
    over all ``S`` and the nodes ``j`` of ``end`` (every node for a free
    end), which lets every point be optional.

    Parameters
    ----------
    cost : (m, m) float
        NaN where there is no arc.
    start, end : int or None
        Fixed first / last point.
    groups : (m,) int, optional
        The point of each node; None: node k is point k.

    Returns
    -------
    float
        ``-inf`` when no path starts at ``start`` and ends at ``end``.
    """
    m = cost.shape[0]
    point = np.arange(m) if groups is None else np.asarray(groups, dtype=np.int64)
    weights = np.where(np.isfinite(cost), cost, -np.inf)
    np.fill_diagonal(weights, -np.inf)
    if start is not None and start == end:
        # a closed loop: the best path from a node of start, plus the way back
        loops = [-np.inf]
        for s in np.flatnonzero(point == start):
            best = _held_karp(weights, point, [s])
            back = best + weights[:, s][None, :]
            back[:, point == start] = -np.inf  # no move yet: not a loop
            loops.append(float(back.max()))
        return max(loops)
    best = _held_karp(weights, point, [j for j in range(m) if start is None or point[j] == start])
    if end is None:
        return float(best.max())
    return float(best[:, point == end].max())


def _held_karp(weights: np.ndarray, point: np.ndarray, firsts) -> np.ndarray:
    """``best[S, j]``: the largest cost of a path from a node of ``firsts``
    over exactly the points of subset ``S``, each once, ending at node j."""
    m = weights.shape[0]
    n = int(point.max()) + 1 if m else 0
    bit = 1 << point  # (m,) the subset bit of each node's point
    best = np.full((1 << n, m), -np.inf)
    for j in firsts:
        best[bit[j], j] = 0.0
    for subset in range(1, 1 << n):
        row = best[subset]
        if not np.isfinite(row).any():
            continue
        # reach[k]: best path over `subset` then one move to node k
        reach = np.max(row[:, None] + weights, axis=0)
        outside = (subset & bit) == 0
        targets = np.flatnonzero(outside & np.isfinite(reach))
        grown = subset | bit[targets]
        best[grown, targets] = np.maximum(best[grown, targets], reach[targets])
    return best
