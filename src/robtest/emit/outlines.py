"""How each shape kind is drawn: polylines in 3-D and its shadow on the coordinate planes.

Contract: an ``outline`` hook of a kind's record (:mod:`robtest.shapes`) is
``outline(shape, frame) -> Outline``, everything in mm in the base frame:

- ``lines``: polylines ``(k, 3) float`` of the 3-D wireframe;
- ``hull``: points ``(m, 3) float`` whose projection's convex hull is the
  shape's shadow on a coordinate plane (the convex kinds);
- ``field``: a :class:`SampledField`, values on a grid that are <= 0 exactly
  in the sampled region (kinds drawn from samples: ``implicit``); the
  shadow on a plane is where the smallest value along the third axis is <= 0;
- ``dashed``: drawn dashed (a shape whose drawing is sampled, not exact).

``frame`` is ``(low, high)`` ``(3,) float``, the part of space the picture
shows; a shape unbounded along an axis is drawn within it. The primitives'
outlines are exact (circles of :data:`CIRCLE_POINTS` points); an implicit
region's is sampled on a grid of :data:`GRID_POINTS` points per axis over
the box the interval solver derives for it, and its 3-D wireframe is the
region's boundary cut by planes (contour lines of the sampled values).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Outline",
    "SampledField",
    "CIRCLE_POINTS",
    "GRID_POINTS",
    "circle",
    "sphere_outline",
    "box_outline",
    "cylinder_outline",
    "capsule_outline",
    "implicit_outline",
    "sample_region",
    "mesh_outline",
    "FEATURE_ANGLE_DEG",
]

#: Polyline resolution of curved outlines (points per full circle).
CIRCLE_POINTS = 48

#: Samples per axis of a sampled (implicit) shape's grid.
GRID_POINTS = 48

#: Planes cutting a sampled shape for its 3-D wireframe, per axis (interior levels).
_SLICES = {0: 1, 1: 1, 2: 5}


@dataclass(frozen=True, eq=False)
class SampledField:
    """Values on a grid: ``axes`` three ``(n_k,) float`` coordinate arrays (mm),
    ``values`` ``(n_0, n_1, n_2) float``, <= 0 in the region (finite everywhere)."""

    axes: tuple[np.ndarray, np.ndarray, np.ndarray]
    values: np.ndarray

    def shadow(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u, v, w)``: the grid of plane ``(a, b)`` and ``w`` ``(len(v), len(u))``,
        the smallest value along the third axis (the shadow is ``w <= 0``)."""
        w = self.values.min(axis=3 - a - b)  # the two axes left, in increasing order
        return self.axes[a], self.axes[b], (w.T if a < b else w)

    def extent(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(low, high)`` of the grid points in the region, None when there are none."""
        inside = self.values <= 0
        if not inside.any():
            return None
        low, high = [], []
        for k in range(3):
            along = np.flatnonzero(inside.any(axis=tuple(j for j in range(3) if j != k)))
            low.append(self.axes[k][along[0]])
            high.append(self.axes[k][along[-1]])
        return np.array(low), np.array(high)


@dataclass(frozen=True, eq=False)
class Outline:
    """How one shape is drawn (see the module's contract)."""

    lines: tuple[np.ndarray, ...] = ()
    hull: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    field: SampledField | None = None
    dashed: bool = False


# -- exact outlines of the primitives ----------------------------------------------

def _perpendicular_basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u)


def circle(center: np.ndarray, axis: np.ndarray, radius: float) -> np.ndarray:
    """``(CIRCLE_POINTS + 1, 3) float`` closed circle of ``radius`` around ``axis``."""
    u, v = _perpendicular_basis(axis)
    t = np.linspace(0.0, 2.0 * np.pi, CIRCLE_POINTS + 1)
    return center + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))


def _sphere_lines(center: np.ndarray, radius: float) -> list[np.ndarray]:
    lines = []
    for k in range(6):  # meridians
        phi = np.pi * k / 6
        lines.append(circle(center, np.array([np.sin(phi), -np.cos(phi), 0.0]), radius))
    for z in (-0.5, 0.0, 0.5):  # parallels
        r = radius * np.sqrt(1 - z * z)
        lines.append(circle(center + np.array([0, 0, z * radius]), np.array([0, 0, 1.0]), r))
    return lines


def _ball_samples(center: np.ndarray, radius: float) -> np.ndarray:
    # the shadow of a ball on a coordinate plane is a disc: its great circles suffice
    return np.vstack([circle(center, np.eye(3)[k], radius) for k in range(3)])


def _box_corners(center: np.ndarray, half_size: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    return center + (signs * half_size) @ rotation.T


def _box_lines(corners: np.ndarray) -> list[np.ndarray]:
    # corners k and k ^ bit differ in one coordinate's sign: those are the 12 edges
    return [corners[[k, k ^ bit]] for k in range(8) for bit in (1, 2, 4) if k < k ^ bit]


def _tube_lines(start, end, radius, hemispheres: bool) -> list[np.ndarray]:
    axis = end - start
    lines = [circle(start, axis, radius), circle(end, axis, radius)]
    u, v = _perpendicular_basis(axis)
    for k in range(8):
        t = 2 * np.pi * k / 8
        side = radius * (np.cos(t) * u + np.sin(t) * v)
        lines.append(np.stack([start + side, end + side]))
    if hemispheres:
        a = axis / np.linalg.norm(axis)
        half = np.linspace(0, np.pi, CIRCLE_POINTS // 2 + 1)
        for direction in (u, v):
            for base, sign in ((start, -1.0), (end, 1.0)):
                arc = base + radius * (np.outer(np.cos(half), direction) + sign * np.outer(np.sin(half), a))
                lines.append(arc)
    return lines


def sphere_outline(shape, frame=None) -> Outline:
    """Six meridians and three parallels; the shadow is a disc."""
    center, radius = np.asarray(shape.center, float), float(shape.radius)
    return Outline(tuple(_sphere_lines(center, radius)), _ball_samples(center, radius))


def box_outline(shape, frame=None) -> Outline:
    """The twelve edges; the shadow is the hull of the eight corners."""
    corners = _box_corners(np.asarray(shape.center, float), np.asarray(shape.half_size, float),
                           np.asarray(shape.rotation, float))
    return Outline(tuple(_box_lines(corners)), corners)


def cylinder_outline(shape, frame=None) -> Outline:
    """Both cap circles and eight lines along the side; the shadow is the caps' hull."""
    start, end = np.asarray(shape.start, float), np.asarray(shape.end, float)
    radius = float(shape.radius)
    samples = np.vstack([circle(start, end - start, radius), circle(end, end - start, radius)])
    return Outline(tuple(_tube_lines(start, end, radius, hemispheres=False)), samples)


def capsule_outline(shape, frame=None) -> Outline:
    """A cylinder's lines and the end hemispheres; the shadow is the end balls' hull."""
    start, end = np.asarray(shape.start, float), np.asarray(shape.end, float)
    radius = float(shape.radius)
    samples = np.vstack([_ball_samples(c, radius) for c in (start, end)])
    return Outline(tuple(_tube_lines(start, end, radius, hemispheres=True)), samples)


# -- sampled outlines -----------------------------------------------------------------

def _grid_box(hull: np.ndarray, frame, points: int = GRID_POINTS) -> tuple[np.ndarray, np.ndarray] | None:
    """The box to sample: the region's derived box, its unbounded sides cut by ``frame``.

    Bounded sides are widened by two grid steps so that the region's own
    boundary is inside the grid; None when nothing of the region is in view.
    """
    low, high = hull[:, 0].copy(), hull[:, 1].copy()
    bounded_low, bounded_high = np.isfinite(low), np.isfinite(high)
    frame_low, frame_high = (np.asarray(f, float) for f in frame)
    low = np.where(bounded_low, low, frame_low)
    high = np.where(bounded_high, high, frame_high)
    if np.any(low >= high):
        return None
    step = (high - low) / (points - 5)
    return np.where(bounded_low, low - 2 * step, low), np.where(bounded_high, high + 2 * step, high)


def _field_lines(sampled: SampledField) -> list[np.ndarray]:
    """Contour lines at 0 of the sampled values on a few planes of each axis."""
    import contourpy

    lines = []
    for axis, count in _SLICES.items():
        a, b = (k for k in range(3) if k != axis)
        n = len(sampled.axes[axis])
        for index in np.linspace(0, n - 1, count + 2)[1:-1].round().astype(int):
            plane = np.take(sampled.values, index, axis=axis)  # (n_a, n_b)
            if not (plane.min() <= 0 < plane.max()):
                continue
            generator = contourpy.contour_generator(sampled.axes[a], sampled.axes[b], plane.T)
            for piece in generator.lines(0.0):
                line = np.empty((len(piece), 3))
                line[:, a], line[:, b] = piece[:, 0], piece[:, 1]
                line[:, axis] = sampled.axes[axis][index]
                lines.append(line)
    return lines


def sample_region(shape, frame, points: int = GRID_POINTS) -> SampledField | None:
    """The implicit region sampled on a grid of ``points`` per axis (see :func:`implicit_outline`);
    None when it is proved empty or nothing of it is in ``frame``."""
    from ..geometry.implicit import compile_region

    region = compile_region(shape)
    if region.hull is None:  # proved empty
        return None
    box = _grid_box(region.hull, frame, points)
    if box is None:
        return None
    axes = tuple(np.linspace(box[0][k], box[1][k], points) for k in range(3))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)  # (n, n, n, 3)
    margins = shape.margins(grid.reshape(-1, 3)).reshape(grid.shape[:3] + (-1,))
    # Each g_i over its gradient's length is about the signed distance to its
    # boundary: on one scale, their largest is a field whose contour at 0 the
    # grid's linear interpolation places where the region's boundary is.
    values = np.full(grid.shape[:3], -np.inf)
    for i in range(margins.shape[-1]):
        g = margins[..., i]
        with np.errstate(invalid="ignore"):
            slope = np.linalg.norm(np.stack(np.gradient(g, *axes), axis=-1), axis=-1)
        usable = np.isfinite(slope) & (slope > 0)
        typical = float(np.median(slope[usable])) if usable.any() else 1.0
        values = np.maximum(values, g / np.where(usable, slope, typical))  # NaN stays NaN: outside
    if shape.box is not None:
        values = np.maximum(values, np.max(np.maximum(shape.box[:, 0] - grid, grid - shape.box[:, 1]), axis=-1))
    finite = values[np.isfinite(values)]
    outside = 1.0 + (2.0 * np.max(np.abs(finite)) if finite.size else 0.0)
    return SampledField(axes, np.where(np.isfinite(values), values, outside))


def implicit_outline(shape, frame) -> Outline:
    """The region sampled on a grid: contour lines of planes in 3-D, filled shadows in 2-D.

    The grid spans the box the interval solver derives for the region (which
    is tight for a bounded shape such as a torus, even without a user box),
    cut by ``frame`` where it is unbounded. The sampled values are the
    largest of the inequalities' ``g_i`` (the region is every ``g_i <= 0``),
    each divided by the length of its gradient, and of the distance outside
    the user's box; where an expression is undefined the point is outside.
    """
    sampled = sample_region(shape, frame)
    if sampled is None:
        return Outline(dashed=True)
    return Outline(tuple(_field_lines(sampled)), field=sampled, dashed=True)


# -- meshes ------------------------------------------------------------------------------------

#: A mesh's edge is drawn where its two faces' normals differ by more than this (degrees).
FEATURE_ANGLE_DEG = 30.0


def mesh_outline(shape, frame=None) -> Outline:
    """A mesh's feature edges in 3-D; the shadow is the hull of its vertices.

    Examples
    --------
    >>> from robtest.shapes import Mesh
    >>> square = Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]),
    ...               np.array([[0, 1, 2], [0, 2, 3]]), watertight=False)
    >>> len(mesh_outline(square).lines)   # the 4 sides of an open square, not its diagonal
    4
    """
    vertices = np.asarray(shape.vertices, float)
    faces = np.asarray(shape.faces)
    corners = vertices[faces]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    normals = np.divide(normals, lengths[:, None], out=np.zeros_like(normals), where=lengths[:, None] > 0)
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    owner = np.repeat(np.arange(len(faces)), 3)
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, owner = edges[order], owner[order]
    first = np.concatenate([[True], np.any(edges[1:] != edges[:-1], axis=1)])
    starts = np.flatnonzero(first)
    counts = np.diff(np.append(starts, len(edges)))
    keep = counts != 2  # an open (or non-manifold) edge is always drawn
    pair = starts[counts == 2]
    cosine = np.sum(normals[owner[pair]] * normals[owner[pair + 1]], axis=1)
    keep[counts == 2] = cosine < np.cos(np.radians(FEATURE_ANGLE_DEG))
    drawn = edges[starts[keep]]
    return Outline(tuple(vertices[e] for e in drawn), vertices)
