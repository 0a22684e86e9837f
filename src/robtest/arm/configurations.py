"""What the configuration graph is built from: nodes per point, and the moves between them.

Contract: a node is ``(point, slot, joints)``: one IK branch slot of a
point's TCP pose with absolute joint values (one per winding inside the
limits by the joint margin: axis 6 at +-400 gives up to three per branch)
and its ABB confdata. :func:`point_nodes` lists them all; :func:`pair_moves`
decides every unordered pair of points once (the path of a move and of its
reverse are the same, so feasibility, change and excursion of one give the
other); :func:`node_arcs` gives every node-to-node MoveL: from node ``u`` at
point i to the node ``v`` at point j on the same slot whose joints are
``u``'s plus the move's change, when the move can be followed from ``u``'s
joints within the limits. Blocked (ordered pair, slot) moves keep their
reason in the :class:`~.moves.MoveResults`.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np

from .kinematics import ArmKinematics
from .model import JOINTS, Margins
from .moves import MoveResults, Resolution, decide_moves, winding_ok

__all__ = ["Nodes", "PairMoves", "Arcs", "point_nodes", "pair_moves", "node_arcs", "joint_windings",
           "wanted_nodes"]

#: A move's end joints this close (deg) to a node's are that node (the change is summed from samples).
SAME_NODE_DEG = 1e-3


@dataclass(frozen=True, eq=False)
class Nodes:
    """Every node: ``point`` ``(N,) int``, ``slot`` ``(N,) int``, ``joints`` ``(N, 6)`` deg, ``config`` ``(N, 4) int``."""

    point: np.ndarray
    slot: np.ndarray
    joints: np.ndarray
    config: np.ndarray

    def __len__(self) -> int:
        return len(self.point)


@dataclass(frozen=True, eq=False)
class PairMoves:
    """The moves ``first[k] -> second[k]`` (``first < second``) and their decision."""

    first: np.ndarray
    second: np.ndarray
    results: MoveResults


@dataclass(frozen=True, eq=False)
class Arcs:
    """Node-to-node moves: ``source``/``target`` node indices, ``pair`` index, ``reverse`` (second -> first)."""

    source: np.ndarray
    target: np.ndarray
    pair: np.ndarray
    reverse: np.ndarray


def joint_windings(joints, lower, upper, margin) -> list[np.ndarray]:
    """Every winding of a joint vector ``(6,)`` inside ``[lower + margin, upper - margin]``.

    Examples
    --------
    >>> lo, hi = np.array([-180, -100, -60, -200, -120, -400.]), np.array([180, 110, 65, 200, 120, 400.])
    >>> [w.tolist() for w in joint_windings([0, 0, 0, 170, 0, 30], lo, hi, 1)]  # doctest: +NORMALIZE_WHITESPACE
    [[0.0, 0.0, 0.0, -190.0, 0.0, -330.0], [0.0, 0.0, 0.0, -190.0, 0.0, 30.0],
     [0.0, 0.0, 0.0, -190.0, 0.0, 390.0], [0.0, 0.0, 0.0, 170.0, 0.0, -330.0],
     [0.0, 0.0, 0.0, 170.0, 0.0, 30.0], [0.0, 0.0, 0.0, 170.0, 0.0, 390.0]]
    """
    q = 180.0 - np.mod(180.0 - np.asarray(joints, dtype=float), 360.0)
    choices = []
    for i in range(JOINTS):
        values = [q[i] + 360.0 * k for k in range(-2, 3)]
        choices.append([v for v in values if lower[i] + margin <= v <= upper[i] - margin])
    return [np.array(c) for c in product(*choices)]


def point_nodes(kin: ArmKinematics, tcp, margins: Margins) -> Nodes:
    """Every node of TCP poses ``(n, 4, 4)`` in the scene frame (in point, slot, winding order)."""
    tcp = np.asarray(tcp, dtype=float).reshape(-1, 4, 4)
    solutions = kin.solve(tcp)
    arm = kin.arm
    point, slot, joints = [], [], []
    for i in range(len(tcp)):
        for s in range(solutions.shape[1]):
            if np.isnan(solutions[i, s, 0]):
                continue
            for w in joint_windings(solutions[i, s], arm.lower_deg, arm.upper_deg, margins.joint_deg):
                point.append(i)
                slot.append(s)
                joints.append(w)
    joints = np.array(joints).reshape(-1, JOINTS)
    config = kin.confdata(joints) if len(joints) else np.zeros((0, 4), dtype=int)
    return Nodes(np.array(point, dtype=int), np.array(slot, dtype=int), joints, config)


def pair_moves(kin: ArmKinematics, tcp, margins: Margins, speed_mm_s: float, speed_deg_s: float,
               resolution: Resolution = Resolution()) -> PairMoves:
    """Decide the move of every unordered pair of TCP poses ``(n, 4, 4)`` once."""
    tcp = np.asarray(tcp, dtype=float).reshape(-1, 4, 4)
    first, second = np.triu_indices(len(tcp), 1)
    solutions = kin.solve(tcp)
    results = decide_moves(kin, tcp[first], tcp[second], margins, speed_mm_s, speed_deg_s, resolution,
                           start_joints=solutions[first], end_joints=solutions[second])
    return PairMoves(first, second, results)


def node_arcs(kin: ArmKinematics, nodes: Nodes, pairs: PairMoves, margins: Margins) -> Arcs:
    """Every feasible node-to-node move, both directions of every pair.

    Point pairs absent from ``pairs`` (blocked before the arm was asked) have no arcs.

    Examples
    --------
    >>> from robtest.arm.catalog import arm_by_name
    >>> from robtest.arm.kinematics import pose_matrices
    >>> kin = ArmKinematics(arm_by_name("abb_irb2400"))
    >>> tcp = pose_matrices([[900, -300, 600], [900, 300, 600]], [[0, 1, 0, 0]] * 2)
    >>> nodes = point_nodes(kin, tcp, Margins())
    >>> arcs = node_arcs(kin, nodes, pair_moves(kin, tcp, Margins(), 200, 500), Margins())
    >>> len(arcs.source) > 0, bool(np.all(nodes.slot[arcs.source] == nodes.slot[arcs.target]))
    (True, True)
    """
    arm = kin.arm
    index = {}
    for n in range(len(nodes)):
        index.setdefault((int(nodes.point[n]), int(nodes.slot[n])), []).append(n)
    pair_of = {(int(a), int(b)): k for k, (a, b) in enumerate(zip(pairs.first, pairs.second))}
    src, dst, pair, rev = [], [], [], []
    for n in range(len(nodes)):
        i, s = int(nodes.point[n]), int(nodes.slot[n])
        others = [j for j in range(int(nodes.point.max()) + 1)
                  if j != i and (j, s) in index and (min(i, j), max(i, j)) in pair_of]
        if not others:
            continue
        ks = np.array([pair_of[(min(i, j), max(i, j))] for j in others])
        back = np.array([i > j for j in others])
        ok, end = winding_ok(pairs.results, ks, np.full(len(ks), s), np.broadcast_to(nodes.joints[n], (len(ks), JOINTS)),
                             arm.lower_deg, arm.upper_deg, margins.joint_deg, reverse=back)
        for j, k, b, good, e in zip(others, ks, back, ok, end):
            if not good:
                continue
            for m in index[(j, s)]:
                if np.max(np.abs(nodes.joints[m] - e)) < SAME_NODE_DEG:
                    src.append(n)
                    dst.append(m)
                    pair.append(k)
                    rev.append(b)
    return Arcs(np.array(src, dtype=int), np.array(dst, dtype=int), np.array(pair, dtype=int), np.array(rev, dtype=bool))


def wanted_nodes(nodes: Nodes, wanted) -> np.ndarray:
    """``(N,) bool``: the nodes whose confdata is their point's wanted one (every node of a point without).

    ``wanted`` holds, per point, ABB confdata ``(cf1, cf4, cf6, cfx)`` or None
    (a scene point's ``config``, from a RAPID module's robtarget).

    Examples
    --------
    >>> nodes = Nodes(np.array([0, 0, 1]), np.array([0, 4, 0]), np.zeros((3, 6)),
    ...               np.array([[0, 0, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]]))
    >>> wanted_nodes(nodes, [(0, 0, 0, 1), None]).tolist()
    [False, True, True]
    """
    keep = np.ones(len(nodes), dtype=bool)
    for point, config in enumerate(wanted):
        if config is None:
            continue
        mine = nodes.point == point
        keep[mine] = np.all(nodes.config[mine] == np.asarray(config, dtype=int), axis=1)
    return keep
