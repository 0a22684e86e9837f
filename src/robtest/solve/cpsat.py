"""Maximum-cost trajectory with CP-SAT: one circuit through a depot node.

Contract (see :mod:`robtest.solve.model`): :func:`solve_cpsat` keeps
``options.time_limit_s`` end to end, heuristic, LP and model building
included, and never claims ``optimal`` or a ``bound`` it has not proved.

Model. Circuit nodes are the depot (0) and ``max_visits`` copies of every
graph node; a self-loop on a copy makes it optional, depot -> copy starts
the trajectory and copy -> depot ends it (fixed ends keep only the arcs of
their point's nodes). With ``max_visits`` K > 1 every arc i -> j of the
graph becomes K x K copy arcs of which at most one is used (no move twice),
and copy c + 1 of a node is used only if copy c is (the copies are
interchangeable). A point is visited at most K times: at most K copies of
its nodes are used (with one node per point the copies already say so). A
closed loop (``start == end``) is the circuit itself: the depot stays out
(its self-loop is forced) and some copy of a start node is used.

Costs are scaled to integers at :data:`COST_SCALE` cost units, rounded to
nearest; a trajectory of m moves is then off by at most ``m * COST_SCALE / 2``,
so the reported bound is CP-SAT's bound widened by that much for the longest
possible trajectory, and the reported cost is the path's float cost.

Speed (``CpsatTuning``): a greedy + local-search path is the hint and the
answer if time runs out; for loop-free searches an LP bound
(:mod:`robtest.solve.lpbound`) proves optimality when the LP-guided path
meets it, and otherwise leaves out every arc whose reduced cost shows it
cannot be in a path better than the best known one; each weakly connected
component of the arcs is searched on its own (an arm's configurations
split by IK branch); 8 CP-SAT workers (a portfolio) by default.
:data:`PLAIN` is the bare circuit model, the baseline of ``robtest bench
search``.

Deterministic mode decides on a work clock (local-search steps, LP work,
model size, CP-SAT's deterministic time, each at a measured rate), with one
CP-SAT worker unless ``options.workers`` says otherwise; the wall clock
only stops a run at :data:`~robtest.solve.model.DETERMINISTIC_GRACE` times
the limit. ``options.stop`` ends every phase early
(:mod:`robtest.solve.stopping`).
"""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass, replace

import numpy as np
from ortools.sat.python import cp_model

from ..graph.model import Graph
from ..tolerances import COST_SCALE
from .heuristic import PathImprover, heuristic_path
from .improve import NEIGHBOURS, neighbour_lists
from .lns import Neighbourhoods, relink
from .lpbound import LpBound, lp_bound, simple_bound
from .model import DETERMINISTIC_GRACE, Progress, SearchOptions, Solution
from .problem import Problem, search_problem
from .stopping import call_watching, cp_solver, requested
from .validate import cost_tolerance

__all__ = ["DEFAULT_WORKERS", "CpsatTuning", "OURS", "PLAIN", "solve_cpsat"]

#: CP-SAT workers unless told otherwise: more than the 2 cores of the
#: machines measured, as a portfolio of strategies proved 80-point optima
#: 2-10x faster than one worker per core.
DEFAULT_WORKERS = 8

#: The rates of deterministic mode's work clock, as measured on a 2-core
#: machine at a load of 3-6 (a slower machine takes longer, up to
#: DETERMINISTIC_GRACE times the limit, for the same answer). CP-SAT's
#: deterministic-time units per second, one worker (0.15-0.22 at a load of
#: 6-8, about twice that at 2-3):
DETERMINISTIC_UNITS_PER_S = 0.4

#: Local-search steps x nodes per second (8.6e5 measured at 300 points):
_STEP_POINTS_PER_S = 800_000

#: LP work (nonzeros x rows per round, summed) per second: GLOP got through
#: 4e7-6e7 at a load of 6-7 and 5e7-1e8 at 3-6, from 100 to 1,000 points.
LP_WORK_PER_S = 6e7

#: Shares of the time limit after which the heuristic and the LP stop.
_HEURISTIC_SHARE = 0.15
#: ... the first heuristic's on problems past _STAGED_UP_TO nodes, where the
#: LP-guided path and the neighbourhood searches do better with the time:
_LARGE_FIRST_SHARE = 0.05
_LP_SHARE = 0.45

#: LP solves at most (a deterministic budget).
_LP_ROUNDS = 40

#: Shares of the time limit of one turn of the final iterated local search
#: and of the CP-SAT neighbourhood searches that follow it.
_ILS_SLICE = 0.01
_LNS_SLICE = 0.1

#: Nodes set free in a neighbourhood at first, at least and at most, and
#: CP-SAT's time limit (s) for one neighbourhood.
_LNS_SIZE = 40
_LNS_MIN_SIZE = 8
_LNS_MAX_SIZE = 200
_LNS_STEP_S = 2.0

#: Work (s) counted for building one neighbourhood's model (deterministic mode).
_LNS_BUILD_S = 0.02

#: Largest problem (nodes) whose reduced models CP-SAT searches whole; past
#: it CP-SAT only searches neighbourhoods of the incumbent (at 1,000 points
#: 16 s of staged models improved nothing where neighbourhoods gained 0.05%).
_STAGED_UP_TO = 600

#: Arcs per point in the first CP-SAT stage after the LP.
_CORE_ARCS_PER_POINT = 5

#: Share of the remaining time a CP-SAT stage before the last one may use.
_STAGE_SHARE = 0.3

#: Seconds kept for reading CP-SAT's answer after its time limit.
_MARGIN_S = 0.05

#: Shortest time limit (s) and deterministic budget given to a CP-SAT stage.
_MIN_STAGE_S = 0.01
_MIN_STAGE_UNITS = 1e-3

#: The first stage's depth is at least this fraction of the gap between the
#: LP bound and the best known cost.
_FIRST_DEPTH_SHARE = 1 / 256

#: Model building looks at the clock after this many arcs.
_CLOCK_EVERY = 20_000

#: Seconds per arc to build a model (measured 10-21 us on a loaded 2-core
#: machine; the plain model of 1,000 points, 785,000 arcs, took 7-9 s to
#: build and its CP-SAT run overshot its limit by 15 s).
_BUILD_S_PER_ARC = 1.5e-5


@dataclass(frozen=True)
class CpsatTuning:
    """Which speed levers :func:`solve_cpsat` uses.

    ``hint``: heuristic path as a hint (and answer when time runs out);
    ``lp``: LP bound and reduced-cost arc elimination (loop-free only);
    ``reversal``: with symmetric costs and free ends, search only paths whose
    first point has the smaller index (a path and its reverse cost the
    same), in the models the LP reduced (off: 1.0-1.7x faster at 100-200
    points, but a median 13.5 s against 8.0 s over six 300-point seeds);
    ``workers``: CP-SAT workers on the whole graph when ``options.workers``
    is None (0 lets CP-SAT choose: one per core); ``reduced_workers`` and
    ``reduced_parameters`` (``(name, value)`` pairs): CP-SAT workers and
    parameters on the arcs left by the LP, a small model whose LP is tight,
    where one LP-heavy worker measured fastest; ``components``:
    search each weakly connected component of the arcs on its own (a
    trajectory lies in one; an arm's configurations split by IK branch),
    costliest bound first, skipping those whose bound cannot beat the best
    trajectory found.
    """

    hint: bool = True
    lp: bool = True
    reversal: bool = False
    components: bool = True
    workers: int = DEFAULT_WORKERS
    reduced_workers: int = 1
    reduced_parameters: tuple = (("linearization_level", 2),)


#: Every lever on: what ``robtest plan`` uses.
OURS = CpsatTuning()
#: The plain circuit model with no help, 8 workers (the benchmark's baseline).
PLAIN = CpsatTuning(hint=False, lp=False, components=False)


def solve_cpsat(graph: Graph, options: SearchOptions, tuning: CpsatTuning = OURS) -> Solution:
    """Maximum-cost trajectory of ``graph`` under ``options``.

    Parameters
    ----------
    graph : Graph
        ``cost`` ``(n, n) float``, NaN off the arcs.
    options : SearchOptions
    tuning : CpsatTuning
        Speed levers (default: all on).

    Returns
    -------
    Solution
        ``stats`` holds the time of each phase, the arcs given to CP-SAT and
        what proved the bound.

    Raises
    ------
    InfeasibleError
        ``start`` or ``end`` is not a point index, or ``max_visits`` < 1.

    Examples
    --------
    >>> import numpy as np
    >>> from robtest.solve.validate import check_solution
    >>> c = np.array([[np.nan, 1.0, 5.0], [1.0, np.nan, 2.0], [5.0, 2.0, np.nan]])
    >>> g = Graph(("a", "b", "c"), np.zeros((3, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> s = solve_cpsat(g, SearchOptions(time_limit_s=5))
    >>> s.status, round(s.cost, 6)
    ('optimal', 7.0)
    """
    t0 = time.perf_counter()  # the time contract counts from here
    problem = search_problem(graph, options)
    parts = _relevant_components(problem) if tuning.components else []
    if len(parts) > 1:
        return _ByComponent(problem, parts, options, tuning, t0).run()
    if len(parts) == 1 and parts[0].size < problem.m:
        return _mapped(_Search(problem.restrict(parts[0]), options, tuning, t0=t0).run(), parts[0])
    return _Search(problem, options, tuning, t0=t0).run()


def _relevant_components(problem: Problem) -> list[np.ndarray]:
    """The components holding a node where a trajectory may begin and one
    where it may finish (every trajectory lies in one of them)."""
    return [
        idx for idx in problem.components()
        if problem.start_nodes[idx].any() and problem.end_nodes[idx].any()
    ]


def _mapped(solution: Solution, nodes: np.ndarray) -> Solution:
    """``solution`` of a restricted problem with its path in the graph's node indices."""
    return replace(solution, path=tuple(int(nodes[v]) for v in solution.path))


class _ByComponent:
    """Each component searched on its own, costliest simple bound first.

    A component gets a share of the time left in proportion to its arcs
    among those that may still win (of the time limit when deterministic,
    so that the shares do not depend on the machine) and the best cost
    found so far as its ``min_cost``; one whose bound cannot beat the best
    trajectory is skipped. The time left then goes, in the same way, to a
    second search of each component still open. The bound is the largest
    of the components' proved bounds.
    """

    def __init__(self, problem: Problem, parts: list[np.ndarray], options: SearchOptions,
                 tuning: CpsatTuning, t0: float | None = None):
        self.t0 = time.perf_counter() if t0 is None else t0
        self.problem, self.options, self.tuning = problem, options, tuning
        subs = [problem.restrict(idx) for idx in parts]
        bounds = [simple_bound(sub) for sub in subs]
        order = sorted(range(len(parts)), key=lambda k: (-bounds[k], int(parts[k][0])))
        self.parts = [(parts[k], subs[k]) for k in order]
        self.bounds = [bounds[k] for k in order]  # becomes each component's proved bound
        self.best: Solution | None = None
        self.lps: dict = {}
        self.interrupted = False
        self.stats: dict = {
            "points": problem.m, "arcs": int(problem.arcs.sum()), "components": len(parts),
            "components_searched": 0,
        }

    def run(self) -> Solution:
        """Every component once, costliest bound first; then, with the time
        left, once more each one whose bound still beats the best found."""
        opts = self.options
        self.spent = 0.0  # deterministic mode: the searches' work, in seconds
        arcs = [int(sub.arcs.sum()) + 1 for _, sub in self.parts]
        for k in range(len(self.parts)):
            if not self.open(k):
                continue  # nothing in it beats the best found
            viable = sum(arcs[j] for j in range(k, len(arcs)) if self.open(j))
            if not self.search(k, arcs[k] / viable if not opts.deterministic else arcs[k] / sum(arcs)):
                break
        again = sorted((k for k in range(len(self.parts)) if self.open(k)), key=lambda k: -self.bounds[k])
        for turn, k in enumerate(again):
            if self.open(k):
                rest = sum(arcs[j] for j in again[turn:] if self.open(j))
                if not self.search(k, arcs[k] / rest, left_only=True):
                    break
        return self.answer()

    def open(self, k: int) -> bool:
        """True when component k may still hold something better than the best."""
        bound = self.bounds[k]
        if bound is None:
            return False
        return self.best is None or bound > self.best.cost + cost_tolerance(len(self.best.path))

    def left(self) -> float:
        """Seconds of the time limit left (of work, when deterministic)."""
        used = self.spent if self.options.deterministic else time.perf_counter() - self.t0
        return self.options.time_limit_s - used

    def search(self, k: int, fraction: float, left_only: bool = False) -> bool:
        """Search component k for ``fraction`` of the time left (of the whole
        limit on the deterministic first pass); False when there is no time
        or a stop came."""
        opts = self.options
        if requested(opts.stop):
            self.interrupted = True
            return False
        base = opts.time_limit_s if opts.deterministic and not left_only else self.left()
        share = min(base * fraction, self.left())
        if share <= _MARGIN_S:
            return False
        nodes, sub = self.parts[k]
        floor = opts.min_cost if self.best is None else max(opts.min_cost, self.best.cost)
        sub_options = replace(opts, time_limit_s=share, min_cost=floor, on_progress=self.relay(k))
        search = _Search(sub, sub_options, self.tuning, lp=self.lps.get(k))
        found = _mapped(search.run(), nodes)
        if search.lp is not None:
            self.lps[k] = search.lp  # a second search starts from it
        self.interrupted |= found.interrupted
        self.spent += found.stats.get("work_s", share)
        self.stats["components_searched"] += 1
        for key in ("cpsat_s", "lp_s", "heuristic_s", "guided_s", "build_s"):
            if key in found.stats:
                self.stats[key] = round(self.stats.get(key, 0.0) + found.stats[key], 6)
        if found.path and (self.best is None or found.cost > self.best.cost):
            self.best = found
        # infeasible at min_cost = floor: nothing in it reaches the floor (its
        # bound, if any, is below the floor); both searches' bounds hold
        bound = found.bound
        self.bounds[k] = None if bound is None else min(bound, self.bounds[k])
        return not self.interrupted

    def bound(self) -> float | None:
        """The largest proved bound; None when every component was proved to
        hold nothing that reaches ``min_cost``."""
        values = [b for b in self.bounds if b is not None]
        if self.best is not None:
            values.append(self.best.cost)
        return max(values) if values else None

    def relay(self, k: int):
        """A progress callback for component k that reports the whole search."""
        callback = self.options.on_progress
        if callback is None:
            return None

        def forward(p: Progress) -> None:
            costs = [c for c in (p.cost, self.best.cost if self.best else None) if c is not None]
            others = [b for j, b in enumerate(self.bounds) if j != k and b is not None]
            bound = None if p.bound is None else max([p.bound, *others, *costs])
            callback(Progress(time.perf_counter() - self.t0, max(costs) if costs else None, bound))

        return forward

    def answer(self) -> Solution:
        self.stats["total_s"] = round(time.perf_counter() - self.t0, 6)
        bound = self.bound()
        best = self.best
        stopped = self.interrupted
        if best is None:
            status = "infeasible" if bound is None or bound < self.options.min_cost else "unknown"
            return Solution(status, (), None, bound, "cpsat", self.stats, stopped)
        status = "optimal" if bound - best.cost <= cost_tolerance(len(best.path) - 1) else "feasible"
        return Solution(status, best.path, best.cost, bound, "cpsat", self.stats, stopped)


class _Search:
    """One search of CP-SAT's over a problem: its clocks, incumbent and bound.

    Every decision (a phase's share, whether a stage fits) reads
    :meth:`now`: the wall clock, or in deterministic mode the work done so
    far converted to seconds by the budgets' rates (heuristic steps, LP
    work, model size, CP-SAT's deterministic time), so that the same input
    takes the same decisions on every machine. The wall clock then only
    backs the time contract up, at :data:`DETERMINISTIC_GRACE` times the
    limit.
    """

    def __init__(self, problem: Problem, options: SearchOptions, tuning: CpsatTuning,
                 lp: LpBound | None = None, t0: float | None = None):
        self.t0 = time.perf_counter() if t0 is None else t0
        self.lp = lp  # the LP of an earlier search of the same problem, if any
        self.limit = options.time_limit_s
        self.deterministic = options.deterministic
        grace = DETERMINISTIC_GRACE if options.deterministic else 1.0
        self.deadline = self.t0 + grace * options.time_limit_s  # the wall clock's last word
        self.work_s = 0.0  # deterministic mode: the work done, in seconds of the rates
        self.problem = problem
        n = problem.m
        self.options = options
        self.tuning = tuning
        self.arcs = problem.arcs
        self.cost = problem.cost
        self.best_path: tuple[int, ...] = ()
        self.best_cost = -math.inf
        self.upper = simple_bound(problem) if n else 0.0
        self.stats: dict = {"points": n, "arcs": int(problem.arcs.sum())}
        self.used_units = 0.0  # CP-SAT deterministic time spent so far
        self.interrupted = False
        self.improver: PathImprover | None = None
        self.lns_size = 0
        self.lns_overhead = 0.0  # seconds a neighbourhood takes beyond CP-SAT's time limit
        self.picker = None
        self._allowed = None
        self._candidates = None
        # Every path better than the best known one has its reverse in the
        # reduced arc sets too (same cost, same reduced-cost argument), so
        # half of the orientations can go.
        self.reversible = (
            tuning.reversal and options.start is None and options.end is None and problem.symmetric
        )

    # -- clocks ------------------------------------------------------------

    def elapsed(self) -> float:
        """Wall-clock seconds since the start."""
        return time.perf_counter() - self.t0

    def now(self) -> float:
        """Seconds since the start on the clock that decides (see the class)."""
        return self.work_s if self.deterministic else self.elapsed()

    def left(self) -> float:
        """Seconds of the time limit left on the deciding clock."""
        return self.limit - self.now()

    def wall_left(self) -> float:
        """Wall-clock seconds before the time contract's last word."""
        return self.deadline - time.perf_counter()

    def stopped(self) -> bool:
        """True once ``options.stop`` is set (and then for good)."""
        if not self.interrupted and requested(self.options.stop):
            self.interrupted = True
        return self.interrupted

    # -- the incumbent -----------------------------------------------------

    def offer(self, path) -> None:
        """Keep ``path`` if it meets ``min_cost`` and beats the incumbent."""
        if not path:
            return
        value = self.problem.path_cost(path)
        if value >= self.options.min_cost and value > self.best_cost:
            self.best_path, self.best_cost = tuple(int(v) for v in path), value
            self.report(self.upper)

    def report(self, bound: float | None) -> None:
        if self.options.on_progress is not None:
            cost = self.best_cost if self.best_path else None
            self.options.on_progress(Progress(self.elapsed(), cost, bound))

    def tolerance(self) -> float:
        """Bound - cost below which the incumbent counts as proved optimal: the
        project's cost resolution per move (:mod:`robtest.solve.validate`)."""
        return cost_tolerance(len(self.best_path) - 1)

    def answer(self, status: str, bound: float | None) -> Solution:
        self.stats["total_s"] = round(self.elapsed(), 6)
        if self.deterministic:
            self.stats["work_s"] = round(self.work_s, 6)
        if self.deterministic and self.wall_left() <= 2 * _MARGIN_S and not self.interrupted:
            self.stats["clock_cut"] = True  # the wall clock ended it: not deterministic
        if status in ("optimal", "feasible"):
            bound = max(bound, self.best_cost)
            if bound - self.best_cost <= self.tolerance():
                status = "optimal"
            return Solution(status, self.best_path, self.best_cost, bound, "cpsat", self.stats,
                            self.interrupted)
        return Solution(status, (), None, bound, "cpsat", self.stats, self.interrupted)

    def answer_with_incumbent(self, bound: float) -> Solution:
        """Time is up, or nothing better exists: the incumbent, if any, and ``bound``."""
        if self.best_path:
            return self.answer("feasible", bound)
        if bound < self.options.min_cost:
            return self.answer("infeasible", bound)
        return self.answer("unknown", bound)

    # -- the phases --------------------------------------------------------

    def run(self) -> Solution:
        opts = self.options
        n = self.problem.m
        if n == 0:
            return self.answer("infeasible", None)
        if self.tuning.hint and not self.stopped():
            self.heuristic()
        if self.stopped():
            return self.answer_with_incumbent(self.upper)
        if self.tuning.lp and opts.max_visits == 1 and n > 2:
            return self.search_with_lp()
        if self.upper < opts.min_cost:
            return self.answer("infeasible", self.upper)
        status, bound = self.cpsat_stage(self.arcs, self.limit, 1.0, reduced=False)
        return self.conclude(status, bound)

    def heuristic(self, guide: np.ndarray | None = None) -> None:
        """A heuristic path as the incumbent: :data:`_HEURISTIC_SHARE` of the time
        limit from now (a step budget when deterministic), never past the limit."""
        t = time.perf_counter()
        first_share = _HEURISTIC_SHARE if guide is not None or self.problem.m <= _STAGED_UP_TO else _LARGE_FIRST_SHARE
        share = max(min(first_share * self.limit, self.left()), 0.0)
        budget = {"stop": self.options.stop}
        if self.deterministic:
            rate = _STEP_POINTS_PER_S / max(self.problem.m, 1)
            budget.update(max_steps=max(int(rate * share), 10), deadline=self.deadline)
        else:
            budget.update(deadline=min(time.perf_counter() + share, self.deadline))
        counts: dict = {}
        if self.improver is None:
            self.improver = PathImprover(self.problem)
        self.offer(heuristic_path(self.problem, guide=guide, counts=counts, improver=self.improver, **budget))
        if self.deterministic:
            self.work_s += counts.get("steps", 0) / rate
        key = "heuristic_s" if guide is None else "guided_s"
        self.stats[key] = round(time.perf_counter() - t, 6)

    def polish(self) -> None:
        """Improve the incumbent until the time limit (a work budget when
        deterministic), the proof of its optimality or a stop.

        Turns alternate an iterated local search (:data:`_ILS_SLICE` of the
        limit) and CP-SAT large neighbourhood searches (:mod:`robtest.solve.lns`:
        a set of nodes set free, the rest of the path kept in chains, the
        best relinking over the arcs the LP leaves to a better path) for
        :data:`_LNS_SLICE` of the limit; each better trajectory is reported
        as it comes.
        """
        if not self.best_path or not self.tuning.hint:
            return
        t = time.perf_counter()
        if self.improver is None:
            self.improver = PathImprover(self.problem)
        rate = _STEP_POINTS_PER_S / max(self.problem.m, 1)
        rng = random.Random(self.options.seed)
        turn = 0
        while not self.proved() and not self.stopped():
            room = min(self.left(), self.wall_left()) - _MARGIN_S
            if room <= _MARGIN_S:
                break
            share = min(room, max(_ILS_SLICE * self.limit, _MARGIN_S))
            counts: dict = {}
            if self.deterministic:
                budget = {"max_steps": max(int(rate * share), 1), "deadline": self.deadline - _MARGIN_S}
            else:
                budget = {"deadline": time.perf_counter() + share}
            path = self.improver.improve(self.best_path, stop=self.options.stop,
                                         seed=self.options.seed + turn, counts=counts, **budget)
            if self.deterministic:
                self.work_s += max(counts.get("steps", 0), 1) / rate
            self.offer(path)
            self.neighbourhoods(min(self.now() + _LNS_SLICE * self.limit, self.limit), rng)
            turn += 1
        self.stats["polish_s"] = round(self.stats.get("polish_s", 0.0) + time.perf_counter() - t, 6)
        self.stats["polish_turns"] = self.stats.get("polish_turns", 0) + turn

    def neighbourhoods(self, until: float, rng: random.Random) -> None:
        """CP-SAT large neighbourhood searches on the incumbent until ``until``
        (seconds on the deciding clock); the neighbourhood grows while CP-SAT
        proves its optimum fast and shrinks when it cannot."""
        problem = self.problem
        n = problem.m
        size = self.lns_size or min(_LNS_SIZE, n)
        steps = found = 0
        while not self.proved() and not self.stopped():
            # (the model's building and reading take time beside CP-SAT's own;
            # deterministic mode counts them at a fixed rate, never measured)
            overhead = _LNS_BUILD_S if self.deterministic else self.lns_overhead
            room = min(until - self.now(), self.wall_left() - _MARGIN_S) - overhead
            if room <= 2 * _MARGIN_S:
                break
            began = time.perf_counter()
            home = self.best_path[0] if problem.closed else None
            w, lists = self.improver.weights(home)
            if self.picker is None or self.picker[0] != home:
                self.picker = (home, Neighbourhoods(w, lists, rng))
            inner = self.best_path[1:-1] if problem.closed else self.best_path
            tour = np.array([n, *inner, n], dtype=np.int64)
            free = self.picker[1].pick(tour, size)
            placed = set(problem.groups[list(inner)].tolist())
            extra = {u for v in free for u in lists[0][v][:5] + lists[1][v][:5]
                     if u < n and int(problem.groups[u]) not in placed}
            seconds = min(room - _MARGIN_S, _LNS_STEP_S)
            stats: dict = {}
            units = seconds * DETERMINISTIC_UNITS_PER_S if self.deterministic else None
            allowed = self.allowed_arcs(home, w, lists)
            better = relink(w, tour, free, allowed, self.improver.groups,
                            seconds if not self.deterministic else max(self.wall_left() - _MARGIN_S, 0.01),
                            seed=self.options.seed + steps, deterministic_units=units,
                            stop=self.options.stop, stats=stats, extra=sorted(extra))
            steps += 1
            # beside CP-SAT's time limit: building, reading, and CP-SAT's own overrun
            around = time.perf_counter() - began - min(stats.get("solve_s", 0.0), seconds)
            self.lns_overhead = max(0.9 * self.lns_overhead, around)
            self.used_units += stats.get("units", 0.0)
            if self.deterministic:
                self.work_s += stats.get("units", 0.0) / DETERMINISTIC_UNITS_PER_S + _LNS_BUILD_S
            if better is not None:
                found += 1
                body = tuple(int(v) for v in better[1:-1])
                self.offer((home, *body, home) if problem.closed else body)
            elif stats.get("status") == "OPTIMAL":
                size = min(int(size * 1.1) + 1, _LNS_MAX_SIZE, n)
            else:
                size = max(int(size * 0.8), _LNS_MIN_SIZE)
        self.lns_size = size
        self.stats["lns_steps"] = self.stats.get("lns_steps", 0) + steps
        self.stats["lns_found"] = self.stats.get("lns_found", 0) + found
        self.stats["lns_size"] = size

    def allowed_arcs(self, home: int | None, w: np.ndarray, lists) -> np.ndarray:
        """``(m + 1, m + 1) bool``: the arcs a neighbourhood's model may use:
        those of the neighbour lists (best values, and best reduced costs
        with an LP) that a path better than the incumbent may use by the LP's
        reduced costs, and every arc of the depot (or of the loop's home)."""
        key = (self.best_cost, home)
        if self._allowed is not None and self._allowed[0] == key:
            return self._allowed[1]
        n = self.problem.m
        lp = self.lp
        if self._candidates is None or self._candidates[0] != home:
            cand = np.zeros((n + 1, n + 1), dtype=bool)
            sources = [lists]
            if lp is not None and lp.solved:
                score = np.full((n + 1, n + 1), 0.0)
                score[:n, :n] = np.where(np.isfinite(lp.reduced), lp.reduced, -np.inf)
                if home is not None:
                    score[n, :n], score[:n, n] = score[home, :n], score[:n, home]
                sources.append(neighbour_lists(w, NEIGHBOURS, score))
                del score
            for succ, pred in sources:
                for i, row in enumerate(succ):
                    cand[i, row] = True
                for i, row in enumerate(pred):
                    cand[row, i] = True
            cand[n, :] = cand[:, n] = True
            self._candidates = (home, cand)
        allowed = self._candidates[1].copy()
        if lp is not None and lp.solved:
            useful = lp.useful_arcs(max(self.best_cost, self.options.min_cost))
            if home is not None:
                allowed[n, :n] &= useful[home]
                allowed[:n, n] &= useful[:, home]
            allowed[:n, :n] &= useful
        self._allowed = (key, allowed)
        return allowed

    def proved(self) -> bool:
        return bool(self.best_path) and self.upper - self.best_cost <= self.tolerance()

    def search_with_lp(self) -> Solution:
        """LP bound, LP-guided path, then CP-SAT on ever larger sets of arcs.

        Stage k searches the arcs whose reduced cost is at least ``-delta_k``
        (about :data:`_CORE_ARCS_PER_POINT` per point first, then 4x wider
        each time). When a stage proves its optimum and that optimum is
        within ``delta_k`` of the LP bound, no arc left out can be in a
        better path: the optimum is proved. The last stage uses every arc
        that a path better than the best known one may use.
        """
        opts = self.options
        t = time.perf_counter()
        lp_left = _LP_SHARE * self.limit - self.now()
        if self.deterministic:
            # stopped by its work; the wall clock only at the contract's last word
            deadline, work = self.deadline, max(lp_left, 0.0) * LP_WORK_PER_S
        else:
            deadline, work = self.t0 + _LP_SHARE * self.limit, None
        lp = self.lp
        if lp is None:
            lp = self.lp = lp_bound(
                self.problem, deadline=deadline, max_rounds=_LP_ROUNDS,
                deterministic=opts.deterministic, stop=opts.stop, max_work=work,
            )
            if self.deterministic:
                self.work_s += lp.work / LP_WORK_PER_S
        self.upper = min(self.upper, lp.bound)
        self.stats.update(lp_s=round(time.perf_counter() - t, 6), lp_rounds=lp.rounds, lp_cuts=len(lp.cuts))
        self.report(self.upper)
        if self.tuning.hint and self.left() > 0 and not self.stopped():
            self.heuristic(guide=lp.flow)
        if self.upper < opts.min_cost:
            return self.answer("infeasible", self.upper)
        if self.proved():
            self.stats["proved_by"] = "lp"
            return self.answer("optimal", self.upper)
        if self.stopped():
            return self.answer_with_incumbent(self.upper)
        if not lp.solved:
            status, bound = self.cpsat_stage(self.arcs, self.limit, 1.0, reduced=False)
            if status is None:
                self.polish()
            return self.conclude(status, bound)
        if self.problem.m > _STAGED_UP_TO:
            self.stats["mode"] = "neighbourhoods"  # too large for whole models
            self.polish()
            return self.answer_with_incumbent(self.upper)
        delta = max(
            _core_delta(lp.reduced, _CORE_ARCS_PER_POINT * self.problem.m),
            (self.upper - max(self.best_cost, opts.min_cost)) * _FIRST_DEPTH_SHARE,
        )
        stages = 0
        while True:
            threshold = max(self.best_cost, opts.min_cost)
            final = delta >= self.upper - threshold
            keep = lp.useful_arcs(threshold) if final else lp.useful_arcs(self.upper - delta)
            path = np.asarray(self.best_path)
            if path.size > 1:
                keep[path[:-1], path[1:]] = True
                if self.reversible:
                    keep[path[1:], path[:-1]] = True
            stages += 1
            self.stats["stages"] = stages
            self.stats["cpsat_arcs"] = int(keep.sum())
            if final:
                status, bound = self.cpsat_stage(keep, self.limit, 1.0)
                if status is None:
                    self.polish()
                return self.conclude(status, bound)
            until = self.now() + _STAGE_SHARE * max(self.left(), 0.0)
            status, bound = self.cpsat_stage(keep, until, _STAGE_SHARE)
            if status is None or self.stopped():
                self.polish()  # no time for a larger model: the path gets the rest
                return self.answer_with_incumbent(self.upper)
            if status == cp_model.OPTIMAL and self.best_cost >= self.upper - delta:
                self.stats["proved_by"] = "lp+cpsat"
                return self.answer("feasible", min(self.upper, max(bound, self.best_cost)))
            delta *= 4.0

    def cpsat_stage(self, keep: np.ndarray, until: float, share: float, reduced: bool = True):
        """CP-SAT over the arcs ``keep`` until ``until`` (seconds on the deciding
        clock); (status, bound) where ``bound`` holds for every trajectory
        using only those arcs (None without one). Status None: the clock ran
        out (or a stop came) before the search."""
        opts = self.options
        # CP-SAT loads and tears down a large model outside its own clock, in
        # about twice the time it takes to build: keep time for that too.
        load_s = 2 * _BUILD_S_PER_ARC * int(keep.sum()) * opts.max_visits**2
        room = until - self.now()
        if room <= _MARGIN_S + 1.5 * load_s or self.wall_left() <= _MARGIN_S + load_s or self.stopped():
            return None, None  # no time to build the model and let CP-SAT load it
        t = time.perf_counter()
        reversal = reduced and self.reversible
        hint = self.best_path
        if reversal and hint and hint[0] > hint[-1]:
            hint = hint[::-1]
        build_until = self.deadline if self.deterministic else self.t0 + until
        built = _build_model(self.problem, keep, hint, build_until - _MARGIN_S, reversal, opts.stop)
        self.stats["build_s"] = round(self.stats.get("build_s", 0.0) + time.perf_counter() - t, 6)
        if built is None:
            return None, None
        if self.deterministic:
            self.work_s += load_s
        model, arc_vars, arc_nodes, max_moves = built
        widen = 0.5 * max_moves * COST_SCALE
        solver = cp_solver()
        p = solver.parameters
        tuning = self.tuning
        workers = tuning.reduced_workers if reduced else tuning.workers
        if self.deterministic:
            # interleaved workers are deterministic but synchronise in batches
            # of 3 tasks each, which cost 3-4 units however small the budget:
            # one worker (CP-SAT's sequential loop) unless told otherwise
            workers = 1
        p.num_workers = opts.workers if opts.workers is not None else workers
        p.random_seed = opts.seed
        for name, value in tuning.reduced_parameters if reduced else ():
            setattr(p, name, value)
        # (deterministic: the load is in the work already)
        seconds = max(until - self.now() - _MARGIN_S - (0.0 if self.deterministic else load_s), _MIN_STAGE_S)
        if self.deterministic:
            # Only the deterministic budget may end a stage early; the wall
            # clock stops it only at the time contract's last word.
            p.max_deterministic_time = max(seconds * DETERMINISTIC_UNITS_PER_S, _MIN_STAGE_UNITS)
            p.max_time_in_seconds = max(self.wall_left() - _MARGIN_S - load_s, _MIN_STAGE_S)
            p.interleave_search = True
        else:
            p.max_time_in_seconds = seconds
        callback = _Progress(self, widen) if opts.on_progress is not None else None
        t = time.perf_counter()
        status = call_watching(lambda: solver.solve(model, callback), opts.stop, solver.stop_search)
        self.stopped()
        self.used_units += solver.deterministic_time
        if self.deterministic:
            self.work_s += solver.deterministic_time / DETERMINISTIC_UNITS_PER_S
        self.stats["cpsat_units"] = round(self.used_units, 6)
        self.stats["cpsat_s"] = round(self.stats.get("cpsat_s", 0.0) + time.perf_counter() - t, 6)
        self.stats["cpsat_status"] = solver.status_name(status)
        self.stats["workers"] = p.num_workers
        if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE, cp_model.INFEASIBLE, cp_model.UNKNOWN):
            raise RuntimeError(f"CP-SAT rejected the model: {solver.status_name(status)}")
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            values = np.array(solver.response_proto.solution, dtype=np.int64)
            home = self.problem.start_nodes if self.problem.closed else None
            self.offer(_walk(arc_nodes[values[arc_vars] > 0], self.problem.m, home))
        bound = None
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            # (after an UNKNOWN, e.g. stopped in presolve, the field is not a bound)
            bound = solver.best_objective_bound * COST_SCALE + widen
        return status, bound

    def conclude(self, status, bound: float | None) -> Solution:
        """The answer after the last CP-SAT stage, whose arcs hold every
        trajectory better than the best known one (the others cannot be)."""
        if status == cp_model.INFEASIBLE and not self.best_path:
            return self.answer("infeasible", None)
        if status == cp_model.INFEASIBLE:
            bound = self.best_cost  # nothing in the searched arcs meets the best cost
        upper = self.upper if bound is None else min(self.upper, bound)
        return self.answer_with_incumbent(upper)


def _core_delta(reduced: np.ndarray, arcs: int) -> float:
    """The reduced-cost depth that lets about ``arcs`` arcs into the first stage."""
    values = reduced[np.isfinite(reduced)]
    if values.size <= arcs:
        return math.inf
    return float(np.partition(-values, arcs)[arcs])


class _Progress(cp_model.CpSolverSolutionCallback):
    """Forwards each CP-SAT solution to ``options.on_progress``."""

    def __init__(self, search: _Search, widen: float):
        super().__init__()
        self.search = search
        self.widen = widen

    def on_solution_callback(self) -> None:
        s = self.search
        cost = self.objective_value * COST_SCALE
        bound = min(s.upper, self.best_objective_bound * COST_SCALE + self.widen)
        best = max(cost, s.best_cost) if s.best_path else cost
        s.options.on_progress(Progress(s.elapsed(), best, max(bound, best)))


def _build_model(problem: Problem, keep, hint, build_deadline, reversal=False, stop=None):
    """The circuit model over the arcs ``keep``; None when the clock ran out
    (or ``stop`` was set).

    With ``reversal`` the first node's index is at most the last one's.

    Returns
    -------
    (CpModel, arc_vars, arc_nodes, max_moves)
        ``arc_vars`` ``(k,) int`` the variable index of every circuit arc but
        the self-loops, ``arc_nodes`` ``(k, 2) int`` its circuit nodes (0 the
        depot, ``1 + c m + i`` copy c of node i); ``max_moves`` the most
        moves a trajectory of the model can have.
    """
    n = problem.m
    cost = problem.cost
    visits = problem.max_visits
    scaled = np.rint(np.where(keep, cost, 0.0) / COST_SCALE).astype(np.int64)
    a, b = np.nonzero(keep)
    pairs = a.size
    model = cp_model.CpModel()
    circuit: list[tuple[int, int, object]] = []
    lits, coeffs = [], []
    on_path = set(zip(hint[:-1], hint[1:])) if hint else set()
    hinted = set(hint)

    def node(point: int, copy: int) -> int:
        return 1 + copy * n + point

    for k in range(pairs):
        if k % _CLOCK_EVERY == 0 and (time.perf_counter() > build_deadline or requested(stop)):
            return None
        i, j = int(a[k]), int(b[k])
        w = int(scaled[i, j])
        copies = []
        for ci in range(visits):
            for cj in range(visits):
                lit = model.new_bool_var("")
                circuit.append((node(i, ci), node(j, cj), lit))
                copies.append(lit)
                if hint:
                    model.add_hint(lit, ci == 0 and cj == 0 and (i, j) in on_path)
        lits.extend(copies)
        coeffs.extend([w] * len(copies))
        if visits > 1:
            model.add_at_most_one(copies)
    loops = []
    firsts, lasts = [], []
    used_of: list[list] = [[] for _ in range(problem.n_points)]
    starts, ends = problem.start_nodes.tolist(), problem.end_nodes.tolist()
    for i in range(n):
        previous = None
        for c in range(visits):
            used = model.new_bool_var("")
            loops.append((node(i, c), node(i, c), ~used))
            used_of[problem.groups[i]].append(used)
            if previous is not None:
                model.add_implication(used, previous)
            previous = used
            if hint:
                model.add_hint(used, c == 0 and i in hinted)
            if problem.closed:
                continue
            # A trajectory starts at the first copy of its first node.
            if c == 0 and starts[i]:
                first = model.new_bool_var("")
                circuit.append((0, node(i, c), first))
                firsts.append((i, first))
            if ends[i]:
                last = model.new_bool_var("")
                circuit.append((node(i, c), 0, last))
                lasts.append((i, last))
    # A point is visited at most max_visits times, in any of its nodes.
    for used in used_of:
        if len(used) > visits:
            if visits == 1:
                model.add_at_most_one(used)
            else:
                model.add(sum(used) <= visits)
    if problem.closed:
        loops.append((0, 0, model.new_constant(1)))  # the depot stays out
        model.add_bool_or(used_of[problem.start])
    arc_vars = np.array([lit.index for _, _, lit in circuit], dtype=np.int64)
    arc_nodes = np.array([(u, v) for u, v, _ in circuit], dtype=np.int64).reshape(-1, 2)
    model.add_circuit(circuit + loops)
    if reversal:
        model.add(
            cp_model.LinearExpr.weighted_sum([v for _, v in firsts], [i for i, _ in firsts])
            <= cp_model.LinearExpr.weighted_sum([v for _, v in lasts], [i for i, _ in lasts])
        )
    objective = cp_model.LinearExpr.weighted_sum(lits, coeffs)
    model.maximize(objective)
    max_moves = min(pairs, problem.max_moves)
    # Loose by the rounding so that no trajectory meeting min_cost is cut;
    # the float cost of the answer is checked afterwards.
    model.add(objective >= math.ceil(problem.min_cost / COST_SCALE - 0.5 * max(max_moves, 1)))
    return model, arc_vars, arc_nodes, max_moves


def _walk(arcs: np.ndarray, n: int, home: np.ndarray | None = None) -> tuple[int, ...]:
    """The nodes of a circuit solution in order, from its used arcs ``(k, 2)``
    (depot 0; circuit node ``1 + c n + i`` is node i). With ``home``
    ``(n,) bool`` the circuit is a closed loop without the depot, read from
    its first circuit node at a home node and back to it."""
    succ = dict(zip(arcs[:, 0].tolist(), arcs[:, 1].tolist()))
    path = []
    first = 0
    if home is not None:
        at_home = [u for u in sorted(succ) if home[(u - 1) % n]]
        if not at_home:
            return ()
        first = at_home[0]
        path.append((first - 1) % n)
    v = succ.get(first)
    while v is not None and v != first:
        path.append((v - 1) % n)
        v = succ.get(v)
    if home is not None:
        path.append(path[0])
    return tuple(path)
