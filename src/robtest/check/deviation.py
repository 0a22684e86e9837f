"""Distance from observed samples to the ideal path, a polyline.

Contract: the distance of a sample is to the nearest point of the polyline
(any point of any segment, not the nearest vertex or ideal sample), computed
in closed form: project onto each segment, clamp to its ends. Exact up to
floating-point rounding; a zero-length segment counts as its point.
"""

from __future__ import annotations

import numpy as np

__all__ = ["polyline_distance"]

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
