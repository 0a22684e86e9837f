"""Disjoint sets (union-find) over ``0..n-1``, for the solvers.

Contract: :class:`DisjointSets` answers "same set?" with path halving;
:func:`components` gives the connected components of an undirected edge
list as boolean masks, ordered by their representatives (so that the
subtour cuts built from them come in a fixed order). The only union-find of the package: the
heuristic's fragments and the LP's subtour separation both use it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["DisjointSets", "components"]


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
        One mask per component, ordered by representative.

    Examples
    --------
    >>> masks = components(np.array([0, 3]), np.array([2, 1]), 4)
    >>> sorted(np.flatnonzero(c).tolist() for c in masks)
    [[0, 2], [1, 3]]
    """
    sets = DisjointSets(n)
    for i, j in zip(np.asarray(a).tolist(), np.asarray(b).tolist()):
        sets.union(i, j)
    roots = np.array([sets.find(i) for i in range(n)], dtype=np.int64)
    return [roots == r for r in np.unique(roots)]
