"""Zone and workspace kinds: one parser per kind, in registries.

Contract: :data:`ZONE_KINDS` and :data:`WORKSPACE_KINDS` map the key a user
writes (``sphere``, ``box``, ...) to a parser ``parse(field) -> Shape | None``
that reads the kind's mapping from a :class:`~.fields.Field` and returns a
shape of :mod:`.model`, or None after reporting every problem it found. A new
kind (``implicit``) is one function and one entry in each registry it applies
to. Shapes come out non-degenerate: radii and sizes > 0, box ``min < max`` on
every axis, cylinder and capsule axes of length > 0, rotations orthonormal.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..geometry.frames import matrix_from_quaternion
from .fields import Field, format_number
from .model import Box, Capsule, Cylinder, Shape, Sphere

__all__ = [
    "ZONE_KINDS",
    "WORKSPACE_KINDS",
    "ShapeParser",
    "parse_sphere",
    "parse_box",
    "parse_cylinder",
    "parse_capsule",
    "parse_implicit",
]

ShapeParser = Callable[[Field], "Shape | None"]


def parse_sphere(f: Field) -> Sphere | None:
    """``{center: [x, y, z], radius: r}`` with r > 0."""
    if not f.mapping(required=("center", "radius")):
        return None
    center = f.at("center").vector()
    radius = f.at("radius").number(above=0)
    if center is None or radius is None:
        return None
    return Sphere(center=center, radius=radius)


def parse_box(f: Field) -> Box | None:
    """``{min, max}`` (axis aligned) or ``{center, size, orientation?}`` (quaternion wxyz)."""
    if not isinstance(f.value, dict):
        f.mapping()
        return None
    if "min" in f.value or "max" in f.value:
        if not f.mapping(required=("min", "max")):
            return None
        low = f.at("min").vector()
        high = f.at("max").vector()
        if low is None or high is None:
            return None
        bad = [axis for axis in range(3) if not low[axis] < high[axis]]
        for axis in bad:
            f.at("max").at(axis).report(
                f"must be > min[{axis}] ({format_number(low[axis])}), "
                f"got {format_number(high[axis])}: the box is empty"
            )
        if bad:
            return None
        return Box(center=(low + high) / 2, half_size=(high - low) / 2, rotation=np.eye(3))
    if not f.mapping(required=("center", "size"), optional=("orientation",)):
        return None
    center = f.at("center").vector()
    size = f.at("size").vector()
    orientation = f.at("orientation").quaternion(default=(1.0, 0.0, 0.0, 0.0))
    if size is not None:
        for axis in range(3):
            if not size[axis] > 0:
                f.at("size").at(axis).report(f"must be > 0, got {format_number(size[axis])}")
        if not np.all(size > 0):
            size = None
    if center is None or size is None or orientation is None:
        return None
    return Box(center=center, half_size=size / 2, rotation=matrix_from_quaternion(orientation))


def _parse_axis_shape(f: Field, kind: str):
    """``{from, to, radius}`` with a non-zero axis and radius > 0, as (start, end, radius)."""
    if not f.mapping(required=("from", "to", "radius")):
        return None
    start = f.at("from").vector()
    end = f.at("to").vector()
    radius = f.at("radius").number(above=0)
    if start is None or end is None:
        return None
    if np.array_equal(start, end):
        f.at("to").report(f"must differ from 'from': the {kind}'s axis has length 0")
        return None
    if radius is None:
        return None
    return start, end, radius


def parse_cylinder(f: Field) -> Cylinder | None:
    """Capped cylinder ``{from, to, radius}``."""
    parts = _parse_axis_shape(f, "cylinder")
    return Cylinder(*parts) if parts else None


def parse_capsule(f: Field) -> Capsule | None:
    """Capsule ``{from, to, radius}``: the segment swept by a ball."""
    parts = _parse_axis_shape(f, "capsule")
    return Capsule(*parts) if parts else None


def parse_implicit(f: Field):
    """``{inequalities, box?}``: see :mod:`robtest.scene.implicit`, imported on first use.

    It needs codac, a slow import that also changes the FPU rounding mode
    (which :mod:`robtest.geometry.intervals` restores): scenes without
    implicit zones never load it.
    """
    from .implicit import parse_implicit as parse

    return parse(f)


#: Zone kinds: the key in a zone's mapping -> its parser.
ZONE_KINDS: dict[str, ShapeParser] = {
    "sphere": parse_sphere,
    "box": parse_box,
    "cylinder": parse_cylinder,
    "capsule": parse_capsule,
    "implicit": parse_implicit,
}

#: Workspace kinds: the key under ``workspace`` -> its parser.
WORKSPACE_KINDS: dict[str, ShapeParser] = {
    "sphere": parse_sphere,
    "implicit": parse_implicit,
}
