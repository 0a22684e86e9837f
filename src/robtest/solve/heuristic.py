"""A fast maximum-cost loop-free path: greedy insertion, then local search.

Contract: :func:`heuristic_path` returns a loop-free path (each point at most
once, in one of its nodes) that uses only arcs of the graph and respects a
fixed start and end; it never claims optimality and proves no bound. It is
the hint given to CP-SAT and the answer when the time contract runs out
before CP-SAT finds anything better. It ignores ``min_cost`` (it maximises
the cost anyway) and ``max_visits`` (a loop-free path is a valid trajectory
for every K >= 1).

The path is handled as a cycle through a virtual *depot* node ``n``
(:meth:`Problem.weights <robtest.solve.problem.Problem.weights>`): the arcs
depot -> i and i -> depot cost 0 where i may start / end the path and are
missing otherwise, so fixed ends need no special case in any move. Missing
arcs are ``-inf``; prefix sums count them separately so that a move
touching one is never taken. When points have several nodes, a point is on
the path through at most one of them: insertion and fragments skip the
other nodes of a point already placed, and one more move switches a
placed point to another of its nodes. A closed loop (``start == end``)
is a cycle through one node of the start: the depot takes that node's arcs
and the start's nodes are kept out of the rest; each start node is tried
in turn (best two-move loop first, then those with only longer loops,
seeded with the fewest moves out and back), the time shared between them.
"""

from __future__ import annotations

import time

import numpy as np

from ..tolerances import MIN_GAIN
from .problem import Problem
from .stopping import requested
from .improve import iterated_local_search, neighbour_lists, or_opt
from .unionfind import DisjointSets

__all__ = ["heuristic_path", "PathImprover"]


#: Length of the neighbour lists of 2-opt and or-opt.
_NEIGHBOURS = 24


def heuristic_path(
    problem: Problem,
    deadline: float | None = None,
    guide: np.ndarray | None = None,
    max_steps: int | None = None,
    stop=None,
    counts: dict | None = None,
    improver: "PathImprover | None" = None,
) -> tuple[int, ...]:
    """A good loop-free path of high cost, found greedily then improved.

    Parameters
    ----------
    problem : Problem
        The cleaned instance (``start == end``: a closed loop).
    deadline : float, optional
        ``time.perf_counter()`` value after which local search stops.
    guide : (m, m) float, optional
        Arc weights in [0, 1] (an LP solution): the arcs above one half are
        chained into fragments first, and whole fragments are inserted.
    max_steps : int, optional
        At most this many local-search moves are tried (a budget that does
        not depend on the machine's speed, for deterministic runs).
    stop : threading.Event, optional
        When set, insertion and local search stop and the path built so
        far is returned.
    counts : dict, optional
        Receives ``"steps"``: the local-search moves tried.
    improver : PathImprover, optional
        Of the same problem: its weights and neighbour lists are used, and
        built there once for every later call (2.7 s at 5,000 points).

    Returns
    -------
    tuple of int
        The path's nodes in order (a closed loop's first node again at its
        end); empty when none was found (``end`` unreachable from ``start``,
        or reachable only through a point twice; no loop through the start).

    Examples
    --------
    >>> from robtest.graph.model import Graph
    >>> from robtest.solve.problem import search_problem
    >>> from robtest.solve.model import SearchOptions
    >>> c = np.array([[np.nan, 1.0, 5.0], [1.0, np.nan, 2.0], [5.0, 2.0, np.nan]])
    >>> g = Graph(("a", "b", "c"), np.zeros((3, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> heuristic_path(search_problem(g, SearchOptions()))
    (0, 2, 1)
    """
    n = problem.m
    if n == 0:
        return ()
    counts = {} if counts is None else counts
    counts["steps"] = 0
    if problem.closed:
        return _closed_loop(problem, deadline, guide, max_steps, stop, counts)
    start, end = problem.start, problem.end
    w = problem.weights() if improver is None else improver.weights()[0]
    # The depot is a point of its own.
    groups = np.append(problem.groups, problem.n_points)
    seed = _seed_path(w, groups, problem)
    if seed is None:
        return ()
    chain = None
    if guide is not None:
        free_ends = start is None and end is None
        chain = _fragments(w, groups, guide, [] if free_ends else seed, problem.symmetric)
        if free_ends:
            seed = _longest_fragment(chain, n) or seed
    tour = _insert_greedily(w, groups, seed, chain, None if max_steps is not None else deadline, stop)
    late = deadline is not None and time.perf_counter() > deadline  # no local search: no lists
    lists = {} if improver is None or late else {"lists": improver.weights()[1], "best": improver.best_arcs()}
    tour = _local_search(w, groups, tour, deadline, max_steps, problem.grouped, stop, counts, **lists)
    return tuple(int(v) for v in tour[1:-1])


def _closed_loop(problem: Problem, deadline, guide, max_steps, stop, counts) -> tuple[int, ...]:
    """The best loop found through each node of the start, in turn."""
    n = problem.m
    groups = np.append(problem.groups, problem.n_points)
    homes = np.flatnonzero(problem.start_nodes)
    loops = [_loop_weights(problem, int(h)) for h in homes]
    two = np.array([np.max(lw[n, :n] + lw[:n, n]) for lw in loops])  # best two-move loop
    seeds = {}
    for k, lw in enumerate(loops):
        if np.isfinite(two[k]):
            seeds[k] = [n, int(np.argmax(lw[n, :n] + lw[:n, n])), n]
            continue
        # no loop of two moves: the fewest moves out and back, if any
        hops = _fewest_hops(np.isfinite(lw[:n, :n]), np.flatnonzero(np.isfinite(lw[n, :n])),
                            np.isfinite(lw[:n, n]))
        if hops is not None and np.unique(groups[hops]).size == len(hops):
            seeds[k] = [n, *hops, n]
    order = sorted(seeds, key=lambda k: (-two[k], k))
    best, best_cost = (), -np.inf
    for turn, k in enumerate(order):
        if best and requested(stop):
            break
        w = loops[k]
        seed = seeds[k]
        chain = None if guide is None else _fragments(w, groups, guide, seed, problem.symmetric)
        steps = None if max_steps is None else max(max_steps // len(order), 1)
        until = deadline
        if deadline is not None:
            until = time.perf_counter() + (deadline - time.perf_counter()) / (len(order) - turn)
        tour = _insert_greedily(w, groups, seed, chain, None if steps is not None else until, stop)
        tour = _local_search(w, groups, tour, until, steps, problem.grouped, stop, counts)
        value = _tour_cost(w, tour)
        if value > best_cost:
            home = int(homes[k])
            best, best_cost = (home, *(int(v) for v in tour[1:-1]), home), value
    return best


def _loop_weights(problem: Problem, home: int) -> np.ndarray:
    """``(m + 1, m + 1) float``: the weights of loops through node ``home``, the
    depot standing for it (its arcs out and back); the start's nodes are
    kept out of the rest."""
    n = problem.m
    w = np.full((n + 1, n + 1), -np.inf)
    w[:n, :n] = np.where(problem.arcs, problem.cost, -np.inf)
    homes = np.flatnonzero(problem.start_nodes)
    w[n, :n] = np.where(problem.arcs[home], problem.cost[home], -np.inf)
    w[:n, n] = np.where(problem.arcs[:, home], problem.cost[:, home], -np.inf)
    w[homes, :] = -np.inf
    w[:, homes] = -np.inf
    w[n, homes] = w[homes, n] = -np.inf
    return w


class PathImprover:
    """Improves trajectories of one problem: iterated or-opt local search
    (:func:`robtest.solve.improve.iterated_local_search`) and the whole-tour
    moves of the heuristic, with the weights and neighbour lists built once.

    Examples
    --------
    >>> from robtest.graph.model import Graph
    >>> from robtest.solve.problem import search_problem
    >>> from robtest.solve.model import SearchOptions
    >>> c = np.array([[np.nan, 1.0, 5.0], [1.0, np.nan, 2.0], [5.0, 2.0, np.nan]])
    >>> g = Graph(("a", "b", "c"), np.zeros((3, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> PathImprover(search_problem(g, SearchOptions())).improve((0, 1, 2), max_steps=100)
    (0, 2, 1)
    """

    def __init__(self, problem: Problem):
        self.problem = problem
        self.groups = np.append(problem.groups, problem.n_points)
        self._open = None
        self._loops: dict = {}
        self._best: tuple | None = None  # (home, (succ, pred)) of the whole-tour moves

    def weights(self, home: int | None = None):
        """``(w, (succ, pred))``: the weights of :meth:`Problem.weights` (open
        paths) or of loops through node ``home``, and their neighbour lists."""
        if home is None:
            if self._open is None:
                w = self.problem.weights()
                self._open = (w, neighbour_lists(w))
            return self._open
        if home not in self._loops:
            w = _loop_weights(self.problem, home)
            self._loops = {home: (w, neighbour_lists(w))}  # one loop's weights at a time
        return self._loops[home]

    def best_arcs(self, home: int | None = None):
        """:func:`_best_arcs` of :meth:`weights` (0.2-0.8 s at 2,000 points:
        once, not at every call)."""
        if self._best is None or self._best[0] != home:
            self._best = (home, _best_arcs(self.weights(home)[0]))
        return self._best[1]

    def improve(self, path, deadline: float | None = None, max_steps: int | None = None,
                stop=None, seed: int = 0, counts: dict | None = None) -> tuple[int, ...]:
        """A trajectory of the same points, at least as costly as ``path``.

        Parameters
        ----------
        path : sequence of int
            A loop-free trajectory of the problem (a closed loop's first node
            again at its end).
        deadline, max_steps, stop
            As for :func:`heuristic_path`; kicks go on until one of them ends
            the search.
        seed : int
            Seeds the kicks' random places.
        counts : dict, optional
            Receives ``"steps"`` (as :func:`heuristic_path`).

        Returns
        -------
        tuple of int
        """
        problem = self.problem
        path = tuple(int(v) for v in path)
        if len(path) < 2:
            return path
        n = problem.m
        home = path[0] if problem.closed else None
        inner = path[1:-1] if problem.closed else path
        w, lists = self.weights(home)
        tour = np.array([n, *inner, n], dtype=np.int64)
        before = _tour_cost(w, tour)
        tour = _local_search(w, self.groups, tour, deadline, max_steps, problem.grouped, stop, counts,
                             kicks=True, seed=seed, lists=lists, best=self.best_arcs(home))
        if not _tour_cost(w, tour) > before:
            return path
        body = tuple(int(v) for v in tour[1:-1])
        return (home, *body, home) if problem.closed else body


def _seed_path(w: np.ndarray, groups: np.ndarray, problem: Problem) -> list[int] | None:
    """Depot-delimited initial tour ``[n, ..., n]``, or None when none was found."""
    n = w.shape[0] - 1
    start, end = problem.start, problem.end
    inner = w[:n, :n]
    if start is not None and end is not None and start != end:
        hops = _fewest_hops(np.isfinite(inner), np.flatnonzero(problem.start_nodes), problem.end_nodes)
        if hops is None or np.unique(groups[hops]).size < len(hops):
            return None
        return [n, *hops, n]
    if start is not None:
        return [n, _best_node(inner, groups, np.flatnonzero(problem.start_nodes)), n]
    if end is not None:
        return [n, _best_node(inner.T, groups, np.flatnonzero(problem.end_nodes)), n]
    between = np.where(groups[:n, None] != groups[None, :n], inner, -np.inf)
    if n == 1 or not np.isfinite(between).any():
        return [n, 0, n]
    i, j = np.unravel_index(int(np.argmax(between)), between.shape)
    return [n, int(i), int(j), n]


def _best_node(inner: np.ndarray, groups: np.ndarray, candidates: np.ndarray) -> int:
    """The candidate node with the most valuable arc to another point (the first
    candidate when there is one only, or none has an arc)."""
    if candidates.size == 1:
        return int(candidates[0])
    n = inner.shape[0]
    rows = np.where(groups[candidates, None] != groups[None, :n], inner[candidates], -np.inf)
    best = rows.max(axis=1)
    return int(candidates[int(np.argmax(best))]) if np.isfinite(best).any() else int(candidates[0])


def _fewest_hops(arcs: np.ndarray, sources: np.ndarray, targets: np.ndarray) -> list[int] | None:
    """Breadth-first path from one of ``sources`` to one of ``targets`` (``(n,) bool``)
    over ``(n, n) bool`` arcs."""
    n = arcs.shape[0]
    parent = np.full(n, -1)
    parent[sources] = sources
    frontier = [int(s) for s in sources]
    reached = np.flatnonzero(targets & (parent >= 0))
    while frontier and reached.size == 0:
        nxt = []
        for a in frontier:
            for b in np.flatnonzero(arcs[a] & (parent < 0)):
                parent[b] = a
                nxt.append(int(b))
        frontier = nxt
        reached = np.flatnonzero(targets & (parent >= 0))
    if reached.size == 0:
        return None
    path = [int(reached[0])]
    while parent[path[-1]] != path[-1]:
        path.append(int(parent[path[-1]]))
    return path[::-1]


def _fragments(
    w: np.ndarray, groups: np.ndarray, guide: np.ndarray, seed: list[int], symmetric: bool
) -> np.ndarray:
    """``(n + 1,) int`` successor inside a fragment (-1 at a fragment's tail).

    Arcs with guide value above one half are taken, best first, when they
    keep every node at most one successor and one predecessor, close no
    cycle, touch no point of the seed tour (which holds the fixed ends) and
    no point that another node already holds in a fragment.
    With symmetric costs the guide counts both directions of a pair (an LP
    may split a move half and half between them) and fragments are chains
    of undirected edges, read from one of their ends.
    """
    n = w.shape[0] - 1
    inner = w[:n, :n]
    value = guide + guide.T if symmetric else guide
    allowed = (value > 0.5) & np.isfinite(inner)
    if symmetric:
        allowed &= np.triu(np.ones((n, n), dtype=bool), 1)
    a, b = np.nonzero(allowed)
    order = np.lexsort((-inner[a, b], -value[a, b]))
    blocked = np.zeros(int(groups.max()) + 1, dtype=bool)
    blocked[groups[seed]] = True
    owner = np.full(blocked.size, -1)  # the node that holds each point in a fragment
    has_succ = np.zeros(n + 1, dtype=bool)
    has_pred = np.zeros(n + 1, dtype=bool)
    links: list[list[int]] = [[] for _ in range(n + 1)]
    chains = DisjointSets(n + 1)
    nxt = np.full(n + 1, -1)
    for k in order.tolist():
        i, j = int(a[k]), int(b[k])
        gi, gj = groups[i], groups[j]
        if blocked[gi] or blocked[gj] or gi == gj or owner[gi] not in (-1, i) or owner[gj] not in (-1, j):
            continue
        if symmetric and (len(links[i]) >= 2 or len(links[j]) >= 2):
            continue
        if not symmetric and (has_succ[i] or has_pred[j]):
            continue
        if not chains.union(i, j):
            continue  # it would close a cycle
        owner[gi], owner[gj] = i, j
        has_succ[i] = has_pred[j] = True
        links[i].append(j)
        links[j].append(i)
        nxt[i] = j
    if symmetric:
        nxt[:] = -1
        done = np.zeros(n + 1, dtype=bool)
        for first in range(n):
            if len(links[first]) != 1 or done[first]:
                continue
            prev, v = -1, first
            done[v] = True
            while True:
                onward = [u for u in links[v] if u != prev]
                if not onward:
                    break
                nxt[v] = onward[0]
                prev, v = v, onward[0]
                done[v] = True
    return nxt


def _longest_fragment(chain: np.ndarray, n: int) -> list[int] | None:
    """The depot-delimited tour made of the longest fragment, None without any."""
    heads = np.flatnonzero(chain[:n] >= 0)
    if heads.size == 0:
        return None
    has_pred = np.zeros(n + 1, dtype=bool)
    has_pred[chain[chain >= 0]] = True
    best: list[int] = []
    for h in heads[~has_pred[heads]].tolist():
        frag = [h]
        while chain[frag[-1]] >= 0:
            frag.append(int(chain[frag[-1]]))
        if len(frag) > len(best):
            best = frag
    return [n, *best, n]


def _insert_greedily(
    w: np.ndarray,
    groups: np.ndarray,
    tour: list[int],
    chain: np.ndarray | None = None,
    deadline: float | None = None,
    stop=None,
) -> np.ndarray:
    """Insert, one at a time, the node (or fragment) whose best insertion gains most.

    Each unvisited fragment (a single node without ``chain``) keeps its
    best insertion slots (:class:`_Slots`). Past ``deadline`` the rest go
    in at once (:func:`_place_rest`); once ``stop`` is set, the shorter
    path built so far is returned. A fragment holding a point already on
    the tour (through another node) is dead.
    """
    n = w.shape[0] - 1
    depot = n
    if chain is None:
        chain = np.full(n + 1, -1)
    nxt = np.full(n + 1, -1)
    for a, b in zip(tour[:-1], tour[1:]):
        nxt[a] = b
    in_tour = np.zeros(n + 1, dtype=bool)
    in_tour[tour] = True
    # Fragments: head -> tail and internal value; members follow chain.
    has_pred = np.zeros(n + 1, dtype=bool)
    has_pred[chain[chain >= 0]] = True
    tail = np.arange(n + 1)
    inner = np.zeros(n + 1)
    for h in np.flatnonzero((chain >= 0) & ~has_pred).tolist():
        v = h
        while chain[v] >= 0:
            inner[h] += w[v, chain[v]]
            v = int(chain[v])
        tail[h] = v
    is_head = ~has_pred
    is_head[depot] = False
    dead = np.zeros(n + 1, dtype=bool)
    grouped = np.unique(groups).size < n + 1
    if grouped:
        head_of = np.arange(n + 1)
        for h in np.flatnonzero(is_head).tolist():
            v = h
            while chain[v] >= 0:
                v = int(chain[v])
                head_of[v] = h
        placed = np.zeros(int(groups.max()) + 1, dtype=bool)
        placed[groups[tour]] = True
        dead[head_of[np.flatnonzero(placed[groups] & ~in_tour)]] = True
    active = is_head[:n] & ~in_tour[:n] & ~dead[:n]
    slots = _Slots(w, nxt, tail, inner)
    slots.fill(np.flatnonzero(active), np.array(tour[:-1]))
    inserted = 0
    gain = slots.best()
    while True:
        best = np.where(active, gain, -np.inf)
        h = int(np.argmax(best))
        if not np.isfinite(best[h]):
            break
        inserted += 1
        if inserted % 32 == 0:
            if requested(stop):
                break
            if deadline is not None and time.perf_counter() > deadline:
                _place_rest(nxt, chain, slots, gain, active, groups, placed if grouped else None)
                break
        a = slots.best_slot(h)
        b = int(nxt[a])
        t = int(tail[h])
        members = [h]
        while members[-1] != t:
            v = members[-1]
            nxt[v] = chain[v]
            members.append(int(chain[v]))
        in_tour[members] = True
        nxt[a], nxt[t] = h, b
        active[h] = False
        if grouped:
            placed[groups[in_tour]] = True
            dead[head_of[np.flatnonzero(placed[groups] & ~in_tour)]] = True
            active &= ~dead[:n]
        free = np.flatnonzero(active)
        if free.size == 0:
            break
        slots.replace(a, (a, *members))  # a -> h, the fragment's own arcs, t -> b
        gain = slots.best()
        empty = free[slots.exhausted(free, gain)]
        if empty.size:
            slots.fill(empty, _tour_order(nxt, depot)[:-1])
            gain = slots.best()
    return _tour_order(nxt, depot)


def _place_rest(nxt, chain, slots: "_Slots", gain, active, groups, placed) -> None:
    """Every live fragment left goes in, best listed gain first, after the
    listed slot that gains most as the tour now is.

    For a deadline that comes during the insertion: the lists are no longer
    kept (a slot that went stays listed, with its new successor; a new one
    is not), so this is O(n _SLOTS) where stopping would leave the points
    out (the whole insertion of 5,000 points takes 2.5 s). ``placed``
    (points on the tour) is None when every point has one node.
    """
    order = np.flatnonzero(active)
    for h in order[np.argsort(-gain[order], kind="stable")].tolist():
        members = [h]
        while chain[members[-1]] >= 0:
            members.append(int(chain[members[-1]]))
        if placed is not None and placed[groups[members]].any():
            continue
        t = members[-1]
        listed = slots.slot[:, h][slots.slot[:, h] >= 0]
        if not listed.size:
            continue
        now = slots.gains(listed, np.array([h]))[:, 0]  # each slot's successor as it now is
        if not np.isfinite(now.max()):
            continue
        s = int(listed[int(np.argmax(now))])
        for u, v in zip(members[:-1], members[1:]):
            nxt[u] = v
        nxt[s], nxt[t] = h, int(nxt[s])
        if placed is not None:
            placed[groups[members]] = True


#: Insertion slots each unvisited fragment keeps (:class:`_Slots`).
_SLOTS = 8


class _Slots:
    """Each unvisited fragment's best insertion slots.

    A slot is the tour arc after a node s. Inserting a fragment after s
    replaces that slot by new ones (s -> head, the fragment's own arcs,
    tail -> old successor) and leaves every other slot's gain as it was,
    so each fragment keeps its :data:`_SLOTS` best in ``gain``/``slot``
    (``(_SLOTS, n)``, in no order, ``-inf``/-1 where empty) and a
    ``floor`` that no slot outside its list exceeds: a slot that goes leaves the lists, a new one enters
    every list whose worst entry it beats (in its place), and only a
    fragment whose best entry falls below its floor is evaluated against
    the whole tour again. The best entry is then always the fragment's best
    slot (the same insertions as one best slot per fragment, each stale
    one evaluated against the whole tour), at O(n _SLOTS) per insertion
    instead of O(n x tour): in long paths most far points share the same
    best slot (beside the tour's shortest arc), so most went stale at each
    insertion (2,000 points: 18.9 s before, 0.44 s).
    """

    def __init__(self, w: np.ndarray, nxt: np.ndarray, tail: np.ndarray, inner: np.ndarray):
        self.w, self.nxt, self.tail, self.inner = w, nxt, tail, inner
        n = w.shape[0] - 1
        self.rows = np.arange(n)
        self.gain = np.full((_SLOTS, n), -np.inf)
        self.slot = np.full((_SLOTS, n), -1)
        self.floor = np.full(n, -np.inf)

    def gains(self, slots: np.ndarray, heads: np.ndarray) -> np.ndarray:
        """``(len(slots), len(heads))``: what inserting each fragment after each slot gains."""
        w, after, tail = self.w, self.nxt[slots], self.tail
        return (w[np.ix_(slots, heads)] + self.inner[heads][None, :]
                + w[np.ix_(tail[heads], after)].T - w[slots, after][:, None])

    def fill(self, heads: np.ndarray, slots: np.ndarray) -> None:
        """The lists of ``heads`` from every slot of the tour (``slots``)."""
        if heads.size == 0:
            return
        k = min(_SLOTS, slots.size)
        for part in np.array_split(heads, max(1, heads.size * slots.size // 4_000_000)):
            g = self.gains(slots, part)
            top = np.argpartition(-g, k - 1, axis=0)[:k] if slots.size > k else np.arange(k)[:, None]
            top = np.broadcast_to(top, (k, part.size))
            values = np.take_along_axis(g, top, axis=0)
            self.gain[:, part], self.slot[:, part] = -np.inf, -1
            self.gain[:k, part], self.slot[:k, part] = values, slots[top]
            # every slot left out gains at most the worst one kept
            self.floor[part] = values.min(axis=0) if slots.size > k else -np.inf

    def best(self) -> np.ndarray:
        """Each fragment's best gain."""
        return self.gain.max(axis=0)

    def best_slot(self, head: int) -> int:
        """The slot of ``head``'s best gain."""
        return int(self.slot[int(self.gain[:, head].argmax()), head])

    def replace(self, gone: int, new: tuple[int, ...]) -> None:
        """Slot ``gone`` is no more; slots ``new`` are."""
        out = self.slot == gone
        self.gain[out], self.slot[out] = -np.inf, -1
        w, rows = self.w, self.rows
        for s in new:
            after = self.nxt[s]
            g = w[s, rows] + self.inner[rows] + w[self.tail[rows], after] - w[s, after]
            last = self.gain.min(axis=0)
            self.floor = np.maximum(self.floor, np.minimum(g, last))
            enter = np.flatnonzero(g > last)
            worst = self.gain[:, enter].argmin(axis=0)
            self.gain[worst, enter], self.slot[worst, enter] = g[enter], s

    def exhausted(self, heads: np.ndarray, gain: np.ndarray) -> np.ndarray:
        """Which of ``heads`` (best gains ``gain``) may gain more from a slot
        outside their list than from any in it (none left, or only new ones
        below the floor)."""
        return gain[heads] < self.floor[heads]


def _tour_order(nxt: np.ndarray, depot: int) -> np.ndarray:
    order = [depot]
    v = int(nxt[depot])
    while v != depot:
        order.append(v)
        v = int(nxt[v])
    order.append(depot)
    return np.array(order)


def _tour_cost(w: np.ndarray, tour: np.ndarray) -> float:
    return float(w[tour[:-1], tour[1:]].sum())


def _local_search(
    w: np.ndarray,
    groups: np.ndarray,
    tour: np.ndarray,
    deadline: float | None,
    max_steps: int | None = None,
    grouped: bool = False,
    stop=None,
    counts: dict | None = None,
    kicks: bool = False,
    seed: int = 0,
    lists=None,
    best=None,
) -> np.ndarray:
    """Or-opt (:mod:`robtest.solve.improve`), then the whole-tour moves,
    in turn until neither improves.

    The whole-tour moves are numpy evaluations of every candidate at once:
    2-opt with asymmetric costs (prefix sums price a reversed stretch),
    or-opt, point insertion and removal and, with ``grouped`` (points of
    several nodes), switching placed points to other nodes of theirs; they
    only try moves that create at least one arc among the ``_NEIGHBOURS``
    most valuable arcs out of / into a node (the usual neighbour lists of
    TSP local search), so one round costs O(n k), not O(n^2). With
    ``kicks`` the or-opt phase is an iterated local search (kicks and
    repairs until the deadline or the budget). A step is one whole-tour
    move, or ``n`` or-opt evaluations (about the same work). ``lists`` and
    ``best`` (:func:`_best_arcs`) are built from ``w`` when not given.
    """
    if (deadline is not None and time.perf_counter() > deadline) or requested(stop):
        return tour  # no time for a move, nor for its lists (2.7 s at 5,000 points)
    n_nodes = w.shape[0]
    succ, pred = best if best is not None else _best_arcs(w)
    lists = lists or neighbour_lists(w)
    moves = (
        lambda w_, t_: _add_point(w_, groups, t_),
        lambda w_, t_: _two_opt(w_, t_, succ),
        lambda w_, t_: _or_opt(w_, t_, succ, pred),
        _drop_point,
    )
    if grouped:
        siblings = _Siblings(groups)
        moves += (lambda w_, t_: _switch_nodes(w_, t_, siblings),)
    step = 0

    def out_of_budget() -> bool:
        return ((deadline is not None and time.perf_counter() > deadline)
                or (max_steps is not None and step >= max_steps) or requested(stop))

    while not out_of_budget():
        spent: dict = {}
        evals = None if max_steps is None else (max_steps - step) * n_nodes
        search = iterated_local_search if kicks else or_opt
        extra = {"seed": seed + step} if kicks else {}
        tour = search(w, tour, lists, deadline, evals, stop, counts=spent, **extra)
        step += max(spent.get("evals", 0) // n_nodes, 1)
        idle = 0
        improved = False
        while idle < len(moves) and not out_of_budget():
            better = moves[step % len(moves)](w, tour)
            if better is None:
                idle += 1
            else:
                tour, idle, improved = better, 0, True
            step += 1
        if not improved:
            break
    if counts is not None:
        counts["steps"] = counts.get("steps", 0) + step
    return tour


def _best_arcs(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(N, k) int`` each: the ``_NEIGHBOURS`` best successors and
    predecessors of every node (in no order) of the whole-tour moves."""
    k = min(_NEIGHBOURS, w.shape[0] - 1)
    return np.argpartition(-w, k - 1, axis=1)[:, :k], np.argpartition(-w, k - 1, axis=0)[:k, :].T


def _prefix(w: np.ndarray, frm: np.ndarray, to: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Prefix sums of finite arc costs and of missing arcs along ``frm -> to``."""
    step = w[frm, to]
    missing = ~np.isfinite(step)
    s = np.concatenate(([0.0], np.cumsum(np.where(missing, 0.0, step))))
    m = np.concatenate(([0], np.cumsum(missing)))
    return s, m


def _positions(tour: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Index of each node in ``tour`` (-1 when absent); the depot is first in
    the first array and last in the second."""
    first = np.full(n_nodes, -1)
    first[tour[:-1]] = np.arange(tour.size - 1)
    last = first.copy()
    last[tour[-1]] = tour.size - 1
    return first, last


def _two_opt(w: np.ndarray, tour: np.ndarray, succ: np.ndarray) -> np.ndarray | None:
    """Reverse improving stretches tour[i..j] (1 <= i < j <= L), or None.

    Candidates: for each i, the j that make q[i-1] -> q[j] or q[i] -> q[j+1]
    one of the node's best arcs. Every i's best reversal is taken greedily by
    gain as long as their spans ``[i - 1, j + 1]`` do not overlap: a move only
    reads arcs inside its span, so the gains of disjoint moves add up and one
    evaluation pays for many moves.
    """
    q = tour
    length = q.size - 2
    if length < 2:
        return None
    first, last = _positions(q, w.shape[0])
    fwd, fwd_missing = _prefix(w, q[:-1], q[1:])
    rev, rev_missing = _prefix(w, q[1:], q[:-1])
    i = np.arange(1, length + 1)[:, None]
    j = np.concatenate((first[succ[q[i[:, 0] - 1]]], last[succ[q[i[:, 0]]]] - 1), axis=1)
    i = np.broadcast_to(i, j.shape)
    ok = (j > i) & (j <= length)
    i, j = i[ok], j[ok]
    if i.size == 0:
        return None
    delta = (
        w[q[i - 1], q[j]] + w[q[i], q[j + 1]] - w[q[i - 1], q[i]] - w[q[j], q[j + 1]]
        + (rev[j] - rev[i]) - (fwd[j] - fwd[i])
    )
    delta = np.where((rev_missing[j] - rev_missing[i] == 0) & np.isfinite(delta), delta, -np.inf)
    good = np.flatnonzero(delta > MIN_GAIN)
    if good.size == 0:
        return None
    out = q.copy()
    taken = np.zeros(q.size, dtype=bool)
    for m in good[np.argsort(-delta[good], kind="stable")]:
        a, b = int(i[m]), int(j[m])
        if taken[a - 1 : b + 2].any():
            continue
        taken[a - 1 : b + 2] = True
        out[a : b + 1] = q[a : b + 1][::-1]
    return out


def _or_opt(w: np.ndarray, tour: np.ndarray, succ: np.ndarray, pred: np.ndarray) -> np.ndarray | None:
    """Best move of a stretch of 1-3 points elsewhere (maybe reversed), or None.

    A stretch q[i..l] goes between q[k] and q[k+1]; candidates are the k
    that make one of the two new arcs one of its end node's best arcs.
    """
    q = tour
    length = q.size - 2
    first, last_pos = _positions(q, w.shape[0])
    fwd, _ = _prefix(w, q[:-1], q[1:])
    rev, rev_missing = _prefix(w, q[1:], q[:-1])
    best_gain, best_move = MIN_GAIN, None
    for size in (1, 2, 3):
        if size >= length:
            break
        i = np.arange(1, length - size + 2)
        l = i + size - 1
        removal = w[q[i - 1], q[l + 1]] - w[q[i - 1], q[i]] - w[q[l], q[l + 1]]
        inner_change = np.where(
            rev_missing[l] - rev_missing[i] == 0, (rev[l] - rev[i]) - (fwd[l] - fwd[i]), -np.inf
        )
        for flip in (False, True):
            head, tail = (q[l], q[i]) if flip else (q[i], q[l])
            k = np.concatenate((first[pred[head]], last_pos[succ[tail]] - 1), axis=1)
            ii = np.broadcast_to(np.arange(i.size)[:, None], k.shape)
            ok = (k >= 0) & (k <= length) & ((k < i[:, None] - 1) | (k > l[:, None]))
            r, k = ii[ok], k[ok]
            if r.size == 0:
                continue
            delta = (
                w[q[k], head[r]] + w[tail[r], q[k + 1]] - w[q[k], q[k + 1]] + removal[r]
                + (inner_change[r] if flip else 0.0)
            )
            delta = np.where(np.isfinite(delta), delta, -np.inf)
            f = int(np.argmax(delta))
            if delta[f] > best_gain:
                best_gain, best_move = float(delta[f]), (int(i[r[f]]), size, int(k[f]), flip)
    if best_move is None:
        return None
    start, size, slot, flip = best_move
    stretch = q[start : start + size]
    if flip:
        stretch = stretch[::-1]
    rest = np.concatenate((q[:start], q[start + size :]))
    at = slot + 1 if slot < start else slot + 1 - size
    return np.concatenate((rest[:at], stretch, rest[at:]))


def _add_point(w: np.ndarray, groups: np.ndarray, tour: np.ndarray) -> np.ndarray | None:
    """Best insertion of a node of a point not on the path, when it gains, or None."""
    placed = np.zeros(int(groups.max()) + 1, dtype=bool)
    placed[groups[tour]] = True
    free = np.flatnonzero(~placed[groups])
    if free.size == 0:
        return None
    a, b = tour[:-1], tour[1:]
    g = w[np.ix_(a, free)] + w[np.ix_(free, b)].T - w[a, b][:, None]
    g = np.where(np.isfinite(g), g, -np.inf)
    k = int(np.argmax(g))
    if not g.flat[k] > MIN_GAIN:
        return None
    slot, p = np.unravel_index(k, g.shape)
    return np.concatenate((tour[: slot + 1], [free[p]], tour[slot + 1 :]))


def _drop_point(w: np.ndarray, tour: np.ndarray) -> np.ndarray | None:
    """Best removal of a path point when the path gains by it (negative costs), or None."""
    if tour.size <= 3:
        return None
    i = np.arange(1, tour.size - 1)
    g = w[tour[i - 1], tour[i + 1]] - w[tour[i - 1], tour[i]] - w[tour[i], tour[i + 1]]
    g = np.where(np.isfinite(g), g, -np.inf)
    k = int(np.argmax(g))
    if not g[k] > MIN_GAIN:
        return None
    return np.delete(tour, i[k])


class _Siblings:
    """Every node's point-mates: the other nodes of its point (CSR layout)."""

    def __init__(self, groups: np.ndarray):
        self.groups = groups
        self.order = np.argsort(groups, kind="stable")
        self.first = np.searchsorted(groups[self.order], np.arange(int(groups.max()) + 2))

    def pairs(self, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(k,)`` index into ``nodes`` and ``(k,)`` sibling node, for every
        node of ``nodes`` and every other node of its point."""
        g = self.groups[nodes]
        lo, hi = self.first[g], self.first[g + 1]
        count = hi - lo
        which = np.repeat(np.arange(nodes.size), count)
        offset = np.arange(which.size) - np.repeat(np.cumsum(count) - count, count)
        other = self.order[np.repeat(lo, count) + offset]
        keep = other != nodes[which]
        return which[keep], other[keep]


def _switch_nodes(w: np.ndarray, tour: np.ndarray, siblings: _Siblings) -> np.ndarray | None:
    """Move placed points to other nodes of theirs where it gains, or None.

    Switching the node at position p only changes the arcs p - 1 -> p and
    p -> p + 1, so the best switches whose arcs do not overlap are all taken.
    """
    q = tour
    pos, other = siblings.pairs(q[1:-1])
    if pos.size == 0:
        return None
    p = pos + 1
    delta = w[q[p - 1], other] + w[other, q[p + 1]] - w[q[p - 1], q[p]] - w[q[p], q[p + 1]]
    delta = np.where(np.isfinite(delta), delta, -np.inf)
    good = np.flatnonzero(delta > MIN_GAIN)
    if good.size == 0:
        return None
    out = q.copy()
    taken = np.zeros(q.size, dtype=bool)  # arcs k -> k + 1 already changed
    for k in good[np.argsort(-delta[good], kind="stable")]:
        at = int(p[k])
        if taken[at - 1] or taken[at]:
            continue
        taken[at - 1] = taken[at] = True
        out[at] = other[k]
    return out
