"""Axis-aligned bounding boxes of zones, to skip segments that cannot meet them.

Contract: ``zone_bounds(shape)`` is ``(low, high)``, two ``(3,) float``
arrays (mm) with the whole closed zone inside ``[low, high]``, or None when
the kind has no bound (an implicit zone given without its ``box``). A segment
whose own bounding box misses the zone's box grown by the clearance is
farther than the clearance from the zone, so it is free without any test.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..scene.model import Box, Capsule, Cylinder, Implicit, Sphere

__all__ = ["BOUNDS", "zone_bounds"]


def _sphere(s: Sphere):
    return s.center - s.radius, s.center + s.radius


def _box(b: Box):
    # Half-extent along base axis k: sum over the box axes of |axis_j[k]| h_j.
    extent = np.abs(b.rotation) @ b.half_size
    return b.center - extent, b.center + extent


def _capsule(c: Capsule):
    return np.minimum(c.start, c.end) - c.radius, np.maximum(c.start, c.end) + c.radius


def _cylinder(c: Cylinder):
    w = (c.end - c.start) / np.linalg.norm(c.end - c.start)
    # A cap disc of radius r normal to w reaches r sqrt(1 - w_k^2) along axis k.
    extent = c.radius * np.sqrt(np.maximum(1.0 - w * w, 0.0))
    return np.minimum(c.start, c.end) - extent, np.maximum(c.start, c.end) + extent


def _implicit(shape: Implicit):
    if shape.box is None:
        return None
    box = np.asarray(shape.box, dtype=float)
    return box[:, 0], box[:, 1]


#: Shape type -> ``fn(shape) -> (low, high) | None``; a new kind adds one entry.
BOUNDS: dict[type, Callable] = {
    Sphere: _sphere,
    Box: _box,
    Capsule: _capsule,
    Cylinder: _cylinder,
    Implicit: _implicit,
}


def zone_bounds(shape) -> tuple[np.ndarray, np.ndarray] | None:
    """``(low, high)`` ``(3,) float`` around ``shape``, or None when unknown.

    Examples
    --------
    >>> low, high = zone_bounds(Sphere(np.array([0.0, 0, 100]), 50.0))
    >>> low.tolist(), high.tolist()
    ([-50.0, -50.0, 50.0], [50.0, 50.0, 150.0])
    """
    fn = BOUNDS.get(type(shape))
    return None if fn is None else fn(shape)
