"""What every solver takes and returns.

Contract: a solver is a function ``solve(graph, options) -> Solution`` that
keeps ``options.time_limit_s`` end to end (model building included), never
claims ``optimal`` or a ``bound`` it has not proved, and returns a path that
:func:`robtest.solve.validate.check_path` accepts.

Points and nodes: ``options.start``/``end`` are *point* indices
(``graph.point_names``) and ``max_visits`` counts visits per point;
``Solution.path`` lists *node* indices of the graph. When nodes are points
(``graph.groups`` is None) the two are the same. ``start == end`` asks for
a closed loop (see :mod:`robtest.solve.validate`).

Stopping early: when ``options.stop`` (a :class:`threading.Event`) is set,
from another thread or from a signal handler, a solver returns within a
fraction of a second with its best trajectory so far and its proved bound
(status ``feasible``, or ``optimal`` when the bound already meets the cost;
``unknown``/``infeasible`` without a trajectory) and ``Solution.interrupted``
True. A solver runs its blocking native calls in a worker thread
(:mod:`robtest.solve.stopping`), so that the main thread stays free to run
Python signal handlers: a SIGINT handler that sets ``stop`` is enough.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Callable

__all__ = ["SearchOptions", "Progress", "Solution", "STATUSES", "DETERMINISTIC_GRACE"]

STATUSES = ("optimal", "feasible", "infeasible", "unknown")

#: In deterministic mode every decision of a search follows budgets counted
#: in work (local-search steps, LP nonzeros, CP-SAT's deterministic time,
#: DFS moves), each sized from ``time_limit_s`` at about a third of what a
#: loaded 2-core machine gets through, so that the same input gives the same
#: answer on every run and machine. The wall clock only stops a search that
#: runs past this multiple of ``time_limit_s`` (a machine far too slow for
#: the budgets); the solver then says so with ``stats["clock_cut"]``.
DETERMINISTIC_GRACE = 3.0


@dataclass(frozen=True)
class Progress:
    """A snapshot of a running search, for a live progress line."""

    elapsed_s: float
    cost: float | None
    bound: float | None


@dataclass(frozen=True)
class SearchOptions:
    """Constraints and budget of one search.

    ``start``/``end`` are point indices or None; ``max_visits`` >= 1 visits
    per point (in any of its nodes);
    ``deterministic`` asks for the same answer on every run (fixed seed,
    work budgets sized from ``time_limit_s``: see
    :data:`DETERMINISTIC_GRACE`); ``workers`` None
    lets the solver choose; ``on_progress`` is called now and then from the
    solving thread; ``stop`` an event that asks the search to return now
    with what it has (see the module's contract).
    """

    start: int | None = None
    end: int | None = None
    min_cost: float = 0.0
    max_visits: int = 1
    time_limit_s: float = 10.0
    deterministic: bool = False
    workers: int | None = None
    seed: int = 0
    on_progress: Callable[[Progress], None] | None = field(default=None, compare=False)
    stop: threading.Event | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Solution:
    """A solver's answer.

    ``status`` is one of :data:`STATUSES`; ``path`` the node indices in
    order (empty unless a trajectory was found); ``cost`` its cost as the
    solver sees it (the plan recomputes it from the scene); ``bound`` a proved
    upper bound on every trajectory's cost, or None; ``stats`` free-form
    numbers for benchmarks (kept out of result files when deterministic, and
    out of ``==``: two equal solutions are the same answer);
    ``interrupted`` True when ``options.stop`` ended the search.
    """

    status: str
    path: tuple[int, ...] = ()
    cost: float | None = None
    bound: float | None = None
    solver: str = ""
    stats: dict = field(default_factory=dict, compare=False)
    interrupted: bool = False
