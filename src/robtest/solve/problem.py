"""The search instance every solver works on, cleaned once from a graph and options.

Contract: :func:`search_problem` checks the options against the graph
(raising :class:`~robtest.errors.InfeasibleError` with the option named)
and returns a :class:`Problem` whose ``cost`` is the one form every solver
needs: ``(m, m) float`` over nodes, the arc's cost where ``graph.arcs``
holds and the cost is finite, NaN everywhere else (the diagonal included).
Solvers take a ``Problem`` and never clean the graph's matrix themselves.

Nodes and points: ``groups[k]`` is the point of node k (``arange(m)`` when
nodes are points); ``start``/``end`` and the visit limit are per point,
arcs and paths per node.

Closed loops: ``start == end`` asks for a trajectory that leaves a node of
that point and comes back to the same node, with at least one move; the
return does not count as a visit, so every point (the start's included) is
visited at most ``max_visits`` times along ``path[:-1]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import InfeasibleError
from ..graph.model import Graph, symmetric_costs
from .model import SearchOptions
from .unionfind import matrix_components

__all__ = ["Problem", "search_problem"]


@dataclass(frozen=True, eq=False)
class Problem:
    """A graph's arcs and costs with the search's constraints.

    ``cost`` ``(m, m) float`` NaN off the arcs; ``arcs`` ``(m, m) bool``
    where ``cost`` is finite; ``groups`` ``(m,) int`` the point of each
    node; ``n_points`` the number of points; ``start``/``end`` the fixed
    first / last point or None; ``start_nodes``/``end_nodes`` ``(m,) bool``
    the nodes a trajectory may begin / finish at; ``symmetric`` every arc's
    reverse is an arc of the same cost.
    """

    cost: np.ndarray
    arcs: np.ndarray
    groups: np.ndarray
    n_points: int
    start: int | None
    end: int | None
    min_cost: float
    max_visits: int
    start_nodes: np.ndarray
    end_nodes: np.ndarray
    symmetric: bool

    @property
    def m(self) -> int:
        """Number of nodes."""
        return self.cost.shape[0]

    @property
    def grouped(self) -> bool:
        """True when some point has more than one node."""
        return self.points_present < self.m

    @property
    def points_present(self) -> int:
        """Number of points with at least one node."""
        return int(np.unique(self.groups).size)

    def nodes_of(self, point: int) -> np.ndarray:
        """``(k,) int``: the nodes of ``point``, in index order."""
        return np.flatnonzero(self.groups == point)

    @property
    def closed(self) -> bool:
        """True when the trajectory is a closed loop (``start == end``)."""
        return self.start is not None and self.start == self.end

    @property
    def max_moves(self) -> int:
        """The most moves a trajectory can have: every point ``max_visits``
        times (and the return of a closed loop), each move a different arc."""
        visits = self.points_present * self.max_visits
        return max(min(int(self.arcs.sum()), visits if self.closed else visits - 1), 0)

    def weights(self) -> np.ndarray:
        """The ``(m + 1, m + 1) float`` weights with a depot as node ``m``.

        ``cost`` with NaN as ``-inf``; row ``m`` (depot -> i) is 0 where a
        trajectory may begin at i, column ``m`` (i -> depot) 0 where it may
        finish at i, ``-inf`` elsewhere. A trajectory is then a cycle through
        the depot, and fixed ends need no special case.
        """
        m = self.m
        w = np.full((m + 1, m + 1), -np.inf)
        w[:m, :m] = np.where(self.arcs, self.cost, -np.inf)
        w[m, :m] = np.where(self.start_nodes, 0.0, -np.inf)
        w[:m, m] = np.where(self.end_nodes, 0.0, -np.inf)
        return w

    def components(self) -> list[np.ndarray]:
        """``(k,) int`` node sets of the weakly connected components of the
        arcs, in the order of their smallest node. A trajectory's nodes all
        lie in one of them."""
        return [np.flatnonzero(c) for c in matrix_components(self.arcs)]

    def restrict(self, nodes: np.ndarray) -> Problem:
        """The same search over the nodes ``nodes`` ``(k,) int`` only (their
        arcs, points and ends); node i of the result is ``nodes[i]``."""
        cost = self.cost[np.ix_(nodes, nodes)]
        return replace(
            self,
            cost=cost,
            arcs=self.arcs[np.ix_(nodes, nodes)],
            groups=self.groups[nodes],
            start_nodes=self.start_nodes[nodes],
            end_nodes=self.end_nodes[nodes],
            symmetric=symmetric_costs(cost),
        )

    def path_cost(self, path) -> float:
        """Sum of the arc costs along ``path`` (node indices), with :func:`math.fsum`."""
        idx = np.asarray(path, dtype=np.int64)
        if idx.size < 2:
            return 0.0
        return math.fsum(self.cost[idx[:-1], idx[1:]].tolist())


def search_problem(graph: Graph, options: SearchOptions) -> Problem:
    """The cleaned instance of ``graph`` under ``options``.

    Parameters
    ----------
    graph : Graph
    options : SearchOptions

    Returns
    -------
    Problem

    Raises
    ------
    InfeasibleError
        ``start`` or ``end`` is not a point index, or ``max_visits`` < 1.

    Examples
    --------
    >>> c = np.array([[np.nan, 1.0], [2.0, np.nan]])
    >>> g = Graph(("a", "b"), np.zeros((2, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> p = search_problem(g, SearchOptions(start=1))
    >>> p.start_nodes.tolist(), p.symmetric
    ([False, True], False)
    """
    m = graph.n
    n_points = graph.n_points
    groups = graph.point_of
    for key in ("start", "end"):
        value = getattr(options, key)
        if value is not None and not 0 <= value < n_points:
            raise InfeasibleError(f"search.{key}: point index {value} is not in the graph")
    if options.max_visits < 1:
        raise InfeasibleError(f"search.max_visits: must be >= 1, got {options.max_visits}")
    arcs = graph.arcs & np.isfinite(graph.cost)
    np.fill_diagonal(arcs, False)
    cost = np.where(arcs, graph.cost, np.nan)
    every = np.ones(m, dtype=bool)
    return Problem(
        cost=cost,
        arcs=arcs,
        groups=groups,
        n_points=n_points,
        start=options.start,
        end=options.end,
        min_cost=float(options.min_cost),
        max_visits=int(options.max_visits),
        start_nodes=every if options.start is None else groups == options.start,
        end_nodes=every if options.end is None else groups == options.end,
        symmetric=symmetric_costs(cost),
    )
