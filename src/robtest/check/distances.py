"""Whole-path distances of two sampled curves: discrete Hausdorff and discrete Frechet.

Contract: P = p_0 .. p_{k-1} and Q = q_0 .. q_{n-1} are sequences of points
(mm). In ``robtest check`` P is the log's judged samples and Q the ideal
trajectory re-timed to the log (each move's ideal motion stretched onto the
observed one, between matching arrivals and departures) sampled at the
log's instants: what a perfect run would have logged on the log's clock,
so k = n and a perfect run gives 0.

- **Hausdorff** H(P, Q) = max(max_i min_j |p_i - q_j|, max_j min_i |p_i -
  q_j|), the sequences taken as point sets. :func:`hausdorff` computes it
  exactly by branch and bound: a point's distance to the nearest of the
  other curve's points near it in index is an upper bound of its true
  nearest distance; points are taken in decreasing order of that bound, and
  their true nearest distance (over every point of the other curve) is
  computed until the next bound is no larger than the largest true distance
  found. Every point not computed then has a true distance at most its
  bound, at most that largest one: the result is exact. Past
  :data:`MAX_EXACT` points computed per direction it stops and returns the
  bracket [largest found, next bound]. Up to :data:`EXACT_CELLS` pairs it
  simply measures every pair.
- **Frechet** F(P, Q): the smallest, over monotone couplings of the two
  sequences (from (0, 0) to (k-1, n-1), each step advancing one index or
  both), of the largest distance of a coupled pair. :func:`frechet` gives a
  bracket [L, U] that holds F:

  - L = max(Hausdorff's lower end, |p_0 - q_0|, |p_{k-1} - q_{n-1}|): every
    point is coupled with some point of the other curve, and the ends with
    each other;
  - U = the cost of an explicit coupling: for k * n up to
    :data:`EXACT_CELLS`, the optimal one (dynamic programming over the whole
    grid, so L is not needed and U = F); otherwise (k = n) the diagonal
    (p_i with q_i), except in windows around the runs where |p_i - q_i| >
    L, each replaced by the optimal coupling from (a, a) to (b, b) within it
    (dynamic programming, windows of up to :data:`WINDOW_MAX` points; a
    longer one keeps its diagonal). Joining diagonal steps and window
    couplings is a monotone coupling, so U >= F.

  When U <= L the bracket is a point: F = L = U, certified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Bracket", "hausdorff", "frechet", "frechet_grid", "MAX_EXACT", "EXACT_CELLS",
           "WINDOW_MAX", "NEIGHBOURS"]

#: Points whose true nearest distance is computed, per direction, at most.
MAX_EXACT = 64
#: The whole coupling grid is solved when it has at most this many cells.
EXACT_CELLS = 4_000_000
#: Windows of the diagonal coupling solved exactly when at most this long.
WINDOW_MAX = 2000
#: Padding of a window around a run of far pairs, in points on each side.
WINDOW_PAD = 8
#: Index neighbours (each side) whose distance bounds a point's nearest one.
NEIGHBOURS = 1
#: Points handled at once when bounding: bounds the temporary arrays.
_CHUNK = 1 << 17
#: Consecutive points boxed together when looking for a point's nearest one.
RUN = 256


@dataclass(frozen=True)
class Bracket:
    """A distance known to lie in [lower, upper] (equal: exact), mm."""

    lower: float
    upper: float

    @property
    def exact(self) -> bool:
        return self.upper <= self.lower

    def to_dict(self) -> dict:
        return {"lower": round(self.lower, 6), "upper": round(self.upper, 6),
                "exact": self.exact}


def _squared(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``(k,)`` squared distances of the rows of ``a`` and ``b`` (``(k, 3)``, or ``b`` one point).

    Element-wise (twice as fast as ``einsum`` on three columns); every
    distance of this module is measured by it, so a bound and the true value
    it bounds are rounded alike.
    """
    gap = a - b
    gap *= gap
    return gap[:, 0] + gap[:, 1] + gap[:, 2]


def _neighbour_bounds(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each point's distance to the nearest point of the other curve within NEIGHBOURS indices.

    Returns the bounds for a's points and for b's points. With k != n, a's
    index i is compared with b's near i (n - 1) / (k - 1).
    """
    ka, kb = len(a), len(b)
    if ka == kb and NEIGHBOURS == 1:
        # The pairs (a_i, b_i), (a_i, b_i+1) and (a_i+1, b_i), each measured once for both curves.
        same, ahead, behind = np.empty(ka), np.empty(ka - 1), np.empty(ka - 1)
        for lo in range(0, ka, _CHUNK):  # blocks: the temporaries stay small
            hi = min(ka, lo + _CHUNK)
            same[lo:hi] = _squared(a[lo:hi], b[lo:hi])
            inner = min(ka - 1, hi)
            if lo < inner:
                ahead[lo:inner] = _squared(a[lo:inner], b[lo + 1:inner + 1])
                behind[lo:inner] = _squared(a[lo + 1:inner + 1], b[lo:inner])
        upper_a = same.copy()
        np.minimum(upper_a[:-1], ahead, out=upper_a[:-1])
        np.minimum(upper_a[1:], behind, out=upper_a[1:])
        upper_b = same
        np.minimum(upper_b[:-1], behind, out=upper_b[:-1])
        np.minimum(upper_b[1:], ahead, out=upper_b[1:])
        return np.sqrt(upper_a), np.sqrt(upper_b)
    upper_a = np.full(ka, np.inf)
    upper_b = np.full(kb, np.inf)
    partner = np.rint(np.arange(ka) * ((kb - 1) / max(ka - 1, 1))).astype(int)
    for shift in range(-NEIGHBOURS, NEIGHBOURS + 1):
        j = np.clip(partner + shift, 0, kb - 1)
        d = np.sqrt(_squared(a, b[j]))
        np.minimum(upper_a, d, out=upper_a)
        np.minimum.at(upper_b, j, d)
    # A point of b no point of a was paired with: bound it by a scan.
    for j in np.flatnonzero(~np.isfinite(upper_b)).tolist():
        upper_b[j] = float(np.sqrt(_squared(a, b[j]).min()))
    return upper_a, upper_b


class _Nearest:
    """True nearest distances from query points to the points of ``cloud``.

    The cloud is cut into runs of :data:`RUN` consecutive points, each with its
    bounding box. A query measures the points of the boxes that may hold one
    nearer than the best found so far, nearest boxes first: a sampled path
    passes near a point a few times, so a few boxes are opened, not the
    whole cloud.
    """

    def __init__(self, cloud: np.ndarray):
        self.cloud = cloud
        starts = np.arange(0, len(cloud), RUN)
        self.low = np.minimum.reduceat(cloud, starts, axis=0)
        self.high = np.maximum.reduceat(cloud, starts, axis=0)

    def distance(self, point: np.ndarray, bound: float) -> float:
        """The nearest distance to ``point``, known to be at most ``bound``."""
        outside = np.maximum(np.maximum(self.low - point, point - self.high), 0.0)
        # No point of a box is nearer than the box: rounding keeps that (it is monotonic).
        box = _squared(outside, 0.0)
        best = bound * bound
        boxes = np.flatnonzero(box < best)
        boxes = boxes[np.argsort(box[boxes], kind="stable")]
        taken, batch = 0, 4
        while taken < len(boxes):
            opened = boxes[taken:taken + batch]
            opened = opened[box[opened] < best]
            if not opened.size:
                break  # the boxes are in order: none after these can hold a nearer point
            rows = (opened[:, None] * RUN + np.arange(RUN)).ravel()
            best = min(best, float(_squared(self.cloud[rows[rows < len(self.cloud)]], point).min()))
            taken += batch
            batch *= 2
        return math.sqrt(best)


def _directed(a: np.ndarray, upper: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """max_i min_j |a_i - b_j| as a bracket, from the upper bounds of a's points."""
    nearest = _Nearest(b)
    bounds = upper.copy()
    best = 0.0
    for _ in range(MAX_EXACT):
        i = int(np.argmax(bounds))
        if bounds[i] <= best:
            return best, best
        best = max(best, nearest.distance(a[i], float(bounds[i])))
        bounds[i] = -np.inf
    return best, max(best, float(bounds.max()))


def hausdorff(p: np.ndarray, q: np.ndarray) -> Bracket:
    """The discrete Hausdorff distance of ``p`` ``(k, 3)`` and ``q`` ``(n, 3)`` (see the module).

    Examples
    --------
    >>> p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    >>> hausdorff(p, p + [0.0, 0.5, 0]).upper
    0.5
    """
    if len(p) * len(q) <= EXACT_CELLS:
        value = _all_pairs(p, q)
        return Bracket(value, value)
    upper_p, upper_q = _neighbour_bounds(p, q)
    low_p, high_p = _directed(p, upper_p, q)
    low_q, high_q = _directed(q, upper_q, p)
    return Bracket(max(low_p, low_q), max(high_p, high_q))


def _all_pairs(p: np.ndarray, q: np.ndarray) -> float:
    """The Hausdorff distance by every pair, in blocks of p's points."""
    nearest_q = np.full(len(q), np.inf)
    farthest_p = 0.0
    block = max(1, EXACT_CELLS // (8 * max(len(q), 1)))
    for lo in range(0, len(p), block):
        d = np.linalg.norm(p[lo:lo + block, None, :] - q[None, :, :], axis=2)
        farthest_p = max(farthest_p, float(d.min(axis=1).max()))
        np.minimum(nearest_q, d.min(axis=0), out=nearest_q)
    return max(farthest_p, float(nearest_q.max()))


def frechet_grid(p: np.ndarray, q: np.ndarray) -> float:
    """The discrete Frechet distance of ``p`` ``(k, 3)`` and ``q`` ``(n, 3)``, exactly.

    Dynamic programming over the k x n grid, one anti-diagonal at a time
    (each cell needs the two before): O(k n) work, O(k + n) memory.

    Examples
    --------
    >>> p = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])
    >>> frechet_grid(p, np.array([[0.0, 0, 0], [2, 0, 0]]))
    1.0
    """
    k, n = len(p), len(q)
    inf = math.inf
    # before[i + 1] holds F(i, c - 1 - i) of the previous anti-diagonal; index 0 stands
    # for i = -1, always infinite.
    before = np.full(k + 1, inf)
    older = np.full(k + 1, inf)
    for c in range(k + n - 1):
        lo, hi = max(0, c - n + 1), min(c, k - 1)
        i = np.arange(lo, hi + 1)
        d = np.linalg.norm(p[i] - q[c - i], axis=1)
        current = np.full(k + 1, inf)
        if c == 0:
            current[1] = d[0]
        else:
            reach = np.minimum(np.minimum(before[i], before[i + 1]), older[i])
            current[i + 1] = np.maximum(d, reach)
        older, before = before, current
    return float(before[k])


def frechet(p: np.ndarray, q: np.ndarray, lower: float) -> Bracket:
    """The discrete Frechet distance of ``p`` and ``q`` as a bracket (see the module).

    Parameters
    ----------
    p : (k, 3) float
    q : (n, 3) float
        n == k unless k * n <= EXACT_CELLS.
    lower : float
        A lower bound already known (Hausdorff's lower end).
    """
    k, n = len(p), len(q)
    ends = max(float(np.linalg.norm(p[0] - q[0])), float(np.linalg.norm(p[-1] - q[-1])))
    lower = max(lower, ends)
    if k * n <= EXACT_CELLS:
        value = frechet_grid(p, q)
        return Bracket(value, value)
    if k != n:
        raise ValueError("frechet: sequences of different lengths need k * n <= EXACT_CELLS")
    diagonal = np.concatenate([np.sqrt(np.einsum("ij,ij->i", gap, gap)) for gap in
                               (p[lo:lo + _CHUNK] - q[lo:lo + _CHUNK]
                                for lo in range(0, k, _CHUNK))])
    far = diagonal > lower
    upper = float(diagonal[~far].max(initial=0.0))
    for a, b in _windows(far, k):
        if b - a + 1 <= WINDOW_MAX:
            upper = max(upper, frechet_grid(p[a:b + 1], q[a:b + 1]))
        else:
            upper = max(upper, float(diagonal[a:b + 1].max()))
    return Bracket(lower, max(upper, lower))


def _windows(far: np.ndarray, k: int) -> list[tuple[int, int]]:
    """Index ranges [a, b] covering every run of ``far``, padded and merged."""
    if not far.any():
        return []
    edges = np.diff(np.concatenate([[0], far.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    out: list[tuple[int, int]] = []
    for a, b in zip((starts - WINDOW_PAD).tolist(), (stops + WINDOW_PAD).tolist()):
        a, b = max(a, 0), min(b, k - 1)
        if out and a <= out[-1][1] + 1:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out
