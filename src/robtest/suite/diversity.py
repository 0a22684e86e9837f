"""How different the trajectories of a suite are: shared moves and the distance between them.

Contract: for every pair of trajectories A, B, with S(T) the set of moves
(segments: a move and its reverse once; each direction its own with
``directed``) of trajectory T:

- ``shared``: |S(A) & S(B)|; ``share``: shared / min(|S(A)|, |S(B)|), the
  part of the shorter one the other repeats (0: nothing in common, 1: one
  runs along the other);
- ``distance``: the Jaccard distance 1 - |S(A) & S(B)| / |S(A) | S(B)|, a
  metric on move sets (1: disjoint);
- ``hausdorff_mm``: the Hausdorff distance between the two polylines the
  TCP follows, as a bracket ``[lower, upper]``: each polyline is sampled at
  :data:`SAMPLES` evenly spaced points (its corners included) and each
  sample's exact distance to the other polyline taken; the largest is a
  lower bound, and since a polyline's every point is within half a step of
  a sample, the true distance is at most that plus half the larger step.
  Computed for suites of at most :data:`MAX_GEOMETRIC` trajectories (the
  pairs grow with K squared).

Shares and distances are for all pairs at once (products of move masks);
the summary (largest and mean share, smallest and mean distance) is over
every pair, the pairs themselves are listed for suites of at most
:data:`MAX_PAIRS` trajectories.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..check.deviation import polyline_distance
from ..check.distances import Bracket

__all__ = ["Diversity", "Pair", "diversity", "SAMPLES", "MAX_GEOMETRIC", "MAX_PAIRS"]

#: Samples along each trajectory for the Hausdorff bracket.
SAMPLES = 400

#: The Hausdorff distances are computed for suites of at most this many trajectories.
MAX_GEOMETRIC = 20

#: The pairs are listed for suites of at most this many trajectories (1,225 pairs).
MAX_PAIRS = 50


@dataclass(frozen=True)
class Pair:
    """Two trajectories (1-based indices in the suite) and how they differ."""

    a: int
    b: int
    shared: int
    share: float
    distance: float
    hausdorff: Bracket | None = None


@dataclass(frozen=True)
class Diversity:
    """Every pair, and the summary over them (None for fewer than two trajectories)."""

    pairs: tuple[Pair, ...]
    max_share: float | None
    mean_share: float | None
    min_distance: float | None
    mean_distance: float | None
    min_hausdorff_mm: float | None = None

    def to_dict(self) -> dict:
        from ..io import rounded

        pairs = []
        for p in self.pairs:
            item = {"a": p.a, "b": p.b, "shared": p.shared, "share": rounded(p.share),
                    "distance": rounded(p.distance)}
            if p.hausdorff is not None:
                item["hausdorff_mm"] = [rounded(p.hausdorff.lower), rounded(p.hausdorff.upper)]
            pairs.append(item)
        return {
            "max_share": rounded(self.max_share),
            "mean_share": rounded(self.mean_share),
            "min_distance": rounded(self.min_distance),
            "mean_distance": rounded(self.mean_distance),
            "min_hausdorff_mm": rounded(self.min_hausdorff_mm),
            "pairs": pairs,
        }


def _samples(vertices: np.ndarray) -> tuple[np.ndarray, float]:
    """About :data:`SAMPLES` points along the polyline (its corners included) and the largest step."""
    if len(vertices) < 2:
        return vertices, 0.0
    lengths = np.linalg.norm(np.diff(vertices, axis=0), axis=1)
    total = float(lengths.sum())
    if total <= 0:
        return vertices, 0.0
    out, largest = [vertices[:1]], 0.0
    for a, b, length in zip(vertices[:-1], vertices[1:], lengths):
        pieces = max(int(np.ceil(SAMPLES * length / total)), 1)
        t = np.arange(1, pieces + 1)[:, None] / pieces
        out.append(a + t * (b - a))
        largest = max(largest, float(length) / pieces)
    return np.concatenate(out), largest


def _hausdorff(a: np.ndarray, b: np.ndarray) -> Bracket:
    """The bracket of the module's contract between polylines ``a`` and ``b`` ``(k, 3)``."""
    sa, step_a = _samples(a)
    sb, step_b = _samples(b)
    lower = max(float(polyline_distance(sa, b)[0].max()), float(polyline_distance(sb, a)[0].max()))
    return Bracket(lower, lower + 0.5 * max(step_a, step_b))


def diversity(masks: np.ndarray, polylines=None) -> Diversity:
    """The pairs of a suite.

    Parameters
    ----------
    masks : (K, k) bool
        The moves each trajectory uses (rows in suite order).
    polylines : sequence of (n_t, 3) float, optional
        Each trajectory's waypoints, mm; the Hausdorff brackets need them
        (and K <= :data:`MAX_GEOMETRIC`).

    Returns
    -------
    Diversity

    Examples
    --------
    >>> d = diversity(np.array([[1, 1, 0, 0], [0, 1, 1, 0], [0, 0, 0, 1]], dtype=bool))
    >>> [(p.a, p.b, p.shared, p.share, round(p.distance, 3)) for p in d.pairs]
    [(1, 2, 1, 0.5, 0.667), (1, 3, 0, 0.0, 1.0), (2, 3, 0, 0.0, 1.0)]
    """
    rows = np.asarray(masks, dtype=np.int64)
    count = rows.shape[0]
    if count < 2:
        return Diversity((), None, None, None, None)
    shared = rows @ rows.T
    size = np.diag(shared)
    smaller = np.minimum(size[:, None], size[None, :])
    union = size[:, None] + size[None, :] - shared
    share = np.divide(shared, smaller, out=np.zeros(shared.shape), where=smaller > 0)
    distance = 1.0 - np.divide(shared, union, out=np.ones(shared.shape), where=union > 0)
    upper = np.triu_indices(count, 1)
    geometric = polylines is not None and count <= MAX_GEOMETRIC
    pairs = []
    if count <= MAX_PAIRS:
        for i, j in zip(*(index.tolist() for index in upper)):
            bracket = None
            if geometric:
                bracket = _hausdorff(np.asarray(polylines[i], float), np.asarray(polylines[j], float))
            pairs.append(Pair(i + 1, j + 1, int(shared[i, j]), float(share[i, j]),
                              float(distance[i, j]), bracket))
    nearest = min(p.hausdorff.lower for p in pairs) if geometric else None
    return Diversity(tuple(pairs), float(share[upper].max()), float(share[upper].mean()),
                     float(distance[upper].min()), float(distance[upper].mean()), nearest)
