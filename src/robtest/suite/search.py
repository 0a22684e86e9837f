"""Choosing the trajectories of a suite: greedy coverage, one-at-a-time re-optimisation, an exact model.

Contract: :func:`search_suite` returns trajectories (node paths) that each
pass :func:`robtest.solve.validate.check_path` under the search options with
``min_cost`` raised to the quality threshold, within the time contract
``request.time_limit_s`` (from the call; the caller counts the graph before
it). It never claims more than it proved: ``status`` ``optimal`` means the
covered weight meets a proved bound (the exact model's, or a counting bound
of :mod:`.bounds`), and the bound it reports holds for every set of K
trajectories the options allow.

Method.

1. *Reference*: the best single trajectory, by CP-SAT
   (:func:`robtest.solve.cpsat.solve_cpsat`), gives the quality threshold
   ``T = max(min_cost, min_quality x R)``: R is the proved optimum when it
   was proved, else the proved bound (so that "90% of R" holds of the
   optimum too), else, when even the best trajectory found is below
   ``min_quality`` x the bound, that trajectory's cost (said as ``best
   found``: no quality is then proved).
2. *Greedy*: trajectory k maximises the weight of the items not yet covered
   (its *gain*) subject to ``cost >= T``. A Lagrangian scheme on the
   solvers' heuristic (:func:`robtest.solve.heuristic.heuristic_path`):
   arcs weigh ``gain / mean gain + lambda cost / mean cost`` (a node's gain
   split between its arcs in and out); lambda starts near 0 (the cost only
   breaks ties) and grows x4 until the path meets T, then two bisection
   steps look for more gain at a smaller lambda. Every path is judged by its
   exact gain and cost; the reference path, which meets T, is always a
   candidate.
3. *Re-optimisation* (K trajectories): each trajectory in turn is solved
   again against the items the others cover, and replaced when the suite
   covers more; rounds until one changes nothing or the time share is used.
4. *Exact model* (loop-free, open paths, up to :data:`EXACT_MAX_LITERALS`
   arc literals in all): the K-trajectory CP-SAT model of :mod:`.exact`,
   hinted with the suite so far, for the time left; it proves the optimum
   of small instances and otherwise a bound.

``until_covered``: the greedy step repeats until the share of the items is
covered (each item weighing 1: the count is what matters), each trajectory
given the time left over the lower bound on the count still needed
(:func:`.bounds.count_lower_bound`); then trajectories that the others cover
entirely are dropped.

Time: with K trajectories the reference gets 30% of the limit, the greedy
steps half of what is left (shared equally), re-optimisation half of the
rest (all of it without an exact model) and the exact model the remainder;
a phase that ends early leaves its time to the next. With ``until_covered``
the reference (needed only for a quality or a ``min_cost``) gets 20%.
Deterministic mode counts time on a work clock (heuristic steps at a fixed
rate, CP-SAT's deterministic time), so the same input gives the same suite;
the wall clock only stops a run at
:data:`~robtest.solve.model.DETERMINISTIC_GRACE` times the limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import PathError, SolutionError, SolverError
from ..graph.model import Graph, symmetric_costs
from ..solve import Progress, SearchOptions, Solution, get_solver
from ..solve.heuristic import heuristic_path
from ..solve.model import DETERMINISTIC_GRACE
from ..solve.problem import Problem, search_problem
from ..solve.stopping import requested
from ..solve.validate import check_path, check_solution, cost_tolerance
from .bounds import CoverBound, count_lower_bound, cover_bound
from .coverage import Coverage

__all__ = ["SuiteRequest", "Reference", "SuiteSearch", "search_suite", "EXACT_MAX_LITERALS",
           "STEP_NODES_PER_S"]

#: Heuristic steps x nodes per second on the work clock of deterministic
#: mode (the solvers' measured rate: 8.6e5 at 300 points on this machine).
STEP_NODES_PER_S = 800_000

#: The exact model is tried when K x arcs is at most this (a 12-point cell
#: with K = 5 has 660; 100 points with K = 5 about 39,000).
EXACT_MAX_LITERALS = 6_000

#: A trajectory's subproblem is also given to the one-trajectory CP-SAT model
#: (after the heuristic's probes, hinted with their best) up to this many arcs.
SUBPROBLEM_MAX_ARCS = 1_500

#: Share of a subproblem's budget the heuristic's probes may use when the
#: CP-SAT model follows.
_PROBE_SHARE = 0.3

#: Shares of the time left that the phases may use (see the module's contract).
_REFERENCE_SHARE = 0.3
_UNTIL_REFERENCE_SHARE = 0.2
_GREEDY_SHARE = 0.5
_IMPROVE_SHARE = 0.5

#: Seconds kept at the end for assembling the result.
_MARGIN_S = 0.05

#: Lagrangian multipliers: the first (the cost only breaks ties), the growth
#: factor, the largest tried, and the bisection steps once one meets the threshold.
_LAMBDA_FIRST = 1e-3
_LAMBDA_START = 0.25
_LAMBDA_GROWTH = 4.0
_LAMBDA_MAX = 64.0
_BISECTIONS = 2
#: Probes a subproblem is expected to need: its budget is shared between them.
_EXPECTED_PROBES = 3

#: CP-SAT parameters of the exact models: the circuit's LP at level 2
#: (8 points, K = 3: proved in 3.4 s against no proof in 30 s at the default).
EXACT_PARAMETERS = (("linearization_level", 2),)

#: Re-optimisation rounds at most (each solves every trajectory again).
_MAX_ROUNDS = 8


@dataclass(frozen=True)
class SuiteRequest:
    """How many trajectories, how good, how long.

    ``trajectories`` K, or None with ``until_covered`` a share in (0, 1];
    ``min_quality`` in [0, 1]; ``time_limit_s`` the time contract from the
    call; ``exact`` allows the K-trajectory exact model on small instances,
    ``subproblem_model`` the one-trajectory CP-SAT model after the probes,
    ``improve`` the re-optimisation rounds.
    """

    trajectories: int | None = 3
    until_covered: float | None = None
    min_quality: float = 0.9
    time_limit_s: float = 10.0
    deterministic: bool = False
    workers: int | None = None
    exact: bool = True
    subproblem_model: bool = True
    improve: bool = True


@dataclass(frozen=True)
class Reference:
    """The best single trajectory and the quality threshold it sets.

    ``kind``: ``optimum`` (proved), ``bound`` (the proved bound, the optimum
    unknown), ``best found`` (the bound was too far above every trajectory
    found), or ``none`` (no quality asked: no reference search).
    """

    solution: Solution | None
    kind: str
    value: float | None
    threshold: float


@dataclass(frozen=True)
class SuiteSearch:
    """What :func:`search_suite` found.

    ``paths`` node paths in suite order (each adds what it can to those
    before it); ``status`` ``optimal`` (the covered weight meets a proved
    bound; with ``until_covered``, the count meets its lower bound),
    ``feasible``, ``infeasible`` (no trajectory meets the constraints:
    proved by the reference search) or ``unknown``; ``bound`` at most what
    K trajectories cover (with ``until_covered``: what this many cover);
    ``trajectories`` the K asked (None with ``until_covered``);
    ``lower_bound`` the count's lower bound (``until_covered``; None when
    no count can reach the share); ``stopped`` why the suite has fewer
    trajectories than asked or missed the share, else None; ``stats``
    phase times, probes, rounds and the method's figures.
    """

    paths: tuple[tuple[int, ...], ...]
    reference: Reference
    status: str
    bound: CoverBound
    trajectories: int | None = None
    lower_bound: int | None = None
    stopped: str | None = None
    stats: dict = field(default_factory=dict)


class _Clock:
    """The time left, on the wall clock or (deterministic) on a work clock."""

    def __init__(self, limit_s: float, deterministic: bool):
        self.limit_s = limit_s
        self.deterministic = deterministic
        self.began = time.perf_counter()
        self.work_s = 0.0
        grace = DETERMINISTIC_GRACE if deterministic else 1.0
        self.wall_deadline = self.began + grace * limit_s

    def elapsed(self) -> float:
        return self.work_s if self.deterministic else time.perf_counter() - self.began

    def left(self) -> float:
        wall = self.wall_deadline - time.perf_counter()
        return min(self.limit_s - self.elapsed(), wall) - _MARGIN_S

    def charge(self, seconds: float) -> None:
        self.work_s += seconds


@dataclass
class _Candidate:
    path: tuple[int, ...]
    cost: float
    gain: float
    mask: np.ndarray


class _Suite:
    """The state of one search: the instance, the items, the clock."""

    def __init__(self, graph: Graph, cover: Coverage, options: SearchOptions, request: SuiteRequest,
                 on_progress=None):
        self.graph = graph
        self.cover = cover
        self.options = options
        self.request = request
        self.problem = search_problem(graph, options)
        self.clock = _Clock(request.time_limit_s, request.deterministic)
        self.on_progress = on_progress
        self.stats: dict = {"probes": 0, "steps": 0}
        arcs = self.problem.arcs
        cost = np.where(arcs, self.problem.cost, 0.0)
        self.cost_scale = float(cost[arcs].mean()) if arcs.any() else 1.0
        self.scaled_cost = cost / (self.cost_scale or 1.0)
        self.threshold = options.min_cost

    # -- one trajectory ---------------------------------------------------

    def candidate(self, path, residual: np.ndarray) -> _Candidate | None:
        """``path`` judged exactly: its cost and gain, or None when it misses the threshold."""
        path = tuple(int(v) for v in path)
        if not path:
            return None
        try:
            cost = check_path(self.graph, path, replace(self.options, min_cost=self.threshold))
        except PathError:
            return None
        mask = self.cover.mask_of(path)
        return _Candidate(path, cost, float(np.sum(residual[mask])), mask)

    def arc_gains(self, residual: np.ndarray) -> np.ndarray:
        """``(m, m) float``: the gain of each arc (its item's, and half of each end node's)."""
        cover = self.cover
        padded = np.append(residual, 0.0)  # index -1: no item, no gain
        gains = padded[cover.arc_item]
        node = padded[cover.node_item]
        if node.any():
            gains = gains + 0.5 * (node[:, None] + node[None, :])
        return np.where(self.problem.arcs, gains, 0.0)

    def probe(self, gains: np.ndarray, lam: float, budget_s: float) -> tuple[int, ...]:
        """The heuristic's path on arc weights ``gains + lam x scaled cost``."""
        problem = self.problem
        weights = np.where(problem.arcs, gains + lam * self.scaled_cost, np.nan)
        weighted = replace(problem, cost=weights, symmetric=symmetric_costs(weights))
        counts: dict = {}
        budget: dict = {"stop": self.options.stop}
        if self.request.deterministic:
            rate = STEP_NODES_PER_S / max(problem.m, 1)
            budget.update(max_steps=max(int(rate * budget_s), 10), deadline=self.clock.wall_deadline)
        else:
            budget.update(deadline=min(time.perf_counter() + max(budget_s, 0.0), self.clock.wall_deadline))
        path = heuristic_path(weighted, counts=counts, **budget)
        self.stats["probes"] += 1
        self.stats["steps"] += counts.get("steps", 0)
        if self.request.deterministic:
            self.clock.charge(counts.get("steps", 0) / rate)
        return path

    def best_for(self, residual: np.ndarray, budget_s: float, extra=()) -> _Candidate | None:
        """The best trajectory found for ``residual`` item weights within ``budget_s``.

        The Lagrangian scheme of the module's contract; ``extra`` paths are
        candidates too. Ties of gain go to the costlier path.
        """
        found = [c for c in (self.candidate(p, residual) for p in extra) if c is not None]
        gains = self.arc_gains(residual)
        exact = self.subproblem_exact
        if gains.any():
            scale = float(gains[gains > 0].mean())
            gains = gains / scale
            per_probe = budget_s * (_PROBE_SHARE if exact else 1.0) / _EXPECTED_PROBES
            first = self.candidate(self.probe(gains, _LAMBDA_FIRST, per_probe), residual)
            if first is not None:
                found.append(first)
            else:
                low, high = _LAMBDA_FIRST, None
                lam = _LAMBDA_START
                while lam <= _LAMBDA_MAX and not requested(self.options.stop):
                    c = self.candidate(self.probe(gains, lam, per_probe), residual)
                    if c is not None:
                        found.append(c)
                        high = lam
                        break
                    low = lam
                    lam *= _LAMBDA_GROWTH
                for _ in range(_BISECTIONS if high is not None else 0):
                    mid = math.sqrt(low * high)
                    c = self.candidate(self.probe(gains, mid, per_probe), residual)
                    if c is None:
                        low = mid
                    else:
                        found.append(c)
                        high = mid
        best = max(found, key=lambda c: (c.gain, c.cost)) if found else None
        if exact and residual.any() and not requested(self.options.stop):
            better = self.exact_one(residual, best, budget_s * (1 - _PROBE_SHARE))
            if better is not None and (best is None or (better.gain, better.cost) > (best.gain, best.cost)):
                best = better
        return best

    @property
    def subproblem_exact(self) -> bool:
        """The one-trajectory CP-SAT model follows the probes (loop-free open paths, small)."""
        problem = self.problem
        return (self.request.subproblem_model and problem.max_visits == 1 and not problem.closed
                and int(problem.arcs.sum()) <= SUBPROBLEM_MAX_ARCS)

    def exact_one(self, residual: np.ndarray, best: "_Candidate | None", budget_s: float):
        """The one-trajectory model's path for ``residual``, hinted with ``best``."""
        from .exact import exact_suite

        cover = replace(self.cover, weights=residual)
        hint = (best.path,) if best is not None else ()
        limit = max(min(budget_s, self.clock.left()), 0.01)
        answer = exact_suite(self.problem, cover, 1, self.threshold, hint, limit,
                             self.request.deterministic, self.request.workers, self.options.stop,
                             EXACT_PARAMETERS)
        self.stats["subproblem_models"] = self.stats.get("subproblem_models", 0) + 1
        if self.request.deterministic:
            self.clock.charge(answer.work_s)
        if not answer.paths:
            return None
        return self.candidate(answer.paths[0], residual)

    # -- the phases -------------------------------------------------------

    def reference(self, share: float) -> Reference:
        """The best single trajectory (CP-SAT) and the threshold it sets."""
        quality = self.request.min_quality
        if quality <= 0 and self.options.min_cost <= 0:
            return Reference(None, "none", None, 0.0)
        t = time.perf_counter()
        limit = max(share * self.clock.left(), 0.05) if not self.request.deterministic else \
            share * self.request.time_limit_s
        options = replace(self.options, time_limit_s=limit, deterministic=self.request.deterministic,
                          workers=self.request.workers, on_progress=None)
        solution = get_solver("cpsat")(self.graph, options)
        try:
            check_solution(self.graph, options, solution)
        except (PathError, SolutionError) as exc:
            raise SolverError(f"the cpsat solver returned a broken answer: {exc}") from exc
        if self.request.deterministic:
            self.clock.charge(limit if solution.stats.get("work_s") is None else
                              float(solution.stats["work_s"]))
        self.stats["reference_s"] = round(time.perf_counter() - t, 6)
        if not solution.path:
            return Reference(solution, "none", None, self.options.min_cost)
        if quality <= 0:
            return Reference(solution, "none", None, self.options.min_cost)
        if solution.status == "optimal":
            kind, value = "optimum", solution.cost
        else:
            kind, value = "bound", solution.bound
            if solution.cost < quality * value - cost_tolerance(len(solution.path) - 1):
                kind, value = "best found", solution.cost
        return Reference(solution, kind, value, max(self.options.min_cost, quality * value))

    def report(self, covered_weight: float, bound: float | None) -> None:
        if self.on_progress is not None:
            self.on_progress(Progress(self.clock.elapsed(), covered_weight, bound))


def search_suite(graph: Graph, cover: Coverage, options: SearchOptions, request: SuiteRequest,
                 on_progress=None) -> SuiteSearch:
    """The trajectories of a suite (see the module's contract).

    Parameters
    ----------
    graph : Graph
    cover : Coverage
        The items to cover (:func:`robtest.suite.coverage.coverage_of`).
    options : SearchOptions
        The scene's constraints (start, end, min_cost, max_visits; its
        ``time_limit_s`` is not read: ``request`` has the suite's).
    request : SuiteRequest
    on_progress : callable, optional
        Receives a :class:`~robtest.solve.Progress` whose ``cost`` is the
        weight covered and ``bound`` the proved bound on it.

    Returns
    -------
    SuiteSearch

    Raises
    ------
    InfeasibleError
        ``start`` or ``end`` is not a point index, or ``max_visits`` < 1.
    SolverError
        The reference search's answer fails the validator (a solver's bug).
    """
    state = _Suite(graph, cover, options, request, on_progress)
    if request.until_covered is not None:
        return _until_covered(state)
    return _k_trajectories(state)


def _k_trajectories(state: _Suite) -> SuiteSearch:
    request, cover, clock = state.request, state.cover, state.clock
    k = int(request.trajectories or 1)
    reference = state.reference(_REFERENCE_SHARE)
    state.threshold = reference.threshold
    single = reference.solution.bound if reference.solution is not None else None
    bound = cover_bound(cover, state.problem, k, single)
    status = _hopeless(reference)
    if status is not None:
        return SuiteSearch((), reference, status, bound, k, stats=state.stats)
    state.report(0.0, bound.weight)
    stopped = None

    # greedy
    t = time.perf_counter()
    greedy_end = clock.elapsed() + _GREEDY_SHARE * max(clock.left(), 0.0)
    chosen: list[_Candidate] = []
    covered = np.zeros(cover.size, dtype=bool)
    extra = (reference.solution.path,) if reference.solution is not None else ()
    for index in range(k):
        if requested(state.options.stop):
            stopped = "interrupted"
            break
        residual = np.where(covered, 0.0, cover.weights)
        if not residual.any():
            stopped = f"the first {index} trajectories cover every reachable item"
            break
        budget = max(greedy_end - clock.elapsed(), 0.0) / (k - index)
        best = state.best_for(residual, budget, extra)
        if best is None or best.gain <= 0:
            stopped = (f"no trajectory found that adds to the first {index} within the constraints"
                       if index else "no trajectory found within the constraints")
            break
        chosen.append(best)
        covered |= best.mask
        state.report(cover.weight(covered), bound.weight)
    state.stats["greedy_s"] = round(time.perf_counter() - t, 6)

    # re-optimisation, one trajectory at a time against the others
    t = time.perf_counter()
    use_exact = _exact_applies(state, k)
    share = _IMPROVE_SHARE if use_exact else 1.0
    improve_end = clock.elapsed() + share * max(clock.left(), 0.0)
    rounds = 0
    while request.improve and chosen and rounds < _MAX_ROUNDS and clock.elapsed() < improve_end:
        changed = False
        for index in range(len(chosen)):
            if requested(state.options.stop):
                break
            counts = np.sum([c.mask for c in chosen], axis=0)
            others = counts - chosen[index].mask > 0
            residual = np.where(others, 0.0, cover.weights)
            budget = max(improve_end - clock.elapsed(), 0.0) / len(chosen)
            mine = state.candidate(chosen[index].path, residual)
            best = state.best_for(residual, budget, extra=(chosen[index].path,))
            if best is not None and best.gain > mine.gain + _gain_tolerance(cover, best):
                chosen[index] = best
                changed = True
        rounds += 1
        if not changed:
            break
    state.stats["rounds"] = rounds
    state.stats["improve_s"] = round(time.perf_counter() - t, 6)

    paths = [c.path for c in chosen]
    proved = None
    if use_exact and paths and not requested(state.options.stop):
        from .exact import exact_suite

        t = time.perf_counter()
        exact = exact_suite(state.problem, cover, k, state.threshold, paths,
                            max(clock.left(), 0.01), request.deterministic, request.workers,
                            state.options.stop, EXACT_PARAMETERS)
        state.stats["exact_s"] = round(time.perf_counter() - t, 6)
        state.stats["exact_status"] = exact.status
        if request.deterministic:
            clock.charge(exact.work_s)
        # the model rounds costs to integers: a path just below the threshold may slip in
        zero = np.zeros(cover.size)
        valid = [p for p in exact.paths if state.candidate(p, zero) is not None]
        if valid:
            mine = cover.weight(_union(cover, paths))
            if cover.weight(_union(cover, valid)) > mine + _gain_tolerance(cover, None):
                paths = valid
        if exact.bound is not None and exact.bound < bound.weight:
            bound = replace(bound, weight=exact.bound, weight_by="exact model")
        proved = exact.status == "optimal" and len(valid) == len(exact.paths)
    paths = _in_suite_order(cover, state.problem, paths)
    weight = cover.weight(_union(cover, paths))
    state.report(weight, bound.weight)
    if proved or weight >= bound.weight - _gain_tolerance(cover, None):
        status = "optimal"
    else:
        status = "feasible" if paths else "unknown"
    if len(paths) < k and stopped is None:
        stopped = "the others cover everything the rest would add"
    state.stats["elapsed_s"] = round(clock.elapsed(), 6)
    return SuiteSearch(tuple(paths), reference, status, bound, k, None, stopped, state.stats)


def _until_covered(state: _Suite) -> SuiteSearch:
    request, cover, clock = state.request, state.cover, state.clock
    share = float(request.until_covered)
    reference = state.reference(_UNTIL_REFERENCE_SHARE)
    state.threshold = reference.threshold
    lower = count_lower_bound(cover, state.problem, share)
    status = _hopeless(reference)
    if status is not None:
        return SuiteSearch((), reference, status, cover_bound(cover, state.problem, 1),
                           None, lower, stats=state.stats)
    need = math.ceil(share * cover.size - 1e-9)
    covered = np.zeros(cover.size, dtype=bool)
    chosen: list[_Candidate] = []
    extra = (reference.solution.path,) if reference.solution is not None else ()
    stopped = None
    t = time.perf_counter()
    while int(covered.sum()) < need:
        if requested(state.options.stop):
            stopped = "interrupted"
            break
        if clock.left() <= 0:
            stopped = "the time limit"
            break
        still = count_lower_bound(cover, state.problem, share, covered)
        if still is None:
            stopped = "items no trajectory can cover"
            break
        budget = clock.left() / max(still, 1)
        residual = np.where(covered, 0.0, 1.0)  # the count: every item alike
        best = state.best_for(residual, budget, extra)
        if best is None or best.gain <= 0:
            stopped = "no trajectory found that adds to the others within the constraints"
            break
        chosen.append(best)
        covered |= best.mask
        state.report(float(covered.sum()), float(need))
    state.stats["cover_s"] = round(time.perf_counter() - t, 6)
    paths = _without_redundant(cover, [c.path for c in chosen])
    state.stats["dropped"] = len(chosen) - len(paths)
    paths = _in_suite_order(cover, state.problem, paths)
    bound = cover_bound(cover, state.problem, max(len(paths), 1),
                        reference.solution.bound if reference.solution is not None else None)
    if not paths:
        status = "unknown"
    elif stopped is None and lower is not None and len(paths) <= lower:
        status = "optimal"
    else:
        status = "feasible"
    state.stats["elapsed_s"] = round(clock.elapsed(), 6)
    return SuiteSearch(tuple(paths), reference, status, bound, None, lower, stopped, state.stats)


def _hopeless(reference: Reference) -> str | None:
    """``infeasible``/``unknown`` when the reference search found no trajectory, else None."""
    solution = reference.solution
    if solution is None or solution.path:
        return None
    return "infeasible" if solution.status == "infeasible" else "unknown"


def _exact_applies(state: _Suite, k: int) -> bool:
    """The exact model can run: asked for, loop-free open paths, small enough."""
    problem = state.problem
    return (state.request.exact and problem.max_visits == 1 and not problem.closed
            and k * int(problem.arcs.sum()) <= EXACT_MAX_LITERALS)


def _gain_tolerance(cover: Coverage, candidate) -> float:
    """Gains closer than this are equal (float sums of costs; counts are exact)."""
    return 1e-9 * max(cover.total, 1.0)


def _union(cover: Coverage, paths) -> np.ndarray:
    mask = np.zeros(cover.size, dtype=bool)
    for path in paths:
        mask |= cover.mask_of(path)
    return mask


def _without_redundant(cover: Coverage, paths: list) -> list:
    """``paths`` without those whose items the others all cover (the latest dropped first)."""
    masks = [cover.mask_of(p) for p in paths]
    counts = np.sum(masks, axis=0) if masks else np.zeros(cover.size, dtype=int)
    keep = list(range(len(paths)))
    for index in reversed(range(len(paths))):
        if masks[index].any() and np.all(counts[masks[index]] >= 2):
            counts = counts - masks[index]
            keep.remove(index)
    return [paths[i] for i in keep]


def _in_suite_order(cover: Coverage, problem: Problem, paths: list) -> list:
    """``paths`` ordered greedily: each next one adds the most weight to those before
    (ties: the costlier, then the earlier); trajectories adding nothing are left out."""
    left = list(range(len(paths)))
    masks = [cover.mask_of(p) for p in paths]
    costs = [problem.path_cost(p) for p in paths]
    covered = np.zeros(cover.size, dtype=bool)
    order = []
    while left:
        gains = [cover.weight(masks[i] & ~covered) for i in left]
        best = max(range(len(left)), key=lambda j: (gains[j], costs[left[j]], -left[j]))
        if gains[best] <= 0:
            break
        index = left.pop(best)
        order.append(index)
        covered |= masks[index]
    return [paths[i] for i in order]
