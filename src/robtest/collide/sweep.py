"""Deciding, with a guarantee, that a move's links stay clear of the zones and of each other.

Contract: :func:`sweep_moves` takes rows ``(move, slot)`` of moves that the
arm's proof followed on that branch slot (:func:`robtest.arm.moves.decide_moves`)
and decides for each whether every link capsule (:mod:`.links`) stays
farther than the clearance from every zone, and clear of every other link
it is paired with, on the whole move. The arm moves continuously, so:

- on an interval ``[t0, t1]`` of the move parameter (width ``h``) the proof
  of :mod:`robtest.arm.rates` bounds every joint's rate, ``|q_j'| <= M_j``;
  a point at distance ``r_j`` from joint ``j``'s axis then moves at most at
  ``sum_j r_j M_j`` (the distances bounded in every configuration by the
  chain's lengths, :attr:`~.links.LinkModel.reach`), and a point fixed to
  the flange at most at ``|b - a| + theta d`` (``d`` its distance from the
  TCP, ``theta`` the tool's rate of turn): a bound ``S`` of the speed of every
  point of a segment, per unit t;
- so at any ``t`` of the interval each point of the segment is within
  ``delta = S h / 2`` of where it is at the nearer end: if the capsule grown
  by ``delta`` is clear at both ends (a zone: farther than ``clearance +
  radius + delta``; two links: farther than the sum of their radii and
  growths), it is clear on the whole interval;
- where the grown test fails the interval is halved (the exact IK of its
  midpoint, and a witness test there), down to the resolution: a pair still
  undecided when every growth is below ``resolution_mm`` (or the interval
  below ``2^-22``) is blocked, UNDECIDED, and then comes within
  ``resolution_mm`` of touching. A witness (an exact pose where a capsule is
  within its clearance) blocks the move, BLOCKED.

Links start each move outside every zone (the end poses are tested exactly,
inside included) and never come within the clearance of one along it, so
they stay outside: a solid zone is entered only through its boundary. Zone
tests come from each kind's record: ``clearance_test`` (one clearance per
segment), else ``segment_sq_distance``, else ``zone_test`` once per distinct
clearance (the grown ones rounded up to a quarter of the resolution).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..arm.rates import BranchPaths, PathPoints
from ..arm.moves import Resolution
from ..geometry.segments import segment_segment_sq_distance
from ..geometry.status import BLOCKED, FREE, UNDECIDED
from ..shapes import kind_of
from ..tolerances import MAX_LENGTH_MM
from .links import LINKS, LinkModel, link_segments

__all__ = ["SweepResult", "sweep_moves", "MIN_INTERVAL", "CHUNK_ROWS"]

#: The narrowest interval of the move parameter the sweep splits to.
MIN_INTERVAL = 2.0 ** -Resolution().max_depth


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The decision of each row ``(move, slot)``.

    ``status`` ``(k,) int8``: FREE (proved clear), BLOCKED (a witness pose),
    UNDECIDED (blocked: undecided at the resolution); ``segment`` ``(k,)`` the
    link segment that hits (-1 when free); ``other`` ``(k,)`` the zone's
    index, or ``-1 - s`` for the link segment ``s`` it hits; ``t`` ``(k,)``
    the move parameter of the witness (or of the undecided interval's start).
    ``samples``: IK evaluations made (midpoints); ``tests``: segment tests.
    """

    status: np.ndarray
    segment: np.ndarray
    other: np.ndarray
    t: np.ndarray
    samples: int = 0
    tests: int = 0

    def reason(self, row: int, model: LinkModel, zone_names) -> str:
        """``forearm hits cabinet``, ``tool hits base``, ``... (undecided at 1 mm)``; ``ok`` when free."""
        if self.status[row] == FREE:
            return "ok"
        link = LINKS[model.link[self.segment[row]]]
        other = int(self.other[row])
        hit = zone_names[other] if other >= 0 else LINKS[model.link[-1 - other]]
        text = f"{link} hits {hit}"
        if self.status[row] == UNDECIDED:
            text += f" (undecided at {model.resolution_mm:g} mm)"
        return text


@dataclass(frozen=True, eq=False)
class _Checks:
    """Every pair to check: zone checks ``(segment, zone)`` then self checks ``(segment, segment)``."""

    first: np.ndarray  # (C,) segment
    second: np.ndarray  # (C,) zone index, or the other segment
    self_pair: np.ndarray  # (C,) bool
    moving: np.ndarray  # (C,) bool: some segment of it moves


def _checks(model: LinkModel, n_zones: int) -> _Checks:
    k = len(model)
    seg = np.repeat(np.arange(k), n_zones)
    zone = np.tile(np.arange(n_zones), k)
    pairs = model.self_pairs
    moves = np.any(model.reach > 0, axis=0) | ~np.isnan(model.rigid)
    # a pair is named by its later link in the chain (the one that moves more): "tool hits base"
    first = np.concatenate([seg, pairs[:, 1]]).astype(int)
    second = np.concatenate([zone, pairs[:, 0]]).astype(int)
    self_pair = np.concatenate([np.zeros(len(seg), bool), np.ones(len(pairs), bool)])
    moving = moves[first] | (self_pair & moves[np.where(self_pair, second, 0)])
    return _Checks(first, second, self_pair, moving)


class _Poses:
    """Link positions at the checked poses, and what is known of each check's distance there.

    A check's distance is the zone's to the segment (a zone check) or the
    segments' to each other (a self check), mm; ``lo``/``hi`` ``(P, C)``
    bracket it. A test ``distance <= reach`` is answered from the bracket when
    it can be, else computed: exactly (segment pairs, kinds with an exact
    distance; kept for every later test of that pose), or as the kind's test
    at that reach (kinds that only test a clearance; the bracket keeps the
    answer). Cheap lower bounds first: the zone's bounding box and ball.
    """

    def __init__(self, model: LinkModel, checks: _Checks, zones, clearance: float):
        self.model = model
        self.checks = checks
        self.shapes = [shape for _, shape in zones]
        self.kinds = [kind_of(s) for s in self.shapes]
        self.boxes = []
        for kind, shape in zip(self.kinds, self.shapes):
            box = kind.bounds(shape)
            if box is None:
                self.boxes.append(None)
            else:
                low, high = np.asarray(box[0], float), np.asarray(box[1], float)
                self.boxes.append((low, high, 0.5 * (low + high), 0.5 * float(np.linalg.norm(high - low))))
        self.clearance = float(clearance)
        self.quantum = model.resolution_mm / 4
        k, c = len(model), len(checks.first)
        self.count = 0
        self.a = np.zeros((0, k, 3))
        self.b = np.zeros((0, k, 3))
        self.lo = np.zeros((0, c))
        self.hi = np.zeros((0, c))
        self.tests = 0

    def add(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Store poses (segments ``(m, K, 3)``); their ids."""
        first, last = self.count, self.count + len(a)
        if last > len(self.a):  # room for twice as many
            size = max(2 * last, 1024)
            grown = [np.zeros((size,) + x.shape[1:]) for x in (self.a, self.b, self.lo)]
            for new, old in zip(grown, (self.a, self.b, self.lo)):
                new[:first] = old[:first]
            hi = np.full((size, self.hi.shape[1]), np.inf)
            hi[:first] = self.hi[:first]
            self.a, self.b, self.lo = grown
            self.hi = hi
        self.a[first:last], self.b[first:last] = a, b
        self.count = last
        return np.arange(first, last)

    def within(self, c: int, ids: np.ndarray, reach: np.ndarray) -> np.ndarray:
        """``(m,) bool``: check ``c``'s distance at poses ``ids`` is ``<= reach`` (both ``(m,)``)."""
        lo, hi = self.lo[ids, c], self.hi[ids, c]
        out = hi <= reach
        ask = np.flatnonzero(~out & (lo <= reach))
        if len(ask):
            out[ask] = self._compute(c, ids[ask], reach[ask])
        return out

    def _compute(self, c: int, ids: np.ndarray, reach: np.ndarray) -> np.ndarray:
        checks = self.checks
        i, j = checks.first[c], checks.second[c]
        self.tests += len(ids)
        p, q = self.a[ids, i], self.b[ids, i]
        if checks.self_pair[c]:
            d = np.sqrt(segment_segment_sq_distance(p, q, self.a[ids, j], self.b[ids, j]))
            self.lo[ids, c] = self.hi[ids, c] = d
            return d <= reach
        out = np.zeros(len(ids), dtype=bool)
        box = self.boxes[j]
        rows = np.arange(len(ids))
        if box is not None:  # the segment's box to the zone's, and to the zone's bounding ball
            low, high, centre, radius = box
            gap = np.maximum(np.maximum(low - np.maximum(p, q), np.minimum(p, q) - high), 0.0)
            bound = np.linalg.norm(gap, axis=1)
            bound = np.maximum(bound, np.sqrt(_point_segment_sq(centre, p, q)) - radius)
            self.lo[ids, c] = np.maximum(self.lo[ids, c], bound)
            rows = np.flatnonzero(bound <= reach)
        if not len(rows):
            return out
        kind, shape = self.kinds[j], self.shapes[j]
        at = ids[rows]
        if kind.clearance_test is None and kind.segment_sq_distance is not None:
            d = np.sqrt(kind.segment_sq_distance(shape, p[rows], q[rows]))
            self.lo[at, c] = self.hi[at, c] = d
            out[rows] = d <= reach[rows]
            return out
        exact = reach[rows]
        if kind.clearance_test is not None:
            hit = kind.clearance_test(shape, p[rows], q[rows], exact) != FREE
        else:
            hit = _grouped(kind.zone_test, shape, p[rows], q[rows], exact, self.quantum)
        self.hi[at[hit], c] = np.minimum(self.hi[at[hit], c], exact[hit])
        self.lo[at[~hit], c] = np.maximum(self.lo[at[~hit], c], np.nextafter(exact[~hit], np.inf))
        out[rows] = hit
        return out


def _point_segment_sq(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    dd = np.einsum("mi,mi->m", d, d)
    t = np.clip(np.einsum("mi,mi->m", point - a, d) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    gap = a + t[:, None] * d - point
    return np.einsum("mi,mi->m", gap, gap)


def _grouped(test, shape, a, b, reach, quantum) -> np.ndarray:
    """A kind's one-clearance test asked once per distinct clearance (rounded up to ``quantum``)."""
    if quantum > 0:
        reach = np.ceil(reach / quantum) * quantum
    out = np.zeros(len(a), dtype=bool)
    values, back = np.unique(reach, return_inverse=True)
    for k, value in enumerate(values):
        rows = np.flatnonzero(back.ravel() == k)
        out[rows] = test(shape, a[rows], b[rows], float(value)) != FREE
    return out


#: Rows (moves on a slot) swept together: bounds the poses' memory (about 1 KB per pose).
CHUNK_ROWS = 4000


def sweep_moves(model: LinkModel, paths: BranchPaths, move, slot, zones, clearance: float,
                start_key=None, end_key=None, start_joints=None, end_joints=None) -> SweepResult:
    """Decide rows ``(move, slot)``: do the links stay clear along the move on that branch?

    Parameters
    ----------
    model : LinkModel
        The arm's capsules.
    paths : BranchPaths
        The moves (their TCP poses) and the arm.
    move, slot : (k,) int
        The rows; each move must have been followed on its slot by the arm's proof.
    zones : sequence of (name, shape)
        Every zone, in scene order.
    clearance : float
        mm, the scene's clearance (a link blocks within clearance + radius).
    start_key, end_key : (k,) int, optional
        Which pose each row's move starts and ends at (the scene's point
        indices): rows sharing a pose and slot test it once. By default every
        row's ends are its own.
    start_joints, end_joints : (k, 8, 6) float, optional
        The IK of the rows' start and end poses when already known.

    Returns
    -------
    SweepResult
    """
    move = np.asarray(move, dtype=int)
    slot = np.asarray(slot, dtype=int)
    k = len(move)
    zones = list(zones)
    checks = _checks(model, len(zones))
    status = np.full(k, FREE, dtype=np.int8)
    segment = np.full(k, -1)
    other = np.full(k, -1)
    where = np.full(k, np.nan)
    if k == 0 or len(checks.first) == 0 or len(model) == 0:
        return SweepResult(status, segment, other, where)
    keys = [np.arange(k) if key is None else np.asarray(key, dtype=int) for key in (start_key, end_key)]
    samples = tests = 0
    for lo in range(0, k, CHUNK_ROWS):
        part = slice(lo, lo + CHUNK_ROWS)
        joints = [None if j is None else np.asarray(j)[part] for j in (start_joints, end_joints)]
        done = _sweep(model, paths, checks, zones, clearance, move[part], slot[part],
                      keys[0][part], keys[1][part], joints)
        status[part], segment[part], other[part], where[part] = done[:4]
        samples += done[4]
        tests += done[5]
    return SweepResult(status, segment, other, where, samples=samples, tests=tests)


def _sweep(model, paths, checks, zones, clearance, move, slot, start_key, end_key, joints):
    kin = paths.kin
    k = len(move)
    n_checks = len(checks.first)
    poses = _Poses(model, checks, zones, clearance)
    status = np.full(k, FREE, dtype=np.int8)
    segment = np.full(k, -1)
    other = np.full(k, -1)
    where = np.full(k, np.nan)
    exact_reach = np.where(checks.self_pair, model.radius[checks.first]
                           + model.radius[np.where(checks.self_pair, checks.second, 0)],
                           poses.clearance + model.radius[checks.first])

    def fail(rows, c, code, t):
        fresh = status[rows] == FREE
        rows, c, t = rows[fresh], np.broadcast_to(c, fresh.shape)[fresh], np.broadcast_to(t, fresh.shape)[fresh]
        status[rows] = code
        segment[rows] = checks.first[c]
        other[rows] = np.where(checks.self_pair[c], -1 - checks.second[c], checks.second[c])
        where[rows] = t

    def witness(ids, asked):
        """First check ``(m,)`` failing at poses ``ids`` with no growth (-1 none), among ``asked`` ``(m, C)``."""
        found = np.full(len(ids), -1)
        for c in range(n_checks):
            rows = np.flatnonzero(asked[:, c] & (found < 0))
            if len(rows):
                hit = poses.within(c, ids[rows], np.full(len(rows), exact_reach[c]))
                found[rows[hit]] = c
        return found

    # the ends: exact poses, every check, once per (pose, slot)
    ends = []
    for t_end, key, known in ((0.0, start_key, joints[0]), (1.0, end_key, joints[1])):
        pts = paths.points(move, slot, np.full(k, t_end), known)
        _, first, back = np.unique(np.stack([key, slot], axis=1), axis=0, return_index=True, return_inverse=True)
        a, b = link_segments(model, kin, pts.joints[first])
        ids = poses.add(a, b)
        found = witness(ids, np.ones((len(ids), n_checks), bool))[back.ravel()]
        bad = found >= 0
        fail(np.flatnonzero(bad), found[bad], BLOCKED, t_end)
        ends.append((pts, ids[back.ravel()]))

    (p0, id0), (p1, id1) = ends
    rows = np.flatnonzero(status == FREE)
    pending = np.broadcast_to(checks.moving, (len(rows), n_checks)).copy()
    t0, t1 = np.zeros(len(rows)), np.ones(len(rows))
    p0, p1, id0, id1 = p0.take(rows), p1.take(rows), id0[rows], id1[rows]
    parent = np.full((len(rows), 6), np.inf)
    item = rows
    samples = 0
    tcp_speed, turn = paths.tcp_speed, paths.turn_rate
    rigid = np.where(np.isnan(model.rigid), np.inf, model.rigid)
    finite_rigid = np.where(np.isfinite(rigid), rigid, 0.0)[None, :]
    second = np.where(checks.self_pair, checks.second, 0)
    while len(item):
        keep = (status[item] == FREE) & pending.any(axis=1)
        item, t0, t1, pending, parent = item[keep], t0[keep], t1[keep], pending[keep], parent[keep]
        p0, p1, id0, id1 = p0.take(keep), p1.take(keep), id0[keep], id1[keep]
        if not len(item):
            break
        h = t1 - t0
        m1 = np.fmin(paths.rate_bounds(p0, p1), parent)  # deg per unit t
        # inf x 0 is a joint that does not move the segment; a bound beyond any cell is no bound
        with np.errstate(invalid="ignore", over="ignore"):
            speed = np.nan_to_num(np.radians(m1)[:, :, None] * model.reach[None], nan=0.0, posinf=np.inf).sum(axis=1)
            mv = move[item]
            flange = np.where(np.isfinite(rigid), tcp_speed[mv][:, None] + turn[mv][:, None] * finite_rigid, np.inf)
            grow = np.fmin(speed, flange) * (h / 2)[:, None]  # (R, K) mm
        grow[~(grow <= MAX_LENGTH_MM)] = np.inf
        growth = grow[:, checks.first] + np.where(checks.self_pair, grow[:, second], 0.0)  # (R, C)
        reach = exact_reach[None, :] + growth
        for c in range(n_checks):
            ask = np.flatnonzero(pending[:, c] & np.isfinite(growth[:, c]))
            if not len(ask):
                continue
            bad = poses.within(c, id0[ask], reach[ask, c])
            bad[~bad] = poses.within(c, id1[ask[~bad]], reach[ask[~bad], c])
            pending[ask[~bad], c] = False
        left = pending.any(axis=1)
        if not left.any():
            break
        # stuck when every pending check's growth is within the resolution
        widest = np.max(np.where(pending, growth, 0.0), axis=1)
        stuck = left & ((widest <= model.resolution_mm) | (h <= MIN_INTERVAL * (1 + 1e-9)))
        if stuck.any():
            fail(item[stuck], np.argmax(pending[stuck], axis=1), UNDECIDED, t0[stuck])
        split = left & ~stuck
        if not split.any():
            break
        item, t0, t1, pending, m1 = item[split], t0[split], t1[split], pending[split], m1[split]
        p0, p1, id0, id1 = p0.take(split), p1.take(split), id0[split], id1[split]
        tm = (t0 + t1) / 2
        mv = move[item]
        # one IK per distinct midpoint of a move, shared by its slots
        key = np.stack([mv, tm.view(np.int64)], axis=1)
        uniq, first, back = np.unique(key, axis=0, return_index=True, return_inverse=True)
        solved = paths.solve(uniq[:, 0], tm[first])
        samples += len(uniq)
        pm = paths.points(mv, slot[item], tm, solved[back.ravel()])
        idm = poses.add(*link_segments(model, kin, pm.joints))
        found = witness(idm, pending)
        bad = found >= 0
        fail(item[bad], found[bad], BLOCKED, tm[bad])
        item = np.concatenate([item, item])
        t0, t1 = np.concatenate([t0, tm]), np.concatenate([tm, t1])
        pending = np.concatenate([pending, pending])
        parent = np.concatenate([m1, m1])
        p0, p1 = PathPoints.join([p0, pm]), PathPoints.join([pm, p1])
        id0, id1 = np.concatenate([id0, idm]), np.concatenate([idm, id1])
    return status, segment, other, where, samples, poses.tests
