"""Hausdorff and discrete Frechet distances against brute-force references on small curves."""

from functools import lru_cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robtest.check import distances
from robtest.check.distances import frechet, frechet_grid, hausdorff


def brute_hausdorff(p, q):
    d = np.linalg.norm(p[:, None] - q[None], axis=2)
    return max(d.min(axis=1).max(), d.min(axis=0).max())


def brute_frechet(p, q):
    """Eiter and Mannila's recursion, written out."""
    d = np.linalg.norm(p[:, None] - q[None], axis=2)

    @lru_cache(maxsize=None)
    def c(i, j):
        if i == 0 and j == 0:
            return d[0, 0]
        options = []
        if i > 0:
            options.append(c(i - 1, j))
        if j > 0:
            options.append(c(i, j - 1))
        if i > 0 and j > 0:
            options.append(c(i - 1, j - 1))
        return max(d[i, j], min(options))

    return c(len(p) - 1, len(q) - 1)


curve = st.integers(1, 30).flatmap(
    lambda n: st.lists(st.tuples(*[st.floats(-50, 50, allow_nan=False)] * 3),
                       min_size=n, max_size=n)).map(np.array)


@settings(max_examples=200, deadline=None)
@given(curve, curve)
def test_frechet_grid_matches_the_recursion(p, q):
    assert frechet_grid(p, q) == pytest.approx(brute_frechet(p, q), abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(curve, curve)
def test_hausdorff_matches_all_pairs(p, q):
    got = hausdorff(p, q)
    assert got.exact
    assert got.upper == pytest.approx(brute_hausdorff(p, q), abs=1e-9)
    assert got.upper <= frechet_grid(p, q) + 1e-9  # Hausdorff never exceeds Frechet


@settings(max_examples=200, deadline=None)
@given(curve, curve, st.integers(1, 6), st.integers(1, 5))
def test_hausdorff_by_branch_and_bound_matches_all_pairs(p, q, cap, run):
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(distances, "EXACT_CELLS", 0)   # never all pairs
        patch.setattr(distances, "MAX_EXACT", cap)   # and few points computed exactly
        patch.setattr(distances, "RUN", run)         # nearest points found through many boxes
        got = hausdorff(p, q)
    reference = brute_hausdorff(p, q)
    assert got.lower - 1e-9 <= reference <= got.upper + 1e-9
    if got.exact:
        assert got.upper == pytest.approx(reference, abs=1e-9)


def noisy_pair(rng, k):
    """A winding path and a noisy, partly re-timed copy of it, as a log would be."""
    t = np.linspace(0, 6 * np.pi, k)
    q = np.column_stack([100 * np.cos(t), 100 * np.sin(t), 10 * t])
    p = q + rng.normal(0, 0.3, q.shape)
    stall = slice(k // 3, k // 3 + k // 20)
    p[stall] = p[stall.start]          # the log waits where the ideal goes on
    p[k // 2] += [5.0, 0, 0]           # one far sample
    return p, q


@pytest.mark.parametrize("seed", range(4))
def test_the_bracket_holds_the_exact_distance_when_the_grid_is_not_solved(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    p, q = noisy_pair(rng, 400)
    exact = frechet_grid(p, q)
    monkeypatch.setattr(distances, "EXACT_CELLS", 10)       # force the windowed coupling
    monkeypatch.setattr(distances, "MAX_EXACT", 3)          # and a capped Hausdorff
    h = hausdorff(p, q)
    assert h.lower <= brute_hausdorff(p, q) + 1e-9 <= h.upper + 2e-9
    bracket = frechet(p, q, h.lower)
    assert bracket.lower - 1e-9 <= exact <= bracket.upper + 1e-9
    if bracket.exact:
        assert bracket.upper == pytest.approx(exact, abs=1e-9)


def test_a_certified_frechet_on_a_long_log_with_a_wait(monkeypatch):
    rng = np.random.default_rng(9)
    p, q = noisy_pair(rng, 3000)
    monkeypatch.setattr(distances, "EXACT_CELLS", 10)
    bracket = frechet(p, q, hausdorff(p, q).lower)
    assert bracket.lower <= bracket.upper
    small = slice(1000, 1400)  # a piece small enough to check exactly
    assert frechet_grid(p[small], q[small]) <= bracket.upper + 1e-9


def test_identical_curves_are_at_zero():
    q = np.cumsum(np.ones((50, 3)), axis=0)
    assert hausdorff(q, q).upper == 0.0 and frechet(q, q, 0.0).upper == 0.0


def test_a_nearest_point_through_the_boxes_is_the_nearest_of_all():
    rng = np.random.default_rng(5)
    p, _ = noisy_pair(rng, 5000)
    nearest = distances._Nearest(p)
    for point in np.vstack([rng.uniform(-120, 120, (40, 3)), p[::250] + 0.01]):
        true = float(np.linalg.norm(p - point, axis=1).min())
        for bound in (true * 1.5 + 1e-6, true + 1.0, 1e9):
            assert nearest.distance(point, bound) == pytest.approx(true, rel=1e-12, abs=1e-12)
