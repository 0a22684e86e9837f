"""Disjoint sets (union-find) and connected components over ``0..n-1``, for the solvers.

Contract: :class:`DisjointSets` answers "same set?" with path halving;
:func:`component_labels` gives the connected components of an undirected
edge list as labels, in the order of their smallest node (so that the
subtour cuts built from them come in a fixed order), and
:func:`matrix_components` those of a dense adjacency matrix as masks in
the same order. The heuristic's fragments use the union-find, the LP's
subtour separation :func:`component_labels`, the search's split into
components :func:`matrix_components`.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["DisjointSets", "component_labels", "matrix_components"]


class DisjointSets:
    """Sets of the integers ``0..n-1``, each alone at first.

    Examples
    --------
    >>> sets = DisjointSets(4)
    >>> sets.union(0, 1), sets.union(1, 0), sets.union(2, 3)
    (True, False, True)
    >>> sets.find(1) == sets.find(0), sets.find(0) == sets.find(2)
    (True, False)
    """

    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, i: int) -> int:
        """The representative of ``i``'s set."""
        parent = self.parent
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    def union(self, i: int, j: int) -> bool:
        """Merge the set of ``i`` into that of ``j``; False when they were one already."""
        ri, rj = self.find(i), self.find(j)
        if ri == rj:
            return False
        self.parent[ri] = rj
        return True


def component_labels(a: np.ndarray, b: np.ndarray, n: int) -> tuple[int, np.ndarray]:
    """Connected components of the undirected edges ``a[k] - b[k]`` over ``n`` nodes.

    Parameters
    ----------
    a, b : (k,) int
        Edge end points.
    n : int
        Number of nodes; a node without an edge is a component of its own.

    Returns
    -------
    count : int
    labels : (n,) int
        Each node's component, label k the k-th in the order of their
        smallest node.

    Examples
    --------
    >>> component_labels(np.array([0, 3]), np.array([2, 1]), 4)
    (2, array([0, 1, 0, 1], dtype=int32))
    """
    edges = coo_matrix((np.ones(len(a), dtype=np.int8), (np.asarray(a), np.asarray(b))), shape=(n, n))
    # scipy labels nodes as it scans them in order: the order of each component's smallest node
    return connected_components(edges, directed=True, connection="weak")


def matrix_components(adjacency: np.ndarray) -> list[np.ndarray]:
    """Weakly connected components of a dense ``(n, n) bool`` adjacency
    matrix, as masks in the order of their smallest node.

    By breadth-first search over whole rows and columns at once: 0.05 s
    over the 19.6 M arcs of 5,000 points, where building scipy's sparse
    matrix from them takes 1.1 s (and a Python union-find 8 s).

    Examples
    --------
    >>> adjacency = np.zeros((4, 4), dtype=bool)
    >>> adjacency[0, 2] = adjacency[3, 1] = True
    >>> [np.flatnonzero(c).tolist() for c in matrix_components(adjacency)]
    [[0, 2], [1, 3]]
    """
    n = adjacency.shape[0]
    placed = np.zeros(n, dtype=bool)
    found = []
    for start in range(n):
        if placed[start]:
            continue
        seen = np.zeros(n, dtype=bool)
        seen[start] = True
        frontier = np.array([start])
        while frontier.size:
            near = adjacency[frontier].any(axis=0) | adjacency[:, frontier].any(axis=1)
            fresh = near & ~seen
            seen |= fresh
            frontier = np.flatnonzero(fresh)
        placed |= seen
        found.append(seen)
    return found
