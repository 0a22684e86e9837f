"""Grouped graphs for benchmarks: each point with several configuration-like nodes.

Contract: :func:`configuration_graph` turns a point graph into a grouped
graph (:class:`~robtest.graph.model.Graph` with ``groups``), deterministic
for its seed: every point gets 2-6 nodes, each on one of four "branches"
(as an arm's reachable IK branches), drawn with replacement, so that a
point may have several nodes on one branch (as a wrist axis reaching a
target in two turns); a move joins two nodes when the points' move is an
arc and both nodes are on the same branch (a straight move cannot change
an arm's configuration), and costs the points' cost times
``1 + |a_u - a_v| / 2`` for a per-node value ``a`` in [0, 1] (the extra
joint travel of one configuration against another). It stands in for an
arm's configuration graph until one is built from the kinematics.
"""

from __future__ import annotations

import numpy as np

from ..graph.model import Graph

__all__ = ["configuration_graph", "BRANCHES", "NODES_PER_POINT"]

#: Configuration branches a node may be on (an OPW arm has eight IK
#: branches, of which a cell's targets commonly reach about half).
BRANCHES = 4
#: Fewest and most nodes per point.
NODES_PER_POINT = (2, 6)
#: Blocker name of a move between nodes on different branches.
CHANGE = "configuration change"


def configuration_graph(graph: Graph, seed: int) -> Graph:
    """A grouped graph over the points of ``graph`` (a point graph).

    Parameters
    ----------
    graph : Graph
        Nodes are points (no ``groups``).
    seed : int

    Returns
    -------
    Graph
        ``groups`` the point of each node, ``points`` the names of
        ``graph``, node names ``point/branch.turn``; ``configs[:, 3]`` the
        branch; ``blocked_by`` keeps the points' blockers and adds
        ``"configuration change"``.

    Examples
    --------
    >>> c = np.array([[np.nan, 2.0], [2.0, np.nan]])
    >>> g = Graph(("a", "b"), np.zeros((2, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> h = configuration_graph(g, seed=1)
    >>> h.n_points, h.n >= 4, h.symmetric
    (2, True, True)
    """
    rng = np.random.default_rng(seed)
    n = graph.n
    low, high = NODES_PER_POINT
    counts = rng.integers(low, high + 1, size=n)
    point = np.repeat(np.arange(n), counts)
    branch = np.concatenate([np.sort(rng.integers(0, BRANCHES, k)) for k in counts])
    # the turn: how many earlier nodes of the same point share the branch
    turn = np.zeros(point.size, dtype=np.int64)
    for k in range(1, point.size):
        if point[k] == point[k - 1] and branch[k] == branch[k - 1]:
            turn[k] = turn[k - 1] + 1
    value = rng.uniform(0.0, 1.0, point.size)
    base = graph.cost[np.ix_(point, point)]
    same = branch[:, None] == branch[None, :]
    factor = 1.0 + 0.5 * np.abs(value[:, None] - value[None, :])
    arcs = same & np.isfinite(base)
    np.fill_diagonal(arcs, False)
    blockers = graph.blockers + (CHANGE,)
    change = len(blockers) - 1
    blocked_by = np.where(arcs, -1, np.where(same, graph.blocked_by[np.ix_(point, point)], change))
    configs = np.zeros((point.size, 4), dtype=np.int64)
    configs[:, 3] = branch
    return Graph(
        names=tuple(
            f"{graph.names[p]}/{b}.{t}" for p, b, t in zip(point.tolist(), branch.tolist(), turn.tolist())
        ),
        positions=graph.positions[point],
        cost=np.where(arcs, base * factor, np.nan),
        blocked_by=blocked_by.astype(np.int32),
        blockers=blockers,
        groups=point,
        points=graph.names,
        configs=configs,
    )
