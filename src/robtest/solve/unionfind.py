"""Disjoint sets (union-find) over ``0..n-1``, for the solvers.

Contract: :class:`DisjointSets` answers "same set?" with path halving;
:func:`components` gives the connected components of an undirected edge
list as boolean masks, in the order of their smallest node (so that the
subtour cuts built from them come in a fixed order), and
:func:`matrix_components` the same of a dense adjacency matrix. The
heuristic's fragments use the union-find, the LP's subtour separation
:func:`components`, the search's split into components
:func:`matrix_components`.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

__all__ = ["DisjointSets", "components", "matrix_components"]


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


def components(a: np.ndarray, b: np.ndarray, n: int) -> list[np.ndarray]:
    """Connected components of the undirected edges ``a[k] - b[k]`` over ``n`` nodes.

    Parameters
    ----------
    a, b : (k,) int
        Edge end points.
    n : int
        Number of nodes; a node without an edge is a component of its own.

    Returns
    -------
    list of (n,) bool
        One mask per component, in the order of their smallest node.

    Examples
    --------
    >>> masks = components(np.array([0, 3]), np.array([2, 1]), 4)
    >>> [np.flatnonzero(c).tolist() for c in masks]
    [[0, 2], [1, 3]]
    """
    edges = coo_matrix((np.ones(len(a), dtype=np.int8), (np.asarray(a), np.asarray(b))), shape=(n, n))
    count, labels = connected_components(edges, directed=True, connection="weak")
    # labels come in the order of each component's smallest node (nodes are scanned in order)
    return [labels == k for k in range(count)]


def matrix_components(adjacency: np.ndarray) -> list[np.ndarray]:
    """Weakly connected components of a dense ``(n, n) bool`` adjacency
    matrix, as :func:`components` gives them (masks in the order of their
    smallest node).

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
