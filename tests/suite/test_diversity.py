"""Diversity figures recomputed independently: shares and Jaccard distances from Python sets,
Hausdorff brackets against dense sampling and against distances known in closed form."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from robtest.suite.diversity import MAX_GEOMETRIC, MAX_PAIRS, diversity


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each of ``points`` (k, 3) to the segment a-b, by projection."""
    ab = b - a
    length2 = float(ab @ ab)
    t = np.zeros(len(points)) if length2 == 0 else np.clip((points - a) @ ab / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def _to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    return np.min([_segment_distance(points, a, b) for a, b in zip(vertices[:-1], vertices[1:])], axis=0)


def _dense(vertices: np.ndarray, per_segment: int = 4000) -> tuple[np.ndarray, float]:
    t = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    pieces = [a + t * (b - a) for a, b in zip(vertices[:-1], vertices[1:])]
    step = max(float(np.linalg.norm(b - a)) / per_segment for a, b in zip(vertices[:-1], vertices[1:]))
    return np.concatenate(pieces), step


def _dense_hausdorff(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """``(estimate, slack)``: the true Hausdorff distance is in [estimate, estimate + slack]
    (the distance to a set is 1-Lipschitz, every point is within half a step of a sample)."""
    sa, step_a = _dense(a)
    sb, step_b = _dense(b)
    estimate = max(float(_to_polyline(sa, b).max()), float(_to_polyline(sb, a).max()))
    return estimate, 0.5 * max(step_a, step_b)


@pytest.mark.parametrize("seed", range(8))
def test_shares_and_distances_match_a_count_over_sets(seed):
    rng = np.random.default_rng(seed)
    k, items = int(rng.integers(2, 7)), int(rng.integers(5, 30))
    masks = rng.random((k, items)) < 0.3
    masks[0] = False if seed == 3 else masks[0]  # an empty trajectory once
    d = diversity(masks)
    sets = [set(np.flatnonzero(row).tolist()) for row in masks]
    shares, distances = [], []
    for (i, a), (j, b) in itertools.combinations(enumerate(sets), 2):
        pair = d.pairs[len(shares)]
        assert (pair.a, pair.b) == (i + 1, j + 1)
        shared = len(a & b)
        share = shared / min(len(a), len(b)) if min(len(a), len(b)) else 0.0
        distance = 1.0 - len(a & b) / len(a | b) if a | b else 0.0
        assert pair.shared == shared
        assert pair.share == pytest.approx(share) and pair.distance == pytest.approx(distance)
        shares.append(share)
        distances.append(distance)
    assert len(d.pairs) == k * (k - 1) // 2
    assert d.max_share == pytest.approx(max(shares)) and d.mean_share == pytest.approx(np.mean(shares))
    assert d.min_distance == pytest.approx(min(distances))
    assert d.mean_distance == pytest.approx(np.mean(distances))


def test_jaccard_distance_is_a_metric_on_the_suite():
    rng = np.random.default_rng(11)
    masks = rng.random((7, 12)) < 0.4
    d = diversity(masks)
    dist = np.zeros((7, 7))
    for p in d.pairs:
        dist[p.a - 1, p.b - 1] = dist[p.b - 1, p.a - 1] = p.distance
    for i, j, k in itertools.permutations(range(7), 3):
        assert dist[i, k] <= dist[i, j] + dist[j, k] + 1e-12


def test_fewer_than_two_trajectories_have_no_pairs():
    d = diversity(np.ones((1, 4), dtype=bool), [np.zeros((2, 3))])
    assert d.pairs == () and d.max_share is None and d.min_hausdorff_mm is None
    assert d.to_dict()["pairs"] == [] and d.to_dict()["mean_distance"] is None


@pytest.mark.parametrize("seed", range(6))
def test_hausdorff_brackets_hold_the_densely_sampled_distance(seed):
    rng = np.random.default_rng(50 + seed)
    lines = [rng.uniform(-500, 500, size=(int(rng.integers(2, 7)), 3)) for _ in range(3)]
    masks = np.eye(3, dtype=bool)
    d = diversity(masks, lines)
    for pair in d.pairs:
        estimate, slack = _dense_hausdorff(lines[pair.a - 1], lines[pair.b - 1])
        low, high = pair.hausdorff.lower, pair.hausdorff.upper
        # low <= true <= high, and the true distance is within [estimate, estimate + slack]
        assert low <= estimate + slack + 1e-9
        assert high >= estimate - 1e-9
        assert low <= high
    assert d.min_hausdorff_mm == pytest.approx(min(p.hausdorff.lower for p in d.pairs))


def test_hausdorff_of_shapes_known_in_closed_form():
    # two parallel segments 30 mm apart: 30; a segment and its extension by 40 mm: 40
    a = np.array([[0.0, 0, 0], [100, 0, 0]])
    b = np.array([[0.0, 30, 0], [100, 30, 0]])
    c = np.array([[0.0, 0, 0], [140, 0, 0]])
    d = diversity(np.eye(3, dtype=bool), [a, b, c])
    brackets = {(p.a, p.b): p.hausdorff for p in d.pairs}
    assert brackets[(1, 2)].lower <= 30.0 <= brackets[(1, 2)].upper
    assert brackets[(1, 3)].lower <= 40.0 <= brackets[(1, 3)].upper
    assert brackets[(1, 2)].lower == pytest.approx(30.0)  # sampled ends are on both lines
    # a trajectory against itself reversed: the same line
    e = diversity(np.ones((2, 1), dtype=bool), [a, a[::-1]])
    assert e.pairs[0].hausdorff.lower == pytest.approx(0.0, abs=1e-9)
    assert e.pairs[0].share == 1.0 and e.pairs[0].distance == 0.0


def test_large_suites_keep_the_summary_but_not_every_pair():
    rng = np.random.default_rng(3)
    big = rng.random((MAX_PAIRS + 1, 40)) < 0.2
    d = diversity(big)
    assert d.pairs == () and d.max_share is not None
    lines = [rng.uniform(0, 10, size=(3, 3)) for _ in range(MAX_GEOMETRIC + 1)]
    mid = diversity(rng.random((MAX_GEOMETRIC + 1, 10)) < 0.5, lines)
    assert mid.pairs and all(p.hausdorff is None for p in mid.pairs) and mid.min_hausdorff_mm is None
