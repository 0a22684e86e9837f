"""Large neighbourhood search with CP-SAT: most of a trajectory fixed, the rest re-optimized exactly.

Contract: :func:`relink` takes a tour ``[depot, ..., depot]`` over the
weights ``w`` ``(N, N) float`` of :meth:`Problem.weights
<robtest.solve.problem.Problem.weights>` (``-inf`` off the arcs) and a set
of *free* nodes; it removes the free nodes from the tour, which leaves
*chains* (the stretches between them, kept as they are, each either way
round when its reversed arcs exist), and asks CP-SAT for the best tour
that strings all the chains and any of the free nodes together (a free
node may also be left out, or replaced by another node of its point:
``groups`` say which nodes are one point, and a point is placed at most
once). It returns the new tour when it is better than the given one, else
None; the tour's nodes are the chains' nodes plus the free nodes used.
Every arc of the result is an arc of ``w`` (the model only has those).

Only the arcs ``allowed`` (``(N, N) bool``, e.g. every arc a better path
may use by the LP's reduced costs) between the free nodes and the chains'
ends enter the model, with the tour's own arcs always; the search is then
exact over the neighbourhood: no better tour that keeps the chains and uses
only those arcs is missed when CP-SAT proves its optimum.

:class:`Neighbourhoods` picks the free nodes: a random tour node and the
tour nodes most like it (similar arcs to a sample of nodes), or nearest to
it in the neighbour lists, or a window of consecutive tour nodes.
"""

from __future__ import annotations

import random
import time
import warnings

import numpy as np
from ortools.sat.python import cp_model

from ..tolerances import COST_SCALE, MIN_GAIN
from .stopping import call_watching, cp_solver

__all__ = ["relink", "Neighbourhoods"]


class Neighbourhoods:
    """Picks the nodes to set free, in three ways taken in turn.

    - *similar*: a random tour node and the tour nodes whose arcs to a fixed
      sample of :data:`_SAMPLE` nodes are closest to its own (mean absolute
      difference): nodes that could take each other's places (near points
      when costs are distances);
    - *linked*: a random tour node and its nearest tour nodes in the
      neighbour lists, breadth first;
    - *window*: a stretch of consecutive tour nodes.

    Parameters
    ----------
    w : (N, N) float
        Arc values, ``-inf`` off the arcs.
    lists : (succ, pred)
        Neighbour lists (:func:`robtest.solve.improve.neighbour_lists`).
    rng : random.Random
    """

    def __init__(self, w: np.ndarray, lists, rng: random.Random):
        self.lists = lists
        self.rng = rng
        n = w.shape[0]
        cols = sorted(rng.sample(range(n), min(_SAMPLE, n)))
        sig = w[:, cols]
        self.signature = np.where(np.isfinite(sig), sig, np.nan)
        self.turn = 0

    def pick(self, tour: np.ndarray, size: int) -> list[int]:
        """``size`` tour nodes (never the depot, ``tour[0]``) to set free."""
        inner = tour[1:-1]
        if inner.size <= size:
            return inner.tolist()
        kind = _KINDS[self.turn % len(_KINDS)]
        self.turn += 1
        rng = self.rng
        if kind == "window":
            i = rng.randrange(inner.size - size + 1)
            return inner[i : i + size].tolist()
        seed = int(inner[rng.randrange(inner.size)])
        if kind == "similar":
            sig = self.signature[inner]
            with np.errstate(invalid="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # a row without common arcs
                far = np.nanmean(np.abs(sig - self.signature[seed]), axis=1)
            far = np.where(np.isnan(far), np.inf, far)
            pick = np.argpartition(far, size - 1)[:size]
            return inner[pick].tolist()
        return _linked(inner.tolist(), seed, size, self.lists, rng)


#: Kinds of neighbourhood in turn (:class:`Neighbourhoods`).
_KINDS = ("similar", "similar", "linked", "similar", "window")

#: Nodes whose arcs make a node's signature for similar neighbourhoods.
_SAMPLE = 64


def _linked(inner: list[int], seed: int, size: int, lists, rng: random.Random) -> list[int]:
    on_tour = set(inner)
    succ, pred = lists
    chosen, seen = [seed], {seed}
    frontier = [seed]
    while frontier and len(chosen) < size:
        nxt = []
        for v in frontier:
            for u in succ[v][:5] + pred[v][:5]:
                if u not in seen and u in on_tour:
                    seen.add(u)
                    chosen.append(u)
                    nxt.append(u)
                    if len(chosen) >= size:
                        return chosen
        frontier = nxt
        if not frontier and len(chosen) < size:  # isolated: go on from another node
            rest = [v for v in inner if v not in seen]
            if not rest:
                break
            v = rest[rng.randrange(len(rest))]
            seen.add(v)
            chosen.append(v)
            frontier = [v]
    return chosen


def relink(
    w: np.ndarray,
    tour: np.ndarray,
    free,
    allowed: np.ndarray | None,
    groups: np.ndarray,
    time_limit_s: float,
    seed: int = 0,
    deterministic_units: float | None = None,
    stop=None,
    stats: dict | None = None,
    extra=(),
):
    """The best tour keeping every chain of ``tour`` without ``free``, or None.

    Parameters
    ----------
    w : (N, N) float
        Arc values with the depot (node ``N - 1`` for open paths; any tour
        node ``tour[0]`` is kept first).
    tour : (k + 2,) int
        ``[depot, ..., depot]``, every arc finite.
    free : iterable of int
        Tour nodes to re-place (never the depot).
    allowed : (N, N) bool, optional
        Arcs the model may use besides the tour's; every finite arc if None.
    groups : (N,) int
        The point of every node (the depot a point of its own).
    time_limit_s : float
        CP-SAT's time limit.
    seed : int
        CP-SAT's random seed.
    deterministic_units : float, optional
        CP-SAT's deterministic time limit (then the time limit only backs it up).
    stop : threading.Event, optional
        Interrupts CP-SAT.
    stats : dict, optional
        Receives ``"units"`` (CP-SAT's deterministic time), ``"status"`` and
        ``"solve_s"`` (CP-SAT's wall time).
    extra : iterable of int
        Nodes off the tour that may be added (those of points not placed).

    Returns
    -------
    (k' + 2,) int or None
        A better tour, or None.
    """
    depot = int(tour[0])
    cycle = tour[:-1].tolist()
    free = [v for v in dict.fromkeys(int(v) for v in free) if v != depot]
    free_set = set(free)
    if not free:
        return None
    # chains: the stretches between free nodes, starting from the depot's
    start = cycle.index(depot)
    order = cycle[start:] + cycle[:start]
    chains: list[list[int]] = []
    current: list[int] = []
    for v in order:
        if v in free_set:
            if current:
                chains.append(current)
                current = []
        else:
            current.append(v)
    if current:
        chains.append(current)
    placed_points = {int(groups[v]) for c in chains for v in c}
    # optional nodes: the free nodes and the other nodes of their points
    members: dict[int, list[int]] = {}
    for v in [*free, *(int(u) for u in extra)]:
        members.setdefault(int(groups[v]), []).append(v)
    if len(set(groups.tolist())) < groups.size:  # points of several nodes: any of them
        for point in list(members):
            members[point] = np.flatnonzero(groups == point).tolist()
    optional = [v for point, nodes in members.items() if point not in placed_points for v in nodes]
    model = cp_model.CpModel()
    ends: list[int] = []  # circuit node -> real node
    arcs: list[tuple[int, int, object]] = []
    objective = []
    chain_of: list[tuple] = []  # per chain: (head circuit node, tail circuit node, fwd lit, rev lit)
    for c in chains:
        inner_fwd = float(sum(w[c[k], c[k + 1]] for k in range(len(c) - 1)))
        if len(c) == 1:
            ends.append(c[0])
            chain_of.append((len(ends) - 1, len(ends) - 1, None, None))
            continue
        inner_rev = float(sum(w[c[k + 1], c[k]] for k in range(len(c) - 1)))
        h = len(ends)
        ends += [c[0], c[-1]]
        fwd = model.new_bool_var("")
        arcs.append((h, h + 1, fwd))
        rev = None
        if np.isfinite(inner_rev):
            rev = model.new_bool_var("")
            arcs.append((h + 1, h, rev))
            model.add_exactly_one(fwd, rev)
            objective.append((rev, _scaled(inner_rev - inner_fwd)))
        else:
            model.add(fwd == 1)
        chain_of.append((h, h + 1, fwd, rev))
    first_optional = len(ends)
    ends += optional
    loops = []
    used_of: dict[int, list] = {}
    for k in range(first_optional, len(ends)):
        used = model.new_bool_var("")
        loops.append((k, k, ~used))
        used_of.setdefault(int(groups[ends[k]]), []).append(used)
    for lits in used_of.values():
        if len(lits) > 1:
            model.add_at_most_one(lits)  # a point is placed once, in one of its nodes
    real = np.array(ends, dtype=np.int64)
    sub = w[np.ix_(real, real)]
    ok = np.isfinite(sub)
    if allowed is not None:
        ok &= allowed[np.ix_(real, real)]
    # the tour's own arcs between circuit nodes (the hint) always
    index = {v: k for k, v in enumerate(ends)}
    on_tour = np.zeros_like(ok)
    for a, b in zip(tour[:-1].tolist(), tour[1:].tolist()):
        if a in index and b in index:
            on_tour[index[a], index[b]] = True
    ok |= on_tour & np.isfinite(sub)
    np.fill_diagonal(ok, False)
    for h, t, _, _ in chain_of:
        ok[h, t] = ok[t, h] = False  # a chain's inside is its own pair of arcs
    a_idx, b_idx = np.nonzero(ok)
    arc_lits = []
    for a, b in zip(a_idx.tolist(), b_idx.tolist()):
        lit = model.new_bool_var("")
        arcs.append((a, b, lit))
        arc_lits.append(lit)
        objective.append((lit, _scaled(float(sub[a, b]))))
    model.add_circuit(arcs + loops)
    model.maximize(cp_model.LinearExpr.weighted_sum([l for l, _ in objective], [c for _, c in objective]))
    # hint: the tour as it is
    hinted = {(index[a], index[b]) for a, b in zip(tour[:-1].tolist(), tour[1:].tolist())
              if a in index and b in index}
    for (a, b), lit in zip(zip(a_idx.tolist(), b_idx.tolist()), arc_lits):
        model.add_hint(lit, (a, b) in hinted)
    for h, t, fwd, rev in chain_of:
        if fwd is not None:
            model.add_hint(fwd, True)
            if rev is not None:
                model.add_hint(rev, False)
    for k, (_, _, not_used) in enumerate(loops):
        model.add_hint(not_used, ends[first_optional + k] not in free_set)
    solver = cp_solver()
    p = solver.parameters
    p.num_workers = 1
    p.linearization_level = 2  # measured 3x more neighbourhoods per second than the default
    p.random_seed = seed
    p.max_time_in_seconds = max(time_limit_s, 0.01)
    if deterministic_units is not None:
        p.max_deterministic_time = deterministic_units
    began = time.perf_counter()
    status = call_watching(lambda: solver.solve(model), stop, solver.stop_search)
    if stats is not None:
        stats["units"] = stats.get("units", 0.0) + solver.deterministic_time
        stats["status"] = solver.status_name(status)
        stats["solve_s"] = time.perf_counter() - began
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    # the real successor of every node on the new tour
    nxt: dict[int, int] = {}
    for a, b, lit in arcs:
        if solver.boolean_value(lit):
            nxt[ends[a]] = ends[b]
    for c, (h, t, fwd, rev) in zip(chains, chain_of):
        if fwd is None:
            continue
        forward = solver.boolean_value(fwd)
        del nxt[c[0] if forward else c[-1]]  # the chain's own pair stands for its inside
        for k in range(len(c) - 1):
            if forward:
                nxt[c[k]] = c[k + 1]
            else:
                nxt[c[k + 1]] = c[k]
    out = [depot]
    while len(out) <= len(nxt):
        v = nxt.get(out[-1])
        if v is None or v == depot:
            break
        out.append(v)
    new = np.array(out + [depot], dtype=np.int64)
    if len(out) != len(nxt) or len(set(out)) != len(out) or not np.isfinite(w[new[:-1], new[1:]]).all():
        return None  # (not a single cycle: cannot happen with a circuit constraint)
    if float(w[new[:-1], new[1:]].sum()) <= float(w[tour[:-1], tour[1:]].sum()) + MIN_GAIN:
        return None
    return new


def _scaled(value: float) -> int:
    return int(round(value / COST_SCALE))
