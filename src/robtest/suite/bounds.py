"""Proved bounds: what K trajectories can cover at most, and how many it takes to cover all.

Contract: every number here holds for *every* set of trajectories the
search options allow (each trajectory: an arc per move, no move twice, a
point at most ``max_visits`` times, the fixed ends kept), whatever their
cost; the quality threshold only lowers what can be reached, so the bounds
stay valid under it. The arguments, with v = ``max_visits`` and M = the most
moves one trajectory has (:attr:`Problem.max_moves
<robtest.solve.problem.Problem.max_moves>`: every point v times, and no more
moves than arcs):

- **moves** (segments): a trajectory covers at most one item per move, so K
  trajectories cover at most K M items. At a point p, each visit enters and
  leaves by at most one move each, so one trajectory covers at most
  ``cap(p) = 2 v`` segments at p, one less when p is the fixed start (the
  first visit is not entered) and one less when it is the fixed end (the
  last is not left), a closed loop's start keeping 2 v (it is left once and
  entered once more by the return, which is no visit). K trajectories then
  cover at most ``min(d(p), K cap(p))`` of the d(p) segments at p, and
  since a segment has two ends, at most half the sum over p of those. The
  weighted forms: the K M heaviest items; half the sum over p of its
  ``K cap(p)`` heaviest items; and K times the proved bound on one
  trajectory's cost, since an item's weight is at most the cost of any arc
  that covers it and distinct items are covered by distinct moves.
- **directed moves**: the same with separate ends: one trajectory leaves p
  at most v times (v - 1 when p is the fixed end of a path) and enters it
  at most v times (v - 1 at the fixed start), so the items out of p (into
  p) covered are at most ``min(d_out(p), K cap_out(p))`` (``d_in``), summed
  over p (each item has one tail and one head).
- **zones**: the segments bounds over the segments near a zone.
- **points**: a trajectory covers at most its distinct points, at most
  ``min(points, M + 1)``.
- **configurations**: a trajectory visits at most ``min(v points, M + 1)``
  nodes, and at most v nodes of one point p, so at most ``min(g(p), K v)``
  of p's g(p) configurations are covered.

**Count to cover a share f** (``--until-covered f``): at least
``need = ceil(f R)`` of the R reachable items must be covered, so at most
``R - need`` are left; the count is at least ``ceil(need / per)``, ``per``
the most items one trajectory covers (above); and at a point p at least
``d(p) - (R - need)`` of its items must be covered, at most ``cap(p)`` per
trajectory, so at least ``ceil((d(p) - R + need) / cap(p))`` trajectories
pass there (per direction for directed moves; for configurations per point
with v per trajectory). The lower bound is the largest of these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..solve.problem import Problem
from .coverage import Coverage

__all__ = ["CoverBound", "cover_bound", "count_lower_bound", "point_capacity"]


@dataclass(frozen=True)
class CoverBound:
    """What K trajectories can cover at most: ``items`` (a count) and ``weight``;
    ``items_by``/``weight_by`` name the argument that gave each: ``"reachable"``
    (every item), ``"length"`` (K times what one trajectory covers),
    ``"degrees"`` (the per-point argument) or ``"cost"`` (K times the bound
    on one trajectory's cost)."""

    items: int
    weight: float
    items_by: str
    weight_by: str


def point_capacity(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """``(cap_out, cap_in)`` ``(n_points,) int``: moves one trajectory can leave / enter each point by.

    Their sum is the segments one trajectory covers at a point at most.
    """
    v = problem.max_visits
    cap_out = np.full(problem.n_points, v, dtype=np.int64)
    cap_in = np.full(problem.n_points, v, dtype=np.int64)
    if not problem.closed:
        if problem.start is not None:
            cap_in[problem.start] -= 1
        if problem.end is not None:
            cap_out[problem.end] -= 1
    return cap_out, cap_in


def _per_trajectory(cover: Coverage, problem: Problem) -> int:
    """The most items one trajectory covers."""
    moves = problem.max_moves
    if cover.on_moves:
        return moves
    if cover.kind == "points":
        return min(problem.points_present, moves + 1)
    return min(problem.max_visits * problem.points_present, moves + 1)


def _top(weights: np.ndarray, count: int) -> float:
    """Sum of the ``count`` largest of ``weights``."""
    if count <= 0 or weights.size == 0:
        return 0.0
    if count >= weights.size:
        return float(np.sum(weights))
    return float(np.sum(np.sort(weights)[::-1][:count]))


def _directed_ends(cover: Coverage, n_points: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The items out of and into each point, for directed moves."""
    tails = [np.flatnonzero(cover.ends[:, 0] == p) for p in range(n_points)]
    heads = [np.flatnonzero(cover.ends[:, 1] == p) for p in range(n_points)]
    return tails, heads


def cover_bound(cover: Coverage, problem: Problem, k: int, single_bound: float | None = None) -> CoverBound:
    """At most how many items, and how much weight, ``k`` trajectories cover (see the module).

    Parameters
    ----------
    cover : Coverage
    problem : Problem
        The search's instance (visits, ends, arcs).
    k : int
        Number of trajectories.
    single_bound : float, optional
        A proved upper bound on one trajectory's cost (weighted coverages:
        ``k`` times it bounds the weight).

    Returns
    -------
    CoverBound

    Examples
    --------
    >>> import numpy as np
    >>> from robtest.graph.model import Graph
    >>> from robtest.solve.problem import search_problem
    >>> from robtest.solve.model import SearchOptions
    >>> from robtest.suite.coverage import coverage_of
    >>> c = np.where(np.eye(4, dtype=bool), np.nan, 1.0)
    >>> g = Graph(tuple("abcd"), np.zeros((4, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> b = cover_bound(coverage_of("moves", g), search_problem(g, SearchOptions()), 1)
    >>> b.items, b.items_by
    (3, 'length')
    """
    per = _per_trajectory(cover, problem)
    counts = {"reachable": cover.size, "length": k * per}
    weights = {"reachable": cover.total, "length": _top(cover.weights, k * per)}
    cap_out, cap_in = point_capacity(problem)
    if cover.kind in ("moves", "zones"):
        cap = cap_out + cap_in
        at = [len(items) for items in cover.point_items]
        counts["degrees"] = sum(min(d, k * int(c)) for d, c in zip(at, cap)) // 2
        weights["degrees"] = 0.5 * sum(_top(cover.weights[items], k * int(c))
                                      for items, c in zip(cover.point_items, cap))
    elif cover.directed:
        tails, heads = _directed_ends(cover, problem.n_points)
        out_count = sum(min(len(t), k * int(c)) for t, c in zip(tails, cap_out))
        in_count = sum(min(len(h), k * int(c)) for h, c in zip(heads, cap_in))
        counts["degrees"] = min(out_count, in_count)
        weights["degrees"] = min(sum(_top(cover.weights[t], k * int(c)) for t, c in zip(tails, cap_out)),
                                sum(_top(cover.weights[h], k * int(c)) for h, c in zip(heads, cap_in)))
    elif cover.kind == "configurations":
        v = problem.max_visits
        counts["degrees"] = sum(min(len(items), k * v) for items in cover.point_items)
        weights["degrees"] = float(counts["degrees"])
    if cover.weighted and single_bound is not None:
        weights["cost"] = k * max(float(single_bound), 0.0)
    items_by = min(counts, key=lambda key: counts[key])
    weight_by = min(weights, key=lambda key: weights[key])
    return CoverBound(int(counts[items_by]), float(weights[weight_by]), items_by, weight_by)


def count_lower_bound(cover: Coverage, problem: Problem, share: float = 1.0,
                      covered: np.ndarray | None = None) -> int | None:
    """At least how many trajectories cover ``share`` of the reachable items (see the module).

    Parameters
    ----------
    cover : Coverage
    problem : Problem
    share : float
        In (0, 1]: the share of the reachable items to cover.
    covered : (k,) bool, optional
        Items already covered: the bound is then on the trajectories still
        needed (they count towards the share and need no trajectory).

    Returns
    -------
    int or None
        0 when the share is already covered; None when no number of
        trajectories can cover it (items that only an arc into the fixed
        start, or out of the fixed end, of a loop-free path covers).
    """
    total = cover.size
    need = math.ceil(share * total - 1e-9)
    done = np.zeros(total, dtype=bool) if covered is None else np.asarray(covered, dtype=bool)
    left = need - int(done.sum())
    if left <= 0:
        return 0
    slack = total - need  # items that may stay uncovered
    best = math.ceil(left / max(_per_trajectory(cover, problem), 1))
    cap_out, cap_in = point_capacity(problem)
    open_items = ~done
    if cover.kind in ("moves", "zones"):
        groups = list(zip(cover.point_items, cap_out + cap_in))
    elif cover.directed:
        tails, heads = _directed_ends(cover, problem.n_points)
        groups = list(zip(tails, cap_out)) + list(zip(heads, cap_in))
    elif cover.kind == "configurations":
        v = problem.max_visits
        groups = [(items, v) for items in cover.point_items]
    else:
        groups = []
    for items, cap in groups:
        must = int(open_items[items].sum()) - slack
        if must > 0:
            if cap <= 0:
                return None
            best = max(best, math.ceil(must / int(cap)))
    return int(best)
