"""Distances from points to zones, vectorized over ``(n, 3)`` points.

Contract: :func:`point_distance` is the exact Euclidean distance from each
point to the closed shape, 0 for a point inside or on its surface (so a point
is within clearance c of a zone iff its distance is <= c). Shapes are those of
:mod:`robtest.scene.model`; :data:`POINT_DISTANCE` maps a shape type to its
function, so a new kind adds one entry. The scene loader uses it to reject
points inside a zone or within its clearance.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..scene.model import Box, Capsule, Cylinder, Sphere

__all__ = ["point_distance", "POINT_DISTANCE", "point_segment_distance"]


def point_segment_distance(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Distance ``(n,) float`` from ``points`` ``(n, 3) float`` to the segment start -> end.

    A zero-length segment is a point.

    Examples
    --------
    >>> point_segment_distance(np.array([[0.0, 3, 0]]), np.zeros(3), np.array([10.0, 0, 0]))
    array([3.])
    """
    axis = end - start
    length2 = float(axis @ axis)
    rel = points - start
    t = np.zeros(len(points)) if length2 == 0 else np.clip(rel @ axis / length2, 0.0, 1.0)
    return np.linalg.norm(rel - t[:, None] * axis, axis=1)


def _sphere(points: np.ndarray, s: Sphere) -> np.ndarray:
    return np.maximum(np.linalg.norm(points - s.center, axis=1) - s.radius, 0.0)


def _capsule(points: np.ndarray, c: Capsule) -> np.ndarray:
    return np.maximum(point_segment_distance(points, c.start, c.end) - c.radius, 0.0)


def _box(points: np.ndarray, b: Box) -> np.ndarray:
    local = (points - b.center) @ b.rotation  # coordinates along the box's own axes
    outside = np.maximum(np.abs(local) - b.half_size, 0.0)
    return np.linalg.norm(outside, axis=1)


def _cylinder(points: np.ndarray, c: Cylinder) -> np.ndarray:
    axis = c.end - c.start
    length = float(np.linalg.norm(axis))
    unit = axis / length
    rel = points - c.start
    along = rel @ unit
    radial = np.linalg.norm(rel - along[:, None] * unit, axis=1)
    # outside the radius and/or beyond a cap: the two excesses are orthogonal
    over_radius = np.maximum(radial - c.radius, 0.0)
    over_caps = np.maximum(np.maximum(-along, along - length), 0.0)
    return np.hypot(over_radius, over_caps)


#: Shape type -> distance function ``f(points (n, 3), shape) -> (n,)``.
POINT_DISTANCE: dict[type, Callable[[np.ndarray, object], np.ndarray]] = {
    Sphere: _sphere,
    Capsule: _capsule,
    Box: _box,
    Cylinder: _cylinder,
}


def point_distance(points: np.ndarray, shape) -> np.ndarray | None:
    """Distance ``(n,) float`` from each of ``points`` ``(n, 3) float`` to ``shape`` (0 inside).

    Returns None for a shape kind without a point distance here (the caller
    then skips the check rather than guessing).

    Examples
    --------
    >>> ball = Sphere(center=np.zeros(3), radius=1.0)
    >>> point_distance(np.array([[3.0, 0, 0], [0.5, 0, 0]]), ball).tolist()
    [2.0, 0.0]
    """
    function = POINT_DISTANCE.get(type(shape))
    if function is None:
        return None
    return function(np.asarray(points, dtype=float).reshape(-1, 3), shape)
