"""An LP upper bound on loop-free paths, and the arcs it rules out.

Contract: :func:`lp_bound` returns a bound that is valid whatever the LP
solver's accuracy: the LP (GLOP) only *suggests* multipliers, which a
descent here improves further; the bound is the Lagrangian value of the
multipliers, computed here in float64 over every arc of the graph, and
every multiplier choice (cut multipliers >= 0) gives an upper bound on the
cost of every loop-free path. The same
multipliers give each arc a reduced cost ``rc``: a path that uses arc a
costs at most ``bound + min(rc[a], 0)``, so an arc whose value is below the
best cost known (or below ``min_cost``) can be left out of the exact search
without losing any better path (reduced-cost fixing).

The LP, over arcs ``x`` and, per node, start ``s``, end ``e`` and visit
``y`` (all in [0, 1]; ``s`` only at nodes of the fixed start, ``e`` of the
fixed end): out-degree ``sum_j x_ij + e_i = y_i``, in-degree
``sum_j x_ji + s_i = y_i``, ``sum s = sum e = 1``, at most one node per
point (``y(nodes of p) <= 1``, for points with several nodes), and
generalized subtour cuts ``x(A(S)) <= y(S) - y_k`` (k in S, S a set of
nodes) added while the LP solution's support splits into components that
violate one. Columns are generated: the LP starts from each node's best
arcs and prices every other arc with the current multipliers.

A closed loop (``start == end``) is a cycle: no ``s`` and ``e``, the start
point's nodes visited once in all (``y(nodes of start) = 1``) and subtour
cuts only on node sets away from the start (a cycle through a start node is
the loop itself).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
from ortools.linear_solver import linear_solver_pb2, pywraplp

from ..tolerances import (
    CUT_VIOLATION,
    LP_SUPPORT,
    PRICING_THRESHOLD_RELATIVE,
    REDUCED_COST_SLACK_ABSOLUTE,
    REDUCED_COST_SLACK_RELATIVE,
)
from .problem import Problem
from .stopping import call_watching, requested
from .unionfind import component_labels

__all__ = ["LpBound", "lp_bound", "simple_bound"]

#: Best arcs out of and into each point that the first LP holds.
_START_ARCS = 16
#: Arcs with a positive reduced cost added per point and round of pricing.
_PRICE_ARCS = 8
#: Support thresholds at which components are searched for violated cuts:
#: every arc the LP uses at all, then its stronger arcs only.
_THRESHOLDS = (LP_SUPPORT, 0.3, 0.5, 0.7)

#: Shortest time limit given to GLOP for one round (s).
_MIN_ROUND_S = 0.01
#: Sweeps of :meth:`_Parts.descend` after each round at most, and the
#: relative gain of a sweep below which it stops (a sweep costs about six
#: passes over the (m, m) reduced costs: 0.3 s at 5,000 points).
_DESCENT_SWEEPS = 4
_DESCENT_GAIN = 1e-4


@dataclass(frozen=True)
class LpBound:
    """What the LP proved.

    ``bound`` an upper bound on the cost of every loop-free path (meeting
    the fixed ends); ``reduced`` ``(m, m) float`` the arcs' reduced costs
    (NaN off the arcs); ``rounds`` LP solves; ``cuts`` subtour cuts added;
    ``columns`` arcs the last LP held; ``flow`` ``(m, m) float`` the arc
    values of the LP solution (0 off the LP's columns), a guide for
    building a path; ``solved`` False when no LP round finished in time
    (``bound`` is then :func:`simple_bound` and every reduced cost 0);
    ``work`` the rounds' work (see :func:`lp_bound`'s ``max_work``).
    """

    bound: float
    reduced: np.ndarray
    flow: np.ndarray
    rounds: int
    cuts: tuple
    columns: int
    solved: bool = True
    work: float = 0.0

    def useful_arcs(self, threshold: float) -> np.ndarray:
        """``(m, m) bool``: arcs that a path costing ``threshold`` or more may use."""
        slack = REDUCED_COST_SLACK_RELATIVE * max(1.0, abs(self.bound)) + REDUCED_COST_SLACK_ABSOLUTE
        with np.errstate(invalid="ignore"):
            return np.isfinite(self.reduced) & (
                self.bound + np.minimum(self.reduced, 0.0) >= threshold - slack
            )


def simple_bound(problem: Problem) -> float:
    """A cheap upper bound on every trajectory: each point is left at most
    ``max_visits`` times, each time by a different arc.

    Parameters
    ----------
    problem : Problem

    Returns
    -------
    float
        The smaller of the sums, over points, of the ``max_visits`` best
        positive arcs out of / into each point.
    """
    cost = problem.cost
    if cost.size == 0:
        return 0.0
    positive = np.where(np.isnan(cost), 0.0, np.maximum(cost, 0.0))
    visits = problem.max_visits
    k = min(visits, max(cost.shape[0] - 1, 1))
    # the k largest of each row / column, in no order (a partial sort: 0.2 s at 5,000 points, 0.9 s sorted)
    best_out = np.partition(positive, positive.shape[1] - k, axis=1)[:, -k:]
    best_in = np.partition(positive, positive.shape[0] - k, axis=0)[-k:, :].T
    if not problem.grouped:
        return float(min(best_out.sum(), best_in.sum()))
    # A point's visits leave by its nodes' best arcs: the best few of the union.
    return float(min(_best_per_point(best_out, problem.groups, visits),
                     _best_per_point(best_in, problem.groups, visits)))


def _best_per_point(values: np.ndarray, groups: np.ndarray, k: int) -> float:
    """Sum over points of the ``k`` largest of their nodes' ``values`` ``(m, j)``."""
    flat = values.ravel()
    point = np.repeat(groups, values.shape[1])
    order = np.lexsort((-flat, point))
    first = np.searchsorted(point[order], point[order], side="left")
    rank = np.arange(flat.size) - first
    return float(flat[order][rank < k].sum())


def lp_bound(
    problem: Problem,
    deadline: float | None = None,
    max_rounds: int = 60,
    deterministic: bool = False,
    stop=None,
    max_work: float | None = None,
) -> LpBound:
    """Upper bound and reduced costs of the loop-free path LP.

    Parameters
    ----------
    problem : Problem
        The cleaned instance; its ``max_visits`` is not read: the bound is
        on loop-free trajectories (``max_visits`` 1).
    deadline : float, optional
        ``time.perf_counter()`` value after which no new LP round starts;
        GLOP itself stops there too (the round's multipliers are then
        dropped).
    max_rounds : int
        At most this many LP solves (a deterministic budget).
    deterministic : bool
        No wall-clock decision but the deadline's: the rounds run are the
        same every time unless the deadline cuts (a machine too slow for
        ``max_work``).
    stop : threading.Event, optional
        When set, GLOP is interrupted and no new round starts; the best
        round so far gives the bound.
    max_work : float, optional
        A round is not started when the work of the rounds so far plus its
        own would pass this; a round's work is its LP's nonzeros times its
        rows (about proportional to GLOP's time), a budget that does not
        depend on the machine.

    Returns
    -------
    LpBound
    """
    n = problem.m
    arcs = problem.arcs
    c = np.where(arcs, problem.cost, 0.0)
    layout = _layout(problem)
    columns = _first_columns(c, arcs)
    cuts: list[tuple[np.ndarray, int]] = []
    best = None
    rounds = 0
    work = 0.0
    glop = _Glop(layout)
    while rounds < max_rounds:
        if deadline is not None and rounds and time.perf_counter() > deadline:
            break
        if requested(stop):
            break
        rows, cols = np.nonzero(columns)
        round_work = _work(rows, cols, layout, cuts)
        if max_work is not None and rounds and work + round_work > max_work:
            break
        rounds += 1
        work += round_work
        limit = None if deadline is None else max(deadline - time.perf_counter(), _MIN_ROUND_S)
        glop.add_columns(rows, cols, c[rows, cols])
        glop.add_cuts(cuts)
        x, y, duals = glop.solve(limit, stop)
        if duals is None:
            break
        rows, cols = glop.rows, glop.cols
        parts = _Parts.of(c, arcs, layout, cuts, duals)
        # no next round: neither pricing nor cuts (1.7-2.5 s at 5,000 points past the deadline)
        last = rounds >= max_rounds or requested(stop) or (
            deadline is not None and time.perf_counter() > deadline)
        priced = None if last else _price(parts.reduced, columns)  # the LP's own multipliers
        parts.descend(deadline, stop)
        bound = parts.value()
        if best is None or bound < best[0]:
            flow = np.zeros((n, n))
            flow[rows, cols] = x
            best = (bound, parts.reduced, flow)
        if last:
            break
        new_cuts = _violated_cuts(x, rows, cols, y, layout.root, cuts)
        if not new_cuts and not priced.any():
            break
        cuts.extend(new_cuts)
        columns |= priced
    if best is None:
        bound = simple_bound(_loop_free(problem))
        reduced = np.where(arcs, 0.0, np.nan)
        return LpBound(bound, reduced, np.zeros((n, n)), rounds, tuple(cuts), int(columns.sum()), False, work)
    bound, reduced, flow = best
    reduced = np.where(arcs, reduced, np.nan)
    return LpBound(float(bound), reduced, flow, rounds, tuple(cuts), int(columns.sum()), True, work)


class _Glop:
    """The path LP kept in one GLOP model between rounds: new columns and cuts
    are added to it, and each solve starts from the last one's basis (a dual
    simplex after new cuts), which is what makes later rounds cheap.

    Variable order is that of creation (arcs as they come, then per node s,
    e, y); :meth:`solve` gives x in the order of :attr:`rows`/:attr:`cols`
    and the duals in the order of :meth:`_Parts.of`: out (m), in (m), the
    end rows, the point rows, cuts.
    """

    def __init__(self, layout: _Layout):
        self.solver = pywraplp.Solver.CreateSolver("GLOP")
        solver = self.solver
        # Each round adds cuts (rows) to an optimal basis: the dual simplex goes
        # on from it, and presolve is off so that the basis carries over (at
        # 1,000 points: 10 rounds in 28 s, against 5 in 35 s solved afresh).
        solver.SetSolverSpecificParametersAsString("use_preprocessing: false, use_dual_simplex: true")
        self.layout = layout
        n = layout.m
        inf = solver.infinity()
        self.objective = solver.Objective()
        self.objective.SetMaximization()
        self.s = [solver.NumVar(0.0, float(ub), "") for ub in layout.s_ub.tolist()]
        self.e = [solver.NumVar(0.0, float(ub), "") for ub in layout.e_ub.tolist()]
        self.y = [solver.NumVar(0.0, 1.0, "") for _ in range(n)]
        self.out = [solver.Constraint(0.0, 0.0) for _ in range(n)]
        self.into = [solver.Constraint(0.0, 0.0) for _ in range(n)]
        for i in range(n):
            self.out[i].SetCoefficient(self.e[i], 1.0)
            self.out[i].SetCoefficient(self.y[i], -1.0)
            self.into[i].SetCoefficient(self.s[i], 1.0)
            self.into[i].SetCoefficient(self.y[i], -1.0)
        self.ends = []
        for row in layout.ends:
            ct = solver.Constraint(1.0, 1.0)
            for variables, coef in zip((self.s, self.e, self.y), row):
                for i in np.flatnonzero(coef).tolist():
                    ct.SetCoefficient(variables[i], float(coef[i]))
            self.ends.append(ct)
        self.points = []
        for point in layout.multi.tolist():
            ct = solver.Constraint(-inf, 1.0)
            for i in np.flatnonzero(layout.groups == point).tolist():
                ct.SetCoefficient(self.y[i], 1.0)
            self.points.append(ct)
        self.cuts: list = []  # (members, constraint)
        self.arc_vars: list = []
        self.rows = np.empty(0, dtype=np.int64)
        self.cols = np.empty(0, dtype=np.int64)
        self.present = np.zeros((n, n), dtype=bool)

    def add_columns(self, rows: np.ndarray, cols: np.ndarray, obj: np.ndarray) -> None:
        """Arcs ``rows[k] -> cols[k]`` (value ``obj[k]``) not in the model yet."""
        new = ~self.present[rows, cols]
        rows, cols, obj = rows[new], cols[new], obj[new]
        if rows.size == 0:
            return
        self.present[rows, cols] = True
        solver = self.solver
        out, into, objective = self.out, self.into, self.objective
        fresh = []
        for i, j, value in zip(rows.tolist(), cols.tolist(), obj.tolist()):
            x = solver.NumVar(0.0, 1.0, "")
            out[i].SetCoefficient(x, 1.0)
            into[j].SetCoefficient(x, 1.0)
            objective.SetCoefficient(x, value)
            fresh.append(x)
        for members, ct in self.cuts:
            for k in np.flatnonzero(members[rows] & members[cols]).tolist():
                ct.SetCoefficient(fresh[k], 1.0)
        self.arc_vars += fresh
        self.rows = np.concatenate((self.rows, rows))
        self.cols = np.concatenate((self.cols, cols))

    def add_cuts(self, cuts) -> None:
        """Subtour cuts ``x(A(S)) <= y(S) - y_k`` not in the model yet."""
        solver = self.solver
        for members, k in cuts[len(self.cuts):]:
            ct = solver.Constraint(-solver.infinity(), 0.0)
            for a in np.flatnonzero(members[self.rows] & members[self.cols]).tolist():
                ct.SetCoefficient(self.arc_vars[a], 1.0)
            for i in np.flatnonzero(members).tolist():
                if i != k:
                    ct.SetCoefficient(self.y[i], -1.0)
            self.cuts.append((members, ct))

    def solve(self, time_limit_s=None, stop=None):
        """(x, y, duals), or (None, None, None) when GLOP did not reach the
        optimum (in ``time_limit_s``, or before ``stop`` was set)."""
        solver = self.solver
        if time_limit_s is not None:
            solver.SetTimeLimit(max(int(time_limit_s * 1000), 1))
        status = call_watching(solver.Solve, stop, solver.InterruptSolve)
        if status != pywraplp.Solver.OPTIMAL:
            return None, None, None
        response = linear_solver_pb2.MPSolutionResponse()
        solver.FillSolutionResponseProto(response)
        values = np.array(response.variable_value)
        n = self.layout.m
        x = values[3 * n :]
        y = values[2 * n : 3 * n]
        return x, y, np.array(response.dual_value)


def _work(rows: np.ndarray, cols: np.ndarray, layout: "_Layout", cuts) -> float:
    """A round's LP size: nonzeros times rows (degree rows, end and point rows,
    cuts), the machine-independent measure of :func:`lp_bound`'s ``max_work``."""
    n = layout.m
    in_cuts = sum(int(np.count_nonzero(members[rows] & members[cols]) + members.sum()) for members, _ in cuts)
    in_points = int(np.isin(layout.groups, layout.multi).sum())
    nonzeros = 2 * rows.size + 4 * n + n * len(layout.ends) + in_points + in_cuts
    count = 2 * n + len(layout.ends) + layout.multi.size + len(cuts)
    return float(nonzeros) * float(count)


def _loop_free(problem: Problem) -> Problem:
    """``problem`` with ``max_visits`` 1, the case the LP bounds."""
    return problem if problem.max_visits == 1 else replace(problem, max_visits=1)


@dataclass(frozen=True)
class _Layout:
    """The LP's rows over node variables, besides the degree rows and cuts.

    ``s_ub``/``e_ub`` ``(m,) float`` bounds of the start / end variables;
    ``ends``: rows ``s_coef . s + e_coef . e + y_coef . y = 1``, each a
    triple of ``(m,) float``; ``groups`` ``(m,) int`` the point of each
    node and ``multi`` ``(G,) int`` the points with several nodes, each
    with a row ``y(nodes of p) <= 1``; ``root`` ``(m,) bool`` the nodes a
    closed loop passes through (no cut on a set holding one).
    """

    s_ub: np.ndarray
    e_ub: np.ndarray
    ends: tuple
    groups: np.ndarray
    multi: np.ndarray
    root: np.ndarray

    @property
    def m(self) -> int:
        return self.s_ub.size


def _layout(problem: Problem) -> _Layout:
    m = problem.m
    ones, zeros = np.ones(m), np.zeros(m)
    counts = np.bincount(problem.groups, minlength=problem.n_points)
    multi = np.flatnonzero(counts > 1)
    if problem.closed:
        root = problem.start_nodes
        return _Layout(
            s_ub=zeros, e_ub=zeros, ends=((zeros, zeros, root.astype(float)),),
            groups=problem.groups, multi=multi[multi != problem.start], root=root,
        )
    return _Layout(
        s_ub=problem.start_nodes.astype(float),
        e_ub=problem.end_nodes.astype(float),
        ends=((ones, zeros, zeros), (zeros, ones, zeros)),
        groups=problem.groups,
        multi=multi,
        root=np.zeros(m, dtype=bool),
    )


def _first_columns(c: np.ndarray, arcs: np.ndarray) -> np.ndarray:
    """Each point's best arcs out and in (every arc for small graphs)."""
    n = c.shape[0]
    if n <= 2 * _START_ARCS:
        return arcs.copy()
    value = np.where(arcs, c, -np.inf)
    keep = np.zeros_like(arcs)
    out_best = np.argpartition(-value, _START_ARCS, axis=1)[:, :_START_ARCS]
    keep[np.arange(n)[:, None], out_best] = True
    in_best = np.argpartition(-value, _START_ARCS, axis=0)[:_START_ARCS, :]
    keep[in_best, np.arange(n)[None, :]] = True
    return keep & arcs


class _Parts:
    """The Lagrangian of one choice of multipliers, by its parts.

    Dualizing every constraint with its multiplier (point-row and cut
    multipliers clipped at 0, so that each dualized inequality only adds)
    leaves a problem separable per variable in [0, ub]: its maximum,
    :meth:`value`, bounds every path. ``reduced`` ``(m, m)`` holds the arcs'
    reduced costs (``-inf`` off the arcs), ``s_rc``, ``e_rc``, ``y_rc``
    ``(m,)`` those of the start, end and visit variables.
    """

    def __init__(self, constant, reduced, s_rc, e_rc, y_rc, layout: _Layout):
        self.constant, self.reduced, self.layout = constant, reduced, layout
        self.s_rc, self.e_rc, self.y_rc = s_rc, e_rc, y_rc

    @classmethod
    def of(cls, c, arcs, layout: _Layout, cuts, duals) -> "_Parts":
        """The parts of the multipliers ``duals``, in the order of :class:`_Glop`'s rows."""
        n = c.shape[0]
        u, v = duals[:n], duals[n : 2 * n]
        first = 2 * n
        ends = duals[first : first + len(layout.ends)]
        first += len(layout.ends)
        mu = np.maximum(duals[first : first + layout.multi.size], 0.0)
        lam = np.maximum(duals[first + layout.multi.size :], 0.0)
        reduced = c - u[:, None] - v[None, :]
        y_rc = u + v
        for (members, k), weight in zip(cuts, lam):
            if weight > 0.0:
                idx = np.flatnonzero(members)
                reduced[np.ix_(idx, idx)] -= weight
                y_rc[idx] += weight
                y_rc[k] -= weight
        reduced[~arcs] = -np.inf
        s_rc, e_rc = -v, -u
        constant = 0.0
        for weight, (s_coef, e_coef, y_coef) in zip(ends.tolist(), layout.ends):
            constant += weight
            s_rc = s_rc - weight * s_coef
            e_rc = e_rc - weight * e_coef
            y_rc = y_rc - weight * y_coef
        if mu.size:
            per_point = np.zeros(int(layout.groups.max()) + 1)
            per_point[layout.multi] = mu
            y_rc = y_rc - per_point[layout.groups]
            constant += float(mu.sum())
        return cls(constant, reduced, s_rc, e_rc, y_rc, layout)

    def value(self) -> float:
        """The Lagrangian's value: an upper bound on every loop-free path."""
        layout = self.layout
        return float(
            self.constant + np.maximum(self.reduced, 0.0).sum()
            + (layout.s_ub * np.maximum(self.s_rc, 0.0)).sum()
            + (layout.e_ub * np.maximum(self.e_rc, 0.0)).sum()
            + np.maximum(self.y_rc, 0.0).sum()
        )

    def descend(self, deadline: float | None = None, stop=None) -> None:
        """Lower :meth:`value` by exact minimization over the out-degree
        multipliers, then the in-degree ones, the others held (block
        coordinate descent), until a sweep gains less than
        :data:`_DESCENT_GAIN` of the value, after :data:`_DESCENT_SWEEPS`,
        or past ``deadline`` after the first sweep (or once ``stop`` is set).

        The LP's multipliers are optimal only over the columns it holds: in
        the first rounds many arcs outside them keep a large positive
        reduced cost (the raw bound of the first round at 5,000 points is
        1,500 times the optimum); each step gives every point back at most
        one such arc. Every multiplier choice gives a valid bound, so this
        only tightens it.
        """
        value = self.value()
        for sweep in range(_DESCENT_SWEEPS):
            # the first sweep even past the deadline: a round's raw bound is worth little without
            if requested(stop) or (sweep and deadline is not None and time.perf_counter() > deadline):
                return
            self._step(out=True)
            self._step(out=False)
            lower = self.value()
            gained, value = value - lower, lower
            if gained <= _DESCENT_GAIN * max(abs(value), 1.0):
                return

    def _step(self, out: bool) -> None:
        """Each out-degree multiplier (``out``) or in-degree one at its best, the rest held.

        Moving node i's multiplier by t changes the value by
        ``sum_d max(d - t, 0) + max(t + y_rc, 0)`` plus a constant: d runs
        over the reduced costs of its arcs (and of its end, or start,
        variable where there is one). It is convex, with slope
        ``[t > -y_rc] - #(d > t)``: least at ``min(d1, max(d2, -y_rc))`` for
        the two largest d, d1 >= d2 (``-y_rc`` when there is none).
        """
        axis = 1 if out else 0
        own, ub = (self.e_rc, self.layout.e_ub) if out else (self.s_rc, self.layout.s_ub)
        d1, d2 = _top_two(self.reduced, axis)
        ends = np.where(ub > 0.0, own, -np.inf)
        first = np.maximum(d1, ends)
        second = np.maximum(d2, np.minimum(d1, ends))
        best = np.minimum(first, np.maximum(second, -self.y_rc))
        delta = np.where(np.isfinite(best), best, -self.y_rc)
        self.reduced -= delta[:, None] if out else delta[None, :]
        self.y_rc = self.y_rc + delta
        if out:
            self.e_rc = self.e_rc - delta
        else:
            self.s_rc = self.s_rc - delta


def _top_two(values: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """The largest and second largest of ``values`` along ``axis`` (equal when tied)."""
    at = values.argmax(axis=axis)
    across = np.arange(values.shape[1 - axis])
    index = (at, across) if axis == 0 else (across, at)
    first = values[index]
    values[index] = -np.inf
    second = values.max(axis=axis)
    values[index] = first
    return first, second


def _price(reduced: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Arcs outside the LP with a positive reduced cost (``-inf`` off the
    arcs): each point's best few (a partial sort only of the rows with more
    than that many)."""
    arcs = np.isfinite(reduced)
    scale = max(1.0, float(reduced.max(initial=0.0)), -float(np.min(reduced, where=arcs, initial=0.0)))
    eps = PRICING_THRESHOLD_RELATIVE * scale
    picked = ~columns & (reduced > eps)
    k = min(_PRICE_ARCS, reduced.shape[0] - 1)
    many = np.flatnonzero(picked.sum(axis=1) > k)
    if many.size:
        candidate = np.where(picked[many], reduced[many], -np.inf)
        best = np.argpartition(-candidate, k - 1, axis=1)[:, :k]
        picked[many] = False
        picked[many[:, None], best] = True
    return picked


def _violated_cuts(x, rows, cols, y, root, known):
    """Subtour cuts violated by the LP solution, from its support's components
    (none holding a node of ``root`` ``(n,) bool``), every component's
    violation at once."""
    n = root.size
    seen = {(members.tobytes(), k) for members, k in known}
    found = []
    for threshold in _THRESHOLDS:
        keep = x > threshold
        count, label = component_labels(rows[keep], cols[keep], n)
        size = np.bincount(label, minlength=count)
        rooted = np.bincount(label, weights=root, minlength=count) > 0
        inner = label[rows] == label[cols]
        arcs_in = np.bincount(label[rows[inner]], weights=x[inner], minlength=count)
        visits = np.bincount(label, weights=y, minlength=count)
        order = np.lexsort((-y, label))  # each component's node of most visit first
        top = order[np.searchsorted(label[order], np.arange(count))]
        violation = arcs_in - (visits - y[top])
        for c in np.flatnonzero((size >= 2) & ~rooted & (violation > CUT_VIOLATION)).tolist():
            members, k = label == c, int(top[c])
            key = (members.tobytes(), k)
            if key not in seen:
                seen.add(key)
                found.append((members, k))
    return found
