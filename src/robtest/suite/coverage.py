"""What a test suite covers: the items of a graph, their weights, and what a trajectory covers.

Contract: a :class:`Coverage` lists the *items* a suite can cover in one
graph, each with a weight, and which arc (move) or node covers each: a
trajectory covers the items of the arcs it uses and of the nodes it visits.
Only items that some arc reaches are listed (the *reachable* ones), so the
share covered is out of what a trajectory could touch at all. The kinds, in
:data:`COVERAGES` (the names of :data:`robtest.scene.suite.COVER_KINDS`):

- ``moves`` (the default): the straight segments between two points, a move
  and its reverse once (both sweep the same line through the cell: a
  trajectory and its reverse add nothing to each other), between points,
  whichever configurations of an arm the move joins. Weight: the cheapest
  cost among the arcs of the segment, so that a trajectory is never
  credited with more than its own cost (symmetric costs: the move's cost);
- ``directed-moves``: each direction its own item (a cost table where up
  and down differ), weight its cheapest arc;
- ``zones``: the segments of ``moves`` that pass within ``near_mm`` of some
  zone (the zone test with ``near_mm`` as clearance; a pair an interval
  solver cannot decide counts as near), with the same weights; which zone
  each is near is kept for the report;
- ``points``: the points that have an arc, weight 1;
- ``configurations``: the nodes that have an arc (an arm's configurations:
  IK branch and joint values; without an arm, the points), weight 1.

Weights of ``moves``, ``directed-moves`` and ``zones`` are costs
(``weighted``); the others count items.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import SuiteError
from ..graph.model import Graph
from ..scene.suite import COVER_KINDS

__all__ = ["Coverage", "COVERAGES", "coverage_of", "COVER_KINDS"]


@dataclass(frozen=True, eq=False)
class Coverage:
    """The items a suite can cover in one graph.

    Parameters
    ----------
    kind : str
        A name of :data:`COVERAGES`.
    labels : tuple of str
        One name per item (``"p1 - p2"``, ``"p1 -> p2"``, a point, a node).
    weights : (k,) float
        Each item's weight: a cost (``weighted``) or 1.
    arc_item : (m, m) int
        The item arc i -> j covers, -1 for none.
    node_item : (m,) int
        The item node i covers, -1 for none.
    weighted : bool
        The weights are costs.
    ends : (k, 2) int, optional
        The two points of each move item (in point order, or from -> to).
    point_items : tuple of (j,) int
        For move items: the items at each point (for the counting bounds);
        for configuration items: the items of each point.
    near : dict
        ``cover: zones``: zone name -> ``(j,) int`` items near it.
    """

    kind: str
    labels: tuple[str, ...]
    weights: np.ndarray
    arc_item: np.ndarray
    node_item: np.ndarray
    weighted: bool
    ends: np.ndarray | None = None
    point_items: tuple[np.ndarray, ...] = ()
    near: dict = field(default_factory=dict)

    @property
    def size(self) -> int:
        """Number of reachable items."""
        return len(self.labels)

    @property
    def total(self) -> float:
        """Weight of every reachable item."""
        return float(np.sum(self.weights))

    @property
    def directed(self) -> bool:
        return self.kind == "directed-moves"

    @property
    def on_moves(self) -> bool:
        """True when moves (not nodes) cover the items."""
        return self.kind in ("moves", "directed-moves", "zones")

    def items_of(self, path) -> np.ndarray:
        """``(j,) int``: the items ``path`` (node indices) covers, sorted, each once."""
        idx = np.asarray(path, dtype=np.int64)
        if idx.size == 0:
            return np.zeros(0, dtype=np.int64)
        found = [self.node_item[idx]]
        if idx.size > 1:
            found.append(self.arc_item[idx[:-1], idx[1:]])
        items = np.concatenate(found)
        return np.unique(items[items >= 0])

    def mask_of(self, path) -> np.ndarray:
        """``(k,) bool``: True for the items ``path`` covers."""
        mask = np.zeros(self.size, dtype=bool)
        mask[self.items_of(path)] = True
        return mask

    def weight(self, mask: np.ndarray) -> float:
        """The weight of the items where ``mask`` ``(k,) bool`` holds, summed in float64."""
        return float(np.sum(self.weights[mask]))


def _move_items(graph: Graph, directed: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(ai, aj, item of each arc, (k, 2) ends)``: the arcs grouped by point pair."""
    arcs = graph.arcs & np.isfinite(graph.cost)
    np.fill_diagonal(arcs, False)
    ai, aj = np.nonzero(arcs)
    point = graph.point_of
    pa, pb = point[ai], point[aj]
    keep = pa != pb  # a move inside one point (a configuration change) sweeps no segment
    ai, aj, pa, pb = ai[keep], aj[keep], pa[keep], pb[keep]
    if not directed:
        pa, pb = np.minimum(pa, pb), np.maximum(pa, pb)
    n = max(graph.n_points, 1)
    keys, item = np.unique(pa * n + pb, return_inverse=True)
    ends = np.stack([keys // n, keys % n], axis=1)
    return ai, aj, item.reshape(-1), ends


def _moves(graph: Graph, directed: bool) -> Coverage:
    ai, aj, item, ends = _move_items(graph, directed)
    weights = np.full(len(ends), np.inf)
    np.minimum.at(weights, item, graph.cost[ai, aj])
    arc_item = np.full((graph.n, graph.n), -1, dtype=np.int64)
    arc_item[ai, aj] = item
    names = graph.point_names
    sep = " -> " if directed else " - "
    labels = tuple(f"{names[a]}{sep}{names[b]}" for a, b in ends.tolist())
    at = [[] for _ in range(graph.n_points)]
    for k, (a, b) in enumerate(ends.tolist()):
        at[a].append(k)
        at[b].append(k)
    return Coverage(
        kind="directed-moves" if directed else "moves",
        labels=labels,
        weights=weights,
        arc_item=arc_item,
        node_item=np.full(graph.n, -1, dtype=np.int64),
        weighted=True,
        ends=ends,
        point_items=tuple(np.array(v, dtype=np.int64) for v in at),
    )


def _subset(cover: Coverage, keep: np.ndarray, kind: str, near: dict) -> Coverage:
    """``cover`` with only the items where ``keep`` holds, renumbered in order."""
    new = np.full(cover.size + 1, -1, dtype=np.int64)
    new[:-1][keep] = np.arange(int(keep.sum()))
    return Coverage(
        kind=kind,
        labels=tuple(label for label, k in zip(cover.labels, keep) if k),
        weights=cover.weights[keep],
        arc_item=new[cover.arc_item],  # -1 indexes the last entry: -1 again
        node_item=cover.node_item,
        weighted=cover.weighted,
        ends=cover.ends[keep],
        point_items=tuple(new[items][new[items] >= 0] for items in cover.point_items),
        near={name: new[items] for name, items in near.items()},
    )


def moves_coverage(graph: Graph, scene=None, near_mm: float = 0.0) -> Coverage:
    """``cover: moves``: each segment between two points once."""
    return _moves(graph, directed=False)


def directed_coverage(graph: Graph, scene=None, near_mm: float = 0.0) -> Coverage:
    """``cover: directed-moves``: each direction of each segment."""
    return _moves(graph, directed=True)


def zones_coverage(graph: Graph, scene, near_mm: float) -> Coverage:
    """``cover: zones``: the segments passing within ``near_mm`` of a zone of ``scene``.

    Raises
    ------
    SuiteError
        The scene has no zone, or no reachable move passes that near one.
    """
    from ..geometry.status import FREE, zone_status

    cover = _moves(graph, directed=False)
    if scene is None or not scene.zones:
        raise SuiteError("cover zones: the scene has no zones (cover moves or points instead)")
    positions = scene.positions
    a, b = positions[cover.ends[:, 0]], positions[cover.ends[:, 1]]
    near_any = np.zeros(cover.size, dtype=bool)
    near: dict[str, np.ndarray] = {}
    for zone in scene.zones:
        close = zone_status(zone.shape, a, b, near_mm) != FREE if cover.size else np.zeros(0, bool)
        near[zone.name] = np.flatnonzero(close)
        near_any |= close
    if not near_any.any():
        raise SuiteError(
            f"cover zones: no reachable move passes within {near_mm:g} mm of a zone "
            f"(the clearance is {scene.clearance:g} mm): give a larger near")
    return _subset(cover, near_any, "zones", near)


def points_coverage(graph: Graph, scene=None, near_mm: float = 0.0) -> Coverage:
    """``cover: points``: every point with an arc, weight 1."""
    touched = _touched(graph)
    point = graph.point_of
    has = np.zeros(graph.n_points, dtype=bool)
    has[point[touched]] = True
    number = np.full(graph.n_points, -1, dtype=np.int64)
    number[has] = np.arange(int(has.sum()))
    node_item = np.where(touched, number[point], -1)
    names = graph.point_names
    return Coverage(
        kind="points",
        labels=tuple(names[p] for p in np.flatnonzero(has).tolist()),
        weights=np.ones(int(has.sum())),
        arc_item=np.full((graph.n, graph.n), -1, dtype=np.int64),
        node_item=node_item,
        weighted=False,
    )


def configurations_coverage(graph: Graph, scene=None, near_mm: float = 0.0) -> Coverage:
    """``cover: configurations``: every node with an arc, weight 1."""
    touched = _touched(graph)
    number = np.full(graph.n, -1, dtype=np.int64)
    number[touched] = np.arange(int(touched.sum()))
    point = graph.point_of
    per_point = [[] for _ in range(graph.n_points)]
    for node in np.flatnonzero(touched).tolist():
        per_point[point[node]].append(int(number[node]))
    return Coverage(
        kind="configurations",
        labels=tuple(graph.names[k] for k in np.flatnonzero(touched).tolist()),
        weights=np.ones(int(touched.sum())),
        arc_item=np.full((graph.n, graph.n), -1, dtype=np.int64),
        node_item=number,
        weighted=False,
        point_items=tuple(np.array(v, dtype=np.int64) for v in per_point),
    )


def _touched(graph: Graph) -> np.ndarray:
    """``(m,) bool``: nodes with an arc in or out."""
    arcs = graph.arcs & np.isfinite(graph.cost)
    np.fill_diagonal(arcs, False)
    return arcs.any(axis=0) | arcs.any(axis=1)


#: Coverage kind -> ``build(graph, scene, near_mm) -> Coverage``.
COVERAGES: dict[str, Callable[..., Coverage]] = {
    "moves": moves_coverage,
    "directed-moves": directed_coverage,
    "points": points_coverage,
    "zones": zones_coverage,
    "configurations": configurations_coverage,
}


def coverage_of(kind: str, graph: Graph, scene=None, near_mm: float = 100.0) -> Coverage:
    """The items of ``kind`` in ``graph`` (``scene`` gives the zones of ``cover: zones``).

    Parameters
    ----------
    kind : str
        A name of :data:`COVERAGES`.
    graph : Graph
    scene : Scene, optional
        Needed for ``zones``.
    near_mm : float
        ``zones``: a move passing this close to a zone counts, mm.

    Returns
    -------
    Coverage

    Raises
    ------
    SuiteError
        An unknown kind, or ``zones`` without a zone near any move.

    Examples
    --------
    >>> c = np.array([[np.nan, 3.0, 1.0], [3.0, np.nan, np.nan], [2.0, np.nan, np.nan]])
    >>> g = Graph(("a", "b", "c"), np.zeros((3, 3)), c, np.where(np.isnan(c), 0, -1), ("cost",))
    >>> cover = coverage_of("moves", g)
    >>> cover.labels, cover.weights.tolist()
    (('a - b', 'a - c'), [3.0, 1.0])
    >>> cover.items_of([1, 0, 2]).tolist(), cover.items_of([2, 0, 1]).tolist()
    ([0, 1], [0, 1])
    >>> coverage_of("directed-moves", g).labels
    ('a -> b', 'a -> c', 'b -> a', 'c -> a')
    """
    try:
        build = COVERAGES[kind]
    except KeyError:
        raise SuiteError(f"unknown coverage {kind!r} (known: {', '.join(COVERAGES)})") from None
    return build(graph, scene, near_mm)
