"""Or-opt local search and iterated local search on a tour through a depot.

Contract: :func:`or_opt` and :func:`iterated_local_search` take a tour
``(k + 2,) int`` ``[depot, v1, ..., vk, depot]`` over the weights ``w``
``(N, N) float`` of :meth:`Problem.weights
<robtest.solve.problem.Problem.weights>` (``-inf`` where there is no arc;
the depot's arcs say where a path may begin and end) and return a tour of
the same nodes in another order whose value (the sum of its arcs) is at
least the start's; they never use a missing arc, never add or drop a node
(so a point placed once stays placed once), and stop at a deadline, a work
budget (counted in move evaluations, for deterministic runs) or a stop
request. Closed loops use the same tours, the depot standing for the
start's node.

Moves, each found from neighbour lists (every node's best arcs, or the
caller's candidates) and taken at its first improvement, with
"don't-look bits" (a queue of the nodes whose surroundings changed):

- 2-opt (when ``w`` is symmetric, depot included): two arcs out, the path
  between them reversed (the shorter side of the cycle);
- or-opt: a stretch of 1-3 nodes moved next to one of its end's best
  neighbours, in either orientation (a reversed stretch is priced with its
  own inner arcs, so asymmetric costs are fine);
- or-3opt (segment exchange): two adjacent stretches of any length swap
  places, which keeps every arc's direction (valid for asymmetric costs).

:func:`iterated_local_search` repeats a local double-bridge kick (two
adjacent stretches of up to :data:`KICK_SPAN` nodes swapped at a random
place) followed by or-opt from the kick's end points, and keeps the result
when it is no worse: the usual way past a local optimum of large TSPs.
Its random numbers come from ``seed`` only.
"""

from __future__ import annotations

import random
import time
from collections import deque

import numpy as np

from ..tolerances import MIN_GAIN
from .stopping import requested

__all__ = ["or_opt", "iterated_local_search", "neighbour_lists", "KICK_SPAN", "NEIGHBOURS"]

#: Length of the neighbour lists.
NEIGHBOURS = 10

#: Longest stretch a kick moves.
KICK_SPAN = 30

#: Move evaluations between two looks at the clock and the stop event.
_CHECK_EVERY = 2048


def neighbour_lists(w: np.ndarray, k: int = NEIGHBOURS, score: np.ndarray | None = None):
    """The ``k`` best successors and predecessors of every node, best first.

    Parameters
    ----------
    w : (N, N) float
        Arc values, ``-inf`` where there is no arc.
    k : int
        List length (at most ``N - 1``).
    score : (N, N) float, optional
        What "best" means (an LP's reduced costs, say); ``w`` by default.
        Arcs missing from ``w`` are never listed.

    Returns
    -------
    (succ, pred) : list of list of int
        ``succ[i]``: nodes j with the best ``i -> j``; ``pred[i]``: nodes j
        with the best ``j -> i``.
    """
    n = w.shape[0]
    k = max(min(k, n - 1), 1)
    s = np.where(np.isfinite(w), w if score is None else score, -np.inf)
    np.fill_diagonal(s, -np.inf)
    out = []
    for m in (s, s.T):
        top = np.argpartition(-m, k - 1, axis=1)[:, :k]
        vals = np.take_along_axis(m, top, axis=1)
        order = np.argsort(-vals, axis=1, kind="stable")
        top = np.take_along_axis(top, order, axis=1)
        vals = np.take_along_axis(vals, order, axis=1)
        out.append([[int(j) for j, v in zip(row, vrow) if v > -np.inf] for row, vrow in
                    zip(top.tolist(), vals.tolist())])
    return out[0], out[1]


class _Cycle:
    """A tour as a cycle: ``t`` the nodes in order, ``pos`` the index of each
    node (-1 when absent), ``value`` the sum of its arcs; ``w`` read through a
    2-D memoryview (Python floats, fast scalar access)."""

    def __init__(self, w: np.ndarray, tour: np.ndarray):
        self.n = w.shape[0]
        self.W = np.ascontiguousarray(w).data
        self.t = [int(v) for v in tour[:-1]]
        self.pos = [-1] * self.n
        for i, v in enumerate(self.t):
            self.pos[v] = i
        self.value = float(w[tour[:-1], tour[1:]].sum())

    def tour(self, depot: int) -> np.ndarray:
        t, k = self.t, self.pos[depot]
        return np.array(t[k:] + t[:k] + [depot], dtype=np.int64)

    def succ(self, v: int) -> int:
        i = self.pos[v] + 1
        return self.t[i if i < len(self.t) else 0]

    def pred(self, v: int) -> int:
        return self.t[self.pos[v] - 1]

    def reverse(self, i: int, j: int) -> None:
        """Reverse the stretch from index i forward to index j (cyclic); the
        shorter side of the cycle is turned (the same tour when symmetric)."""
        t, pos, L = self.t, self.pos, len(self.t)
        span = (j - i) % L + 1
        if 2 * span > L:
            i, j, span = (j + 1) % L, (i - 1) % L, L - span
        if i <= j:
            t[i : j + 1] = t[i : j + 1][::-1]
            for k in range(i, j + 1):
                pos[t[k]] = k
            return
        for _ in range(span // 2):
            a, b = t[i], t[j]
            t[i], t[j] = b, a
            pos[b], pos[a] = i, j
            i = i + 1 if i + 1 < L else 0
            j = j - 1 if j > 0 else L - 1

    def rotate_to(self, v: int) -> None:
        """Rotate the list so that node v is at index 0 (same cycle)."""
        k = self.pos[v]
        if k:
            t = self.t = self.t[k:] + self.t[:k]
            for i, u in enumerate(t):
                self.pos[u] = i

    def move(self, first: int, last: int, after: int, flip: bool) -> None:
        """Move the stretch t[first..last] (indices, first <= last) to just
        after node ``after`` (not in the stretch), reversed when ``flip``."""
        t, pos = self.t, self.pos
        stretch = t[first : last + 1]
        if flip:
            stretch.reverse()
        size = last - first + 1
        p = pos[after]
        k = p + 1 if p < first else p - size + 1
        rest = t[:first] + t[last + 1 :]
        t = self.t = rest[:k] + stretch + rest[k:]
        for i in range(min(first, k), max(last, k + size - 1) + 1):
            pos[t[i]] = i

    def unwrap(self, head: int, tail: int) -> tuple[int, int]:
        """Indices of the stretch head .. tail (tour order), rotating the list
        first if the stretch runs past its end."""
        first, last = self.pos[head], self.pos[tail]
        if first > last:
            self.rotate_to(head)
            first, last = 0, self.pos[tail]
        return first, last


class _Budget:
    """Deadline, evaluation budget and stop event, looked at every few evaluations."""

    def __init__(self, deadline, max_evals, stop):
        self.deadline, self.max_evals, self.stop = deadline, max_evals, stop
        self.evals = 0
        self.next_check = _CHECK_EVERY
        self.over = False

    def spend(self, k: int) -> bool:
        """Count ``k`` evaluations; True once the budget is spent."""
        self.evals += k
        if self.evals >= self.next_check:
            self.next_check = self.evals + _CHECK_EVERY
            if (self.deadline is not None and time.perf_counter() > self.deadline) or requested(self.stop):
                self.over = True
        if self.max_evals is not None and self.evals >= self.max_evals:
            self.over = True
        return self.over


def or_opt(
    w: np.ndarray,
    tour: np.ndarray,
    neighbours=None,
    deadline: float | None = None,
    max_evals: int | None = None,
    stop=None,
    counts: dict | None = None,
) -> np.ndarray:
    """Improve ``tour`` by 2-opt, or-opt and or-3opt moves until none improves.

    Parameters
    ----------
    w : (N, N) float
        Arc values with the depot; ``-inf`` where there is no arc.
    tour : (k + 2,) int
        ``[depot, ..., depot]``; every arc of it finite.
    neighbours : (succ, pred), optional
        Candidate lists (:func:`neighbour_lists`); built from ``w`` if None.
    deadline, max_evals, stop
        When to stop (``time.perf_counter()`` value, move evaluations,
        event); the best tour so far is returned.
    counts : dict, optional
        ``"evals"`` is increased by the move evaluations made.

    Returns
    -------
    (k + 2,) int
        A tour of the same nodes, value at least the start's.

    Examples
    --------
    >>> w = np.array([[-np.inf, 1, 9, 0], [1, -np.inf, 2, 0], [9, 2, -np.inf, 0], [0, 0, 0, -np.inf]])
    >>> or_opt(w, np.array([3, 0, 1, 2, 3])).tolist()  # 1 + 2 -> 9 + 2
    [3, 0, 2, 1, 3]
    """
    if tour.size <= 3:
        return tour
    depot = int(tour[0])
    neighbours = neighbours or neighbour_lists(w)
    cyc = _Cycle(w, tour)
    budget = _Budget(deadline, max_evals, stop)
    _descend(cyc, neighbours, _symmetric(w), budget, cyc.t)
    if counts is not None:
        counts["evals"] = counts.get("evals", 0) + budget.evals
    return cyc.tour(depot)


def iterated_local_search(
    w: np.ndarray,
    tour: np.ndarray,
    neighbours=None,
    deadline: float | None = None,
    max_evals: int | None = None,
    stop=None,
    seed: int = 0,
    counts: dict | None = None,
) -> np.ndarray:
    """:func:`or_opt`, then kicks and or-opt repairs while the budget lasts.

    Parameters are those of :func:`or_opt`, with ``seed`` for the kicks'
    random places; ``counts`` also receives ``"kicks"`` and ``"kept"``.

    Returns
    -------
    (k + 2,) int
        The best tour found (never worse than ``tour``).
    """
    if tour.size <= 5:
        return or_opt(w, tour, neighbours, deadline, max_evals, stop, counts)
    depot = int(tour[0])
    neighbours = neighbours or neighbour_lists(w)
    symmetric = _symmetric(w)
    cyc = _Cycle(w, tour)
    budget = _Budget(deadline, max_evals, stop)
    _descend(cyc, neighbours, symmetric, budget, cyc.t)
    rng = random.Random(seed)
    kicks = kept = 0
    W = cyc.W
    while not budget.over:
        L = len(cyc.t)
        if L < 8:
            break
        saved_t, saved_pos, saved_value = cyc.t[:], cyc.pos[:], cyc.value
        # a double bridge: stretches B = t[i+1..i+j] and C = t[i+j+1..i+k] swap places
        span = min(KICK_SPAN, (L - 3) // 2)
        j = rng.randint(1, span)
        k = j + rng.randint(1, span)
        i = rng.randrange(L - k - 1)
        t = cyc.t
        a, b1, bj, c1, ck, d = t[i], t[i + 1], t[i + j], t[i + j + 1], t[i + k], t[i + k + 1]
        delta = W[a, c1] + W[ck, b1] + W[bj, d] - W[a, b1] - W[bj, c1] - W[ck, d]
        kicks += 1
        if delta == -np.inf:
            budget.spend(1)
            continue  # it would use a missing arc
        cyc.move(i + 1, i + j, ck, False)
        cyc.value += delta
        _descend(cyc, neighbours, symmetric, budget, [a, b1, bj, c1, ck, d])
        if cyc.value >= saved_value - MIN_GAIN:
            kept += cyc.value > saved_value + MIN_GAIN
        else:
            cyc.t, cyc.pos, cyc.value = saved_t, saved_pos, saved_value
    if counts is not None:
        counts["evals"] = counts.get("evals", 0) + budget.evals
        counts["kicks"] = counts.get("kicks", 0) + kicks
        counts["kept"] = counts.get("kept", 0) + kept
    return cyc.tour(depot)


def _symmetric(w: np.ndarray) -> bool:
    return bool(np.array_equal(w, w.T))


def _descend(cyc: _Cycle, neighbours, symmetric: bool, budget: _Budget, active) -> None:
    """First-improvement descent from the nodes ``active``, with don't-look
    bits: a node is looked at again only once an arc at it changed."""
    succ_of, pred_of = neighbours
    pos = cyc.pos
    queue = deque(v for v in active if pos[v] >= 0)
    queued = [False] * cyc.n
    for v in queue:
        queued[v] = True
    eps = MIN_GAIN
    while queue and not budget.over:
        a = queue.popleft()
        queued[a] = False
        if pos[a] < 0:
            continue
        touched = _improve_at(cyc, a, succ_of, pred_of, symmetric, budget, eps)
        if touched:
            for v in touched:
                if not queued[v]:
                    queued[v] = True
                    queue.append(v)
            if not queued[a]:
                queued[a] = True
                queue.append(a)


def _improve_at(cyc: _Cycle, a: int, succ_of, pred_of, symmetric: bool, budget: _Budget, eps: float):
    """Take the first improving move found around node ``a``; the nodes whose
    arcs changed, or None."""
    W, t, pos = cyc.W, cyc.t, cyc.pos
    L = len(t)
    pa = pos[a]
    a_next = t[pa + 1 if pa + 1 < L else 0]
    a_prev = t[pa - 1]
    evals = 0
    # 2-opt, symmetric only: out (a, a_next) and (c, c_next), in (a, c), (a_next, c_next)
    if symmetric and L >= 4:
        for forward in (True, False):
            b = a_next if forward else a_prev
            wab = W[a, b]
            for c in succ_of[a]:
                evals += 1
                g1 = W[a, c] - wab
                if g1 <= eps:
                    break
                pc = pos[c]
                if pc < 0 or c == b:
                    continue
                d = t[pc + 1 if pc + 1 < L else 0] if forward else t[pc - 1]
                if d == a:
                    continue
                delta = g1 + W[b, d] - W[c, d]
                if delta > eps:
                    if forward:
                        cyc.reverse(pos[b], pc)  # b .. c turned: a -> c ... b -> d
                    else:
                        cyc.reverse(pc, pos[b])  # c .. b turned: d -> b ... c -> a
                    cyc.value += delta
                    budget.spend(evals)
                    return (a, b, c, d)
    # or-opt: the stretch s1..s2 (1-3 nodes from a, either way along the tour)
    for forward in (True, False):
        s = [a]
        for size in (1, 2, 3):
            if size > 1:
                last = s[-1]
                pl = pos[last]
                nxt = t[pl + 1 if pl + 1 < L else 0] if forward else t[pl - 1]
                s.append(nxt)
            if L - size < 3:
                break
            if size == 1 and not forward:
                continue  # the same stretch as forward
            found = _or_move(cyc, s, forward, succ_of, pred_of, eps)
            evals += found[0]
            if found[1] is not None:
                budget.spend(evals)
                return found[1]
    # or-3opt: stretches a_next..x and x_next..y swap, (a, a_next) out
    found = _segment_exchange(cyc, a, succ_of, pred_of, eps)
    evals += found[0]
    budget.spend(evals)
    return found[1]


def _or_move(cyc: _Cycle, s: list, forward: bool, succ_of, pred_of, eps: float):
    """Move the stretch ``s`` (in tour order when ``forward``, else against it)
    between two tour neighbours c -> d, either way round, with c -> first one
    of first's best incoming arcs or last -> d one of last's best outgoing
    ones (first, last: the stretch's ends in its new order); the best such
    move is taken. Returns (evaluations, touched nodes or None)."""
    W, t, pos = cyc.W, cyc.t, cyc.pos
    L = len(t)
    head, tail = (s[0], s[-1]) if forward else (s[-1], s[0])  # tour order
    p = t[pos[head] - 1]
    pt = pos[tail]
    nx = t[pt + 1 if pt + 1 < L else 0]
    inside = set(s)
    if p in inside or nx in inside:
        return 0, None
    inner_fwd = inner_rev = 0.0
    k = pos[head]
    for _ in range(len(s) - 1):
        u, v = t[k], t[k + 1 if k + 1 < L else 0]
        inner_fwd += W[u, v]
        inner_rev += W[v, u]
        k = k + 1 if k + 1 < L else 0
    w_pn = W[p, nx]
    removal = w_pn - W[p, head] - W[tail, nx]
    if removal == -np.inf:
        return 1, None
    out_head, out_tail = W[p, head], W[tail, nx]  # the arcs at head and tail now
    evals = 0
    best_gain, best = eps, None
    for flipped in (False, True):
        first, last = (tail, head) if flipped else (head, tail)
        extra = removal + (inner_rev - inner_fwd if flipped else 0.0)
        if extra == -np.inf:
            continue
        now_first = out_tail if flipped else out_head
        now_last = out_head if flipped else out_tail
        for c in pred_of[first]:
            evals += 1
            w_cf = W[c, first]
            if w_cf - now_first <= eps:
                break
            pc = pos[c]
            if pc < 0 or c in inside:
                continue
            d = nx if c == p else t[pc + 1 if pc + 1 < L else 0]
            gain = extra + w_cf + W[last, d] - (w_pn if c == p else W[c, d])
            if gain > best_gain:
                best_gain, best = gain, (c, d, flipped)
        for d in succ_of[last]:
            evals += 1
            w_ld = W[last, d]
            if w_ld - now_last <= eps:
                break
            pd = pos[d]
            if pd < 0 or d in inside:
                continue
            c = p if d == nx else t[pd - 1]
            gain = extra + W[c, first] + w_ld - (w_pn if c == p else W[c, d])
            if gain > best_gain:
                best_gain, best = gain, (c, d, flipped)
    if best is None:
        return evals, None
    c, d, flipped = best
    first, last = cyc.unwrap(head, tail)
    cyc.move(first, last, c, flipped)
    cyc.value += best_gain
    return evals, (p, nx, c, d, head, tail)


def _segment_exchange(cyc: _Cycle, a: int, succ_of, pred_of, eps: float):
    """Or-3opt: a -> b1 .. x -> c1 .. y -> e becomes a -> c1 .. y -> b1 .. x -> e,
    with a -> c1 one of a's best arcs and y -> b1 one of b1's best incoming
    arcs; (evaluations, touched nodes or None)."""
    W, t, pos = cyc.W, cyc.t, cyc.pos
    L = len(t)
    pa = pos[a]
    b1 = t[pa + 1 if pa + 1 < L else 0]
    wab = W[a, b1]
    evals = 0
    for c1 in succ_of[a]:
        evals += 1
        g1 = W[a, c1] - wab
        if g1 <= eps:
            break
        pc = pos[c1]
        if pc < 0 or c1 == b1:
            continue
        x = t[pc - 1]  # the first stretch is b1 .. x
        g2 = g1 - W[x, c1]
        off_c = (pc - pa) % L
        for y in pred_of[b1]:
            evals += 1
            py = pos[y]
            if py < 0 or (py - pa) % L < off_c:
                continue  # y must lie in c1 .. (the node before a)
            e = t[py + 1 if py + 1 < L else 0]
            delta = g2 + W[y, b1] + W[x, e] - W[y, e]
            if delta > eps:
                first, last = cyc.unwrap(b1, x)
                cyc.move(first, last, y, False)
                cyc.value += delta
                return evals, (a, b1, x, c1, y, e)
    return evals, None
