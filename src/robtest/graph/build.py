"""Building the reachability graph of a scene (the paper's CCBG), in blocks.

Contract: the move i -> j is an arc when its segment stays in the workspace,
is farther than ``scene.clearance`` from every zone, and ``scene.cost[i, j]``
is a number. Geometry is symmetric, so each unordered pair is tested once and
mirrored; only the cost can make i -> j an arc and j -> i not.
``blocked_by`` names the first blocker in the order workspace, zones in scene
order, ``cost``; the diagonal is blocked by ``cost`` (no move to itself).

Pairs are processed in blocks of about ``block_pairs`` segments, so memory
grows with n^2 (the result) but not with n^2 x zones. Each shape's tests,
bounds and method come from its kind's record (:mod:`robtest.shapes`). :func:`build_rows`
decides only the pairs of a range of rows, so that a graph too large for one
process is built in parts (:mod:`robtest.graph.columnar`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..geometry.status import BLOCKED, FREE, UNDECIDED
from ..scene.model import Scene
from ..shapes import kind_of
from .model import Graph, ZoneStats

__all__ = ["build_graph", "build_rows", "RowVerdicts", "pair_blocks", "DEFAULT_BLOCK_PAIRS"]

#: Segments per block: large enough for numpy to run at full speed, small
#: enough that a block's temporaries stay within some tens of MB.
DEFAULT_BLOCK_PAIRS = 200_000


def pair_blocks(
    n: int, block_pairs: int = DEFAULT_BLOCK_PAIRS, row_start: int = 0, row_end: int | None = None
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Unordered pairs ``i < j`` of ``n`` points in blocks of whole rows.

    Only rows ``row_start <= i < row_end`` (all rows by default).

    Yields
    ------
    (i, j) : two (k,) int arrays
        Each block holds the pairs of consecutive rows ``i`` (with every
        ``j > i``), about ``block_pairs`` of them (at least one row).

    Examples
    --------
    >>> [(i.tolist(), j.tolist()) for i, j in pair_blocks(3)]
    [([0, 0, 1], [1, 2, 2])]
    >>> [(i.tolist(), j.tolist()) for i, j in pair_blocks(4, row_start=1, row_end=2)]
    [([1, 1], [2, 3])]
    """
    last = n - 1 if row_end is None else min(row_end, n - 1)
    row = row_start
    while row < last:
        end = row
        count = 0
        while end < last and (count == 0 or count + (n - 1 - end) <= block_pairs):
            count += n - 1 - end
            end += 1
        rows = np.arange(row, end)
        lengths = n - 1 - rows
        i = np.repeat(rows, lengths)
        # j runs from i + 1 to n - 1 within each row.
        starts = np.cumsum(lengths) - lengths
        j = np.arange(count) - np.repeat(starts, lengths) + i + 1
        yield i, j
        row = end


class _Tally:
    """Counts and time of one blocker, summed over the blocks."""

    def __init__(self, name: str, method: str):
        self.name = name
        self.method = method
        self.counts = np.zeros(3, dtype=np.int64)
        self.time_s = 0.0

    def add(self, codes: np.ndarray, culled: int, seconds: float) -> None:
        """Status ``codes`` of the segments tested, plus ``culled`` ones freed by bounds."""
        blocked = int(np.count_nonzero(codes == BLOCKED))
        undecided = int(np.count_nonzero(codes == UNDECIDED))
        self.counts += (len(codes) - blocked - undecided + culled, blocked, undecided)
        self.time_s += seconds

    def stats(self) -> ZoneStats:
        free, blocked, undecided = (int(c) for c in self.counts)
        return ZoneStats(self.name, free, blocked, undecided, self.time_s, self.method)


def build_graph(
    scene: Scene,
    block_pairs: int = DEFAULT_BLOCK_PAIRS,
    skip_blocked: bool = True,
    arc_filters=None,
) -> Graph:
    """The reachability graph of ``scene``.

    With ``scene.arm`` the graph's nodes are the points' configurations
    (:mod:`robtest.graph.arm`): the segments are decided here once per
    unordered pair of points, then the arm's moves between nodes.

    Parameters
    ----------
    scene : Scene
    block_pairs : int
        Segments per block (a memory bound; the result does not depend on it).
    skip_blocked : bool
        Test a segment against a zone only while no earlier blocker has ruled
        it out (the default). With False every segment meets every zone's
        test, which ``robtest bench reach`` uses to measure what skipping saves;
        the graph is the same.
    arc_filters : sequence of ArcFilter, optional
        With an arm: the per-arc checks after the arm's decision
        (:func:`robtest.graph.arm.default_arc_filters` when None: the arm's links).

    Returns
    -------
    Graph
        ``zone_stats`` has the workspace then each zone: free, blocked and
        undecided counts of the unordered segments it was asked about (with
        ``skip_blocked``, those still free), and the time spent on them.

    Notes
    -----
    Before a zone's own test, segments whose bounding box misses the zone's
    (its kind's ``bounds``) grown by the clearance are counted free: they
    cannot come that close. In a cell of small zones this settles most
    segments at the cost of six comparisons.

    Raises
    ------
    TypeError
        A shape of no registered kind, or a workspace of a kind that cannot be one.

    Examples
    --------
    >>> from robtest.scene.model import Point, Scene, Zone
    >>> from robtest.shapes import Cylinder, Sphere
    >>> pts = tuple(Point(n, np.array(p, float)) for n, p in
    ...             [("a", (-300, 0, 100)), ("b", (300, 0, 100)), ("c", (300, 300, 100))])
    >>> cost = np.array([[np.nan, 600, 670.8], [600, np.nan, 300], [670.8, 300, np.nan]])
    >>> scene = Scene("doc", Sphere(np.zeros(3), 1000.0),
    ...               (Zone("robot", Cylinder(np.array([0, 0, -500.]), np.array([0, 0, 500.]), 100.0)),),
    ...               0.0, pts, cost)
    >>> g = build_graph(scene)
    >>> g.n_arcs, g.blockers[g.blocked_by[0, 1]]
    (4, 'robot')
    """
    n = len(scene.points)
    positions = scene.positions.astype(float)
    blockers = ("workspace",) + tuple(z.name for z in scene.zones) + ("cost",)
    cost_code = len(blockers) - 1
    tests, tallies = _tests(scene.workspace, scene.zones, scene.clearance)

    blocked_by = np.full((n, n), -1, dtype=np.int32)
    for i, j in pair_blocks(n, block_pairs):
        blocked_by[i, j] = blocked_by[j, i] = _first_blockers(
            positions[i], positions[j], tests, tallies, skip_blocked
        )

    if scene.arm is not None:
        from .arm import build_arm_graph, default_arc_filters

        filters = default_arc_filters(scene) if arc_filters is None else tuple(arc_filters)
        return build_arm_graph(scene, blocked_by, tuple(t.stats() for t in tallies), filters)
    cost = np.asarray(scene.cost, dtype=float)
    no_cost = (blocked_by < 0) & np.isnan(cost)
    blocked_by[no_cost] = cost_code
    np.fill_diagonal(blocked_by, cost_code)
    arc_cost = np.where(blocked_by < 0, cost, np.nan)
    return Graph(
        names=scene.names,
        positions=positions,
        cost=arc_cost,
        blocked_by=blocked_by,
        blockers=blockers,
        zone_stats=tuple(t.stats() for t in tallies),
    )


@dataclass(frozen=True)
class RowVerdicts:
    """The first blocker of each pair ``i < j`` whose ``i`` is in ``[row_start, row_end)``.

    ``i``, ``j`` ``(k,) int32`` in the order of :func:`pair_blocks`;
    ``first`` ``(k,) int32`` is -1 for a free segment, else the index of its
    first blocker among the workspace (0) and the zones in scene order (the
    cost is not looked at); ``zone_stats`` counts these pairs only.
    """

    row_start: int
    row_end: int
    i: np.ndarray
    j: np.ndarray
    first: np.ndarray
    zone_stats: tuple[ZoneStats, ...]


def build_rows(
    workspace,
    zones,
    clearance: float,
    positions: np.ndarray,
    row_start: int,
    row_end: int,
    block_pairs: int = DEFAULT_BLOCK_PAIRS,
    skip_blocked: bool = True,
) -> RowVerdicts:
    """Decide the segments of the rows ``[row_start, row_end)`` of a scene's pairs.

    Parameters
    ----------
    workspace, zones, clearance
        As in :class:`~robtest.scene.model.Scene` (the cost is not needed).
    positions : (n, 3) float
        Every point of the scene, mm.
    row_start, row_end : int
        The rows: pairs ``i < j`` with ``row_start <= i < row_end``.
    block_pairs, skip_blocked
        As in :func:`build_graph`; the verdicts do not depend on them.

    Returns
    -------
    RowVerdicts
        The same verdicts as :func:`build_graph` gives these pairs.

    Examples
    --------
    >>> from robtest.shapes import Sphere
    >>> at = np.array([[0.0, 0, 0], [10, 0, 0], [500, 0, 0]])
    >>> rows = build_rows(Sphere(np.zeros(3), 100.0), (), 0.0, at, 0, 2)
    >>> rows.j.tolist(), rows.first.tolist()
    ([1, 2, 2], [-1, 0, 0])
    """
    tests, tallies = _tests(workspace, zones, clearance)
    positions = np.asarray(positions, dtype=float)
    parts_i, parts_j, parts_first = [], [], []
    for i, j in pair_blocks(len(positions), block_pairs, row_start, row_end):
        parts_i.append(i.astype(np.int32))
        parts_j.append(j.astype(np.int32))
        parts_first.append(_first_blockers(positions[i], positions[j], tests, tallies, skip_blocked))

    def joined(parts, dtype):
        return np.concatenate(parts) if parts else np.zeros(0, dtype=dtype)

    return RowVerdicts(
        row_start=row_start,
        row_end=row_end,
        i=joined(parts_i, np.int32),
        j=joined(parts_j, np.int32),
        first=joined(parts_first, np.int32),
        zone_stats=tuple(t.stats() for t in tallies),
    )


def _tests(workspace, zones, clearance: float) -> tuple[list, list]:
    """The blockers' tests (workspace first, then the zones) and a tally for each."""
    space = kind_of(workspace)
    if space.workspace_test is None:
        raise TypeError(f"a {space.name} cannot be the workspace")
    tests = [_Test(space.workspace_test, workspace, None, None)]
    tallies = [_Tally("workspace", space.method)]
    for z in zones:
        kind = kind_of(z.shape)
        bounds = kind.bounds(z.shape)
        grown = None if bounds is None else (bounds[0] - clearance, bounds[1] + clearance)
        tests.append(_Test(kind.zone_test, z.shape, clearance, grown))
        method = kind.method if kind.describe is None else f"{kind.method}, {kind.describe(z.shape)}"
        tallies.append(_Tally(z.name, method))
    return tests, tallies


@dataclass(frozen=True)
class _Test:
    """One blocker: its test, shape, clearance (None: the workspace) and grown bounds."""

    fn: Callable
    shape: object
    clearance: float | None
    bounds: tuple[np.ndarray, np.ndarray] | None

    def run(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if self.clearance is None:
            return self.fn(self.shape, a, b)
        return self.fn(self.shape, a, b, self.clearance)


def _first_blockers(a, b, tests, tallies, skip_blocked: bool) -> np.ndarray:
    """Index of the first test that blocks each segment ``a -> b``, -1 if none."""
    first = np.full(len(a), -1, dtype=np.int32)
    free = np.ones(len(a), dtype=bool)
    # Per-coordinate rows of the segments' bounding boxes, contiguous for speed.
    low = np.minimum(a, b).T.copy()
    high = np.maximum(a, b).T.copy()
    for code, (test, tally) in enumerate(zip(tests, tallies)):
        asked = free if skip_blocked else np.ones(len(a), dtype=bool)
        n_asked = int(np.count_nonzero(asked))
        if n_asked == 0:
            break
        t0 = time.perf_counter()
        mask = asked
        if test.bounds is not None:
            z_low, z_high = test.bounds
            mask = asked.copy()
            for k in range(3):
                mask &= low[k] <= z_high[k]
                mask &= high[k] >= z_low[k]
        rows = np.flatnonzero(mask)
        # Copy only a subset: the first test usually gets every segment.
        status = test.run(a, b) if len(rows) == len(a) else test.run(a[rows], b[rows])
        tally.add(status, n_asked - len(rows), time.perf_counter() - t0)
        hit = rows[status != FREE]
        hit = hit[first[hit] < 0]
        first[hit] = code
        free[hit] = False
    return first
