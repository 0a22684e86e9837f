"""The K-trajectory coverage model in CP-SAT: exact for small instances, a bound otherwise.

Contract: :func:`exact_suite` maximises the weight of the items covered by
at most K loop-free open paths (``max_visits`` 1, start != end), each
meeting the fixed ends and costing at least the threshold, and returns the
paths it found with a bound that holds for every such set of paths.
``optimal`` is CP-SAT's proof.

Model. Trajectory t is one ``add_circuit`` over a depot and the graph's
nodes, as in :mod:`robtest.solve.cpsat`: a self-loop leaves a node out,
depot -> i starts the path at a node that may start it, i -> depot ends
it, and the depot's own self-loop leaves the trajectory empty (so "at most
K"); at most one node per point. Its cost, in integers of
:data:`~robtest.tolerances.COST_SCALE`, is at least
``ceil(T / scale - M / 2)``, M the most moves of a path: rounding each arc to
nearest moves a path's cost by at most M / 2 steps, so no path of cost T or
more is excluded (a few just below it may be admitted; the caller validates
every path). Item i is covered (``y_i``) only if some trajectory uses an arc
or a node of it; the objective is the weight of the covered items (costs in
the same integers, counts as 1). Trajectories are ordered by cost (any
set can be), the empty ones last. The bound is CP-SAT's, widened by half a
step per item that K paths can cover, so that it holds for the float
weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from ortools.sat.python import cp_model

from ..solve.cpsat import DEFAULT_WORKERS
from ..solve.problem import Problem
from ..solve.stopping import call_watching, cp_solver
from ..tolerances import COST_SCALE
from .coverage import Coverage

__all__ = ["ExactSuite", "exact_suite", "DETERMINISTIC_UNITS_PER_S"]

#: CP-SAT deterministic-time units per second of the work clock (the
#: solvers' measured rate for one worker on a loaded 2-core machine).
DETERMINISTIC_UNITS_PER_S = 0.4


@dataclass(frozen=True)
class ExactSuite:
    """The model's answer: ``status`` (``optimal``, ``feasible``, ``unknown``),
    ``paths`` (node paths, the empty trajectories left out), ``weight`` covered
    (float, recomputed), ``bound`` (float, valid) or None, ``work_s`` the
    seconds its deterministic time stands for."""

    status: str
    paths: tuple[tuple[int, ...], ...]
    weight: float
    bound: float | None
    work_s: float = 0.0


def exact_suite(problem: Problem, cover: Coverage, k: int, threshold: float, hint=(),
                time_limit_s: float = 10.0, deterministic: bool = False, workers: int | None = None,
                stop=None, parameters=()) -> ExactSuite:
    """At most ``k`` loop-free paths covering the most weight (see the module).

    Parameters
    ----------
    problem : Problem
        ``max_visits`` 1 and not a closed loop.
    cover : Coverage
    k : int
    threshold : float
        Each path's least cost.
    hint : sequence of node paths
        A known suite (CP-SAT's hint).
    time_limit_s : float
    deterministic : bool
        A fixed seed and a deterministic-time budget.
    workers : int, optional
    stop : threading.Event, optional

    Returns
    -------
    ExactSuite

    Raises
    ------
    ValueError
        A problem with revisits or a closed loop.

    Examples
    --------
    >>> from robtest.graph.model import Graph
    >>> from robtest.solve.problem import search_problem
    >>> from robtest.solve.model import SearchOptions
    >>> from robtest.suite.coverage import coverage_of
    >>> c = np.where(np.eye(4, dtype=bool), np.nan, 1.0)
    >>> g = Graph(tuple("abcd"), np.zeros((4, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> r = exact_suite(search_problem(g, SearchOptions()), coverage_of("moves", g), 2, 3.0)
    >>> r.status, r.weight, len(r.paths)
    ('optimal', 6.0, 2)
    """
    if problem.max_visits != 1 or problem.closed:
        raise ValueError("the exact model is for loop-free open paths")
    m = problem.m
    model = cp_model.CpModel()
    ai, aj = np.nonzero(problem.arcs)
    ai_l, aj_l = ai.tolist(), aj.tolist()
    c_int = np.rint(problem.cost[ai, aj] / COST_SCALE).astype(np.int64).tolist()
    max_moves = problem.max_moves
    t_int = max(math.ceil(threshold / COST_SCALE - max_moves / 2), 0) if threshold > 0 else 0
    start_nodes = np.flatnonzero(problem.start_nodes).tolist()
    end_nodes = np.flatnonzero(problem.end_nodes).tolist()
    groups = problem.groups
    multi = [np.flatnonzero(groups == p).tolist() for p in np.unique(groups)]
    multi = [nodes for nodes in multi if len(nodes) > 1]

    arc_lits, used_lits, empty_lits, costs, depot = [], [], [], [], []
    for t in range(k):
        x = [model.new_bool_var(f"x{t}_{i}_{j}") for i, j in zip(ai_l, aj_l)]
        used = [model.new_bool_var(f"u{t}_{i}") for i in range(m)]
        empty = model.new_bool_var(f"empty{t}")
        begin = {i: model.new_bool_var(f"s{t}_{i}") for i in start_nodes}
        finish = {i: model.new_bool_var(f"e{t}_{i}") for i in end_nodes}
        circuit = [(0, 0, empty)]
        circuit += [(i + 1, i + 1, used[i].Not()) for i in range(m)]
        circuit += [(i + 1, j + 1, lit) for i, j, lit in zip(ai_l, aj_l, x)]
        circuit += [(0, i + 1, lit) for i, lit in begin.items()]
        circuit += [(i + 1, 0, lit) for i, lit in finish.items()]
        model.add_circuit(circuit)
        for lit in used:  # an empty trajectory hides no cycle away from the depot
            model.add_implication(lit, empty.Not())
        for nodes in multi:
            model.add_at_most_one([used[i] for i in nodes])
        cost = model.new_int_var(0, int(sum(c_int)), f"cost{t}")
        model.add(cost == sum(ci * lit for ci, lit in zip(c_int, x)))
        if t_int > 0:
            model.add(cost >= t_int).only_enforce_if(empty.Not())
        arc_lits.append(x)
        used_lits.append(used)
        empty_lits.append(empty)
        costs.append(cost)
        depot.append((begin, finish))
    reversible = (problem.symmetric and problem.start is None and problem.end is None
                  and not cover.directed)
    if reversible:
        # a path and its reverse cost the same and cover the same items: keep one
        for begin, finish in depot:
            first = sum(i * lit for i, lit in begin.items())
            last = sum(i * lit for i, lit in finish.items())
            model.add(first <= last)
    for t in range(k - 1):
        model.add(costs[t] >= costs[t + 1])
        model.add_implication(empty_lits[t], empty_lits[t + 1])

    # coverage literals: an item is covered only if one of its arcs or nodes is used
    covering: list[list] = [[] for _ in range(cover.size)]
    arc_items = cover.arc_item[ai, aj].tolist()
    node_items = cover.node_item.tolist()
    for t in range(k):
        for lit, item in zip(arc_lits[t], arc_items):
            if item >= 0:
                covering[item].append(lit)
        for i, item in enumerate(node_items):
            if item >= 0:
                covering[item].append(used_lits[t][i])
    scale = COST_SCALE if cover.weighted else 1.0
    w_int = np.rint(cover.weights / scale).astype(np.int64).tolist()
    objective = []
    for item, lits in enumerate(covering):
        if lits and w_int[item] > 0:
            y = model.new_bool_var(f"y{item}")
            model.add_bool_or(lits).only_enforce_if(y)
            objective.append(w_int[item] * y)
    model.maximize(sum(objective))

    _hint(model, hint, ai_l, aj_l, arc_lits, used_lits, empty_lits, depot, m)
    solver = cp_solver()
    params = solver.parameters
    params.max_time_in_seconds = max(time_limit_s, 0.01)
    if deterministic:
        params.random_seed = 0
        params.num_workers = workers or 1
        params.interleave_search = params.num_workers > 1
        params.max_deterministic_time = max(time_limit_s, 0.01) * DETERMINISTIC_UNITS_PER_S
    else:
        params.num_workers = workers or DEFAULT_WORKERS
    for key, value in parameters:
        setattr(params, key, value)
    status = call_watching(lambda: solver.solve(model), stop, solver.stop_search)
    work_s = solver.deterministic_time / DETERMINISTIC_UNITS_PER_S if deterministic else 0.0
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return ExactSuite("unknown", (), 0.0, None, work_s)
    paths = []
    for t in range(k):
        if solver.boolean_value(empty_lits[t]):
            continue
        paths.append(_walk(solver, arc_lits[t], used_lits[t], depot[t], ai_l, aj_l))
    covered = np.zeros(cover.size, dtype=bool)
    for path in paths:
        covered |= cover.mask_of(path)
    widen = 0.5 * scale * min(cover.size, k * max_moves + k) if cover.weighted else 0.0
    bound = float(solver.best_objective_bound) * scale + widen
    name = "optimal" if status == cp_model.OPTIMAL else "feasible"
    return ExactSuite(name, tuple(paths), cover.weight(covered), bound, work_s)


def _hint(model, hint, ai_l, aj_l, arc_lits, used_lits, empty_lits, depot, m) -> None:
    """A complete hint from the known paths (the others empty)."""
    index = {(i, j): a for a, (i, j) in enumerate(zip(ai_l, aj_l))}
    for t in range(len(arc_lits)):
        path = list(hint[t]) if t < len(hint) else []
        on = {index[(a, b)] for a, b in zip(path, path[1:]) if (a, b) in index}
        for a, lit in enumerate(arc_lits[t]):
            model.add_hint(lit, a in on)
        nodes = set(path)
        for i in range(m):
            model.add_hint(used_lits[t][i], i in nodes)
        model.add_hint(empty_lits[t], not path)
        begin, finish = depot[t]
        for i, lit in begin.items():
            model.add_hint(lit, bool(path) and path[0] == i)
        for i, lit in finish.items():
            model.add_hint(lit, bool(path) and path[-1] == i)


def _walk(solver, x, used, ends, ai_l, aj_l) -> tuple[int, ...]:
    """The path of one trajectory in the solver's answer."""
    begin, finish = ends
    nxt = {i: j for i, j, lit in zip(ai_l, aj_l, x) if solver.boolean_value(lit)}
    first = next(i for i, lit in begin.items() if solver.boolean_value(lit))
    path = [first]
    while path[-1] in nxt:
        path.append(nxt[path[-1]])
    return tuple(path)
