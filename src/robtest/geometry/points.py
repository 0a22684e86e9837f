"""Distances from points to zones, for the scene's placement checks.

Contract: :func:`point_distance` gives, for each of ``(n, 3)`` points, the
distance in mm to the closed shape, 0 inside or on it; a point is within
clearance c of a zone iff its distance is <= c. :data:`POINT_DISTANCE` maps a
shape type to ``f(points, shape) -> (n,) float``: the exact closed forms of
:mod:`.segments` (a point is a segment of length 0), and for ``Implicit``
regions :func:`.implicit.implicit_point_distance` (0 in the region, inf
outside: no distance, only containment), imported on first use because it
needs codac.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..scene.model import Box, Capsule, Cylinder, Implicit, Sphere
from . import segments

__all__ = ["point_distance", "POINT_DISTANCE"]


def _closed_form(points: np.ndarray, shape) -> np.ndarray:
    return segments.point_distance(shape, points)


def _implicit(points: np.ndarray, shape: Implicit) -> np.ndarray:
    from .implicit import implicit_point_distance  # codac: only when a scene has one

    return implicit_point_distance(points, shape)


#: Shape type -> distance function ``f(points (n, 3) float, shape) -> (n,) float``.
POINT_DISTANCE: dict[type, Callable[[np.ndarray, object], np.ndarray]] = {
    Sphere: _closed_form,
    Capsule: _closed_form,
    Box: _closed_form,
    Cylinder: _closed_form,
    Implicit: _implicit,
}


def point_distance(points: np.ndarray, shape) -> np.ndarray | None:
    """Distance ``(n,) float`` mm from each of ``points`` ``(n, 3) float`` to ``shape`` (0 inside).

    Returns None for a shape kind without an entry in :data:`POINT_DISTANCE`
    (the caller then skips the check rather than guessing).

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
