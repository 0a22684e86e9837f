"""How each shape kind is drawn as a solid: a triangle mesh of its boundary.

Contract: a ``surface`` hook of a kind's record (:mod:`robtest.shapes`) is
``surface(shape, frame) -> Surface``, in mm in the base frame, the same
``frame`` ``(low, high)`` as the outlines' (:mod:`.outlines`): the part of
space a drawing shows, for shapes unbounded along an axis. A
:class:`Surface` is ``vertices`` ``(v, 3) float`` and ``faces`` ``(f, 3)
int`` (indices into ``vertices``), each face counter-clockwise seen from
outside, so that the mesh is closed and its normals point out wherever the
shape lies within the frame.

- The primitives' meshes are exact up to their circles' chords
  (:data:`~.outlines.CIRCLE_POINTS` per full turn): every vertex is on the
  shape's boundary.
- A mesh zone is its own triangles (closed when it is watertight).
- A sampled region (``implicit``) is the zero level set of its sampled
  field (:func:`~.outlines.sample_region`, as its outline's, on a coarser
  grid), by :func:`marching_tetrahedra`: each grid
  cell is cut into six tetrahedra, where the linear interpolation of the
  values is exact, so neighbouring cells share their cut faces and the mesh
  has no cracks; the vertices are where the interpolated values are 0 on
  the grid's edges.

:func:`surface_of` is what a drawing asks: a kind's own hook, else the
level set of its outline's sampled field, else None (only lines to draw).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..shapes import kind_of
from .outlines import CIRCLE_POINTS, sample_region

__all__ = [
    "Surface",
    "surface_of",
    "marching_tetrahedra",
    "sphere_surface",
    "box_surface",
    "cylinder_surface",
    "capsule_surface",
    "implicit_surface",
    "mesh_surface",
    "SURFACE_GRID_POINTS",
]

#: Samples per axis of an implicit region's grid for its surface: coarser than the
#: outline's (a mesh has faces in every cell the boundary crosses, not lines on a few planes).
SURFACE_GRID_POINTS = 36


@dataclass(frozen=True, eq=False)
class Surface:
    """A triangle mesh: ``vertices`` ``(v, 3) float`` mm, ``faces`` ``(f, 3) int``, outward."""

    vertices: np.ndarray
    faces: np.ndarray

    @property
    def volume(self) -> float:
        """The enclosed volume, mm^3 (divergence theorem; positive for outward faces)."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def surface_of(shape, frame) -> Surface | None:
    """The mesh a drawing uses for ``shape``: its kind's ``surface`` hook, else the
    level set of its outline's sampled field, else None.

    Examples
    --------
    >>> from robtest.shapes import Sphere
    >>> mesh = surface_of(Sphere(np.zeros(3), 10.0), (np.full(3, -20.0), np.full(3, 20.0)))
    >>> bool(np.allclose(np.linalg.norm(mesh.vertices, axis=1), 10.0))
    True
    """
    kind = kind_of(shape)
    if kind.surface is not None:
        return kind.surface(shape, frame)
    sampled = kind.outline(shape, frame).field
    if sampled is None:
        return None
    return marching_tetrahedra(sampled.axes, sampled.values)


# -- exact meshes of the primitives ---------------------------------------------------

def _basis(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(u, v, a)``: a right-handed orthonormal frame whose third axis is along ``axis``."""
    a = axis / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(a, u), a


def _revolution(profile: np.ndarray, origin: np.ndarray, axis: np.ndarray) -> Surface:
    """The surface swept by ``profile`` ``(k, 2)`` of ``(radius, height)`` around ``axis``.

    The profile runs from the bottom pole to the top one (radius 0 at both
    ends), so the mesh is closed; heights are along ``axis`` from ``origin``.
    """
    u, v, a = _basis(axis)
    turns = CIRCLE_POINTS
    t = 2.0 * np.pi * np.arange(turns) / turns
    ring = np.outer(np.cos(t), u) + np.outer(np.sin(t), v)  # (turns, 3)
    inner = profile[1:-1]  # rings between the poles
    rings = origin + inner[:, None, 1:2] * a + inner[:, None, 0:1] * ring[None]  # (k - 2, turns, 3)
    bottom = origin + profile[0, 1] * a
    top = origin + profile[-1, 1] * a
    vertices = np.vstack([bottom, rings.reshape(-1, 3), top])
    count = len(inner)
    index = 1 + np.arange(count * turns).reshape(count, turns)
    nxt = np.roll(index, -1, axis=1)
    faces = [np.column_stack([np.zeros(turns, int), nxt[0], index[0]])]  # bottom fan, facing down
    lower, upper = index[:-1], index[1:]
    lower_next, upper_next = nxt[:-1], nxt[1:]
    faces.append(np.column_stack([lower.ravel(), lower_next.ravel(), upper_next.ravel()]))
    faces.append(np.column_stack([lower.ravel(), upper_next.ravel(), upper.ravel()]))
    top_index = len(vertices) - 1
    faces.append(np.column_stack([index[-1], nxt[-1], np.full(turns, top_index)]))
    return Surface(vertices, np.vstack(faces))


def _arc(radius: float, start: float, stop: float, count: int, centre: float) -> np.ndarray:
    """``(count, 2)`` profile points ``(radius, height)`` of a half-circle arc, angles in rad."""
    angle = np.linspace(start, stop, count)
    return np.column_stack([radius * np.cos(angle), centre + radius * np.sin(angle)])


def sphere_surface(shape, frame=None) -> Surface:
    """A latitude-longitude mesh of the sphere, vertices on it."""
    radius = float(shape.radius)
    profile = _arc(radius, -np.pi / 2, np.pi / 2, CIRCLE_POINTS // 2 + 1, 0.0)
    profile[[0, -1], 0] = 0.0  # the poles exactly on the axis
    return _revolution(profile, np.asarray(shape.center, float), np.array([0.0, 0.0, 1.0]))


#: The box's corners as sign patterns (index = x bit + 2 y bit + 4 z bit) and its
#: twelve outward triangles.
_BOX_SIGNS = np.array([[sx, sy, sz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)], float)
_BOX_FACES = np.array([
    [0, 2, 1], [1, 2, 3],  # z low
    [4, 5, 6], [5, 7, 6],  # z high
    [0, 1, 4], [1, 5, 4],  # y low
    [2, 6, 3], [3, 6, 7],  # y high
    [0, 4, 2], [2, 4, 6],  # x low
    [1, 3, 5], [3, 7, 5],  # x high
])


def box_surface(shape, frame=None) -> Surface:
    """The box's six faces, two triangles each."""
    half = np.asarray(shape.half_size, float)
    rotation = np.asarray(shape.rotation, float)
    vertices = np.asarray(shape.center, float) + (_BOX_SIGNS * half) @ rotation.T
    faces = _BOX_FACES.copy()
    if np.linalg.det(rotation) < 0:  # a reflection turns the faces inside out
        faces = faces[:, ::-1]
    return Surface(vertices, faces)


def cylinder_surface(shape, frame=None) -> Surface:
    """The side and both flat caps."""
    start, end = np.asarray(shape.start, float), np.asarray(shape.end, float)
    radius, length = float(shape.radius), float(np.linalg.norm(end - start))
    profile = np.array([[0.0, 0.0], [radius, 0.0], [radius, length], [0.0, length]])
    return _revolution(profile, start, end - start)


def capsule_surface(shape, frame=None) -> Surface:
    """The side and the two end hemispheres."""
    start, end = np.asarray(shape.start, float), np.asarray(shape.end, float)
    radius, length = float(shape.radius), float(np.linalg.norm(end - start))
    quarter = CIRCLE_POINTS // 4 + 1
    profile = np.vstack([_arc(radius, -np.pi / 2, 0.0, quarter, 0.0),
                         _arc(radius, 0.0, np.pi / 2, quarter, length)])
    profile[[0, -1], 0] = 0.0
    return _revolution(profile, start, end - start)


def implicit_surface(shape, frame) -> Surface:
    """The zero level set of the region sampled as its outline is (:func:`~.outlines.sample_region`),
    on :data:`SURFACE_GRID_POINTS` per axis."""
    sampled = sample_region(shape, frame, SURFACE_GRID_POINTS)
    if sampled is None:  # proved empty, or nothing of it in the frame
        return Surface(np.zeros((0, 3)), np.zeros((0, 3), int))
    return marching_tetrahedra(sampled.axes, sampled.values)


def mesh_surface(shape, frame=None) -> Surface:
    """A mesh zone is drawn as itself (its file's triangles, as placed in the scene)."""
    return Surface(np.asarray(shape.vertices, float), np.asarray(shape.faces))


# -- marching tetrahedra ------------------------------------------------------------------

#: A cell's corners by index ``dx + 2 dy + 4 dz``, and its six tetrahedra around the
#: diagonal 0-7 (Kuhn's subdivision: the same in every cell, so the cut faces match).
_CORNERS = np.array([[dx, dy, dz] for dz in (0, 1) for dy in (0, 1) for dx in (0, 1)])
_TETRAHEDRA = np.array([[0, 1, 3, 7], [0, 3, 2, 7], [0, 2, 6, 7],
                        [0, 6, 4, 7], [0, 4, 5, 7], [0, 5, 1, 7]])
#: The six edges of a tetrahedron, as pairs of its vertices.
_TET_EDGES = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))


def _case_table() -> np.ndarray:
    """``(16, 2, 3)``: per inside-pattern (bit k: vertex k inside), up to two triangles
    as tetrahedron-edge indices, -1 where there is none."""
    edge = {frozenset(e): k for k, e in enumerate(_TET_EDGES)}
    table = np.full((16, 2, 3), -1)
    for case in range(1, 15):
        inside = [k for k in range(4) if case >> k & 1]
        outside = [k for k in range(4) if not case >> k & 1]
        if len(inside) in (1, 3):
            lone, others = (inside[0], outside) if len(inside) == 1 else (outside[0], inside)
            table[case, 0] = [edge[frozenset((lone, o))] for o in others]
        else:
            (a, b), (c, d) = inside, outside
            ac, ad, bc, bd = (edge[frozenset(p)] for p in ((a, c), (a, d), (b, c), (b, d)))
            table[case] = [[ac, ad, bd], [ac, bd, bc]]  # the quad ac-ad-bd-bc, in cyclic order
    return table


_CASES = _case_table()


def marching_tetrahedra(axes, values: np.ndarray) -> Surface:
    """The surface where the piecewise-linear interpolation of ``values`` is 0.

    The region ``values <= 0`` is inside; within each of a cell's six
    tetrahedra the interpolation is linear, so the surface is a triangle (or
    two) per tetrahedron it crosses.

    Parameters
    ----------
    axes : three (n_k,) float
        Increasing coordinates of the grid along x, y, z (mm).
    values : (n_0, n_1, n_2) float
        Finite values at the grid points.

    Returns
    -------
    Surface
        Faces oriented from the region outwards (towards larger values);
        vertices shared by the faces that meet there. Empty when the values
        do not change sign.

    Examples
    --------
    >>> t = np.linspace(-2.0, 2.0, 21)
    >>> x, y, z = np.meshgrid(t, t, t, indexing="ij")
    >>> mesh = marching_tetrahedra((t, t, t), x**2 + y**2 + z**2 - 1.0)
    >>> bool(np.allclose(np.linalg.norm(mesh.vertices, axis=1), 1.0, atol=0.02))
    True
    >>> round(mesh.volume / (4 / 3 * np.pi), 2)  # the unit ball, inscribed
    0.97
    """
    values = np.asarray(values, float)
    shape = values.shape
    grid = np.stack(np.meshgrid(*(np.asarray(a, float) for a in axes), indexing="ij"), axis=-1)
    # the cells the surface crosses: some corner inside and some outside
    corner_values = np.stack([values[dx:shape[0] - 1 + dx, dy:shape[1] - 1 + dy, dz:shape[2] - 1 + dz]
                              for dx, dy, dz in _CORNERS], axis=-1)
    inside = corner_values <= 0
    crossed = np.nonzero(inside.any(axis=-1) & ~inside.all(axis=-1))
    if not len(crossed[0]):
        return Surface(np.zeros((0, 3)), np.zeros((0, 3), int))
    cells = np.stack(crossed, axis=-1)  # (c, 3)
    flat = np.ravel_multi_index(tuple((cells[:, None, :] + _CORNERS[None]).T), shape).T  # (c, 8)
    tets = flat[:, _TETRAHEDRA].reshape(-1, 4)  # (6c, 4) grid point indices
    tet_values = values.reshape(-1)[tets]
    case = ((tet_values <= 0) * (1 << np.arange(4))).sum(axis=1)
    triangles = _CASES[case]  # (t, 2, 3) tetrahedron edges
    keep = triangles[..., 0] >= 0
    owner = np.nonzero(keep)[0]  # the tetrahedron of each triangle
    edges = triangles[keep]  # (f, 3)
    pairs = np.array(_TET_EDGES)[edges]  # (f, 3, 2) tetrahedron vertices of each edge
    ends = tets[owner[:, None, None], pairs]  # (f, 3, 2) grid point indices
    low, high = np.minimum(ends[..., 0], ends[..., 1]), np.maximum(ends[..., 0], ends[..., 1])
    # one vertex per crossed grid edge, shared by every face through it
    keys, index = np.unique(low * values.size + high, return_inverse=True)
    p, q = keys // values.size, keys % values.size
    vp, vq = values.reshape(-1)[p], values.reshape(-1)[q]
    t = vp / (vp - vq)
    points = grid.reshape(-1, 3)
    vertices = points[p] + t[:, None] * (points[q] - points[p])
    faces = index.reshape(-1, 3)
    # outward: along the direction from the tetrahedron's inside vertices to its outside ones
    tet_points = points[tets[owner]]  # (f, 4, 3)
    in_mask = (tet_values[owner] <= 0)[..., None]
    towards = ((tet_points * ~in_mask).sum(axis=1) / (~in_mask).sum(axis=1)
               - (tet_points * in_mask).sum(axis=1) / in_mask.sum(axis=1))
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    flip = np.einsum("ij,ij->i", np.cross(b - a, c - a), towards) < 0
    faces[flip] = faces[flip][:, ::-1]
    # a grid value of exactly 0 puts several edges' vertices on one point: such faces vanish
    merged, remap = np.unique(np.round(vertices, 9), axis=0, return_inverse=True)
    faces = remap.reshape(-1)[faces]
    solid = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return Surface(merged, faces[solid])
