"""The closed-form kinds: sphere, box, cylinder and capsule, one record each.

Contract: each kind is a frozen dataclass in internal units (mm, positions
``(3,) float`` in the base frame), a parser from the scene's mapping, a
bounding box, and its :class:`~.kind.ShapeKind` record, registered here; its
exact segment tests and distances are in :mod:`robtest.geometry.status`,
:mod:`robtest.geometry.segments` and :mod:`robtest.geometry.scalar`, its
drawing in :mod:`robtest.emit.outlines` and :mod:`robtest.emit.surfaces`, all
named by the record.

Shapes come out of the parsers non-degenerate: radii, box sides and axis
lengths at least the minimum sizes of :mod:`robtest.tolerances` (1 um), box
``min < max`` on every axis, rotations orthonormal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..tolerances import MAX_LENGTH_MM, MIN_AXIS_LENGTH_MM, MIN_BOX_SIDE_MM, MIN_RADIUS_MM
from .kind import Lazy, ShapeKind, register
from .reader import FieldReader

__all__ = [
    "Sphere",
    "Box",
    "Cylinder",
    "Capsule",
    "parse_sphere",
    "parse_box",
    "parse_cylinder",
    "parse_capsule",
    "sphere_bounds",
    "box_bounds",
    "cylinder_bounds",
    "capsule_bounds",
    "SPHERE",
    "BOX",
    "CYLINDER",
    "CAPSULE",
]


@dataclass(frozen=True, eq=False)
class Sphere:
    """Ball of ``radius`` mm around ``center`` ``(3,) float``."""

    center: np.ndarray
    radius: float


@dataclass(frozen=True, eq=False)
class Box:
    """Box, possibly rotated.

    ``center`` ``(3,) float``, ``half_size`` ``(3,) float`` (all > 0) and
    ``rotation`` ``(3, 3) float`` whose columns are the box's axes in the base
    frame (identity for an axis-aligned box).
    """

    center: np.ndarray
    half_size: np.ndarray
    rotation: np.ndarray


@dataclass(frozen=True, eq=False)
class Cylinder:
    """Capped cylinder of ``radius`` mm around the axis ``start`` -> ``end``."""

    start: np.ndarray
    end: np.ndarray
    radius: float


@dataclass(frozen=True, eq=False)
class Capsule:
    """Segment ``start`` -> ``end`` swept by a ball of ``radius`` mm."""

    start: np.ndarray
    end: np.ndarray
    radius: float


# -- reading from the scene ---------------------------------------------------

# Rotations are geometry's (robtest.geometry.frames), which imports this
# package: named, not imported.
_matrix_from_quaternion = Lazy("robtest.geometry.frames:matrix_from_quaternion")


def _position(f: FieldReader) -> np.ndarray | None:
    """A point ``[x, y, z]`` with every coordinate within :data:`~robtest.tolerances.MAX_LENGTH_MM`."""
    point = f.vector()
    if point is None:
        return None
    far = [axis for axis in range(3) if not abs(point[axis]) <= MAX_LENGTH_MM]
    for axis in far:
        f.at(axis).report(f"must be within ±{f.format_number(MAX_LENGTH_MM)} mm (1 km), "
                          f"got {f.format_number(point[axis])}")
    return None if far else point


def _length(f: FieldReader, value: float) -> bool:
    """False, after reporting it, when ``value`` is beyond :data:`~robtest.tolerances.MAX_LENGTH_MM`."""
    if value <= MAX_LENGTH_MM:
        return True
    f.report(f"must be <= {f.format_number(MAX_LENGTH_MM)} mm (1 km), got {f.format_number(value)}")
    return False


def _radius(f: FieldReader) -> float | None:
    radius = f.number(above=0)
    if radius is not None and not _length(f, radius):
        return None
    if radius is not None and radius < MIN_RADIUS_MM:
        f.report(f"must be at least {f.format_number(MIN_RADIUS_MM)} mm (the smallest radius "
                 f"robtest accepts), got {f.format_number(radius)}")
        return None
    return radius


def parse_sphere(f: FieldReader) -> Sphere | None:
    """``{center: [x, y, z], radius: r}`` with r >= :data:`~robtest.tolerances.MIN_RADIUS_MM`."""
    if not f.mapping(required=("center", "radius")):
        return None
    center = _position(f.at("center"))
    radius = _radius(f.at("radius"))
    if center is None or radius is None:
        return None
    return Sphere(center=center, radius=radius)


def parse_box(f: FieldReader) -> Box | None:
    """``{min, max}`` (axis aligned) or ``{center, size, orientation?}`` (quaternion wxyz).

    Examples
    --------
    >>> from robtest.scene.fields import Field, Problems
    >>> problems = Problems()
    >>> parse_box(Field({"min": [0, 0, 0], "max": [1, 1e-6, 1]}, ("zones", 0, "box"), problems))
    >>> problems.items
    ['zones[0].box.max[1]: the box is 1e-06 mm wide along axis 1, less than the smallest side robtest accepts (0.001 mm)']
    """
    if not isinstance(f.value, dict):
        f.mapping()
        return None
    if "min" in f.value or "max" in f.value:
        return _parse_min_max(f)
    if not f.mapping(required=("center", "size"), optional=("orientation",)):
        return None
    center = _position(f.at("center"))
    size = f.at("size").vector()
    orientation = f.at("orientation").quaternion(default=(1.0, 0.0, 0.0, 0.0))
    if size is not None:
        for axis in range(3):
            side = f.at("size").at(axis)
            if not size[axis] > 0:
                side.report(f"must be > 0, got {f.format_number(size[axis])}")
            elif not _length(side, size[axis]):
                size[axis] = 0.0
            elif size[axis] < MIN_BOX_SIDE_MM:
                side.report(f"must be at least {f.format_number(MIN_BOX_SIDE_MM)} mm (the smallest "
                            f"box side robtest accepts), got {f.format_number(size[axis])}")
        if not np.all(size >= MIN_BOX_SIDE_MM):
            size = None
    if center is None or size is None or orientation is None:
        return None
    return Box(center=center, half_size=size / 2, rotation=_matrix_from_quaternion(orientation))


def _parse_min_max(f: FieldReader) -> Box | None:
    if not f.mapping(required=("min", "max")):
        return None
    low = _position(f.at("min"))
    high = _position(f.at("max"))
    if low is None or high is None:
        return None
    ok = True
    for axis in range(3):
        where = f.at("max").at(axis)
        if not low[axis] < high[axis]:
            where.report(
                f"must be > min[{axis}] ({f.format_number(low[axis])}), "
                f"got {f.format_number(high[axis])}: the box is empty"
            )
            ok = False
        elif high[axis] - low[axis] < MIN_BOX_SIDE_MM:
            where.report(
                f"the box is {high[axis] - low[axis]:.3g} mm wide along axis {axis}, less than the "
                f"smallest side robtest accepts ({f.format_number(MIN_BOX_SIDE_MM)} mm)"
            )
            ok = False
    if not ok:
        return None
    return Box(center=(low + high) / 2, half_size=(high - low) / 2, rotation=np.eye(3))


def _parse_axis_shape(f: FieldReader, kind: str):
    """``{from, to, radius}`` with an axis and a radius of at least the minimum sizes."""
    if not f.mapping(required=("from", "to", "radius")):
        return None
    start = _position(f.at("from"))
    end = _position(f.at("to"))
    radius = _radius(f.at("radius"))
    if start is None or end is None:
        return None
    if np.array_equal(start, end):
        f.at("to").report(f"must differ from 'from': the {kind}'s axis has length 0")
        return None
    # hypot scales: the length of a tiny axis does not underflow to 0
    length = math.hypot(*(end - start))
    if length < MIN_AXIS_LENGTH_MM:
        f.at("to").report(
            f"is {length:.3g} mm from 'from': the {kind}'s axis must be at least "
            f"{f.format_number(MIN_AXIS_LENGTH_MM)} mm long"
        )
        return None
    if radius is None:
        return None
    return start, end, radius


def parse_cylinder(f: FieldReader) -> Cylinder | None:
    """Capped cylinder ``{from, to, radius}``."""
    parts = _parse_axis_shape(f, "cylinder")
    return Cylinder(*parts) if parts else None


def parse_capsule(f: FieldReader) -> Capsule | None:
    """Capsule ``{from, to, radius}``: the segment swept by a ball."""
    parts = _parse_axis_shape(f, "capsule")
    return Capsule(*parts) if parts else None


# -- bounding boxes -------------------------------------------------------------

def sphere_bounds(s: Sphere) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` ``(3,) float`` around a ball.

    Examples
    --------
    >>> low, high = sphere_bounds(Sphere(np.array([0.0, 0, 100]), 50.0))
    >>> low.tolist(), high.tolist()
    ([-50.0, -50.0, 50.0], [50.0, 50.0, 150.0])
    """
    return s.center - s.radius, s.center + s.radius


def box_bounds(b: Box) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` around an oriented box."""
    # Half-extent along base axis k: sum over the box axes of |axis_j[k]| h_j.
    extent = np.abs(b.rotation) @ b.half_size
    return b.center - extent, b.center + extent


def capsule_bounds(c: Capsule) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` around a capsule."""
    return np.minimum(c.start, c.end) - c.radius, np.maximum(c.start, c.end) + c.radius


def cylinder_bounds(c: Cylinder) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` around a capped cylinder."""
    w = (c.end - c.start) / np.linalg.norm(c.end - c.start)
    # A cap disc of radius r normal to w reaches r sqrt(1 - w_k^2) along axis k, written as the
    # other two components (1 - w_k^2 rounds to 0 for an axis 1e-9 off a coordinate axis).
    sq = w * w
    extent = c.radius * np.sqrt(np.array([sq[1] + sq[2], sq[0] + sq[2], sq[0] + sq[1]]))
    return np.minimum(c.start, c.end) - extent, np.maximum(c.start, c.end) + extent


# -- the records ------------------------------------------------------------------

_SEGMENTS = "robtest.geometry.segments"
_STATUS = "robtest.geometry.status"
_SCALAR = "robtest.geometry.scalar"
_OUTLINES = "robtest.emit.outlines"
_SURFACES = "robtest.emit.surfaces"

SPHERE = register(ShapeKind(
    name="sphere",
    shape_type=Sphere,
    parse=parse_sphere,
    bounds=sphere_bounds,
    zone_test=f"{_STATUS}:sphere_status",
    workspace_test=f"{_STATUS}:inside_sphere_status",
    point_distance=f"{_SEGMENTS}:closed_form_point_distance",
    segment_sq_distance=f"{_SEGMENTS}:sphere_sq_distance",
    scalar_reference=f"{_SCALAR}:sphere_reference",
    outline=f"{_OUTLINES}:sphere_outline",
    surface=f"{_SURFACES}:sphere_surface",
))

BOX = register(ShapeKind(
    name="box",
    shape_type=Box,
    parse=parse_box,
    bounds=box_bounds,
    zone_test=f"{_STATUS}:box_status",
    point_distance=f"{_SEGMENTS}:closed_form_point_distance",
    segment_sq_distance=f"{_SEGMENTS}:box_sq_distance",
    scalar_reference=f"{_SCALAR}:box_reference",
    outline=f"{_OUTLINES}:box_outline",
    surface=f"{_SURFACES}:box_surface",
))

CYLINDER = register(ShapeKind(
    name="cylinder",
    shape_type=Cylinder,
    parse=parse_cylinder,
    bounds=cylinder_bounds,
    zone_test=f"{_STATUS}:cylinder_status",
    point_distance=f"{_SEGMENTS}:closed_form_point_distance",
    segment_sq_distance=f"{_SEGMENTS}:cylinder_sq_distance",
    scalar_reference=f"{_SCALAR}:cylinder_reference",
    outline=f"{_OUTLINES}:cylinder_outline",
    surface=f"{_SURFACES}:cylinder_surface",
))

CAPSULE = register(ShapeKind(
    name="capsule",
    shape_type=Capsule,
    parse=parse_capsule,
    bounds=capsule_bounds,
    zone_test=f"{_STATUS}:capsule_status",
    point_distance=f"{_SEGMENTS}:closed_form_point_distance",
    segment_sq_distance=f"{_SEGMENTS}:capsule_sq_distance",
    scalar_reference=f"{_SCALAR}:capsule_reference",
    outline=f"{_OUTLINES}:capsule_outline",
    surface=f"{_SURFACES}:capsule_surface",
))
