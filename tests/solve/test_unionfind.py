"""The one union-find, and components of edge lists and of dense matrices against
a breadth-first reference."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.solve.unionfind import DisjointSets, component_labels, matrix_components


def reference_components(edges, n):
    """Components by breadth-first search over an adjacency list."""
    near = [[] for _ in range(n)]
    for a, b in edges:
        near[a].append(b)
        near[b].append(a)
    seen, found = [False] * n, []
    for s in range(n):
        if seen[s]:
            continue
        seen[s], queue, part = True, [s], {s}
        while queue:
            u = queue.pop()
            for v in near[u]:
                if not seen[v]:
                    seen[v] = True
                    part.add(v)
                    queue.append(v)
        found.append(frozenset(part))
    return set(found)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.integers(1, 30).flatmap(
    lambda n: st.tuples(st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=40))
))
def test_components_match_breadth_first_search(case):
    n, edges = case
    a = np.array([e[0] for e in edges], dtype=np.int64)
    b = np.array([e[1] for e in edges], dtype=np.int64)
    adjacency = np.zeros((n, n), dtype=bool)
    adjacency[a, b] = True
    count, labels = component_labels(a, b, n)
    for masks in ([labels == k for k in range(count)], matrix_components(adjacency)):
        assert {frozenset(np.flatnonzero(m).tolist()) for m in masks} == reference_components(edges, n)
        assert sum(int(m.sum()) for m in masks) == n
        firsts = [int(np.flatnonzero(m)[0]) for m in masks]
        assert firsts == sorted(firsts)  # in the order of their smallest node


def test_union_says_whether_it_joined_two_sets():
    sets = DisjointSets(5)
    assert sets.union(0, 1) and sets.union(2, 3) and sets.union(1, 3)
    assert not sets.union(0, 2)
    assert len({sets.find(i) for i in range(5)}) == 2
