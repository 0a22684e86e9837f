"""The ``mesh`` kind: a zone given by a triangle mesh file (STL or OBJ, binary or ASCII).

Contract: ``{file: NAME.stl, scale: 0.001, pose: {at: [x, y, z], orientation:
[w, x, y, z]}}`` reads into :class:`Mesh`, the file's triangles scaled then
placed by ``pose`` in the scene frame (identity by default). ``scale`` is
the size of one unit of the file in metres, as URDF's mesh ``scale``: 0.001
(the default) for a file in millimetres, 1 for a file in metres, 0.0254 for
inches. The file name
resolves against the scene's folder and is read within the scene's size
limit; a file that is missing, unreadable, damaged or empty is a located
problem at ``file`` (with the file's own line where it has lines). A
watertight mesh (every edge shared by exactly two triangles) is the solid it
encloses: a move inside it is blocked as one that touches it. Any other mesh
is its surface only (no inside), and the scene's report says so.

This module is numpy-only, like the rest of :mod:`robtest.shapes`: decoding
the file (trimesh) and the segment tests (coal) live in
:mod:`robtest.collide.meshes`, named by the record and imported on first use,
so a scene without meshes never loads them. Without them installed, a mesh
zone is a located problem that says how to install them
(``pip install 'robtest[mesh]'``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from .kind import Lazy, ShapeKind, register
from .primitives import _position
from .reader import FieldReader

__all__ = ["Mesh", "parse_mesh", "mesh_bounds", "MESH", "INSTALL_HINT", "DEFAULT_SCALE"]

#: How to install what mesh zones need.
INSTALL_HINT = "pip install 'robtest[mesh]'"

#: The default ``scale``: a file in millimetres (metres per unit of the file, as URDF's).
DEFAULT_SCALE = 0.001


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh in the scene frame.

    ``vertices`` ``(v, 3) float`` mm, ``faces`` ``(f, 3) int`` indices into
    them (shared vertices merged); ``watertight``: closed, so the zone is the
    solid it encloses (else its surface only); ``file``: the file as the
    scene names it (empty for a mesh built in code).

    Examples
    --------
    >>> square = Mesh(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]),
    ...               np.array([[0, 1, 2], [0, 2, 3]]), watertight=False)
    >>> square.triangles.shape
    (2, 3, 3)
    """

    vertices: np.ndarray
    faces: np.ndarray
    watertight: bool
    file: str = ""

    @property
    def triangles(self) -> np.ndarray:
        """``(f, 3, 3) float``: the corners of each triangle."""
        return self.vertices[self.faces]


# Decoding needs trimesh, rotations geometry's: named, not imported.
_decode = Lazy("robtest.collide.meshes:decode_mesh")
_matrix_from_quaternion = Lazy("robtest.geometry.frames:matrix_from_quaternion")


def parse_mesh(f: FieldReader) -> Mesh | None:
    """``{file, scale?, pose?: {at?, orientation?}}``: the file's mesh, scaled then placed.

    Examples
    --------
    >>> from robtest.scene.fields import Field, Problems
    >>> problems = Problems()
    >>> parse_mesh(Field({"file": "/no/such.stl", "scale": 0}, ("zones", 0, "mesh"), problems))
    >>> problems.items
    ['zones[0].mesh.scale: must be > 0, got 0', 'zones[0].mesh.file: no such file: /no/such.stl']
    """
    if not f.mapping(required=("file",), optional=("scale", "pose")):
        return None
    scale = f.at("scale").number(above=0, default=DEFAULT_SCALE)
    placed = _pose(f.at("pose"))
    loaded = f.at("file").file_bytes()
    if scale is None or placed is None or loaded is None:
        return None
    name, data = loaded
    try:
        decode = _decode.resolve()
    except ModuleNotFoundError as exc:
        f.report(f"mesh zones need coal and trimesh, optional extras ({exc.name} is not installed): "
                 f"{INSTALL_HINT}")
        return None
    rotation, at = placed
    try:
        return decode(data, name, scale * 1000.0, rotation, at)
    except MeshError as exc:
        where = f"{name}:{exc.line}" if exc.line else name
        f.at("file").report(f"{where}: {exc}")
        return None


def _pose(f: FieldReader):
    """``(rotation (3, 3), at (3,))`` of ``{at, orientation}`` (identity when absent), None after a problem."""
    if f.missing:
        return np.eye(3), np.zeros(3)
    if not f.mapping(optional=("at", "orientation")):
        return None
    at = np.zeros(3) if f.at("at").missing else _position(f.at("at"))
    orientation = f.at("orientation").quaternion(default=(1.0, 0.0, 0.0, 0.0))
    if at is None or orientation is None:
        return None
    return _matrix_from_quaternion(orientation), at


def mesh_bounds(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """``(low, high)`` ``(3,) float``: the box of the vertices (it holds every triangle)."""
    return mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)


_MESHES = "robtest.collide.meshes"

MESH = register(ShapeKind(
    name="mesh",
    shape_type=Mesh,
    parse=parse_mesh,
    bounds=mesh_bounds,
    zone_test=f"{_MESHES}:mesh_status",
    clearance_test=f"{_MESHES}:mesh_clearance_status",
    point_distance=f"{_MESHES}:mesh_point_distance",
    segment_sq_distance=f"{_MESHES}:mesh_sq_distance",
    outline="robtest.emit.outlines:mesh_outline",
    surface="robtest.emit.surfaces:mesh_surface",
    describe=f"{_MESHES}:describe_mesh",
    method="mesh (coal)",
))
