"""The reachability graph (the paper's CCBG output).

Contract: the graph's nodes are indexed ``0..m-1``. ``cost[i, j]`` is the
cost of the move i -> j when it is an arc and NaN otherwise (always NaN on
the diagonal). ``blocked_by[i, j]`` is -1 for an arc, else an index into
``blockers``: the first of ``"workspace"``, the zones in scene order, or
``"cost"`` (the cost gives no arc) that rules the move out.

Nodes and points. Without ``groups`` node k *is* point k (the scene's
points, named by ``names``). With an arm a point has several nodes (one per
configuration: IK branch and absolute joint values); ``groups[k]`` is then
the point of node k, ``points`` the point names it indexes, and ``names``
one label per node. A trajectory visits points (each at most ``max_visits``
times), each time in one of the point's nodes; moves are between nodes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..io import FILE_DECIMALS, Rows, json_bytes

__all__ = ["Graph", "ZoneStats", "symmetric_costs", "FILE_BLOCK_PAIRS"]

#: Pairs of nodes per block when the graph file is written: a few MB of temporaries.
FILE_BLOCK_PAIRS = 250_000


def symmetric_costs(cost: np.ndarray) -> bool:
    """True when ``cost`` ``(m, m) float`` (NaN off the arcs) equals its transpose:
    every arc's reverse is an arc of the same cost.

    Tile against mirrored tile, the upper ones only: a whole transposed
    comparison reads one side across rows (0.35-1.3 s at 5,000 points,
    0.13 s by tiles), and the first tile that differs ends it.

    Examples
    --------
    >>> cost = np.array([[np.nan, 2.0], [2.0, np.nan]])
    >>> symmetric_costs(cost), symmetric_costs(np.triu(cost))
    (True, False)
    """
    m = cost.shape[0]
    for i in range(0, m, _TILE):
        for j in range(i, m, _TILE):
            if not np.array_equal(cost[i:i + _TILE, j:j + _TILE], cost[j:j + _TILE, i:i + _TILE].T,
                                  equal_nan=True):
                return False
    return True


#: Side of the tiles :func:`symmetric_costs` compares.
_TILE = 256


@dataclass(frozen=True)
class ZoneStats:
    """How the pairs were decided for one zone (or the workspace).

    ``undecided`` pairs (an interval solver at its precision limit) count as
    blocked; closed-form zones have none.
    """

    name: str
    free: int = 0
    blocked: int = 0
    undecided: int = 0
    time_s: float = 0.0
    method: str = "closed form"


@dataclass(frozen=True, eq=False)
class Graph:
    """Directed graph over nodes (the scene's points, or their configurations),
    arcs labelled with their cost.

    Parameters
    ----------
    names : tuple of str
        ``m`` node labels (the point names when nodes are points), unique.
    positions : (m, 3) float
        Each node's TCP position, mm.
    cost : (m, m) float
        Arc costs, NaN off the arcs.
    blocked_by : (m, m) int
        -1 for an arc, else an index into ``blockers``.
    blockers : tuple of str
    zone_stats : tuple of ZoneStats
    groups : (m,) int, optional
        The point index of each node; None: node k is point k.
    points : tuple of str, optional
        The point names that ``groups`` indexes; None: ``names``.
    joints : (m, 6) float, optional
        Each node's joint values, degrees (carried for the arm's stages).
    configs : (m, 4) int, optional
        Each node's configuration ``[cf1, cf4, cf6, cfx]`` (carried likewise).

    Raises
    ------
    ValueError
        ``groups``, ``points``, ``joints`` or ``configs`` do not match the nodes.

    Examples
    --------
    >>> c = np.full((3, 3), np.nan)
    >>> c[0, 2] = c[2, 1] = 4.0
    >>> g = Graph(("a/0", "a/1", "b/0"), np.zeros((3, 3)), c, np.where(np.isnan(c), 0, -1),
    ...           ("cost",), groups=np.array([0, 0, 1]), points=("a", "b"))
    >>> g.n, g.n_points, g.group(2), g.nodes_of(0).tolist(), g.point_index("b")
    (3, 2, 1, [0, 1], 1)
    """

    names: tuple[str, ...]
    positions: np.ndarray
    cost: np.ndarray
    blocked_by: np.ndarray
    blockers: tuple[str, ...]
    zone_stats: tuple[ZoneStats, ...] = field(default=())
    groups: np.ndarray | None = None
    points: tuple[str, ...] | None = None
    joints: np.ndarray | None = None
    configs: np.ndarray | None = None

    def __post_init__(self):
        m = len(self.names)
        if self.groups is None:
            if self.points is not None:
                raise ValueError("Graph: points given without groups")
        else:
            groups = np.asarray(self.groups)
            if groups.shape != (m,) or not np.issubdtype(groups.dtype, np.integer):
                raise ValueError(f"Graph: groups must be ({m},) int, got {groups.shape} {groups.dtype}")
            n_points = m if self.points is None else len(self.points)
            if m and (groups.min() < 0 or groups.max() >= n_points):
                raise ValueError(f"Graph: groups must index the {n_points} points")
        for key, width in (("joints", 6), ("configs", 4)):
            value = getattr(self, key)
            if value is not None and np.shape(value) != (m, width):
                raise ValueError(f"Graph: {key} must be ({m}, {width}), got {np.shape(value)}")

    @property
    def n(self) -> int:
        """Number of nodes (the number of points when nodes are points)."""
        return len(self.names)

    @property
    def grouped(self) -> bool:
        """True when nodes are grouped by point (``groups`` given)."""
        return self.groups is not None

    @property
    def n_points(self) -> int:
        """Number of points."""
        return len(self.point_names)

    @property
    def point_names(self) -> tuple[str, ...]:
        """The names of the points, in point-index order."""
        if self.points is not None:
            return self.points
        return self.names

    @property
    def point_of(self) -> np.ndarray:
        """``(m,) int``: the point index of every node."""
        if self.groups is None:
            return np.arange(self.n)
        return np.asarray(self.groups, dtype=np.int64)

    def group(self, node: int) -> int:
        """The point index of ``node``."""
        return int(node) if self.groups is None else int(self.groups[node])

    def nodes_of(self, point: int) -> np.ndarray:
        """``(k,) int``: the nodes of ``point``, in index order."""
        if self.groups is None:
            return np.array([point], dtype=np.int64)
        return np.flatnonzero(np.asarray(self.groups) == point)

    def point_index(self, name: str) -> int:
        """Index of the point called ``name``; KeyError when unknown."""
        try:
            return self.point_names.index(name)
        except ValueError:
            raise KeyError(name) from None

    @property
    def arcs(self) -> np.ndarray:
        """``(n, n) bool``: True where i -> j is an arc."""
        return self.blocked_by < 0

    @property
    def n_arcs(self) -> int:
        return int(np.count_nonzero(self.arcs))

    @property
    def density(self) -> float:
        """arcs / (m (m - 1)) over nodes, the paper's Rho (0 for fewer than 2 nodes)."""
        n = self.n
        return self.n_arcs / (n * (n - 1)) if n > 1 else 0.0

    @property
    def symmetric(self) -> bool:
        """True when every arc's reverse is an arc of the same cost."""
        return symmetric_costs(self.cost)

    def index(self, name: str) -> int:
        """Index of the node called ``name``; KeyError when unknown."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def blocked_counts(self) -> dict[str, int]:
        """Number of ordered pairs each blocker rules out, in ``blockers`` order."""
        off = ~np.eye(self.n, dtype=bool)
        codes = self.blocked_by[off]
        counts = np.bincount(codes[codes >= 0], minlength=len(self.blockers))
        return {b: int(c) for b, c in zip(self.blockers, counts)}

    def to_dict(self) -> dict:
        """The graph file of the contract (``robtest graph --json``).

        When nodes are points: ``points``, ``arcs``, ``blocked`` as the
        contract says. When nodes are grouped by point, ``points`` still
        lists the points, ``nodes`` lists every node as ``{"name", "point"}``
        (plus ``joints`` and ``config`` when known), and ``arcs`` and
        ``blocked`` name nodes.
        """
        names = list(self.names)
        off = ~np.eye(self.n, dtype=bool)
        ai, aj = np.nonzero(self.arcs & off)  # row-major: the order of the pairs
        costs = np.round(self.cost[ai, aj], FILE_DECIMALS).tolist()
        arcs = [[names[i], names[j], c] for i, j, c in zip(ai.tolist(), aj.tolist(), costs)]
        bi, bj = np.nonzero(~self.arcs & off)
        codes = self.blocked_by[bi, bj].tolist()
        blocked = [
            [names[i], names[j], self.blockers[k]] for i, j, k in zip(bi.tolist(), bj.tolist(), codes)
        ]
        return {**self._file_head(), "arcs": arcs, "blocked": blocked}

    def file_data(self) -> dict:
        """:meth:`to_dict` with the arc and blocked lists as :class:`robtest.io.Rows`.

        What robtest writes (:func:`robtest.io.json_chunks` gives the same
        bytes as for :meth:`to_dict`), read from the matrices in blocks of
        rows: no Python object per pair, a few MB of temporaries.
        """
        names = self.names
        return {
            **self._file_head(),
            "arcs": Rows((names, names, None), lambda: self._file_rows(arcs=True)),
            "blocked": Rows((names, names, self.blockers), lambda: self._file_rows(arcs=False)),
        }

    def _file_head(self) -> dict:
        """The graph file's keys before its arcs: ``robtest``, ``points`` (and ``nodes`` when grouped)."""
        names = list(self.names)
        if not self.grouped:
            return {"robtest": 1, "points": names}
        points = list(self.point_names)
        nodes = [{"name": name, "point": points[g]} for name, g in zip(names, self.point_of.tolist())]
        if self.joints is not None:
            for node, q in zip(nodes, np.round(np.asarray(self.joints, dtype=float), 6).tolist()):
                node["joints"] = q
        if self.configs is not None:
            for node, cf in zip(nodes, np.asarray(self.configs).astype(int).tolist()):
                node["config"] = cf
        return {"robtest": 1, "points": points, "nodes": nodes}

    @staticmethod
    def file_bytes(names) -> int:
        """About how many bytes the graph file of nodes ``names`` takes (within some 10%).

        Every ordered pair is a row ``    ["from", "to", cost],``: the names
        as written, and a cost (or a blocker's name) of about 10 characters.
        """
        n = len(names)
        texts = sum(len(json_bytes(str(name))) for name in names)
        per_row = len('    [, , ],\n') + 10
        return n * (n - 1) * per_row + 2 * (n - 1) * texts + texts + 2 * n + 64

    def _file_rows(self, arcs: bool):
        """(from, to, cost or blocker) of the arcs, or of the other ordered pairs, row-major."""
        n = self.n
        rows = max(1, FILE_BLOCK_PAIRS // max(n, 1))
        for top in range(0, n, rows):
            codes = self.blocked_by[top: top + rows]
            i, j = np.nonzero(codes < 0 if arcs else codes >= 0)
            keep = i + top != j  # the diagonal is no move
            i, j = i[keep], j[keep]
            if arcs:
                yield i + top, j, np.round(self.cost[i + top, j], FILE_DECIMALS)
            else:
                yield i + top, j, codes[i, j]
