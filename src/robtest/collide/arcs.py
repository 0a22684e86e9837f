"""The link check applied to the configuration graph's node arcs (an arc filter).

Contract: :class:`LinkFilter` is built from a scene with an arm and called
with a batch of node arcs the arm's proof accepted (after the points' own
test: a move whose TCP segment is blocked is never asked about). It returns
``(k,) int``: -1 where the move's links stay clear (:func:`.sweep.sweep_moves`),
else the index into :attr:`LinkFilter.reasons` of why not (``forearm hits
cabinet``, ``tool hits base``, ``... (undecided at 1 mm)``). Arcs that follow
the same path (the two directions of a move, the windings of a node: whole
turns do not move a link) are decided once.

The batch is any object with the fields of the configuration graph's arc
batch: ``kin``, ``graph_nodes`` (with ``point``), ``source``, ``target``,
``start_tcp``, ``end_tcp`` ``(k, 4, 4)`` (the arc's direction), ``slot``,
``move`` (the decided pair) and ``reverse`` (the arc runs the pair's path
from its end). The graph wires it as ``ArcFilter(f.reasons, f)``.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from ..arm.rates import BranchPaths
from ..geometry.status import FREE, UNDECIDED
from .links import LINKS, link_model
from .sweep import sweep_moves

__all__ = ["LinkFilter", "LINK_METHOD"]

#: How the links are decided (the graph summary's method column).
LINK_METHOD = "link capsules, travel-bounded sweep"


class LinkFilter:
    """The arm's links against the scene's zones and each other, per node arc.

    Parameters
    ----------
    scene : Scene
        With an ``arm`` (an OPW arm with ``b = 0``); its ``arm_links``
        adjust the capsules.

    Attributes
    ----------
    reasons : tuple of str
        Every reason the filter may give, in a fixed order.
    model : LinkModel
    counts : (3,) int
        Paths (a move on a slot) decided free, blocked and undecided so far;
        ``time_s`` the time spent (summed over the threads that call it at once).
    """

    def __init__(self, scene):
        self.model = link_model(scene.arm, scene.arm_links)
        ignored = scene.arm_links.ignore_zones if scene.arm_links is not None else ()
        self.zones = [(z.name, z.shape) for z in scene.zones if z.name not in ignored]
        self.clearance = scene.clearance
        self.margins = scene.arm.margins
        names = list(dict.fromkeys(LINKS[i] for i in self.model.link))
        partners = [z for z, _ in self.zones] + names
        hits = [f"{link} hits {other}" for link in names for other in partners if other != link]
        undecided = [f"{text} (undecided at {self.model.resolution_mm:g} mm)" for text in hits]
        self.reasons = tuple(hits + undecided)
        self._index = {text: k for k, text in enumerate(self.reasons)}
        self._lock = threading.Lock()
        self.counts = np.zeros(3, dtype=np.int64)
        self.time_s = 0.0
        self.samples = 0
        self.tests = 0

    def __call__(self, batch) -> np.ndarray:
        t0 = time.perf_counter()
        move = np.asarray(batch.move, dtype=int)
        slot = np.asarray(batch.slot, dtype=int)
        reverse = np.asarray(batch.reverse, dtype=bool)
        out = np.full(len(move), -1)
        if not len(move):
            return out
        point = np.asarray(batch.graph_nodes.point)
        source, target = point[np.asarray(batch.source)], point[np.asarray(batch.target)]
        # one path per (move, slot), run in the pair's own direction
        paths_key, first, back = np.unique(np.stack([move, slot], axis=1), axis=0, return_index=True,
                                           return_inverse=True)
        moves, local = np.unique(paths_key[:, 0], return_inverse=True)
        lead = first[np.searchsorted(paths_key[:, 0], moves)]  # an arc of each move
        flip = reverse[lead]
        start = np.where(flip[:, None, None], batch.end_tcp[lead], batch.start_tcp[lead])
        end = np.where(flip[:, None, None], batch.start_tcp[lead], batch.end_tcp[lead])
        start_point = np.where(flip, target[lead], source[lead])
        end_point = np.where(flip, source[lead], target[lead])
        paths = BranchPaths(batch.kin, start, end, self.margins)
        points = np.unique(np.concatenate([start_point, end_point]))
        solved = batch.kin.solve(_poses(points, start_point, end_point, start, end))
        ik = dict(zip(points.tolist(), solved))
        rows_move = local.ravel()
        rows_slot = paths_key[:, 1]
        s_key, e_key = start_point[rows_move], end_point[rows_move]
        result = sweep_moves(self.model, paths, rows_move, rows_slot, self.zones, self.clearance,
                             start_key=s_key, end_key=e_key,
                             start_joints=np.stack([ik[int(p)] for p in s_key]),
                             end_joints=np.stack([ik[int(p)] for p in e_key]))
        names = [z for z, _ in self.zones]
        verdict = np.array([-1 if result.status[r] == FREE else self._index[result.reason(r, self.model, names)]
                            for r in range(len(rows_move))], dtype=int)
        out = verdict[back.ravel()]
        with self._lock:  # the graph checks batches on several threads at once
            self.counts += (int(np.count_nonzero(result.status == FREE)),
                            int(np.count_nonzero((result.status != FREE) & (result.status != UNDECIDED))),
                            int(np.count_nonzero(result.status == UNDECIDED)))
            self.samples += result.samples
            self.tests += result.tests
            self.time_s += time.perf_counter() - t0
        return out


def _poses(points, start_point, end_point, start, end) -> np.ndarray:
    """The TCP pose ``(p, 4, 4)`` of each of ``points``, from the moves that start or end there."""
    poses = {}
    for p, pose in zip(start_point.tolist() + end_point.tolist(), list(start) + list(end)):
        poses.setdefault(p, pose)
    return np.stack([poses[int(p)] for p in points])
