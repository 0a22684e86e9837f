"""Distance from observed samples to the ideal path: straight stretches and corner paths.

Contract: the distance of a sample is to the nearest point of the path (any
point of a piece, not the nearest vertex or ideal sample), in closed form,
exact up to floating-point rounding:

- to a segment: project, clamp to its ends (a zero-length segment counts as
  its point);
- to a corner path, the quadratic Bezier curve B(u) = (1-u)^2 A + 2(1-u)u C
  + u^2 B on [0, 1]: the squared distance's derivative is a cubic in u; its
  real roots in [0, 1] (Cardano's formulas, then two Newton steps) and the
  two ends are the candidates, the nearest wins. A corner with no turn is
  its chord.

:func:`path_distance` measures each sample against the pieces of the moves
it may belong to (a window of moves, from the judging) and says which move's
piece is nearest: a straight stretch is its move's; a corner's first half
belongs to the move arriving at its point, its second half to the one
leaving it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["polyline_distance", "segment_distance", "corner_distance", "path_distance"]

#: Samples handled at once: bounds the (chunk, segments, 3) work arrays.
CHUNK_SAMPLES = 8192


def polyline_distance(samples: np.ndarray, vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each sample to the polyline through ``vertices``.

    Parameters
    ----------
    samples : (k, 3) float
    vertices : (m, 3) float
        m >= 1; segment s joins vertex s to vertex s + 1 (a single vertex is
        one zero-length segment).

    Returns
    -------
    distance : (k,) float
        To the nearest point of the polyline, same unit as the inputs.
    segment : (k,) int
        The nearest segment (the first of equally near ones).

    Examples
    --------
    >>> d, s = polyline_distance(np.array([[5.0, 3, 0], [12, 0, 0]]),
    ...                          np.array([[0.0, 0, 0], [10, 0, 0], [10, 10, 0]]))
    >>> d.tolist(), s.tolist()
    ([3.0, 2.0], [0, 0])
    """
    p = np.asarray(samples, dtype=float).reshape(-1, 3)
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    starts = v[:-1] if len(v) > 1 else v
    spans = np.diff(v, axis=0) if len(v) > 1 else np.zeros((1, 3))
    span2 = np.einsum("ij,ij->i", spans, spans)
    distance = np.empty(len(p))
    segment = np.empty(len(p), dtype=int)
    for lo in range(0, len(p), CHUNK_SAMPLES):
        chunk = p[lo:lo + CHUNK_SAMPLES]
        rel = chunk[:, None, :] - starts[None, :, :]               # (c, s, 3)
        along = np.einsum("csk,sk->cs", rel, spans)
        t = np.clip(np.divide(along, span2, out=np.zeros_like(along), where=span2 > 0), 0.0, 1.0)
        gap = rel - t[:, :, None] * spans[None, :, :]
        d2 = np.einsum("csk,csk->cs", gap, gap)
        nearest = np.argmin(d2, axis=1)
        segment[lo:lo + len(chunk)] = nearest
        distance[lo:lo + len(chunk)] = np.sqrt(d2[np.arange(len(chunk)), nearest])
    return distance, segment


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each ``p`` ``(k, 3)`` to its segment ``a -> b`` (each ``(k, 3)``).

    Returns the distances ``(k,)`` and where along the segment the nearest
    point is, ``(k,)`` in [0, 1].
    """
    span = b - a
    return _to_segment(p - a, span, np.einsum("ij,ij->i", span, span))


def _to_segment(rel: np.ndarray, span: np.ndarray,
                span2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance and nearest parameter of points ``rel`` from their segments' starts,
    along ``span`` of squared length ``span2`` (:func:`segment_distance`)."""
    along = np.einsum("ij,ij->i", rel, span)
    t = np.clip(np.divide(along, span2, out=np.zeros_like(along), where=span2 > 0), 0.0, 1.0)
    gap = rel - t[:, None] * span
    return np.sqrt(np.einsum("ij,ij->i", gap, gap)), t


def _cubic_roots(c3, c2, c1, c0) -> np.ndarray:
    """``(k, 3)`` real roots of ``c3 u^3 + c2 u^2 + c1 u + c0`` (c3 != 0); NaN where fewer."""
    a, b, c = c2 / c3, c1 / c3, c0 / c3
    p = b - a * a / 3.0
    q = 2.0 * a**3 / 27.0 - a * b / 3.0 + c
    disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
    roots = np.full((len(c3), 3), np.nan)
    one = disc > 0
    root = np.sqrt(np.where(one, disc, 0.0))
    roots[one, 0] = np.cbrt(-q[one] / 2.0 + root[one]) + np.cbrt(-q[one] / 2.0 - root[one])
    three = ~one
    if three.any():
        pp = np.minimum(p[three], 0.0)
        scale = 2.0 * np.sqrt(-pp / 3.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            cosine = np.where(pp < 0, 3.0 * q[three] / (pp * scale), 0.0)
        theta = np.arccos(np.clip(cosine, -1.0, 1.0)) / 3.0
        for n in range(3):
            roots[three, n] = scale * np.cos(theta - 2.0 * np.pi * n / 3.0)
    return roots - a[:, None] / 3.0


def corner_distance(p: np.ndarray, a: np.ndarray, c: np.ndarray,
                    b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each ``p`` ``(k, 3)`` to its corner path from ``a`` via ``c`` to ``b``.

    Returns the distances ``(k,)`` and the curve parameter ``u`` ``(k,)`` in
    [0, 1] of the nearest point (see the module docstring).

    Examples
    --------
    >>> corner = [np.array([[0.0, -1, 0]]), np.array([[0.0, 0, 0]]), np.array([[1.0, 0, 0]])]
    >>> d, u = corner_distance(np.array([[0.0, 0, 0]]), *corner)
    >>> round(float(d[0]), 6), round(float(u[0]), 6)  # the curve's middle, (1/4, -1/4)
    (0.353553, 0.5)
    """
    b1 = 2.0 * (c - a)
    b2 = a - 2.0 * c + b
    w = a - p
    c3 = 2.0 * np.einsum("ij,ij->i", b2, b2)
    c2 = 3.0 * np.einsum("ij,ij->i", b1, b2)
    c1 = np.einsum("ij,ij->i", b1, b1) + 2.0 * np.einsum("ij,ij->i", w, b2)
    c0 = np.einsum("ij,ij->i", w, b1)
    scale = np.einsum("ij,ij->i", b1, b1) + c3
    curved = c3 > 1e-12 * np.maximum(scale, 1e-300)
    candidates = np.column_stack([np.zeros(len(p)), np.ones(len(p)), np.full((len(p), 3), np.nan)])
    if curved.any():
        roots = _cubic_roots(c3[curved], c2[curved], c1[curved], c0[curved])
        coef = [x[curved][:, None] for x in (c3, c2, c1, c0)]
        for _ in range(2):  # Newton steps: Cardano's formulas lose digits near double roots
            value = ((coef[0] * roots + coef[1]) * roots + coef[2]) * roots + coef[3]
            slope = (3.0 * coef[0] * roots + 2.0 * coef[1]) * roots + coef[2]
            step = np.divide(value, slope, out=np.zeros_like(value), where=slope != 0)
            roots = np.where(np.isfinite(step), roots - step, roots)
        candidates[curved, 2:] = roots
    flat = ~curved
    if flat.any():  # no turn: the chord from a to b
        _, t = segment_distance(p[flat], a[flat], b[flat])
        candidates[flat, 2] = t
    u = np.clip(np.nan_to_num(candidates, nan=0.0), 0.0, 1.0)                 # (k, 5)
    points = (a[:, None] + u[..., None] * b1[:, None] + (u**2)[..., None] * b2[:, None])
    d2 = np.einsum("ijk,ijk->ij", points - p[:, None], points - p[:, None])
    best = np.argmin(d2, axis=1)
    rows = np.arange(len(p))
    return np.sqrt(d2[rows, best]), u[rows, best]


def path_distance(ideal, samples: np.ndarray, first: np.ndarray,
                  last: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance of each sample to the ideal path's pieces of moves ``first .. last``.

    Parameters
    ----------
    ideal : IdealTrajectory
    samples : (k, 3) float
    first, last : (k,) int
        The moves (1-based, ``first <= last``) each sample is measured against.

    Returns
    -------
    distance : (k,) float
    move : (k,) int
        The move whose piece is nearest (see the module docstring).

    Samples are taken :data:`CHUNK_SAMPLES` at a time, all at once piece by
    piece of their windows (a corner only for the samples it can be nearest).
    """
    distance = np.empty(len(samples))
    move = np.empty(len(samples), dtype=int)
    # Each stretch's start, direction vector and its squared length: one gather a sample.
    spans = ideal.stretch_ends - ideal.stretch_starts
    stretches = np.column_stack([ideal.stretch_starts, spans, np.einsum("ij,ij->i", spans, spans)])
    for lo in range(0, len(samples), CHUNK_SAMPLES * 16):
        part = slice(lo, lo + CHUNK_SAMPLES * 16)
        distance[part], move[part] = _pieces(ideal, stretches, samples[part], first[part],
                                             last[part])
    return distance, move


def _pieces(ideal, stretches, samples, first, last) -> tuple[np.ndarray, np.ndarray]:
    """Each piece of the samples' windows, for all of them at once."""
    k = len(samples)
    span = last - first
    # Longest windows first: offset o concerns the samples whose window has more than o moves.
    order = np.argsort(-span, kind="stable")
    counts = np.bincount(span, minlength=int(span.max(initial=0)) + 1)[::-1].cumsum()[::-1]
    m = len(ideal.points)
    # Offset 0 is every sample's first move: nearest so far, whatever it measures.
    distance = _stretch_distance(samples, stretches.take(first - 1, axis=0))
    move = first.astype(int).copy()
    for offset in range(int(span.max(initial=-1)) + 1):
        rows = np.arange(k) if offset == 0 else order[:counts[offset]]
        j = first[rows] + offset                       # move j: stretch j, corners j - 1 and j
        if offset:
            d = _stretch_distance(samples[rows], stretches.take(j - 1, axis=0))
            _keep_nearer(distance, move, rows, d, j)
        for point, at_start in ((j - 1, True), (j, False)):
            # A corner is shared by two moves: measure it from the window's first move on.
            if at_start and offset > 0:
                continue
            mine = (ideal.radii_mm[point] > 0) & (point > 0) & (point < m - 1)
            if not mine.any():
                continue
            near = rows[mine]
            c = point[mine]
            bound = np.linalg.norm(samples[near] - ideal.points[c], axis=1) - ideal.radii_mm[c]
            hopeful = bound < distance[near]
            near, c = near[hopeful], c[hopeful]
            if not near.size:
                continue
            d, u = corner_distance(samples[near], ideal.stretch_ends[c - 1], ideal.points[c],
                                   ideal.stretch_starts[c])
            _keep_nearer(distance, move, near, d, np.where(u < 0.5, c, c + 1))
    return distance, np.clip(move, first, last)


def _stretch_distance(p: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """:func:`segment_distance` of each ``p`` to its stretch, ``rows`` of the stretches' table."""
    return _to_segment(p - rows[:, 0:3], rows[:, 3:6], rows[:, 6])[0]


def _keep_nearer(distance, move, rows, d, owner) -> None:
    better = d < distance[rows]
    distance[rows[better]] = d[better]
    move[rows[better]] = owner[better]
