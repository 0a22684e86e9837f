"""The paper's "revised DFS": depth-first branch and bound over trajectories.

Contract: :func:`solve_dfs` explores every trajectory the options allow
(fixed start and end, ``max_visits`` visits per point in any of its nodes,
no move used twice) depth first, trying the costliest move first, and cuts
a branch as soon as an optimistic completion cannot beat the best
trajectory found so far (nor reach ``min_cost``). The optimistic completion
of a partial trajectory ending at node ``u`` adds, for every point ``p``
that may still be entered ``r_p`` more times, the ``r_p`` costliest
positive moves into its nodes that are still unused and leave ``u`` or a
node of a point that may still be entered: every future move enters some
point and leaves ``u`` or a node entered later, so no completion costs
more. The bound never increases down the tree. A closed loop (``start ==
end``) ends with a move back to its first node, which is not a visit: the
completion adds the costliest such move still possible, and a branch with
none is dead.

Status: ``optimal`` when the tree is exhausted, or when the branches left
open cannot beat the best trajectory (``bound`` = ``cost``);
``infeasible`` when it is exhausted with nothing reaching ``min_cost``;
``feasible`` when time runs out with a trajectory in hand, ``bound`` then
being the largest optimistic value over the unexplored branches (the best
cost if larger); ``unknown`` when time runs out with nothing found.

The search is deterministic; only the time limit can cut it at different
places on different runs. With ``options.deterministic`` the budget is
counted in explored moves, ``time_limit_s * WORK_PER_SECOND / m`` of them
(each move costs a scan of the ``m`` nodes' moves for its bound), so that the
answer is the same on every run; the wall clock stops it only at
:data:`~robtest.solve.model.DETERMINISTIC_GRACE` times ``time_limit_s``, on
a machine far too slow for that budget (``stats["clock_cut"]``). Costs are
summed in float64; the path's cost is exact to a few ulps.
"""

from __future__ import annotations

import math
import time

from ..graph.model import Graph
from .model import DETERMINISTIC_GRACE, Progress, SearchOptions, Solution
from .problem import search_problem
from .stopping import requested

__all__ = ["solve_dfs", "WORK_PER_SECOND"]

#: Explored moves times points per second of time limit in deterministic
#: mode: about a third of the 7e6 to 9e6 measured on a shared 2-core
#: machine from 13 to 300 points, so that the wall clock seldom cuts first.
WORK_PER_SECOND = 2_500_000

#: Explored moves between two looks at the clock.
_CLOCK_EVERY = 512

#: Seconds between two progress reports that bring no new trajectory.
_PROGRESS_EVERY_S = 0.25

#: Share of the time limit (at most _UNWIND_MAX_S) that may be spent after it
#: on tightening the bound over the unexplored branches.
_UNWIND_SHARE = 0.05
_UNWIND_MAX_S = 0.25


def solve_dfs(graph: Graph, options: SearchOptions) -> Solution:
    """Maximum-cost trajectory by depth-first branch and bound.

    Parameters
    ----------
    graph : Graph
        ``cost`` ``(n, n) float``, NaN where there is no arc.
    options : SearchOptions
        ``start``, ``end``, ``min_cost``, ``max_visits``, ``time_limit_s``,
        ``deterministic``, ``on_progress`` and ``stop`` (looked at every
        512 moves) are used; ``workers`` and ``seed`` are not (the search is
        sequential and has no randomness).

    Returns
    -------
    Solution
        ``solver="dfs"``; ``stats`` holds ``moves`` (explored moves),
        ``time_s`` and ``complete`` (the tree was exhausted).

    Raises
    ------
    InfeasibleError
        ``start`` or ``end`` is not a point index, or ``max_visits`` < 1.

    Examples
    --------
    >>> import numpy as np
    >>> from robtest.graph.model import Graph
    >>> cost = np.array([[np.nan, 1.0, 5.0], [2.0, np.nan, 1.0], [np.nan, 3.0, np.nan]])
    >>> g = Graph(("a", "b", "c"), np.zeros((3, 3)), cost,
    ...           np.where(np.isnan(cost), 0, -1), ("cost",))
    >>> s = solve_dfs(g, SearchOptions())
    >>> s.status, s.path, s.cost
    ('optimal', (0, 2, 1), 8.0)
    """
    return _Search(graph, options).run()


class _Search:
    """State of one depth-first search; plain Python lists in the inner loop."""

    def __init__(self, graph: Graph, options: SearchOptions):
        self.options = options
        self.t0 = time.perf_counter()
        grace = DETERMINISTIC_GRACE if options.deterministic else 1.0
        self.deadline = self.t0 + grace * max(0.0, options.time_limit_s)
        self.clock_cut = False
        self.move_budget = (
            int(options.time_limit_s * WORK_PER_SECOND / max(graph.n, 1))
            if options.deterministic
            else None
        )
        problem = search_problem(graph, options)
        n = problem.m
        self.n = n
        arcs = problem.arcs.tolist()
        cost = problem.cost.tolist()
        self.group = group = problem.groups.tolist()
        # successors (node, cost, its point) costliest first: the first dive
        # is the greedy trajectory
        self.succ = [
            sorted(
                ((v, cost[u][v], group[v]) for v in range(n) if arcs[u][v]),
                key=lambda vc: (-vc[1], vc[0]),
            )
            for u in range(n)
        ]
        # positive moves into each point's nodes costliest first, for the
        # optimistic completion: (cost, from node, its point, to node), or
        # (cost, from node) when node k is point k (the inner loop's speed)
        self.grouped = group != list(range(n))
        incoming: list[list] = [[] for _ in range(problem.n_points)]
        for v in range(n):
            incoming[group[v]].extend(
                (cost[w][v], w, group[w], v) for w in range(n) if arcs[w][v] and cost[w][v] > 0
            )
        self.pred = [sorted(moves, key=lambda m: (-m[0], m[1], m[3])) for moves in incoming]
        if not self.grouped:
            self.pred = [[(c, w) for c, w, _, _ in moves] for moves in self.pred]
        self.closed = problem.closed
        # every move into each node costliest first (the return of a loop)
        self.into = [
            sorted(((cost[w][v], w, group[w]) for w in range(n) if arcs[w][v]), key=lambda m: (-m[0], m[1]))
            for v in range(n)
        ] if self.closed else []
        self.home = -1  # the first node of the current closed loop
        self.starts = problem.nodes_of(options.start).tolist() if options.start is not None else range(n)
        self.remaining = [options.max_visits] * problem.n_points
        self.used = [[False] * n for _ in range(n)]
        self.best_cost: float | None = None
        self.best_path: tuple[int, ...] = ()
        self.moves = 0
        self.interrupted = False
        self.next_progress = self.t0 + _PROGRESS_EVERY_S
        # the open path of the current start, per depth: point, cost so far,
        # next child to try and optimistic value (kept for unexplored_bound)
        self.path: list[int] = []
        self.path_cost: list[float] = []
        self.index: list[int] = []
        self.value: list[float] = []
        self.later_roots_value = -math.inf

    # -- bounds -------------------------------------------------------------

    def optimistic_rest(self, u: int) -> float:
        """Upper bound on what any completion of a trajectory now at ``u`` adds."""
        if self.grouped:
            return self.optimistic_rest_grouped(u)
        remaining = self.remaining
        total = 0.0
        if self.options.max_visits == 1:
            # loop-free: a move into an unvisited point is necessarily unused
            for v, incoming in enumerate(self.pred):
                if remaining[v]:
                    for c, w in incoming:
                        if w == u or remaining[w]:
                            total += c
                            break
            return total
        used = self.used
        for v, incoming in enumerate(self.pred):
            r = remaining[v]
            if r:
                for c, w in incoming:
                    if (w == u or remaining[w]) and not used[w][v]:
                        total += c
                        r -= 1
                        if not r:
                            break
        return total

    def optimistic_rest_grouped(self, u: int) -> float:
        """:meth:`optimistic_rest` when points have several nodes."""
        remaining = self.remaining
        total = 0.0
        if self.options.max_visits == 1:
            for p, incoming in enumerate(self.pred):
                if remaining[p]:
                    for c, w, gw, _ in incoming:
                        if w == u or remaining[gw]:
                            total += c
                            break
            return total
        used = self.used
        for p, incoming in enumerate(self.pred):
            r = remaining[p]
            if r:
                for c, w, gw, v in incoming:
                    if (w == u or remaining[gw]) and not used[w][v]:
                        total += c
                        r -= 1
                        if not r:
                            break
        return total

    def child_value(self, v: int, cost_v: float) -> float | None:
        """Optimistic value of a branch just entered at ``v``; None if it is dead."""
        if self.closed:
            back = self.best_return(v)
            return None if back is None else cost_v + self.optimistic_rest(v) + back
        end = self.options.end
        if end is not None and not self.remaining[end]:
            # the end can no longer be entered: only a node of the end counts
            return cost_v if self.group[v] == end else None
        return cost_v + self.optimistic_rest(v)

    def best_return(self, u: int) -> float | None:
        """The costliest unused move back to the loop's first node from ``u`` or
        a node that may still be entered; None when there is none."""
        remaining, used, home = self.remaining, self.used, self.home
        for c, w, gw in self.into[home]:
            if (w == u or remaining[gw]) and not used[w][home]:
                return c
        return None

    # -- bookkeeping -------------------------------------------------------

    def enter(self, u: int | None, v: int) -> None:
        self.remaining[self.group[v]] -= 1
        if u is not None:
            self.used[u][v] = True

    def leave(self, u: int | None, v: int) -> None:
        self.remaining[self.group[v]] += 1
        if u is not None:
            self.used[u][v] = False

    def offer(self, path: list[int], cost: float) -> bool:
        """Keep ``path`` if it is a complete trajectory better than the best."""
        end = self.options.end
        if self.closed and (len(path) < 2 or path[-1] != path[0]):
            return False
        if not self.closed and end is not None and self.group[path[-1]] != end:
            return False
        if cost < self.options.min_cost:
            return False
        if self.best_cost is None or cost > self.best_cost:
            self.best_cost = cost
            self.best_path = tuple(path)
            self.report(None)
            return True
        return False

    def report(self, bound: float | None) -> None:
        callback = self.options.on_progress
        if callback is not None:
            callback(Progress(time.perf_counter() - self.t0, self.best_cost, bound))

    def out_of_budget(self) -> bool:
        if self.move_budget is not None and self.moves >= self.move_budget:
            return True
        if requested(self.options.stop):
            self.interrupted = True
            return True
        now = time.perf_counter()
        if now >= self.deadline:
            self.clock_cut = self.move_budget is not None
            return True
        if now >= self.next_progress:
            self.next_progress = now + _PROGRESS_EVERY_S
            self.report(self.cheap_bound())
        return False

    def cheap_bound(self) -> float:
        """A bound for progress reports: the current start's value covers its tree."""
        values = [self.later_roots_value, self.value[0]]
        if self.best_cost is not None:
            values.append(self.best_cost)
        return max(values)

    def floor(self) -> float:
        """A branch whose optimistic value is at or below this cannot help."""
        if self.best_cost is not None:
            return self.best_cost
        return math.nextafter(self.options.min_cost, -math.inf)

    # -- search ------------------------------------------------------------

    def run(self) -> Solution:
        options = self.options
        root_values = []
        for s in self.starts:
            self.home = s
            self.enter(None, s)
            value = self.child_value(s, 0.0)
            self.leave(None, s)
            if value is not None:
                root_values.append((value, s))
        # most promising start first, ties by index: a good early incumbent
        root_values.sort(key=lambda vs: (-vs[0], vs[1]))

        open_roots = []
        for k, (value, s) in enumerate(root_values):
            if value <= self.floor():
                continue
            self.later_roots_value = root_values[k + 1][0] if k + 1 < len(root_values) else -math.inf
            self.home = s
            if not self.explore(s):
                open_roots = root_values[k + 1:]
                break
        else:
            return self.finish("optimal" if self.best_cost is not None else "infeasible", None)

        bound = self.unexplored_bound(open_roots)
        if self.best_cost is not None:
            # every open branch may be covered by the best already: proved
            status = "optimal" if bound <= self.best_cost else "feasible"
            return self.finish(status, max(bound, self.best_cost))
        if bound < options.min_cost:
            return self.finish("infeasible", None)
        return self.finish("unknown", bound)

    def explore(self, s: int) -> bool:
        """Search every trajectory from ``s``; False when the budget ran out.

        On False, ``self.path``/``self.index``/``self.value`` keep the open
        state for :meth:`unexplored_bound`.
        """
        succ = self.succ
        remaining = self.remaining
        used = self.used
        closed = self.closed
        end = None if closed else self.options.end
        home = s if closed else -1  # the move back to it closes a loop
        self.enter(None, s)
        path = [s]
        path_cost = [0.0]
        index = [0]
        value = [self.child_value(s, 0.0)]
        self.path, self.path_cost, self.index, self.value = path, path_cost, index, value
        self.offer(path, 0.0)
        if end is not None and not remaining[end]:
            self.leave(None, s)  # the end is reached and cannot be left and re-entered
            return True
        floor = self.floor()
        while path:
            u = path[-1]
            i = index[-1]
            children = succ[u]
            while i < len(children):
                v, c, gv = children[i]
                i += 1
                if (remaining[gv] or v == home) and not used[u][v]:
                    break
            else:
                path.pop()
                path_cost.pop()
                index.pop()
                value.pop()
                self.leave(path[-1] if path else None, u)
                continue
            index[-1] = i
            self.moves += 1
            if not self.moves % _CLOCK_EVERY and self.out_of_budget():
                index[-1] = i - 1  # v is not explored yet
                return False
            cost_v = path_cost[-1] + c
            if v == home:
                path.append(v)  # the loop closes here: the return is no visit
                if self.offer(path, cost_v):
                    floor = cost_v
                path.pop()
                if not remaining[gv]:
                    continue
            remaining[gv] -= 1
            used[u][v] = True
            path.append(v)
            if not closed and (end is None or gv == end) and self.offer(path, cost_v):
                floor = cost_v
            v_value = self.child_value(v, cost_v)
            if v_value is not None and v_value > floor and (end is None or remaining[end]):
                path_cost.append(cost_v)
                index.append(0)
                value.append(v_value)
                continue
            path.pop()
            remaining[gv] += 1
            used[u][v] = False
        return True

    def unexplored_bound(self, open_roots) -> float:
        """Largest optimistic value over the branches the search left open.

        Replays the open path from its start, taking at each depth the exact
        value of every untried child; stops early when the values found cover
        the rest (values never increase down the tree) or when the time for
        this runs out (then the value of the deepest replayed point covers
        everything below it).
        """
        best = -math.inf if self.best_cost is None else self.best_cost
        bound = max([best] + [value for value, _ in open_roots])
        path, path_cost, index, value = self.path, self.path_cost, self.index, self.value
        for depth in range(len(path) - 1, -1, -1):
            self.leave(path[depth - 1] if depth else None, path[depth])
        stop_at = time.perf_counter() + min(_UNWIND_MAX_S, _UNWIND_SHARE * self.options.time_limit_s)
        remaining, used = self.remaining, self.used
        for depth, u in enumerate(path):
            self.enter(path[depth - 1] if depth else None, u)
            if bound >= value[depth]:
                return bound  # everything below u is covered
            if time.perf_counter() > stop_at:
                return max(bound, value[depth])
            for v, c, gv in self.succ[u][index[depth]:]:
                if v == self.home and self.closed and not used[u][v]:
                    bound = max(bound, path_cost[depth] + c)  # closing the loop there
                if remaining[gv] and not used[u][v]:
                    self.enter(u, v)
                    child = self.child_value(v, path_cost[depth] + c)
                    self.leave(u, v)
                    if child is not None:
                        bound = max(bound, child)
        return bound

    def finish(self, status: str, bound: float | None) -> Solution:
        elapsed = time.perf_counter() - self.t0
        stats = {"moves": self.moves, "time_s": elapsed, "complete": status in ("optimal", "infeasible")}
        if self.clock_cut:
            stats["clock_cut"] = True
        if status == "optimal":
            bound = self.best_cost
        stopped = self.interrupted
        if status in ("optimal", "feasible"):
            solution = Solution(status, self.best_path, self.best_cost, bound, "dfs", stats, stopped)
        else:
            solution = Solution(status, (), None, bound, "dfs", stats, stopped)
        self.report(solution.bound)
        return solution
