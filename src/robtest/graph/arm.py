"""The configuration graph of a scene with an arm: nodes are (point, configuration) pairs.

Contract: :func:`build_arm_graph` takes a scene with an ``arm`` and the
first blocker of each pair of its points' segments (workspace and zones,
decided once per unordered pair of points as without an arm) and returns a
:class:`~.model.Graph` whose nodes are grouped by point (``groups``,
``points``): one node per usable configuration of each point (an IK branch
slot with absolute joint values, one per winding inside the limits by the
joint margin, the branch away from the singularities by their margins:
:func:`robtest.arm.configurations.point_nodes`), named ``POINT/K`` (``K``
counts a point's nodes from 0, in slot then winding order), with its
``joints`` and ABB ``configs``.

The move from node u (at point i) to node v (at point j) is an arc when, in
this order (the first failure names the blocker):

1. ``i != j`` and the segment i-j is free: else the points' blocker
   (``workspace`` or a zone); two nodes of one point are no move (``cost``,
   as the diagonal);
2. the MoveL i -> j is proved on u's slot (:mod:`robtest.arm.moves`): else
   its reason, ``unreachable``, ``shoulder singularity``, ``elbow
   singularity``, ``wrist singularity``, ``configuration change`` (the
   branch has to change on the way) or ``joint N speed``;
3. from u's joints the path stays inside the limits by the margin: else
   ``joint N limit`` (the first such joint);
4. the path ends exactly at v's joints: else ``configuration change``
   (v is another branch, or another turn of a joint);
5. every arc filter keeps it (:class:`ArcFilter`: the place for per-arc
   checks after the arm's decision, such as link collisions): else the
   filter's reason;
6. it has a cost: the points' cost of i -> j (``distance``, a table or a
   matrix), or the arm's cost of the move's path (:mod:`robtest.arm.costs`):
   else ``cost``.

``blockers`` lists the workspace, the zones, every reason of the arm
(:func:`~robtest.arm.moves.arm_blockers`), the filters' reasons, then
``cost``. Each unordered pair of points is decided once, for every branch
slot at once: a move and its reverse follow the same joint path, so the
graph is symmetric unless a cost or a filter is not.

Time: the moves are proved :data:`MOVES_PER_BATCH` at a time (with a
deadline, :data:`FIRST_MOVES_BATCH` first, then about a tenth of the time
left each) and the
filters are given :data:`ARCS_PER_FILTER_BATCH` arcs at a time (every arc
of a move in the same batch, so a filter decides each path once), one
batch per core at once; between
batches a :class:`~.build.BuildClock` ends the build with
:class:`~robtest.errors.BuildStopped` when its deadline has passed (or the
rest would need far longer) or a stop was asked. The batches do not change
the graph.
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..arm.configurations import SAME_NODE_DEG, Nodes, point_nodes
from ..arm.costs import ARM_COSTS, Pace
from ..arm.kinematics import BRANCHES, ArmKinematics, pose_matrices
from ..arm.model import JOINTS
from ..arm.moves import (CONFIGURATION, LIMIT, REASONS, MoveResults, arm_blockers, decide_moves, joined_results,
                         winding_limits)
from ..arm.reach import branch_reasons
from ..scene.fields import Problems
from ..scene.limits import MAX_COST
from ..scene.model import Scene
from ..scene.program import ORIENTATION_SPEED_DEG_S, speed_mm_s
from .model import Graph, ZoneStats

__all__ = ["ArcBatch", "ArcFilter", "default_arc_filters", "ArmDecisions", "build_arm_graph",
           "decide_scene_moves", "scene_poses", "scene_nodes", "node_names", "ARM_METHOD"]

#: How the arm's moves are decided (the graph summary's method column).
ARM_METHOD = "certified MoveL (bisection proof)"

#: Node pairs handled at once (bounds the temporaries: about 100 bytes each).
_BLOCK_PAIRS = 200_000

#: Moves given to the proof at once: its working memory grows with the moves it holds (about 40 kB
#: each at the peak), the results it keeps are about 2 kB a move.
MOVES_PER_BATCH = 6000

#: With a deadline, the first batch of moves: small, so that its pace tells soon whether the rest
#: fits in the time left (6,000 moves take 2-8 s on a busy machine).
FIRST_MOVES_BATCH = 300

#: Node arcs given to an arc filter at once (whole moves: a move's arcs are never split).
ARCS_PER_FILTER_BATCH = 20_000

_ARM_REASONS = arm_blockers()


@dataclass(frozen=True, eq=False)
class ArcBatch:
    """The arcs an :class:`ArcFilter` is asked about (arrays over ``k`` arcs).

    ``source``/``target`` node indices of ``graph_nodes`` (``point``,
    ``slot``, ``joints``); ``start_tcp``/``end_tcp`` ``(k, 4, 4)`` the TCP
    poses in the scene frame; ``start_joints``/``end_joints`` ``(k, 6)`` deg;
    ``slot`` ``(k,)``; ``move`` ``(k,)`` the index into ``results`` (the
    pair's certified path: ``change``, ``excursion``), ``reverse`` ``(k,)``
    True when the arc follows that path from its end.
    """

    scene: Scene
    kin: ArmKinematics
    graph_nodes: Nodes
    source: np.ndarray
    target: np.ndarray
    start_tcp: np.ndarray
    end_tcp: np.ndarray
    start_joints: np.ndarray
    end_joints: np.ndarray
    slot: np.ndarray
    move: np.ndarray
    reverse: np.ndarray
    results: MoveResults


@dataclass(frozen=True)
class ArcFilter:
    """A per-arc check after the arm's decision.

    ``check(batch)`` returns ``(k,) int``: -1 keeps an arc, else the index in
    ``reasons`` of why it is blocked (the graph's blocker names). Batches are
    checked on every core at once: ``check`` must be safe to call from
    several threads, and its answer for an arc must not depend on the other
    batches.
    """

    reasons: tuple[str, ...]
    check: Callable[[ArcBatch], np.ndarray]


def default_arc_filters(scene: Scene) -> tuple[ArcFilter, ...]:
    """The filters every arm graph applies: the arm's links against the zones and each other."""
    from ..collide.arcs import LinkFilter

    links = LinkFilter(scene)
    return (ArcFilter(links.reasons, links),)


@dataclass(frozen=True, eq=False)
class ArmDecisions:
    """Every unordered pair of points whose segment is free, decided for every slot.

    ``first``/``second`` ``(K,) int`` the points (``first < second``),
    ``pair`` ``(n, n) int`` the index of a pair either way (-1: not decided),
    ``results`` the proof's :class:`~robtest.arm.moves.MoveResults`,
    ``time_s`` what deciding took.
    """

    first: np.ndarray
    second: np.ndarray
    pair: np.ndarray
    results: MoveResults
    time_s: float


def scene_poses(scene: Scene) -> np.ndarray:
    """``(n, 4, 4)`` the TCP pose of every point (``program.orientation`` where it has none)."""
    q = [p.orientation or scene.program.orientation for p in scene.points]
    return pose_matrices(scene.positions, q)


def scene_nodes(scene: Scene, kin: ArmKinematics | None = None) -> Nodes:
    """Every usable configuration of every point: branches away from the singularities by their margins."""
    kin = kin or ArmKinematics.of(scene.arm)
    margins = scene.arm.margins
    tcp = scene_poses(scene)
    nodes = point_nodes(kin, tcp, margins)
    usable = np.array([[why is None for why in row] for row in branch_reasons(kin, tcp, margins)],
                      dtype=bool).reshape(-1, BRANCHES)
    keep = usable[nodes.point, nodes.slot]
    return Nodes(nodes.point[keep], nodes.slot[keep], nodes.joints[keep], nodes.config[keep])


def node_names(point_names: Sequence[str], point: np.ndarray) -> tuple[str, ...]:
    """``POINT/K``: the K-th node of each point (nodes sorted by point).

    Examples
    --------
    >>> node_names(("a", "b"), np.array([0, 0, 1]))
    ('a/0', 'a/1', 'b/0')
    """
    counts: dict[int, int] = {}
    out = []
    for p in point.tolist():
        k = counts.get(p, 0)
        counts[p] = k + 1
        out.append(f"{point_names[p]}/{k}")
    return tuple(out)


def decide_scene_moves(scene: Scene, free: np.ndarray, kin: ArmKinematics | None = None,
                       clock=None) -> ArmDecisions:
    """Decide the moves of the pairs ``i < j`` whose segment is free (``free`` ``(n, n) bool``).

    ``clock`` (a :class:`~.build.BuildClock`, optional) is looked at after
    each batch of moves: BuildStopped counts ``"arm moves"``.
    """
    kin = kin or ArmKinematics.of(scene.arm)
    setup = scene.arm
    n = len(scene.points)
    tcp = scene_poses(scene)
    t0 = time.perf_counter()
    iu, ju = np.triu_indices(n, 1)
    keep = free[iu, ju]
    first, second = iu[keep], ju[keep]
    solutions = kin.solve(tcp)
    parts = []
    began = time.perf_counter()
    timed = clock is not None and clock.deadline is not None
    lo, size = 0, min(FIRST_MOVES_BATCH, MOVES_PER_BATCH) if timed else MOVES_PER_BATCH
    while lo < len(first) or not parts:
        a, b = first[lo:lo + size], second[lo:lo + size]
        parts.append(decide_moves(kin, tcp[a], tcp[b], setup.margins, speed_mm_s(scene.program.speed),
                                  ORIENTATION_SPEED_DEG_S, start_joints=solutions[a], end_joints=solutions[b],
                                  slow_down=setup.slow_down))
        lo += len(a)
        if clock is not None:
            clock.check(lo, len(first), began, "arm moves")
        if timed:  # batches of about a tenth of the time left at the pace so far (the graph is the same)
            pace = lo / max(time.perf_counter() - began, 1e-9)
            left = max(clock.deadline - time.perf_counter(), 0.0)
            size = int(min(MOVES_PER_BATCH, max(FIRST_MOVES_BATCH, 0.1 * left * pace)))
    results = joined_results(parts)
    pair = np.full((n, n), -1, dtype=np.int64)
    pair[first, second] = pair[second, first] = np.arange(len(first))
    return ArmDecisions(first, second, pair, results, time.perf_counter() - t0)


def _reason_table(arm0: int) -> np.ndarray:
    """``(status, joint) -> blocker index`` for the proof's status codes."""
    table = np.full((len(REASONS), JOINTS + 1), -1, dtype=np.int32)
    for status, text in REASONS.items():
        for joint in range(JOINTS + 1):
            name = text.replace("N", str(joint))
            if name in _ARM_REASONS:
                table[status, joint] = arm0 + _ARM_REASONS.index(name)
    return table


def build_arm_graph(scene: Scene, first: np.ndarray, zone_stats: tuple[ZoneStats, ...] = (),
                    arc_filters: Sequence[ArcFilter] = (), clock=None,
                    filter_batch: int | None = None) -> Graph:
    """The configuration graph of ``scene`` (see the module's contract).

    Parameters
    ----------
    scene : Scene
        With an ``arm``.
    first : (n, n) int
        The first blocker of each pair of points' segment: -1 when free, else
        0 (workspace) or 1 + the zone's index; symmetric.
    zone_stats : tuple of ZoneStats
        The workspace's and zones' work; the arm's is added.
    arc_filters : sequence of ArcFilter
    clock : BuildClock, optional
        The build's deadline and stop request, looked at between batches.
    filter_batch : int, optional
        Arcs given to a filter at once (whole moves; the graph does not depend
        on it); :data:`ARCS_PER_FILTER_BATCH` when None.

    Returns
    -------
    Graph
        Grouped by point, with ``joints`` and ``configs``.

    Raises
    ------
    SceneError
        The arm's costs of all moves add up beyond :data:`~robtest.scene.limits.MAX_COST`.
    BuildStopped
        ``clock`` ended the build (its deadline, or a stop request).
    """
    setup = scene.arm
    kin = ArmKinematics.of(setup)
    arm, margin = setup.arm, setup.margins.joint_deg
    n = len(scene.points)
    first = np.asarray(first)
    nodes = scene_nodes(scene, kin)
    decided = decide_scene_moves(scene, first < 0, kin, clock=clock)
    results = decided.results

    filter_reasons = tuple(r for f in arc_filters for r in f.reasons)
    blockers = ("workspace",) + tuple(z.name for z in scene.zones) + _ARM_REASONS + filter_reasons + ("cost",)
    arm0 = 1 + len(scene.zones)
    config_code = arm0 + _ARM_REASONS.index(REASONS[CONFIGURATION])
    limit0 = arm0 + _ARM_REASONS.index(REASONS[LIMIT].replace("N", "1"))
    cost_code = len(blockers) - 1
    by_status = _reason_table(arm0)

    point = nodes.point
    m = len(point)
    blocked = np.empty((m, m), dtype=np.int32)
    rows = max(1, _BLOCK_PAIRS // max(m, 1))
    for lo in range(0, m, rows):  # the points' verdicts, then "another branch" until a slot says more
        p = point[lo:lo + rows, None]
        geo = first[p, point[None, :]]
        blocked[lo:lo + rows] = np.where(p == point[None, :], cost_code, np.where(geo >= 0, geo, config_code))

    cost = np.full((m, m), np.nan)
    arm_cost = None
    if scene.arm_cost is not None:
        pace = Pace(speed_mm_s(scene.program.speed), scene.program.acceleration_mm_s2)
        arm_cost = ARM_COSTS[scene.arm_cost.kind](results, scene.arm_cost, pace)
    for s in range(BRANCHES):
        on = np.flatnonzero(nodes.slot == s)
        ps = point[on]
        rows = max(1, _BLOCK_PAIRS // max(len(on), 1))
        for lo in range(0, len(on), rows):
            a, b = np.nonzero((first[ps[lo:lo + rows, None], ps[None, :]] < 0) & (ps[lo:lo + rows, None] != ps[None, :]))
            u, v = on[lo + a], on[b]
            i, j = point[u], point[v]
            k = decided.pair[i, j]
            slot = np.full(len(k), s)
            code = by_status[results.status[k, s], results.joint[k, s]]
            f = np.flatnonzero(results.followed[k, s])  # the others keep the proof's reason
            inside, end = winding_limits(results, k[f], slot[f], nodes.joints[u[f]], arm.lower_deg, arm.upper_deg,
                                         margin, reverse=i[f] > j[f])
            within = inside.all(axis=1)
            lands = np.max(np.abs(nodes.joints[v[f]] - end), axis=1) < SAME_NODE_DEG
            code[f] = np.where(~within, limit0 + np.argmin(inside, axis=1), np.where(lands, -1, config_code))
            arc = np.zeros(len(code), dtype=bool)
            arc[f] = within & lands
            blocked[u, v] = code
            cost[u[arc], v[arc]] = (scene.cost[i[arc], j[arc]] if arm_cost is None else arm_cost[k[arc], s])

    tcp = scene_poses(scene)
    base = cost_code - len(filter_reasons)
    for f in arc_filters:
        u, v = np.nonzero(blocked < 0)
        if not len(u):
            break
        order = np.argsort(decided.pair[point[u], point[v]], kind="stable")  # a move's arcs together
        u, v = u[order], v[order]
        began = time.perf_counter()
        size = ARCS_PER_FILTER_BATCH if filter_batch is None else filter_batch

        def check(lo: int, hi: int, f=f, u=u, v=v) -> np.ndarray:
            bu, bv = u[lo:hi], v[lo:hi]
            i, j = point[bu], point[bv]
            batch = ArcBatch(scene=scene, kin=kin, graph_nodes=nodes, source=bu, target=bv, start_tcp=tcp[i],
                             end_tcp=tcp[j], start_joints=nodes.joints[bu], end_joints=nodes.joints[bv],
                             slot=nodes.slot[bu], move=decided.pair[i, j], reverse=i > j, results=results)
            return np.asarray(f.check(batch))

        # closed on the way out: a stop waits for the batches in flight, and starts no other
        with contextlib.closing(_in_order(check, _move_batches(decided.pair[point[u], point[v]], size))) as done:
            for (lo, hi), verdict in done:
                out = verdict >= 0
                blocked[u[lo:hi][out], v[lo:hi][out]] = base + verdict[out]
                if clock is not None:
                    clock.check(hi, len(u), began, "link checks")
        base += len(f.reasons)
    no_cost = (blocked < 0) & np.isnan(cost)
    blocked[no_cost] = cost_code
    cost[blocked >= 0] = np.nan
    if arm_cost is not None:
        _check_total(scene, cost)
    return Graph(
        names=node_names(scene.names, point),
        positions=scene.positions[point] if m else np.zeros((0, 3)),
        cost=cost,
        blocked_by=blocked,
        blockers=blockers,
        zone_stats=tuple(zone_stats) + (_arm_stats(nodes, decided, n),),
        groups=point.astype(np.int64),
        points=scene.names,
        joints=nodes.joints,
        configs=nodes.config,
    )


def _in_order(check: Callable[[int, int], np.ndarray], batches: list[tuple[int, int]]):
    """``((lo, hi), check(lo, hi))`` for each batch in order, checked on every core.

    At most one batch per core is in flight, so that a caller who stops
    between results (a deadline, a stop request) waits for those alone.
    """
    workers = min(os.cpu_count() or 1, len(batches))
    if workers <= 1:
        yield from ((b, check(*b)) for b in batches)
        return
    pool = ThreadPoolExecutor(max_workers=workers)
    try:
        pending = deque()
        for b in batches:
            pending.append((b, pool.submit(check, *b)))
            if len(pending) == workers:
                done, future = pending.popleft()
                yield done, future.result()
        while pending:
            done, future = pending.popleft()
            yield done, future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _move_batches(moves: np.ndarray, size: int) -> list[tuple[int, int]]:
    """Ranges ``[lo, hi)`` of about ``size`` of the sorted ``moves`` ``(k,) int``, never cutting a move.

    Examples
    --------
    >>> _move_batches(np.array([0, 0, 1, 1, 1, 2, 3]), 2)
    [(0, 2), (2, 5), (5, 7)]
    """
    cuts = [0]
    while cuts[-1] < len(moves):
        hi = min(cuts[-1] + max(size, 1), len(moves))
        if hi < len(moves):
            hi = int(np.searchsorted(moves, moves[hi - 1], side="right"))  # the whole of the last move
        cuts.append(hi)
    return list(zip(cuts[:-1], cuts[1:]))


def _arm_stats(nodes: Nodes, decided: ArmDecisions, n: int) -> ZoneStats:
    """The arm's work: each (pair of points, slot) with a node at both ends, once."""
    has = np.zeros((n, BRANCHES), dtype=bool)
    has[nodes.point, nodes.slot] = True
    r = decided.results
    asked = has[decided.first] & has[decided.second]
    free = int(np.count_nonzero(asked & r.followed))
    undecided = int(np.count_nonzero(asked & ~r.followed & ~r.proved))
    blocked = int(np.count_nonzero(asked)) - free - undecided
    return ZoneStats("arm", free, blocked, undecided, decided.time_s, ARM_METHOD)


def _check_total(scene: Scene, cost: np.ndarray) -> None:
    """The arm's costs of all moves must add up within MAX_COST (they bound every trajectory's cost)."""
    total = math.fsum(cost[np.isfinite(cost)].tolist())
    if total > MAX_COST:
        problems = Problems(file=scene.source, lines=scene.lines)
        problems.add(("cost",), f"the {scene.arm_cost.kind} costs of all moves add up to {total:.4g}, beyond "
                                f"{MAX_COST:g}: the search needs every trajectory's cost below {MAX_COST:g}; "
                                "use smaller weights or fewer points")
        problems.raise_if_any()
