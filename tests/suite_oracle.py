"""Brute-force test suites, for tests only: the best K-set of trajectories by enumeration.

Every trajectory of a small graph is listed (:func:`oracle.enumerate_trajectories`),
its items computed here from the cost matrix alone (no code of robtest.suite):

- ``moves``: the unordered pairs of points its moves join (a move inside one
  point joins none), each weighing its cheapest arc between the two points,
  either way;
- ``directed-moves``: the ordered pairs, each weighing its cheapest arc that way;
- ``points``: its points; ``configurations``: its nodes (weight 1).

Trajectories costing less than the threshold are dropped; among those left,
item sets that another one contains are dropped too (a suite never needs
them), and the best union of at most K of the rest is found by trying every
combination.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from oracle import enumerate_trajectories


def item_weights(cost: np.ndarray, kind: str, groups=None) -> dict:
    """Item -> weight for every item some arc reaches."""
    m = cost.shape[0]
    point = list(range(m)) if groups is None else [int(g) for g in groups]
    weights: dict = {}
    for i in range(m):
        for j in range(m):
            if i == j or not math.isfinite(cost[i, j]):
                continue
            if kind in ("points", "configurations"):
                for node in (i, j):
                    weights[point[node] if kind == "points" else node] = 1.0
                continue
            if point[i] == point[j]:
                continue
            key = (point[i], point[j]) if kind == "directed-moves" else frozenset((point[i], point[j]))
            weights[key] = min(weights.get(key, math.inf), float(cost[i, j]))
    return weights


def items_of(path, kind: str, groups=None) -> frozenset:
    """The items ``path`` (node indices) covers."""
    point = (lambda k: k) if groups is None else (lambda k: int(groups[k]))
    if kind == "points":
        return frozenset(point(k) for k in path)
    if kind == "configurations":
        return frozenset(path)
    out = set()
    for a, b in zip(path, path[1:]):
        if point(a) == point(b):
            continue
        out.add((point(a), point(b)) if kind == "directed-moves" else frozenset((point(a), point(b))))
    return frozenset(out)


def best_suite(cost: np.ndarray, k: int, kind: str = "moves", threshold: float = 0.0, start=None,
               end=None, max_visits: int = 1, groups=None) -> tuple[float, int, list]:
    """``(best weight, its item count, the paths)`` over every set of at most ``k`` trajectories
    costing at least ``threshold`` each."""
    weights = item_weights(cost, kind, groups)
    sets: dict[frozenset, tuple] = {}
    for path, c in enumerate_trajectories(cost, start, end, max_visits, groups):
        if c >= threshold:
            items = items_of(path, kind, groups)
            sets.setdefault(items, path)
    keys = sorted(sets, key=len, reverse=True)
    kept = [s for i, s in enumerate(keys) if not any(s < other for other in keys[:i] if len(other) > len(s))]
    best = (0.0, 0, [])
    for r in range(1, k + 1):
        for combo in itertools.combinations(kept, r):
            union = frozenset().union(*combo)
            value = math.fsum(weights[item] for item in union)
            if value > best[0] + 1e-9:
                best = (value, len(union), [sets[s] for s in combo])
        if len(kept) <= r:
            break
    return best


def best_count(cost: np.ndarray, kind: str = "moves", threshold: float = 0.0, start=None, end=None,
               max_visits: int = 1, groups=None, share: float = 1.0, most: int = 8) -> int | None:
    """The fewest trajectories covering ``share`` of the reachable items (None: not within ``most``)."""
    weights = item_weights(cost, kind, groups)
    need = math.ceil(share * len(weights) - 1e-9)
    sets = set()
    for path, c in enumerate_trajectories(cost, start, end, max_visits, groups):
        if c >= threshold:
            sets.add(items_of(path, kind, groups))
    keys = sorted(sets, key=len, reverse=True)
    kept = [s for i, s in enumerate(keys) if not any(s < other for other in keys[:i] if len(other) > len(s))]
    if need == 0:
        return 0
    for r in range(1, most + 1):
        if _covers(kept, need, r):
            return r
    return None


def _covers(sets: list, need: int, r: int) -> bool:
    """Whether some ``r`` of ``sets`` cover at least ``need`` items together: every combination
    tried in order, skipping those whose best possible additions cannot reach ``need``."""

    def search(first: int, union: frozenset, left: int) -> bool:
        if len(union) >= need:
            return True
        if left == 0:
            return False
        gains = [len(s - union) for s in sets[first:]]
        if not gains or len(union) + sum(sorted(gains, reverse=True)[:left]) < need:
            return False
        return any(search(i + 1, union | sets[i], left - 1)
                   for i in range(first, len(sets)) if gains[i - first] > 0)

    return search(0, frozenset(), r)
