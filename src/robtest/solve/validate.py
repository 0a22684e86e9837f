"""Solver-agnostic checks of a trajectory and of a solver's answer.

Contract: this module knows no solver. :func:`check_path` decides from the
graph alone whether a sequence of node indices is a trajectory the search
options allow (every move an arc, no point visited more than
``max_visits`` times in all its nodes together, no move used twice, the
fixed start and end points kept, ``min_cost`` reached) and returns its
cost, summed in float64 with :func:`math.fsum`. When nodes are points
(the graph has no ``groups``) node and point indices are the same. A start
equal to the end asks for a closed loop: the path comes back to its first
node after at least one move, and that return is not a visit (visits are
counted along ``path[:-1]``). :func:`check_solution` adds the promises a
:class:`~robtest.solve.model.Solution` makes about its status and bound.

Costs are compared at :data:`COST_RESOLUTION` per move: a solver that
scales costs to integers (CP-SAT) may round each arc by up to half of its
resolution, so a cost or a bound is accepted when it is off by at most
``COST_RESOLUTION`` times the number of moves involved. Every failure
raises :class:`PathError` or :class:`SolutionError`, whose message says
which move or which promise is wrong.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence

import numpy as np

from ..errors import PathError, SolutionError
from ..graph.model import Graph
from ..tolerances import COST_RESOLUTION
from .model import STATUSES, SearchOptions, Solution

__all__ = [
    "COST_RESOLUTION",
    "PathError",
    "SolutionError",
    "check_path",
    "check_solution",
    "cost_tolerance",
]



def cost_tolerance(moves: int) -> float:
    """How far two costs of a trajectory of ``moves`` moves may differ.

    Parameters
    ----------
    moves : int
        Number of moves (arcs) the cost is summed over.

    Returns
    -------
    float
        ``COST_RESOLUTION * max(moves, 1)`` cost units.
    """
    return COST_RESOLUTION * max(int(moves), 1)


def check_path(graph: Graph, path: Sequence[int], options: SearchOptions) -> float:
    """The cost of ``path`` if it is a trajectory ``options`` allow.

    Parameters
    ----------
    graph : Graph
        The reachability graph; ``graph.cost`` ``(m, m) float`` over nodes.
    path : sequence of int
        Node indices in visiting order; at least one node.
    options : SearchOptions
        ``start``, ``end`` (point indices), ``min_cost`` and ``max_visits``
        are checked.

    Returns
    -------
    float
        The sum of the arc costs along ``path`` (0.0 for a single point).

    Raises
    ------
    PathError
        The path is empty, names an index outside the graph, uses a move that
        is not an arc or uses one twice, visits a point too often, misses the
        fixed start or end, is not closed when ``start == end``, or costs less
        than ``min_cost`` (beyond :data:`COST_RESOLUTION` per move).

    Examples
    --------
    >>> import numpy as np
    >>> from robtest.graph.model import Graph
    >>> cost = np.array([[np.nan, 2.0], [np.nan, np.nan]])
    >>> g = Graph(("a", "b"), np.zeros((2, 3)), cost,
    ...           np.where(np.isnan(cost), 0, -1), ("cost",))
    >>> check_path(g, [0, 1], SearchOptions())
    2.0
    """
    m = graph.n
    nodes = [int(p) for p in path]
    if not nodes:
        raise PathError("the path is empty: a trajectory has at least one point")
    what = "nodes" if graph.grouped else "points"
    outside = [p for p in nodes if not 0 <= p < m]
    if outside:
        raise PathError(f"{what[:-1]} index {outside[0]} is not in the graph (it has {m} {what})")
    names, point_names = graph.names, graph.point_names
    point_of = graph.point_of.tolist()

    def node(k: int) -> str:
        if not graph.grouped:
            return repr(names[k])
        return f"{names[k]!r} (point {point_names[point_of[k]]!r})"

    closed = options.start is not None and options.start == options.end
    for key, at, verb in (("start", 0, "starts"), ("end", -1, "ends")):
        fixed = getattr(options, key)
        if fixed is not None and not 0 <= fixed < len(point_names):
            raise PathError(f"the fixed {key} {fixed} is not a point index (there are {len(point_names)})")
        if fixed is not None and point_of[nodes[at]] != fixed and not (closed and key == "end"):
            raise PathError(
                f"the path {verb} at {node(nodes[at])}, not at the fixed {key} "
                f"{point_names[fixed]!r}"
            )
    if closed and len(nodes) < 2:
        raise PathError(
            f"start and end are both {point_names[options.start]!r}: a closed loop needs at "
            "least one move"
        )
    if closed and nodes[-1] != nodes[0]:
        raise PathError(
            f"the path ends at {node(nodes[-1])}, not back at its first node {node(nodes[0])} "
            "(start == end asks for a closed loop)"
        )
    visits = Counter(point_of[k] for k in (nodes[:-1] if closed else nodes))
    for point, count in visits.items():
        if count > options.max_visits:
            via = sorted({names[k] for k in nodes if point_of[k] == point})
            through = f" (nodes {', '.join(map(repr, via))})" if graph.grouped else ""
            raise PathError(
                f"point {point_names[point]!r} is visited {count} times{through}, "
                f"more than max_visits = {options.max_visits}"
            )
    arcs = graph.arcs
    seen: set[tuple[int, int]] = set()
    costs: list[float] = []
    for k, (a, b) in enumerate(zip(nodes, nodes[1:])):
        if not arcs[a, b] or not np.isfinite(graph.cost[a, b]):
            raise PathError(f"move {k} ({node(a)} -> {node(b)}) is not an arc of the graph")
        if (a, b) in seen:
            raise PathError(f"move {k} ({node(a)} -> {node(b)}) is used twice")
        seen.add((a, b))
        costs.append(float(graph.cost[a, b]))
    total = math.fsum(costs)
    if total < options.min_cost - cost_tolerance(len(costs)):
        raise PathError(f"the path costs {total:.6g}, less than min_cost = {options.min_cost:.6g}")
    return total


def check_solution(graph: Graph, options: SearchOptions, solution: Solution) -> float | None:
    """Check that ``solution`` keeps the promises of its status.

    ``optimal`` and ``feasible`` need a path that :func:`check_path` accepts,
    a ``cost`` equal to the path's cost and a ``bound`` at least that cost;
    ``optimal`` also needs the bound equal to the cost. ``infeasible`` and
    ``unknown`` need an empty path and no cost; an ``infeasible`` bound, if
    given, must be below ``min_cost`` (a bound at or above it proves
    nothing). All comparisons allow :data:`COST_RESOLUTION` per move.

    Parameters
    ----------
    graph : Graph
    options : SearchOptions
    solution : Solution

    Returns
    -------
    float or None
        The path's cost, or None when there is no path.

    Raises
    ------
    PathError
        The returned path is not a trajectory ``options`` allow.
    SolutionError
        The status, cost or bound contradict each other or the path.
    """
    status = solution.status
    if status not in STATUSES:
        raise SolutionError(f"status {status!r} is none of {', '.join(STATUSES)}")
    if status in ("infeasible", "unknown"):
        if solution.path:
            raise SolutionError(f"status {status!r} comes with a path of {len(solution.path)} points")
        if solution.cost is not None:
            raise SolutionError(f"status {status!r} comes with a cost ({solution.cost})")
        if status == "infeasible" and solution.bound is not None:
            if solution.bound >= options.min_cost + COST_RESOLUTION:
                raise SolutionError(
                    f"status 'infeasible' with bound {solution.bound:.6g}, which does not "
                    f"exclude a trajectory of min_cost = {options.min_cost:.6g}"
                )
        return None

    if not solution.path:
        raise SolutionError(f"status {status!r} comes without a path")
    cost = check_path(graph, solution.path, options)
    tol = cost_tolerance(len(solution.path) - 1)
    if solution.cost is None or abs(solution.cost - cost) > tol:
        raise SolutionError(f"the solver says the path costs {solution.cost}, it costs {cost:.6f}")
    if solution.bound is None:
        raise SolutionError(f"status {status!r} comes without a proved bound")
    if solution.bound < cost - tol:
        raise SolutionError(f"the bound {solution.bound:.6f} is below the path's cost {cost:.6f}")
    if status == "optimal" and solution.bound > cost + tol:
        raise SolutionError(
            f"status 'optimal' but the bound {solution.bound:.6f} exceeds the cost {cost:.6f}"
        )
    return cost
